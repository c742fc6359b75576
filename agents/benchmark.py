"""Benchmark campaign over (algorithm, budget, seed) cells, resumable, with tables over seeds.

    python -m agents.benchmark run --algos ppo,sac,td3 --budgets 1e6,5e6 --seeds 5
    python -m agents.benchmark run --algos ppo --budgets 2e5 --seeds 3 --out runs/benchmark
    python -m agents.benchmark report --out runs/benchmark --report docs/results
    python -m agents.benchmark run --algos ppo,sac,td3 --budgets 65536,1e6 \
        --algo-budgets sac=65536 --algo-budgets td3=65536 --seeds 5

``--algo-budgets algo=b1,b2`` gives one algorithm its own budgets (default ``--budgets``).

Each cell trains ``agents.train.train(algo, seed=k, timesteps=budget)`` under
``<out>/<algo>_<budget>/seed<k>/`` (its config ``--config algo=path`` or
``configs/agents/<algo>.yml``), saving a checkpoint every ``budget / --curve-points`` env
steps; a stopped cell resumes from its last checkpoint (``--resume``, the steps still
missing), a trained cell (``trained.json``) is not trained again. Then:

* the learning curve: every checkpoint scored on the validation seeds by the checkpoint
  selection's score (``agents.metrics.target_score``: mean of the rms carbody lateral
  acceleration and max wheelset amplitude ratios to the passive wagon, 1 = passive, lower is
  better) on ``--curve-scenarios``; rows in ``<out>/curves.csv``;
* the evaluation: the final model and the passive wagon on the held-out episodes of
  ``--scenarios`` (``agents.evaluate``); the cell's score per scenario is the reduction of
  the rms carbody lateral acceleration in the EN 14363 band 0.4-10 Hz against passive,
  ``1 - policy / passive`` (0 = passive, higher is better), with the stopped episodes of
  both; rows in ``<out>/cells.csv``.

Both stores are ``wagon_env.store.ResultsStore`` tables (locked against concurrent writers,
every row kept, keyed by a hash of the cell's inputs): a cell whose rows are there is
skipped, so the campaign can be spread over sessions and machines sharing ``--out``.
``report`` (also run at the end of ``run``) writes ``benchmark.md``,
``benchmark_profiles.png`` and ``benchmark_curves.png`` under ``--report`` from whatever
cells are done (rows looked up by the campaign's own keys): per (algorithm, budget) the
interquartile mean of the scores over seeds and scenarios with its 95 % stratified-bootstrap
interval (``agents.benchmark_stats``), the performance profiles, the learning curves over
seeds with bands, and the missing cells.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.benchmark_stats import performance_profile, stratified_bootstrap_ci
from agents.scenarios import COMFORT_METRIC
from wagon_env.cli import run_module
from wagon_env.io import atomic_savefig, atomic_write_text
from wagon_env.store import ResultsStore

#: the standard evaluation scenarios of the benchmark: laden target, laden fast, empty, test
SCENARIOS = ("laden_120_kx3ky3_low", "laden_160_kx3ky3_low", "empty_100_kx3ky3_low",
             "empty_140_kx3ky3_low", "test_100_kx3ky3_low")
CURVE_SCENARIOS = ("laden_120_kx3ky3_low", "empty_100_kx3ky3_low")
#: the budgets issue 26 asks the benchmark for [env steps]; a report without them says so
ISSUE_BUDGETS = (1_000_000, 5_000_000)
CELL_COLUMNS = ("key", "algo", "budget", "seed", "scenario", "episodes", "score",
                "acc_filtered", "acc_filtered_passive", "acc", "acc_passive", "stopped",
                "stopped_passive", "train_steps", "train_wall_s", "model", "finished_utc")
CURVE_COLUMNS = ("key", "algo", "budget", "seed", "steps", "score", "scenarios", "episodes")
TRAINED = "trained.json"


def parse_budget(text: str) -> int:
    """An env-step budget: ``200000``, ``2e5``, ``1M``/``5M``, ``500k``."""
    t = text.strip().lower()
    mult = {"k": 1_000, "m": 1_000_000}.get(t[-1:], 1)
    try:
        value = float(t[:-1] if mult > 1 else t) * mult
    except ValueError:
        raise ValueError(f"budget {text!r}: expected a step count such as 1e6, 5M or 200000"
                         ) from None
    if value < 1 or not float(value).is_integer():
        raise ValueError(f"budget {text!r}: must be a positive whole number of env steps")
    return int(value)


def algo_label(algo: str) -> str:
    """An algorithm's name as its library spells it (PPO, SAC, TD3, TQC, RecurrentPPO)."""
    from agents.train import CONTRIB_ALGOS

    return CONTRIB_ALGOS.get(algo, algo.upper())


def budget_label(budget: int) -> str:
    """``1M``, ``200k`` or the plain count."""
    for div, unit in ((1_000_000, "M"), (1_000, "k")):
        if budget % div == 0:
            return f"{budget // div}{unit}"
    return str(budget)


def _hash(obj: Any) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, default=str).encode()).hexdigest()[:16]


class Campaign:
    """Settings of one campaign; every path under ``out``."""

    def __init__(self, out: str | Path, algos: Sequence[str], budgets: Sequence[int],
                 seeds: Sequence[int], *, preset: str = "train_random",
                 scenarios: Sequence[str] = SCENARIOS, episodes: int = 4,
                 curve_scenarios: Sequence[str] = CURVE_SCENARIOS, curve_episodes: int = 2,
                 curve_points: int = 10, configs: Mapping[str, str] | None = None,
                 hyperparams: Mapping[str, Mapping[str, Any]] | None = None,
                 n_envs: int | None = None, env_kwargs: Mapping[str, Any] | None = None,
                 eval_env_kwargs: Mapping[str, Any] | None = None,
                 torch_threads: int = 1,
                 algo_budgets: Mapping[str, Sequence[int]] | None = None) -> None:
        from agents.train import ALGOS

        for a in algos:
            if a not in ALGOS:
                raise ValueError(f"--algos: unknown algo {a!r} (allowed: {', '.join(ALGOS)})")
        for name, n, low in (("--episodes", episodes, 1), ("--curve-episodes", curve_episodes, 1),
                             ("--curve-points", curve_points, 1)):
            if n < low:
                raise ValueError(f"{name} = {n}: must be >= {low}")
        self.out = Path(out)
        self.algos, self.budgets, self.seeds = list(algos), list(budgets), list(seeds)
        self.preset, self.scenarios, self.episodes = preset, list(scenarios), episodes
        self.curve_scenarios, self.curve_episodes = list(curve_scenarios), curve_episodes
        self.curve_points = curve_points
        self.configs = dict(configs or {})
        self.hyperparams = {k: dict(v) for k, v in (hyperparams or {}).items()}
        self.n_envs, self.env_kwargs = n_envs, dict(env_kwargs or {})
        self.eval_env_kwargs = dict(eval_env_kwargs or {})
        self.torch_threads = torch_threads
        self.algo_budgets = {a: list(b) for a, b in (algo_budgets or {}).items()}
        for a in self.algo_budgets:
            if a not in self.algos:
                raise ValueError(f"--algo-budgets: {a!r} is not one of --algos "
                                 f"({', '.join(self.algos)})")
        for a in self.algos:
            n = self.n_envs_of(a)
            for b in self.budgets_of(a):
                if b % n:
                    raise ValueError(f"--budgets: {b} env steps of {a} is not a multiple of its "
                                     f"n_envs = {n} (e.g. {b // n * n or n} or {(b // n + 1) * n})")
        self.cells = ResultsStore(self.out / "cells.csv", CELL_COLUMNS, what="benchmark cells")
        self.curves = ResultsStore(self.out / "curves.csv", CURVE_COLUMNS,
                                   what="benchmark curves")

    # ------------------------------------------------------------------ identities
    def budgets_of(self, algo: str) -> list[int]:
        """The budgets ``algo`` runs at: its ``--algo-budgets`` entry, else ``--budgets``."""
        return self.algo_budgets.get(algo, self.budgets)

    def n_envs_of(self, algo: str) -> int:
        """The batched envs a cell of ``algo`` trains on (``n_envs`` or its config's)."""
        from agents.train import load_config

        return int(self.n_envs or load_config(algo, self.configs.get(algo))["n_envs"])

    def config_file(self, algo: str) -> str:
        from wagon_env.config import config_path

        return str(self.configs.get(algo) or config_path(algo, "agents"))

    def training_key(self, algo: str, budget: int, seed: int) -> dict[str, Any]:
        """Everything a cell's trained model depends on (its config file's text included)."""
        return {"algo": algo, "budget": budget, "seed": seed, "preset": self.preset,
                "config": Path(self.config_file(algo)).read_text(),
                "hyperparams": self.hyperparams.get(algo, {}), "n_envs": self.n_envs,
                "env_kwargs": self.env_kwargs}

    def cell_dir(self, algo: str, budget: int, seed: int) -> Path:
        return self.out / f"{algo}_{budget_label(budget)}" / f"seed{seed}"

    def cell_key(self, algo: str, budget: int, seed: int, scenario: str) -> str:
        return _hash({"train": self.training_key(algo, budget, seed), "scenario": scenario,
                      "episodes": self.episodes, "eval_env_kwargs": self.eval_env_kwargs})

    def curve_key(self, algo: str, budget: int, seed: int, steps: int) -> str:
        return _hash({"train": self.training_key(algo, budget, seed), "steps": steps,
                      "scenarios": self.curve_scenarios, "episodes": self.curve_episodes})

    def plan_groups(self) -> list[tuple[str, int]]:
        """The planned (algo, budget) pairs, in the campaign's order."""
        return list(dict.fromkeys((a, b) for a, b, _ in self.plan()))

    def plan(self) -> list[tuple[str, int, int]]:
        return [(a, b, s) for a in self.algos for b in self.budgets_of(a) for s in self.seeds]

    def done(self, algo: str, budget: int, seed: int) -> bool:
        rows = self.cells.rows()
        return all(self.cell_key(algo, budget, seed, sc) in rows for sc in self.scenarios)

    # ------------------------------------------------------------------ work
    def train_cell(self, algo: str, budget: int, seed: int, log: Any = print) -> Path:
        """Train (or resume) the cell; returns its model zip. A cell trained with other
        inputs (``trained.json`` with another key) is refused: give another ``--out``."""
        from agents.train import train

        d = self.cell_dir(algo, budget, seed)
        key = _hash(self.training_key(algo, budget, seed))
        marker = d / TRAINED
        if marker.exists():
            info = json.loads(marker.read_text())
            if info["key"] != key:
                raise ValueError(f"{d}: trained with other inputs (key {info['key']}, this "
                                 f"campaign {key}); use another --out or move it away")
            return d / "model.zip"
        last = latest_checkpoint(d)
        done_steps = 0 if last is None else last[0]
        if last is not None and d.joinpath("config.yml").exists():
            from wagon_env.yaml_load import read_yaml

            cfg = read_yaml(d / "config.yml", "run config")
            if cfg.get("seed") != seed or cfg.get("algo") != algo:
                raise ValueError(f"{d}: holds a run of {cfg.get('algo')} seed "
                                 f"{cfg.get('seed')}, not {algo} seed {seed}")
        n_envs = self.n_envs_of(algo)
        freq = max(budget // self.curve_points // n_envs, 1) * n_envs
        log(f"{algo} {budget_label(budget)} seed {seed}: "
            + (f"resuming at {done_steps} steps" if last else "training") + f" to {budget}")
        t0 = time.perf_counter()
        train(algo, preset=self.preset, out=d, timesteps=budget - done_steps, n_envs=n_envs,
              seed=seed, config=self.configs.get(algo), env_kwargs=self.env_kwargs,
              resume=None if last is None else last[1], eval_freq=0, checkpoint_freq=freq,
              progress=False, hyperparams=self.hyperparams.get(algo) or None,
              round_to_rollout=False, torch_threads=self.torch_threads)
        wall = time.perf_counter() - t0
        prev = json.loads(marker.read_text())["wall_s"] if marker.exists() else 0.0
        atomic_write_text(marker, json.dumps({"key": key, "steps": budget,
                                              "wall_s": prev + wall}) + "\n")
        return d / "model.zip"

    def curve_cell(self, algo: str, budget: int, seed: int, log: Any = print) -> None:
        """Score the cell's checkpoints that ``curves.csv`` lacks."""
        from agents.metrics import score_on_validation_seeds
        from agents.select_checkpoint import run_observation
        from agents.train import load_policy

        d = self.cell_dir(algo, budget, seed)
        have = self.curves.rows()
        todo = [(n, p) for n, p in checkpoints(d)
                if self.curve_key(algo, budget, seed, n) not in have]
        if not todo:
            return
        scores = {n: 0.0 for n, _ in todo}
        env_kwargs = {**self.eval_env_kwargs, **run_observation(d)}
        for sc in self.curve_scenarios:
            cands = ((n, load_policy(p)) for n, p in todo)
            for n, _, score in score_on_validation_seeds(cands, sc, self.curve_episodes,
                                                         env_kwargs):
                scores[n] += score / len(self.curve_scenarios)
        self.curves.add([{"key": self.curve_key(algo, budget, seed, n), "algo": algo,
                          "budget": budget, "seed": seed, "steps": n, "score": f"{s:.6g}",
                          "scenarios": " ".join(self.curve_scenarios),
                          "episodes": self.curve_episodes} for n, s in scores.items()])
        log(f"{algo} {budget_label(budget)} seed {seed}: {len(todo)} checkpoints scored")

    def evaluate_cell(self, algo: str, budget: int, seed: int, model: Path, log: Any = print
                      ) -> None:
        """The final model against passive on the held-out episodes of every scenario."""
        from agents.evaluate import evaluate
        from agents.targets import stopped

        rows = evaluate([str(model), "passive"], self.scenarios, episodes=self.episodes,
                        env_kwargs=self.eval_env_kwargs, ramp=None)
        by = {(r["policy"] == "passive", r["scenario"]): r for r in rows}
        info = json.loads((model.parent / TRAINED).read_text())
        out = []
        for sc in self.scenarios:
            pol, ref = by[(False, sc)], by[(True, sc)]
            score = 1.0 - pol[COMFORT_METRIC] / ref[COMFORT_METRIC]
            out.append({"key": self.cell_key(algo, budget, seed, sc), "algo": algo,
                        "budget": budget, "seed": seed, "scenario": sc,
                        "episodes": self.episodes, "score": f"{score:.6g}",
                        "acc_filtered": f"{pol[COMFORT_METRIC]:.6g}",
                        "acc_filtered_passive": f"{ref[COMFORT_METRIC]:.6g}",
                        "acc": f"{pol['rms_carbody_lat_acc']:.6g}",
                        "acc_passive": f"{ref['rms_carbody_lat_acc']:.6g}",
                        "stopped": stopped(pol), "stopped_passive": stopped(ref),
                        "train_steps": info["steps"], "train_wall_s": f"{info['wall_s']:.1f}",
                        "model": str(model),
                        "finished_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())})
        self.cells.add(out)
        log(f"{algo} {budget_label(budget)} seed {seed}: evaluated on {len(self.scenarios)} "
            "scenarios")

    def run(self, log: Any = print) -> None:
        plan = self.plan()
        for k, (algo, budget, seed) in enumerate(plan, start=1):
            if self.done(algo, budget, seed):
                log(f"[{k}/{len(plan)}] {algo} {budget_label(budget)} seed {seed}: done, skipped")
                continue
            log(f"[{k}/{len(plan)}] {algo} {budget_label(budget)} seed {seed}")
            model = self.train_cell(algo, budget, seed, log)
            self.curve_cell(algo, budget, seed, log)
            self.evaluate_cell(algo, budget, seed, model, log)


_STEPS = re.compile(r"(?:rl_model|interrupted)_(\d+)_steps\.zip")


def checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    """(env steps, zip) of the run's checkpoints (periodic and interrupted), by steps."""
    found = {}
    for p in Path(run_dir, "checkpoints").glob("*_steps.zip"):
        m = _STEPS.fullmatch(p.name)
        if m:
            found.setdefault(int(m.group(1)), p)
    return sorted(found.items())


def latest_checkpoint(run_dir: Path) -> tuple[int, Path] | None:
    found = checkpoints(run_dir)
    return found[-1] if found else None


# ---------------------------------------------------------------------- report
def _cell_scores(campaign: Campaign
                 ) -> dict[tuple[str, int], dict[int, dict[str, Mapping[str, str]]]]:
    """(algo, budget) -> seed -> scenario -> row, for the campaign's planned cells only: a
    row is looked up by its key (the cell's inputs, config text included), so rows of the
    same (algo, budget, seed) trained with another config or evaluated otherwise in the
    same store are not mixed in."""
    rows = campaign.cells.rows()
    out: dict[tuple[str, int], dict[int, dict[str, Mapping[str, str]]]] = {}
    for a, b, s in campaign.plan():
        for sc in campaign.scenarios:
            r = rows.get(campaign.cell_key(a, b, s, sc))
            if r is not None:
                out.setdefault((a, b), {}).setdefault(s, {})[sc] = r
    return out


def _curve_scores(campaign: Campaign) -> dict[tuple[str, int], dict[int, dict[int, float]]]:
    """(algo, budget) -> seed -> env steps -> validation score, for the planned cells only
    (each row's key checked against the campaign's inputs, as in :func:`_cell_scores`)."""
    planned = set(campaign.plan())
    by: dict[tuple[str, int], dict[int, dict[int, float]]] = {}
    for r in campaign.curves.rows().values():
        a, b, s, n = r["algo"], int(r["budget"]), int(r["seed"]), int(r["steps"])
        if (a, b, s) in planned and r["key"] == campaign.curve_key(a, b, s, n):
            by.setdefault((a, b), {}).setdefault(s, {})[n] = float(r["score"])
    return by


def partial_note(campaign: Campaign) -> str:
    """The sentence saying which of the issue's budgets each algorithm lacks ("" if none)."""
    lacks = {a: [b for b in ISSUE_BUDGETS if b not in campaign.budgets_of(a)]
             for a in campaign.algos}
    if not any(lacks.values()):
        return ""
    parts = [f"{algo_label(a)} at {', '.join(budget_label(b) for b in campaign.budgets_of(a))}"
             + (f" (not {', '.join(budget_label(b) for b in lacks[a])})" if lacks[a] else "")
             for a in campaign.algos]
    return ("**Partial: the benchmark's budgets are "
            + ", ".join(budget_label(b) for b in ISSUE_BUDGETS) + "; this campaign runs "
            + "; ".join(parts) + ". A budget an algorithm lacks compares nothing there.**")


def report(campaign: Campaign, dest: str | Path, command: str = "") -> list[Path]:
    """``benchmark.md``, ``benchmark_profiles.png`` and ``benchmark_curves.png`` under
    ``dest`` from the finished cells of ``campaign`` (a seed counts once every scenario of
    the campaign has its row)."""
    dest = Path(dest)
    cells = _cell_scores(campaign)
    groups: dict[tuple[str, int], np.ndarray] = {}
    stops: dict[tuple[str, int], tuple[int, int, int]] = {}
    walls: dict[tuple[str, int], float] = {}
    for a, b, _ in campaign.plan():
        seeds = {s: v for s, v in cells.get((a, b), {}).items()
                 if set(campaign.scenarios) <= set(v)}
        if seeds:
            groups[(a, b)] = np.array([[float(seeds[s][sc]["score"])
                                        for sc in campaign.scenarios] for s in sorted(seeds)])
            stops[(a, b)] = (sum(int(v[sc]["stopped"]) for v in seeds.values()
                                 for sc in campaign.scenarios),
                             sum(int(v[sc]["stopped_passive"]) for v in seeds.values()
                                 for sc in campaign.scenarios),
                             len(seeds) * len(campaign.scenarios) * campaign.episodes)
            walls[(a, b)] = float(np.mean([float(v[campaign.scenarios[0]]["train_wall_s"])
                                           for v in seeds.values()]))
    missing = [(a, b, s) for a, b, s in campaign.plan()
               if s not in cells.get((a, b), {})
               or not set(campaign.scenarios) <= set(cells[(a, b)][s])]
    md = ["# Benchmark over training seeds (issue 26 item 4)", "",
          "Score of a (seed, scenario): the reduction of the rms carbody lateral acceleration "
          "band-limited 0.4-10 Hz (EN 14363, `agents/comfort.py`) against the passive wagon "
          "on the same held-out episodes, `1 - policy / passive` (0: passive, higher is "
          "better). Per algorithm and budget: the interquartile mean (IQM) over seeds x "
          "scenarios with its 95 % stratified-bootstrap interval (resampling seeds within "
          "each scenario, 5000 resamples; `agents/benchmark_stats.py`, rliable's "
          "statistics), the median and the stopped episodes (derailment criteria) against "
          "passive's on the same episodes.", "",
          f"Training preset `{campaign.preset}`; scenarios: "
          + ", ".join(f"`{s}`" for s in campaign.scenarios)
          + f"; {campaign.episodes} held-out episodes per scenario. Budgets in env steps "
          "(10 ms each).", ""]
    note = partial_note(campaign)
    if note:
        md += [note, ""]
    if command:
        md += ["Reproduce (the same command resumes and skips finished cells):", "",
               f"    {command}", ""]
    md += ["| algorithm | budget | seeds done | IQM score [95 % CI] | median | "
           "stopped (policy / passive / episodes) | training wall per seed [min] |",
           "|---|---|---|---|---|---|---|"]
    for (a, b), x in groups.items():
        val, lo, hi = stratified_bootstrap_ci(x)
        n_pol, n_ref, n_all = stops[(a, b)]
        md.append(f"| {algo_label(a)} | {budget_label(b)} | {x.shape[0]}/{len(campaign.seeds)} | "
                  f"{val:+.3f} [{lo:+.3f}, {hi:+.3f}] | {np.median(x):+.3f} | "
                  f"{n_pol} / {n_ref} / {n_all} | {walls[(a, b)] / 60:.1f} |")
    if not groups:
        md.append("| - | - | 0 | no cell finished yet | - | - | - |")
    md += ["", "Per scenario (mean score over the finished seeds):", "",
           "| algorithm | budget | " + " | ".join(campaign.scenarios) + " |",
           "|---|---|" + "---|" * len(campaign.scenarios)]
    for (a, b), x in groups.items():
        md.append(f"| {algo_label(a)} | {budget_label(b)} | "
                  + " | ".join(f"{v:+.3f}" for v in x.mean(axis=0)) + " |")
    md += ["", "Missing cells (algorithm, budget, seed): "
           + (", ".join(f"{a} {budget_label(b)} {s}" for a, b, s in missing) if missing
              else "none") + ".", ""]
    paths = []
    if groups:
        paths.append(plot_profiles(groups, dest / "benchmark_profiles.png"))
        md += ["![performance profiles](benchmark_profiles.png)", ""]
    curve = plot_curves(campaign, dest / "benchmark_curves.png")
    if curve is not None:
        paths.append(curve)
        md += ["Learning curves: every checkpoint's validation score (the checkpoint "
               "selection's `target_score`: mean of the rms carbody lateral acceleration and "
               "max wheelset amplitude ratios to passive, 1 = passive, lower is better) on "
               + ", ".join(f"`{s}`" for s in campaign.curve_scenarios)
               + f", {campaign.curve_episodes} validation episodes each; mean over seeds, "
               "band: min-max over seeds.", "", "![learning curves](benchmark_curves.png)", ""]
    paths.append(atomic_write_text(dest / "benchmark.md", "\n".join(md)))
    return paths


def _label(a: str, b: int, n: int) -> str:
    return f"{algo_label(a)} {budget_label(b)} ({n} seeds)"


_LINESTYLES = ("-", "--", ":", "-.")
_MARKERS = ("o", "s", "^", "D")


def _styles(keys: Sequence[tuple[str, int]]) -> dict[tuple[str, int], dict[str, str]]:
    """One colour per algorithm, one line style and marker per budget (the same in both
    figures)."""
    algos = list(dict.fromkeys(a for a, _ in keys))
    budgets = sorted({b for _, b in keys})
    return {(a, b): {"color": f"C{algos.index(a)}",
                     "ls": _LINESTYLES[budgets.index(b) % len(_LINESTYLES)],
                     "marker": _MARKERS[budgets.index(b) % len(_MARKERS)]} for a, b in keys}


def _save(fig: Any, ax: Any, png: Path) -> Path:
    """Legend outside the axes (it hides no curve), tight layout, written atomically."""
    import matplotlib.pyplot as plt

    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    out = atomic_savefig(fig, png, dpi=90)
    plt.close(fig)
    return out


def plot_profiles(groups: Mapping[tuple[str, int], np.ndarray], png: Path) -> Path:
    """Performance profiles: fraction of (seed, scenario) scores above tau, with bands; a
    second panel zooms on taus -0.25 and up where scores far below passive (< -0.5) would
    squeeze the curves near passive into a corner."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lo_all = min(float(x.min()) for x in groups.values())
    hi_all = max(float(x.max()) for x in groups.values())
    taus = np.linspace(min(lo_all, 0.0) - 0.05, max(hi_all, 0.0) + 0.05, 241)
    style = _styles(list(groups))
    zoom = lo_all < -0.5
    fig, axes = plt.subplots(1, 2 if zoom else 1, figsize=(10.0 if zoom else 8.0, 3.8),
                             squeeze=False)
    for ax in axes[0]:
        for (a, b), x in groups.items():
            frac, lo, hi = performance_profile(x, taus)
            ax.plot(taus, frac, color=style[(a, b)]["color"], ls=style[(a, b)]["ls"],
                    label=_label(a, b, x.shape[0]))
            ax.fill_between(taus, lo, hi, color=style[(a, b)]["color"], alpha=0.15)
        ax.axvline(0.0, color="k", lw=0.8, ls="--", label="passive (score 0)")
        ax.set_xlabel("score tau: reduction of rms carbody lat. acc.\n0.4-10 Hz vs passive [-]")
        ax.set_ylim(-0.03, 1.03)
    axes[0][0].set_ylabel("fraction of (seed, scenario) runs\nwith score > tau [-]")
    axes[0][0].set_title("performance profiles; bands: 95 % stratified-bootstrap CI over "
                         "seeds", fontsize=9)
    if zoom:
        axes[0][1].set_xlim(-0.25, max(hi_all, 0.0) + 0.05)
        axes[0][1].set_title("zoom: tau from -0.25", fontsize=9)
    return _save(fig, axes[0][-1], png)


def plot_curves(campaign: Campaign, png: Path) -> Path | None:
    """Validation score of the checkpoints against env steps (log axis: the budgets span
    decades), mean over seeds, min-max band; None without any scored checkpoint."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    by = _curve_scores(campaign)
    if not by:
        return None
    style = _styles([k for k in campaign.plan_groups() if k in by])
    fig, ax = plt.subplots(figsize=(8.0, 3.8))
    for (a, b) in style:
        seeds = by[(a, b)]
        steps = sorted(set.intersection(*(set(v) for v in seeds.values())))
        if not steps:
            continue
        y = np.array([[v[n] for n in steps] for v in seeds.values()])
        ax.plot(steps, y.mean(axis=0), ms=4, **style[(a, b)], label=_label(a, b, len(y)))
        ax.fill_between(steps, y.min(axis=0), y.max(axis=0), color=style[(a, b)]["color"],
                        alpha=0.15)
    ax.axhline(1.0, color="k", lw=0.8, ls="--", label="passive (score 1)")
    ax.set_xscale("log")
    lo, hi = ax.get_xlim()
    ticks = [m * 10.0 ** e for e in range(3, 9) for m in (1, 2, 5) if lo <= m * 10.0 ** e <= hi]
    ax.set_xticks(ticks, [budget_label(int(t)) for t in ticks])
    ax.minorticks_off()
    ax.set_xlabel("env steps (10 ms each), log scale")
    ax.set_ylabel("validation score vs passive [-]\nlower is better")
    ax.set_title("learning curves over seeds; line: mean, band: min-max over seeds", fontsize=9)
    return _save(fig, ax, png)


# ---------------------------------------------------------------------- CLI
def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("action", choices=("run", "report"))
    parser.add_argument("--algos", default="ppo,sac,td3", help="comma-separated algorithms")
    parser.add_argument("--budgets", default="1e6,5e6", help="comma-separated env-step budgets")
    parser.add_argument("--algo-budgets", action="append", default=[],
                        help="algo=b1,b2: the budgets of one algorithm instead of --budgets "
                        "(repeatable), e.g. sac=65536 beside --budgets 65536,1e6 for PPO")
    parser.add_argument("--seeds", type=int, default=5, help="seeds 0..N-1")
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--out", default="runs/benchmark", help="cells, stores, checkpoints")
    parser.add_argument("--report", default="docs/results", help="folder of benchmark.md")
    parser.add_argument("--preset", default="train_random", help="training env preset")
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS))
    parser.add_argument("--episodes", type=int, default=4, help="held-out episodes per scenario")
    parser.add_argument("--curve-scenarios", nargs="+", default=list(CURVE_SCENARIOS))
    parser.add_argument("--curve-episodes", type=int, default=2)
    parser.add_argument("--curve-points", type=int, default=10,
                        help="checkpoints per training (the learning curve's points)")
    parser.add_argument("--config", action="append", default=[],
                        help="algo=path: the agent config of an algorithm (default "
                        "configs/agents/<algo>.yml), e.g. ppo=configs/agents/ppo_fast.yml")
    parser.add_argument("--torch-threads", type=int, default=1)


def campaign_from_args(args: argparse.Namespace) -> Campaign:
    configs = {}
    for item in args.config:
        algo, sep, path = item.partition("=")
        if not sep or not Path(path).is_file():
            raise ValueError(f"--config {item!r}: expected algo=path of an existing file")
        configs[algo] = path
    budgets = [parse_budget(b) for b in args.budgets.split(",") if b.strip()]
    algo_budgets = {}
    for item in args.algo_budgets:
        algo, sep, text = item.partition("=")
        if not sep or not text.strip():
            raise ValueError(f"--algo-budgets {item!r}: expected algo=budget[,budget...], "
                             "e.g. sac=65536")
        algo_budgets[algo.strip()] = [parse_budget(b) for b in text.split(",") if b.strip()]
    return Campaign(args.out, [a.strip() for a in args.algos.split(",") if a.strip()], budgets,
                    list(range(args.first_seed, args.first_seed + args.seeds)),
                    preset=args.preset, scenarios=args.scenarios, episodes=args.episodes,
                    curve_scenarios=args.curve_scenarios, curve_episodes=args.curve_episodes,
                    curve_points=args.curve_points, configs=configs,
                    torch_threads=args.torch_threads, algo_budgets=algo_budgets)


def command_line(args: argparse.Namespace) -> str:
    parts = ["python -m agents.benchmark run", f"--algos {args.algos}",
             f"--budgets {args.budgets}", f"--seeds {args.seeds}", f"--out {args.out}",
             f"--report {args.report}", f"--preset {args.preset}",
             "--scenarios " + " ".join(args.scenarios), f"--episodes {args.episodes}",
             "--curve-scenarios " + " ".join(args.curve_scenarios),
             f"--curve-episodes {args.curve_episodes}", f"--curve-points {args.curve_points}"]
    if args.first_seed:
        parts.append(f"--first-seed {args.first_seed}")
    parts += [f"--algo-budgets {b}" for b in args.algo_budgets]
    parts += [f"--config {c}" for c in args.config]
    return " ".join(parts)


def run(args: argparse.Namespace) -> int:
    campaign = campaign_from_args(args)
    if args.action == "run":
        campaign.run()
    for p in report(campaign, args.report, command_line(args)):
        print(f"wrote {p}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.benchmark", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
