# Route preset (issue 18): the S-curve configs/tracks/route_small_radius.yaml (R450 left /
# R300 right, full cant, QN2) at its route speed 80 km/h: the EN 14363 small-radius and
# very-small-radius zones. Everything not given here as in route_mainline.
base: route_mainline
name: route_small_radius
description: S-curve R450 / R300 (full cant, QN2) at its route speed 80 km/h, laden or empty Kbps, wear term on.
episode:
  duration: 70.0               # s, at least the whole route (1370 m at 80 km/h: 62 s)
  distance: 1360.0             # m, the route length (1370 m) less 10 m
randomise:
  track: [route_small_radius]
