# Training preset on routes (issue 18 item 5): seeded random routes
# (configs/tracks/route_random.yaml: R 300-3000 m, cant <= 150 mm, both directions, QN1),
# each episode a new route and speed (the generator draws the speed in 60-100 km/h and fits
# every curve's cant to it within the cant-deficiency / excess limits), laden or empty,
# wear term on. Seeds 0-499999 (the evaluation uses >= 900000, held out).
base: route_mainline
name: train_routes
description: Random routes (R 300-3000 m, cant <= 150 mm, QN1), route speed 60-100 km/h, laden or empty Kbps, wear term on; training seeds 0-499999.
episode:
  duration: 30.0               # s, 3000 control steps: the first tangent (100-400 m) and the first curve at 60-100 km/h
  distance: null
randomise:
  track: [route_random]
  track_seed: [0, 499999]      # route and irregularity realisations for training
