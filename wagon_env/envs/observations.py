"""Observation sets of the damping env: their scales and bounds for N wagons ((N, ...)
arrays), the generated docs table, and :func:`observe`, one wagon's observation, compiled
(called by ``envs/fused.py``). The sets themselves, their blocks (names, units, scales,
noise, bias, bounds) and the fill function of every block are declared once in
``wagon_env.envs.layouts.OBSERVATION_SETS``; nothing here names a block.

``sensors`` (default): what a test wagon could carry, each signal divided by a reference
magnitude (typical peak values of the passive laden/empty Kbps on QN2 track, 100-160 km/h)
and clipped to [-5, 5] (speed to [0, 5], the last action to [-1, 1]).

The axlebox acceleration is the change of the wheelset lateral velocity over the last control
period divided by the period: the reading of an accelerometer behind an integrate-and-dump
anti-alias filter. All other signals are sampled at the end of the control period.

``sensors_load``: ``sensors`` (entries 0-29, unchanged) plus the measured static load of
each wheelset (entries 30-31, block ``static_load``), divided by the laden value 22.5 t g =
220.7 kN (empty Kbps 0.29, test 0.80, laden 1.00). The signal is the static wheelset load of
the episode's wagon, ``2 Q0`` of the parameter vector (Q0 = (m_c/4 + m_ls + m_w/2) g,
``vehicle.params.static_loads``): what a load-weighing system reads from the primary leaf
springs' static deflection (docs/model/env.md); constant over the episode, noisy and biased
only through the sim-to-real layer (``envs/realism.py``).

``full``: the whole simulator state (positions, velocities, damper internal states) minus the
static equilibrium, divided by per-coordinate scales and clipped to [-10, 10], followed by the
scaled speed and the last action.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import literal_unroll

from wagon_env.envs import layouts
from wagon_env.envs.layouts import (
    ObservationSet,
    force_reference,
    full_state_scale,
    observation_set,
)
from wagon_env.jit import njit
from wagon_env.sim import layout as L

__all__ = ["WS_VY", "bounds", "fill_table", "force_reference", "full_state_scale",
           "inverse_scale", "observation_kind", "observation_table", "observe"]

#: state indices of the wheelset lateral velocities (the axlebox accelerometers' signal)
WS_VY = np.array([L.vel(L.ws(w, L.WS_Y)) for w in range(L.N_WS)])


def bounds(kind: str) -> tuple[np.ndarray, np.ndarray]:
    """Low, high bounds (float32) of observation set ``kind``, from its sensors' bounds."""
    obs_set = observation_set(kind)
    layout = obs_set.layout
    low = np.empty(layout.size, dtype=np.float32)
    high = np.empty(layout.size, dtype=np.float32)
    for s in obs_set.sensors:
        low[layout.slice(s.block.name)] = s.low
        high[layout.slice(s.block.name)] = s.high
    return low, high


def inverse_scale(P: np.ndarray, kind: str) -> np.ndarray:
    """(N, n) factors that turn the raw signals of observation set ``kind`` into the scaled
    observation: 1 / the declared scale, or 1 / the sensor's per-episode scale of ``P``."""
    obs_set = observation_set(kind)
    layout = obs_set.layout
    inv = np.empty((P.shape[0], layout.size))
    for s in obs_set.sensors:
        sl = layout.slice(s.block.name)
        if s.episode_scale is None:
            inv[:, sl] = 1.0 / layout.scales([s.block.name])
        else:
            inv[:, sl] = 1.0 / s.episode_scale(P)
    return inv


def _value(v: float | tuple[float, ...] | None, unit: str) -> str:
    if v is None:
        return "per episode"
    if isinstance(v, tuple):
        return " / ".join(f"{x:g}" for x in dict.fromkeys(v)) + f" {unit}"
    return f"{v:g} {unit}"


def observation_table(kind: str) -> str:
    """Markdown table of observation set ``kind``: entries, signal, unit, scale, bounds and
    the default noise and bias (docs/model/env.md holds a copy of each set's, tested)."""
    layout = observation_set(kind).layout
    low, high = bounds(kind)
    lines = ["| idx | block | signal | scale | bound | noise std | bias std |",
             "|---|---|---|---|---|---|---|"]
    for b in layout.blocks:
        s = layout.slice(b.name)
        idx = f"{s.start}" if b.count == 1 else f"{s.start}-{s.stop - 1}"
        noise = "-" if b.noise_std is None else _value(b.noise_std, b.unit)
        bias = "-" if b.bias_std is None else _value(b.bias_std, b.unit)
        bound = f"[{low[s.start]:g}, {high[s.start]:g}]"
        lines.append(f"| {idx} | `{b.name}` | {b.description} | {_value(b.scale, b.unit)} "
                     f"| {bound} | {noise} | {bias} |")
    return "\n".join(lines)


def observation_kind(kind: str) -> int:
    """The code of observation set ``kind`` in :func:`observe` (its place in the registry)."""
    observation_set(kind)  # a clear error for an unknown name
    return layouts.observation_names().index(kind)


def fill_table(sets: Sequence[ObservationSet]) -> tuple[tuple, np.ndarray, np.ndarray]:
    """The dispatch table of :func:`observe`: one fill function per (set, block), the set's
    code and the block's first entry."""
    pairs = [(k, s) for k, obs_set in enumerate(sets) for s in obs_set.sensors]
    return (tuple(s.fill for _, s in pairs), np.array([k for k, _ in pairs], dtype=np.int64),
            np.array([sets[k].layout.slice(s.block.name).start for k, s in pairs],
                     dtype=np.int64))


#: the registry as :func:`observe` compiles it (numba freezes these globals)
FILLS, FILL_KIND, FILL_START = fill_table(layouts.OBSERVATION_SETS)
COMPILED_SETS = layouts.observation_names()


@njit(cache=True, error_model="numpy", _nrt=False)  # no allocation: no refcounts
def observe(kind, row, x, box_acc, x_static, inv_scale, P, action, low, high, obs):
    """One wagon's observation of set ``kind`` (:func:`observation_kind`) into ``obs``
    (float32): every block of the set filled by its sensor's fill function from the output
    row, the state (relative to ``x_static``), the axlebox accelerations ``box_acc``, the
    parameters ``P`` and the last ``action``; each raw signal times ``inv_scale``, clipped
    to [low, high]."""
    j = 0
    for fill in literal_unroll(FILLS):
        if FILL_KIND[j] == kind:
            fill(row, x, box_acc, x_static, P, action, inv_scale, FILL_START[j], low, high, obs)
        j += 1
