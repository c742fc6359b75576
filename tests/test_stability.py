"""Linear stability analysis (wagon_env.analysis.linearise / stability, ``wagon-env stability``)
checked against time integration of the full non-linear model."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from wagon_env.analysis.linearise import LinearModelBuilder
from wagon_env.analysis.stability import Mode, modes_of, stability_sweep
from wagon_env.sim import layout as L
from wagon_env.sim.simulator import Simulator

KMH = 1.0 / 3.6
#: the reference contact keeps the zero solution stable beyond 400 km/h (the largest speed the
#: model accepts), so the cross-check uses the high-conicity contact, unstable at ~230 km/h
HIGH_CONICITY = {"contact.combination": "s1002_bv50i30w_1431"}


@pytest.fixture(scope="module")
def builder() -> LinearModelBuilder:
    return LinearModelBuilder("kbps_empty", HIGH_CONICITY)


@pytest.fixture(scope="module")
def sweep(builder: LinearModelBuilder):
    return stability_sweep("kbps_empty", np.arange(150.0, 301.0, 10.0) * KMH, HIGH_CONICITY,
                           builder=builder)


def _nearest(modes: list[Mode], ref: Mode) -> Mode:
    same = [m for m in modes if m.name == ref.name] or modes
    return min(same, key=lambda m: abs(m.frequency - ref.frequency))


def _carbody_response(builder: LinearModelBuilder, speed: float, offset: float,
                      start: np.ndarray | None = None, duration: float = 8.0
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Carbody lateral displacement [m] after a lateral offset of the leading wheelset."""
    sim = Simulator("kbps_empty", speed=speed, track="tangent", overrides=HIGH_CONICITY,
                    record=False)
    sim.reset()
    x = (sim.state if start is None else start).copy()
    x[L.ws(0, L.WS_Y)] += offset
    sim.set_state(x)
    n = int(round(0.005 / sim.dt))
    y = np.empty(int(duration / 0.005))
    for k in range(y.size):
        sim.step(n)
        y[k] = sim.x[L.CB_Y] - builder.x0[L.CB_Y]
    return np.arange(1, y.size + 1) * 0.005, y


def _growth_and_frequency(t: np.ndarray, y: np.ndarray, t0: float = 3.0
                          ) -> tuple[float, float]:
    """Growth rate [1/s] (fit of the log of the positive peaks) and frequency [Hz] after
    ``t0`` (the well-damped modes have decayed by then)."""
    sel = t > t0
    tt, yy = t[sel], y[sel]
    peaks = [i for i in range(1, yy.size - 1) if yy[i] > yy[i - 1] and yy[i] >= yy[i + 1]
             and yy[i] > 0]
    tp, ap = tt[peaks], yy[peaks]
    return float(np.polyfit(tp, np.log(ap), 1)[0]), float(1.0 / np.mean(np.diff(tp)))


def test_sweep_finds_the_high_conicity_critical_speed(sweep) -> None:
    assert 180.0 * KMH < sweep.critical_speed < 280.0 * KMH
    assert sweep.critical_mode is not None and sweep.critical_mode.growth_rate > 0
    assert sweep.summary().startswith("linear critical speed: ")
    assert "km/h (mode carbody" in sweep.summary()
    # below the crossing every mode is damped (rigid-body modes excluded)
    below = [m for ms, v in zip(sweep.modes, sweep.speeds, strict=True)
             if v < sweep.critical_speed - 1e-6 for m in ms]
    assert max(m.growth_rate for m in below) < 0


def test_reference_wagon_stable_to_400_kmh() -> None:
    s = stability_sweep("kbps_empty", [200 * KMH, 400 * KMH])
    assert math.isnan(s.critical_speed)
    assert s.summary() == "linear critical speed: above 400 km/h"


@pytest.mark.parametrize("factor", [0.9, 1.1])
def test_eigenvalue_agrees_with_time_integration(builder, sweep, factor: float) -> None:
    """10 % below / above v_lin: a 0.1 mm lateral offset decays / grows in the non-linear
    model, at the frequency of the critical eigenvalue; in the small-amplitude limit (1 um
    from steady rolling) the growth rate matches the eigenvalue too."""
    speed = factor * sweep.critical_speed
    lin = _nearest(modes_of(builder.at(speed)), sweep.critical_mode)
    assert (lin.growth_rate < 0) == (factor < 1)
    t, y = _carbody_response(builder, speed, 1e-4)
    g, f = _growth_and_frequency(t, y)
    assert (g < 0) == (factor < 1)
    assert f == pytest.approx(lin.frequency, rel=0.10)
    # 0.1 mm already samples the amplitude-dependent conicity of the worn head: growth rates
    # differ by 20-50 %; at 1 um the model is linear
    t, y = _carbody_response(builder, speed, 1e-6, start=builder.at(speed).x_static)
    g, f = _growth_and_frequency(t, y)
    assert g == pytest.approx(lin.growth_rate, rel=0.10)
    assert f == pytest.approx(lin.frequency, rel=0.10)


def test_linearisation_is_at_rest_and_position_rows_are_velocities(builder) -> None:
    m = builder.at(100 * KMH)
    assert m.residual < 1e-2  # steady rolling (the state at rest leaves ~15 rad/s^2 of spin)
    np.testing.assert_allclose(m.A[:L.N_POS, L.V0:L.V0 + L.N_POS], np.eye(L.N_POS), atol=1e-6)
    assert m.B is None


def test_cli_writes_csv_figures_and_the_summary_line(tmp_path, capsys) -> None:
    from wagon_env.cli import main

    out = tmp_path / "stab"
    rc = main(["stability", "--config", "kbps_empty", "--speeds", "200:260:20", "--out",
               str(out), "--set", "contact.combination=s1002_bv50i30w_1431"])
    assert rc == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("linear critical speed: 2") and "(mode " in line
    with open(out / "stability.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {"speed_kmh", "mode", "frequency_hz", "damping_ratio", "dominant_states"} <= set(
        rows[0])
    assert {float(r["speed_kmh"]) for r in rows} == {200.0, 220.0, 240.0, 260.0}
    unstable = [r for r in rows if float(r["damping_ratio"]) < 0]
    assert unstable and all(float(r["speed_kmh"]) >= 240 for r in unstable)
    assert (out / "root_locus.png").stat().st_size > 1000
    assert (out / "damping.png").stat().st_size > 1000


@pytest.mark.parametrize("text", ["240:40:5", "40:240:0", "a:b:c", "0,100", "100:500:50"])
def test_bad_speed_list_is_an_error(text: str) -> None:
    from wagon_env.analysis.cli_stability import parse_speeds

    with pytest.raises(ValueError, match="--speeds"):
        parse_speeds(text)
