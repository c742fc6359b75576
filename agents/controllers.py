"""Classical controllers of the damping env behind an SB3-policy-like interface.

Every controller has ``predict(obs, state=None, episode_start=None, deterministic=True)
-> (action, state)`` and accepts one observation (shape ``(n_obs,)``) or a batch
(``(n_envs, n_obs)``); the action has the matching shape ``(6,)`` or ``(n_envs, 6)``, in
[-1, 1]. They read the ``sensors`` observation (``wagon_env/envs/observations.py``):

===  =======================================  ======================
idx  signal                                   scale (obs = raw/scale)
===  =======================================  ======================
0-1  carbody floor lateral acc. above ws 0,1  1.5 m/s^2
2    carbody yaw rate                         0.015 rad/s
11+j lateral damper stroke rate, box j        0.1 m/s
15+w yaw damper stroke rate, ws w             0.03 m/s
===  =======================================  ======================

Sign conventions (``wagon_env/suspension/dampers.py``, ``sim/kernel.py``): action u gives
the force F = u F_max of the actuator, which acts with +F on the carbody along the lateral
stroke coordinate (stroke = y_ws - y_carbody) or the yaw stroke (lever (psi_ws - psi_c)).
A force opposing the carbody motion is therefore F = -c v_carbody.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.envs.observations import SENSOR_SCALES

#: observation scales of the signals used here (the env's, see the table above)
ACC_SCALE = float(SENSOR_SCALES[0])  # m/s^2, floor lateral acceleration
YAW_RATE_SCALE = float(SENSOR_SCALES[2])  # rad/s, carbody yaw rate
LAT_RATE_SCALE = float(SENSOR_SCALES[11])  # m/s, lateral damper stroke rates (obs 11-14)
YAW_RATE_SCALE_STROKE = float(SENSOR_SCALES[15])  # m/s, yaw damper stroke rates (obs 15-16)


def actuator_force_limits() -> tuple[float, float]:
    """(lateral, yaw) actuator force limits F_max [N] of ``configs/suspension.yaml``
    (validated, cached by the suspension module)."""
    from wagon_env.suspension.cases import load_suspension_cases

    d = load_suspension_cases()["dampers"]
    return float(d["lateral"]["f_max"]), float(d["yaw"]["f_max"])


def _force_limits(lateral: float | None, yaw: float | None) -> tuple[float, float]:
    """Given force limits, the missing ones from the suspension config."""
    if lateral is None or yaw is None:
        lat0, yaw0 = actuator_force_limits()
        lateral = lat0 if lateral is None else lateral
        yaw = yaw0 if yaw is None else yaw
    return float(lateral), float(yaw)


State = Any


def _batch(obs: np.ndarray) -> tuple[np.ndarray, bool]:
    arr = np.asarray(obs, dtype=np.float64)
    if arr.ndim == 1:
        return arr[None, :], True
    if arr.ndim != 2:
        raise ValueError(f"observation of shape {arr.shape}: expected (n_obs,) or (n, n_obs)")
    return arr, False


class PassivePolicy:
    """Zero action: no supplementary damping in ``active`` mode, the passive Kbps viscous
    dampers alone in ``active+passive`` mode, the mid-range coefficient in semi-active."""

    def predict(self, obs: np.ndarray, state: State = None,
                episode_start: np.ndarray | None = None, deterministic: bool = True
                ) -> tuple[np.ndarray, State]:
        arr, single = _batch(obs)
        action = np.zeros((arr.shape[0], 6), dtype=np.float32)
        return (action[0] if single else action), state


class LinearFeedbackPolicy:
    """Static output feedback u = clip(K obs, -1, 1), K of shape (6, n_obs) [1 / obs unit]."""

    def __init__(self, gain: np.ndarray) -> None:
        gain = np.asarray(gain, dtype=np.float64)
        if gain.ndim != 2 or gain.shape[0] != 6:
            raise ValueError(f"gain of shape {gain.shape}: expected (6, n_obs)")
        self.gain = gain

    def predict(self, obs: np.ndarray, state: State = None,
                episode_start: np.ndarray | None = None, deterministic: bool = True
                ) -> tuple[np.ndarray, State]:
        arr, single = _batch(obs)
        if arr.shape[1] != self.gain.shape[1]:
            raise ValueError(f"observation has {arr.shape[1]} entries, gain expects "
                             f"{self.gain.shape[1]}")
        action = np.clip(arr @ self.gain.T, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state


class SkyhookPolicy:
    """Skyhook damping of the carbody lateral and yaw motion from the sensor observation.

    Lateral: the carbody lateral velocity above wheelset w is estimated by a leaky
    integrator of the floor acceleration obs[w] (x 1.5 m/s^2),
    v_k = exp(-T / tau) v_{k-1} + T a_k, i.e. an integrator with a first-order high-pass
    of corner 1 / (2 pi tau) that removes the drift; the two lateral actuators of wheelset w
    (boxes 2w, 2w+1) command F = -c_lat v / 2 each. Yaw: the gyro obs[2] (x 0.015 rad/s)
    gives the yaw-damper command F = -c_yaw psi_dot on both wheelsets. The integrator states
    (n_envs, 2) travel in ``state``; ``episode_start`` resets them.
    """

    def __init__(self, c_lateral: float = 4.0e4, c_yaw: float = 4.0e5,
                 control_period: float = 0.01, tau: float = 1.0,
                 f_max_lateral: float | None = None, f_max_yaw: float | None = None) -> None:
        if control_period <= 0.0 or tau <= 0.0:
            raise ValueError("control_period and tau must be positive")
        self.c_lateral = float(c_lateral)  # N s/m, per wheelset (both boxes together)
        self.c_yaw = float(c_yaw)  # N s/rad, per yaw damper
        self.control_period = float(control_period)  # s
        self.decay = float(np.exp(-control_period / tau))
        self.f_max_lateral, self.f_max_yaw = _force_limits(f_max_lateral, f_max_yaw)  # N

    def predict(self, obs: np.ndarray, state: State = None,
                episode_start: np.ndarray | None = None, deterministic: bool = True
                ) -> tuple[np.ndarray, State]:
        arr, single = _batch(obs)
        n = arr.shape[0]
        v = np.zeros((n, 2)) if state is None else np.array(state, dtype=np.float64)
        v = v.reshape(n, 2)
        if episode_start is not None:
            v[np.asarray(episode_start, dtype=bool).reshape(n)] = 0.0
        acc = arr[:, 0:2] * ACC_SCALE
        v = self.decay * v + self.control_period * acc
        yaw_rate = arr[:, 2] * YAW_RATE_SCALE
        action = np.empty((n, 6))
        u_lat = -0.5 * self.c_lateral * v / self.f_max_lateral
        action[:, 0:2] = u_lat[:, 0:1]
        action[:, 2:4] = u_lat[:, 1:2]
        action[:, 4:6] = (-self.c_yaw * yaw_rate / self.f_max_yaw)[:, None]
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), (v[0] if single else v)


class ViscousPolicy:
    """Viscous dampers realised by the actuators: F_j = c_j v_j from the measured stroke
    rates (obs 11-16), through the actuator lag and force limit of the env.

    The force acts along the stroke coordinate (+ on the carbody, - on the wheelset), so
    F = +c v opposes the stroke rate exactly like the passive damper ``c(v) v`` of
    ``suspension/dampers.py`` (Kbps test values: c_lateral 30 kN s/m per axlebox, c_yaw
    100 kN s/m per yaw linkage, ``configs/suspension.yaml``). Stateless.
    """

    def __init__(self, c_lateral: float = 30.0e3, c_yaw: float = 100.0e3,
                 f_max_lateral: float | None = None, f_max_yaw: float | None = None) -> None:
        if c_lateral < 0.0 or c_yaw < 0.0:
            raise ValueError(f"damping coefficients must be >= 0, got c_lateral = {c_lateral}"
                             f" N s/m, c_yaw = {c_yaw} N s/m")
        self.c_lateral = float(c_lateral)  # N s/m, per axlebox damper
        self.c_yaw = float(c_yaw)  # N s/m, per yaw damper (stroke = lever x yaw angle)
        f_max_lateral, f_max_yaw = _force_limits(f_max_lateral, f_max_yaw)
        self.gain = np.array([c_lateral * LAT_RATE_SCALE / f_max_lateral] * 4
                             + [c_yaw * YAW_RATE_SCALE_STROKE / f_max_yaw] * 2)

    def predict(self, obs: np.ndarray, state: State = None,
                episode_start: np.ndarray | None = None, deterministic: bool = True
                ) -> tuple[np.ndarray, State]:
        arr, single = _batch(obs)
        action = np.clip(arr[:, 11:17] * self.gain, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state


def best_viscous_setting(path: str | Path | None = None) -> dict[str, float]:
    """The best passive setting of the sweep (``python -m agents.passive_sweep``), read from
    ``configs/agents/viscous_best.yml``."""
    import yaml

    from wagon_env.config import config_path

    p = Path(path) if path is not None else config_path("viscous_best", "agents")
    if not p.exists():
        raise FileNotFoundError(f"{p}: run 'python -m agents.passive_sweep' first")
    data = yaml.safe_load(p.read_text())
    return {"c_lateral": float(data["c_lateral"]), "c_yaw": float(data["c_yaw"])}


CONTROLLERS = ("passive", "kbps", "viscous", "viscous-best", "skyhook", "lqr")


def make_controller(name: str, control_period: float = 0.01) -> Any:
    """Controller by name (``CONTROLLERS``): ``passive`` (zero action), ``kbps`` (zero action
    on the env's ``active+passive`` mode: the test's passive dampers alone, see
    ``agents.evaluate.policy_env_overrides``), ``viscous`` (Kbps values through the
    actuators), ``viscous-best`` (best setting of the sweep), ``skyhook`` or ``lqr``
    (full-state LQR designed for the laden wagon at 120 km/h, ``agents/lqr.py``; needs the
    env's ``full`` observation)."""
    if name in ("passive", "kbps"):
        return PassivePolicy()
    if name == "viscous":
        return ViscousPolicy()
    if name == "viscous-best":
        return ViscousPolicy(**best_viscous_setting())
    if name == "skyhook":
        return SkyhookPolicy(control_period=control_period)
    if name == "lqr":
        from agents.lqr import LQRPolicy

        return LQRPolicy()
    raise ValueError(f"unknown controller {name!r}: one of {', '.join(CONTROLLERS)}")
