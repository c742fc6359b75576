# Randomised training preset: every episode draws load, speed, wear, conicity, mu, track.
base: laden_120
name: train_random
description: Randomised training episodes over load, speed, suspension wear, conicity, friction and track realisation.
episode:
  duration: 20.0               # s, 2000 control steps
randomise:
  load_case: [kbps_empty, kbps_test, kbps_laden]  # 6.5 t, 18 t, 22.5 t (thesis sec. 4.1, 5)
  speed: [16.666666666666668, 44.44444444444444]  # m/s (60-160 km/h): from below the empty critical speed (~73 km/h) to the upper test speed
  suspension_longitudinal: [kx1, kx2, kx3, kx4, kx5]  # thesis Table 3, new (1) to worn (5)
  suspension_lateral: [ky1, ky2, ky3, ky4, ky5]       # thesis Table 3
  contact_combination: [s1002_50e3_1in30_1435, s1002_bv50i30w_1431]  # low (lambda_e ~ 0.12) and high (~0.42) conicity, thesis sec. 5
  mu: [0.3, 0.45]              # -, dry-to-damp rail (thesis uses 0.4, 0.3 variant)
  track: [qn1, qn2]            # EN 14363 track quality levels (thesis sec. 4.1, 5.6)
  track_seed: [0, 499999]      # irregularity realisations for training (evaluation: >= 900000, held out)
disturbance:
  amplitude: [0.0, 0.008]      # m, from none to full flange clearance
  position: [15.0, 60.0]       # m
