"""Measuring one wagon from compiled code: the output row ``Simulator.measure`` returns.

The env's fused control step (``envs/fused.py``) advances each wagon with the same
``kernel.integrate`` call that ``Simulator.step`` makes and measures it here with the same
``kernel.rhs`` call that ``Simulator.measure`` makes, so a batched trajectory is bit for bit
the one of a standalone ``Simulator`` with the same inputs.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from wagon_env.contact.geometry import N_FIELDS, N_POINTS
from wagon_env.sim.kernel import rhs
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
    # run-time flags (record on, update off): literal True/False would compile a second
    # specialisation of rhs and its kernel, ~40 s of cold start
    on = n > 0
    rhs(x, t, s, P, mem, geo, creep, track, cmd, xdot, row, on, not on,
        np.zeros((N_POINTS, N_FIELDS)), np.zeros((N_TRACK_ROWS, N_TK)), np.zeros(N_CREEP),
        np.zeros(N_SBUF))
