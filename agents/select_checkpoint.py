"""Pick the checkpoint of a training run by the issue-7 target metrics on validation seeds.

    python -m agents.select_checkpoint runs/reference --copy-to agents/reference
    wagon-env select-checkpoint runs/reference --copy-to agents/reference
    python -m agents.select_checkpoint runs/general_s0 \
        --scenario laden_120_kx3ky3_low empty_100_kx3ky3_low --require-safe

Every ``checkpoints/rl_model_<n>_steps.zip`` of the run (with its VecNormalize file) runs
``--episodes`` episodes of each ``--scenario`` (default: the laden 120 km/h target only) on
the validation irregularity seeds ``agents.scenarios.VALIDATION_SEED`` + i (100000-100003:
inside the training range 0-499999, disjoint from the held-out evaluation seeds >= 900000).
Score per scenario (``agents.metrics.target_score``) = mean of (rms carbody lateral
acceleration, max leading-wheelset amplitude), each relative to the passive wagon on the same
seeds; the run's score is the mean over the scenarios; the lowest wins. ``--require-safe``
(the generalist: empty and laden) prefers the checkpoints that stay inside the EN 14363
limits in every scenario (max Y/Q < 0.8, min Q/Q0 > 0.1: no wheel lift), if any does. The
env observes what the run was trained on (the ``observation`` of its ``config.yml`` preset,
e.g. ``sensors_load``). A scenario ``<scenario>@<condition>`` runs under a sim-to-real
condition of ``agents.robustness`` (``latency_20ms``, ``noise_x2``, a fault, ...), passive
too: a policy's robustness can be part of its selection, on the validation seeds.
``--smooth-check`` also runs every checkpoint through ``agents.smooth_track`` (ideal tangent
track, a 4 mm kick, three loads at 60-160 km/h; ``--smooth-loads`` names other kx2/ky2
scenarios, e.g. a policy for one load on both conicities) and prefers, among the rows
``--require-safe`` keeps, those with no oscillation where passive has none. ``--copy-to``
copies the winner as ``model.zip`` + ``vecnormalize.pkl``. Prints one line per checkpoint
and scenario.
"""

from __future__ import annotations

import argparse
import logging
import re
import shutil
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

from agents.metrics import score_on_validation_seeds
from agents.train import load_policy, vecnormalize_path_for
from wagon_env.cli import run_module
from wagon_env.io import atomic_write, atomic_write_text, check_output
from wagon_env.yaml_load import read_yaml

log = logging.getLogger(__name__)

DEFAULT_SCENARIO = "laden_120_kx3ky3_low"
#: EN 14363 limits of the safety preference: max Y/Q below, min Q/Q0 above
Y_OVER_Q_LIMIT = 0.8
WHEEL_LOAD_RATIO_MIN = 0.1


def _steps(path: Path) -> int:
    """Training steps of a checkpoint ``rl_model_<n>_steps.zip``."""
    return int(re.findall(r"\d+", path.stem)[0])


def run_observation(run_dir: str | Path) -> dict[str, Any]:
    """Env keywords that give the observation set the run was trained on (from its
    ``config.yml``: preset + env_kwargs); empty when the run has no config (``sensors``)."""
    from wagon_env.envs.presets import load_preset

    path = Path(run_dir, "config.yml")
    if not path.exists():
        return {}
    cfg = read_yaml(path, "run config")
    observation = load_preset(cfg["preset"], cfg.get("env_kwargs") or {})["observation"]
    return {"observation": observation}


def condition_of(name: str) -> tuple[str, dict[str, Any]]:
    """(scenario, the env's ``realism`` block) of a validation scenario name: a scenario, or
    ``<scenario>@<condition>`` with a condition of ``agents.robustness.conditions()`` (e.g.
    ``empty_100_kx3ky3_low@latency_20ms``: the scenario with 20 ms of latency; passive runs
    under it too)."""
    from agents.robustness import conditions

    scenario, _, condition = name.partition("@")
    if not condition:
        return scenario, {}
    table = conditions()
    if condition not in table:
        raise ValueError(f"--scenario {name!r}: condition {condition!r} is not one of "
                         f"{', '.join(table)}")
    return scenario, table[condition]


def is_safe(m: dict[str, float]) -> bool:
    """Inside the EN 14363 limits: max Y/Q < 0.8 and no wheel lift (min Q/Q0 > 0.1)."""
    return (m["max_Y_over_Q"] < Y_OVER_Q_LIMIT
            and m["min_wheel_load_ratio"] > WHEEL_LOAD_RATIO_MIN)


def score_checkpoints(run_dir: str | Path, scenario: str | Sequence[str] = DEFAULT_SCENARIO,
                      episodes: int = 4, smooth_check: bool = False,
                      smooth_loads: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Rows (steps, path, score, safe, and per scenario ``<scenario>/<metric>``:
    rms_carbody_lat_acc, max_wheelset_lat_amp, max_Y_over_Q, min_wheel_load_ratio, score),
    by steps. ``score`` is the mean of the scenarios' scores, ``safe`` whether every
    scenario passes :func:`is_safe`; with ``smooth_check`` also ``smooth`` (the
    ``agents.smooth_track`` verdict on ``smooth_loads``, default its ``LOADS``),
    ``smooth_excess`` [m] and ``smooth_worst``."""
    scenarios = [scenario] if isinstance(scenario, str) else list(scenario)
    if not scenarios:
        raise ValueError("score_checkpoints: give at least one scenario")
    ckpts = sorted(Path(run_dir, "checkpoints").glob("rl_model_*_steps.zip"), key=_steps)
    if not ckpts:
        raise FileNotFoundError(f"no checkpoints under {Path(run_dir) / 'checkpoints'}")
    env_kwargs = run_observation(run_dir)
    realism = [condition_of(name) for name in scenarios]   # a bad name fails before a run
    rows = {path: {"steps": _steps(path), "path": path, "safe": True, "score": 0.0}
            for path in ckpts}
    for name, (scenario_name, block) in zip(scenarios, realism):
        candidates = ((path, load_policy(path)) for path in ckpts)
        kw = {**env_kwargs, "realism": block} if block else env_kwargs
        for path, m, score in score_on_validation_seeds(candidates, scenario_name, episodes,
                                                        kw):
            row = rows[path]
            for key in ("rms_carbody_lat_acc", "max_wheelset_lat_amp", "max_Y_over_Q",
                        "min_wheel_load_ratio"):
                row[f"{name}/{key}"] = m[key]
            row[f"{name}/score"] = score
            row["score"] += score / len(scenarios)
            row["safe"] = row["safe"] and is_safe(m)
            log.info("%9d steps %s: rms acc %.3f m/s^2, max amp %.2f mm, max Y/Q %.2f, "
                     "min Q/Q0 %.2f, score %.3f", row["steps"], name,
                     m["rms_carbody_lat_acc"], m["max_wheelset_lat_amp"] * 1e3,
                     m["max_Y_over_Q"], m["min_wheel_load_ratio"], score)
    if smooth_check:
        add_smooth_check(rows.values(), env_kwargs, smooth_loads)
    out = list(rows.values())
    if len(scenarios) > 1:
        for row in out:
            log.info("%9d steps: mean score %.3f%s", row["steps"], row["score"],
                     "" if row["safe"] else " (outside the EN 14363 limits)")
    return out


def add_smooth_check(rows: Iterable[dict[str, Any]], env_kwargs: dict[str, Any],
                     loads: Sequence[str] | None = None) -> None:
    """Add ``smooth``, ``smooth_excess`` and ``smooth_worst`` (``agents.smooth_track`` on
    ``loads``, default its ``LOADS``) to each row, the passive amplitudes computed once."""
    from agents import smooth_track

    loads = tuple(loads or smooth_track.LOADS)
    passive = smooth_track.passive_amplitudes(env_kwargs, loads)
    for row in rows:
        amp = smooth_track.amplitudes(load_policy(row["path"]), env_kwargs, loads)
        v = smooth_track.verdict(amp, passive)
        row.update(smooth=v["passed"], smooth_excess=v["excess"], smooth_worst=v["worst"])
        log.info("%9d steps smooth track: %s", row["steps"], "passed" if v["passed"] else
                 f"{v['excess'] * 1e3:.2f} mm above the bound at {v['worst']} km/h")


def write_scores(rows: Sequence[dict[str, Any]], path: str | Path,
                 best: dict[str, Any] | None = None) -> Path:
    """The rows of :func:`score_checkpoints` as CSV (atomically), ``chosen`` marking
    ``best``."""
    import csv
    import io

    keys = ["steps", "score", "safe", "chosen"]
    keys += [k for k in ("smooth", "smooth_excess", "smooth_worst") if any(k in r for r in rows)]
    keys += sorted({k for r in rows for k in r if "/" in k})
    buf = io.StringIO()
    writer = csv.DictWriter(buf, keys, extrasaction="ignore", lineterminator="\n")
    writer.writeheader()
    for r in rows:
        writer.writerow({**r, "chosen": best is not None and r["path"] == best["path"]})
    return atomic_write_text(path, buf.getvalue())


def best_checkpoint(rows: Sequence[dict[str, Any]], require_safe: bool = False
                    ) -> dict[str, Any]:
    """The lowest score; with ``require_safe`` among the safe rows when there are any, then
    (rows with a ``smooth`` verdict) among those that passed the smooth-track check when
    any did."""
    pool = list(rows)
    if require_safe:
        pool = _prefer(pool, lambda r: r["safe"],
                       "stays inside the EN 14363 limits in every scenario")
    pool = _prefer(pool, lambda r: r.get("smooth", True), "passes the smooth-track check")
    return min(pool, key=lambda r: r["score"])


def _prefer(pool: list[dict[str, Any]], keep: Callable[[dict[str, Any]], bool], what: str
            ) -> list[dict[str, Any]]:
    """The rows of ``pool`` that ``keep`` accepts, or all of them (with a warning) if none."""
    kept = [r for r in pool if keep(r)]
    if not kept:
        log.warning("no checkpoint %s: choosing among them all", what)
    return kept or pool


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env select-checkpoint``."""
    parser.add_argument("run_dir", help="training run folder (wagon-env train --out)")
    parser.add_argument("--scenario", nargs="+", default=[DEFAULT_SCENARIO],
                        help="validation scenario(s), e.g. laden_120_kx3ky3_low "
                        "empty_100_kx3ky3_low, or SCENARIO@CONDITION with a condition of "
                        "agents.robustness (e.g. empty_100_kx3ky3_low@latency_20ms); score: "
                        "the mean over them")
    parser.add_argument("--episodes", type=int, default=4,
                        help="validation episodes per checkpoint and scenario")
    parser.add_argument("--require-safe", action="store_true",
                        help="prefer checkpoints inside max Y/Q < 0.8 and min Q/Q0 > 0.1 in "
                        "every scenario")
    parser.add_argument("--smooth-check", action="store_true",
                        help="run each checkpoint on ideal tangent track (agents.smooth_track) "
                        "and prefer those without an oscillation where passive has none")
    parser.add_argument("--smooth-loads", nargs="+", default=None,
                        help="scenarios of the smooth-track check (default: "
                             "agents.smooth_track.LOADS, the three loads at kx2/ky2, low "
                             "conicity)")
    parser.add_argument("--csv", default=None,
                        help="write every checkpoint's scores here (steps, score, safe, "
                        "per scenario metrics; default: none)")
    parser.add_argument("--copy-to", default=None,
                        help="folder to copy the chosen model and its statistics to "
                        "(default: copy nothing)")


def run(args: argparse.Namespace) -> int:
    """``wagon-env select-checkpoint``."""
    if args.episodes < 1:
        raise SystemExit(f"--episodes = {args.episodes}: must be >= 1")
    if args.smooth_loads and not args.smooth_check:
        raise SystemExit("--smooth-loads needs --smooth-check")
    from agents.scenarios import parse_scenario

    for name in args.smooth_loads or ():  # a bad name fails before minutes of scoring
        parse_scenario(name)
    if args.csv:  # a bad output path fails before minutes of scoring
        check_output(args.csv, folder=False, field="--csv")
    import torch

    torch.set_num_threads(1)  # one episode at a time: more threads only contend
    rows = score_checkpoints(args.run_dir, args.scenario, args.episodes, args.smooth_check,
                             args.smooth_loads)
    best = best_checkpoint(rows, args.require_safe)
    print(f"best: {best['path']} (score {best['score']:.3f})")
    if args.csv:
        print(f"wrote {write_scores(rows, args.csv, best)}")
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
