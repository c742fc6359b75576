# EN 15302 Annex E case E1: UIC 519 wheel A on rail A (package data wagon_env/data/uic519),
# gauge 1435.16 mm. The rail file is already canted (a 60E1 head at 1:20 fits it within
# 0.05 mm), so no further inclination; its gauge point is given in the file frame.
base: s1002_50e3_1in30_1435
name: uic519_e1
description: EN 15302 E1 - UIC 519 wheel A / rail A, gauge 1435.16 mm
wheel:
  left: {name: UIC519-A, file: uic519/RUIC519A.dat}    # mm, y outward from the taping line
  right: {name: UIC519-A, file: uic519/RUIC519A.dat}
rail:
  left: {name: UIC519-railA, file: uic519/SUIC519A.dat, gauge_point: [-32.5, -14.0]}  # mm
  right: {name: UIC519-railA, file: uic519/SUIC519A.dat, gauge_point: [-32.5, -14.0]}
  inclination: 0         # the file is canted already
track:
  gauge: 1.43516         # m, EN 15302 Annex E
