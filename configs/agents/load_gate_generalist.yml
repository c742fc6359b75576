# The shipped generalist (policy spec `load_gated:load_gate_generalist`, row label
# `load_gated-generalist`; agents/load_gate.py; issue 26 items 2 and 3; declared 24 Dec 2026,
# docs/model/agents.md "Product stage"). Each wagon's episode runs one of two trained policies,
# chosen once, at the episode's first step, from the measured axle load (observation block
# static_load of sensors_load: the leaf-spring load weighing, the mean of both wheelsets, noise
# and bias included):
# - below the threshold the recurrent generalist behind the safety supervisor
#   (configs/agents/supervisor.yml: the 10-20 Hz envelope and the dead-actuator test), which is
#   safe on every load case;
# - at or above it the laden specialist (trained on 22.5 t only), without a supervisor: on the
#   laden wagon it was below passive in every robustness row alone.
light: supervised:reference
heavy: reference_laden
threshold: 20250.0        # kg, measured axle load: midway between the test load 18 t and the laden 22.5 t (the heavy policy was trained on 22.5 t only); the empty wagon (6.5 t) is 13.75 t below it
