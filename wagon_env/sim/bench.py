"""``wagon-env bench sim``: real-time factor of the full model, measured after compilation.

Wall-clock rates drop when other processes share the cores, so every figure is printed with
the load average beside it, and the process CPU time of the same runs gives a second rate
(``per CPU s``) that load changes far less. ``--breakdown`` times every subsystem function of
the right-hand side (``sim/kernel.py``) in a compiled loop at a state of a running wagon
(ns per call; one call covers one wheel, one wheelset or the whole wagon as named).
"""

from __future__ import annotations

import os
import time

import numpy as np

from wagon_env.jit import njit
from wagon_env.machine import load_average
from wagon_env.sim import kernel as K
from wagon_env.sim import layout as L
from wagon_env.sim import scratch as S
from wagon_env.sim.bundles import Recording, Scratch, Tables
from wagon_env.suspension.horizontal import HL_FZ0_L, HL_FZ0_R
from wagon_env.track.track import N_OUT as N_TK
from wagon_env.units import KMH_PER_M_S

CASE = {"config": "kbps_laden", "speed_kmh": 100.0, "track": "tangent_kick"}


def _simulator(duration: float = 0.0):
    from wagon_env.sim.simulator import Simulator

    sim = Simulator(CASE["config"], speed=CASE["speed_kmh"] / KMH_PER_M_S, track=CASE["track"])
    sim.reset()
    if duration > 0.0:
        sim.step(int(round(duration / sim.dt)))
    return sim


def measure_rtf(duration: float = 5.0, repeat: int = 3) -> dict[str, float]:
    """Best-of-``repeat`` real-time factor (simulated s per wall s and per CPU s), one core."""
    t0 = time.perf_counter()
    sim = _simulator()
    sim.step(10)  # compile (or load from cache) before timing
    warm = time.perf_counter() - t0
    n = int(round(duration / sim.dt))
    best, best_cpu = float("inf"), float("inf")
    for _ in range(repeat):
        sim.reset()
        t0, c0 = time.perf_counter(), time.process_time()
        sim.step(n)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    return {"rtf": duration / best, "rtf_cpu": duration / best_cpu, "steps_per_s": n / best,
            "us_per_step": best / n * 1e6, "dt": sim.dt, "first_step_s": warm}


# --- per-subsystem timing ----------------------------------------------------------------
SUBSYSTEMS = (
    ("track lookups + derived (3 points, cache off)", "wagon"),
    ("apparent forces", "wheelset"),
    ("wheel-rail contact", "wheel"),
    ("moving track", "wheelset"),
    ("carbody at wheelset", "wheelset"),
    ("vertical leaf springs", "wheelset"),
    ("horizontal suspension", "wheelset"),
    ("horizontal suspension + memory update", "wheelset"),
    ("supplementary dampers", "wheelset"),
    ("gyroscopic", "wheelset"),
    ("accelerations", "wagon"),
    ("output recording", "wagon"),
    ("rhs, RK stage 2-4 (no update, no record)", "wagon"),
    ("rhs, RK stage 1 (memory update)", "wagon"),
    ("RK4 step (integrate)", "wagon"),
)


@njit(cache=True, error_model="numpy")
def _time_subsystem(which, n, x, P, mem, geo, creep, track, cmd, s):
    """Call subsystem ``which`` (index into SUBSYSTEMS) ``n`` times; returns a checksum.

    Allocates the buffers and runs the loop in :func:`_time_loop`, compiled like the kernel's
    time loop (no reference counting), so each figure is what the subsystem costs there."""
    xdot = np.zeros(x.shape[0])
    scratch = Scratch(np.zeros((S.N_TRACK_ROWS, N_TK)), np.zeros(S.N_SBUF))
    rec = np.zeros(256)
    tables = Tables(geo, creep, K.creep_force_nodes(creep), track)
    scratch.sbuf[S.LOADS0 + HL_FZ0_L] = P[K.p.FZ0]
    scratch.sbuf[S.LOADS0 + HL_FZ0_R] = P[K.p.FZ0]
    # a consistent scratch state: one full right-hand side first
    off = n < 0  # run-time False: the one compiled specialisation of rhs_nodes
    K.rhs_nodes(x, 0.0, s, P, mem, tables, cmd, xdot, rec, off, off, scratch)
    K.carbody_at_wheelset(0, x, P, scratch.tbuf, scratch.sbuf)
    clock = np.zeros(L.N_CLOCK)
    clock[L.C_DIST] = s
    # record the first step only (a run-time int: a literal would type another Recording)
    recording = Recording(np.zeros((1, 256)), np.int64(1 << 30), np.zeros(1, dtype=np.int64))
    work = np.empty((K.N_RK_STAGES, x.shape[0]))
    return _time_loop(which, n, x, x.copy(), P, mem, tables, cmd, s, xdot, rec, scratch, clock,
                      recording, work)


@njit(cache=True, error_model="numpy", _nrt=False)
def _time_loop(which, n, x, xs, P, mem, tables, cmd, s, xdot, rec, scratch, clock, recording,
               work):
    geo, creep, ft, track = tables.geo, tables.creep, tables.ft, tables.track
    tbuf, sbuf = scratch.tbuf, scratch.sbuf
    acc = 0.0
    for i in range(n):
        if which == 0:
            sbuf[S.TK_KEY0 + S.TK_KEY_VALID] = 0.0
            K.track_lookups(track, s + 1e-6 * i, P, tbuf, sbuf)
        elif which == 1:
            K.apparent_forces_wheelset(0, P, sbuf, xdot)
        elif which == 2:
            K.wheel_rail_contact(0, i & 1, x, P, tbuf, geo, creep, ft, xdot, rec, False)
        elif which == 3:
            K.track_masses(0, x, P, xdot)
        elif which == 4:
            K.carbody_at_wheelset(0, x, P, tbuf, sbuf)
        elif which == 5:
            K.vertical_leaf_springs(0, x, P, mem, sbuf, xdot, rec, False, False)
        elif which == 6:
            K.horizontal_suspension(0, x, P, mem, sbuf, xdot, rec, False, False)
        elif which == 7:
            K.horizontal_suspension(0, x, P, mem, sbuf, xdot, rec, False, True)
        elif which == 8:
            K.supplementary_dampers(0, x, xdot, P, cmd, sbuf, rec, False)
        elif which == 9:
            K.gyroscopic(0, x, P, xdot)
        elif which == 10:
            K.accelerations(x, P, xdot, 0.0)
        elif which == 11:
            K.record_bodies(x, xdot, 0.0, s, P, rec)
        elif which == 12:  # run-time flags, as in the integrator
            K.rhs_nodes(x, 0.0, s, P, mem, tables, cmd, xdot, rec, which < 0, which < 0,
                        scratch)
        elif which == 13:
            K.rhs_nodes(x, 0.0, s, P, mem, tables, cmd, xdot, rec, which < 0, which == 13,
                        scratch)
        else:
            K.integrate_steps(xs, clock, 1, 5.0e-4, P, mem, tables, cmd, recording, work, rec,
                              scratch)
        acc += xdot[K.V0 + K.WS0 + K.WS_Y]
    return acc


def breakdown(n: int = 20_000, repeat: int = 3) -> list[tuple[str, str, float]]:
    """CPU ns per call of every subsystem (best of ``repeat``) at the wagon state after 1 s."""
    sim = _simulator(duration=1.0)
    c = sim.contact
    args = (sim.P, sim.mem.copy(), c.geo, c.creep, sim.track.array, np.zeros(L.N_DAMPER),
            sim.distance)
    res = []
    for which, (name, per) in enumerate(SUBSYSTEMS):
        _time_subsystem(which, 2, sim.state, *args)
        best = float("inf")
        for _ in range(repeat):
            x = sim.state
            mem = sim.mem.copy()
            t0 = time.process_time()
            _time_subsystem(which, n, x, args[0], mem, *args[2:])
            best = min(best, time.process_time() - t0)
        res.append((name, per, best / n * 1e9))
    return res


def main(repeat: int = 3, breakdown_table: bool = False) -> int:
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    before = load_average()
    r = measure_rtf(repeat=repeat)
    print("config: kbps_laden, 100 km/h, tangent with kick, full model (flexible carbody, "
          "moving track)")
    print(f"{before} before the run; {load_average()} after")
    print(f"time step: {r['dt'] * 1e3:.3f} ms, RK4")
    print(f"steps per second: {r['steps_per_s']:.0f} ({r['us_per_step']:.2f} us per step)")
    print(f"real-time factor: {r['rtf']:.1f} (wall), {r['rtf_cpu']:.1f} (per CPU s)")
    print(f"process start to first step (compile or cache load): {r['first_step_s']:.2f} s")
    if breakdown_table:
        print(f"\nper-subsystem cost, CPU ns per call ({load_average()}):")
        for name, per, ns in breakdown(repeat=repeat):
            print(f"  {name:<44} {ns:8.1f}  per {per}")
    return 0
