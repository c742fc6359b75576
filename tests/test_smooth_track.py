"""The smooth-track check of the checkpoint selection (agents/smooth_track.py) and the
fixed-speed runs of the controlled ramp it uses."""

from __future__ import annotations

import numpy as np
import pytest

from agents import smooth_track
from agents.controllers import PassivePolicy
from agents.select_checkpoint import best_checkpoint
from wagon_env.analysis.controlled_ramp import SURVIVAL_AMPLITUDE, controlled_ramp

INF = float("inf")


def test_fixed_speed_runs_restart_from_rest_with_the_kick() -> None:
    both = controlled_ramp(PassivePolicy(), "laden_120", hold=3.0, speeds_kmh=[160.0, 80.0],
                           restart=True)
    alone = controlled_ramp(PassivePolicy(), "laden_120", hold=3.0, speeds_kmh=[80.0])
    held = controlled_ramp(PassivePolicy(), "laden_120", hold=3.0, speeds_kmh=[160.0, 80.0])
    np.testing.assert_allclose(both["speed"] * 3.6, [160.0, 80.0])
    assert both["amplitude"][0] > 2.0e-3                       # hunting at 160 km/h
    assert both["amplitude"][1] == alone["amplitude"][0]       # 80 km/h from rest: one build
    assert held["amplitude"][1] != both["amplitude"][1]        # held: the state of 160 km/h
    with pytest.raises(ValueError, match="speeds_kmh"):
        controlled_ramp(PassivePolicy(), "laden_120", speeds_kmh=[80.0, -10.0])


def test_verdict_bounds_by_passive_and_the_survival_amplitude() -> None:
    speeds = (60.0, 80.0, 100.0)
    passive = {"a": np.array([0.0, 0.0, 5e-3]), "b": np.array([INF, 0.0, 0.0])}
    ok = {"a": np.array([SURVIVAL_AMPLITUDE, 1e-4, 4e-3]), "b": np.array([9e-3, 0.0, 0.0])}
    v = smooth_track.verdict(ok, passive, speeds)
    assert v == {"passed": True, "excess": 0.0, "worst": ""}
    cycle = {**ok, "b": np.array([0.0, 1.4e-3, 0.0])}          # a limit cycle of its own
    v = smooth_track.verdict(cycle, passive, speeds)
    assert not v["passed"] and v["worst"] == "b@80"
    assert v["excess"] == pytest.approx(1.4e-3 - SURVIVAL_AMPLITUDE)
    worse = {**ok, "a": np.array([0.0, 0.0, 6e-3])}            # above passive's hunting
    assert smooth_track.verdict(worse, passive, speeds)["worst"] == "a@100"
    stop = {**ok, "a": np.array([INF, 0.0, 0.0])}              # a stop of its own fails
    assert smooth_track.verdict(stop, passive, speeds)["excess"] == INF


def test_selection_prefers_safe_rows_that_pass_the_smooth_check() -> None:
    rows = [{"steps": 1, "score": 0.3, "safe": True, "smooth": False},
            {"steps": 2, "score": 0.5, "safe": True, "smooth": True},
            {"steps": 3, "score": 0.2, "safe": False, "smooth": True}]
    assert best_checkpoint(rows, require_safe=True)["steps"] == 2
    assert best_checkpoint(rows)["steps"] == 3
    assert best_checkpoint(rows[:1], require_safe=True)["steps"] == 1  # none passes: all


def test_smooth_loads_reach_the_check_and_are_checked(monkeypatch, tmp_path) -> None:
    from agents import select_checkpoint as sc
    from agents import smooth_track

    seen = []

    def fake(policy, env_kwargs=None, loads=smooth_track.LOADS, speeds_kmh=None):
        seen.append(tuple(loads))
        return {name: np.zeros(3) for name in loads}

    monkeypatch.setattr(smooth_track, "amplitudes", fake)
    monkeypatch.setattr(smooth_track, "passive_amplitudes",
                        lambda env_kwargs=None, loads=smooth_track.LOADS, speeds_kmh=None:
                        {name: np.zeros(3) for name in loads})
    monkeypatch.setattr(sc, "load_policy", lambda path: None)
    rows = [{"steps": 1, "path": "a"}]
    laden = ("laden_120_kx2ky2_low", "laden_120_kx2ky2_high")
    sc.add_smooth_check(rows, {}, laden)
    assert seen == [laden] and rows[0]["smooth"]
    with pytest.raises(SystemExit, match="--smooth-loads needs --smooth-check"):
        sc.main([str(tmp_path), "--smooth-loads", *laden])
    # the CLI's error naming the scenario, before any run
    assert sc.main([str(tmp_path), "--smooth-check", "--smooth-loads",
                    "heavy_120_kx2ky2_low"]) == 2
