# Training preset of the reference policy: the laden Kbps of the evaluation target
# (laden_120) over a speed band around it, on QN2 irregularity seeds that the evaluation
# never uses (training 0-499999, evaluation 900000 and up: agents/evaluate.py HELD_OUT_SEED).
base: laden_120
name: train_laden
description: Laden Kbps (22.5 t), 100-150 km/h, QN2 track seeds 0-499999 (held-out evaluation seeds are >= 900000), active dampers.
episode:
  duration: 10.0               # s, 1000 control steps: about 20 hunting periods at 2 Hz
randomise:
  speed: [27.77777777777778, 41.666666666666664]  # m/s (100-150 km/h): the target 120 km/h inside, the critical speed (~100 km/h) at the low end
  track_seed: [0, 499999]      # irregularity realisations used for training
