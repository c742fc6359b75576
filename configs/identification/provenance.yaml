# Provenance of every model parameter the thesis text does not give outright (issue 23).
# One entry per parameter: where it lives (config file + dotted key; the test
# tests/test_provenance.py checks that `value` is what the config holds), the reading of the
# source (the seed text as extracted: numbers and operators are partly lost, "[lost]" marks a
# gap), the physics reasoning, an admissible range and the status:
#   fixed      - taken as the text gives it
#   derived    - computed from numbers the text gives (formula in `reasoning`)
#   identified - chosen by `wagon-env identify` on the declared calibration set
#   calibrated - set from one thesis statement (that statement is then not validation)
#   estimate   - the text gives no number; reasoned value, range says how uncertain
#   re-reading - the text gives a number and the model reads it otherwise (kept as a named
#                variant; needs evidence from the text itself)
# docs/model/provenance.md is generated from this file: python -m wagon_env.provenance --write
entries:
  - id: kx3_k1
    parameter: longitudinal initial stiffness k1/Fbox of the average case kx3
    config: suspension
    key: link_cases.kx3.k1
    unit: 1/m
    value: 82.0
    source: "sec. 4.2, Table 4 (Hbbills 310); Table 3 (Kbps kx1-kx5) is lost"
    quote: "Longitudinal characteristics kf Ax 7.67 [1/m] K ex 5.51 [1/m] Ff Ax [lost] [1]"
    reasoning: >-
      Literal reading: kf_Ax = k1 - k2 = 7.67 1/m, so k1 = 7.67 + 5.51 = 13.18 1/m (the
      Table 4 wagon is another two-axle wagon with the same link running gear). The default
      reads 7.67 as 76.7 ("a digit lost": k1 only 2.4 k2 looked too soft), k1 = 82 1/m; the
      extraction drops whole numbers, never single digits, so the text gives no evidence for
      that re-reading. Table 1 reports a 64 % scatter of the longitudinal k1 between wagons.
    range: [6.0, 120.0]
    status: re-reading
    variants:
      table4_literal: "configs/suspension_table4_literal.yaml: kx3 k1 = 13.18 (the text as written)"
      identified: "configs/suspension_identified.yaml (kbps_*_identified): 6.178, point #640 of wagon-env identify, the first study's chosen point and one of the 46 consistent points after the refinement (docs/identification); not the default: 5 of 21 held-out statements met against 6 of 21 (the refined chosen point #1303 likewise)"
  - id: kx3_k2
    parameter: longitudinal pendulum stiffness k2/Fbox of kx3
    config: suspension
    key: link_cases.kx3.k2
    unit: 1/m
    value: 5.5
    source: "sec. 4.2, Table 4"
    quote: "K ex 5.51 [1/m]"
    reasoning: "Table 4 as given (another wagon of the same running gear), rounded to 5.5."
    range: [4.13, 6.89]
    status: fixed
    variants:
      identified: "configs/suspension_identified.yaml (kbps_*_identified): 5.272, point #640 of wagon-env identify, the first study's chosen point and one of the 46 consistent points after the refinement (docs/identification); not the default: 5 of 21 held-out statements met against 6 of 21 (the refined chosen point #1303 likewise)"
  - id: kx3_fd
    parameter: longitudinal break-out force Fd/Fbox of kx3
    config: suspension
    key: link_cases.kx3.fd
    unit: "-"
    value: 0.05
    source: "sec. 6.1 (radial steering in R400 with mu 0.4, not with 0.3); Table 4's Ff_Ax is lost"
    quote: "Ff Ax [lost] [1]"
    reasoning: >-
      The usable longitudinal creep force (~40 % of mu Q0, sec. 6.1) must balance
      k2 x + fd at the radial deflection x = a b_l / R = 11 mm: fd = 0.05 steers with
      mu 0.4 and not with 0.3, as the thesis' kx3. Table 1: 57 % scatter.
    range: [0.025, 0.085]
    status: calibrated
    variants:
      identified: "configs/suspension_identified.yaml (kbps_*_identified): 0.05167, point #640 of wagon-env identify, the first study's chosen point and one of the 46 consistent points after the refinement (docs/identification); not the default: 5 of 21 held-out statements met against 6 of 21 (the refined chosen point #1303 likewise)"
  - id: ky3_k1
    parameter: lateral initial stiffness k1/Fbox of the average case ky3
    config: suspension
    key: link_cases.ky3.k1
    unit: 1/m
    value: 60.0
    source: "Table 3 lost; Table 4's kf_Ay lost; sec. 5.1 secant stiffness 0.53 MN/m"
    quote: "Lateral characteristics kf Ay [lost] [1/m] K ey 3.41 [1/m] Ff Ay 0.08 [1]"
    reasoning: >-
      No number survives. The secant stiffness of sec. 5.1 (0.53 MN/m per axlebox, empty,
      Fbox = 25.5 kN: K_s/Fbox = 20.8 1/m at the hunting amplitude) needs k1 well above
      21 1/m with fd 0.07-0.08; Table 1 gives a 33 % scatter of the lateral k1.
    range: [10.0, 80.0]
    status: estimate
    variants:
      identified: "configs/suspension_identified.yaml (kbps_*_identified): 42.75, point #640 of wagon-env identify, the first study's chosen point and one of the 46 consistent points after the refinement (docs/identification); not the default: 5 of 21 held-out statements met against 6 of 21 (the refined chosen point #1303 likewise)"
  - id: ky3_k2
    parameter: lateral pendulum stiffness k2/Fbox of ky3
    config: suspension
    key: link_cases.ky3.k2
    unit: 1/m
    value: 6.5
    source: "sec. 2.3, Table 2, Eq. 8"
    quote: "The effective pendulum length, which is inverse proportional to the pendulum stiffness, L eff =F box /k 2 is 139 mm for new links and 169 mm for worn components."
    reasoning: >-
      k2/Fbox = 1/L_eff: 7.19 1/m new, 5.92 1/m worn, 6.5 1/m at the mean 154 mm (the
      intermediate worn reference). Table 4's K_ey = 3.41 1/m taken per axlebox would be
      L_eff = 293 mm, against Table 2 and Eq. 8 (L = 141 mm for new ideal links): the model
      reads it as per lateral element (two per axlebox, 6.82 1/m per axlebox).
    range: [5.92, 7.19]
    status: derived
    variants:
      identified: "configs/suspension_identified.yaml (kbps_*_identified): 6.943, point #640 of wagon-env identify, the first study's chosen point and one of the 46 consistent points after the refinement (docs/identification); not the default: 5 of 21 held-out statements met against 6 of 21 (the refined chosen point #1303 likewise)"
  - id: ky3_fd
    parameter: lateral break-out force Fd/Fbox of ky3
    config: suspension
    key: link_cases.ky3.fd
    unit: "-"
    value: 0.07
    source: "sec. 4.2, Table 4; sec. 2.3 (Fd +25-30 % when worn)"
    quote: "Ff Ay 0.08 [1]"
    reasoning: >-
      Table 4 gives 0.08 for the Hbbills wagon; the model's average case takes 0.07 between
      new (0.045) and worn (0.095) with the +25-30 % wear rise of sec. 2.3. Table 1-2
      scatter 36-39 %.
    range: [0.045, 0.11]
    status: estimate
    variants:
      identified: "configs/suspension_identified.yaml (kbps_*_identified): 0.08864, point #640 of wagon-env identify, the first study's chosen point and one of the 46 consistent points after the refinement (docs/identification); not the default: 5 of 21 held-out statements met against 6 of 21 (the refined chosen point #1303 likewise)"
  - id: link_case_spread
    parameter: the other cases kx1, kx2, kx4, kx5, ky1, ky2, ky4, ky5
    config: suspension
    key: link_cases
    unit: "1/m, -"
    value: null
    source: "sec. 2.3, Table 1 (scatter), Table 2 (new/worn), sec. 5.5 (pairings)"
    quote: "Case 1, 3 and 5 respectively refer to min, average and maximum hysteresis loops and the values are set to reflect variation in measured suspension characteristics"
    reasoning: >-
      Table 3 is lost. The cases spread k1, k2, fd around kx3/ky3 by Table 1's scatter
      (k1 64 % / 33 %, fd 57 % / 36 %) and Table 2's new/worn k2 (139/169 mm) and Fd
      (+25-30 % worn). The identification keeps every case's ratio to kx3/ky3.
    range: null
    status: estimate
  - id: leaf_spring_friction
    parameter: vertical leaf-spring friction (break-out force / axlebox load)
    config: suspension
    key: vertical.cases.single_14.friction
    unit: "-"
    value: 0.14
    source: "sec. 5.6"
    quote: "The frictional break-out force is, ±4-8% of the vertical axlebox load for new springs, ±13-15% of the vertical axlebox load for reconditioned ungreased springs. As a typical value generally in this report 14% is used."
    reasoning: "As given."
    range: [0.04, 0.15]
    status: fixed
  - id: leaf_spring_stiffness
    parameter: vertical leaf-spring stiffness Ke and friction-element stiffness kf
    config: suspension
    key: vertical.cases.single_14.ke
    unit: N/m
    value: 1.1e6
    source: "sec. 4.2, Table 4 (Hbbills); Table 2-1 (ORE B12 spring) lost"
    quote: "Vertical characteristics kf Az 4.9 [MN/m] K ez 1.1 [MN/m] Ff Az / F z 13% [1]"
    reasoning: "Table 4's values (kf rounded to 5.0 MN/m) for the same ORE B12 spring type."
    range: [0.9e6, 1.4e6]
    status: fixed
  - id: mu_lsa
    parameter: friction coefficient leaf spring - axlebox (yaw coupling, Eq. 65)
    config: suspension
    key: yaw_coupling.mu_lsa
    unit: "-"
    value: 0.4
    source: "sec. 3.1.6, Fig. 28 (curves for 0.1 and 0.4)"
    quote: "(Fig. 28 compares mu_lsa = 0.1 and 0.4; no reference value survives)"
    reasoning: "Dry steel on steel; the upper of the two values the thesis studies."
    range: [0.1, 0.5]
    status: estimate
  - id: k_psi
    parameter: yaw stiffness in series with the leaf spring - axlebox slider
    config: suspension
    key: yaw_coupling.k_psi
    unit: Nm/rad
    value: 2.0e7
    source: "not in the thesis (numerical regularisation of the stick-slip element)"
    quote: "-"
    reasoning: >-
      seat interface (~1e11 N/m^3 x polar moment 2.5e-5 m^4) and horizontal bending of the
      leaf stack: 2.5e6-4e7 Nm/rad; ~160 Hz with ~20 kg m^2.
    range: [2.5e6, 4.0e7]
    status: estimate
  - id: h_box
    parameter: axle centre to spring seat, H_box of Eq. 58
    config: suspension
    key: geometry.h_box
    unit: m
    value: 0.19
    source: "sec. 3.1.5, Eq. 58 (symbol only)"
    quote: "F x ( H box + H spring l g cos( α 0 )) = 0"
    reasoning: "UIC axlebox for 920 mm wheels: bearing housing radius + seat ~0.15-0.25 m."
    range: [0.15, 0.25]
    status: estimate
  - id: h_spring
    parameter: spring seat to spring-eye centre incl. camber, H_spring of Eq. 58
    config: suspension
    key: geometry.h_spring
    unit: m
    value: 0.30
    source: "sec. 3.1.5, Eq. 58 (symbol only)"
    quote: "F x ( H box + H spring l g cos( α 0 )) = 0"
    reasoning: "9-leaf stack 9 x 16 mm = 0.14 m, camber ~0.1 m, eye radius ~0.03 m."
    range: [0.25, 0.35]
    status: estimate
  - id: link_height
    parameter: height above rail of the upper link pins (carbody brackets), lever of Eq. 61-62
    config: kbps_base
    key: geometry.link_height
    unit: m
    value: 1.2
    source: "sec. 3.1.5, Eq. 58, 61-62 (operators lost)"
    quote: "F x ( H box + H spring l g cos( α 0 )) = 0"
    reasoning: >-
      The extraction drops the operator between H_spring and l_g cos(alpha0). The UIC links
      hang from the brackets (they are tension members: a standing link would be unstable),
      so the upper pin is l_g cos(alpha0) = 0.246 m ABOVE the spring eye: "+", and
      0.46 (axle centre = r0) + 0.19 + 0.30 + 0.246 = 1.196 m. With "-" the pins would sit
      at 0.70 m, below the spring eye. Upper bound: the floor at ~1.235 m (brackets under
      the floor); lower bound: H_box and H_spring at their lower ends.
    range: [1.10, 1.235]
    status: estimate
  - id: b_l
    parameter: lateral semi-distance of axleboxes / springs b_l
    config: suspension
    key: geometry.b_l
    unit: m
    value: 1.0
    source: "not stated in the surviving text (Eq. 35-37 symbol)"
    quote: "x 12c = x c b l ψ c, (36)"
    reasoning: "standard-gauge freight axleboxes: ~2 m between spring centres."
    range: [0.95, 1.05]
    status: estimate
  - id: a_al
    parameter: longitudinal offset of the lateral elements a_al (Fig. 18)
    config: suspension
    key: geometry.a_al
    unit: m
    value: 0.75
    source: "sec. 3.1.5, Eq. 18"
    quote: "A = L cos(phi) + l_g (sin a1 + sin a2) (Eq. 18, operators restored)"
    reasoning: "bracket distance A = 1.2 + 2 x 0.150 = 1.5 m at phi = 0, a_al = A/2."
    range: [0.6, 0.75]
    status: derived
  - id: stop_onset
    parameter: progressive onset of the bump stops
    config: suspension
    key: stops.onset
    unit: m
    value: 0.003
    source: "sec. 3.1.7, Fig. 17b (softer onset drawn)"
    quote: "-"
    reasoning: "the drawn onset spans a few mm."
    range: [0.001, 0.005]
    status: estimate
  - id: kalker_factor
    parameter: reduction factor on Kalker's coefficients
    config: kbps_base
    key: contact.kalker_reduction
    unit: "-"
    value: 0.667
    source: "sec. 5 introduction"
    quote: "the so called Kalker coefficients are reduced with the factor μ/"
    reasoning: >-
      the denominator is lost; mu/0.6 (0.67 at mu 0.4) is reconstructed, inside the 0.6-0.8
      used with FASTSIM to match measured creep curves; sec. 4.2 uses 1.0.
    range: [0.5, 1.0]
    status: estimate
  - id: box_length
    parameter: carbody box length L of Eq. 68-70 (J_zz)
    config: kbps_base
    key: carbody.box_length
    unit: m
    value: 12.7
    source: "sec. 5.1, Eq. 74-75"
    quote: "With k y =0.53 MN/ m and J yaw = [lost] kgm 2 the yaw eigenfrequency becomes 2.8 Hz."
    reasoning: "J_zz such that Eq. 74-75 gives 2.8 Hz with 0.53 MN/m, empty."
    range: [11.5, 14.0]
    status: calibrated
  - id: torsional_stiffness
    parameter: carbody torsional stiffness c_t* (Eq. 77)
    config: kbps_base
    key: carbody.torsional_stiffness
    unit: N m^2/rad
    value: 6.0e7
    source: "sec. 5.4"
    quote: "(open wagons 5-8e10 kN mm^2/rad; UIC range 0.4-8.4e10)"
    reasoning: "mid value of the open-wagon range the thesis cites."
    range: [4.0e6, 8.4e7]
    status: estimate
  - id: gauge
    parameter: track gauge of the reference contact
    config: kbps_base
    key: contact.combination
    unit: "-"
    value: s1002_50e3_1in30_1435
    source: "sec. 5 introduction"
    quote: "S1002 wheel profiles and BV50 rail profiles with 1 over 30 rail inclination and 1435 mm gauge"
    reasoning: >-
      1435 mm as given; the identification samples 1433-1437 mm because lambda_e near the
      centre depends strongly on it (configs/contact/s1002_50e3_1in30_143*.yaml).
    range: [1.433, 1.437]
    status: fixed
    variants:
      identified: "s1002_50e3_1in30_1433 in kbps_*_identified: the only gauge level of the study with a point inside every calibration band (lambda_e 0.39 at 1 mm)"
  - id: rail_head_radii
    parameter: BV50 rail head (constructed as 50E3, tangent arcs R300 / R80 / R13, 1:20 flank)
    config: null
    key: wagon_env/contact/profiles.py RAIL_HEADS["50E3"], RAIL_ALIASES["BV50"]
    unit: mm
    value: "R300 to 9.1165 mm, R80 to 24.991 mm, R13"
    source: "sec. 5 ('BV50 rail profiles'); EN 13674-1 for 50E3"
    quote: "S1002 BV50i30, 1435 mm gauge, λ e =0.12."
    reasoning: >-
      BV50 (Banverket 50 kg/m) is taken as the EN 13674-1 profile 50E3 (the European
      designation of the former SJ50/BV50 section); the head is constructed from its three
      arcs. Checked for issue 23: the tool library's public corpora (docs, pages, code;
      queries "BV50 50E3", "EN 13674-1 50E3 head radii", "SJ50 BV50 Trafikverket") hold the
      EN 13674-1 catalogue entries but no profile drawing or table naming BV50 = 50E3 or the
      arc end points, so neither is confirmed from a public source here. Searched again
      (2026-12-23, `search` tool, corpora code and pages, queries "BV50 rail profile",
      "50E3 rail head radius 300 80 13", "UIC 50 rail"): no BV50 drawing and no 50E3 head
      radii. Found only a vendor page listing "U.I.C.50" with head width 70 mm, height
      152 mm, foot 125 mm, web 15 mm, 50.46 kg/m (railroad-fastener.com, "What does UIC
      stand for in rail?"; no head radii; the constructed 50E3 head is 70.0 mm wide 14 mm
      below its crown) and
      the Australian AS 1085 50 kg rail's drawing (R300 crown, specialisedforce.com.au
      catalogue p. 312), another section. The correspondence and the radii stay unconfirmed.
      The model's lambda_e at 3 mm is 0.158 at 1435 mm against the thesis' 0.12 (target
      lambda_e_3mm).
    range: null
    status: estimate
