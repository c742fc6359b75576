"""Checkpoint score curves of several training seeds (the validation score over env steps).

    python -m agents.checkpoint_curves runs/general_load/s*/scores.csv \
        --png docs/results/generalist_checkpoints.png

Reads the ``--csv`` files of ``agents.select_checkpoint`` (one per seed) and draws, over env
steps, the run score (mean over the validation scenarios of ``agents.metrics.target_score``:
1 = the passive wagon, lower is better) of every seed, their mean and min-max band, the
chosen checkpoints (an x where a checkpoint fails ``--smooth-check``), and each scenario's
score averaged over the seeds. It shows whether the score has settled.
"""

from __future__ import annotations

import argparse
import csv
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from wagon_env.cli import run_module
from wagon_env.io import atomic_savefig


def read_scores(path: str | Path) -> list[dict[str, str]]:
    """Rows of one ``select_checkpoint --csv`` file."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "steps" not in rows[0] or "score" not in rows[0]:
        raise ValueError(f"{path}: not a select_checkpoint --csv file (needs steps, score)")
    return rows


def plot(paths: Sequence[str | Path], png: str | Path, labels: Sequence[str] | None = None,
         title: str = "Checkpoint validation scores over training seeds") -> Path:
    """The figure (atomically); ``labels`` name the seeds (default: the folder names)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [read_scores(p) for p in paths]
    labels = list(labels or [Path(p).parent.name for p in paths])
    if len(labels) != len(runs):
        raise ValueError(f"--labels: {len(labels)} labels for {len(runs)} files")
    steps = sorted({int(r["steps"]) for rows in runs for r in rows})
    scenarios = sorted({k.split("/")[0] for k in runs[0][0] if k.endswith("/score")})
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.5))
    table = np.full((len(runs), len(steps)), np.nan)
    for i, (rows, label) in enumerate(zip(runs, labels)):
        x = [int(r["steps"]) for r in rows]
        y = [float(r["score"]) for r in rows]
        for s, v in zip(x, y):
            table[i, steps.index(s)] = v
        (line,) = ax.plot(np.array(x) / 1e6, y, lw=0.8, alpha=0.6, label=label)
        for r in rows:
            if r.get("chosen") == "True":
                ax.plot(int(r["steps"]) / 1e6, float(r["score"]), "*", ms=11,
                        color=line.get_color())
            if r.get("smooth") == "False":  # select_checkpoint --smooth-check
                ax.plot(int(r["steps"]) / 1e6, float(r["score"]), "x", ms=7,
                        color=line.get_color())
    xs = np.array(steps) / 1e6
    with np.errstate(all="ignore"):
        ax.fill_between(xs, np.nanmin(table, 0), np.nanmax(table, 0), color="0.6", alpha=0.25,
                        label=f"min-max over the {len(runs)} runs")
        ax.plot(xs, np.nanmean(table, 0), "k-", lw=2, label="mean over the runs")
    ax.plot([], [], "k*", ms=11, label="chosen checkpoint")
    if any(r.get("smooth") == "False" for rows in runs for r in rows):
        ax.plot([], [], "kx", ms=7, label="fails the smooth-track check")
    ax.axhline(1.0, color="0.3", ls=":", lw=1, label="passive wagon (1)")
    ax.set(xlabel="training env steps [million] (10 ms each)",
           ylabel="validation score [-] (1 = passive, lower is better)", title=title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    for name in scenarios:
        per = np.full((len(runs), len(steps)), np.nan)
        for i, rows in enumerate(runs):
            for r in rows:
                per[i, steps.index(int(r["steps"]))] = float(r[f"{name}/score"])
        with np.errstate(all="ignore"):
            mean = np.nanmean(per, 0)
            (line,) = bx.plot(xs, mean, "-o", ms=3, label=f"{name} (mean)")
            bx.fill_between(xs, np.nanmin(per, 0), np.nanmax(per, 0), alpha=0.2,
                            color=line.get_color(), label=f"{name} (min-max)")
    bx.axhline(1.0, color="0.3", ls=":", lw=1, label="passive wagon (1)")
    bx.set(xlabel="training env steps [million] (10 ms each)",
           ylabel="scenario score [-] (1 = passive)", title="Per validation scenario")
    bx.grid(alpha=0.3)
    bx.legend(fontsize=7)
    fig.tight_layout()
    out = atomic_savefig(fig, Path(png), dpi=90)
    plt.close(fig)
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("csv", nargs="+", help="select_checkpoint --csv files, one per seed")
    parser.add_argument("--png", required=True, help="figure to write")
    parser.add_argument("--labels", nargs="+", default=None,
                        help="seed names (default: each file's folder name)")
    parser.add_argument("--title", default="Checkpoint validation scores over training seeds",
                        help="title of the score panel")


def run(args: argparse.Namespace) -> int:
    print(f"wrote {plot(args.csv, args.png, args.labels, args.title)}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.checkpoint_curves", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
