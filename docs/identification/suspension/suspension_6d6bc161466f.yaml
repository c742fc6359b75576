link_cases:
  kx1:
    k1: 3.916793
    k2: 3.413174
    fd: 0.020584
  kx2:
    k1: 5.875189
    k2: 3.792416
    fd: 0.028818
  kx3:
    k1: 8.029425
    k2: 4.171658
    fd: 0.041168
  kx4:
    k1: 10.77118
    k2: 4.702596
    fd: 0.053519
  kx5:
    k1: 14.687973
    k2: 5.309382
    fd: 0.069986
  ky1:
    k1: 25.620749
    k2: 6.774495
    fd: 0.059685
  ky2:
    k1: 32.025937
    k2: 6.445179
    fd: 0.076927
  ky3:
    k1: 38.431124
    k2: 6.115863
    fd: 0.092843
  ky4:
    k1: 44.836311
    k2: 5.833593
    fd: 0.110086
  ky5:
    k1: 51.241499
    k2: 5.551322
    fd: 0.126001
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
