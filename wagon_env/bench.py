"""``wagon-env bench contact|sim|env``: throughput benchmarks, measured after compilation."""

from __future__ import annotations

import argparse
import importlib
import os

TARGETS = {
    "contact": "wagon_env.contact.bench",
    "sim": "wagon_env.sim.bench",
    "env": "wagon_env.envs.bench",
}


def load_average() -> str:
    """The 1, 5 and 15 min load averages (/proc/loadavg) and the number of cores, one line."""
    try:
        one, five, fifteen = os.getloadavg()
    except OSError:
        return "load average unavailable"
    return f"load average {one:.2f} {five:.2f} {fifteen:.2f} on {os.cpu_count()} cores"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("target", choices=sorted(TARGETS), help="what to benchmark")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions (best is reported)")
    parser.add_argument("--breakdown", action="store_true",
                        help="sim only: ns per call of every subsystem of the right-hand side")


def run(args: argparse.Namespace) -> int:
    if args.breakdown and args.target != "sim":
        raise SystemExit("--breakdown applies to 'wagon-env bench sim' only")
    module = importlib.import_module(TARGETS[args.target])
    if args.target == "sim":
        return int(module.main(repeat=args.repeat, breakdown_table=args.breakdown) or 0)
    return int(module.main(repeat=args.repeat) or 0)
