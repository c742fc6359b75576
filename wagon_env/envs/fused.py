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

The per-wagon ``info`` figures are a float row in the order of :data:`INFO_NAMES`.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from wagon_env.envs.curving_info import CURVING_INFO, wagon_curving_info
from wagon_env.envs.layouts import (
    FULL,
    N_ACTIONS,
    OBSERVATION_LAYOUTS,
    SENSORS,
    SENSORS_LOAD,
    SPEED_SCALE,
)
from wagon_env.envs.rewards import (
    DIAGNOSTICS,
    INFO_TERMS,
    NONE,
    NUMERICAL,
    TERM_INDEX,
    wagon_check,
    wagon_diagnostics,
    wagon_reward,
    wagon_terms,
)
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.sim.batch import measure_one
from wagon_env.sim.kernel import integrate
from wagon_env.vehicle import pindex as p

SKIP, STEP, MEASURE = 0, 1, 2  # per-wagon modes of :func:`control_step`
#: observation sets by their code in :func:`observe` (``layouts.OBSERVATION_LAYOUTS``)
OBSERVATION_KINDS = ("sensors", "sensors_load", "full")
OBS_SENSORS, OBS_SENSORS_LOAD, OBS_FULL = range(len(OBSERVATION_KINDS))
assert set(OBSERVATION_KINDS) == set(OBSERVATION_LAYOUTS)

#: the float figures of a step's ``info``, in the order of a row of the ``info`` array
INFO_NAMES = (*INFO_TERMS, "time", "distance", "speed", *DIAGNOSTICS, *CURVING_INFO)
N_INFO = len(INFO_NAMES)
I_TIME, I_DISTANCE, I_SPEED = (INFO_NAMES.index(k) for k in ("time", "distance", "speed"))
I_DIAG = INFO_NAMES.index(DIAGNOSTICS[0])
I_CURVING = INFO_NAMES.index(CURVING_INFO[0])
N_TERMS = len(INFO_TERMS)
I_TERMINATION = TERM_INDEX["termination"]

# --- observation layouts as constants (numba reads module-level ints at compile time) -----
_CB_YAW_RATE = L.vel(L.CB_YAW)
_WS_VY = (L.vel(L.ws(0, L.WS_Y)), L.vel(L.ws(1, L.WS_Y)))
_SEN_ACC = SENSORS.slice("cb_acc_y").start
_SEN_YAW_RATE = SENSORS.index("cb_yaw_rate")
_SEN_BOX = SENSORS.slice("box_acc_y").start
_SEN_STROKE = SENSORS.slice("damper_stroke").start
_SEN_RATE = SENSORS.slice("damper_rate").start
_SEN_FORCE = SENSORS.slice("damper_force").start
_SEN_SPEED = SENSORS.index("speed")
_SEN_ACTION = SENSORS.slice("action").start
_SEN_LOAD = SENSORS_LOAD.slice("static_load").start
assert SENSORS_LOAD.blocks[:len(SENSORS.blocks)] == SENSORS.blocks  # sensors, then the load
_FULL_STATE = FULL.slice("state").start
_FULL_SPEED = FULL.index("speed")
_FULL_ACTION = FULL.slice("action").start
N_FULL = FULL.size
_N_WS = L.N_WS
_N_STATE = L.N_STATE
assert SENSORS.slice("cb_acc_y").stop - _SEN_ACC == O.SLICES["cb_acc_y"].stop - O.O_ACC_Y


@njit(cache=True, error_model="numpy", inline="always")
def _put(obs, j, value, low, high):
    """obs[j] = value clipped to [low[j], high[j]] as float32 (np.clip: NaN stays NaN)."""
    if value < low[j]:
        value = low[j]
    if value > high[j]:
        value = high[j]
    obs[j] = np.float32(value)


@njit(cache=True, error_model="numpy")
def observe(kind, row, x, box_acc, x_static, inv_scale, P, action, low, high, obs):
    """One wagon's observation of set ``kind`` (``OBS_*``, ``observations.py``) into ``obs``
    (float32): sensors from the output row, the state, the axlebox accelerations ``box_acc``
    and the parameters ``P`` (speed, static load), or the full state relative to
    ``x_static``; each raw signal times ``inv_scale``, clipped to [low, high]."""
    speed = P[p.SPEED]
    if kind == OBS_FULL:
        for k in range(_N_STATE):
            _put(obs, _FULL_STATE + k, (x[k] - x_static[k]) * inv_scale[k], low, high)
        _put(obs, _FULL_SPEED, speed / SPEED_SCALE, low, high)
        for k in range(N_ACTIONS):
            _put(obs, _FULL_ACTION + k, action[k], low, high)
        return
    for w in range(_N_WS):
        j = _SEN_ACC + w
        _put(obs, j, row[O.O_ACC_Y + w] * inv_scale[j], low, high)
        j = _SEN_BOX + w
        _put(obs, j, box_acc[w] * inv_scale[j], low, high)
    _put(obs, _SEN_YAW_RATE, x[_CB_YAW_RATE] * inv_scale[_SEN_YAW_RATE], low, high)
    for k in range(N_ACTIONS):
        j = _SEN_STROKE + k
        _put(obs, j, row[O.O_DAMP_S + k] * inv_scale[j], low, high)
        j = _SEN_RATE + k
        _put(obs, j, row[O.O_DAMP_V + k] * inv_scale[j], low, high)
        j = _SEN_FORCE + k
        _put(obs, j, row[O.O_DAMP_F + k] * inv_scale[j], low, high)
        j = _SEN_ACTION + k
        _put(obs, j, action[k] * inv_scale[j], low, high)
    _put(obs, _SEN_SPEED, speed * inv_scale[_SEN_SPEED], low, high)
    if kind == OBS_SENSORS_LOAD:  # observations.static_wheelset_load: 2 Q0 per wheelset
        for w in range(_N_WS):
            j = _SEN_LOAD + w
            _put(obs, j, 2.0 * P[p.Q0] * inv_scale[j], low, high)


@njit(cache=True, error_model="numpy")
def _wagon(i, mode, n_sub, dt, period, x, clock, P, mem, geo, creep, track, cmd, rec,
           rec_every, rec_count, status, rows, kind, x_static, inv_scale, low, high, action,
           v_prev, const, settings, weights, ds, yq_count, lift_count, k, max_steps, obs,
           info, reward, code):
    """Wagon ``i`` of :func:`control_step`."""
    box_acc = np.zeros(_N_WS)
    xi, rowi = x[i], rows[i]
    if mode == STEP:
        st = integrate(xi, clock[i], n_sub, dt, P[i], mem[i], geo[i], creep[i], track[i],
                       cmd[i], rec[i], rec_every, rec_count[i])
        status[i] = st
        k[i] += 1
        if st != 0:  # numerical failure: no sample; the last observation stays
            for j in range(rowi.size):
                rowi[j] = np.nan
            for j in range(N_INFO):
                info[i, j] = np.nan if j >= I_DIAG else 0.0
            code[i] = NUMERICAL
        else:
            measure_one(xi, clock[i, 0], clock[i, 1], P[i], mem[i], geo[i], creep[i],
                        track[i], cmd[i], rowi)
            for w in range(_N_WS):
                v = xi[_WS_VY[w]]
                box_acc[w] = (v - v_prev[i, w]) / period
                v_prev[i, w] = v
            wagon_terms(rowi, xi, const[i], settings, info[i, :N_TERMS])
            code[i] = wagon_check(rowi, ds[i], const[i], settings, yq_count[i], lift_count[i])
            wagon_diagnostics(rowi, P[i, p.Q0], info[i, I_DIAG:I_CURVING])
            wagon_curving_info(rowi, track[i], P[i, p.A], info[i, I_CURVING:])
            observe(kind, rowi, xi, box_acc, x_static[i], inv_scale[i], P[i], action[i],
                    low, high, obs[i])
        if code[i] != NONE:  # stopping early never pays: the steps left are the cost
            info[i, I_TERMINATION] = max_steps[i] - k[i] + 1
        reward[i] = wagon_reward(weights, info[i, :N_TERMS])
    else:  # MEASURE: the reset sample (command and box accelerations zero)
        status[i] = 0
        measure_one(xi, clock[i, 0], clock[i, 1], P[i], mem[i], geo[i], creep[i], track[i],
                    cmd[i], rowi)
        observe(kind, rowi, xi, box_acc, x_static[i], inv_scale[i], P[i], action[i], low,
                high, obs[i])
    info[i, I_TIME] = clock[i, 0]
    info[i, I_DISTANCE] = clock[i, 1]
    info[i, I_SPEED] = P[i, p.SPEED]


@njit(cache=True, parallel=True, error_model="numpy")
def control_step(mode, n_sub, dt, period, x, clock, P, mem, geo, creep, track, cmd, rec,
                 rec_every, rec_count, status, rows, kind, x_static, inv_scale, low, high,
                 action, v_prev, const, settings, weights, ds, yq_count, lift_count, k,
                 max_steps, obs, info, reward, code):
    """Advance, measure and evaluate every wagon with ``mode[i] != SKIP`` (in parallel).

    Physics (N, ...) arrays as ``sim/batch.py``; ``cmd`` the commands the actuators get,
    ``action`` the agent's (clipped) actions of the observation. rec (N, n_rec, N_OUT) and
    rec_count (N, 1): recorded outputs (n_rec = 0: none). Observation: ``kind`` (``OBS_*``),
    x_static, inv_scale, bounds low/high, v_prev (N, N_WS) the wheelset lateral velocities
    of the last sample. Reward and checks: const (N, N_CONST), settings, weights (rewards.py),
    ds (N,) distance per control step, yq_count/lift_count (N, N_WHEEL), k (N,) steps taken,
    max_steps (N,). Written: status, rows, obs (float32), info (N, N_INFO), reward, code.
    """
    for ii in prange(x.shape[0]):
        i = np.int64(ii)  # prange indices are unsigned; typed-list getitem wants int64
        if mode[i] != SKIP:
            _wagon(i, mode[i], n_sub, dt, period, x, clock, P, mem, geo, creep, track, cmd,
                   rec, rec_every, rec_count, status, rows, kind, x_static, inv_scale, low,
                   high, action, v_prev, const, settings, weights, ds, yq_count, lift_count,
                   k, max_steps, obs, info, reward, code)


@njit(cache=True, error_model="numpy")
def control_step_serial(mode, n_sub, dt, period, x, clock, P, mem, geo, creep, track, cmd,
                        rec, rec_every, rec_count, status, rows, kind, x_static, inv_scale,
                        low, high, action, v_prev, const, settings, weights, ds, yq_count,
                        lift_count, k, max_steps, obs, info, reward, code):
    """:func:`control_step` on the calling thread (the single env: no thread pool)."""
    for i in range(x.shape[0]):
        if mode[i] != SKIP:
            _wagon(i, mode[i], n_sub, dt, period, x, clock, P, mem, geo, creep, track, cmd,
                   rec, rec_every, rec_count, status, rows, kind, x_static, inv_scale, low,
                   high, action, v_prev, const, settings, weights, ds, yq_count, lift_count,
                   k, max_steps, obs, info, reward, code)
