"""``wagon-env stability``: linear stability on ideal tangent track over a speed sweep.

    wagon-env stability --config kbps_empty --speeds 40:240:5 --out DIR [--set field=value]

Linearises the model at steady rolling (friction elements stuck, contact centred;
``analysis.linearise``) at every speed, names the modes (``analysis.stability``) and writes
``DIR/stability.csv`` (speed_kmh, mode, frequency_hz, damping_ratio, growth_rate,
dominant_states), ``DIR/root_locus.png`` and ``DIR/damping.png``; prints
``linear critical speed: X km/h (mode ...)`` or ``linear critical speed: above Y km/h``.
``--sensitivity`` adds ``DIR/sensitivity.md`` (one estimate changed at a time).
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from wagon_env.units import KMH_PER_M_S


def parse_speeds(text: str) -> np.ndarray:
    """``"40:240:5"`` (start:stop:step, stop included) or ``"60,80,100"`` -> speeds [km/h]."""
    try:
        if ":" in text:
            start, stop, step = (float(s) for s in text.split(":"))
            if not (step > 0 and stop >= start):
                raise ValueError
            values = start + step * np.arange(int(math.floor((stop - start) / step + 1e-9)) + 1)
        else:
            values = np.array([float(s) for s in text.split(",") if s.strip()])
    except ValueError:
        raise ValueError(f"--speeds {text!r}: expected START:STOP:STEP with STEP > 0 and "
                         "STOP >= START, or a comma list, in km/h") from None
    if values.size == 0 or not np.all((values > 0) & (values <= 400)):
        raise ValueError(f"--speeds {text!r}: speeds must lie in (0, 400] km/h")
    return values


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="kbps_empty", help="wagon config (configs/wagons)")
    parser.add_argument("--speeds", default="40:240:5",
                        help="START:STOP:STEP or comma list [km/h] (default 40:240:5)")
    parser.add_argument("--out", default="runs/stability", help="output folder")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        help="config override, e.g. --set geometry.link_height=1.1")
    parser.add_argument("--sensitivity", action="store_true",
                        help="also write DIR/sensitivity.md: v_lin of empty and laden with one "
                             "estimate changed at a time (analysis.stability_sensitivity, "
                             "~1 min)")


def run(args: argparse.Namespace) -> int:
    from wagon_env.analysis.stability import plot_stability, stability_sweep, write_csv
    from wagon_env.sim.cli_simulate import parse_overrides

    speeds = parse_speeds(args.speeds)
    overrides = parse_overrides(args.set)
    out = Path(args.out)
    t0 = time.perf_counter()
    sweep = stability_sweep(args.config, speeds / KMH_PER_M_S, overrides)
    wall = time.perf_counter() - t0
    write_csv(sweep, out / "stability.csv")
    plot_stability(sweep, out / "root_locus.png", out / "damping.png")
    print(f"{speeds.size} speeds in {wall:.1f} s; wrote {out / 'stability.csv'}, "
          f"{out / 'root_locus.png'}, {out / 'damping.png'}")
    print(sweep.summary())
    if args.sensitivity:
        from wagon_env.analysis.stability_sensitivity import markdown, sensitivity_table
        from wagon_env.io import atomic_write_text

        lines = markdown(sensitivity_table())
        atomic_write_text(out / "sensitivity.md", "\n".join(lines) + "\n")
        print("\n".join(lines))
    return 0
