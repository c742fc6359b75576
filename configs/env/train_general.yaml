# Training preset of the generalist reference policy (issue 17 item 2, issue 18 item 5): one
# policy for every load case, speed, wear state, conicity, friction and track quality with the
# sim-to-real randomisation (everything of train_real), plus random routes with curves. It
# observes the load: the sensors_load observation adds the measured static wheelset load
# (load-weighing from the leaf springs' static deflection, docs/model/env.md). Training seeds
# 0-499999 only (the evaluation uses >= 900000, held out; checkpoint selection 100000-100003).
base: train_real
name: train_general
description: train_real (empty/test/laden, 60-160 km/h, kx1-5/ky1-5, both conicities, mu, QN1/QN2, sim-to-real) plus one episode in three on a random route at its route speed, static-load sensor, wear term on; seeds 0-499999.
observation: sensors_load      # the 30 sensors + the measured static load of both wheelsets (N / 22.5 t g)
episode:
  duration: 30.0               # s, 3000 control steps: on a random route at 60-100 km/h the first tangent (100-400 m) and the transition into the first curve; 0.8-1.3 km of tangent at 100-160 km/h
randomise:
  # every other draw as train_real / train_random: load_case [kbps_empty, kbps_test, kbps_laden]
  # (6.5 t, 18 t, 22.5 t), speed 60-160 km/h on the tangent tracks, kx1-5 / ky1-5, both
  # contact combinations (lambda_e ~ 0.12 and ~ 0.42), mu 0.3-0.45, disturbance 0-8 mm kick
  track: [qn1, qn2, route_random]  # drawn uniformly: 1/3 QN1 tangent, 1/3 QN2 tangent, 1/3 random route (R 300-3000 m, cant <= 150 mm, both directions, QN1; configs/tracks/route_random.yaml)
  speed_on_routes: route       # route episodes run at the generator's speed (60-100 km/h, each curve's cant fitted so cant deficiency <= 130 mm and excess <= 110 mm, EN 14363 / EN 13803); the 60-160 km/h band applies to qn1 / qn2
  track_seed: [0, 499999]      # irregularity and route realisations for training (evaluation >= 900000 held out)
reward:
  weights:
    wear: 1.0                  # -, sum of the wheels' T*gamma / 103.1 Nm/m (R400 leading outer wheel = 1): on throughout, one objective for tangent and curves; on tangent track it is small (creepage only while hunting) and penalises hunting wear, in curves it is the curving term of issue 18
