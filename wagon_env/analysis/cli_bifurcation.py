"""``wagon-env bifurcation``: speed-ramp limit cycles (thesis ch. 5, Fig. 25).

    wagon-env bifurcation --config kbps_empty --out runs/bif [--set field=value ...]
        [--step 1] [--vmax 160 --vmin 50] [--both] [--variant "label:f=v,f=v" ...]

Writes one CSV per ramp (``<case>_<down|up>.csv``) and the four-panel PNG ``bifurcation.png``
into ``--out``; ramps (down, up, several configs/variants) run in parallel on the executor
(``--executor local``: ``--workers`` processes; ``--executor ray [--ray-address ...]``: Ray
tasks), the same numbers on either.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from wagon_env.analysis.limit_cycle import (
    ConvergenceCriterion,
    RampCase,
    ramp_settings,
    run_cached,
)
from wagon_env.units import KMH_PER_M_S


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", action="append", default=None,
                        help="wagon config (configs/wagons); repeat for several cases "
                             "(default kbps_empty)")
    parser.add_argument("--out", default="runs/bifurcation", help="output folder")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        help="config override for every case, e.g. --set contact.mu=0.3")
    parser.add_argument("--variant", action="append", default=[], metavar="LABEL:F=V,F=V",
                        help="extra case per config with these overrides, beside the "
                             "reference case (repeatable)")
    parser.add_argument("--track", default="tangent_kick", help="track with the kick")
    parser.add_argument("--step", type=float, default=1.0, help="speed step [km/h]")
    parser.add_argument("--vmax", type=float, default=160.0, help="highest speed [km/h]")
    parser.add_argument("--vmin", type=float, default=50.0, help="lowest speed [km/h]")
    parser.add_argument("--both", action="store_true",
                        help="also the up-ramp vmin -> vmax (thesis 'o')")
    parser.add_argument("--up-only", action="store_true", help="only the up-ramp")
    parser.add_argument("--window", type=float, default=2.0, help="convergence window [s]")
    parser.add_argument("--tmin", type=float, default=6.0, help="minimum time per speed [s]")
    parser.add_argument("--tmax", type=float, default=30.0, help="maximum time per speed [s]")
    parser.add_argument("--tol", type=float, default=2.0,
                        help="amplitude tolerance between windows [%%]")
    parser.add_argument("--up-perturbation", type=float, default=0.2,
                        help="lateral offset of the leading wheelset added at every speed of "
                             "the up-ramp [mm]")
    parser.add_argument("--workers", type=int, default=2, help="parallel processes")
    parser.add_argument("--reuse", action="store_true",
                        help="reuse CSVs in --out whose case and model sources are unchanged")
    parser.add_argument("--no-progress", action="store_true")
    from wagon_env.executor import add_executor_arguments

    add_executor_arguments(parser, workers=False)


def parse_variant(text: str) -> tuple[str, dict[str, Any]]:
    """``"label:f=v,f=v"`` -> (label, overrides); values parsed as YAML scalars."""
    from wagon_env.config import parse_overrides

    if ":" not in text:
        raise ValueError(f"variant {text!r} must look like LABEL:FIELD=VALUE[,FIELD=VALUE]")
    label, rest = text.split(":", 1)
    label = label.strip()
    if not label or not label.replace("-", "").replace(".", "").isalnum():
        raise ValueError(f"variant label {label!r} must be alphanumeric (with - or .)")
    items = [s for s in rest.split(",") if s.strip()]
    return label, parse_overrides(items)


def build_cases(args: argparse.Namespace) -> list[RampCase]:
    """Ramp cases from the command line (configs x variants x directions)."""
    from wagon_env.config import parse_overrides

    for name, val in (("--step", args.step), ("--window", args.window), ("--tol", args.tol)):
        if not (val > 0 and math.isfinite(val)):
            raise ValueError(f"{name} = {val} must be > 0")
    if args.tmax < args.tmin or args.tmin < 0:
        raise ValueError(f"--tmin {args.tmin} / --tmax {args.tmax}: need 0 <= tmin <= tmax")
    common = parse_overrides(args.set)
    variants = [("", {})] + [parse_variant(v) for v in args.variant]  # reference + variants
    crit = ConvergenceCriterion(window=args.window, t_min=args.tmin, t_max=args.tmax,
                                rel_tol=args.tol / 100.0)
    directions = ["up"] if args.up_only else (["down", "up"] if args.both else ["down"])
    cases = []
    for config in args.config or ["kbps_empty"]:
        for label, extra in variants:
            name = config if not label else f"{config}-{label}"
            for d in directions:
                s = ramp_settings(d, args.vmin, args.vmax, args.step,
                                  up_perturbation=args.up_perturbation * 1e-3,
                                  convergence=crit)
                cases.append(RampCase(f"{name}_{d}", config, {**common, **extra}, d,
                                      args.track, s))
    return cases


def run(args: argparse.Namespace) -> int:
    from wagon_env.analysis.plots import plot_bifurcation
    from wagon_env.config import load_yaml

    cases = build_cases(args)
    from wagon_env.vehicle.params import load_config

    for c in cases:  # validate every config before the long run starts
        load_config(c.config, c.overrides)
    load_yaml(args.track, folder="tracks")

    out = Path(args.out)
    from wagon_env.analysis.cli_ramps import ramp_executor, report_runaways

    with ramp_executor(args, cases) as executor:
        results = run_cached(cases, out, reuse=args.reuse, workers=args.workers,
                             progress=not args.no_progress, desc="bifurcation",
                             executor=executor)
    downs = [r.critical_speed for r in results if r.direction == "down"]
    png = out / "bifurcation.png"
    title = ", ".join(sorted({c.config for c in cases}))
    if args.set:
        title += " | " + ", ".join(args.set)
    plot_bifurcation(results, png, title=f"speed ramp: {title}", vlines=downs)
    for r in results:
        classes = sorted(set(r.attractor) - {"none"})
        line = f"{r.name}: {len(r)} speeds, {r.wall_time:.0f} s wall"
        if r.direction == "down":
            vc = r.critical_speed
            line += (f", non-linear critical speed {vc * KMH_PER_M_S:.0f} km/h" if math.isfinite(vc)
                     else ", no surviving oscillation")
        line += f", attractors: {', '.join(classes) or 'none'}"
        if r.failure:
            line += f"; STOPPED at {r.failure}"
        print(line)
    print(f"wrote {len(results)} CSV and {png}")
    return report_runaways("bifurcation", [(r.name, r.failure, f"{len(r)} speeds kept in "
                                            f"{r.name}.csv") for r in results], out)


