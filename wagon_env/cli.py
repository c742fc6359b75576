"""``wagon-env`` command line: one subcommand per job, each implemented in its own module.

Every command module exposes ``add_arguments(parser)`` and ``run(args) -> int``; only the
module of the chosen command is imported, so ``wagon-env --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable

# command -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "simulate": ("wagon_env.sim.cli_simulate", "run the passive wagon, write npz + PNG"),
    "bifurcation": ("wagon_env.analysis.cli_bifurcation", "speed-ramp limit cycles (Fig. 25)"),
    "curve": ("wagon_env.analysis.cli_curve", "quasi-static curving, R400 (Fig. 49)"),
    "stability": ("wagon_env.analysis.cli_stability",
                  "linear stability: eigenvalues, modes, linear critical speed"),
    "validate": ("wagon_env.analysis.cli_validate", "write docs/VALIDATION.md against the thesis"),
    "contact": ("wagon_env.contact.report", "PNGs of delta-r, contact angle, conicity, EN 15302"),
    "suspension": ("wagon_env.suspension.report", "PNGs of the suspension hysteresis loops"),
    "bench": ("wagon_env.bench", "benchmarks: contact | sim | env"),
    "train": ("agents.train", "train an SB3 agent on the damping env"),
    "evaluate": ("agents.evaluate", "passive vs active evaluation"),
    "passive-sweep": ("agents.passive_sweep", "best viscous damper setting (viscous-best)"),
    "select-checkpoint": ("agents.select_checkpoint",
                          "pick a training run's checkpoint on validation seeds"),
}


def _top_parser() -> argparse.ArgumentParser:
    lines = "\n".join(f"  {name:<12} {text}" for name, (_, text) in COMMANDS.items())
    return argparse.ArgumentParser(
        prog="wagon-env",
        description="Two-axle freight wagon simulator and active-damping environment.",
        epilog="commands:\n" + lines + "\n\n'wagon-env COMMAND --help' for a command's options.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def run_module(prog: str, doc: str | None,
               add_arguments: Callable[[argparse.ArgumentParser], None],
               run: Callable[[argparse.Namespace], int], argv: list[str] | None = None) -> int:
    """``python -m <module>`` entry of a command module (its doc as the help text)."""
    parser = argparse.ArgumentParser(prog=prog, description=doc,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser)
    return int(run(parser.parse_args(argv)) or 0)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    top = _top_parser()
    if not argv or argv[0] in ("-h", "--help"):
        top.print_help()
        return 0 if argv else 2
    name = argv[0]
    if name not in COMMANDS:
        top.error(f"unknown command {name!r}; choose one of {sorted(COMMANDS)}")
    module_name, text = COMMANDS[name]
    module = importlib.import_module(module_name)
    parser = argparse.ArgumentParser(prog=f"wagon-env {name}", description=text)
    module.add_arguments(parser)
    args = parser.parse_args(argv[1:])
    try:
        return int(module.run(args) or 0)
    except ValueError as exc:  # configuration and input errors: clear message, no traceback
        print(f"wagon-env {name}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
