"""``wagon-env bench contact|sim|env``: throughput benchmarks, measured after compilation;
``wagon-env bench cold``: cold and warm start of a fresh process (``coldstart.py``)."""

from __future__ import annotations

import argparse
import importlib
import os

TARGETS = {
    "contact": "wagon_env.contact.bench",
    "sim": "wagon_env.sim.bench",
    "env": "wagon_env.envs.bench",
    "cold": "wagon_env.coldstart",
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
    parser.add_argument("--repeat", type=int, default=None,
                        help="repetitions (best is reported; default 3, cold: 1)")
    parser.add_argument("--breakdown", action="store_true",
                        help="sim only: ns per call of every subsystem of the right-hand side")
    parser.add_argument("--threads", type=int, default=None,
                        help="cold only: NUMBA_NUM_THREADS of the measured process")


def run(args: argparse.Namespace) -> int:
    if args.breakdown and args.target != "sim":
        raise SystemExit("--breakdown applies to 'wagon-env bench sim' only")
    if args.threads is not None and args.target != "cold":
        raise SystemExit("--threads applies to 'wagon-env bench cold' only")
    module = importlib.import_module(TARGETS[args.target])
    if args.target == "cold":
        return int(module.main(repeat=args.repeat or 1, threads=args.threads) or 0)
    repeat = 3 if args.repeat is None else args.repeat
    if args.target == "sim":
        return int(module.main(repeat=repeat, breakdown_table=args.breakdown) or 0)
    return int(module.main(repeat=repeat) or 0)
