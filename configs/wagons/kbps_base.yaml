# Two-axle freight wagon Kbps with UIC double-link suspension: values common to all load cases.
# Units SI. "est." = estimate where the thesis lost its number (reasoning beside it).
name: kbps_base
axle_load: 22500.0            # kg, static axle load (thesis Eq. 66 input; 22.5 t laden reference)

geometry:
  semi_wheelbase: 4.5         # m, a: 2a = 9 m axle distance (thesis Table 8, sec. 6.1)
  wheel_radius: 0.46          # m, r0: 920 mm new wheels (thesis sec. 5.1, Table 8)
  axle_height: 0.46           # m, axle centre above top of rail (= r0)
  link_height: 1.20           # m, height of the upper link pins (carbody brackets) above rail, where the lateral link force acts on the carbody:
                              # the lever arm of Eq. 61-62, H_box + H_spring + l_g cos(alpha0), above the axle: 0.46 + 0.19 + 0.30 + 0.288 cos(31.4 deg) = 1.196 m
                              # (configs/suspension.yaml geometry; the links hang from brackets above the spring eye, below the 1.235 m floor).
                              # Was 0.90 ("spring eye ~0.75 m + 150 mm link drop"), which put the pins below the spring eye; corrected from the geometry (issue 13)
  floor_height: 1.235         # m, carbody floor (accelerometer) height above rail (Kbps flat wagon, est.)
  lateral_damper_height: 0.46 # m, lateral axlebox damper line of action above rail (axle height, Fig. 20a)

wheelset:
  mass: 1300.0                # kg, wheelset with two axleboxes (DESIGN.md 1.2-1.4 t)
  roll_inertia: 700.0         # kg m^2 (DESIGN.md; solid axle + two 920 mm wheels)
  yaw_inertia: 700.0          # kg m^2 (as roll)
  spin_inertia: 110.0         # kg m^2 (DESIGN.md)

leaf_spring:
  mass: 150.0                 # kg, leaf spring with links and shackles (DESIGN.md 0.1-0.2 t; 9 leaves 1200 x 120 x 16 mm ~ 130 kg)
  yaw_inertia: 18.0           # kg m^2, m L^2 / 12 with L = 1.2 m

carbody:
  mass_centre_height: 1.4     # m above rail (thesis sec. 5.4: low h_ccg 1.4 m laden; 1.8, 2.2 m variants sec. 5.7)
  low_height: 1.0             # m, h_low of Eq. 67: lowest mass-carrying parts (underframe, est.)
  box_length: 12.7            # m, L of Eq. 68-70 (est.: gives J_zz such that f_yaw = 2.8 Hz with k_y = 0.53 MN/m empty, Eq. 74-75)
  box_width: 3.0              # m, W of Eq. 68-70 (est.: gives J_xx = 34000 kg m^2 laden at h = 1.4 m, sec. 5.7 "3400[0]")
  flexible: true              # first torsion and first vertical bending modes (thesis sec. 3.2)
  torsional_stiffness: 6.0e7  # N m^2/rad, c_t* (Eq. 77) = 6e10 kN mm^2/rad; open wagons 5-8e10 (sec. 5.4), UIC 0.4-8.4e10
  bending_stiffness: 6.5e8    # N m^2, EI of the free-free beam for the first vertical bending (est.: ~10 Hz laden, ~20 Hz empty)
  structural_damping: 0.02    # -, modal damping ratio of the flexible modes (est., welded steel structure 1-3 %)

suspension_cases:             # names in configs/suspension.yaml (geometry, stops, dampers there too)
  file: suspension
  longitudinal: kx3           # Table 3 case (configs/suspension.yaml): intermediate worn reference (sec. 5)
  lateral: ky3
  vertical: single_14         # 14 % vertical friction (sec. 5.6 reference)
  model: new                  # new | previous (previous: a_al = 0, mu_lsa = 0, sec. 3.1.9)
  variable_characteristics: false  # sec. 5.8: update horizontal characteristics with the dynamic box load
  bearing_play: 0.0           # m, lateral play leaf spring - axlebox (0.4 mm option, sec. 5.9)
  mu_lsa: null                # -, leaf spring - axlebox yaw friction (Eq. 83's M_lsa); null: suspension.yaml (0.4)
  a_al: null                  # m, lateral-element offset of Fig. 18; null: suspension.yaml (0.75)

contact:                      # materials and profiles: configs/contact/<combination>.yaml
  combination: s1002_50e3_1in30_1435  # S1002 on BV50 (50E3) 1:30, 1435 mm (thesis reference, lambda_e ~ 0.12)
  mu: 0.4                     # -, wheel-rail friction (thesis sec. 5)
  kalker_reduction: 0.667     # -, factor on Kalker's coefficients at kalker_reference_mu. The seed text reads only "reduced with the factor mu/" (sec. 5):
                              # the denominator is lost; 0.6 is RECONSTRUCTED (an estimate, not a quote): 0.4/0.6 = 0.67, inside the 0.6-0.8 range used
                              # with FASTSIM to match measured creep curves. The linear critical speed hardly depends on it (docs/model/analysis.md, stability)
  kalker_reference_mu: 0.4    # -, the factor follows mu (reconstructed "mu/0.6"): kalker_reduction * mu / 0.4, at most 1 (0.5 at mu 0.3); null: constant

track:
  rigid: false                # true: rails fixed (no track DOF), as in the DTU comparison (sec. 4.2)
  rail_mass: 175.0            # kg per rail and wheel, effective rail mass (est., DESIGN.md "a few hundred kg")
  sleeper_mass: 250.0         # kg per wheelset, laterally moving track mass (est.)
  rail_lateral_stiffness: 4.0e7   # N/m, rail - sleeper, per rail (fastening + pad, DESIGN.md tens of MN/m)
  rail_lateral_damping: 6.0e4     # N s/m
  rail_vertical_stiffness: 1.5e8  # N/m, rail - ground per rail (pad + sleeper + ballast in series, DESIGN.md 100-300 MN/m)
  rail_vertical_damping: 1.0e5    # N s/m (DESIGN.md 50-150 kN s/m)
  sleeper_lateral_stiffness: 5.0e7  # N/m, sleeper - ballast/ground
  sleeper_lateral_damping: 1.2e5    # N s/m

dampers:                      # Kbps supplementary dampers (sec. 4.1); their values: configs/suspension.yaml
  mode: none                  # none | passive | active | semi-active
  passive_base: false         # active mode only: keep the passive viscous dampers in parallel with the actuators

simulation:
  dt: 5.0e-4                  # s, fixed RK4 step (convergence study in docs/VALIDATION.md)
  output_interval: 5.0e-3     # s, sampling of the recorded outputs (200 Hz)
  max_lateral_displacement: 0.05  # m, runaway check: |wheelset - rail| lateral beyond this stops the run
