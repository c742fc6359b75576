"""Checkpoint score curves over seeds (agents.checkpoint_curves)."""

from __future__ import annotations

import pytest

from agents.checkpoint_curves import main, read_scores


def _scores(path, values, chosen):
    rows = ["steps,score,safe,chosen,laden/score,empty/score"]
    for i, v in enumerate(values):
        rows.append(f"{(i + 1) * 250000},{v},True,{i == chosen},{v - 0.1},{v + 0.1}")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(rows) + "\n")
    return path


def test_curves_of_several_seeds_are_drawn_and_bad_files_named(tmp_path) -> None:
    a = _scores(tmp_path / "s0" / "scores.csv", [0.9, 0.7, 0.6], 2)
    b = _scores(tmp_path / "s1" / "scores.csv", [0.95, 0.8, 0.65, 0.62], 3)
    png = tmp_path / "curves.png"
    assert main([str(a), str(b), "--png", str(png)]) == 0
    assert png.stat().st_size > 10_000
    assert [r["steps"] for r in read_scores(b)] == ["250000", "500000", "750000", "1000000"]
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n1,2\n")
    with pytest.raises(ValueError, match="bad.csv: not a select_checkpoint --csv file"):
        read_scores(bad)
    assert main([str(a), str(b), "--png", str(png), "--labels", "only one"]) == 2


def test_select_checkpoint_checks_its_csv_path_before_scoring(tmp_path, capsys) -> None:
    from agents.select_checkpoint import main as select_main

    blocker = tmp_path / "file"
    blocker.write_text("x")
    # the run folder does not even exist: the output check comes first
    assert select_main([str(tmp_path / "no_run"), "--csv", str(blocker / "scores.csv")]) == 2
    assert "--csv" in capsys.readouterr().err


def test_a_validation_scenario_can_run_under_a_robustness_condition(tmp_path) -> None:
    """``SCENARIO@CONDITION``: the scenario with that condition's realism block; an unknown
    condition is named before any checkpoint runs."""
    import shutil

    from agents.policy_specs import REFERENCE_MODEL
    from agents.select_checkpoint import condition_of, score_checkpoints

    assert condition_of("empty_100_kx3ky3_low") == ("empty_100_kx3ky3_low", {})
    assert condition_of("empty_100_kx3ky3_low@latency_20ms") == ("empty_100_kx3ky3_low",
                                                                 {"latency": 0.02})
    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    shutil.copy(REFERENCE_MODEL, run / "checkpoints" / "rl_model_100_steps.zip")
    shutil.copy(REFERENCE_MODEL.with_name("vecnormalize.pkl"),
                run / "checkpoints" / "rl_model_vecnormalize_100_steps.pkl")
    shutil.copy(REFERENCE_MODEL.with_name("config.yml"), run / "config.yml")
    with pytest.raises(ValueError, match="condition 'latency_30ms' is not one of nominal"):
        score_checkpoints(run, ["empty_100_kx3ky3_low", "empty_100_kx3ky3_low@latency_30ms"])
    # the condition reaches the env: 20 ms of latency changes what the policy does
    (row,) = score_checkpoints(run, ["empty_100_kx3ky3_low",
                                     "empty_100_kx3ky3_low@latency_20ms"], episodes=1)
    plain = row["empty_100_kx3ky3_low/rms_carbody_lat_acc"]
    late = row["empty_100_kx3ky3_low@latency_20ms/rms_carbody_lat_acc"]
    assert plain > 0.0 and late > 0.0 and plain != late


def test_smooth_check_failures_are_marked_in_the_legend(tmp_path, monkeypatch) -> None:
    import matplotlib.axes

    path = tmp_path / "s0" / "scores.csv"
    path.parent.mkdir()
    path.write_text("steps,score,safe,chosen,smooth,laden/score\n"
                    "250000,0.7,True,False,False,0.6\n500000,0.6,True,True,True,0.5\n")
    labels: list[str] = []
    original = matplotlib.axes.Axes.legend

    def legend(self, *args, **kwargs):
        labels.extend(h.get_label() for h in self.get_legend_handles_labels()[0])
        return original(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "legend", legend)
    assert main([str(path), "--png", str(tmp_path / "c.png"), "--title", "stage 3"]) == 0
    assert "fails the smooth-track check" in labels
