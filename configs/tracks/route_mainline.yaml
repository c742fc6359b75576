# Mixed main line for freight traffic (issue 18 routes): three curves of a typical
# 100 km/h line - R1200 left, R600 right, R2500 left - joined by tangents, with clothoid
# transitions (linear curvature, straight cant ramp) and QN1 irregularities. The limits
# below and their sources: docs/model/track.md, "Routes". Permissible speed of each curve
# v_max = sqrt(g R (h + I_lim) / b): R1200/60 mm 139 km/h, R600/100 mm 108 km/h,
# R2500/30 mm 184 km/h; all above the line speed, so 100 km/h runs through the whole route.
# Transitions: cant gradient <= 2.25 mm/m and V dh/ds <= 50 mm/s at 100 km/h
# (60 mm over 80 m: 0.75 mm/m, 21 mm/s; 100 mm over 110 m: 0.91 mm/m, 25 mm/s).
name: route_mainline
description: Mixed main line, 3 km - R1200 left, R600 right, R2500 left, QN1 irregularities.
ds: 0.25          # m, grid spacing; all section lengths are multiples of ds (exact corners)
s0: 0.0           # m
design:
  sections:
    - {kind: tangent, length: 300.0}                                  # m
    - {kind: transition, length: 80.0, radius: 1200.0, cant: 0.060}   # m, m (+ = left), m
    - {kind: curve, length: 400.0, radius: 1200.0, cant: 0.060}       # I = 38 mm at 100 km/h
    - {kind: transition, length: 80.0, radius: tangent, cant: 0.0}
    - {kind: tangent, length: 400.0}
    - {kind: transition, length: 110.0, radius: -600.0, cant: 0.100}  # right curve
    - {kind: curve, length: 350.0, radius: -600.0, cant: 0.100}       # I = 97 mm at 100 km/h
    - {kind: transition, length: 110.0, radius: tangent, cant: 0.0}
    - {kind: tangent, length: 250.0}
    - {kind: transition, length: 60.0, radius: 2500.0, cant: 0.030}
    - {kind: curve, length: 500.0, radius: 2500.0, cant: 0.030}       # I = 17 mm at 100 km/h
    - {kind: transition, length: 60.0, radius: tangent, cant: 0.0}
    - {kind: tangent, length: 300.0}
route:
  line_speed: 27.7778           # m/s (100 km/h), freight line speed (ASSUMPTION: typical)
  cant_deficiency_limit: 0.130  # m, I_lim freight wagons (EN 14363 test condition / TSI WAG)
  cant_excess_limit: 0.110      # m, E_lim (EN 13803 recommended limit)
  cant_rate_limit: 0.050        # m/s, rate of change of cant (EN 13803 recommended limit)
  speed: 27.7778                # m/s (100 km/h), the route's running speed (inside all windows)
irregularities:
  quality: QN1           # EN 14363 quality level (table in wagon_env/track/irregularities.py)
  speed_band: "80-120"   # km/h band of the QN table (100 km/h run)
  seed: 1                # numpy Generator seed; build_track(..., seed=) overrides
  wavelength_min: 3.0    # m, EN 14363 band D1 lower limit
  wavelength_max: 150.0  # m, long-wave limit (EN 13848 D3 ~ 70-150 m)
  start: 10.0            # m, irregularities start ahead of the leading wheelset (+4.5 m): the
                         # static equilibrium (ideal track) holds at the start, no impact
  taper_length: 20.0     # m, cosine run-in/run-out at both ends
