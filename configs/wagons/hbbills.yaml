# Hbbills 310 covered wagon, the DTU comparison of thesis sec. 4.2 (Table 4 values where they survived)
base: kbps_base
name: hbbills
axle_load: 9100.0             # kg (Table 4)
geometry:
  semi_wheelbase: 5.0         # m (Table 4: wheelbase 10 m)
carbody:
  mass_centre_height: 1.57    # m (Table 4: COM height)
  low_height: 0.9             # m (est.: covered wagon, mass spread up to the roof)
  box_length: 14.0            # m (est., Hbbills body length)
  box_width: 2.9              # m (est.)
  flexible: false             # sec. 4.2: rigid carbody for the comparison
suspension_cases:
  longitudinal: kx3           # kx3/ky3 are derived from the Table 4 Hbbills values (configs/suspension.yaml)
  lateral: ky3
  vertical: hbbills           # Table 4: kf_Az 4.9 MN/m, K_ez 1.1 MN/m, Ff_Az/Fz 13 %
  model: previous             # sec. 4.2: a_al = 0, no leaf spring - axlebox yaw friction
contact:
  combination: s1002_60e1_1in30_1435  # sec. 4.2: UIC60 rails with 1:30 inclination
  mu: 0.3                     # sec. 4.2
  kalker_reduction: 1.0       # sec. 4.2: reduction factors set to 1
  kalker_reference_mu: null   # constant factor (not scaled with mu)
track:
  rigid: true                 # sec. 4.2: track DOF removed
