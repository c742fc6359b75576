# Load-gated policy (policy spec `load_gated`, agents/load_gate.py; issue 26 item 2: "a
# load-conditioned architecture, the load estimate as an input to a gated or separate head").
# Each wagon's episode runs one of two trained policies, chosen once, at the episode's first
# step, from the measured axle load (observation block static_load of sensors_load: the
# leaf-spring load weighing, the mean of both wheelsets, noise and bias included).
light: reference          # policy spec below the threshold: the generalist (every load case)
heavy: reference_laden    # policy spec at or above it: the laden specialist (22.5 t only)
threshold: 20250.0        # kg, measured axle load: midway between the test load 18 t and the laden 22.5 t (the heavy policy was trained on 22.5 t only); the empty wagon (6.5 t) is 13.75 t below it
