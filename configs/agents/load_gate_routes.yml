# Load-gated policy with a laden head trained on routes (policy spec
# `load_gated:load_gate_routes`, row `load_gated-routes`; issue 26 item 2, a separate head per
# load). The gate as configs/agents/load_gate.yml; the heavy policy is
# `reference_laden_routes`: ppo_general_fast.yml on the preset train_general_laden (the
# laden wagon only, with train_general's speeds 60-160 km/h, random routes with curves, the
# sim-to-real randomisation and the wear term), where `reference_laden` saw tangent QN2 track
# at 100-150 km/h without the sim-to-real layer.
light: reference               # policy spec below the threshold: the generalist (every load case)
heavy: reference_laden_routes  # policy spec at or above it: the laden head trained on routes
threshold: 20250.0             # kg, measured axle load: midway between the test load 18 t and the laden 22.5 t (as load_gate.yml)
