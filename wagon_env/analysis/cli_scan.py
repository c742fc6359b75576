"""``wagon-env scan``: critical-speed map over a grid of config values (thesis ch. 5 ramps).

    wagon-env scan --config kbps_laden --grid suspension_cases.longitudinal=kx1,kx2,kx3,kx4,kx5
        --grid suspension_cases.lateral=ky1,ky2,ky3,ky4,ky5 --out runs/scan
        [--step 2] [--vmax 160 --vmin 50] [--policy NAME] [--executor local|ray]

Writes ``scan.csv`` and ``scan.png`` (heat map for two grid fields, line plot for one).
``scan.csv`` is a results store (:mod:`wagon_env.store`): one row per point keyed by its
inputs, added as each point finishes under a file lock; rows of earlier runs (other values
of the same fields, other ramp settings) are kept, so an interrupted scan resumes and a scan
with another grid adds its rows. A scan.csv over other fields is refused (exit 2); a damaged
one is moved aside with a warning. A ramp that ran away exits 3, its row kept.

``--policy`` names a policy of the agents package: ``wagon-env scan`` runs through
``agents.cli_scan``, which resolves the spec and hands :func:`run` a ``policy_ramp``
factory; this module imports no policy code.
"""

from __future__ import annotations

import argparse
import functools
import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

from wagon_env.executor import add_executor_arguments, executor_from_args
from wagon_env.units import KMH_PER_M_S


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="kbps_laden", help="wagon config (configs/wagons)")
    parser.add_argument("--grid", action="append", default=[], metavar="FIELD=V1,V2,...",
                        help="scanned config field and its values (once or twice)")
    parser.add_argument("--out", default="runs/scan", help="output folder")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        help="config override for every point")
    parser.add_argument("--track", default="tangent_kick", help="track with the kick")
    parser.add_argument("--step", type=float, default=2.0, help="ramp speed step [km/h]")
    parser.add_argument("--vmax", type=float, default=160.0, help="top of the ramp [km/h]")
    parser.add_argument("--vmin", type=float, default=50.0, help="bottom of the ramp [km/h]")
    parser.add_argument("--window", type=float, default=2.0, help="convergence window [s]")
    parser.add_argument("--tmin", type=float, default=6.0, help="minimum time per speed [s]")
    parser.add_argument("--tmax", type=float, default=30.0, help="maximum time per speed [s]")
    parser.add_argument("--twin", choices=("auto", "on", "off"), default="auto",
                        help="also the 140 km/h carbody-branch twin ramp (auto: for empty "
                             "wagons, as the validation does)")
    parser.add_argument("--policy", default=None,
                        help="controller in the loop: a policy name of the evaluation "
                             "(passive, kbps, skyhook, lqr, reference, ...) or a model zip; "
                             "runs the evaluation's controlled ramp (--step, --hold)")
    parser.add_argument("--hold", type=float, default=6.0,
                        help="seconds per speed of the controlled ramp (--policy)")
    parser.add_argument("--fresh", action="store_true",
                        help="ignore finished points in --out/scan.csv")
    parser.add_argument("--no-progress", action="store_true")
    add_executor_arguments(parser)


#: ``(spec, step_kmh, hold) -> PolicyRamp`` (checks the spec first; ``agents.cli_scan``)
PolicyRampFactory = Callable[[str, float, float], Any]


def build_tasks(args: argparse.Namespace, policy_ramp: PolicyRampFactory | None = None
                ) -> tuple[object, list]:
    """(grid, tasks) of the command line, every config checked before any run."""
    from wagon_env.analysis.limit_cycle import ConvergenceCriterion
    from wagon_env.analysis.scan import parse_grid, scan_tasks
    from wagon_env.vehicle.params import load_config
    from wagon_env.warm import parse_overrides

    for name, val in (("--step", args.step), ("--window", args.window), ("--hold", args.hold)):
        if not (math.isfinite(val) and val > 0):
            raise ValueError(f"{name} = {val}: must be a finite value > 0")
    if not 0 < args.vmin < args.vmax:
        raise ValueError(f"--vmin {args.vmin} / --vmax {args.vmax} km/h: need 0 < vmin < vmax")
    grid = parse_grid(args.grid)
    policy = None
    if args.policy is not None:
        if policy_ramp is None:
            raise ValueError(f"--policy {args.policy!r}: policies come from the agents "
                             "package; run 'wagon-env scan' (agents.cli_scan)")
        policy = policy_ramp(args.policy, args.step, args.hold)
    crit = ConvergenceCriterion(window=args.window, t_min=args.tmin, t_max=args.tmax)
    twin = {"auto": None, "on": True, "off": False}[args.twin]
    tasks = scan_tasks(args.config, grid, overrides=parse_overrides(args.set),
                       vmax_kmh=args.vmax, vmin_kmh=args.vmin, step_kmh=args.step,
                       convergence=crit, track=args.track, twin=twin, policy=policy)
    for t in tasks:  # bad grid values fail here, naming the field, before the long run
        load_config(t.config, t.overrides)
    return grid, tasks


def run(args: argparse.Namespace, policy_ramp: PolicyRampFactory | None = None) -> int:
    """The scan of ``args``; ``policy_ramp`` resolves ``--policy`` (see the module doc)."""
    from tqdm import tqdm

    from wagon_env.analysis.scan import (
        contact_jobs,
        plot_scan,
        read_csv,
        run_point,
        write_csv,
    )
    from wagon_env.warm import warm_cache

    grid, tasks = build_tasks(args, policy_ramp)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, png = out / "scan.csv", out / "scan.png"
    rows = {} if args.fresh else read_csv(csv_path, grid, tasks)
    todo = [t for t in tasks if t.index not in rows]
    warm = functools.partial(warm_cache, contact_jobs(tasks))
    executor = executor_from_args(args, warm=warm)
    title = f"{args.config}" + (f", policy {args.policy}" if args.policy else ", passive")
    title += f": ramp {args.vmax:g} -> {args.vmin:g} km/h, step {args.step:g} km/h"
    bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), unit="point", desc="scan",
               disable=args.no_progress)

    def finished(_: int, row: dict) -> None:
        rows[row["index"]] = row
        write_csv(csv_path, grid, rows)
        vc = row["critical_speed"] * KMH_PER_M_S
        bar.set_postfix_str(f"{row['point']}: " + (f"{vc:.0f} km/h" if math.isfinite(vc)
                                                   else "stable"))
        bar.update(1)

    with executor:
        try:
            executor.map(run_point, todo, on_result=finished)
        finally:
            bar.close()
            write_csv(csv_path, grid, rows)
            if rows:
                plot_scan(grid, rows, png, title=title, vmax_kmh=args.vmax)
    wall = sum(r["wall_time"] for r in rows.values())
    print(f"{len(rows)} points ({len(tasks) - len(todo)} kept from an earlier run), "
          f"{wall:.0f} s of ramp wall time; wrote {csv_path} and {png}")
    from wagon_env.analysis.cli_ramps import report_runaways

    passive = args.policy is None  # a controlled ramp's stops are its measured outcome
    return report_runaways("scan", [(str(r["point"]), r.get("failure", "") if passive else "",
                                     "its row kept in scan.csv") for r in rows.values()], out)
