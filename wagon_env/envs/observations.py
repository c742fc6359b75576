"""Observation sets of the damping env, computed for N wagons at once (arrays (N, ...)).

``sensors`` (default): what a test wagon could carry, each signal divided by a reference
magnitude (typical peak values of the passive laden/empty Kbps on QN2 track, 100-160 km/h)
and clipped to [-5, 5] (speed to [0, 5], the last action to [-1, 1]); the indices, names,
units and scales are those of ``wagon_env.envs.layouts.SENSORS``:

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
17-22 damper forces (load cells), each damper   actuator force limit of each damper
23    running speed                              100 km/h (27.8 m/s), clip [0, 5]
24-29 last action                                1 (already in [-1, 1])
====  =========================================  ==========================================

The axlebox acceleration is the change of the wheelset lateral velocity over the last control
period divided by the period: the reading of an accelerometer behind an integrate-and-dump
anti-alias filter. All other signals are sampled at the end of the control period.

``sensors_load``: ``sensors`` (entries 0-29, unchanged) plus the measured static load of
each wheelset (entries 30-31, ``layouts.SENSORS_LOAD`` block ``static_load``), divided by the
laden value 22.5 t g = 220.7 kN (empty Kbps 0.29, test 0.80, laden 1.00). The signal is the
static wheelset load of the episode's wagon, ``2 Q0`` of the parameter vector (Q0 = (m_c/4 +
m_ls + m_w/2) g, ``vehicle.params.static_loads``): what a load-weighing system reads from the
primary leaf springs' static deflection (docs/model/env.md); constant over the episode, noisy
and biased only through the sim-to-real layer (``envs/realism.py``).

``full``: the whole simulator state (positions, velocities, damper internal states) minus the
static equilibrium, divided by per-coordinate scales and clipped to [-10, 10], followed by the
scaled speed and the last action.
"""

from __future__ import annotations

import numpy as np

from wagon_env.envs.layouts import (
    FULL,
    LATERAL,
    N_ACTIONS,
    SENSORS_LOAD,
    SPEED_SCALE,
    YAW,
    NamedLayout,
    observation_layout,
)
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.suspension.dampers import DA_CMAX, DA_FMAX
from wagon_env.vehicle import pindex as p

SENSOR_CLIP = 5.0
FULL_CLIP = 10.0
#: state indices of the wheelset lateral velocities (the axlebox accelerometers' signal)
WS_VY = np.array([L.vel(L.ws(w, L.WS_Y)) for w in range(L.N_WS)])
#: sensor blocks read straight from the output sample: (sensor block, output slice)
_FROM_OUTPUTS = (("cb_acc_y", O.S_ACC_Y), ("damper_stroke", O.S_DAMP_S),
                 ("damper_rate", O.S_DAMP_V), ("damper_force", O.S_DAMP_F))


def force_reference(P: np.ndarray) -> np.ndarray:
    """(N, N_ACTIONS) actuator force limits of the dampers (lateral, then yaw) [N]."""
    out = np.empty((P.shape[0], N_ACTIONS))
    out[:, LATERAL] = P[:, p.DLA0 + DA_FMAX, None]
    out[:, YAW] = P[:, p.DYA0 + DA_FMAX, None]
    return out


def sensor_bounds(layout: NamedLayout) -> tuple[np.ndarray, np.ndarray]:
    """Low and high bounds of a sensor observation (``SENSORS`` or ``SENSORS_LOAD``, float32)."""
    high = np.full(layout.size, SENSOR_CLIP, dtype=np.float32)
    low = -high
    low[layout.index("speed")] = 0.0
    low[layout.slice("action")] = -1.0
    high[layout.slice("action")] = 1.0
    if layout is SENSORS_LOAD:
        low[layout.slice("static_load")] = 0.0  # a load pushes down
    return low, high


def sensor_inverse_scale(P: np.ndarray, layout: NamedLayout) -> np.ndarray:
    """(N, layout.size) factors that turn the raw signals into the scaled observation."""
    inv = np.empty((P.shape[0], layout.size))
    for block in layout.blocks:
        if block.scale is not None:  # the scale the layout declares
            inv[:, layout.slice(block.name)] = 1.0 / layout.scales([block.name])
    inv[:, layout.slice("damper_force")] = 1.0 / force_reference(P)  # per episode
    return inv


def static_wheelset_load(P: np.ndarray) -> np.ndarray:
    """(N, N_WS) static vertical load of each wheelset on the rails, both wheels [N]."""
    return np.repeat(2.0 * P[:, p.Q0, None], L.N_WS, axis=1)


def sensor_observation(rows: np.ndarray, x: np.ndarray, box_acc: np.ndarray, P: np.ndarray,
                       action: np.ndarray, inv_scale: np.ndarray, low: np.ndarray,
                       high: np.ndarray, layout: NamedLayout) -> np.ndarray:
    """(N, layout.size) float32 sensor observation (a new array)."""
    raw = np.empty((rows.shape[0], layout.size))
    for block, out_slice in _FROM_OUTPUTS:
        raw[:, layout.slice(block)] = rows[:, out_slice]
    raw[:, layout.index("cb_yaw_rate")] = x[:, L.vel(L.CB_YAW)]
    raw[:, layout.slice("box_acc_y")] = box_acc
    raw[:, layout.index("speed")] = P[:, p.SPEED]
    raw[:, layout.slice("action")] = action
    if layout is SENSORS_LOAD:
        raw[:, layout.slice("static_load")] = static_wheelset_load(P)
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
    dampers = scale[:, L.D0:L.D0 + L.N_DAMPER]  # a view
    dampers[:, LATERAL] = lat[:, None]
    dampers[:, YAW] = yaw[:, None]
    return scale


def full_bounds() -> tuple[np.ndarray, np.ndarray]:
    """Low and high bounds of the full-state observation (float32)."""
    high = np.full(FULL.size, FULL_CLIP, dtype=np.float32)
    low = -high
    low[FULL.index("speed")] = 0.0
    high[FULL.index("speed")] = SENSOR_CLIP
    low[FULL.slice("action")] = -1.0
    high[FULL.slice("action")] = 1.0
    return low, high


def full_observation(x: np.ndarray, x_static: np.ndarray, inv_scale: np.ndarray,
                     P: np.ndarray, action: np.ndarray, low: np.ndarray, high: np.ndarray
                     ) -> np.ndarray:
    """(N, FULL.size) float32 full-state observation (a new array)."""
    raw = np.empty((x.shape[0], FULL.size))
    np.multiply(x - x_static, inv_scale, out=raw[:, FULL.slice("state")])
    raw[:, FULL.index("speed")] = P[:, p.SPEED] / SPEED_SCALE
    raw[:, FULL.slice("action")] = action
    np.clip(raw, low, high, out=raw)
    return raw.astype(np.float32)


def bounds(kind: str) -> tuple[np.ndarray, np.ndarray]:
    """Low, high bounds (float32) of observation set ``kind`` (``layouts.OBSERVATION_LAYOUTS``)."""
    return full_bounds() if kind == "full" else sensor_bounds(observation_layout(kind))


def inverse_scale(P: np.ndarray, kind: str) -> np.ndarray:
    """(N, n) factors that scale the raw signals of observation set ``kind``."""
    if kind == "full":
        return 1.0 / full_state_scale(P)
    return sensor_inverse_scale(P, observation_layout(kind))


def observe(kind: str, rows: np.ndarray, x: np.ndarray, box_acc: np.ndarray,
            x_static: np.ndarray | None, inv_scale: np.ndarray, P: np.ndarray,
            action: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(N, n) float32 observation of set ``kind`` (a new array)."""
    if kind == "full":
        return full_observation(x, x_static, inv_scale, P, action, low, high)
    return sensor_observation(rows, x, box_acc, P, action, inv_scale, low, high,
                              observation_layout(kind))
