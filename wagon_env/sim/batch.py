"""Batched stepping: one numba call advances N independent wagons (one per vector-env slot).

Each wagon keeps its own state, friction memory, clock, parameter vector, contact tables and
track; the arrays of equal shape are stacked (N, ...), the tables and tracks of possibly
different lengths travel as numba typed lists. Every wagon is advanced by exactly the same
``kernel.integrate`` call that ``Simulator.step`` makes, and measured by the same ``kernel.rhs``
call that ``Simulator.measure`` makes, so a batched trajectory is bit-for-bit the one of a
standalone ``Simulator`` with the same inputs.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from wagon_env.contact.geometry import N_FIELDS, N_POINTS
from wagon_env.sim.kernel import integrate, rhs
from wagon_env.sim.scratch import N_CREEP, N_SBUF, N_TRACK_ROWS
from wagon_env.track.track import N_OUT as N_TK


@njit(cache=True, error_model="numpy")
def measure_one(x, t, s, P, mem, geo, creep, track, cmd, row):
    """Output row at state ``x`` (what ``Simulator.measure`` returns), written into ``row``.

    The friction memory is read, never moved (``update`` is off); ``row`` is zeroed first
    because some outputs (flange normal force) are only written while in contact.
    """
    n = x.shape[0]
    xdot = np.zeros(n)
    for k in range(row.shape[0]):
        row[k] = 0.0
    rhs(x, t, s, P, mem, geo, creep, track, cmd, xdot, row, True, False,
        np.zeros((N_POINTS, N_FIELDS)), np.zeros((N_TRACK_ROWS, N_TK)), np.zeros(N_CREEP),
        np.zeros(N_SBUF))


@njit(cache=True, parallel=True, error_model="numpy")
def step_batch(x, clock, n_steps, dt, P, mem, geo, creep, track, cmd, active, rows, status):
    """Advance every active wagon ``i`` by ``n_steps`` RK4 steps of ``dt``, then measure it.

    x (N, N_STATE), clock (N, 3), P (N, N_PARAMS), mem (N, N_MEM), cmd (N, 6): stacked
    per-wagon arrays, updated in place. geo, creep, track: typed lists of N arrays.
    active (N,) bool: wagons to step (others are left untouched). rows (N, N_OUT): output
    row of each stepped wagon at its new state. status (N,) int64: the integrator status
    (0 ok, 1 non-finite state, 2 runaway); a failed wagon's row is left zero.
    """
    n_env = x.shape[0]
    for ii in prange(n_env):
        i = np.int64(ii)  # prange indices are unsigned; typed-list getitem wants int64
        if not active[i]:
            continue
        rec = np.zeros((0, rows.shape[1]))
        count = np.zeros(1, dtype=np.int64)
        st = integrate(x[i], clock[i], n_steps, dt, P[i], mem[i], geo[i], creep[i], track[i],
                       cmd[i], rec, 1, count)
        status[i] = st
        if st == 0:
            measure_one(x[i], clock[i, 0], clock[i, 1], P[i], mem[i], geo[i], creep[i],
                        track[i], cmd[i], rows[i])
        else:
            for k in range(rows.shape[1]):
                rows[i, k] = 0.0
