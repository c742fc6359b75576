# Small-radius route (issue 18 routes): an S-curve R450 left / R300 right with an 80 m
# intermediate tangent, full cant, QN2 irregularities - the EN 14363 "small radius" and
# "very small radius" zones. Limits and sources: docs/model/track.md, "Routes".
# R450/130 mm: v_max = sqrt(9.81 * 450 * (0.130 + 0.130) / 1.5) = 27.6 m/s (99 km/h),
#              v_min (cant excess 110 mm) = 7.7 m/s (28 km/h);
# R300/150 mm: v_max = sqrt(9.81 * 300 * (0.150 + 0.130) / 1.5) = 23.4 m/s (84 km/h),
#              v_min = 8.9 m/s (32 km/h). At 80 km/h the cant deficiency is 102 mm (R300).
# Transitions: 130 mm over 100 m (1.3 mm/m, 29 mm/s at 80 km/h), 150 mm over 120 m
# (1.25 mm/m, 28 mm/s).
name: route_small_radius
description: S-curve R450 left / R300 right, full cant, QN2 irregularities, 80 km/h.
ds: 0.25          # m, grid spacing; all section lengths are multiples of ds
s0: 0.0           # m
design:
  sections:
    - {kind: tangent, length: 150.0}
    - {kind: transition, length: 100.0, radius: 450.0, cant: 0.130}   # m, m (+ = left), m
    - {kind: curve, length: 250.0, radius: 450.0, cant: 0.130}
    - {kind: transition, length: 100.0, radius: tangent, cant: 0.0}
    - {kind: tangent, length: 80.0}                                   # S-curve tangent
    - {kind: transition, length: 120.0, radius: -300.0, cant: 0.150}  # right curve
    - {kind: curve, length: 300.0, radius: -300.0, cant: 0.150}
    - {kind: transition, length: 120.0, radius: tangent, cant: 0.0}
    - {kind: tangent, length: 150.0}
route:
  line_speed: 22.2222           # m/s (80 km/h), speed restriction of the section (ASSUMPTION)
  cant_deficiency_limit: 0.130  # m, I_lim freight wagons (EN 14363 test condition / TSI WAG)
  cant_excess_limit: 0.110      # m, E_lim (EN 13803 recommended limit)
  cant_rate_limit: 0.050        # m/s, rate of change of cant (EN 13803 recommended limit)
  speed: 22.2222                # m/s (80 km/h)
irregularities:
  quality: QN2           # EN 14363 quality level (maintained line, upper level)
  speed_band: "0-80"     # km/h band of the QN table (80 km/h run)
  seed: 1
  wavelength_min: 3.0    # m
  wavelength_max: 150.0  # m
  start: 10.0            # m, irregularities start ahead of the leading wheelset (+4.5 m): the
                         # static equilibrium (ideal track) holds at the start, no impact
  taper_length: 20.0     # m
