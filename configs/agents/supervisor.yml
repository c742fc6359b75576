# Safety supervisor of a trained policy (agents/supervisor.py; issue 26 item 3): the policy
# acts while its measured signals stay inside this envelope; outside it the supervisor
# commands zero action (the passive wagon: the env's zero action is the wagon without
# dampers) for `hold` seconds, then hands back when the signals are inside again; each
# further trip in the same episode multiplies the hold by `hold_growth`.
#
# Envelope: per listed observation block (physical units: the observation times its block's
# scale, wagon_env/envs/layouts.py) and entry, the running rms (first-order exponential mean
# of the square, time constant `tau`) of the signal band-passed to `band` (Butterworth,
# order 2 per edge, at the control rate); a trip when any entry's running rms exceeds `trip`.
#
# Why this band: the carbody's rigid-body and hunting motion lies below ~5 Hz; on the empty
# wagon at 100 km/h (held-out seed 900000) the carbody floor acceleration of the passive
# wagon has 0.2 % of its energy at 10-20 Hz and that of the reference policy 1.2 %
# (~0.035 m/s^2 rms), while with 20 ms latency the reference's has 87 % there (1.08 m/s^2 rms):
# a control-loop oscillation the wagon alone does not make. The band was chosen from that
# diagnostic (one episode each; docs/results.md, "Safety supervisor"); the trip level
# 0.25 m/s^2 is ~7 x the nominal reference's level there, not fitted to any evaluated row.
tau: 0.5          # s, time constant of the running rms
hold: 2.0         # s, time on the fallback after the first trip of an episode
hold_growth: 2.0  # each further trip in the episode doubles the hold (4 s, 8 s, ...)
release: 0.5      # hand back when every running rms is below release x its trip limit
signals:
  cb_acc_y:       # carbody floor lateral acceleration above each wheelset [m/s^2]
    band: [10.0, 20.0]  # Hz
    trip: 0.25    # m/s^2, running rms in the band
# Actuator health (force tracking, latched): per actuator the running rms (time constant
# `tau`) of the command the supervisor gave one control period earlier and of the measured
# damper force (the damper_force observation: load cell / F_max), both band-passed to
# `band`; when the command's rms is above `min_command` (x F_max) and the measured force's
# rms stays below `ratio` x the command's for `persist` s, the actuator no longer follows its
# command; it is a fault while the running rms (time constant `tau`) of the unfiltered measured
# force is also below `dead_level` (x F_max): a dead actuator, and the wagon runs passive (zero
# action) for the rest of the episode. An actuator stuck at a held force above `dead_level` is
# left to the policy: the fallback cannot remove a held force.
#
# Why these values (diagnostic on the validation seeds 100000-100001, 2 episodes per row,
# reference on empty 100 km/h, load_gated on laden 120 km/h; no held-out episode): the
# measured/commanded rms ratio of a healthy actuator was >= 0.15 under nominal, x4 noise and
# 20 ms latency, and 0.04-0.14 with the slowest actuator of the training range (5 Hz
# bandwidth, 10 F_max/s rate limit, with 20 ms latency and x2 noise); a zero-force or stuck
# actuator gives 0.00 (the load cell's noise, 100 N of F_max 10-15 kN, ~0.004 in the band).
# The 1 Hz lower edge removes the load cell's bias and a stuck force and lets the force drop
# of a fault pass in ~0.5 s (0.5 Hz took 1.7-2.5 s to 3 %); `ratio` lies between the two
# groups, and `persist` rides out a healthy slow actuator's short dips.
actuator_health:
  band: [1.0, 8.0]   # Hz, both signals
  tau: 0.05          # s, running-rms time constant
  min_command: 0.05  # x F_max: an actuator commanded less is not tested
  ratio: 0.03        # trip when measured rms < ratio x commanded rms ...
  persist: 0.1       # s ... for this long
  dead_level: 0.15   # x F_max: ... while the unfiltered measured force's rms is below this
# Why dead_level 0.15 (declared 24 Dec 2026 before any run with it; from the sensor model, not
# fitted): a dead actuator's load cell reads its noise and bias, 100 N and 50 N std
# (wagon_env/envs/layouts.py), x4 in the worst robustness condition: 400 N noise and a 3-sigma
# bias of 600 N, i.e. 0.04 and 0.06 of the lateral F_max 10 kN (less of the yaw 15 kN), a running
# rms of ~0.072 with a ~0.01 spread over tau; 0.15 is twice that. A stuck actuator holding less
# than 0.15 F_max (1.5 kN lateral, 2.25 kN yaw) is treated as dead. Why: with the session-13
# reference the health test mended the zero-force row (empty, lateral damper 2: p99 sumY +6 %
# against +52 % without it) but latched passive on stuck actuators as well, leaving their held
# force on the passive wagon (empty, lateral dampers 0/1/3 stuck: +29 % to +226 %), while the
# policy alone was below passive in every stuck row.
