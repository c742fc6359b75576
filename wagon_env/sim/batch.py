"""Measuring one wagon from compiled code, and the per-wagon work buffers of the batch.

The env's fused control step (``envs/fused.py``) advances each wagon with the time loop of
``kernel.integrate`` (``kernel.integrate_steps``, on the wagon's own work buffers) and
measures it here with the ``kernel.rhs_nodes`` evaluation that ``Simulator.measure`` makes
through ``kernel.rhs``, so a batched trajectory is bit for bit the one of a standalone
``Simulator`` with the same inputs.

Work buffers: one flat float64 row per wagon, laid out in the named blocks of
:data:`WORK`: the RK stages of ``integrate_steps`` and its recording row, the
derivative of the measurement, the scratch buffers of ``kernel.rhs_buffers`` (``tbuf``,
``sbuf``; layout in ``sim/scratch.py``) and the axlebox accelerations of the
observation; the row is padded to whole 64-byte cache lines. Reusing the buffers from call to
call gives the results of fresh ones: every right-hand side writes the scratch it reads,
except the track-lookup key in ``sbuf``, whose rows stay valid for its distance on the
wagon's track; a wagon that gets a new track starts from a zeroed row.
"""

from __future__ import annotations

from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout, Span
from wagon_env.sim import outputs as O
from wagon_env.sim import scratch as S
from wagon_env.sim.kernel import N_RK_STAGES, rhs_nodes
from wagon_env.sim.layout import N_STATE, N_WS
from wagon_env.track.track import N_OUT as N_TK

#: a wagon's work row
WORK = NamedLayout([
    Block("stages", N_RK_STAGES * N_STATE, "SI", description="k1..k4 and the stage state of RK4"),
    Block("rec_row", O.N_OUT, "SI", description="integrate_steps' recording row"),
    Block("xdot", N_STATE, "SI", description="derivative at the measurement (not used)"),
    Block("tbuf", S.N_TRACK_ROWS * N_TK, "SI", description="track lookups"),
    Block("sbuf", S.N_SBUF, "SI", description="flat scratch, with the track-lookup key"),
    Block("box_acc", N_WS, "m/s^2", description="axlebox lateral accelerations"),
])
#: blocks of a wagon's work row: (start, stop) by name
WORK_BLOCKS: dict[str, Span] = WORK.spans()
_LINE = 8  # float64 per 64-byte cache line: wagons on different threads share no line
N_WORK = -(-WORK.size // _LINE) * _LINE
W_STAGES, W_REC_ROW, W_XDOT = WORK.start("stages"), WORK.start("rec_row"), WORK.start("xdot")
W_TBUF, W_SBUF, W_BOX_ACC = WORK.start("tbuf"), WORK.start("sbuf"), WORK.start("box_acc")

@njit(cache=True, error_model="numpy")
def measure_one(x, t, s, P, mem, tables, cmd, row, xdot, scratch):
    """Output row at state ``x`` (what ``Simulator.measure`` returns), written into ``row``;
    ``tables`` a ``bundles.Tables``, ``scratch`` one wagon's buffers (module doc).

    The friction memory is read, never moved (``update`` is off); ``row`` is zeroed first
    because some outputs (flange normal force) are only written while in contact.
    """
    for k in range(row.shape[0]):
        row[k] = 0.0
    # run-time flags (record on, update off), as in kernel.integrate_steps: a literal
    # True/False would compile a second specialisation of rhs_nodes, ~40 s of cold start
    record = row.shape[0] > 0
    update = row.shape[0] < 0
    rhs_nodes(x, t, s, P, mem, tables, cmd, xdot, row, record, update, scratch)
