# S1002 on 60E1 (UIC60) rails, 1:30 inclination, 1435 mm: the Hbbills comparison of thesis
# sec. 4.2 ("UIC60 rails with 1:30 inclination are used in combination with the S1002 wheel
# profile"). Named by configs/wagons/hbbills.yaml; the rest as the reference combination.
base: s1002_50e3_1in30_1435
name: s1002_60e1_1in30_1435
description: S1002 / 60E1 (UIC60) 1:30, gauge 1435 mm (thesis sec. 4.2, Hbbills)
rail:
  left: 60E1             # EN 13674-1 head: R300 to 10.228 mm, R80 to 26.0265 mm, R13, 1:20 flank
  right: 60E1
  inclination: 30        # n of 1:n (thesis sec. 4.2)
