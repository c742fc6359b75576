# Random route for training presets (issue 18): generator block expanded by
# wagon_env/track/routes.py (generate_route). The seed draws the running speed, the
# curves and the irregularities: same seed -> same route (Simulator.reset(seed) / --seed
# redraw it). Per curve the cant is drawn in the window where the cant deficiency at the
# drawn speed stays <= cant_deficiency_limit and the cant excess <= cant_excess_limit;
# transitions are as long as the cant gradient and cant rate limits need. Limits and
# sources: docs/model/track.md, "Routes".
name: route_random
description: Seeded random route, R 300-3000 m, cant <= 150 mm, both directions, QN1.
ds: 0.25                     # m
s0: 0.0                      # m
generator:
  seed: 0                    # non-negative integer; build_track(..., seed=) overrides
  length: 3000.0             # m, the route ends on the first tangent past this length
  radius: [300.0, 3000.0]    # m, |R| drawn log-uniform (raised where the speed needs it)
  cant_max: 0.150            # m, EN 13803 limit with freight traffic
  speed: [16.6667, 27.7778]  # m/s (60-100 km/h), running speed drawn uniformly
  tangent_length: [100.0, 400.0]  # m, drawn uniformly
  curve_length: [150.0, 500.0]    # m, circular part, drawn uniformly
  direction: both            # both | left | right
  transition_min: 40.0       # m, shortest transition
  cant_step: 0.005           # m, cant rounded to 5 mm
  line_speed: 27.7778        # m/s (100 km/h)
  cant_deficiency_limit: 0.130  # m (EN 14363 test condition for freight wagons / TSI WAG)
  cant_excess_limit: 0.110      # m (EN 13803 recommended limit)
  cant_rate_limit: 0.050        # m/s (EN 13803 recommended limit)
  cant_gradient_limit: 0.00225  # - (2.25 mm/m, EN 13803 recommended limit)
irregularities:
  quality: QN1
  speed_band: "80-120"   # km/h
  seed: 0                # replaced by the generator seed
  wavelength_min: 3.0    # m
  wavelength_max: 150.0  # m
  start: 10.0            # m, irregularities start ahead of the leading wheelset (+4.5 m): the
                         # static equilibrium (ideal track) holds at the start, no impact
  taper_length: 20.0     # m
