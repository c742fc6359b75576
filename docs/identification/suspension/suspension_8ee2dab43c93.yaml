link_cases:
  kx1:
    k1: 5.307867
    k2: 5.00407
    fd: 0.039104
  kx2:
    k1: 7.961801
    k2: 5.560077
    fd: 0.054746
  kx3:
    k1: 10.881128
    k2: 6.116085
    fd: 0.078209
  kx4:
    k1: 14.596635
    k2: 6.894496
    fd: 0.101671
  kx5:
    k1: 19.904502
    k2: 7.784108
    fd: 0.132955
  ky1:
    k1: 22.713559
    k2: 7.867454
    fd: 0.062594
  ky2:
    k1: 28.391948
    k2: 7.485008
    fd: 0.080677
  ky3:
    k1: 34.070338
    k2: 7.102563
    fd: 0.097369
  ky4:
    k1: 39.748728
    k2: 6.774752
    fd: 0.115452
  ky5:
    k1: 45.427117
    k2: 6.446941
    fd: 0.132144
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
