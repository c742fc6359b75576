"""The fused control step of the damping env: one compiled call per env step for N wagons.

For every wagon ``i`` whose ``mode[i]`` is ``STEP`` the call holds its damper command over
``n_sub`` RK4 substeps (``kernel.integrate``), measures the output row at the new state
(``sim.batch.measure_one``: what ``Simulator.measure`` returns), and from that row and the
state computes the observation (``envs/observations.py``: sensors or full state, scaled,
clipped, float32), the reward terms and the reward (``envs/rewards.py``), the termination
checks and the ``info`` figures (diagnostics, ``envs/curving_info.py``). A wagon in mode
``MEASURE`` (just reset) is only measured and observed. Wagons are independent: the loop over
them runs in parallel (``prange``) and each wagon's arithmetic is the same whatever the thread
count or the batch size, so a batch member is bit for bit the single env with its seed.

The call takes named bundles (numba named tuples of the (N, ...) arrays, built once by
``envs/core.py``): :class:`Timing`, :class:`Wagons`, :class:`Commands`,
``sim.bundles.Recording``, :class:`Task`, :class:`Tally` and :class:`StepOutput`, and the
wagons' contact tables and tracks as three numba typed lists beside them (a named tuple
holding a typed list is typed in Python on every call, ~60 us; a list alone ~1 us). The
per-wagon ``info`` figures are a float row in the order of :data:`INFO_NAMES`, declared by
the info producers of :data:`INFO_PRODUCERS` (``envs/info.py``): a new figure is a producer
with its fill function, one entry there.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import literal_unroll, prange

from wagon_env.contact.creep import creep_force_nodes
from wagon_env.envs.curving_info import CURVING
from wagon_env.envs.info import InfoKey, InfoProducer
from wagon_env.envs.observations import WS_VY, observe
from wagon_env.envs.rewards import (
    DIAGNOSTIC_INFO,
    INFO_TERMS,
    NONE,
    NUMERICAL,
    REWARD_TERMS,
    TERM_INDEX,
    wagon_check,
    wagon_reward,
    wagon_terms,
)
from wagon_env.jit import njit
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.sim import scratch as S
from wagon_env.sim.batch import (
    W_BOX_ACC,
    W_REC_ROW,
    W_SBUF,
    W_STAGES,
    W_TBUF,
    W_XDOT,
    measure_one,
)
from wagon_env.sim.bundles import Recording, Scratch, Tables
from wagon_env.sim.kernel import N_RK_STAGES, integrate_steps
from wagon_env.track.track import N_OUT as N_TK
from wagon_env.vehicle import pindex as p

SKIP, STEP, MEASURE = 0, 1, 2  # per-wagon modes of :func:`control_step`


class Timing(NamedTuple):
    """One control step: ``n_sub`` RK4 substeps of ``dt`` [s], the control ``period`` [s]."""

    n_sub: int
    dt: float
    period: float


class Wagons(NamedTuple):
    """The physics of N wagons: state, clock [time, distance, step index], parameters,
    friction memory, the status and output row of the last step, and each wagon's work row
    (``sim/batch.py`` WORK_BLOCKS; a new episode starts from a zeroed row)."""

    x: np.ndarray          # (N, N_STATE)
    clock: np.ndarray      # (N, 3)
    P: np.ndarray          # (N, N_PARAMS)
    mem: np.ndarray        # (N, N_MEMORY)
    status: np.ndarray     # (N,) int64, kernel status
    rows: np.ndarray       # (N, N_OUT), NaN after a numerical failure
    work: np.ndarray       # (N, N_WORK)


class Commands(NamedTuple):
    """What the actuators get (``cmd``, after the sim-to-real layer) and the agent's
    clipped action that the observation shows, (N, N_DAMPER) each."""

    cmd: np.ndarray
    action: np.ndarray


class Task(NamedTuple):
    """Observation, reward and budget settings: the observation kind (``OBS_*``), the static
    state and inverse scales, the observation bounds, the per-wagon reward constants, the
    reward settings and weights (``envs/rewards.py``), the distance per control step and
    the steps of an episode."""

    kind: int
    x_static: np.ndarray   # (N, N_STATE)
    inv_scale: np.ndarray  # (N, N_STATE or observation size)
    low: np.ndarray        # (observation size,)
    high: np.ndarray
    const: np.ndarray      # (N, N_CONST)
    settings: np.ndarray   # (N_SETTINGS,)
    weights: np.ndarray    # (len(TERMS),)
    ds: np.ndarray         # (N,) m per control step
    max_steps: np.ndarray  # (N,) int64


class Tally(NamedTuple):
    """What each wagon counts over its episode: steps taken, the consecutive Y/Q and
    wheel-lift exceedances per wheel, and the wheelset lateral velocities of the last sample
    (the axlebox accelerations of the observation)."""

    k: np.ndarray           # (N,) int64
    yq_count: np.ndarray    # (N, N_WHEEL) int64
    lift_count: np.ndarray  # (N, N_WHEEL) int64
    v_prev: np.ndarray      # (N, N_WS)


class StepOutput(NamedTuple):
    """Written by a step: observation (float32), ``info`` row (``INFO_NAMES``), reward and
    termination code (``REASONS`` index) of each wagon."""

    obs: np.ndarray
    info: np.ndarray
    reward: np.ndarray
    code: np.ndarray


#: the keys of a step's ``info``, in the order of the dict: first those the step writes
#: itself, then the producers with a fill function (run on every sample)
INFO_PRODUCERS: tuple[InfoProducer, ...] = (
    InfoProducer("reward", tuple(InfoKey(f"reward_{t.name}", "-", f"reward term `{t.name}`, "
                                         "unweighted") for t in REWARD_TERMS),
                 None, "envs/rewards.py"),
    InfoProducer("clock", (InfoKey("time", "s", "simulated time"),
                           InfoKey("distance", "m", "distance run"),
                           InfoKey("speed", "m/s", "running speed")), None, "envs/fused.py"),
    InfoProducer("status", (
        InfoKey("termination_reason", "-", "a reason of the termination table, or \"\""),
        InfoKey("failure", "-", "the message of a numerical failure, or \"\""),
        InfoKey("action_clipped", "-", "whether the action had entries outside [-1, 1]")),
        None, "envs/core.py", text=True),
    DIAGNOSTIC_INFO,
    CURVING,
)
_FLOAT = tuple(prod for prod in INFO_PRODUCERS if not prod.text)
#: the float figures of a step's ``info``, in the order of a row of the ``info`` array
INFO_NAMES = tuple(k for prod in _FLOAT for k in prod.names)
#: the text keys of ``info`` (written by the env, ``envs/core.py``)
INFO_TEXT = tuple(k for prod in INFO_PRODUCERS if prod.text for k in prod.names)
N_INFO = len(INFO_NAMES)
I_TIME, I_DISTANCE, I_SPEED = (INFO_NAMES.index(k) for k in ("time", "distance", "speed"))
N_TERMS = len(INFO_TERMS)
assert INFO_NAMES[:N_TERMS] == INFO_TERMS


def fill_table(producers: tuple[InfoProducer, ...]) -> tuple[tuple, np.ndarray, np.ndarray]:
    """The dispatch table of :func:`fill_info`: the fill functions and the first and last + 1
    column of each in the ``info`` row (the producers with a fill come last)."""
    floats = [prod for prod in producers if not prod.text]
    names = [k for prod in floats for k in prod.names]
    filled = [prod for prod in floats if prod.fill is not None]
    first = names.index(filled[0].names[0])
    if [k for prod in filled for k in prod.names] != names[first:]:
        raise ValueError("info producers with a fill function come after those without")
    starts = np.array([names.index(prod.names[0]) for prod in filled], dtype=np.int64)
    return (tuple(prod.fill for prod in filled), starts,
            starts + np.array([len(prod.keys) for prod in filled], dtype=np.int64))


#: the registry as :func:`fill_info` compiles it (numba freezes these globals)
INFO_FILLS, INFO_START, INFO_STOP = fill_table(INFO_PRODUCERS)
#: first column of the sample figures (NaN after a numerical failure)
I_DIAG = int(INFO_START[0])


@njit(cache=True, error_model="numpy")
def fill_info(row, x, P, track, info):
    """Every info producer's figures of one wagon's sample into its ``info`` row."""
    j = 0
    for fill in literal_unroll(INFO_FILLS):
        fill(row, x, P, track, info[INFO_START[j]:INFO_STOP[j]])
        j += 1
I_TERMINATION = TERM_INDEX["termination"]
_N_WS = L.N_WS
_WS_VY = (int(WS_VY[0]), int(WS_VY[1]))
assert len(WS_VY) == _N_WS
_N_STATE, _N_OUT, _N_SBUF, _N_TB = L.N_STATE, O.N_OUT, S.N_SBUF, S.N_TRACK_ROWS


@njit(cache=True, error_model="numpy")
def _wagon(i, mode, timing, wagons, geo, creep, track, commands, recording, task, tally, out):
    """Wagon ``i`` of :func:`control_step`."""
    x, clock, P, mem, status, rows = (wagons.x, wagons.clock, wagons.P, wagons.mem,
                                      wagons.status, wagons.rows)
    k, v_prev = tally.k, tally.v_prev
    obs, info, reward, code = out.obs, out.info, out.reward, out.code
    cmd, action = commands.cmd, commands.action
    wk = wagons.work[i]  # the wagon's buffers (sim/batch.py WORK_BLOCKS)
    stages = wk[W_STAGES:W_STAGES + N_RK_STAGES * _N_STATE].reshape((N_RK_STAGES, _N_STATE))
    rec_row = wk[W_REC_ROW:W_REC_ROW + _N_OUT]
    xdot = wk[W_XDOT:W_XDOT + _N_STATE]
    scratch = Scratch(wk[W_TBUF:W_TBUF + _N_TB * N_TK].reshape((_N_TB, N_TK)),
                      wk[W_SBUF:W_SBUF + _N_SBUF])
    box_acc = wk[W_BOX_ACC:W_BOX_ACC + _N_WS]
    for j in range(_N_WS):
        box_acc[j] = 0.0
    xi, rowi = x[i], rows[i]
    creep_i = creep[i]
    tables = Tables(geo[i], creep_i, creep_force_nodes(creep_i), track[i])
    if mode == STEP:
        st = integrate_steps(xi, clock[i], timing.n_sub, timing.dt, P[i], mem[i], tables,
                             cmd[i], Recording(recording.rows[i], recording.every,
                                               recording.count[i]),
                             stages, rec_row, scratch)
        status[i] = st
        k[i] += 1
        if st != 0:  # numerical failure: no sample; the last observation stays
            for j in range(rowi.size):
                rowi[j] = np.nan
            for j in range(N_INFO):
                info[i, j] = np.nan if j >= I_DIAG else 0.0
            code[i] = NUMERICAL
        else:
            t_i, s_i = clock[i, L.C_TIME], clock[i, L.C_DIST]
            measure_one(xi, t_i, s_i, P[i], mem[i], tables, cmd[i], rowi, xdot,
                        scratch)
            for w in range(_N_WS):
                v = xi[_WS_VY[w]]
                box_acc[w] = (v - v_prev[i, w]) / timing.period
                v_prev[i, w] = v
            wagon_terms(rowi, xi, task.const[i], task.settings, info[i, :N_TERMS])
            code[i] = wagon_check(rowi, task.ds[i], task.const[i], task.settings,
                                  tally.yq_count[i], tally.lift_count[i])
            fill_info(rowi, xi, P[i], track[i], info[i])
            observe(task.kind, rowi, xi, box_acc, task.x_static[i], task.inv_scale[i], P[i],
                    action[i], task.low, task.high, obs[i])
        if code[i] != NONE:  # stopping early never pays: the steps left are the cost
            info[i, I_TERMINATION] = task.max_steps[i] - k[i] + 1
        reward[i] = wagon_reward(task.weights, info[i, :N_TERMS])
    else:  # MEASURE: the reset sample (command and box accelerations zero)
        status[i] = 0
        t_i, s_i = clock[i, L.C_TIME], clock[i, L.C_DIST]
        measure_one(xi, t_i, s_i, P[i], mem[i], tables, cmd[i], rowi, xdot,
                    scratch)
        observe(task.kind, rowi, xi, box_acc, task.x_static[i], task.inv_scale[i], P[i],
                action[i], task.low, task.high, obs[i])
    info[i, I_TIME] = clock[i, L.C_TIME]
    info[i, I_DISTANCE] = clock[i, L.C_DIST]
    info[i, I_SPEED] = P[i, p.SPEED]


@njit(cache=True, parallel=True, error_model="numpy")
def control_step(mode, timing, wagons, geo, creep, track, commands, recording, task, tally,
                 out):
    """Advance, measure and evaluate every wagon with ``mode[i] != SKIP`` (in parallel).

    ``mode`` (N,) int64 (``SKIP``, ``STEP``, ``MEASURE``); the bundles as the classes of
    this module, ``geo``, ``creep``, ``track`` typed lists of each wagon's tables and track,
    ``recording`` a ``sim.bundles.Recording`` of (N, n_rec, N_OUT) rows (n_rec = 0: none)
    with (N, 1) counts. Written: ``wagons`` (state, clock, memory, status, rows, work),
    ``tally``, ``out``.
    """
    for ii in prange(wagons.x.shape[0]):
        i = np.int64(ii)  # prange indices are unsigned; typed-list getitem wants int64
        if mode[i] != SKIP:
            _wagon(i, mode[i], timing, wagons, geo, creep, track, commands, recording, task,
                   tally, out)


@njit(cache=True, error_model="numpy")
def control_step_serial(mode, timing, wagons, geo, creep, track, commands, recording, task,
                        tally, out):
    """:func:`control_step` on the calling thread (the single env: no thread pool)."""
    for i in range(wagons.x.shape[0]):
        if mode[i] != SKIP:
            _wagon(i, mode[i], timing, wagons, geo, creep, track, commands, recording, task,
                   tally, out)
