"""``wagon-env`` command line: one subcommand per job, each implemented in its own module.

Every command module exposes ``add_arguments(parser)`` and ``run(args) -> int``; only the
module of the chosen command is imported, so ``wagon-env --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import math
import signal
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from wagon_env.exits import EXIT_INTERRUPTED, EXIT_SIMULATION

# command -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "simulate": ("wagon_env.sim.cli_simulate", "run the passive wagon, write npz + PNG"),
    "bifurcation": ("wagon_env.analysis.cli_bifurcation", "speed-ramp limit cycles (Fig. 25)"),
    "curve": ("wagon_env.analysis.cli_curve", "quasi-static curving, R400 (Fig. 49)"),
    "scan": ("agents.cli_scan", "critical-speed map over a grid of config values"),
    "warm-cache": ("wagon_env.warm", "build the tables and compile the kernels a job needs"),
    "identify": ("wagon_env.analysis.cli_identify",
                 "identify the link suspension on the declared calibration set (issue 23)"),
    "stability": ("wagon_env.analysis.cli_stability",
                  "linear stability: eigenvalues, modes, linear critical speed"),
    "validate": ("wagon_env.analysis.cli_validate", "write docs/VALIDATION.md against the thesis"),
    "contact": ("wagon_env.contact.report", "PNGs of delta-r, contact angle, conicity, EN 15302"),
    "suspension": ("wagon_env.suspension.report", "PNGs of the suspension hysteresis loops"),
    "bench": ("wagon_env.bench", "benchmarks: contact | sim | env | cold"),
    "train": ("agents.train", "train an SB3 (or --framework rllib) agent on the damping env"),
    "tune": ("agents.tune", "SB3 trainings as Ray Tune trials: seeds x hyperparameter grid"),
    "evaluate": ("agents.evaluate", "passive vs active evaluation"),
    "robustness": ("agents.robustness", "a policy under sensor noise, latency, actuator faults"),
    "passive-sweep": ("agents.passive_sweep", "best viscous damper setting (viscous-best)"),
    "tradeoff": ("agents.tradeoff", "critical speed vs curving wear, passive and active"),
    "zones": ("agents.zones", "EN 14363-style zone table on the route presets"),
    "results": ("agents.results", "regenerate every table and chart of docs/results"),
    "select-checkpoint": ("agents.select_checkpoint",
                          "pick a training run's checkpoint on validation seeds"),
}

#: help of the options that many commands share, for a command that gives none
COMMON_HELP: dict[str, str] = {
    "--no-progress": "no progress bar",
    "--seed": "random seed (env seeds start here)",
    "--out": "output folder",
    "--algo": "Stable-Baselines3 algorithm",
    "--device": "torch device of the policy",
    "--verbose": "SB3 verbosity (0: quiet, 1: training log)",
    "--episodes": "held-out episodes per policy and scenario",
    "--eval-episodes": "episodes per evaluation",
    "--scenarios": "scenario names <preset or load_km/h>_kx<i>ky<j>_<low|high>",
    "--scenario": "scenario name <preset or load_km/h>_kx<i>ky<j>_<low|high>",
    "--policies": "controllers, package policies, model zips or seed groups NAME=a.zip,b.zip",
}


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps the description's line breaks and ends every option's help with its default
    (unless the help already says what the default is; flags default to off)."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if (action.default is argparse.SUPPRESS or "default" in text
                or isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction,
                                       argparse._VersionAction))
                or not (action.option_strings or action.nargs in ("?", "*"))):
            return text
        return f"{text} (default: %(default)s)" if text else "(default: %(default)s)"


def command_parser(prog: str, description: str | None,
                   add_arguments: Callable[[argparse.ArgumentParser], None]
                   ) -> argparse.ArgumentParser:
    """The parser of one command: its module's options, the shared options' help filled in
    from ``COMMON_HELP``, every default shown in ``--help``."""
    parser = argparse.ArgumentParser(prog=prog, description=description,
                                     formatter_class=HelpFormatter)
    add_arguments(parser)
    add_common_arguments(parser)
    for action in parser._actions:
        if not action.help:
            action.help = next((COMMON_HELP[o] for o in action.option_strings
                                if o in COMMON_HELP), None)
    return parser


#: commands whose ``--out`` names a file; every other ``--out`` is a folder
FILE_OUTPUTS = {"simulate"}
#: the files a folder command writes in its ``--out`` (checked before the run starts)
FOLDER_OUTPUTS: dict[str, tuple[str, ...]] = {
    "scan": ("scan.csv", "scan.png"),
    "bifurcation": ("bifurcation.png",),
    "train": ("config.yml", "model.zip", "vecnormalize.pkl", "monitor.csv",
              "training_curve.png", "checkpoints", "eval"),
    "evaluate": ("evaluation.csv", "evaluation.md", "evaluation_episodes.csv"),
}
#: options whose large values run for hours or days: dest -> (largest value without
#: ``--allow-long``, unit)
LONG_RUN_LIMITS: dict[str, tuple[float, str]] = {
    "timesteps": (50_000_000, "environment steps"),
    "duration": (3600.0, "s of simulated time"),
    "episodes": (10_000, "episodes"),
    "tmax": (600.0, "s per speed"),
    "hold": (600.0, "s per speed"),
}


def _top_parser() -> argparse.ArgumentParser:
    width = max(map(len, COMMANDS)) + 1
    lines = "\n".join(f"  {name:<{width}} {text}" for name, (_, text) in COMMANDS.items())
    parser = argparse.ArgumentParser(
        prog="wagon-env",
        usage="wagon-env [-h] [--version] COMMAND [options]",
        description="Two-axle freight wagon simulator and active-damping environment.",
        epilog="commands:\n" + lines + "\n\n'wagon-env COMMAND --help' for a command's options.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=version_line(),
                        help="print the version of wagon_env and exit")
    return parser


def version_line() -> str:
    """``wagon-env X.Y.Z (env wagon_env/WagonDamping-vN)``: the package that runs."""
    from wagon_env import __version__
    from wagon_env.envs import ENV_ID

    return f"wagon-env {__version__} (env {ENV_ID})"


#: the loggers of the project's library code (``logging.getLogger(__name__)``; a module run
#: as ``python -m agents.x`` logs as ``__main__``)
LOGGERS = ("wagon_env", "agents", "__main__")


def configure_logging() -> None:
    """A command shows the library's messages (INFO and above of ``LOGGERS``) on stderr as
    plain lines; other libraries' loggers are left as they are."""
    for name in LOGGERS:
        logger = logging.getLogger(name)
        if not logger.handlers:
            handler = logging.StreamHandler()
            handler.setFormatter(logging.Formatter("%(message)s"))
            logger.addHandler(handler)
            logger.setLevel(logging.INFO)
            logger.propagate = False


def run_module(prog: str, doc: str | None,
               add_arguments: Callable[[argparse.ArgumentParser], None],
               run: Callable[[argparse.Namespace], int], argv: list[str] | None = None) -> int:
    """``python -m <module>`` entry of a command module (its doc as the help text)."""
    parser = command_parser(prog, doc, add_arguments)
    configure_logging()
    module = prog.split()[-1]
    name = next((cmd for cmd, (mod, _) in COMMANDS.items() if mod == module), module)
    return run_checked(name, run, parser.parse_args(argv))


def main(argv: list[str] | None = None) -> int:
    """Entry point of the console script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    top = _top_parser()
    if not argv or argv[0] in ("-h", "--help"):
        top.print_help()
        return 0 if argv else 2
    if argv[0] in ("--version", "-V"):
        print(version_line())
        return 0
    name = argv[0]
    if name not in COMMANDS:
        top.error(f"unknown command {name!r}; choose one of {sorted(COMMANDS)}")
    module_name, text = COMMANDS[name]
    try:
        module = importlib.import_module(module_name)
    except KeyboardInterrupt:  # Ctrl-C while the command's modules load: nothing ran yet
        print(interrupted(name, argparse.Namespace()), file=sys.stderr)
        return EXIT_INTERRUPTED
    configure_logging()
    parser = command_parser(f"wagon-env {name}", text, module.add_arguments)
    return run_checked(name, module.run, parser.parse_args(argv[1:]))


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """``--allow-long`` for every command with an option of ``LONG_RUN_LIMITS``."""
    dests = {a.dest for a in parser._actions}
    if "allow_long" not in dests and dests & set(LONG_RUN_LIMITS):
        parser.add_argument("--allow-long", action="store_true",
                            help="run values beyond the limits that guard against runs of "
                                 "hours or days (" + ", ".join(
                                     f"--{k} {int(v):,} {u}" for k, (v, u) in
                                     LONG_RUN_LIMITS.items() if k in dests) + ")")


def run_checked(name: str, run: Callable[[argparse.Namespace], int],
                args: argparse.Namespace) -> int:
    """Run a command after :func:`check_common_arguments`: bad input (``INPUT_ERRORS``)
    exits 2 with one line, a SimulationError exits 3 with one paragraph and its partial
    outputs, Ctrl-C exits 130 with one line saying what is kept and how to resume (also when
    the KeyboardInterrupt was raised where Python swallows it, e.g. inside a finaliser: the
    SIGINT is recorded by :class:`_InterruptWatch`)."""
    watch = _InterruptWatch()
    try:
        with watch:
            check_common_arguments(name, args)
            code = int(run(args) or 0)
        if not watch.received:
            return code
    except KeyboardInterrupt:
        pass
    except INPUT_ERRORS as exc:  # configuration and input errors: one line, no traceback
        print(f"wagon-env {name}: error: {input_error_text(exc)}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        sim = sys.modules.get("wagon_env.sim.simulator")  # loaded if it raised
        if sim is None or not isinstance(exc, sim.SimulationError):
            raise
        print(simulation_failure(name, args, exc), file=sys.stderr)
        return EXIT_SIMULATION
    print(interrupted(name, args), file=sys.stderr)
    return EXIT_INTERRUPTED


class _InterruptWatch:
    """While active, SIGINT raises KeyboardInterrupt as Python's default handler does and is
    also counted in ``received``, so that a Ctrl-C whose exception some code swallowed still
    ends the command with exit 130. Installed only over Python's default handler (a process
    that ignores SIGINT, e.g. started in the background, keeps ignoring it); outside the main
    thread it does nothing."""

    def __init__(self) -> None:
        self.received = 0
        self._previous: Any = None

    def _handle(self, signum: int, frame: Any) -> None:
        self.received += 1
        raise KeyboardInterrupt

    def __enter__(self) -> _InterruptWatch:
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *exc: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = None


#: exceptions that mean bad input (exit 2, one line): invalid values, paths that are missing,
#: folders or unreadable, an optional extra that is not installed (its message says how)
INPUT_ERRORS = (ValueError, FileNotFoundError, IsADirectoryError, NotADirectoryError,
                PermissionError, ModuleNotFoundError)


def input_error_text(exc: BaseException) -> str:
    """The one line of an input error (an OSError with its path, a missing module with its
    install hint)."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        return f"{exc.filename}: {exc.strerror}"
    if isinstance(exc, ModuleNotFoundError) and "pip install" not in str(exc):
        return (f"{exc} (an optional dependency: install the extra that brings it, e.g. "
                f"pip install 'wagon_env[train]')")
    return " ".join(str(exc).split()) or type(exc).__name__


def check_common_arguments(name: str, args: argparse.Namespace) -> None:
    """Checks before any work: ``--out`` can be written (a file for ``FILE_OUTPUTS``, with
    every sibling the run writes: its PNG and its partial file; else a folder, whose stale
    temp files of killed writers are swept, with the ``FOLDER_OUTPUTS`` in it), ``--duration``
    is a finite positive time and no value of ``LONG_RUN_LIMITS`` is exceeded without
    ``--allow-long``."""
    from wagon_env.io import check_output, check_outputs, sweep_temps

    out = getattr(args, "out", None)
    if out is not None and name in FILE_OUTPUTS:
        check_outputs(file_outputs(name, out), field="--out")
    elif out is not None:
        check_output(out, folder=True, field="--out")
        folders = ("checkpoints", "eval")
        files = [Path(out, f) for f in FOLDER_OUTPUTS.get(name, ()) if f not in folders]
        check_outputs([*files, partial_path(name, out)], field="--out")
        for sub in (f for f in FOLDER_OUTPUTS.get(name, ()) if f in folders):
            check_output(Path(out, sub), folder=True, field="--out")
        if Path(out).is_dir():
            sweep_temps(out)
    duration = getattr(args, "duration", None)
    if duration is not None and not (math.isfinite(duration) and duration > 0.0):
        raise ValueError(f"--duration = {duration} s: must be a finite time > 0 s")
    for dest, (limit, unit) in LONG_RUN_LIMITS.items():
        value = getattr(args, dest, None)
        if isinstance(value, int | float) and value > limit and not getattr(
                args, "allow_long", False):
            shown = f"{value:,}" if isinstance(value, int) else f"{value:g}"
            raise ValueError(f"--{dest.replace('_', '-')} = {shown} exceeds {int(limit):,} "
                             f"{unit} (a run of hours or days); add --allow-long to run it "
                             f"anyway")


def resume_hint(name: str, args: argparse.Namespace) -> str:
    """How to go on from where a stopped command left off."""
    out = getattr(args, "out", None)
    if name == "scan":
        return "run the same command again: the points finished are in scan.csv and skipped"
    if hasattr(args, "reuse"):
        return "run the same command again with --reuse: finished ramps are read back"
    if isinstance(getattr(args, "resume", None), bool):
        return "run the same command again with --resume: finished tasks are read back"
    if name == "train" and out is not None:
        ckpts = sorted(Path(out).glob("checkpoints/*.zip"), key=lambda p: p.stat().st_mtime)
        if ckpts:
            return f"continue with --resume {ckpts[-1]}"
        return "no checkpoint was written yet: run it again"
    return "run it again"


def interrupted(name: str, args: argparse.Namespace) -> str:
    """The one line of a command stopped by Ctrl-C."""
    out = getattr(args, "out", None)
    if out is None or name in FILE_OUTPUTS:  # one result, written at the end
        kept = "the run had not finished: nothing was written"
    else:
        kept = f"what was finished is kept in {out}"
    return f"wagon-env {name}: interrupted (Ctrl-C): {kept}; {resume_hint(name, args)}."


def file_outputs(name: str, out: str | Path) -> list[Path]:
    """Every file a ``FILE_OUTPUTS`` command writes: the data, its PNG, its partial file."""
    from wagon_env.io import derived

    return [Path(out), derived(out, ".png"), partial_path(name, out)]


def partial_path(name: str, out: str | Path | None) -> Path:
    """Where the outputs recorded before a failure go: ``x.partial.npz`` beside an output
    file ``x.npz``, ``<folder>/<command>.partial.npz`` in an output folder."""
    if out is None:
        return Path(f"{name}.partial.npz")
    out = Path(out)
    if name in FILE_OUTPUTS:
        return out.with_name(out.stem + ".partial.npz")
    return out / f"{name}.partial.npz"


def simulation_failure(name: str, args: argparse.Namespace, exc: Exception) -> str:
    """One paragraph about a SimulationError; saves its partial result beside the output."""
    result = getattr(exc, "result", None)
    if result is None or result.n_samples == 0:
        kept = "Nothing had been recorded yet."
    else:
        path = partial_path(name, getattr(args, "out", None))
        try:
            result.save(path)
            kept = (f"The {result.n_samples} output samples recorded up to the failure (t = "
                    f"{result.time[0]:.3f}-{result.time[-1]:.3f} s) are saved in {path}.")
        except OSError as err:
            kept = f"The recorded outputs could not be saved to {path}: {err}."
    return f"wagon-env {name}: error: {exc} {kept}"


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
