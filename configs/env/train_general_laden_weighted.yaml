# Second stage of a load curriculum for the generalist (issue 26 item 2: "curriculum over load
# and speed"): train_general (every load case, 60-160 km/h, wear states, conicities, friction,
# QN1/QN2, random routes with curves, the sim-to-real randomisation, the wear term) with half
# the episodes on the laden wagon. Stage 1 is train_general (load cases drawn uniformly); stage
# 2 resumes each stage-1 seed's chosen checkpoint on this preset (docs/model/agents.md,
# "Load curriculum"). The empty and test wagons keep a quarter each, so the empty wagon's
# wheel-lift risk stays in every rollout. Training seeds 0-499999 only.
base: train_general
name: train_general_laden_weighted
description: train_general with the load cases drawn 1/4 empty, 1/4 test, 1/2 laden (a list entry per quarter); 60-160 km/h on QN1/QN2 tangent, one episode in three on a random route, sim-to-real, wear term on; seeds 0-499999.
randomise:
  load_case: [kbps_empty, kbps_test, kbps_laden, kbps_laden]  # drawn uniformly from the list: laden twice, so 1/2 of the episodes (6.5 t, 18 t, 22.5 t)
