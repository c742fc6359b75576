link_cases:
  kx1:
    k1: 8.264887
    k2: 3.800934
    fd: 0.023479
  kx2:
    k1: 12.39733
    k2: 4.223261
    fd: 0.03287
  kx3:
    k1: 16.943018
    k2: 4.645587
    fd: 0.046958
  kx4:
    k1: 22.728439
    k2: 5.236843
    fd: 0.061045
  kx5:
    k1: 30.993326
    k2: 5.912565
    fd: 0.079828
  ky1:
    k1: 22.6329
    k2: 7.303254
    fd: 0.066756
  ky2:
    k1: 28.291125
    k2: 6.948235
    fd: 0.086041
  ky3:
    k1: 33.94935
    k2: 6.593216
    fd: 0.103843
  ky4:
    k1: 39.607575
    k2: 6.288914
    fd: 0.123128
  ky5:
    k1: 45.2658
    k2: 5.984611
    fd: 0.14093
pairings:
  new:
  - kx4
  - ky1
  intermediate:
  - kx3
  - ky3
  worn:
  - kx1
  - ky5
geometry:
  b_l: 1.0
  spring_length: 1.2
  link_length: 0.288
  link_horizontal: 0.15
  a_al: 0.75
  h_box: 0.19
  h_spring: 0.3
  continuously_variable: false
yaw_coupling:
  mu_lsa: 0.4
  contact_a: 0.1
  contact_b: 0.12
  pin_diameter: 0.05
  k_psi: 20000000.0
stops:
  longitudinal:
    play: 0.02
    k: 10000000.0
  lateral:
    play: 0.02
    k: 1500000.0
  onset: 0.003
bearing_play:
  play: 0.0
  k: 50000000.0
  onset: 5.0e-05
vertical:
  default: single_14
  cases:
    single_14:
      ke: 1100000.0
      kf: 5000000.0
      friction: 0.14
    single_06:
      ke: 1100000.0
      kf: 5000000.0
      friction: 0.06
    single_04:
      ke: 1100000.0
      kf: 5000000.0
      friction: 0.04
    single_14_kf15:
      ke: 1100000.0
      kf: 15000000.0
      friction: 0.14
    single_04_kf15:
      ke: 1100000.0
      kf: 15000000.0
      friction: 0.04
    hbbills:
      ke: 1100000.0
      kf: 4900000.0
      friction: 0.13
    two_stage_14:
      ke: 550000.0
      ke2: 1700000.0
      knee: 0.05
      kf: 5000000.0
      friction: 0.14
dampers:
  lateral:
    c: 30000.0
    k_s: 6000000.0
    f_blowoff: 10000.0
    blowoff_ratio: 0.1
    f_max: 10000.0
    tau: 0.02
    c_min: 1000.0
    c_max: 60000.0
  yaw:
    lever: 1.0
    c: 100000.0
    k_s: 10000000.0
    f_blowoff: 15000.0
    blowoff_ratio: 0.1
    f_max: 15000.0
    tau: 0.02
    c_min: 5000.0
    c_max: 200000.0
