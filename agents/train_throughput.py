"""End-to-end training throughput: env steps per second of ``agents.train.train`` including
the updates, for learner settings side by side in one run (alternating, same preset, same
steps, same seed), and the deterministic evaluation return each trained model reaches.

    python -m agents.train_throughput --preset laden_120 --timesteps 16384 --repeats 1
    python -m agents.train_throughput --timesteps 98304 --seeds 0 1 --curve-freq 16384 \
        --variant ppo=1 --variant ppo_fast=1:configs/agents/ppo_fast.yml

Each variant is ``label[@algo]=torch_threads[:config.yml][:json hyperparameter overrides]``
(``@algo``: that variant's algorithm instead of ``--algo``, so that e.g. SAC and TD3 configs
run side by side: ``--variant sac_fast@sac=1:configs/agents/sac_fast.yml``);
``default`` means torch's own thread count (``--torch-threads 0``: ``wagon-env train`` before
that option); the config (default: ``configs/agents/<algo>.yml``) sets ``n_envs`` too. Every
variant runs once per seed of ``--seeds`` and repeat. With ``--curve-freq N`` each run saves
a checkpoint every N env steps (a multiple of every variant's n_envs; the save is inside the
timed run), and after the timed run each checkpoint is evaluated on the same seeded episodes:
the learning of the variants compared at equal env steps. Writes ``--out``/throughput.json
(machine, load average before and after each run, wall time, rate, evaluation return per run
and checkpoint), throughput.png (:func:`plot`) and, with checkpoints, learning.png
(:func:`plot_learning`).

``--baseline ROOT`` (a checkout of another commit, e.g. ``git worktree add /tmp/base COMMIT``)
runs every variant also on that checkout's sources (label ``<label>_baseline``), alternating
with this checkout's run of it, so that a speed-up is measured side by side in one run. Each
tree first runs one untimed vector step of the first variant (its numba kernels compiled into
its own cache, keyed by its sources), so compilation enters no timed run.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from agents.figures import finish, runs_band
from agents.scenarios import VALIDATION_SEED
from wagon_env.cli import run_module
from wagon_env.io import atomic_write_text

DEFAULT_VARIANTS = ("torch_default=default", "torch_1=1")
#: first irregularity seed of the evaluation episodes (the validation range of
#: ``agents.scenarios``: inside the training range, disjoint from the held-out seeds)
EVAL_SEED = VALIDATION_SEED


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else the platform's processor string."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def parse_variant(text: str) -> tuple[str, int, str | None, dict[str, Any]]:
    """``label=threads[:config.yml][:json]`` -> (label, torch threads (0: torch's default),
    agent config path or None, hyperparameter overrides)."""
    label, sep, rest = text.partition("=")
    if not sep or not label:
        raise ValueError(f"variant {text!r} must be label=threads[:config.yml][:json], e.g. "
                         "torch_1=1 or fast=1:configs/agents/ppo_fast.yml")
    threads, _, rest = rest.partition(":")
    config = None
    if rest and not rest.lstrip().startswith("{"):
        config, _, rest = rest.partition(":")
    try:
        n = 0 if threads == "default" else int(threads)
        hyper = json.loads(rest) if rest else {}
    except ValueError as exc:
        raise ValueError(f"variant {text!r}: {exc}") from None
    return label, n, config or None, hyper


def variant_algo(label: str, default: str) -> tuple[str, str]:
    """(label, algorithm) of a variant label ``name[@algo]``, ``default`` without ``@``."""
    from agents.train import ALGOS

    name, sep, algo = label.partition("@")
    algo = algo if sep else default
    if not name or algo not in ALGOS:
        raise ValueError(f"variant label {label!r}: expected name[@algo] with algo one of "
                         f"{', '.join(ALGOS)}")
    return name, algo


def checkpoint_steps(run_dir: Path) -> list[tuple[int, Path]]:
    """(env steps, model zip) of a run's CheckpointCallback files, by steps."""
    found = []
    for path in (run_dir / "checkpoints").glob("rl_model_*_steps.zip"):
        found.append((int(path.stem.split("_")[-2]), path))
    return sorted(found)


def evaluation_return(model_path: Path, preset: str, episodes: int, seed: int) -> float:
    """Mean undiscounted return of the deterministic policy over ``episodes`` seeded
    episodes (raw rewards, the saved VecNormalize statistics applied to observations)."""
    from stable_baselines3.common.evaluation import evaluate_policy

    from agents.train import load_policy, make_vec_env

    policy = load_policy(model_path)
    env = make_vec_env(preset, episodes, seed, None)
    try:
        rewards, _ = evaluate_policy(policy, env, n_eval_episodes=episodes, deterministic=True,
                                     return_episode_rewards=True)
    finally:
        env.close()
    return float(sum(rewards) / len(rewards))


def _commit(root: Path) -> str:
    """The short commit of the checkout at ``root`` ("" if git cannot tell)."""
    done = subprocess.run(["git", "-C", str(root), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True)
    return done.stdout.strip() if done.returncode == 0 else ""


def _train_command(algo: str, preset: str, timesteps: int, seed: int, curve_freq: int,
                   threads: int, config: str | None, hyper: dict[str, Any],
                   run_dir: Path) -> list[str]:
    cmd = [sys.executable, "-m", "agents.train", "--algo", algo, "--preset", preset,
           "--timesteps", str(timesteps), "--seed", str(seed), "--eval-freq", "0",
           "--checkpoint-freq", str(curve_freq), "--no-progress", "--torch-threads",
           str(threads), "--out", str(run_dir)]
    if config:
        cmd += ["--config", config]
    if hyper:
        cmd += ["--hyperparams", json.dumps(hyper)]
    return cmd


def _source_env(root: Path | None) -> tuple[Path | None, dict[str, str] | None]:
    """(working folder, environment) of a run on the sources of ``root`` (None: these)."""
    if root is None:
        return None, None
    return root, {**os.environ, "PYTHONPATH": str(root)}


def measure(variants: list[str], preset: str, timesteps: int, repeats: int, seed: int,
            out: Path, eval_episodes: int, algo: str = "ppo", seeds: list[int] | None = None,
            curve_freq: int = 0, baseline: str | Path | None = None) -> dict[str, Any]:
    """Train every variant ``repeats`` times per seed (``seeds``, default ``[seed]``),
    alternating, each in a fresh ``python -m agents.train`` process (torch's thread pool is
    per process: a run after one with more threads would inherit its contention); return
    (and write) the record. The wall time is the process's, start-up (imports, cached numba
    kernels) included. Every run is evaluated on the same ``eval_episodes`` seeded episodes
    (first seed ``EVAL_SEED``), its checkpoints too (``curve_freq``). ``baseline``: a checkout
    whose sources run every variant too (module docstring)."""
    import torch

    from wagon_env.bench_compare import source_root

    torch.set_num_threads(1)  # the evaluations here; before torch runs anything
    parsed = [(*variant_algo(label, algo), threads, config, hyper)  # a bad one fails here
              for label, threads, config, hyper in map(parse_variant, variants)]
    seeds = list(seeds or [seed])
    out = Path(out).resolve()  # a baseline run works in its own checkout
    here = Path(__file__).resolve().parents[1]
    trees: list[tuple[str, Path | None]] = [("", None)]
    if baseline is not None:
        trees.append(("_baseline", source_root(baseline)))
    runs: list[dict[str, Any]] = []
    record = {"cpu": cpu_model(), "cores": os.cpu_count(), "preset": preset, "algo": algo,
              "timesteps": timesteps, "seeds": seeds, "curve_freq": curve_freq,
              "eval_episodes": eval_episodes, "eval_seed": EVAL_SEED,
              "numba_threads": os.environ.get("NUMBA_NUM_THREADS", "default"),
              "sources": {suffix or "this": {"path": str(root or here),
                                             "commit": _commit(root or here)}
                          for suffix, root in trees}, "runs": runs}
    if baseline is not None:  # compile each tree's kernels before any timed run
        from agents.train import load_config

        label, run_algo, threads, config, hyper = parsed[0]
        one_step = int(hyper.get("n_envs", load_config(run_algo, config)["n_envs"]))
        for suffix, root in trees:
            cwd, env = _source_env(root)
            subprocess.run(_train_command(run_algo, preset, one_step, seeds[0], 0, threads,
                                          config, hyper, out / f"warm{suffix}"),
                           check=True, stdout=subprocess.DEVNULL, cwd=cwd, env=env)
    for r in range(repeats):
        for s in seeds:
            for (label, run_algo, threads, config, hyper), (suffix, root) in (
                    (v, t) for v in parsed for t in trees):
                run_dir = out / f"{label}{suffix}_s{s}_{r}"
                cmd = _train_command(run_algo, preset, timesteps, s, curve_freq, threads,
                                     config, hyper, run_dir)
                cwd, env = _source_env(root)
                load0 = os.getloadavg()[0]
                t0 = time.perf_counter()
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=cwd, env=env)
                wall = time.perf_counter() - t0
                row = {"label": label + suffix, "algo": run_algo, "repeat": r, "seed": s,
                       "source": suffix or "this", "torch_threads": threads or "default",
                       "config": config, "hyperparams": hyper, "wall_s": wall,
                       "steps_per_s": timesteps / wall, "load_before": load0,
                       "load_after": os.getloadavg()[0]}
                if eval_episodes:
                    row["eval_return"] = evaluation_return(run_dir / "model.zip", preset,
                                                           eval_episodes, EVAL_SEED)
                    row["curve"] = [[n, evaluation_return(path, preset, eval_episodes,
                                                          EVAL_SEED)]
                                    for n, path in checkpoint_steps(run_dir)]
                runs.append(row)
                print(json.dumps(row), flush=True)
                atomic_write_text(out / "throughput.json", json.dumps(record, indent=1))
    plot([record], out / "throughput.png")
    if any(r.get("curve") for r in runs):
        plot_learning(record, out / "learning.png")
    return record


def _algos(record: dict[str, Any]) -> str:
    """The record's algorithms, upper case (its runs' own, else the record's ``algo``)."""
    names = dict.fromkeys(r.get("algo", record["algo"]) for r in record["runs"])
    return " / ".join(a.upper() for a in names or [record["algo"]])


def plot_learning(record: dict[str, Any], png: Path) -> Path:
    """Evaluation return of every run's checkpoints against env steps, one colour per
    variant (mean over its seeds, band: min-max; thin lines: single runs)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    labels = list(dict.fromkeys(r["label"] for r in record["runs"]))
    for k, lab in enumerate(labels):
        curves = [dict(map(tuple, r.get("curve", []))) for r in record["runs"]
                  if r["label"] == lab]
        steps = sorted(set.intersection(*(set(c) for c in curves))) if curves else []
        if not steps:
            continue
        y = np.array([[c[n] for n in steps] for c in curves])
        for row in y:
            ax.plot(steps, row, color=f"C{k}", lw=0.6, alpha=0.5)
        rate = np.mean([r["steps_per_s"] for r in record["runs"] if r["label"] == lab])
        runs_band(ax, steps, y, f"C{k}",
                  f"{lab}: mean of {len(curves)} runs, band min-max ({rate:.0f} steps/s)")
    ax.set_xlabel("env steps (10 ms each)")
    ax.set_ylabel(f"evaluation return, {record['eval_episodes']} episodes")
    ax.set_title(f"{_algos(record)} on {record['preset']}: learning at equal env steps"
                 f" (seeds {', '.join(map(str, record['seeds']))})", fontsize=9)
    return finish(fig, ax, png)


def plot(records: list[dict[str, Any]], png: Path) -> Path:
    """Bar chart of the env steps per second (incl. updates) per variant, one group of bars
    per record (its step count), a dot per run; written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    labels = list(dict.fromkeys(r["label"] for rec in records for r in rec["runs"]))
    width = 0.8 / max(len(records), 1)
    for k, rec in enumerate(records):
        rates = [[r["steps_per_s"] for r in rec["runs"] if r["label"] == lab] for lab in labels]
        x = np.arange(len(labels)) + (k - (len(records) - 1) / 2) * width
        ax.bar(x, [np.mean(v) if v else np.nan for v in rates], width,
               label=f"{_algos(rec)}, {rec['timesteps']} steps, {rec['preset']}")
        for xi, v in zip(x, rates):
            ax.plot([xi] * len(v), v, "k.", ms=4)
    ax.set_xticks(np.arange(len(labels)), labels, fontsize=8)
    ax.set_ylabel("env steps per second, incl. updates")
    ax.set_title(f"training throughput, {records[0]['cores']} cores, {records[0]['cpu']}; "
                 "dots: runs", fontsize=9)
    return finish(fig, ax, png)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--preset", default="laden_120")
    parser.add_argument("--algo", default="ppo")
    parser.add_argument("--timesteps", type=int, default=16384)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--seeds", type=int, nargs="+", default=None,
                        help="training seeds, each variant runs once per seed (default: --seed)")
    parser.add_argument("--curve-freq", type=int, default=0,
                        help="env steps between checkpoints evaluated afterwards (0: none)")
    parser.add_argument("--eval-episodes", type=int, default=2)
    parser.add_argument("--variant", action="append", default=None,
                        help="label=threads[:config.yml][:json hyperparameters]; default: "
                        + ", ".join(DEFAULT_VARIANTS))
    parser.add_argument("--baseline", default=None,
                        help="a checkout of another commit: every variant runs on its sources "
                        "too, alternating (git worktree add /tmp/base COMMIT)")
    parser.add_argument("--out", default="runs/throughput")


def run(args: argparse.Namespace) -> int:
    measure(list(args.variant or DEFAULT_VARIANTS), args.preset, args.timesteps, args.repeats,
            args.seed, Path(args.out), args.eval_episodes, args.algo, args.seeds,
            args.curve_freq, args.baseline)
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.train_throughput", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
