"""Named layouts of the env's vectors and the registry of its observation sets.

Every index the env, the rewards and the controllers use is taken from these layouts by
name; no other module writes a layout size. A layout is a sequence of blocks; a block has a
name, a count, a unit and the reference magnitude the raw signal is divided by (``None``:
set per episode, e.g. the actuator force limits), and for a sensor the noise and bias of its
reading (the sim-to-real defaults, ``envs/realism.py``). Entry names are ``<block>_<k>`` for
blocks of several entries (or the names a block lists), ``<block>`` otherwise.

An observation set (preset key ``observation``) is one :class:`ObservationSet` in
:data:`OBSERVATION_SETS`: its :class:`Sensor` declarations, each a block, its bounds, its
per-episode scale (if any) and its compiled fill function. Everything else derives from
them: the layouts (``SENSORS``, ``SENSORS_LOAD``, ``FULL``), the observation space and
bounds, the scaling (``envs/observations.py``), the compiled ``observations.observe``, the
sim-to-real noise and bias (``envs/realism.py``) and the observation tables of
docs/model/env.md (``observations.observation_table``, tested). A new sensor is one
``Sensor(...)`` with its fill function here; a new set one ``ObservationSet(...)``.

The physical layouts they point into are ``wagon_env.sim.layout`` (state vector) and
``wagon_env.sim.outputs`` (recorded outputs); the damper numbering is theirs: dampers 0-3
lateral (one per axlebox, box = 2 * wheelset + side, side 0 left), 4-5 yaw (per wheelset).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from wagon_env import named_layout
from wagon_env.jit import njit
from wagon_env.named_layout import NamedLayout
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.suspension.dampers import DA_CMAX, DA_FMAX
from wagon_env.units import KMH_PER_M_S
from wagon_env.vehicle import pindex as p

N_LATERAL_DAMPERS = L.N_BOX  # one per axlebox
N_YAW_DAMPERS = L.N_WS  # one per wheelset
N_ACTIONS = L.N_DAMPER
assert N_LATERAL_DAMPERS + N_YAW_DAMPERS == N_ACTIONS
SPEED_SCALE = 100.0 / KMH_PER_M_S  # m/s
#: laden Kbps static wheelset load: 22.5 t axle load x g [N] (configs/wagons/kbps_laden.yaml)
LOAD_SCALE = 22.5e3 * 9.81


@dataclass(frozen=True)
class Block(named_layout.Block):
    """``count`` consecutive entries of one signal; for a sensor also its noise and bias."""

    #: sensor reading: white-noise std of one sample and std of the per-episode offset [unit]
    #: at ``sensor_noise`` / ``sensor_bias`` = 1 (None: not a sensor, no noise)
    noise_std: float | None = None
    bias_std: float | None = None


_LAT_YAW = (N_LATERAL_DAMPERS, N_YAW_DAMPERS)


def _per_damper(lateral: float, yaw: float) -> tuple[float, ...]:
    return (lateral,) * _LAT_YAW[0] + (yaw,) * _LAT_YAW[1]


#: the six damper commands in [-1, 1]; command u gives the actuator force u F_max
ACTIONS = NamedLayout([
    Block("lateral_damper", N_LATERAL_DAMPERS, "-", 1.0,
          "lateral damper command at box j (x F_max of the lateral actuator)"),
    Block("yaw_damper", N_YAW_DAMPERS, "-", 1.0,
          "yaw damper command at wheelset w (x F_max of the yaw actuator)"),
])

#: damper sub-slices shared by the actions and the per-damper observation blocks
LATERAL = slice(0, N_LATERAL_DAMPERS)
YAW = slice(N_LATERAL_DAMPERS, N_ACTIONS)

SENSOR_CLIP = 5.0  # bound of a scaled sensor signal
FULL_CLIP = 10.0   # bound of a scaled state entry


# --------------------------------------------------------------- observation registry
#: fills one block of one wagon's observation (float32 ``obs``) from its output ``row``,
#: state ``x``, axlebox accelerations ``box_acc``, static state ``x_static``, parameters
#: ``P`` and last ``action``: entry ``j + k`` is the raw signal times ``inv[j + k]``, clipped
#: to [``low[j + k]``, ``high[j + k]``] (:func:`put`); ``j`` the block's first entry
FillFunction = Callable[..., None]


@dataclass(frozen=True)
class Sensor:
    """One block of an observation set: its declaration (``block``: name, count, unit,
    scale, noise, bias), the bounds of its scaled entries, its per-episode reference
    magnitudes (``episode_scale(P) -> (N, count)``, when ``block.scale`` is None) and its
    njit fill function (:data:`FillFunction`). ``measured``: False for the agent's own
    last action (no delay, no noise)."""

    block: Block
    fill: FillFunction
    low: float = -SENSOR_CLIP
    high: float = SENSOR_CLIP
    episode_scale: Callable[[np.ndarray], np.ndarray] | None = None
    measured: bool = True

    def __post_init__(self) -> None:
        if (self.block.scale is None) == (self.episode_scale is None):
            raise ValueError(f"sensor {self.block.name!r}: a fixed scale or an episode_scale, "
                             "exactly one")


@dataclass(frozen=True)
class ObservationSet:
    """An observation set (preset ``observation: <name>``): its sensors, in order."""

    name: str
    description: str
    sensors: tuple[Sensor, ...]

    @cached_property
    def layout(self) -> NamedLayout:
        return NamedLayout([s.block for s in self.sensors])

    @property
    def noisy(self) -> bool:
        """Whether the set carries sim-to-real noise and bias (a block declares them)."""
        return any(s.block.noise_std is not None for s in self.sensors)


@njit(cache=True, error_model="numpy", inline="always")
def put(obs, j, value, low, high):
    """obs[j] = value clipped to [low[j], high[j]] as float32 (np.clip: NaN stays NaN)."""
    if value < low[j]:
        value = low[j]
    if value > high[j]:
        value = high[j]
    obs[j] = np.float32(value)


def force_reference(P: np.ndarray) -> np.ndarray:
    """(N, N_ACTIONS) actuator force limits of the dampers (lateral, then yaw) [N]."""
    out = np.empty((P.shape[0], N_ACTIONS))
    out[:, LATERAL] = P[:, p.DLA0 + DA_FMAX, None]
    out[:, YAW] = P[:, p.DYA0 + DA_FMAX, None]
    return out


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


# --- fill functions (numba reads module-level ints at compile time) -------------------------
_N_WS, _N_STATE = L.N_WS, L.N_STATE
_CB_YAW_RATE = L.vel(L.CB_YAW)
_ACC_Y, _DAMP_S, _DAMP_V, _DAMP_F = O.O_ACC_Y, O.O_DAMP_S, O.O_DAMP_V, O.O_DAMP_F


@njit(cache=True, error_model="numpy", inline="always")
def _from_row(row, first, n, inv, j, low, high, obs):
    """Entries j..j+n-1: the output row's entries first..first+n-1, scaled and clipped."""
    for k in range(n):
        put(obs, j + k, row[first + k] * inv[j + k], low, high)


@njit(cache=True, error_model="numpy", _nrt=False)
def _cb_acc_y(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    _from_row(row, _ACC_Y, _N_WS, inv, j, low, high, obs)


@njit(cache=True, error_model="numpy", _nrt=False)
def _cb_yaw_rate(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    put(obs, j, x[_CB_YAW_RATE] * inv[j], low, high)


@njit(cache=True, error_model="numpy", _nrt=False)
def _box_acc_y(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    _from_row(box_acc, 0, _N_WS, inv, j, low, high, obs)


@njit(cache=True, error_model="numpy", _nrt=False)
def _damper_stroke(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    _from_row(row, _DAMP_S, N_ACTIONS, inv, j, low, high, obs)


@njit(cache=True, error_model="numpy", _nrt=False)
def _damper_rate(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    _from_row(row, _DAMP_V, N_ACTIONS, inv, j, low, high, obs)


@njit(cache=True, error_model="numpy", _nrt=False)
def _damper_force(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    _from_row(row, _DAMP_F, N_ACTIONS, inv, j, low, high, obs)


@njit(cache=True, error_model="numpy", _nrt=False)
def _speed(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    put(obs, j, P[p.SPEED] * inv[j], low, high)


@njit(cache=True, error_model="numpy", _nrt=False)
def _speed_over_scale(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    put(obs, j, P[p.SPEED] / SPEED_SCALE, low, high)  # the full set divides by the scale


@njit(cache=True, error_model="numpy", _nrt=False)
def _action(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    _from_row(action, 0, N_ACTIONS, inv, j, low, high, obs)


@njit(cache=True, error_model="numpy", _nrt=False)
def _static_load(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    for w in range(_N_WS):  # static_wheelset_load: 2 Q0 per wheelset
        put(obs, j + w, 2.0 * P[p.Q0] * inv[j + w], low, high)


@njit(cache=True, error_model="numpy", _nrt=False)
def _state(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    for k in range(_N_STATE):
        put(obs, j + k, (x[k] - x_static[k]) * inv[j + k], low, high)


# --- the sensors: scales are typical peaks of the passive laden/empty Kbps on QN2 track,
# 100-160 km/h; noise and bias: the reasoning of docs/model/env.md (sim-to-real)
#: the agent's own last command, in [-1, 1]
LAST_ACTION = Sensor(Block("action", N_ACTIONS, "-", 1.0, "last action (already in [-1, 1])"),
                     _action, -1.0, 1.0, measured=False)
SENSOR_LIST: tuple[Sensor, ...] = (
    # MEMS accelerometer, 100-400 ug/sqrt(Hz) over the 50 Hz band (7-30 mm/s^2) plus floor
    # vibration not in the model; bias: 0.1 deg mounting tilt, g sin(0.1 deg) = 0.017 m/s^2
    Sensor(Block("cb_acc_y", L.N_WS, "m/s^2", 1.5,
                 "carbody floor lateral acceleration above ws w", noise_std=0.05,
                 bias_std=0.02), _cb_acc_y),
    # MEMS gyro, 0.01 deg/s/sqrt(Hz) over 50 Hz (1.2e-3 rad/s); bias instability after the
    # start-up calibration
    Sensor(Block("cb_yaw_rate", 1, "rad/s", 0.015, "carbody yaw rate (gyro)",
                 noise_std=1.0e-3, bias_std=2.0e-4), _cb_yaw_rate),
    # axlebox accelerometers see wheel-rail content above 50 Hz; tilt and temperature offset
    Sensor(Block("box_acc_y", L.N_WS, "m/s^2", 3.0,
                 "axlebox lateral acceleration of ws w (mean over the control period)",
                 noise_std=0.3, bias_std=0.05), _box_acc_y),
    # LVDT / draw-wire, 0.1 mm resolution and noise; zero offset after mounting
    Sensor(Block("damper_stroke", N_ACTIONS, "m", _per_damper(0.008, 0.002),
                 "damper strokes: lateral 8 mm, yaw 2 mm", noise_std=1.0e-4, bias_std=2.0e-4),
           _damper_stroke),
    # the stroke differentiated at 100 Hz: sqrt(2) 0.1 mm / 10 ms / ~3; a derivative has no
    # offset
    Sensor(Block("damper_rate", N_ACTIONS, "m/s", _per_damper(0.1, 0.03),
                 "damper stroke rates: lateral 0.1 m/s, yaw 0.03 m/s", noise_std=5.0e-3,
                 bias_std=0.0), _damper_rate),
    # load cell, 1 % of the 10 kN lateral actuator limit; zero drift 0.5 %
    Sensor(Block("damper_force", N_ACTIONS, "N", None,
                 "damper forces (load cells) / actuator force limit of each damper",
                 noise_std=100.0, bias_std=50.0), _damper_force,
           episode_scale=force_reference),
    # tachometer / GNSS speed, calibrated against distance
    Sensor(Block("speed", 1, "m/s", SPEED_SCALE, "running speed / 100 km/h", noise_std=0.1,
                 bias_std=0.0), _speed, 0.0, SENSOR_CLIP),
    LAST_ACTION,
)
# leaf-spring deflection sensor, 0.5 mm reading noise at the two springs' 2 x 1.1 MN/m of a
# wheelset (0.5 % of 22.5 t g); bias: friction hysteresis left after running-in (+-14 %
# break-out, mostly shaken out) and the zero offset, ~2 % of 22.5 t g
STATIC_LOAD = Sensor(Block("static_load", L.N_WS, "N", LOAD_SCALE,
                           "static wheelset load (both wheels) of ws w / laden value 22.5 t g",
                           noise_std=1.0e3, bias_std=5.0e3), _static_load, 0.0, SENSOR_CLIP)

#: the observation sets, in the order of their codes in ``observations.observe``
OBSERVATION_SETS: tuple[ObservationSet, ...] = (
    ObservationSet("sensors", "what a test wagon could carry, each signal divided by its "
                   "reference magnitude", SENSOR_LIST),
    # sensors plus the measured static load of each wheelset (load-weighing from the primary
    # leaf-spring static deflection, docs/model/env.md): one policy can adapt to the load
    ObservationSet("sensors_load", "`sensors`, then the static load of each wheelset",
                   (*SENSOR_LIST, STATIC_LOAD)),
    # the whole state minus the static equilibrium, per-coordinate scaled, speed, last action
    ObservationSet("full", "the simulator state minus the static equilibrium, then speed "
                   "and last action", (
                       Sensor(Block("state", L.N_STATE, "SI", None,
                                    "simulator state minus the static equilibrium",
                                    tuple(L.state_names())),
                              _state, -FULL_CLIP, FULL_CLIP, episode_scale=full_state_scale),
                       Sensor(Block("speed", 1, "m/s", SPEED_SCALE, "running speed / 100 km/h"),
                              _speed_over_scale, 0.0, SENSOR_CLIP),
                       Sensor(Block("action", N_ACTIONS, "-", 1.0, "last action"), _action,
                              -1.0, 1.0, measured=False))),
)


def observation_set(kind: str) -> ObservationSet:
    """The declaration of observation set ``kind`` (a name of :data:`OBSERVATION_SETS`)."""
    for s in OBSERVATION_SETS:
        if s.name == kind:
            return s
    raise ValueError(f"observation = {kind!r} is not allowed; choose one of "
                     f"{observation_names()}")


def observation_names() -> tuple[str, ...]:
    """The names of the observation sets (the preset's ``observation`` choices)."""
    return tuple(s.name for s in OBSERVATION_SETS)


def observation_layout(kind: str) -> NamedLayout:
    """The layout of observation set ``kind``."""
    return observation_set(kind).layout


def observation_of_size(n_obs: int) -> str:
    """The observation set whose layout has ``n_obs`` entries (the sizes differ: 30, 32,
    87), e.g. to give a trained model's input size back its env ``observation`` key."""
    for s in OBSERVATION_SETS:
        if s.layout.size == n_obs:
            return s.name
    raise ValueError(f"no observation set has {n_obs} entries; sizes: "
                     f"{ {s.name: s.layout.size for s in OBSERVATION_SETS} }")


#: observation set name -> its layout (``sensors``: 30 entries, ``sensors_load``: the 30 of
#: ``sensors`` then ``static_load``, ``full``: state, speed, action)
OBSERVATION_LAYOUTS: dict[str, NamedLayout] = {s.name: s.layout for s in OBSERVATION_SETS}
SENSORS = OBSERVATION_LAYOUTS["sensors"]
SENSORS_LOAD = OBSERVATION_LAYOUTS["sensors_load"]
FULL = OBSERVATION_LAYOUTS["full"]
