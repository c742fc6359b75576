# Route preset (issue 18): the mixed main line configs/tracks/route_mainline.yaml (3 km,
# R1200 left, R600 right, R2500 left, QN1) at its route speed, laden or empty Kbps, active
# dampers, with the wear term on. Everything not given here as in laden_120.
base: laden_120
name: route_mainline
description: Mixed main line (R1200 / R600 / R2500, QN1) at its route speed 100 km/h, laden or empty Kbps, wear term on.
episode:
  duration: 120.0              # s, at least the whole route at the route speed (3000 m at 100 km/h: 108 s)
  distance: 2990.0             # m, the route length (3000 m) less the 10 m the wagon sticks out (a = 4.5 m)
randomise:
  load_case: [kbps_laden, kbps_empty]  # 22.5 t and 6.5 t (thesis sec. 5.4); reset(options={"load_case": ...}) fixes one
  speed: route                 # the track's route.speed (100 km/h, inside every curve's cant-deficiency window)
  track: [route_mainline]
  track_seed: [0, 999999]      # QN1 irregularity realisation drawn per episode
reward:
  weights:
    wear: 1.0                  # -, sum of the wheels' T*gamma / 103.1 Nm/m: about 1.2 in the thesis R400 case, the order of the other terms at flange contact
