"""Observation sets of the damping env, computed for N wagons at once (arrays (N, ...)).

``sensors`` (default): what a test wagon could carry, each signal divided by a reference
magnitude (typical peak values of the passive laden/empty Kbps on QN2 track, 100-160 km/h)
and clipped to [-5, 5] (speed to [0, 5], the last action to [-1, 1]):

====  =========================================  ==========================================
idx   signal                                     scale (clip at 5 x scale)
====  =========================================  ==========================================
0-1   carbody floor lateral acc. above ws 0, 1   1.5 m/s^2
2     carbody yaw rate (gyro)                    0.015 rad/s
3-4   axlebox lateral acc. of ws 0, 1            3 m/s^2 (mean over the control period)
5-8   lateral damper strokes, boxes 0-3          8 mm
9-10  yaw damper strokes, ws 0, 1                2 mm
11-14 lateral damper stroke rates                0.1 m/s
15-16 yaw damper stroke rates                    0.03 m/s
17-22 damper forces (load cells), 6 dampers      actuator force limit of each damper
23    running speed                              100 km/h (27.8 m/s), clip [0, 5]
24-29 last action                                1 (already in [-1, 1])
====  =========================================  ==========================================

The axlebox acceleration is the change of the wheelset lateral velocity over the last control
period divided by the period: the reading of an accelerometer behind an integrate-and-dump
anti-alias filter. All other signals are sampled at the end of the control period.

``full``: the whole simulator state (positions, velocities, damper internal states) minus the
static equilibrium, divided by per-coordinate scales and clipped to [-10, 10], followed by the
scaled speed and the last action.
"""

from __future__ import annotations

import numpy as np

from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.suspension.dampers import DA_CMAX, DA_FMAX
from wagon_env.vehicle import pindex as p

SENSOR_NAMES: tuple[str, ...] = (
    "cb_acc_y_0", "cb_acc_y_1", "cb_yaw_rate", "box_acc_y_0", "box_acc_y_1",
    *(f"damper_stroke_{j}" for j in range(6)), *(f"damper_rate_{j}" for j in range(6)),
    *(f"damper_force_{j}" for j in range(6)), "speed", *(f"action_{j}" for j in range(6)))
N_SENSORS = len(SENSOR_NAMES)
SPEED_SCALE = 100.0 / 3.6  # m/s
SENSOR_CLIP = 5.0
FULL_CLIP = 10.0
#: reference magnitudes of the sensor signals 0-16 (the table above), raw units
SENSOR_SCALES = np.array([1.5, 1.5, 0.015, 3.0, 3.0] + [0.008] * 4 + [0.002] * 2
                        + [0.1] * 4 + [0.03] * 2)
_I_ACT = N_SENSORS - 6
_I_SPEED = _I_ACT - 1
_I_FORCE = 17
WS_VY = np.array([L.vel(L.ws(0, L.WS_Y)), L.vel(L.ws(1, L.WS_Y))])
_ROW_IDX = np.concatenate([np.arange(O.O_ACC_Y, O.O_ACC_Y + 2),
                           np.arange(O.O_DAMP_S, O.O_DAMP_S + 6),
                           np.arange(O.O_DAMP_V, O.O_DAMP_V + 6),
                           np.arange(O.O_DAMP_F, O.O_DAMP_F + 6)])


def force_reference(P: np.ndarray) -> np.ndarray:
    """(N, 6) actuator force limits of the dampers (lateral x4, yaw x2) [N]."""
    lat, yaw = p.DLA0 + DA_FMAX, p.DYA0 + DA_FMAX
    return np.concatenate([np.repeat(P[:, lat:lat + 1], 4, axis=1),
                           np.repeat(P[:, yaw:yaw + 1], 2, axis=1)], axis=1)


def sensor_bounds() -> tuple[np.ndarray, np.ndarray]:
    """Low and high bounds of the sensor observation (float32)."""
    high = np.full(N_SENSORS, SENSOR_CLIP, dtype=np.float32)
    low = -high
    low[_I_SPEED] = 0.0
    low[_I_ACT:] = -1.0
    high[_I_ACT:] = 1.0
    return low, high


def sensor_inverse_scale(P: np.ndarray) -> np.ndarray:
    """(N, N_SENSORS) factors that turn the raw signals into the scaled observation."""
    n = P.shape[0]
    inv = np.empty((n, N_SENSORS))
    inv[:, :_I_FORCE] = 1.0 / SENSOR_SCALES
    inv[:, _I_FORCE:_I_SPEED] = 1.0 / force_reference(P)
    inv[:, _I_SPEED] = 1.0 / SPEED_SCALE
    inv[:, _I_ACT:] = 1.0
    return inv


def sensor_observation(rows: np.ndarray, x: np.ndarray, box_acc: np.ndarray, P: np.ndarray,
                       action: np.ndarray, inv_scale: np.ndarray, low: np.ndarray,
                       high: np.ndarray) -> np.ndarray:
    """(N, N_SENSORS) float32 sensor observation (a new array)."""
    raw = np.empty((rows.shape[0], N_SENSORS))
    sel = rows[:, _ROW_IDX]
    raw[:, 0:2] = sel[:, 0:2]
    raw[:, 2] = x[:, L.vel(L.CB_YAW)]
    raw[:, 3:5] = box_acc
    raw[:, 5:_I_SPEED] = sel[:, 2:]
    raw[:, _I_SPEED] = P[:, p.SPEED]
    raw[:, _I_ACT:] = action
    raw *= inv_scale
    np.clip(raw, low, high, out=raw)
    return raw.astype(np.float32)


def full_state_scale(P: np.ndarray) -> np.ndarray:
    """(N, N_STATE) reference magnitude of every state entry (see ``layout.state_names``)."""
    pos = np.empty(L.N_POS)
    pos[:L.N_CB] = [0.01, 0.01, 0.01, 0.005, 0.002, 0.002, 0.001, 0.001]
    for w in range(L.N_WS):
        pos[L.ws(w, 0):L.ws(w, 0) + L.N_WS_POS] = [0.005, 0.005, 0.002, 0.005, 0.005]
    for k in range(L.N_BOX):
        pos[L.ls(k, 0):L.ls(k, 0) + L.N_LS_POS] = [0.005, 0.005]
    pos[L.TR0:] = 0.001
    omega_ref = 2.0 * np.pi * 2.0  # rad/s, 2 Hz: carbody and wheelset hunting band
    n = P.shape[0]
    scale = np.empty((n, L.N_STATE))
    scale[:, :L.N_POS] = pos
    scale[:, L.V0:L.V0 + L.N_POS] = pos * omega_ref
    scale[:, L.V0 + L.N_POS:L.D0] = 1.0  # spin perturbation rates [rad/s]
    semi = P[:, p.D_MODE] == p.DAMPER_SEMI
    lat = np.where(semi, P[:, p.DLA0 + DA_CMAX], P[:, p.DLA0 + DA_FMAX])
    yaw = np.where(semi, P[:, p.DYA0 + DA_CMAX], P[:, p.DYA0 + DA_FMAX])
    scale[:, L.D0:L.D0 + 4] = lat[:, None]
    scale[:, L.D0 + 4:] = yaw[:, None]
    return scale


def full_bounds() -> tuple[np.ndarray, np.ndarray]:
    n = L.N_STATE + 7
    high = np.full(n, FULL_CLIP, dtype=np.float32)
    low = -high
    low[L.N_STATE] = 0.0
    high[L.N_STATE] = SENSOR_CLIP
    low[L.N_STATE + 1:] = -1.0
    high[L.N_STATE + 1:] = 1.0
    return low, high


def full_observation(x: np.ndarray, x_static: np.ndarray, inv_scale: np.ndarray,
                     P: np.ndarray, action: np.ndarray, low: np.ndarray, high: np.ndarray
                     ) -> np.ndarray:
    """(N, N_STATE + 7) float32 full-state observation (a new array)."""
    raw = np.empty((x.shape[0], L.N_STATE + 7))
    np.multiply(x - x_static, inv_scale, out=raw[:, :L.N_STATE])
    raw[:, L.N_STATE] = P[:, p.SPEED] / SPEED_SCALE
    raw[:, L.N_STATE + 1:] = action
    np.clip(raw, low, high, out=raw)
    return raw.astype(np.float32)


def full_names() -> tuple[str, ...]:
    return (*L.state_names(), "speed", *(f"action_{j}" for j in range(6)))


def bounds_and_names(full: bool) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Low, high bounds (float32) and entry names of the ``full`` or ``sensors`` set."""
    low, high = full_bounds() if full else sensor_bounds()
    return low, high, full_names() if full else SENSOR_NAMES


def inverse_scale(P: np.ndarray, full: bool) -> np.ndarray:
    """(N, n) factors that scale the raw signals of the chosen observation set."""
    return 1.0 / full_state_scale(P) if full else sensor_inverse_scale(P)


def observe(full: bool, rows: np.ndarray, x: np.ndarray, box_acc: np.ndarray,
            x_static: np.ndarray | None, inv_scale: np.ndarray, P: np.ndarray,
            action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(N, n) float32 observation of the chosen set (a new array)."""
    if full:
        return full_observation(x, x_static, inv_scale, P, action, low, high)
    return sensor_observation(rows, x, box_acc, P, action, inv_scale, low, high)
