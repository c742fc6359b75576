"""Contact geometry tables, lookup, rigid pair and conicities of the profile combinations."""

import numpy as np
import pytest

from wagon_env.contact import (
    G_ANGLE,
    G_GAP,
    G_RADIUS,
    G_VALID,
    G_YW,
    N_FIELDS,
    N_POINTS,
    STATUS_CLAMPED,
    STATUS_OK,
    conicity_from_profiles,
    rail_head,
    read_profile_file,
    s1002,
    wheel_contact_geometry,
)
from wagon_env.contact import geometry as g
from wagon_env.contact.conicity import equivalent_conicity, read_en15302_ben, read_en15302_dr
from wagon_env.contact.hertz import build_hertz_table, e_star_of


def _lookup(model, side, dy, droll=0.0):
    out = np.zeros((N_POINTS, N_FIELDS))
    status = wheel_contact_geometry(model.geo, side, dy, droll, out)
    return status, out


def test_table_grid_and_nominal_touch(ref_model):
    h = ref_model.geo
    assert h[g.H_DDY] <= 1e-4 + 1e-12 and h[g.H_DY0] <= -0.025 + 1e-12
    assert h[g.H_ROLL0] <= -0.015 + 1e-12
    for side in (1, -1):
        status, out = _lookup(ref_model, side, 0.0)
        assert status == STATUS_OK
        assert abs(out[0, G_GAP]) < 1e-9  # symmetric set-up: both wheels just touch
        assert out[0, G_YW] == pytest.approx(0.75, abs=0.012)  # near the taping line
        assert out[0, G_RADIUS] == pytest.approx(0.46, abs=1e-3)


def test_right_wheel_is_the_mirror_of_the_left(ref_model):
    for dy in (-0.006, -0.002, 0.0031, 0.0067):
        for droll in (-0.003, 0.0, 0.002):
            _, left = _lookup(ref_model, 1, dy, droll)
            _, right = _lookup(ref_model, -1, -dy, -droll)
            assert np.allclose(left, right)


def test_flange_contact_and_roll_lift(ref_model):
    _, out = _lookup(ref_model, 1, 0.009)
    assert np.degrees(out[1, G_ANGLE]) > 45.0  # flange region point on the left rail
    assert out[1, G_GAP] < -1e-3  # at nominal height the flange would penetrate
    assert out[1, G_GAP] < out[0, G_GAP]  # and it is the deepest point of the wheel
    _, lifted = _lookup(ref_model, 1, 0.0, 0.005)
    assert lifted[0, G_GAP] == pytest.approx(0.75 * 0.005, rel=0.05)  # roll lifts the left
    _, lowered = _lookup(ref_model, -1, 0.0, 0.005)
    assert lowered[0, G_GAP] == pytest.approx(-0.75 * 0.005, rel=0.05)


def test_lookup_reproduces_exact_contact_between_nodes(ref_model):
    from wagon_env.contact.model import _sides

    left, right = _sides(ref_model.setup)
    htab = build_hertz_table()
    for dy in (0.00123, 0.00437, -0.00311):
        exact = g.contact_points(left, ref_model.h0, dy, 0.0011, htab, e_star_of())
        _, out = _lookup(ref_model, 1, dy, 0.0011)
        assert out[0, G_GAP] == pytest.approx(exact[0, G_GAP], abs=2e-6)
        assert out[0, G_RADIUS] == pytest.approx(exact[0, G_RADIUS], abs=2e-5)


def test_outside_table_is_clamped_and_flagged(ref_model):
    status, out = _lookup(ref_model, 1, 0.04)
    assert status == STATUS_CLAMPED and out[0, G_VALID] == 1.0
    status, _ = _lookup(ref_model, -1, 0.0, 0.05)
    assert status == STATUS_CLAMPED


def test_two_point_contact_is_reported(ref_model):
    _, out = _lookup(ref_model, 1, 0.0055)
    assert out[0, G_VALID] == 1.0 and out[1, G_VALID] == 1.0
    assert out[1, G_YW] < out[0, G_YW] - g.SEPARATION  # flange region lies inboard
    # S1002 on 50E3 near flange contact: tread and flange root both within 0.1 mm
    assert abs(out[1, G_GAP] - out[0, G_GAP]) < 1e-4


@pytest.mark.parametrize("droll", [0.0, 3.7e-4, -1.3e-3])
def test_region_gaps_are_continuous_in_dy_and_roll(ref_model, droll):
    """Each region's gap is a minimum over a fixed set: continuous across contact jumps
    (a jump of the gap would be an impulse on the wheelset in the time loop)."""
    dys = np.arange(-0.010, 0.010, 1e-5)
    rows = [_lookup(ref_model, 1, dy, droll)[1] for dy in dys]
    gaps = np.array([r[:, G_GAP] for r in rows])
    valid = np.array([r[:, G_VALID] > 0.5 for r in rows])
    near = np.abs(gaps) < 1e-3  # near contact (far away the 1:20 flank gives huge slopes)
    both = valid[1:] & valid[:-1] & near[1:] & near[:-1]
    assert both[:, 0].mean() > 0.5 and both[:, 1].any()
    steps = np.abs(np.diff(gaps, axis=0))[both]
    # a 0.01 mm shift changes the gap by at most tan(70 deg) * 0.01 mm on the flange
    assert steps.max() < 3.0 * 1e-5
    _, a = _lookup(ref_model, 1, 0.0043, droll)
    _, b = _lookup(ref_model, 1, 0.0043, droll + 1e-5)
    assert np.all(np.abs(a[:, G_GAP] - b[:, G_GAP]) < 1e-5 * 0.8 + 1e-9)


def test_rigid_pair_is_antisymmetric_and_jumps_found(ref_model):
    y = np.linspace(-0.008, 0.008, 81)
    dr = ref_model.delta_r(y)
    assert np.allclose(dr, -dr[::-1], atol=1e-8)
    assert np.all(np.diff(ref_model.delta_r(np.linspace(0, 0.008, 81))) >= -1e-7)
    assert np.allclose(ref_model.roll(y), -ref_model.roll(y[::-1]), atol=1e-9)
    gl, gr = ref_model.contact_angles(0.009)
    assert gl > 0.8 and gr < 0.1
    jumps = ref_model.jumps()
    assert len(jumps["left"]) >= 1 and all(j["y"] > 0 for j in jumps["left"])
    onset_l, onset_r = ref_model.flange_contact_onset()
    assert 0.004 < onset_l < 0.008 and onset_r == pytest.approx(-onset_l)
    with pytest.raises(ValueError, match="outside the tabulated range"):
        ref_model.delta_r(0.03)


def test_reference_conicity(ref_model):
    lam = ref_model.equivalent_conicity(0.003)
    # thesis: about 0.12 with its BV50; our 50E3 from the EN arcs gives 0.16 (documented)
    assert 0.10 < lam < 0.20


@pytest.mark.parametrize("rail,inc,gauge,lo,hi", [
    ("60E1", 40, 1.435, 0.12, 0.25),
    ("60E1", 20, 1.435, 0.0, 0.05),  # S1002 on a 1:20 rail: very low conicity
])
def test_other_combinations_conicity(rail, inc, gauge, lo, hi):
    lam = conicity_from_profiles(s1002(), rail_head(rail), gauge, np.arctan(1 / inc), 0.003)
    assert lo < lam < hi


def test_worn_high_conicity_case():
    worn = rail_head("50E3", gauge_side_radii=(300.0, 88.0, 13.0))
    lam = conicity_from_profiles(s1002(), worn, 1.431, np.arctan(1 / 30), 0.003)
    assert lam == pytest.approx(0.42, abs=0.03)


def test_uic519_e1_from_profiles(data_dir):
    """E1 from the profile files: delta_r agrees with dr_E1 only to ~0.4 mm (the files'
    placement convention could not be pinned down, see docs), but the conicity from our
    delta_r lies inside the EN 15302 tolerance band for the E1 amplitudes up to 6 mm."""
    w = read_profile_file(data_dir / "uic519" / "RUIC519A.dat", "wheel")
    r = read_profile_file(data_dir / "uic519" / "SUIC519A.dat", "rail")
    side = g.side_setup(w, r, 0.46, 1.360, 0.0, 1.43516, gauge_point=(-0.0325, -0.014))
    h0 = g.nominal_height(side, side)
    y_ref, dr_ref = read_en15302_dr(data_dir / "en15302" / "dr_E1.dat")
    rig = g.rigid_pair(side, side, h0, y_ref, build_hertz_table(), e_star_of())
    dr = rig[:, g.R_RL] - rig[:, g.R_RR]
    m = np.abs(y_ref) <= 0.006 + 1e-9
    dev = np.max(np.abs(dr[m] - dr_ref[m]))
    assert dev < 0.4e-3
    assert np.sqrt(np.mean((dr[m] - dr_ref[m]) ** 2)) < 0.12e-3
    ben = read_en15302_ben(data_dir / "en15302" / "ben_E1.dat")
    for amp, _ref, upper, lower, *_ in ben:
        if amp > 6.0:
            break
        lam = equivalent_conicity(y_ref, dr, amp * 1e-3)
        assert lower <= lam <= upper, (amp, lam)


def _lookup_reference(geo, side, dy, droll):
    """The bilinear lookup written out plainly (the formula before the per-field form)."""
    if side < 0:
        dy, droll, off = -dy, -droll, int(geo[g.H_OFF_RIGHT])
    else:
        off = int(geo[g.H_OFF_LEFT])
    ndy, nro = int(geo[g.H_NDY]), int(geo[g.H_NROLL])
    u = min(max((dy - geo[g.H_DY0]) / geo[g.H_DDY], 0.0), ndy - 1.0)
    v = min(max((droll - geo[g.H_ROLL0]) / geo[g.H_DROLL], 0.0), nro - 1.0)
    i, j = min(int(u), ndy - 2), min(int(v), nro - 2)
    tu, tv = u - i, v - j
    w = ((1.0 - tu) * (1.0 - tv), (1.0 - tu) * tv, tu * (1.0 - tv), tu * tv)
    si, sj = nro * N_POINTS * N_FIELDS, N_POINTS * N_FIELDS
    b00 = off + i * si + j * sj
    out = np.zeros((N_POINTS, N_FIELDS))
    for k in range(N_POINTS):
        wsum = 0.0
        for n, b in enumerate((b00, b00 + sj, b00 + si, b00 + si + sj)):
            b += k * N_FIELDS
            if w[n] == 0.0 or geo[b + G_VALID] < 0.5:
                continue
            wsum += w[n]
            for f in range(N_FIELDS):
                out[k, f] += w[n] * geo[b + f]
        out[k] = 0.0 if wsum <= 0.999999 else out[k]
        out[k, G_VALID] = 1.0 if wsum > 0.999999 else 0.0
    return out


def test_lookup_and_per_field_reads_equal_the_plain_formula_bit_for_bit(ref_model):
    """wheel_contact_geometry and the kernel's per-field reads (contact_cell, point_weights,
    point_field) give exactly the floats of the plain bilinear formula, also on node lines,
    at the edges of the flange region and outside the table."""
    geo = ref_model.geo
    rng = np.random.default_rng(7)
    dys = np.concatenate([rng.uniform(-0.03, 0.03, 300), geo[g.H_DY0] + geo[g.H_DDY]
                          * rng.integers(0, int(geo[g.H_NDY]), 40)])
    rolls = np.concatenate([rng.uniform(-0.02, 0.02, 300), geo[g.H_ROLL0] + geo[g.H_DROLL]
                            * rng.integers(0, int(geo[g.H_NROLL]), 40)])
    n_flange = 0
    for dy, droll in zip(dys, rolls):
        for side in (1, -1):
            ref = _lookup_reference(geo, side, dy, droll)
            _, out = _lookup(ref_model, side, dy, droll)
            np.testing.assert_array_equal(out, ref)
            base, w, _ = g.contact_cell(geo, float(side), dy, droll)
            for k in range(N_POINTS):
                wk, valid = g.point_weights(geo, base, w, k)
                assert valid == (ref[k, G_VALID] == 1.0)
                n_flange += k == 1 and valid
                if valid:
                    assert [g.point_field(geo, base, wk, k, f) for f in range(G_VALID)] == \
                        list(ref[k, :G_VALID])
    assert 0 < n_flange < 2 * dys.size  # both valid and invalid flange points were covered
