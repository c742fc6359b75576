# Training preset of the laden head of the load-gated policy (issue 26 item 2, a separate head
# per load): train_general (speeds 60-160 km/h, wear states, conicities, friction, QN1/QN2,
# random routes with curves, the sim-to-real randomisation, the wear term) with the laden
# wagon only. The laden specialist reference_laden was trained on tangent QN2 track at
# 100-150 km/h without the sim-to-real layer; this head sees the curves and the sensor and
# actuator imperfections the gate's laden episodes meet. Training seeds 0-499999 only.
base: train_general
name: train_general_laden
description: train_general with the laden Kbps only (22.5 t, h_cg 1.4 m); 60-160 km/h on QN1/QN2 tangent, one episode in three on a random route at its route speed, sim-to-real, wear term on; seeds 0-499999.
randomise:
  load_case: [kbps_laden]      # wagon config (configs/wagons): 22.5 t, h_cg 1.4 m (thesis sec. 5.4)
