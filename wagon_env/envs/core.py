"""``DampingCore``: the state and the reset / step / info logic of N damping-env wagons.

The single env (``damping.py``) is this core with one member, the vector env (``vector.py``)
with ``num_envs``; both only adapt it to their Gymnasium API. Each member keeps its own
state, friction memory, clock, parameters, contact tables and track (stacked (N, ...)
arrays, the tables and tracks in numba typed lists), its episode counters and its
observation scaling, held in the named bundles of ``envs/fused.py`` (``wagons``,
``commands``, ``task``, ``tally``, ``out``) and the typed lists ``geo``, ``creep``,
``track`` that a step passes to one compiled call; the
optional sim-to-real layer (``envs/realism.py``) wraps the commands before it and the
observations after it.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from numba.typed import List

from wagon_env.envs import fused, realism
from wagon_env.envs import observations as obs_mod
from wagon_env.envs.episode import EpisodeFactory
from wagon_env.envs.inputs import check_actions
from wagon_env.envs.layouts import ACTIONS, observation_layout
from wagon_env.envs.presets import load_preset
from wagon_env.envs.rewards import (
    N_CONST,
    NONE,
    NUMERICAL,
    REASONS,
    TERMS,
    RewardModel,
    compiling_terms,
)
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.sim.batch import N_WORK
from wagon_env.sim.bundles import Recording
from wagon_env.vehicle import pindex as p
from wagon_env.vehicle.parts import memory_size

#: info keys of a step, in order: the float figures before the texts, then the texts and the
#: clip flag, then the diagnostics (the order the env always gave)
INFO_HEAD = fused.INFO_NAMES[:fused.I_DIAG]
INFO_TEXT = fused.INFO_TEXT  # termination_reason, failure, action_clipped
INFO_DIAGNOSTICS = fused.INFO_NAMES[fused.I_DIAG:]


def compiled_entry(dispatcher: Any, args: tuple[Any, ...]) -> Any:
    """The compiled entry point of ``dispatcher`` for the types of ``args`` (None if it has
    none): calling it skips numba's type resolution of the arguments, which for named
    tuples runs in Python (about 6 us per step call). The types of a core's arguments never
    change: its arrays, bundles and typed lists are built once."""
    sig = tuple(dispatcher.typeof_pyval(a) for a in args)
    cres = dispatcher.overloads.get(sig)
    return None if cres is None else cres.entry_point


def episode_steps(duration: float, distance: float | None, speed: float, period: float) -> int:
    """Control steps of an episode: its duration, or its distance at ``speed`` if shorter."""
    n = max(1, int(round(duration / period)))
    if distance is not None:
        n = min(n, max(1, math.ceil(distance / (speed * period) - 1e-9)))
    return n


class DampingCore:
    """``n`` independent wagons of one preset (see the module doc).

    After :meth:`reset_members` / :meth:`step` the per-member results are in ``out``
    (``fused.StepOutput``: ``obs`` float32, ``reward``, ``info`` rows of
    ``fused.INFO_NAMES``, ``code`` the ``REASONS`` index), ``terminated``, ``truncated``,
    ``wagons.rows`` (the output sample, NaN after a numerical failure) and ``failures``
    (member -> message of the failed ones).
    """

    def __init__(self, n: int, preset: str | os.PathLike | Mapping[str, Any],
                 kwargs: Mapping[str, Any], overrides: Mapping[str, Any] | None,
                 record: bool = False) -> None:
        self.n = n
        self.preset = load_preset(preset, kwargs, overrides)
        self.record = record
        self.factory = EpisodeFactory(self.preset, record=record)
        self.model = RewardModel(self.preset["reward"], self.preset["termination"])
        self.reward_weights = {t: float(w) for t, w in zip(TERMS, self.model.weights)}
        self.control_period = float(self.preset["control_period"])
        self.n_substeps = self.factory.substeps
        self.dt = self.factory.dt
        self.observation = self.preset["observation"]  # a name of layouts.OBSERVATION_SETS
        self.full = self.observation == "full"
        layout = observation_layout(self.observation)
        self.observation_names = layout.names
        self.observation_structure = layout.structure()
        self.action_names = ACTIONS.names
        low, high = obs_mod.bounds(self.observation)
        self.action_space = spaces.Box(-1.0, 1.0, (ACTIONS.size,), dtype=np.float32)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        d_obs = layout.size
        self.realism_spec = self.preset["realism"]
        #: sim-to-real layer (``envs/realism.py``); None when every option is off
        self.real = realism.make(self.realism_spec, n, d_obs, self.control_period,
                                 self.observation, (low, high))
        self.timing = fused.Timing(int(self.n_substeps), float(self.dt),
                                   self.control_period)
        self.wagons = self._new_wagons(n)
        self.geo, self.creep, self.track = List(), List(), List()
        self.commands = fused.Commands(np.zeros((n, ACTIONS.size)), np.zeros((n, ACTIONS.size)))
        self.task = fused.Task(
            obs_mod.observation_kind(self.observation), np.zeros((n, L.N_STATE)),
            np.ones((n, d_obs)), low.astype(np.float64),
            high.astype(np.float64), np.zeros((n, N_CONST)), self.model.vector,
            self.model.weights, np.ones(n), np.ones(n, dtype=np.int64))
        self.tally = fused.Tally(np.zeros(n, dtype=np.int64),
                                 np.zeros((n, L.N_WHEEL), dtype=np.int64),
                                 np.zeros((n, L.N_WHEEL), dtype=np.int64), np.zeros((n, L.N_WS)))
        self.out = fused.StepOutput(np.zeros((n, d_obs), dtype=np.float32),
                                    np.zeros((n, fused.N_INFO)), np.zeros(n),
                                    np.zeros(n, dtype=np.int64))
        self.fref = np.zeros((n, ACTIONS.size))
        self.terminated = np.zeros(n, dtype=bool)
        self.truncated = np.zeros(n, dtype=bool)
        self.done = np.zeros(n, dtype=bool)
        self.started = np.zeros(n, dtype=bool)
        self.failures: dict[int, str] = {}
        self.sims: list[Any] = [None] * n
        self.episodes: list[dict[str, Any]] = [{} for _ in range(n)]
        self._mode = np.zeros(n, dtype=np.int64)
        self._all_step = np.full(n, fused.STEP, dtype=np.int64)
        self._rec_count = np.zeros((n, 1), dtype=np.int64)
        self._no_rec = Recording(np.zeros((n, 0, O.N_OUT)), 1, self._rec_count)
        self._kernel = fused.control_step_serial if n == 1 else fused.control_step
        #: the compiled entry point of ``_kernel`` for this core's argument types
        self._entry: Any = None

    @staticmethod
    def _new_wagons(n: int) -> fused.Wagons:
        """Zeroed physics arrays of ``n`` members."""
        return fused.Wagons(np.zeros((n, L.N_STATE)), np.zeros((n, 3)),
                            np.zeros((n, p.N_PARAMS)), np.zeros((n, memory_size())),
                            np.zeros(n, dtype=np.int64), np.zeros((n, O.N_OUT)),
                            np.zeros((n, N_WORK)))

    # ------------------------------------------------------------------ actions
    def check_actions(self, actions: Any, shape: tuple[int, ...]) -> tuple[np.ndarray, Any]:
        """The edge check of the agent's actions: a float64 copy clipped to [-1, 1] and the
        per-row clip flags (``inputs.check_actions``: shape, numbers, finite, bounds)."""
        if (type(actions) is np.ndarray and actions.shape == shape
                and actions.dtype.kind == "f"):
            a = actions.astype(np.float64)
            lo, hi = a.min(), a.max()
            if lo >= -1.0 and hi <= 1.0:  # the usual case (NaN fails both comparisons)
                return a, np.zeros(shape[:-1], dtype=bool) if len(shape) > 1 else False
        a, outside = check_actions(actions, shape, self.preset["action_bounds"],
                                   "action" if len(shape) == 1 else "actions")
        np.clip(a, -1.0, 1.0, out=a)
        return a, outside if len(shape) > 1 else bool(outside)

    # ------------------------------------------------------------------ reset
    def reset_members(self, ids: Sequence[int], rngs: Sequence[np.random.Generator],
                      options: Sequence[Mapping[str, Any] | None]) -> list[dict[str, Any]]:
        """Draw and start a new episode for members ``ids`` (generators ``rngs``, reset
        options); returns their reset ``info`` dicts."""
        if self.observation not in obs_mod.COMPILED_SETS:
            raise ValueError(f"observation set {self.observation!r} was declared after the "
                             "compiled observe was built: declare it in "
                             "layouts.OBSERVATION_SETS")
        mode = self._mode
        mode[:] = fused.SKIP
        params_of = []
        for i, rng, opts in zip(ids, rngs, options):
            params, sim, x_static = self.factory.episode(rng, opts)
            params_of.append(params)
            self._load(i, sim, x_static, float(params["speed"]))
            mode[i] = fused.MEASURE
        self._run(mode, self._no_rec)
        w, obs = self.wagons, self.out.obs
        infos = []
        for i, rng, params in zip(ids, rngs, params_of):
            if self.real is not None:
                self.fref[i] = obs_mod.force_reference(w.P[i:i + 1])[0]
                params["realism"] = self.real.reset_slot(i, rng, self.task.inv_scale[i])
                obs[i] = self.real.observe(np.array([i]), obs[i:i + 1])[0]
            self.episodes[i] = params
            infos.append({"episode_params": dict(params), "time": float(w.clock[i, L.C_TIME]),
                          "distance": float(w.clock[i, L.C_DIST]), "speed": float(params["speed"]),
                          "max_steps": int(self.task.max_steps[i])})
        return infos

    def _load(self, i: int, sim: Any, x_static: np.ndarray, speed: float) -> None:
        """Member ``i`` takes the reset Simulator's state, parameters and tables."""
        w, task, tally = self.wagons, self.task, self.tally
        self.sims[i] = sim
        w.x[i] = sim.x
        w.clock[i] = sim.clock
        w.P[i] = sim.P
        w.mem[i] = sim.mem
        if len(self.track) == 0:  # first reset: typed lists of the right item types
            for _ in range(self.n):
                self.geo.append(sim.contact.geo)
                self.creep.append(sim.contact.creep)
                self.track.append(sim.track.array)
        self.geo[i] = sim.contact.geo
        self.creep[i] = sim.contact.creep
        self.track[i] = sim.track.array
        w.work[i] = 0.0  # a new track: no track lookups held
        P = w.P[i:i + 1]
        task.x_static[i] = x_static
        task.inv_scale[i] = obs_mod.inverse_scale(P, self.observation)[0]
        task.const[i] = self.model.episode_constants(P)[0]
        task.ds[i] = speed * self.control_period
        task.max_steps[i] = episode_steps(self.preset["episode"]["duration"],
                                          self.preset["episode"]["distance"], speed,
                                          self.control_period)
        tally.k[i] = 0
        self.done[i] = False
        self.started[i] = True
        self.commands.action[i] = 0.0
        self.commands.cmd[i] = 0.0
        tally.v_prev[i] = sim.x[obs_mod.WS_VY]
        tally.yq_count[i] = 0
        tally.lift_count[i] = 0

    # ------------------------------------------------------------------ step
    def step(self, a: np.ndarray, active: np.ndarray | None = None) -> None:
        """One control step of the members ``active`` (all if None) with the checked
        actions ``a`` (n, 6) in [-1, 1]."""
        self.failures = {}
        cmd, action = self.commands
        if active is None:
            mode, ids = self._all_step, None
            action[:] = a
        else:
            mode = self._mode
            np.copyto(mode, np.where(active, fused.STEP, fused.SKIP))
            ids = np.flatnonzero(active)
            action[ids] = a[ids]
        if self.real is None:
            if ids is None:
                cmd[:] = a
            else:
                cmd[ids] = a[ids]
        else:
            act = np.arange(self.n) if ids is None else ids
            cmd[act] = self.real.command(act, a[act], self.tally.k[act] + 1,
                                         self.wagons.rows[act][:, O.S_DAMP_V], self.fref[act])
        recording = self._no_rec
        if self.record:
            rec_every = self.sims[0].record_every
            n_rec = (self.n_substeps + rec_every - 1) // rec_every + 1
            recording = Recording(np.zeros((self.n, n_rec, O.N_OUT)), rec_every,
                                  self._rec_count)
            self._rec_count[:] = 0
        self._run(mode, recording)
        act = np.arange(self.n) if ids is None else ids
        failed = self.wagons.status[act] != 0
        obs = self.out.obs
        if self.real is not None:
            ok = act[~failed]
            if ok.size:
                obs[ok] = self.real.observe(ok, obs[ok])
        term = self.out.code[act] != NONE
        self.terminated[act] = term
        self.truncated[act] = ~term & (self.tally.k[act] >= self.task.max_steps[act])
        self.done[act] = self.terminated[act] | self.truncated[act]
        if self.record:
            for i in act:
                self.sims[i]._chunks.append(recording.rows[i, :self._rec_count[i, 0]])
        for i in act[failed]:
            self.failures[int(i)] = str(self.synced_sim(int(i))._failure(
                self.wagons.status[i]))

    def _run(self, mode: np.ndarray, recording: Recording) -> None:
        args = (mode, self.timing, self.wagons, self.geo, self.creep, self.track,
                self.commands, recording, self.task, self.tally, self.out)
        if self._entry is not None:
            self._entry(*args)
            return
        with compiling_terms():  # the first call may compile the kernel
            self._kernel(*args)
        self._entry = compiled_entry(self._kernel, args)

    # ------------------------------------------------------------------ access
    def member_info(self, i: int, clipped: bool) -> dict[str, Any]:
        """The step ``info`` dict of member ``i`` (the single env's)."""
        values = self.out.info[i].tolist()
        info = dict(zip(INFO_HEAD, values[:fused.I_DIAG]))
        info["termination_reason"] = REASONS[self.out.code[i]]
        info["failure"] = self.failures.get(i, "")
        info["action_clipped"] = clipped
        info.update(zip(INFO_DIAGNOSTICS, values[fused.I_DIAG:]))
        return info

    def synced_sim(self, i: int) -> Any:
        """Member ``i``'s Simulator holding the member's current state, friction memory,
        clock, parameters and last command (its ``measure``, ``result`` and ``state`` read
        them)."""
        sim, w = self.sims[i], self.wagons
        sim.x[:] = w.x[i]
        sim.mem[:] = w.mem[i]
        sim.clock[:] = w.clock[i]
        sim.P[:] = w.P[i]
        sim._last_cmd = self.commands.cmd[i].copy()
        return sim

    def set_speed(self, i: int, speed: float) -> None:
        """Member ``i`` runs on at ``speed`` [m/s] (validated by the Simulator)."""
        sim = self.sims[i]
        sim.speed = float(speed)
        self.wagons.P[i, p.SPEED] = sim.speed
        self.task.ds[i] = sim.speed * self.control_period

    def failed(self, i: int) -> bool:
        """Whether member ``i``'s last step failed numerically."""
        return self.out.code[i] == NUMERICAL

    # numba typed lists and dispatchers do not pickle: rebuilt from the members' Simulators
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        for key in ("geo", "creep", "track", "_kernel", "_entry"):
            del state[key]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.geo, self.creep, self.track = List(), List(), List()
        if all(sim is not None for sim in self.sims):
            for sim in self.sims:
                self.geo.append(sim.contact.geo)
                self.creep.append(sim.contact.creep)
                self.track.append(sim.track.array)
        self._kernel = fused.control_step_serial if self.n == 1 else fused.control_step
        self._entry = None
