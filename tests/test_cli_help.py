"""Every command's ``--help`` documents each option with its default; ``--version``."""

from __future__ import annotations

import argparse
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

from wagon_env import __version__
from wagon_env.cli import COMMANDS, command_parser, main

ROOT = Path(__file__).resolve().parents[1]


def _parser(name: str) -> argparse.ArgumentParser:
    module = importlib.import_module(COMMANDS[name][0])
    return command_parser(f"wagon-env {name}", COMMANDS[name][1], module.add_arguments)


def _options(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    return [a for a in parser._actions
            if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction))]


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_every_option_has_help_that_shows_its_default(name: str) -> None:
    parser = _parser(name)
    text = parser.format_help()
    formatter = parser._get_formatter()
    for action in _options(parser):
        label = action.option_strings or [action.dest]
        assert action.help and action.help.strip(), f"{name} {label[0]}: no help text"
        shown = formatter._get_help_string(action) % vars(action) if action.help else ""
        flag = isinstance(action, (argparse._StoreTrueAction, argparse._StoreFalseAction))
        if action.option_strings and not flag and action.default is not argparse.SUPPRESS:
            assert "default" in shown, f"{name} {label[0]}: help does not give the default"
    assert "(default: " in text or not any(a.option_strings for a in _options(parser))


def test_a_default_is_appended_once_and_not_to_flags() -> None:
    parser = command_parser("x", None, lambda p: (
        p.add_argument("--n", type=int, default=3, help="count"),
        p.add_argument("--m", default=None, help="m (default: the config's)"),
        p.add_argument("--no-progress", action="store_true")))
    text = " ".join(parser.format_help().split())
    assert "count (default: 3)" in text
    assert "m (default: the config's)" in text and "(default: None)" not in text
    assert "no progress bar" in text and "(default: False)" not in text  # COMMON_HELP


def test_version(capsys) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip().startswith(f"wagon-env {__version__}")
    out = subprocess.run([sys.executable, "-m", "wagon_env.cli", "--version"], cwd=ROOT,
                         capture_output=True, text=True, check=True).stdout
    assert __version__ in out and "WagonDamping-v1" in out


def test_a_module_run_with_python_m_shows_its_progress_lines() -> None:
    """``python -m agents.x`` logs as ``__main__``: its INFO lines reach stderr too (the
    checkpoint selection's per-checkpoint scores were lost so)."""
    code = ("import logging; from wagon_env.cli import configure_logging; configure_logging(); "
            "logging.getLogger('__main__').info('score line')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert "score line" in out.stderr
