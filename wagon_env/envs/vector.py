"""``WagonDampingVectorEnv``: N damping envs stepped by one parallel numba kernel.

A native Gymnasium ``VectorEnv`` (``gymnasium.make_vec(ENV_ID, num_envs=N)`` picks it through
the ``vector_entry_point``). Episode drawing, observations, rewards and termination are the
single env's code applied to (N, ...) arrays; the physics of all N wagons advances in one call
of ``wagon_env.sim.batch.step_batch`` (prange over the wagons). Sub-env ``i`` seeded with
``seed + i`` gives bit for bit the trajectory of ``WagonDampingEnv`` reset with that seed.

Autoreset: Gymnasium 1.x ``NEXT_STEP`` by default (the step after an episode ends resets
that sub-env, ignores its action and returns its reset observation with reward 0);
``SAME_STEP`` (reset within the ending step, the last observation and info in
``info["final_obs"]`` / ``info["final_info"]``) and ``DISABLED`` (reset with
``options={"reset_mask": mask}``) are also supported.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numba.typed import List

from wagon_env.envs import observations as obs_mod
from wagon_env.envs import realism
from wagon_env.envs.damping import INFO_DIAGNOSTICS, configure, episode_steps, step_diagnostics
from wagon_env.envs.inputs import check_actions, check_options
from wagon_env.envs.layouts import ACTIONS
from wagon_env.envs.rewards import INFO_TERMS, NONE, NUMERICAL, REASONS, TERM_INDEX
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.sim.batch import step_batch
from wagon_env.vehicle import pindex as p
from wagon_env.vehicle.parts import memory_size

_REASONS = np.array(REASONS, dtype=object)


def _item(value: Any) -> Any:
    """numpy scalar -> Python scalar (single-env info types)."""
    return value.item() if isinstance(value, np.generic) else value


class WagonDampingVectorEnv(VectorEnv):
    """``num_envs`` independent wagons of one preset, batched in numba."""

    metadata: dict[str, Any] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 8, preset: str | os.PathLike | Mapping[str, Any] =
                 "laden_120", *, render_mode: str | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 overrides: Mapping[str, Any] | None = None, **kwargs: Any) -> None:
        if not isinstance(num_envs, int) or isinstance(num_envs, bool) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r} must be a positive integer")
        if render_mode is not None:
            raise ValueError("WagonDampingVectorEnv does not render; use WagonDampingEnv with "
                             "render_mode='rgb_array' for frames")
        self.autoreset_mode = AutoresetMode(autoreset_mode)
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self.num_envs = num_envs
        self.single_action_space, self.single_observation_space = configure(
            self, preset, kwargs, overrides)
        self.dt = self.factory.dt
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        n = num_envs
        self._x = np.zeros((n, L.N_STATE))
        self._clock = np.zeros((n, 3))
        self._P = np.zeros((n, p.N_PARAMS))
        self._mem = np.zeros((n, memory_size()))
        self._cmd = np.zeros((n, ACTIONS.size))
        self._rows = np.zeros((n, O.N_OUT))
        self._status = np.zeros(n, dtype=np.int64)
        self._geo = List()
        self._creep = List()
        self._track = List()
        self._x_static = np.zeros((n, L.N_STATE))
        d_obs = self.single_observation_space.shape[0]
        self._inv_scale = np.ones((n, L.N_STATE if self.full else d_obs))
        self._last_obs = np.zeros((n, d_obs), dtype=np.float32)
        self._action = np.zeros((n, ACTIONS.size))
        self._v_prev = np.zeros((n, L.N_WS))
        self._yq_count = np.zeros((n, L.N_WHEEL), dtype=np.int64)
        self._lift_count = np.zeros((n, L.N_WHEEL), dtype=np.int64)
        self._k = np.zeros(n, dtype=np.int64)
        self._max_steps = np.ones(n, dtype=np.int64)
        self._ds = np.ones(n)
        self._done = np.zeros(n, dtype=bool)
        self._started = np.zeros(n, dtype=bool)
        self._rngs: list[np.random.Generator | None] = [None] * n
        self.episodes: list[dict[str, Any]] = [{} for _ in range(n)]
        self._const: dict[str, np.ndarray] = {}
        #: sim-to-real layer (``envs/realism.py``); None when every option is off
        self._real = realism.make(self.realism_spec, n, d_obs, self.control_period,
                                  self.observation, obs_mod.bounds(self.observation))
        self._fref = np.zeros((n, ACTIONS.size))

    # ------------------------------------------------------------------ reset
    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: Mapping[str, Any] | Sequence[Mapping[str, Any] | None] | None = None
              ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset the sub-envs (all, or ``options["reset_mask"]``); ``seed`` int -> sub-env i
        gets ``seed + i``; ``options`` one mapping for all or a list with one per sub-env."""
        n = self.num_envs
        if seed is None:
            seeds: list[int | None] = [None] * n
        elif isinstance(seed, int | np.integer):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"seed list length {len(seeds)} must equal num_envs = {n}")
        mask = np.ones(n, dtype=bool)
        per_env: list[Mapping[str, Any] | None]
        if options is None or isinstance(options, Mapping):
            opts = dict(options or {})
            if "reset_mask" in opts:
                mask = np.asarray(opts.pop("reset_mask"))
                if mask.shape != (n,) or mask.dtype != np.bool_ or not mask.any():
                    raise ValueError(f"options['reset_mask'] must be a bool array of shape "
                                     f"({n},) with at least one True, got {mask!r}")
            per_env = [check_options(opts) or None] * n
        else:
            if isinstance(options, str | bytes) or not isinstance(options, Sequence):
                raise TypeError(f"options must be a mapping, a list of {n} mappings or None, "
                                f"got {type(options).__name__} {options!r}")
            per_env = [check_options(o) or None for o in options]
            if len(per_env) != n:
                raise ValueError(f"options list length {len(per_env)} must equal num_envs = {n}")
        infos: dict[str, Any] = {}
        for i in np.flatnonzero(mask):
            info = self._reset_slot(int(i), seeds[i], per_env[i])
            infos = self._add_info(infos, info, int(i))
        self._const = self.model.episode_constants(self._P)
        return self._last_obs.copy(), infos

    def _reset_slot(self, i: int, seed: int | None, options: Mapping[str, Any] | None
                    ) -> dict[str, Any]:
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(seed)
        params, sim, x_static = self.factory.episode(self._rngs[i], options)
        self._x[i] = sim.x
        self._clock[i] = sim.clock
        self._P[i] = sim.P
        self._mem[i] = sim.mem
        if len(self._track) == 0:  # first reset: typed lists of the right item types
            for _ in range(self.num_envs):
                self._geo.append(sim.contact.geo)
                self._creep.append(sim.contact.creep)
                self._track.append(sim.track.array)
        self._geo[i] = sim.contact.geo
        self._creep[i] = sim.contact.creep
        self._track[i] = sim.track.array
        sl = slice(i, i + 1)
        P = self._P[sl]
        self._x_static[i] = x_static
        self._inv_scale[i] = obs_mod.inverse_scale(P, self.observation)[0]
        speed = float(params["speed"])
        self._ds[i] = speed * self.control_period
        self._max_steps[i] = episode_steps(self.preset["episode"]["duration"],
                                           self.preset["episode"]["distance"], speed,
                                           self.control_period)
        self._k[i] = 0
        self._done[i] = False
        self._started[i] = True
        self._action[i] = 0.0
        self._cmd[i] = 0.0
        self._v_prev[i] = sim.x[obs_mod.WS_VY]
        self._yq_count[i] = 0
        self._lift_count[i] = 0
        row = sim.measure()[None, :]
        self._last_obs[i] = self._observe(sl, row, np.zeros((1, L.N_WS)))[0]
        if self._real is not None:
            self._rows[i] = row[0]  # the stroke rates the first command's fallback reads
            self._fref[i] = obs_mod.force_reference(P)[0]
            params["realism"] = self._real.reset_slot(i, self._rngs[i], self._inv_scale[i])
            self._last_obs[i] = self._real.observe(np.array([i]), self._last_obs[i][None])[0]
        self.episodes[i] = params
        return {"episode_params": dict(params), "time": sim.time, "distance": sim.distance,
                "speed": speed, "max_steps": int(self._max_steps[i])}

    # ------------------------------------------------------------------ step
    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                          dict[str, Any]]:
        n = self.num_envs
        if not self._started.all():
            raise RuntimeError("call reset() before step()")
        a = self._check_actions(actions)
        clipped = (a < -1.0).any(axis=1) | (a > 1.0).any(axis=1)
        if clipped.any():
            if self.preset["action_bounds"] == "raise":
                raise ValueError(f"actions of sub-envs {np.flatnonzero(clipped).tolist()} are "
                                 "outside the action space [-1, 1]")
            np.clip(a, -1.0, 1.0, out=a)
        infos: dict[str, Any] = {}
        resetting = np.zeros(n, dtype=bool)
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            resetting = self._done.copy()
        elif self.autoreset_mode == AutoresetMode.DISABLED and self._done.any():
            raise RuntimeError(f"sub-envs {np.flatnonzero(self._done).tolist()} have ended; "
                               "reset them with options={'reset_mask': mask} (autoreset "
                               "disabled)")
        active = ~resetting
        rewards = np.zeros(n)
        terminated = np.zeros(n, dtype=bool)
        truncated = np.zeros(n, dtype=bool)
        obs = self._last_obs.copy()
        if active.any():
            if self._real is None:
                self._cmd[active] = a[active]
            else:
                act = np.flatnonzero(active)
                self._cmd[act] = self._real.command(act, a[act], self._k[act] + 1,
                                                    self._rows[act][:, O.S_DAMP_V],
                                                    self._fref[act])
            step_batch(self._x, self._clock, self.n_substeps, self.dt, self._P, self._mem,
                       self._geo, self._creep, self._track, self._cmd, active, self._rows,
                       self._status)
            ids = np.flatnonzero(active)
            # all active (the usual case): views instead of fancy-indexed copies
            sel: Any = slice(None) if ids.size == n else ids
            failed = self._status[sel] != 0
            rows = self._rows[sel]
            x = self._x[sel]
            const = self._const if ids.size == n else {k: v[ids] for k, v in
                                                        self._const.items()}
            v = x[:, obs_mod.WS_VY]
            box_acc = (v - self._v_prev[sel]) / self.control_period
            self._v_prev[sel] = v
            self._action[sel] = a[sel]
            terms = self.model.terms(rows, x, const)
            yq, lift = self._yq_count[sel], self._lift_count[sel]
            code = self.model.check(rows, self._ds[sel], const, yq, lift)
            self._yq_count[sel], self._lift_count[sel] = yq, lift
            o = self._observe(sel, rows, box_acc, x)
            if self._real is not None:
                o = self._real.observe(ids, o)
            diag = step_diagnostics(self.model, rows, self._P[sel], self._track, ids)
            if failed.any():
                terms[failed] = 0.0
                code[failed] = NUMERICAL
                o[failed] = self._last_obs[ids[failed]]
                for val in diag.values():
                    val[failed] = np.nan
            self._k[sel] += 1
            k = self._k[sel]
            term = code != NONE
            trunc = ~term & (k >= self._max_steps[sel])
            terms[term, TERM_INDEX["termination"]] = (self._max_steps[sel] - k + 1)[term]
            rewards[sel] = self.model.reward(terms)
            terminated[sel] = term
            truncated[sel] = trunc
            obs[sel] = o
            self._last_obs[sel] = o
            self._done[sel] = term | trunc
            infos.update(self._step_info(ids, terms, code, clipped[sel], diag))
        if self.autoreset_mode == AutoresetMode.SAME_STEP:
            for i in np.flatnonzero(self._done):
                final_info = {k: _item(v[i]) for k, v in infos.items()
                              if not k.startswith("_") and infos["_" + k][i]}
                for k in final_info:
                    infos["_" + k][i] = False
                infos = self._add_info(infos, {"final_obs": obs[i].copy(),
                                               "final_info": final_info}, int(i))
                resetting[i] = True
        for i in np.flatnonzero(resetting):
            info = self._reset_slot(int(i), None, None)
            obs[i] = self._last_obs[i]
            infos = self._add_info(infos, info, int(i))
        if resetting.any():
            self._const = self.model.episode_constants(self._P)
        return obs, rewards, terminated, truncated, infos

    def _step_info(self, idx: np.ndarray, terms: np.ndarray, code: np.ndarray,
                   clipped: np.ndarray, diag: Mapping[str, np.ndarray]) -> dict[str, Any]:
        n = self.num_envs
        mask = np.zeros(n, dtype=bool)
        mask[idx] = True
        out: dict[str, Any] = {}

        def put(key: str, values: np.ndarray, dtype: Any) -> None:
            arr = np.zeros(n, dtype=dtype) if dtype is not object else np.full(n, None, object)
            arr[idx] = values
            out[key] = arr
            out["_" + key] = mask.copy()

        for j, key in enumerate(INFO_TERMS):
            put(key, terms[:, j], np.float64)
        put("time", self._clock[idx, 0], np.float64)
        put("distance", self._clock[idx, 1], np.float64)
        put("speed", self._P[idx, p.SPEED], np.float64)
        put("termination_reason", _REASONS[code], object)
        fail = np.full(code.shape, "", dtype=object)
        bad = code == NUMERICAL
        if bad.any():
            fail[bad] = [f"integrator status {int(st)} (non-finite state or a wheel beyond the "
                         "contact range)" for st in self._status[idx][bad]]
        put("failure", fail, object)
        put("action_clipped", clipped, bool)
        for key in INFO_DIAGNOSTICS:
            put(key, diag[key], np.float64)
        return out

    # ------------------------------------------------------------------ helpers
    def _check_actions(self, actions: Any) -> np.ndarray:
        return check_actions(actions, (self.num_envs, ACTIONS.size),
                             self.preset["action_bounds"], "actions")[0]

    def _observe(self, idx: Any, rows: np.ndarray, box_acc: np.ndarray,
                 x: np.ndarray | None = None) -> np.ndarray:
        return obs_mod.observe(self.observation, rows, self._x[idx] if x is None else x, box_acc,
                               self._x_static[idx], self._inv_scale[idx], self._P[idx],
                               self._action[idx], self._low64, self._high64)

    def close_extras(self, **kwargs: Any) -> None:
        self._geo = self._creep = self._track = None  # type: ignore[assignment]
