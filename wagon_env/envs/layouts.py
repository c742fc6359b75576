"""Named layouts of the env's vectors: the sensor and full-state observations and the action.

Every index the env, the rewards and the controllers use is taken from these layouts by
name; no other module writes a layout size. A layout is a sequence of blocks; a block has a
name, a count, a unit and the reference magnitude the raw signal is divided by (``None``:
set per episode, e.g. the actuator force limits), and for a sensor the noise and bias of its
reading (the sim-to-real defaults, ``envs/realism.py``). Entry names are ``<block>_<k>`` for
blocks of several entries (or the names a block lists), ``<block>`` otherwise. The
observation tables of docs/model/env.md are generated from these declarations
(``observations.observation_table``, tested).

The physical layouts they point into are ``wagon_env.sim.layout`` (state vector) and
``wagon_env.sim.outputs`` (recorded outputs); the damper numbering is theirs: dampers 0-3
lateral (one per axlebox, box = 2 * wheelset + side, side 0 left), 4-5 yaw (per wheelset).
"""

from __future__ import annotations

from dataclasses import dataclass

from wagon_env import named_layout
from wagon_env.named_layout import NamedLayout
from wagon_env.sim import layout as L
from wagon_env.units import KMH_PER_M_S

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

#: the ``sensors`` observation: what a test wagon could carry, each signal divided by its
#: reference magnitude (typical peaks of the passive laden/empty Kbps on QN2 track,
#: 100-160 km/h)
#: 100 km/h); noise and bias: the reasoning of docs/model/env.md (sim-to-real)
SENSORS = NamedLayout([
    # MEMS accelerometer, 100-400 ug/sqrt(Hz) over the 50 Hz band (7-30 mm/s^2) plus floor
    # vibration not in the model; bias: 0.1 deg mounting tilt, g sin(0.1 deg) = 0.017 m/s^2
    Block("cb_acc_y", L.N_WS, "m/s^2", 1.5, "carbody floor lateral acceleration above ws w",
          noise_std=0.05, bias_std=0.02),
    # MEMS gyro, 0.01 deg/s/sqrt(Hz) over 50 Hz (1.2e-3 rad/s); bias instability after the
    # start-up calibration
    Block("cb_yaw_rate", 1, "rad/s", 0.015, "carbody yaw rate (gyro)",
          noise_std=1.0e-3, bias_std=2.0e-4),
    # axlebox accelerometers see wheel-rail content above 50 Hz; tilt and temperature offset
    Block("box_acc_y", L.N_WS, "m/s^2", 3.0,
          "axlebox lateral acceleration of ws w (mean over the control period)",
          noise_std=0.3, bias_std=0.05),
    # LVDT / draw-wire, 0.1 mm resolution and noise; zero offset after mounting
    Block("damper_stroke", N_ACTIONS, "m", _per_damper(0.008, 0.002),
          "damper strokes: lateral 8 mm, yaw 2 mm", noise_std=1.0e-4, bias_std=2.0e-4),
    # the stroke differentiated at 100 Hz: sqrt(2) 0.1 mm / 10 ms / ~3; a derivative has no
    # offset
    Block("damper_rate", N_ACTIONS, "m/s", _per_damper(0.1, 0.03),
          "damper stroke rates: lateral 0.1 m/s, yaw 0.03 m/s", noise_std=5.0e-3,
          bias_std=0.0),
    # load cell, 1 % of the 10 kN lateral actuator limit; zero drift 0.5 %
    Block("damper_force", N_ACTIONS, "N", None,
          "damper forces (load cells) / actuator force limit of each damper",
          noise_std=100.0, bias_std=50.0),
    # tachometer / GNSS speed, calibrated against distance
    Block("speed", 1, "m/s", SPEED_SCALE, "running speed / 100 km/h", noise_std=0.1,
          bias_std=0.0),
    Block("action", N_ACTIONS, "-", 1.0, "last action (already in [-1, 1])"),
])

#: the ``sensors_load`` observation: ``sensors`` plus the measured static load of each
#: wheelset (load-weighing from the primary leaf-spring static deflection, docs/model/env.md),
#: so one policy can adapt to the load case; the first SENSORS.size entries are ``sensors``
SENSORS_LOAD = NamedLayout([
    *SENSORS.blocks,
    # leaf-spring deflection sensor, 0.5 mm reading noise at the two springs' 2 x 1.1 MN/m
    # of a wheelset (0.5 % of 22.5 t g); bias: friction hysteresis left after running-in
    # (+-14 % break-out, mostly shaken out) and the zero offset, ~2 % of 22.5 t g
    Block("static_load", L.N_WS, "N", LOAD_SCALE,
          "static wheelset load (both wheels) of ws w / laden value 22.5 t g",
          noise_std=1.0e3, bias_std=5.0e3),
])

#: the ``full`` observation: the whole state minus the static equilibrium, per-coordinate
#: scaled (``observations.full_state_scale``), then speed and last action
FULL = NamedLayout([
    Block("state", L.N_STATE, "SI", None, "simulator state minus the static equilibrium",
          tuple(L.state_names())),
    Block("speed", 1, "m/s", SPEED_SCALE, "running speed / 100 km/h"),
    Block("action", N_ACTIONS, "-", 1.0, "last action"),
])

#: damper sub-slices shared by the actions and the per-damper observation blocks
LATERAL = slice(0, N_LATERAL_DAMPERS)
YAW = slice(N_LATERAL_DAMPERS, N_ACTIONS)


#: observation set name (preset key ``observation``) -> its layout
OBSERVATION_LAYOUTS: dict[str, NamedLayout] = {"sensors": SENSORS, "sensors_load": SENSORS_LOAD,
                                               "full": FULL}


def observation_layout(kind: str) -> NamedLayout:
    """The layout of observation set ``kind`` (``sensors``, ``sensors_load`` or ``full``)."""
    try:
        return OBSERVATION_LAYOUTS[kind]
    except KeyError:
        raise ValueError(f"observation = {kind!r} is not allowed; choose one of "
                         f"{list(OBSERVATION_LAYOUTS)}") from None


def observation_of_size(n_obs: int) -> str:
    """The observation set whose layout has ``n_obs`` entries (the sizes differ: 30, 32,
    87), e.g. to give a trained model's input size back its env ``observation`` key."""
    for kind, layout in OBSERVATION_LAYOUTS.items():
        if layout.size == n_obs:
            return kind
    raise ValueError(f"no observation set has {n_obs} entries; sizes: "
                     f"{ {k: v.size for k, v in OBSERVATION_LAYOUTS.items()} }")

