"""The evaluation's tasks on an executor (agents/tasks.py), seed groups, the targets table and
the one-command regeneration (agents/results.py), on short episodes."""

from __future__ import annotations

import csv
import math
import pickle

import numpy as np
import pytest

from agents import targets as tg
from agents.evaluate import episode_tasks, evaluate
from agents.policy_specs import policy_members
from agents.scenarios import parse_scenario
from agents.stats import paired_ratio_ci
from agents.tasks import TaskStore, run_tasks
from wagon_env.executor import make_executor
from wagon_env.store import StoreWarning

SHORT = {"episode": {"duration": 0.6}}
RAMP = {"step_kmh": 60.0, "hold": 0.6, "v_start_kmh": 160.0, "v_stop_kmh": 100.0,
        "twin_start_kmh": 140.0}


def _numbers(rows):
    """Every float of the rows (means, CIs, critical speeds, per-episode metrics)."""
    out = []
    for r in rows:
        out += [v for v in r.values() if isinstance(v, float)]
        out += [v for e in r["episodes"] for v in e.values() if isinstance(v, float)]
    return np.array(out)


def test_local_process_pool_gives_bit_identical_rows() -> None:
    kw = dict(episodes=2, env_kwargs=SHORT, ramp=RAMP)
    policies = ["passive", "skyhook", "group=viscous,kbps"]
    serial = evaluate(policies, ["test_100_kx3ky3_low"], **kw)
    ex = make_executor("local", workers=2)
    pooled = evaluate(policies, ["test_100_kx3ky3_low"], executor=ex, **kw)
    a, b = _numbers(serial), _numbers(pooled)
    assert a.size > 50 and np.array_equal(a, b, equal_nan=True)
    assert [r["policy"] for r in pooled] == ["passive", "skyhook", "group"]


def test_seed_group_pools_its_seeds_and_keeps_each_seeds_means() -> None:
    rows = evaluate(["viscous", "group=viscous,skyhook"], ["test_100_kx3ky3_low"],
                    episodes=2, env_kwargs=SHORT, ramp=RAMP)
    single, group = rows
    assert len(group["episodes"]) == 4 and [m["spec"] for m in group["members"]] == [
        "viscous", "skyhook"]
    # the viscous member's episodes are the viscous row's: the same tasks
    first = group["members"][0]["summary"]
    assert first["rms_carbody_lat_acc"] == single["rms_carbody_lat_acc"]
    pooled = np.mean([e["rms_carbody_lat_acc"] for e in group["episodes"]])
    assert group["rms_carbody_lat_acc"] == pytest.approx(pooled)
    crit = [m["critical_speed"] for m in group["members"] if math.isfinite(m["critical_speed"])]
    if crit:
        assert group["critical_speed"] == min(crit)
    assert group["stable_to_top"] == all(m["stable_to_top"] for m in group["members"])
    with pytest.raises(ValueError, match="seed group"):
        policy_members("g=,")


def test_identical_tasks_run_once_and_a_store_survives_a_stop(tmp_path) -> None:
    preset, options = parse_scenario("test_100_kx3ky3_low")
    tasks = episode_tasks("passive", preset, options, SHORT, 2)
    store = TaskStore(tmp_path / "tasks.pkl")
    lines: list[str] = []
    first = run_tasks([*tasks, tasks[0]], store=store, log=lines.append)
    assert first[0] == first[2] and "2 tasks run" in lines[0]
    # a stop in the middle of writing a record: the whole records before it count
    data = (tmp_path / "tasks.pkl").read_bytes()
    (tmp_path / "tasks.pkl").write_bytes(data + pickle.dumps((tasks[0], {}))[:7])
    with pytest.warns(StoreWarning, match="moved aside"):  # the damaged copy is kept
        again = TaskStore(tmp_path / "tasks.pkl", resume=True)
    assert {t for t, _ in again.done} == set(tasks)
    lines.clear()
    assert repr(run_tasks(tasks, store=again, log=lines.append)) == repr(first[:2])
    assert "0 tasks run (2 reused)" in lines[0]
    assert TaskStore(tmp_path / "tasks.pkl").done == {}  # no resume: a fresh store


def test_paired_ratio_ci() -> None:
    x, y = [1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0]
    assert paired_ratio_ci(x, y) == (-0.5, -0.5, -0.5)  # every pair halved
    change, low, high = paired_ratio_ci([1.0, 3.0, 2.0, 5.0], y)
    assert low <= change <= high and change == pytest.approx(11 / 20 - 1)
    assert all(math.isnan(v) for v in paired_ratio_ci([1.0], [0.0]))
    with pytest.raises(ValueError, match="lengths"):
        paired_ratio_ci([1.0], [1.0, 2.0])


def _row(policy, scenario, acc, yq, stops=0, n=6, filtered=None):
    """A row whose band-limited acceleration is ``filtered`` (default: ``acc``)."""
    f = acc if filtered is None else filtered
    eps = [{"episode": i, "rms_carbody_lat_acc": acc * (1 + 0.01 * i),
            "rms_carbody_lat_acc_filtered": f * (1 + 0.01 * i), "p99_sumY": 1e4,
            "max_Y_over_Q": yq, "termination_reason": "wheel_lift" if i < stops else ""}
           for i in range(n)]
    return {"policy": policy, "scenario": scenario, "episodes": eps}


def test_targets_against_passive() -> None:
    rows = [_row("passive", "laden_120_kx3ky3_low", 0.75, 0.2),
            _row("passive", "empty_100_kx3ky3_low", 0.65, 0.5),
            _row("gen", "laden_120_kx3ky3_low", 0.25, 0.2),     # -67 %: met
            _row("gen", "empty_100_kx3ky3_low", 0.60, 0.9, stops=1)]  # Y/Q and a stop
    laden, empty = tg.targets(rows)
    assert laden["rms_carbody_lat_acc_change"] == pytest.approx(0.25 / 0.75 - 1)
    assert laden["special_met"] and laden["all_met"]
    assert empty["rms_carbody_lat_acc_no_worse"] and empty["special_met"]  # better: -8 %
    assert not empty["max_Y_over_Q_no_worse"] and not empty["terminations_no_worse"]
    assert not empty["all_met"]
    close = tg.check(_row("gen", "laden_120_kx3ky3_low", 0.35, 0.2), rows[0])
    assert not close["special_met"]  # -53 % misses the -60 % target


def test_laden_target_is_judged_on_the_band_limited_acceleration() -> None:
    passive = _row("passive", "laden_120_kx3ky3_low", 0.75, 0.2)
    # -67 % unfiltered but only -40 % in the EN 14363 band: not met, both reported
    low_band = tg.check(_row("gen", "laden_120_kx3ky3_low", 0.25, 0.2, filtered=0.45), passive)
    assert not low_band["special_met"]
    assert low_band["rms_carbody_lat_acc_change"] == pytest.approx(0.25 / 0.75 - 1)
    assert low_band["rms_carbody_lat_acc_filtered_change"] == pytest.approx(0.45 / 0.75 - 1)
    assert "unfiltered -67%" in low_band["special_target"]
    # the reverse: -40 % unfiltered, -67 % filtered: met
    assert tg.check(_row("gen", "laden_120_kx3ky3_low", 0.45, 0.2, filtered=0.25),
                    passive)["special_met"]
    # a mean of -60 % whose interval reaches above -55 %: not met
    spread = _row("gen", "laden_120_kx3ky3_low", 0.3, 0.2)
    for i, e in enumerate(spread["episodes"]):
        e["rms_carbody_lat_acc_filtered"] = 0.75 * (1 + 0.01 * i) * (0.2 if i % 2 else 0.6)
    wide = tg.check(spread, passive)
    assert wide["rms_carbody_lat_acc_filtered_change"] <= -0.6
    assert wide["rms_carbody_lat_acc_filtered_change_ci_high"] >= -0.55
    assert not wide["special_met"]
    # not recorded (NaN): not met, shown as n/a
    nan = _row("gen", "laden_120_kx3ky3_low", 0.25, 0.2, filtered=float("nan"))
    missing = tg.check(nan, passive)
    assert not missing["special_met"] and not missing["all_met"]
    assert tg._pct(missing, "rms_carbody_lat_acc_filtered") == "n/a (not recorded)"


def test_results_command_writes_every_stage(tmp_path) -> None:
    from agents.results import main

    out = tmp_path / "results"
    rc = main(["--out", str(out), "--store", str(tmp_path / "tasks.pkl"), "--policies",
               "passive", "viscous", "--seeds", "viscous", "skyhook", "--scenarios",
               "test_100_kx3ky3_low", "--episodes", "1", "--duration", "0.4",
               "--ramp-step", "80", "--ramp-hold", "0.4", "--robustness-policy", "viscous",
               "--robustness-episodes", "1", "--conditions", "nominal", "latency_10ms",
               "--sweep-episodes", "1", "--stages", "sweep", "evaluation", "robustness",
               "--workers", "1", "--no-progress"])
    assert rc == 0
    for name in ("passive_sweep.csv", "viscous_best.yml", "evaluation.csv", "evaluation.md",
                 "evaluation_episodes.csv", "seeds.csv", "seeds.md", "targets.md",
                 "robustness.csv", "summary.md", "RUN.md"):
        assert (out / name).stat().st_size > 0, name
    with open(out / "evaluation_episodes.csv", newline="") as f:
        eps = list(csv.DictReader(f))
    assert [(e["policy"], e["member"]) for e in eps] == [
        ("passive", "passive"), ("viscous", "viscous"), ("reference_seeds", "viscous"),
        ("reference_seeds", "skyhook")]
    assert eps[1]["rms_carbody_lat_acc"] == eps[2]["rms_carbody_lat_acc"]
    targets = (out / "targets.md").read_text()
    assert "| reference_seeds | test_100_kx3ky3_low |" in targets
    run_md = (out / "RUN.md").read_text()
    assert "evaluate: " in run_md and "total: " in run_md


def test_a_model_runs_on_its_training_presets_observation_and_period(tmp_path) -> None:
    import shutil

    from agents.policy_specs import REFERENCE_MODEL, policy_env_overrides, policy_name

    run = tmp_path / "run"
    run.mkdir()
    for name in ("model.zip", "vecnormalize.pkl"):
        shutil.copy(REFERENCE_MODEL.with_name(name), run / name)
    (run / "config.yml").write_text("algo: ppo\npreset: laden_120\n"
                                    "env_kwargs: {control_period: 0.02}\n")
    over = policy_env_overrides(str(run / "model.zip"))
    assert over == {"observation": "sensors", "control_period": 0.02, "damper_mode": "active"}
    assert policy_name(str(run / "model.zip")) == "run"
    assert policy_name(str(REFERENCE_MODEL)) == "reference"
    (run / "config.yml").write_text("algo: ppo\npreset: no_such_preset\n")
    with pytest.raises(ValueError, match="no_such_preset"):
        policy_env_overrides(str(run / "model.zip"))
    (run / "config.yml").unlink()  # no run config: the statistics' size names the set
    shipped = policy_env_overrides("reference")["observation"]  # from its config.yml
    assert policy_env_overrides(str(run / "model.zip")) == {"observation": shipped}
