"""Ctrl-C stops a command with one line, keeps what is done and says how to resume
(issue 24 item 4)."""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCAN = ["scan", "--config", "kbps_laden", "--grid", "contact.mu=0.2,0.3,0.4,0.5",
        "--vmax", "110", "--vmin", "70", "--step", "20", "--tmin", "2", "--tmax", "3",
        "--window", "1", "--twin", "off", "--no-progress"]


def _start(argv: list[str]) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(REPO), "NUMBA_NUM_THREADS": "1"}
    return subprocess.Popen([sys.executable, "-m", "wagon_env.cli", *argv], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True,   # its own group: Ctrl-C reaches all
                            preexec_fn=_sigint_default)


def _sigint_default() -> None:
    """SIGINT as a terminal leaves it: a suite started in the background of a
    non-interactive shell inherits it ignored, and Python then keeps ignoring it."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture
def sigint_handled():
    """Python's own SIGINT handler in this process, whatever the suite inherited."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def _ctrl_c(proc: subprocess.Popen, when) -> tuple[int, str]:
    deadline = time.time() + 240
    while not when() and proc.poll() is None and time.time() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()
    os.killpg(proc.pid, signal.SIGINT)   # what the terminal sends on Ctrl-C
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


def test_ctrl_c_in_a_scan_keeps_the_finished_points(tmp_path):
    csv = tmp_path / "scan.csv"
    proc = _start([*SCAN, "--out", str(tmp_path)])
    rc, err = _ctrl_c(proc, lambda: csv.exists() and len(csv.read_text().splitlines()) >= 2)
    assert rc == 130, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    assert "wagon-env scan: interrupted (Ctrl-C)" in err and "run the same command again" in err
    kept = len(csv.read_text().splitlines()) - 1
    assert 1 <= kept < 4
    assert not list(tmp_path.glob(".*.tmp"))


def test_ctrl_c_in_a_simulation_is_one_line(tmp_path):
    out = tmp_path / "long.npz"
    # 600 s at a 20x finer RK4 step (the same 200 Hz output): a warm run at the default step
    # finishes within the 8 s (CI saw it), this one runs for minutes
    proc = _start(["simulate", "--duration", "600", "--set", "simulation.dt=2.5e-5",
                   "--out", str(out), "--no-progress"])
    started = time.time()
    rc, err = _ctrl_c(proc, lambda: time.time() - started > 8)
    assert rc == 130 and "Traceback" not in err, err
    assert err.strip().splitlines() == [SIMULATE_LINE]
    assert not out.exists()
    assert not list(tmp_path.glob(".*.tmp"))


def test_ctrl_c_in_a_training_saves_a_checkpoint_to_resume_from(tmp_path):
    proc = _start(["train", "--timesteps", "2000000", "--n-envs", "2", "--eval-freq", "0",
                   "--hyperparams", '{"n_steps": 64, "batch_size": 64}', "--out",
                   str(tmp_path), "--no-progress"])
    rc, err = _ctrl_c(proc, lambda: (tmp_path / "monitor.csv").exists()
                      and len((tmp_path / "monitor.csv").read_text().splitlines()) > 2)
    assert rc == 130 and "Traceback" not in err, err
    (ckpt,) = (tmp_path / "checkpoints").glob("interrupted_*_steps.zip")
    assert err.strip().splitlines()[-1] == (f"wagon-env train: interrupted (Ctrl-C): what was "
                                            f"finished is kept in {tmp_path}; continue with "
                                            f"--resume {ckpt}.")
    assert list((tmp_path / "checkpoints").glob("interrupted_vecnormalize_*_steps.pkl"))


SIMULATE_LINE = ("wagon-env simulate: interrupted (Ctrl-C): the run had not finished: nothing "
                 "was written; run it again.")


def test_ctrl_c_whose_exception_was_swallowed_still_exits_130(capsys, sigint_handled):
    """A KeyboardInterrupt raised where Python drops it (a finaliser, a broad except) must
    not turn Ctrl-C into a normal exit 0."""
    from wagon_env.cli import run_checked

    def swallowing_run(_: argparse.Namespace) -> int:
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(5)   # the handler runs here, long before the sleep ends
        except KeyboardInterrupt:
            pass
        return 0

    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    assert run_checked("simulate", swallowing_run, argparse.Namespace()) == 130
    assert capsys.readouterr().err.strip() == SIMULATE_LINE
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler   # restored


def test_ctrl_c_while_the_command_loads_is_one_line(tmp_path, monkeypatch, capsys):
    from wagon_env import cli

    (tmp_path / "interrupted_on_import.py").write_text("raise KeyboardInterrupt\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(cli.COMMANDS, "simulate", ("interrupted_on_import", "test"))
    assert cli.main(["simulate"]) == 130
    assert capsys.readouterr().err.strip() == SIMULATE_LINE
