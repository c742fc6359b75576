"""The benchmark statistics (agents/benchmark_stats.py) against independent references and
the resumable benchmark campaign (agents/benchmark.py) at a tiny budget."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import stats

from agents import benchmark as bm
from agents.benchmark_stats import iqm, mean, performance_profile, stratified_bootstrap_ci


def test_iqm_is_the_25_percent_trimmed_mean() -> None:
    assert iqm(np.arange(1.0, 9.0).reshape(4, 2)) == pytest.approx(4.5)  # mean of 3..6
    x = np.random.default_rng(1).normal(size=(5, 7))
    assert iqm(x) == pytest.approx(stats.trim_mean(x.ravel(), 0.25))
    stack = np.stack([x, x + 1.0])  # a stack of (runs, tasks) arrays: one IQM each
    assert iqm(stack) == pytest.approx([iqm(x), iqm(x) + 1.0])
    # robust to one outlier where the mean is not
    y = np.ones((4, 3))
    y[0, 0] = 1e6
    assert iqm(y) == 1.0


def test_bootstrap_matches_scipy_on_one_task_and_stratifies_tasks() -> None:
    x = np.random.default_rng(2).normal(3.0, 1.0, size=(40, 1))
    val, lo, hi = stratified_bootstrap_ci(x, mean, reps=2000)
    ref = stats.bootstrap((x[:, 0],), np.mean, n_resamples=2000, method="percentile",
                          confidence_level=0.95, random_state=3).confidence_interval
    width = ref.high - ref.low
    assert val == pytest.approx(x.mean())
    assert lo == pytest.approx(ref.low, abs=0.05 * width)
    assert hi == pytest.approx(ref.high, abs=0.05 * width)
    # two tasks of different levels: resampling within each keeps one of each per run, so
    # the mean's interval is narrower than the pooled (unstratified) bootstrap's
    two = np.column_stack([np.full(6, 0.0) + np.linspace(-0.1, 0.1, 6),
                           np.full(6, 10.0) + np.linspace(-0.1, 0.1, 6)])
    _, slo, shi = stratified_bootstrap_ci(two, mean, reps=2000)
    pooled = stats.bootstrap((two.ravel(),), np.mean, n_resamples=2000, method="percentile",
                             random_state=0).confidence_interval
    assert shi - slo < 0.2 * (pooled.high - pooled.low)
    assert slo <= 5.0 <= shi
    # constant scores: a point interval
    assert stratified_bootstrap_ci(np.full((3, 2), 0.4)) == (0.4, 0.4, 0.4)


def test_performance_profile_is_the_score_distribution() -> None:
    x = np.array([[0.1, 0.5], [0.3, 0.7]])
    frac, lo, hi = performance_profile(x, [0.0, 0.2, 0.6, 1.0], reps=500)
    assert frac.tolist() == [1.0, 0.75, 0.25, 0.0]
    assert np.all(lo <= frac) and np.all(frac <= hi)
    assert lo[0] == hi[0] == 1.0 and lo[-1] == hi[-1] == 0.0
    with pytest.raises(ValueError, match="runs, tasks"):
        performance_profile(np.array([1.0]), [0.0])


def test_budget_parsing() -> None:
    assert [bm.parse_budget(t) for t in ("1e6", "5M", "200k", "4096")] == [
        1_000_000, 5_000_000, 200_000, 4096]
    assert bm.budget_label(5_000_000) == "5M" and bm.budget_label(4096) == "4096"
    for bad in ("abc", "0", "1.5"):
        with pytest.raises(ValueError, match="budget"):
            bm.parse_budget(bad)


def test_a_budget_must_be_whole_vector_steps(tmp_path) -> None:
    with pytest.raises(ValueError, match="not a multiple of its n_envs = 4"):
        bm.Campaign(tmp_path, ["ppo"], [258], [0], n_envs=4)
    with pytest.raises(ValueError, match="unknown algo"):
        bm.Campaign(tmp_path, ["dqn"], [256], [0])


def _campaign(out, seeds, budgets=(256,)) -> bm.Campaign:
    short = {"episode": {"duration": 0.4}}
    return bm.Campaign(out, ["ppo"], list(budgets), list(seeds), preset="test_100",
                       scenarios=["test_100_kx3ky3_low"], episodes=1,
                       curve_scenarios=["test_100_kx3ky3_low"], curve_episodes=1,
                       curve_points=2, n_envs=4, env_kwargs=short, eval_env_kwargs=short,
                       hyperparams={"ppo": {"n_steps": 32, "batch_size": 64, "n_epochs": 1}})


def test_campaign_trains_resumes_skips_and_reports(tmp_path) -> None:
    lines: list[str] = []
    camp = _campaign(tmp_path / "bench", [0])
    # seed 0 stopped after its first checkpoint: run it there, drop the later files
    camp.train_cell("ppo", 256, 0, lines.append)
    d0 = camp.cell_dir("ppo", 256, 0)
    (d0 / bm.TRAINED).unlink()
    for _, p in bm.checkpoints(d0)[1:]:
        p.unlink()
    assert [n for n, _ in bm.checkpoints(d0)] == [128]
    camp.run(lines.append)
    assert any("resuming at 128 steps" in ln for ln in lines)
    assert json.loads((d0 / bm.TRAINED).read_text())["steps"] == 256
    rows = list(camp.cells.rows().values())
    assert [int(r["seed"]) for r in rows] == [0]
    assert all(r["acc_filtered_passive"] not in ("", "nan") for r in rows)
    curve = list(camp.curves.rows().values())
    assert {int(r["steps"]) for r in curve} >= {128, 256}
    lines.clear()
    camp.run(lines.append)  # every cell done: skipped
    assert all("skipped" in ln for ln in lines) and len(lines) == 1
    # a report with planned but missing seeds names them
    wider = _campaign(tmp_path / "bench", [0, 1, 2])
    paths = bm.report(wider, tmp_path / "report", "python -m agents.benchmark run ...")
    md = (tmp_path / "report" / "benchmark.md").read_text()
    assert "| PPO | 256 | 1/3 |" in md
    assert ("**Partial: the benchmark's budgets are 1M, 5M; this campaign runs PPO at 256 "
            "(not 1M, 5M).") in md
    assert "Missing cells (algorithm, budget, seed): ppo 256 1, ppo 256 2." in md
    assert {p.name for p in paths} == {"benchmark.md", "benchmark_profiles.png",
                                       "benchmark_curves.png"}


def test_per_algorithm_budgets_plan_and_partial_note(tmp_path) -> None:
    camp = bm.Campaign(tmp_path, ["ppo", "sac"], [256, 1_000_000], [0, 1], n_envs=4,
                       algo_budgets={"sac": [256]})
    assert camp.budgets_of("ppo") == [256, 1_000_000] and camp.budgets_of("sac") == [256]
    assert camp.plan_groups() == [("ppo", 256), ("ppo", 1_000_000), ("sac", 256)]
    assert ("sac", 1_000_000, 0) not in camp.plan()
    assert bm.partial_note(camp) == (
        "**Partial: the benchmark's budgets are 1M, 5M; this campaign runs PPO at 256, 1M "
        "(not 5M); SAC at 256 (not 1M, 5M). A budget an algorithm lacks compares nothing "
        "there.**")
    full = bm.Campaign(tmp_path, ["ppo"], [1_000_000, 5_000_000], [0], n_envs=4)
    assert bm.partial_note(full) == ""
    with pytest.raises(ValueError, match="--algo-budgets: 'td3' is not one of --algos"):
        bm.Campaign(tmp_path, ["ppo"], [256], [0], n_envs=4, algo_budgets={"td3": [256]})
    with pytest.raises(ValueError, match="sac is not a multiple of its n_envs = 4"):
        bm.Campaign(tmp_path, ["ppo", "sac"], [256], [0], n_envs=4, algo_budgets={"sac": [258]})


def test_cli_per_algorithm_budgets_reach_the_reproduce_command(tmp_path) -> None:
    import argparse

    parser = argparse.ArgumentParser()
    bm.add_arguments(parser)
    args = parser.parse_args(["report", "--algos", "ppo,sac", "--budgets", "256,1e6",
                              "--algo-budgets", "sac=256", "--out", str(tmp_path)])
    camp = bm.campaign_from_args(args)
    assert camp.budgets_of("sac") == [256] and camp.budgets_of("ppo") == [256, 1_000_000]
    assert "--algo-budgets sac=256" in bm.command_line(args)
    args.algo_budgets = ["sac"]
    with pytest.raises(ValueError, match="--algo-budgets 'sac': expected algo=budget"):
        bm.campaign_from_args(args)


def _row(camp: bm.Campaign, algo: str, budget: int, seed: int, scenario: str, score: float,
         key: str | None = None) -> dict[str, object]:
    return {"key": key or camp.cell_key(algo, budget, seed, scenario), "algo": algo,
            "budget": budget, "seed": seed, "scenario": scenario, "episodes": 1,
            "score": score, "acc_filtered": 1.0, "acc_filtered_passive": 1.0, "acc": 1.0,
            "acc_passive": 1.0, "stopped": 0, "stopped_passive": 1, "train_steps": budget,
            "train_wall_s": 60.0, "model": "m.zip", "finished_utc": "2026-12-23T00:00:00Z"}


def test_report_reads_only_the_cells_of_its_own_inputs(tmp_path) -> None:
    """A row of the same (algo, budget, seed) trained with another config in the same store
    is not mixed into the table or the curves."""
    camp = bm.Campaign(tmp_path / "s", ["ppo", "sac"], [256], [0, 1], n_envs=4,
                       scenarios=["test_100_kx3ky3_low"], episodes=1,
                       curve_scenarios=["test_100_kx3ky3_low"], curve_episodes=1,
                       curve_points=2)
    sc = "test_100_kx3ky3_low"
    camp.cells.add([_row(camp, "ppo", 256, s, sc, 0.1 * (s + 1)) for s in (0, 1)]
                   + [_row(camp, "sac", 256, 0, sc, 0.5),
                      _row(camp, "sac", 256, 1, sc, -9.0, key="other-config-key")])
    camp.curves.add([{"key": camp.curve_key("ppo", 256, s, n), "algo": "ppo", "budget": 256,
                      "seed": s, "steps": n, "score": 1.0 - n / 1000, "scenarios": sc,
                      "episodes": 1} for s in (0, 1) for n in (128, 256)]
                    + [{"key": "other", "algo": "sac", "budget": 256, "seed": 0,
                        "steps": 128, "score": 5.0, "scenarios": sc, "episodes": 1}])
    paths = bm.report(camp, tmp_path / "r")
    md = (tmp_path / "r" / "benchmark.md").read_text()
    assert "| PPO | 256 | 2/2 |" in md and "| SAC | 256 | 1/2 | +0.500 [+0.500, +0.500]" in md
    assert "Missing cells (algorithm, budget, seed): sac 256 1." in md
    assert "-9.000" not in md
    assert set(bm._curve_scores(camp)) == {("ppo", 256)}
    assert {p.name for p in paths} >= {"benchmark_profiles.png", "benchmark_curves.png"}
    style = bm._styles([("ppo", 256), ("ppo", 1_000_000), ("sac", 256)])
    assert style[("ppo", 256)]["color"] == style[("ppo", 1_000_000)]["color"] != \
        style[("sac", 256)]["color"]
    assert style[("ppo", 256)]["ls"] == style[("sac", 256)]["ls"] != \
        style[("ppo", 1_000_000)]["ls"]


def test_profiles_zoom_near_passive_when_a_score_is_far_below(tmp_path) -> None:
    import matplotlib.image as mpimg

    near = {("ppo", 256): np.array([[0.1, 0.3], [0.2, 0.4]])}
    far = {**near, ("sac", 256): np.array([[-2.0, 0.05], [-1.0, 0.1]])}
    w_near = mpimg.imread(bm.plot_profiles(near, tmp_path / "near.png")).shape[1]
    w_far = mpimg.imread(bm.plot_profiles(far, tmp_path / "far.png")).shape[1]
    assert w_far > w_near  # the second (zoom) panel
