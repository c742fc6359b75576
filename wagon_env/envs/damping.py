"""``WagonDampingEnv``: active / semi-active damping of the Kbps two-axle freight wagon.

The agent commands the six supplementary dampers of the Kbps on-track test (thesis sec.
4.1): a lateral damper between each axlebox and the carbody (actions 0-3, box j = 2 *
wheelset + side, side 0 left) and one yaw damper per wheelset (actions 4-5, wheelset 0
leading). Every ``control_period`` (default 10 ms) the command is held while the simulator
takes its RK4 substeps; the observation, reward terms and derailment criteria are then
evaluated on one output sample. See ``docs/model/env.md``.

>>> import gymnasium, wagon_env.envs
>>> env = gymnasium.make("wagon_env/WagonDamping-v0", preset="laden_120")
>>> obs, info = env.reset(seed=0)
>>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numba.typed import List

from wagon_env.envs import observations as obs_mod
from wagon_env.envs import realism
from wagon_env.envs.curving_info import CURVING_INFO, curvatures, curving_info
from wagon_env.envs.episode import EpisodeFactory
from wagon_env.envs.inputs import check_actions, check_options
from wagon_env.envs.layouts import ACTIONS, observation_layout
from wagon_env.envs.presets import load_preset
from wagon_env.envs.render import Renderer, display_available
from wagon_env.envs.rewards import (
    DIAGNOSTICS,
    INFO_TERMS,
    NONE,
    NUMERICAL,
    REASONS,
    TERM_INDEX,
    TERMS,
    RewardModel,
)
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.sim.simulator import SimulationError
from wagon_env.vehicle import pindex as p

_ONE = np.zeros(1, dtype=np.int64)  # the single env's wagon index for envs/realism.py
#: the per-step figures of ``info`` besides the reward terms and the clock
INFO_DIAGNOSTICS = (*DIAGNOSTICS, *CURVING_INFO)


def episode_steps(duration: float, distance: float | None, speed: float, period: float) -> int:
    """Control steps of an episode: its duration, or its distance at ``speed`` if shorter."""
    n = max(1, int(round(duration / period)))
    if distance is not None:
        n = min(n, max(1, math.ceil(distance / (speed * period) - 1e-9)))
    return n


def step_diagnostics(model: RewardModel, rows: np.ndarray, P: np.ndarray, tracks: List,
                     slots: np.ndarray) -> dict[str, np.ndarray]:
    """(n,) arrays of ``INFO_DIAGNOSTICS`` for output rows (n, N_OUT) of wagons with
    parameters ``P`` running on ``tracks[slots[k]]`` (shared by the single and vector env)."""
    diag = model.diagnostics(rows, P)
    a = P[:, p.A]
    diag.update(curving_info(rows, curvatures(tracks, slots, rows, a), a))
    return diag


def configure(env: Any, preset: str | os.PathLike | Mapping[str, Any],
              kwargs: Mapping[str, Any], overrides: Mapping[str, Any] | None,
              record: bool = False) -> tuple[spaces.Box, spaces.Box]:
    """Set what the single and the vector env derive from a preset on ``env`` (preset,
    episode factory, reward model, control period, observation set and its bounds, the entry
    names ``observation_names`` / ``action_names`` and ``observation_structure``, block name ->
    entry count, of ``wagon_env.envs.layouts``) and return one wagon's action and observation
    spaces."""
    env.preset = load_preset(preset, kwargs, overrides)
    env.factory = EpisodeFactory(env.preset, record=record)
    env.model = RewardModel(env.preset["reward"], env.preset["termination"])
    env.reward_weights = {t: float(w) for t, w in zip(TERMS, env.model.weights)}
    env.control_period = float(env.preset["control_period"])
    env.n_substeps = env.factory.substeps
    env.observation = env.preset["observation"]  # set name: sensors, sensors_load, full
    env.full = env.observation == "full"
    layout = observation_layout(env.observation)
    env.observation_names = layout.names
    env.observation_structure = layout.structure()
    env.action_names = ACTIONS.names
    low, high = obs_mod.bounds(env.observation)
    env._low64, env._high64 = low.astype(np.float64), high.astype(np.float64)
    env.realism_spec = env.preset["realism"]
    return (spaces.Box(-1.0, 1.0, (ACTIONS.size,), dtype=np.float32),
            spaces.Box(low, high, dtype=np.float32))


class WagonDampingEnv(gym.Env[np.ndarray, np.ndarray]):
    """Gymnasium env: damper commands in [-1, 1] (``layouts.ACTIONS``: 4 lateral + 2 yaw) ->
    wagon running on a (random) track.

    Parameters
    ----------
    preset: preset name in ``configs/env`` (``laden_120``, ``empty_100``, ``train_random``,
        ...), a YAML path or a mapping.
    render_mode: None, ``"rgb_array"`` or ``"human"`` (needs a display).
    record: keep the simulator's recorded outputs (``env.unwrapped.sim.result()``).
    overrides: dotted preset overrides, e.g. ``{"randomise.speed": 30.0}``.
    **kwargs: top-level preset keys, deep-merged into the preset, e.g.
        ``damper_mode="semi-active"``, ``observation="full"``, ``control_period=0.02``,
        ``episode={"duration": 5.0}``, ``reward={"weights": {"effort": 0.5}}``.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 25}

    def __init__(self, preset: str | os.PathLike | Mapping[str, Any] = "laden_120", *,
                 render_mode: str | None = None, record: bool = False,
                 overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r} is not allowed; choose one of "
                             f"{self.metadata['render_modes']} or None")
        if render_mode == "human" and not display_available():
            raise ValueError("render_mode = 'human' needs a display (DISPLAY or "
                             "WAYLAND_DISPLAY); use render_mode='rgb_array' instead")
        self.render_mode = render_mode
        self.action_space, self.observation_space = configure(self, preset, kwargs, overrides,
                                                              record)
        self.sim = None
        #: sim-to-real layer (``envs/realism.py``); None when every option is off
        self._real = realism.make(self.realism_spec, 1, self.observation_space.shape[0],
                                  self.control_period, self.observation,
                                  obs_mod.bounds(self.observation))
        #: outputs (``wagon_env.sim.outputs``) measured at the end of the last reset / step
        #: (all NaN after a numerical failure); read it instead of measuring again
        self.last_row: np.ndarray | None = None
        self.episode: dict[str, Any] = {}
        self._done = True
        self._renderer = None
        # 'human' is offered only where a window can open (the env checker tries every mode)
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.control_period),
                         "render_modes": ["rgb_array"] + (["human"] if display_available()
                                                          else [])}
        if render_mode is not None:
            self._renderer = Renderer(self.control_period)

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        options = check_options(options) or None
        super().reset(seed=seed)
        params, sim, x_static = self.factory.episode(self.np_random, options)
        self.sim = sim
        self.episode = params
        self._P = sim.P[None, :].copy()
        self._const = self.model.episode_constants(self._P)
        self._tracks = List([sim.track.array])  # for the curvatures of the curving info
        self._x_static = x_static[None, :]
        self._inv_scale = obs_mod.inverse_scale(self._P, self.observation)
        speed = float(params["speed"])
        self._ds = np.array([speed * self.control_period])
        self._max_steps = episode_steps(self.preset["episode"]["duration"],
                                        self.preset["episode"]["distance"], speed,
                                        self.control_period)
        self._k = 0
        self._done = False
        self._action = np.zeros((1, ACTIONS.size))
        self._v_prev = sim.x[obs_mod.WS_VY][None, :]
        self._yq_count = np.zeros((1, L.N_WHEEL), dtype=np.int64)
        self._lift_count = np.zeros((1, L.N_WHEEL), dtype=np.int64)
        row = sim.measure()[None, :]
        self.last_row = row[0]
        obs = self._observe(row, sim.x[None, :], np.zeros((1, L.N_WS)))
        if self._real is not None:
            self._fref = obs_mod.force_reference(self._P)
            params["realism"] = self._real.reset_slot(0, self.np_random, self._inv_scale[0])
            obs = self._real.observe(_ONE, obs[None, :])[0]
        self._last_obs = obs
        if self._renderer is not None:
            self._renderer.reset()
            self._renderer.add(sim, row[0], self._action[0])
        info = {"episode_params": dict(params), "time": sim.time, "distance": sim.distance,
                "speed": speed, "max_steps": self._max_steps}
        return obs.copy(), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self.sim is None:
            raise RuntimeError("call reset() before step()")
        if self._done:
            raise RuntimeError("the episode is over (terminated or truncated): call reset()")
        a, clipped = self._check_action(action)
        self._k += 1
        failure = ""
        applied = a
        if self._real is not None:
            applied = self._real.command(_ONE, a[None, :], np.array([self._k]),
                                         self.last_row[None, O.S_DAMP_V], self._fref)[0]
        try:
            self.sim.step(self.n_substeps, applied)
        except SimulationError as exc:
            failure = str(exc)
        if failure:
            terms = np.zeros((1, len(TERMS)))
            code = NUMERICAL
            obs = self._last_obs
            diag = dict.fromkeys(INFO_DIAGNOSTICS, float("nan"))
            self.last_row = np.full_like(self.last_row, np.nan)
        else:
            row = self.sim.measure()[None, :]
            self.last_row = row[0]
            x = self.sim.x[None, :]
            v = x[:, obs_mod.WS_VY]
            box_acc = (v - self._v_prev) / self.control_period
            self._v_prev = v
            self._action = a[None, :]
            terms = self.model.terms(row, x, self._const)
            code = int(self.model.check(row, self._ds, self._const, self._yq_count,
                                        self._lift_count)[0])
            obs = self._observe(row, x, box_acc)
            if self._real is not None:
                obs = self._real.observe(_ONE, obs[None, :])[0]
            if self._tracks is None:  # after unpickling (a typed list does not pickle)
                self._tracks = List([self.sim.track.array])
            diag = {k: float(v[0]) for k, v in
                    step_diagnostics(self.model, row, self._P, self._tracks, _ONE).items()}
            if self._renderer is not None:
                self._renderer.add(self.sim, row[0], a)
        terminated = code != NONE
        truncated = (not terminated) and self._k >= self._max_steps
        if terminated:
            terms[0, TERM_INDEX["termination"]] = self._max_steps - self._k + 1
        reward = float(self.model.reward(terms)[0])
        self._done = terminated or truncated
        self._last_obs = obs
        info: dict[str, Any] = {name: float(terms[0, i]) for i, name in enumerate(INFO_TERMS)}
        info.update(time=self.sim.time, distance=self.sim.distance, speed=self.sim.speed,
                    termination_reason=REASONS[code], failure=failure, action_clipped=clipped,
                    **diag)
        if self.render_mode == "human":
            self.render()
        return obs.copy(), reward, terminated, truncated, info

    def set_speed(self, speed: float) -> None:
        """Change the running speed mid-episode [m/s], keeping the state (the speed-ramp
        method of thesis ch. 5 with a controller in the loop). The episode's step budget is
        kept; the distance-based checks and the speed observation follow the new speed."""
        if self.sim is None:
            raise RuntimeError("call reset() before set_speed()")
        self.sim.speed = float(speed)  # validates the range
        self._P[0, p.SPEED] = self.sim.speed
        self._ds[0] = self.sim.speed * self.control_period

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode="
                            "'rgb_array' or 'human' to the constructor")
            return None
        if self.sim is None:
            raise RuntimeError("call reset() before render()")
        if self._renderer is None:  # after unpickling: traces restart here
            self._renderer = Renderer(self.control_period)
            self._renderer.add(self.sim, self.sim.measure(), self._action[0])
        frame = self._renderer.frame(self.sim, self.episode)
        if self.render_mode == "human":
            self._renderer.show(frame)
            return None
        return frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ helpers
    def _check_action(self, action: Any) -> tuple[np.ndarray, bool]:
        """Validate an action: shape (ACTIONS.size,), numbers, finite; outside [-1, 1] it is
        clipped (or raises with ``action_bounds: raise``). Returns a new float64 array and
        the clip flag."""
        a, outside = check_actions(action, (ACTIONS.size,), self.preset["action_bounds"])
        np.clip(a, -1.0, 1.0, out=a)
        return a, bool(outside)

    def _observe(self, row: np.ndarray, x: np.ndarray, box_acc: np.ndarray) -> np.ndarray:
        return obs_mod.observe(self.observation, row, x, box_acc, self._x_static, self._inv_scale,
                               self._P, self._action, self._low64, self._high64)[0]

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_renderer"] = None  # a display window does not pickle; traces restart
        state["_tracks"] = None  # numba typed list: rebuilt from sim.track on the next step
        return state
