"""``wagon-env bench contact``: cost of one geometry lookup and one table creep-force
evaluation, timed inside a numba loop after compilation (ns per call)."""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from .creep import creep_forces
from .geometry import G_ACOEF, G_BCOEF, N_FIELDS, N_POINTS, wheel_contact_geometry


@njit(cache=True, error_model="numpy")
def _loop_geometry(geo, n, out):
    acc = 0.0
    for i in range(n):
        dy = -0.009 + 0.018 * ((i * 0.6180339887) % 1.0)
        droll = -0.004 + 0.008 * ((i * 0.4142135623) % 1.0)
        side = 1 if i % 2 == 0 else -1
        wheel_contact_geometry(geo, side, dy, droll, out)
        acc += out[0, 0]
    return acc


@njit(cache=True, error_model="numpy")
def _loop_creep(creep, n, out3):
    acc = 0.0
    for i in range(n):
        u = (i * 0.6180339887) % 1.0
        v = (i * 0.4142135623) % 1.0
        a = 4e-3 + 4e-3 * u
        b = 3e-3 + 5e-3 * v
        creep_forces(creep, a, b, 5.0e4, 2e-3 * (u - 0.5), 3e-3 * (v - 0.5), 0.5 * (u - v),
                     0.4, 8.0e10, out3)
        acc += out3[0]
    return acc


@njit(cache=True, error_model="numpy")
def _loop_both(geo, creep, n, out, out3):
    acc = 0.0
    for i in range(n):
        u = (i * 0.6180339887) % 1.0
        v = (i * 0.4142135623) % 1.0
        side = 1 if i % 2 == 0 else -1
        wheel_contact_geometry(geo, side, -0.009 + 0.018 * u, -0.004 + 0.008 * v, out)
        n13 = 36.84  # (5e4 N)^(1/3)
        creep_forces(creep, out[0, G_ACOEF] * n13, out[0, G_BCOEF] * n13, 5.0e4,
                     2e-3 * (u - 0.5), 3e-3 * (v - 0.5), 0.5 * (u - v), 0.4, 8.0e10, out3)
        acc += out3[1]
    return acc


def measure(model=None, n: int = 200_000, repeat: int = 3) -> dict[str, float]:
    """Best-of-``repeat`` ns per call for geometry, creep and both (compile excluded)."""
    from .model import load_contact_model

    m = model or load_contact_model("s1002_50e3_1in30_1435")
    out = np.zeros((N_POINTS, N_FIELDS))
    out3 = np.zeros(3)
    _loop_geometry(m.geo, 10, out)
    _loop_creep(m.creep, 10, out3)
    _loop_both(m.geo, m.creep, 10, out, out3)
    res = {}
    for key, fn, args in (("geometry", _loop_geometry, (m.geo, n, out)),
                          ("creep", _loop_creep, (m.creep, n, out3)),
                          ("both", _loop_both, (m.geo, m.creep, n, out, out3))):
        best = np.inf
        for _ in range(max(1, repeat)):
            t0 = time.perf_counter()
            fn(*args)
            best = min(best, time.perf_counter() - t0)
        res[key] = best / n * 1e9
    return res


def main(repeat: int = 3) -> int:
    from wagon_env.bench import load_average

    before = load_average()
    res = measure(repeat=repeat)
    print(f"{before} before the run; {load_average()} after (wall-clock timings)")
    print(f"contact geometry lookup : {res['geometry']:7.1f} ns/call")
    print(f"creep forces (table)    : {res['creep']:7.1f} ns/call")
    print(f"both, per wheel         : {res['both']:7.1f} ns/call (target <= 300)")
    return 0
