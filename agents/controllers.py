"""Classical controllers of the damping env behind an SB3-policy-like interface.

Every controller follows ``agents.policies`` (``predict``, one observation or a batch) and is
registered there next to its class, with what it needs from the env. They read the
``sensors`` observation by block name (``wagon_env.envs.layouts.SENSORS``: ``cb_acc_y``
floor lateral accelerations above the wheelsets, ``cb_yaw_rate``, ``damper_rate`` stroke
rates, obs = raw / scale).

Sign conventions (``wagon_env/suspension/dampers.py``, ``sim/kernel.py``): action u gives
the force F = u F_max of the actuator, which acts with +F on the carbody along the lateral
stroke coordinate (stroke = y_ws - y_carbody) or the yaw stroke (lever (psi_ws - psi_c)).
A force opposing the carbody motion is therefore F = -c v_carbody.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import agents.lqr  # noqa: F401  (registers ``lqr`` next to its class)
from agents.policies import REGISTRY, State, batch_obs, register_controller
from wagon_env.config import config_path
from wagon_env.envs.layouts import LATERAL, N_ACTIONS, SENSORS, YAW
from wagon_env.sim.layout import N_WS
from wagon_env.suspension.cases import load_suspension_cases
from wagon_env.yaml_load import read_yaml

#: sensor blocks read here and their observation scales (the env's)
ACC = SENSORS.slice("cb_acc_y")  # floor lateral accelerations above ws 0, 1
YAW_RATE = SENSORS.index("cb_yaw_rate")
RATES = SENSORS.slice("damper_rate")  # stroke rates of the dampers, in action order
ACC_SCALE = float(SENSORS.scales(["cb_acc_y"])[0])  # m/s^2
YAW_RATE_SCALE = float(SENSORS.scales(["cb_yaw_rate"])[0])  # rad/s
RATE_SCALES = SENSORS.scales(["damper_rate"])  # m/s, per damper


def actuator_force_limits() -> tuple[float, float]:
    """(lateral, yaw) actuator force limits F_max [N] of ``configs/suspension.yaml``
    (validated, cached by the suspension module)."""
    d = load_suspension_cases()["dampers"]
    return float(d["lateral"]["f_max"]), float(d["yaw"]["f_max"])


def _force_limits(lateral: float | None, yaw: float | None) -> tuple[float, float]:
    """Given force limits, the missing ones from the suspension config."""
    if lateral is None or yaw is None:
        lat0, yaw0 = actuator_force_limits()
        lateral = lat0 if lateral is None else lateral
        yaw = yaw0 if yaw is None else yaw
    return float(lateral), float(yaw)


class PassivePolicy:
    """Zero action: no supplementary damping in ``active`` mode, the passive Kbps viscous
    dampers alone in ``active+passive`` mode, the mid-range coefficient in semi-active."""

    def predict(self, obs: np.ndarray, state: State = None,
                episode_start: np.ndarray | None = None, deterministic: bool = True
                ) -> tuple[np.ndarray, State]:
        arr, single = batch_obs(obs)
        action = np.zeros((arr.shape[0], N_ACTIONS), dtype=np.float32)
        return (action[0] if single else action), state


class LinearFeedbackPolicy:
    """Static output feedback u = clip(K obs, -1, 1), K of shape (N_ACTIONS, n_obs) [1 / obs
    unit]."""

    def __init__(self, gain: np.ndarray) -> None:
        gain = np.asarray(gain, dtype=np.float64)
        if gain.ndim != 2 or gain.shape[0] != N_ACTIONS:
            raise ValueError(f"gain of shape {gain.shape}: expected ({N_ACTIONS}, n_obs)")
        self.gain = gain

    def predict(self, obs: np.ndarray, state: State = None,
                episode_start: np.ndarray | None = None, deterministic: bool = True
                ) -> tuple[np.ndarray, State]:
        arr, single = batch_obs(obs)
        if arr.shape[1] != self.gain.shape[1]:
            raise ValueError(f"observation has {arr.shape[1]} entries, gain expects "
                             f"{self.gain.shape[1]}")
        action = np.clip(arr @ self.gain.T, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state


class SkyhookPolicy:
    """Skyhook damping of the carbody lateral and yaw motion from the sensor observation.

    Lateral: the carbody lateral velocity above wheelset w is estimated by a leaky
    integrator of the floor acceleration (block ``cb_acc_y``, x 1.5 m/s^2),
    v_k = exp(-T / tau) v_{k-1} + T a_k, i.e. an integrator with a first-order high-pass
    of corner 1 / (2 pi tau) that removes the drift; the two lateral actuators of wheelset w
    (boxes 2w, 2w+1) command F = -c_lat v / 2 each. Yaw: the gyro (``cb_yaw_rate``, x 0.015 rad/s)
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
        arr, single = batch_obs(obs)
        n = arr.shape[0]
        v = np.zeros((n, N_WS)) if state is None else np.array(state, dtype=np.float64)
        v = v.reshape(n, N_WS)
        if episode_start is not None:
            v[np.asarray(episode_start, dtype=bool).reshape(n)] = 0.0
        acc = arr[:, ACC] * ACC_SCALE
        v = self.decay * v + self.control_period * acc
        yaw_rate = arr[:, YAW_RATE] * YAW_RATE_SCALE
        action = np.empty((n, N_ACTIONS))
        u_lat = -0.5 * self.c_lateral * v / self.f_max_lateral
        lateral = action[:, LATERAL]  # a view; box 2w + side belongs to wheelset w
        for w in range(N_WS):
            lateral[:, 2 * w:2 * w + 2] = u_lat[:, w:w + 1]
        action[:, YAW] = (-self.c_yaw * yaw_rate / self.f_max_yaw)[:, None]
        action = np.clip(action, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), (v[0] if single else v)


class ViscousPolicy:
    """Viscous dampers realised by the actuators: F_j = c_j v_j from the measured stroke
    rates (block ``damper_rate``), through the actuator lag and force limit of the env.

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
        self.gain = np.empty(N_ACTIONS)
        self.gain[LATERAL] = c_lateral * RATE_SCALES[LATERAL][0] / f_max_lateral
        self.gain[YAW] = c_yaw * RATE_SCALES[YAW][0] / f_max_yaw

    def predict(self, obs: np.ndarray, state: State = None,
                episode_start: np.ndarray | None = None, deterministic: bool = True
                ) -> tuple[np.ndarray, State]:
        arr, single = batch_obs(obs)
        action = np.clip(arr[:, RATES] * self.gain, -1.0, 1.0).astype(np.float32)
        return (action[0] if single else action), state


def controller_files(name: str) -> list[Path]:
    """The config files a registered controller reads (``viscous-best``: its setting)."""
    return [config_path("viscous_best", "agents")] if name == "viscous-best" else []


def best_viscous_setting(path: str | Path | None = None) -> dict[str, float]:
    """The best passive setting of the sweep (``python -m agents.passive_sweep``), read from
    ``configs/agents/viscous_best.yml``."""
    p = Path(path) if path is not None else config_path("viscous_best", "agents")
    if not p.exists():
        raise FileNotFoundError(f"{p}: run 'python -m agents.passive_sweep' first")
    data = read_yaml(p, "viscous setting")
    return {"c_lateral": float(data["c_lateral"]), "c_yaw": float(data["c_yaw"])}


register_controller("passive", lambda period: PassivePolicy(),
                    "zero action: no supplementary damping")
register_controller("kbps", lambda period: PassivePolicy(),
                    "the test's passive viscous dampers alone (zero action)",
                    env_kwargs={"damper_mode": "active+passive"})
register_controller("viscous", lambda period: ViscousPolicy(),
                    "Kbps viscous damper values through the actuators")
register_controller("viscous-best", lambda period: ViscousPolicy(**best_viscous_setting()),
                    "best viscous setting of python -m agents.passive_sweep")
register_controller("skyhook", lambda period: SkyhookPolicy(control_period=period),
                    "skyhook damping of the carbody lateral and yaw motion")

#: every registered controller name (this module's and ``agents.lqr``'s)
CONTROLLERS = tuple(REGISTRY)


def make_controller(name: str, control_period: float = 0.01) -> Any:
    """Controller by registered name (``CONTROLLERS``); run it on an env made with
    :func:`controller_env_kwargs` (e.g. ``kbps`` on the ``active+passive`` damper mode,
    ``lqr`` on the ``full`` observation)."""
    if name not in REGISTRY:
        raise ValueError(f"unknown controller {name!r}: one of {', '.join(CONTROLLERS)}")
    return REGISTRY[name].factory(control_period)


def controller_env_kwargs(name: str) -> dict[str, Any]:
    """Env keyword arguments the registered controller ``name`` needs (a copy)."""
    if name not in REGISTRY:
        raise ValueError(f"unknown controller {name!r}: one of {', '.join(CONTROLLERS)}")
    return dict(REGISTRY[name].env_kwargs)
