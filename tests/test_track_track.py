"""Packed track array, track_at interpolation, configs, validation, plot."""

import numpy as np
import pytest

from wagon_env.config import ConfigError
from wagon_env.track import build_track, pack_track, track_at
from wagon_env.track.design import cant_deficiency, lateral_acceleration
from wagon_env.track.irregularities import band_std
from wagon_env.track.track import (
    HDR_DS,
    HDR_N,
    HDR_S0,
    HEADER_LEN,
    N_CH,
    N_OUT,
    OUT_DKAPPA,
    OUT_DPHI,
    OUT_DYL,
    OUT_KAPPA,
    OUT_PHI,
    OUT_YL,
    OUT_ZR,
)

CONFIGS = ["tangent", "tangent_kick", "r400_curve", "r400_curve_qn1", "qn1", "qn2"]


@pytest.fixture(scope="module")
def qn1():
    return build_track("qn1")


def _at(arr, s):
    out = np.empty(N_OUT)
    track_at(arr, s, out)
    return out


@pytest.mark.parametrize("name", CONFIGS)
def test_shipped_configs_build(name):
    tr = build_track(name)
    n = int(tr.array[HDR_N])
    assert tr.array.size == HEADER_LEN + N_CH * n and tr.array.dtype == np.float64
    assert tr.array[HDR_DS] == 0.25 and tr.array[HDR_S0] == 0.0
    assert np.all(np.isfinite(tr.array))


def test_track_at_exact_at_nodes(qn1):
    body = qn1.array[HEADER_LEN:].reshape(-1, N_CH)
    for i in (0, 1, 17, 4000, body.shape[0] - 2):
        out = _at(qn1.array, qn1.s[i])
        np.testing.assert_allclose(out[:10], body[i], rtol=0, atol=1e-15)


def test_hermite_slope_is_derivative_of_value(qn1):
    s = np.linspace(100.0, 130.0, 2001)
    vals = np.array([_at(qn1.array, x) for x in s])
    for k in range(4):
        fd = np.gradient(vals[:, k], s)
        err = np.max(np.abs(fd[1:-1] - vals[1:-1, 4 + k]))
        assert err < 2e-3 * np.max(np.abs(vals[:, 4 + k]))
    # continuity of value and slope across nodes (no jumps beyond the local change)
    assert np.max(np.abs(np.diff(vals[:, OUT_YL]))) < 1e-4
    assert np.max(np.abs(np.diff(vals[:, OUT_DYL]))) < 1e-3


def test_linear_data_is_reproduced_linearly():
    n, ds = 11, 0.5
    s = ds * np.arange(n)
    rails = np.zeros((8, n))
    rails[0] = 0.002 * s + 0.001        # y_L linear with slope 0.002
    rails[4] = 0.002
    kappa = 1e-3 * s
    phi = 0.01 - 2e-3 * s
    arr = pack_track(0.0, ds, rails, kappa, phi)
    for x in (0.1, 1.3, 2.25, 4.99):
        out = _at(arr, x)
        assert out[OUT_YL] == pytest.approx(0.002 * x + 0.001, abs=1e-15)
        assert out[OUT_DYL] == pytest.approx(0.002, abs=1e-14)
        assert out[OUT_KAPPA] == pytest.approx(1e-3 * x, abs=1e-15)
        assert out[OUT_DKAPPA] == pytest.approx(1e-3, rel=1e-12)
        assert out[OUT_PHI] == pytest.approx(0.01 - 2e-3 * x, abs=1e-15)
        assert out[OUT_DPHI] == pytest.approx(-2e-3, rel=1e-12)


def test_outside_the_array_holds_design_and_zeroes_irregularity():
    tr = build_track("r400_curve_qn1")
    after = _at(tr.array, 1e5)
    assert after[OUT_KAPPA] == pytest.approx(1 / 400.0)
    assert after[OUT_PHI] == pytest.approx(np.arcsin(0.1))
    assert np.all(after[:8] == 0.0) and after[OUT_DPHI] == 0.0 and after[OUT_DKAPPA] == 0.0
    before = _at(tr.array, -10.0)
    assert np.all(before == 0.0)
    # tapered irregularity reaches zero at both ends (no jump into the ideal track)
    assert np.all(np.abs(tr.rails[:, [0, -1]]) < 1e-12)
    inside = tr.at(250.0)
    assert np.any(inside[:4] != 0.0)


def test_r400_track_gives_thesis_cant_deficiency():
    tr = build_track("r400_curve")
    out = tr.at(300.0)
    v = 92 / 3.6
    a = lateral_acceleration(v, out[OUT_KAPPA], out[OUT_PHI])
    assert a == pytest.approx(9.81 * cant_deficiency(v, 400, 0.150) / 1.5, rel=0.03)
    mid = tr.at(110.0)                                         # middle of the transition
    assert mid[OUT_KAPPA] == pytest.approx(0.5 / 400.0)
    assert mid[OUT_DKAPPA] == pytest.approx(1 / (400 * 120))


def test_seed_determinism_of_built_track(qn1):
    again = build_track("qn1")
    assert np.array_equal(qn1.array, again.array)
    other = build_track("qn1", seed=2)
    assert other.seed == 2 and not np.allclose(qn1.array, other.array)
    assert np.array_equal(other.array, build_track("qn1", seed=2).array)


def test_built_qn_tracks_hit_band_targets(qn1):
    qn2 = build_track("qn2")
    for tr, sy, sz in ((qn1, 1.0e-3, 1.4e-3), (qn2, 1.1e-3, 1.7e-3)):
        sl = slice(200, -200)                                    # away from the 20 m tapers
        align = 0.5 * (tr.rails[0] + tr.rails[1])[sl]
        level = 0.5 * (tr.rails[2] + tr.rails[3])[sl]
        assert band_std(align, tr.ds, 3, 25) == pytest.approx(sy, rel=0.05)
        assert band_std(level, tr.ds, 3, 25) == pytest.approx(sz, rel=0.05)


def test_kick_in_track():
    tr = build_track("tangent_kick")
    assert tr.at(30.0)[OUT_YL] == pytest.approx(0.010)
    assert tr.at(30.0)[1] == pytest.approx(0.010)             # both rails: pure alignment
    assert tr.at(50.0)[OUT_YL] == 0.0 and tr.at(30.0)[OUT_ZR] == 0.0


BASE = {"design": {"sections": [{"kind": "tangent", "length": 500.0}]}}


@pytest.mark.parametrize("patch, match", [
    ({"ds": 2.0}, r"ds = 2.0 .*\[0.01, 1\] m"),
    ({"irregularities": {"quality": "QN3", "speed_band": "80-120"}}, r"quality = 'QN3'"),
    ({"irregularities": {"quality": "QN1", "speed_band": "100"}}, r"speed_band = '100'"),
    ({"irregularities": {"quality": "QN1", "speed_band": "0-80", "seed": -1}}, r"seed = -1"),
    ({"irregularities": {"quality": "QN1", "speed_band": "0-80", "wavelength_min": 0.5}},
     r"wavelength_min = 0.5"),
    ({"irregularities": {"quality": "QN1", "speed_band": "0-80", "start": 450.0}},
     r"span .* 50 m"),
    ({"irregularities": {"quality": "QN1", "speed_band": "0-80", "sigma": {"level": 0.1}}},
     r"sigma.level = 0.1"),
    ({"irregularities": {"quality": "QN1", "speed_band": "0-80", "colour": 1}},
     r"unknown keys \['colour'\]"),
    ({"kicks": [{"position": 20.0, "length": 20.0, "amplitude": 0.5}]}, r"amplitude = 0.5"),
    ({"kicks": [{"position": 490.0, "length": 20.0, "amplitude": 0.01}]}, r"position = 490"),
    ({"trakc": 1}, r"unknown keys \['trakc'\]"),
])
def test_bad_config_values_raise_before_building(patch, match):
    with pytest.raises(ConfigError, match=match):
        build_track({**BASE, **patch})


def test_plot_track_writes_png(tmp_path, qn1):
    from wagon_env.track.plot import plot_track

    path = plot_track(qn1, tmp_path / "qn1.png")
    assert path.exists() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("name", ["qn1", "r400_curve_qn1"])
def test_track_values_at_equals_track_at_bit_for_bit(name):
    """The kernel's lookup writes exactly track_at's values (design everywhere, rails when
    asked) and leaves the slopes it does not compute untouched."""
    from wagon_env.track.track import OUT_DZR, OUT_YL, track_values_at

    tr = build_track(name)
    arr = tr.array
    s_end = arr[HDR_S0] + (arr[HDR_N] - 1) * arr[HDR_DS]
    inside = np.random.default_rng(3).uniform(arr[HDR_S0], s_end, 200)
    for s in (-3.0, 0.0, 0.1, tr.s[1000], s_end - 0.01, s_end, s_end + 5.0, *inside):
        ref = _at(arr, s)
        for rails in (True, False):
            out = np.full(N_OUT, 7.0)
            track_values_at(arr, s, out, rails)
            written = [OUT_KAPPA, OUT_PHI, OUT_DPHI, OUT_DKAPPA]
            if rails:
                written += list(range(OUT_YL, OUT_ZR + 1))
            np.testing.assert_array_equal(out[written], ref[written])
            untouched = [k for k in range(N_OUT) if k not in written]
            assert np.all(out[untouched] == 7.0)
    assert OUT_DZR == OUT_DYL + 3
