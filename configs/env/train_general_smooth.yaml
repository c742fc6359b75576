# Third stage of the generalist's training (issue 26 item 2, docs/model/agents.md
# "Smooth-track stage"): train_general_laden_weighted with one tangent episode in four on the
# ideal tangent track of the speed ramps (no irregularities; the preset's 0-8 mm lateral kick
# at 15-60 m is the only excitation). Every earlier training episode ran on QN1/QN2
# irregularities, so the smooth track, where the ramps measure the critical speed, lay
# outside the training distribution, and the shipped reference held constant saturated
# lateral commands there and kept a 0.9-1.5 mm limit cycle on the 18 t wagon at 60-80 km/h
# (docs/results.md). The reward is train_general's: on smooth track a constant force costs
# the effort term (0.1 (F/F_max)^2 per damper) and a limit cycle the hunting term, while a
# wagon at rest costs nothing. Training seeds 0-499999 only.
base: train_general_laden_weighted
name: train_general_smooth
description: train_general_laden_weighted (load cases 1/4 empty, 1/4 test, 1/2 laden) with the track drawn 1/4 QN1 tangent, 1/4 QN2 tangent, 1/4 random route, 1/4 ideal tangent (no irregularities, the 0-8 mm kick only); sim-to-real, wear term on; seeds 0-499999.
randomise:
  track: [qn1, qn2, route_random, tangent]  # drawn uniformly: 1/4 each; tangent = configs/tracks/tangent.yaml, the ramps' ideal track
