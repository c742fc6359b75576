# Identification of the link suspension (issue 23), second declaration: the refinement
# sample and two held-out targets made measurable. Committed BEFORE the refinement runs and
# before the new targets are measured (git history shows the order). The calibration set,
# its bands and the choice rule of calibration.yaml are NOT changed: the refinement changes
# the sample, never a band.
#
# Why a refinement: the first study (1024 Sobol points over the declared space) found a
# consistent set of one point (#640), which gives no prediction band (issue 23 item 3).
name: link_identification_refinement
declared: 2026-12-23
issue: 23
extends: calibration.yaml

refine:
  # near-consistent points of the first study: worst normalised calibration error
  # max_s |value_s - target_s| / half band width_s <= near_error (12 points of the 1024,
  # all at gauge 1433 mm; 2 = inside twice every band)
  near_error: 2.0
  # the box: per link parameter the [min, max] of the near-consistent points, widened on
  # each side by `widen` x the declared range's width (in the parameter's declared scale:
  # log for k1), then clipped to the declared admissible range of calibration.yaml
  widen: 0.10
  # gauge: only the levels the near-consistent points have (declared levels, none added)
  gauge: levels_of_near_points
  # sample: a second scrambled Sobol sequence in the box, its own seed
  points: 512
  seed: 2301
  # the union of both samples is scored with the declared rule of calibration.yaml
  # (consistent set = inside every band; chosen = least sum of squared normalised errors,
  # ties: gauge nearest 1435 mm). If the chosen point changes, the adoption rule of issue
  # 23 item 4 is applied again as declared (held-out tally at least today's, the 160 km/h
  # sequence flange > carbody > rest, empty v_lin near 100 km/h).
  # held-out prediction band: the chosen point + a spread sample (greedy max-min distance
  # in the unit cube of the consistent set's link parameters) of 5 further consistent
  # points (6 in all), every held-out target run at each of them.
  heldout_points: 6

# Two held-out statements of calibration.yaml had no measure (issue 23's list): their
# measures and bands, fixed here before they are measured. They replace the loose bands of
# calibration.yaml's entries `lower_sway_73_78` and `rigid_in_phase` (same ids).
held_out:
  - id: lower_sway_73_78
    quote: "At speeds between 73 and 78 km/h the dominating hunting mode is not the carbody yaw but the lower sway, where the wheelsets are displaced laterally and the carbody is displaced laterally and roll in phase with the wheelsets."
    section: "sec. 5.1, Fig. 25"
    measured_by: >-
      empty wagon, down-ramp from 160 km/h (thesis protocol). At every speed of 73-78 km/h
      with an oscillation (attractor not 'none'/'failed') the complex amplitudes at the
      leading wheelset's dominating frequency (least-squares fit of cos/sin/offset over the
      measured window) of: leading/trailing wheelset lateral displacement Y1, Y2, carbody
      lateral displacement Yc, yaw Psi, roll Phi. A speed is 'lower sway' when (a) sway
      dominates yaw: |Yc| > a |Psi| (a = semi-wheelbase: the yaw's lateral displacement at
      the wheelsets), (b) the roll centre lies ABOVE the carbody mass centre: the lateral
      displacement at height z above it is y_c - z phi (model convention), so z_rc =
      Re(Yc conj(Phi)) / |Phi|^2 > 0 (z_rc < 0: upper sway), (c) the carbody lateral
      displacement is in phase with the wheelsets: |arg(Yc / (Y1 + Y2))| < 90 deg.
      Value: share of the oscillating speeds of 73-78 km/h that are lower sway [%]; no
      oscillating speed there: not met.
    value: 100.0
    unit: "%"
    band: [80.0, 100.0]
    band_reason: "'the dominating hunting mode': every speed of the range, one of 6 spared"
  - id: rigid_in_phase
    quote: "For the wagon with rigid carbody the wheelsets are displaced laterally almost in phase and the carbody moves laterally and rolls. For the wagon with flexible carbody the wheelsets are displaced laterally out of phase and the carbody moves laterally, yaws and rolls."
    section: "sec. 5.4, Fig. 36 (the loaded wagon: 'For the loaded wagon however, the influence of carbody flexibility is considerable')"
    measured_by: >-
      laden wagon, down-ramp from 160 km/h (thesis protocol), twice: flexible carbody (the
      model's default, carbody.flexible true) and rigid (carbody.flexible false). At every
      oscillating speed (attractor not 'none'/'failed') the phase |arg(Y2 / Y1)| in
      0-180 deg between trailing and leading wheelset lateral displacement at the leading
      wheelset's dominating frequency; value per ramp: the median over its oscillating
      speeds. Met when rigid <= 45 deg ('almost in phase') AND flexible >= 90 deg ('out
      of phase'); a ramp without oscillation: not met.
    value: "rigid: <= 45 deg; flexible: >= 90 deg"
    unit: deg
    band_rigid: [0.0, 45.0]
    band_flexible: [90.0, 180.0]
