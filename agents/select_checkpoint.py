"""Pick the checkpoint of a training run by the issue-7 target metrics on validation seeds.

    python -m agents.select_checkpoint runs/reference --copy-to agents/reference
    wagon-env select-checkpoint runs/reference --copy-to agents/reference

Every ``checkpoints/rl_model_<n>_steps.zip`` of the run (with its VecNormalize file) runs
``--episodes`` episodes of ``--scenario`` on the validation irregularity seeds
``agents.scenarios.VALIDATION_SEED`` + i (inside the training range 0-499999, disjoint from
the held-out evaluation seeds >= 900000). Score (``agents.metrics.target_score``) = mean of
(rms carbody lateral acceleration, max leading-wheelset amplitude), each relative to the
passive wagon on the same seeds; the lowest wins. ``--copy-to`` copies the
winner as ``model.zip`` + ``vecnormalize.pkl``. Prints one line per checkpoint.
"""

from __future__ import annotations

import argparse
import re
import shutil
from pathlib import Path
from typing import Any

from agents.metrics import score_on_validation_seeds
from agents.train import load_policy, vecnormalize_path_for
from wagon_env.cli import run_module
from wagon_env.io import atomic_write


def _steps(path: Path) -> int:
    """Training steps of a checkpoint ``rl_model_<n>_steps.zip``."""
    return int(re.findall(r"\d+", path.stem)[0])


def score_checkpoints(run_dir: str | Path, scenario: str = "laden_120_kx3ky3_low",
                      episodes: int = 4) -> list[dict[str, Any]]:
    """Rows (steps, path, rms_carbody_lat_acc, max_wheelset_lat_amp, score), by steps."""

    ckpts = sorted(Path(run_dir, "checkpoints").glob("rl_model_*_steps.zip"), key=_steps)
    if not ckpts:
        raise FileNotFoundError(f"no checkpoints under {Path(run_dir) / 'checkpoints'}")
    rows = []
    candidates = ((path, load_policy(path)) for path in ckpts)
    for path, m, score in score_on_validation_seeds(candidates, scenario, episodes):
        rows.append({"steps": _steps(path), "path": path,
                     "rms_carbody_lat_acc": m["rms_carbody_lat_acc"],
                     "max_wheelset_lat_amp": m["max_wheelset_lat_amp"], "score": score})
        print(f"{rows[-1]['steps']:>9d} steps: rms acc {m['rms_carbody_lat_acc']:.3f} m/s^2, "
              f"max amp {m['max_wheelset_lat_amp'] * 1e3:.2f} mm, score {score:.3f}",
              flush=True)
    return rows


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env select-checkpoint``."""
    parser.add_argument("run_dir")
    parser.add_argument("--scenario", default="laden_120_kx3ky3_low")
    parser.add_argument("--episodes", type=int, default=4)
    parser.add_argument("--copy-to", default=None)


def run(args: argparse.Namespace) -> int:
    """``wagon-env select-checkpoint``."""
    if args.episodes < 1:
        raise SystemExit(f"--episodes = {args.episodes}: must be >= 1")
    rows = score_checkpoints(args.run_dir, args.scenario, args.episodes)
    best = min(rows, key=lambda r: r["score"])
    print(f"best: {best['path']} (score {best['score']:.3f})")
    if args.copy_to:
        dest = Path(args.copy_to)
        for src, name in ((best["path"], "model.zip"),
                          (vecnormalize_path_for(best["path"]), "vecnormalize.pkl")):
            with open(src, "rb") as fin:  # temp file + rename: no half-copied model
                atomic_write(dest / name, lambda fout, fin=fin: shutil.copyfileobj(fin, fout))
        print(f"copied to {dest / 'model.zip'} and {dest / 'vecnormalize.pkl'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.select_checkpoint", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
