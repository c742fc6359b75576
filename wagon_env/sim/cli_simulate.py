"""``wagon-env simulate``: run the wagon, write the outputs (npz) and a PNG beside them."""

from __future__ import annotations

import argparse
from pathlib import Path

from wagon_env.config import parse_overrides
from wagon_env.io import derived
from wagon_env.sim.plots import plot_time_series, summary
from wagon_env.units import KMH_PER_M_S
from wagon_env.vehicle.params import DEFAULT_SPEED


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="kbps_laden", help="wagon config (configs/wagons)")
    parser.add_argument("--speed", type=float, default=DEFAULT_SPEED * KMH_PER_M_S,
                        help="speed [km/h]")
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time [s]")
    parser.add_argument("--track", default="tangent_kick", help="track config (configs/tracks)")
    parser.add_argument("--seed", type=int, default=None, help="irregularity seed")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        help="config override, e.g. --set contact.mu=0.3 (repeatable)")
    parser.add_argument("--out", default="runs/run.npz", help="output npz (PNG written beside)")
    parser.add_argument("--no-progress", action="store_true")


def run(args: argparse.Namespace) -> int:
    from wagon_env.sim.simulator import Simulator

    sim = Simulator(args.config, speed=args.speed / KMH_PER_M_S, track=args.track,
                    overrides=parse_overrides(args.set), track_seed=args.seed)
    sample = sim.record_every * sim.dt
    if not args.duration >= sample:  # finite and > 0 checked by the dispatcher
        raise ValueError(f"--duration = {args.duration} s is shorter than one output sample "
                         f"(simulation.output_interval = {sample:g} s)")
    sim.reset()
    res = sim.run(args.duration, progress=not args.no_progress)
    out = Path(args.out)
    res.save(out)
    png = derived(out, ".png")  # never the data file itself (--out x.png)
    plot_time_series(res, png)
    s = summary(res)
    print(f"wrote {out} ({res.n_samples} samples) and {png}")
    print(f"max wheelset lateral (from the design line, rail kicks included) "
          f"{s['max_wheelset_lat_amp'] * 1e3:.2f} mm, "
          f"rms carbody lateral acc {s['rms_carbody_lat_acc']:.3f} m/s^2, "
          f"max |Y| {s['max_Y'] / 1e3:.1f} kN, max Q {s['max_Q'] / 1e3:.1f} kN")
    return 0
