# Fourth stage of the generalist's training (issue 26 item 2, docs/model/agents.md
# "Smooth-track stage", stage 4): train_general_smooth with half the episodes on the ideal
# tangent track. Stage 3 (one episode in four smooth, 0.5 M steps, i.e. ~40 smooth episodes
# and ~10 on the 18 t wagon) shrank seed 0's own limit cycle on the smooth track only from
# 1.33 to 0.95 mm above the check's bound. Training seeds 0-499999 only.
base: train_general_smooth
name: train_general_smooth_half
description: train_general_laden_weighted (load cases 1/4 empty, 1/4 test, 1/2 laden) with the track drawn 1/2 ideal tangent (no irregularities, the 0-8 mm kick only), 1/6 QN1 tangent, 1/6 QN2 tangent, 1/6 random route; sim-to-real, wear term on; seeds 0-499999.
randomise:
  track: [qn1, qn2, route_random, tangent, tangent, tangent]  # drawn uniformly: 1/2 ideal tangent (configs/tracks/tangent.yaml), 1/6 each of the others
