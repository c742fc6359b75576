"""Curving quantities per output sample (wagon_env.sim.curving): sign conventions on
synthetic rows, and the quasi-static R400 study (analysis.curving) reproduced on one run."""

from __future__ import annotations

import numpy as np
import pytest

from wagon_env.sim import curving as C
from wagon_env.sim.outputs import FIELDS, N_OUT
from wagon_env.track.track import build_track

A = 4.5  # m, half the wheelbase of the Kbps


def _rows(n: int = 3, **blocks: list[float]) -> np.ndarray:
    data = np.zeros((n, N_OUT))
    for name, values in blocks.items():
        i, k, _ = FIELDS[name]
        data[:, i:i + k] = values
    return data


def test_outer_side_guiding_force_and_sum_y_follow_the_curvature() -> None:
    # the leading wheelset pushes the right rail outward (-y): a left curve's flanging
    rows = _rows(Y=[1e3, -30e3, -2e3, -8e3], Q=[100e3, 120e3, 100e3, 120e3])
    left = C.guiding_force(rows, 1 / 400)
    np.testing.assert_allclose(left, 30e3)
    np.testing.assert_array_equal(C.outer_sides(1 / 400, rows), 1)
    # the same forces in a right curve: outer = left wheel, +1 kN pushes it outward (+y)
    np.testing.assert_allclose(C.guiding_force(rows, -1 / 400), 1e3)
    np.testing.assert_array_equal(C.outer_sides(-1 / 400, rows), 0)
    # tangent: the flanging wheel (larger outward Y) of the leading wheelset
    np.testing.assert_array_equal(C.outer_sides(0.0, rows), 1)
    np.testing.assert_array_equal(C.outer_sides(0.0, rows, leading=1), 1)
    back = _rows(Y=[1e3, -30e3, 9e3, -2e3])  # wheelset 2 leads (negative speed), flanges left
    np.testing.assert_array_equal(C.outer_sides(0.0, back, leading=1), 0)
    np.testing.assert_allclose(C.guiding_force(back, 0.0, leading=1), 9e3)
    np.testing.assert_allclose(C.sum_y(rows, 1 / 400), [[29e3, 10e3]] * 3)
    np.testing.assert_allclose(C.sum_y(rows, -1 / 400), [[-29e3, -10e3]] * 3)
    np.testing.assert_allclose(C.y_over_q(rows)[0], [0.01, 0.25, -0.02, 8 / 120])


def test_radial_ratio_is_one_when_radial_and_zero_when_parallel_to_the_carbody() -> None:
    k = 1 / 400
    kap_ws = np.array([[k, k]])
    radial = _rows(1, ws_yaw=[0.0, 0.0], cb_yaw=[0.0])
    np.testing.assert_allclose(C.radial_ratio(radial, k, kap_ws, A), [[1.0, 1.0]])
    # wheelsets parallel to the carbody: track-frame yaw -x_w kappa (leading -a/R)
    parallel = _rows(1, ws_yaw=[-A * k, A * k], cb_yaw=[0.0])
    np.testing.assert_allclose(C.radial_ratio(parallel, k, kap_ws, A), [[0.0, 0.0]],
                               atol=1e-12)
    # a carbody yaw moves both frames alike: ratio unchanged
    turned = _rows(1, ws_yaw=[1e-3, 1e-3], cb_yaw=[1e-3])
    np.testing.assert_allclose(C.radial_ratio(turned, k, kap_ws, A), [[1.0, 1.0]])
    assert np.isnan(C.radial_ratio(radial, 0.0, np.zeros((1, 2)), A)).all()


def test_curvatures_at_carbody_and_wheelsets() -> None:
    track = build_track("r400_curve")  # transition 50-170 m, curve from 170 m
    kap = C.curvatures(track.array, np.array([0.0, 110.0, 300.0]), A)
    np.testing.assert_allclose(kap[0], [0.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(kap[1], np.array([60.0, 64.5, 55.5]) / 120 / 400)
    np.testing.assert_allclose(kap[2], 1 / 400)


@pytest.fixture(scope="module")
def r400():
    """The thesis R400 case of the validation study (golden.CURVE: laden, 92 km/h, mu 0.4,
    150 mm cant, 100 mm cant deficiency, 120 m transition, ideal track)."""
    from wagon_env.analysis import curving, golden

    run = curving.run_curve(golden.CURVE)
    assert not run.summary.failure
    return run, build_track(golden.CURVE.track)


def test_curving_quantities_reproduce_the_r400_study(r400) -> None:
    """Same run: the study's curve averages (energy dissipation per wheel, Y of the outer
    wheels, radial ratio from the box displacements) against the per-sample functions
    averaged over the same window, within 2 %."""
    from wagon_env.analysis.curving import SETTLE

    run, track = r400
    res, geo, summ = run.result, run.geometry, run.summary
    q = C.curving_quantities(res.data, track.array, A)
    s = res["distance"]
    m = (s >= geo.curve_start + SETTLE) & (s <= geo.end)
    assert m.sum() > 100
    np.testing.assert_allclose(q.wear[m].mean(axis=0), summ.e_diss, rtol=0.02)
    assert (q.outer[m] == summ.outer).all()
    assert q.guiding_force[m].mean() == pytest.approx(-summ.Y[summ.outer], rel=0.02)
    # radial ratio from the yaw angles (Eq. 82 as an angle) vs from the box strokes
    np.testing.assert_allclose(np.nanmean(q.radial_ratio[m], axis=0), summ.radial_ratio,
                               rtol=0.02)
    np.testing.assert_allclose(q.ws_yaw[m].mean(axis=0), summ.ws_yaw, rtol=0.02, atol=2e-6)
    assert q.radial_yaw[m].mean() == pytest.approx(A / 400, rel=1e-9)
    # left curve: the leading wheelset's sum Y pushes outward, Y/Q of the outer wheel > 0
    assert q.sum_y[m, 0].mean() > 0 and q.y_over_q[m, 1].mean() > 0


def test_wear_number_is_non_negative_and_normalised_by_the_r400_reference(r400) -> None:
    run, track = r400
    q = C.curving_quantities(run.result.data, track.array, A)
    assert q.wear.min() >= 0.0  # dissipation: creep forces oppose the creepages
    s = run.result["distance"]
    m = s >= run.geometry.curve_start + 30.0
    lead_outer = q.wear[m, 2 * q.leading + 1].mean()
    # the reference is this case's leading-outer-wheel T*gamma: a model change that moves
    # it by more than 3 % must restate WEAR_REFERENCE (and its docs); inner wheels far below
    assert lead_outer / C.WEAR_REFERENCE == pytest.approx(1.0, abs=0.03)
    assert q.wear[m, 0].mean() / C.WEAR_REFERENCE < 0.5
