"""Stable-Baselines3 ``VecEnv`` adapter of the batched damping env (imports SB3).

>>> from wagon_env.envs.sb3 import WagonDampingSB3VecEnv
>>> venv = WagonDampingSB3VecEnv(num_envs=16, preset="train_random")
>>> # PPO("MlpPolicy", venv).learn(...)

Runs ``WagonDampingVectorEnv`` in ``SAME_STEP`` autoreset mode and converts to SB3's
conventions: ``dones = terminated | truncated``, one info dict per sub-env with
``TimeLimit.truncated`` and, for ended episodes, ``terminal_observation``.

Lean infos (the default): a sub-env whose episode goes on gets ``{"TimeLimit.truncated":
False}`` only; one whose episode ended gets its full last step info (every key of the single
env's, ``termination_reason`` for ``VecMonitor``) with ``terminal_observation``, as SB3 and
the training callbacks read them. Every key of the step for all sub-envs at once:
:meth:`WagonDampingSB3VecEnv.step_info` (one array per key, what ``agents.rollout_log``
reads). ``full_infos=True`` gives the single env's info dict for every sub-env every step.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from wagon_env.envs.vector import WagonDampingVectorEnv

#: the keys of a step's vector info that SB3's info holds elsewhere (``terminal_observation``)
_FINAL = ("final_obs", "final_info")


class WagonDampingSB3VecEnv(VecEnv):
    """SB3 view of ``num_envs`` batched wagons."""

    def __init__(self, num_envs: int = 8, preset: str | os.PathLike | Mapping[str, Any] =
                 "laden_120", *, full_infos: bool = False, **kwargs: Any) -> None:
        if not isinstance(full_infos, bool):
            raise TypeError(f"full_infos = {full_infos!r} must be True or False")
        self.full_infos = full_infos
        self.venv = WagonDampingVectorEnv(num_envs, preset, autoreset_mode=AutoresetMode.SAME_STEP,
                                          **kwargs)
        self.render_mode = None
        super().__init__(num_envs, self.venv.single_observation_space,
                         self.venv.single_action_space)
        self._actions: np.ndarray | None = None
        self._last: tuple[Mapping[str, Any], np.ndarray] | None = None

    def reset(self) -> np.ndarray:
        seeds = None if all(s is None for s in self._seeds) else list(self._seeds)
        options: list[Any] | None = None
        if any(self._options):
            options = [o or None for o in self._options]
        obs, infos = self.venv.reset(seed=seeds, options=options)
        self.reset_infos = _split(infos, self.num_envs)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        if self._actions is None:
            raise RuntimeError("step_async() must be called before step_wait()")
        obs, rewards, terminated, truncated, infos = self.venv.step(self._actions)
        self._actions = None
        dones = terminated | truncated
        self._last = (infos, dones)
        timeout = (truncated & ~terminated).tolist()
        if self.full_infos:
            out = _split(infos, self.num_envs, skip=_FINAL)
        else:
            out = [{} for _ in range(self.num_envs)]
        final = infos.get("final_info", {})
        for i in np.flatnonzero(dones):
            step_info = {k: v[i] for k, v in final.items() if not k.startswith("_")
                         and final["_" + k][i]}
            self.reset_infos[i] = out[i] if self.full_infos else _member(infos, i, _FINAL)
            out[i] = {**step_info, "terminal_observation": infos["final_obs"][i]}
        for info, t in zip(out, timeout):
            info["TimeLimit.truncated"] = t
        return obs, rewards.astype(np.float32), dones, out

    def step_info(self, key: str) -> np.ndarray:
        """The last step's info ``key`` of every sub-env, shape ``(num_envs,)``: for a
        sub-env whose episode ended, the value of its ending step (not of the reset)."""
        if self._last is None:
            raise RuntimeError("step_info() reads the last step: call step() first")
        infos, dones = self._last
        if key not in infos or key.startswith("_") or key in _FINAL:
            raise KeyError(f"step info key {key!r} is none of the step's "
                           f"{sorted(k for k in infos if not k.startswith('_'))}")
        values = infos[key]
        final = infos.get("final_info", {})
        if key in final and dones.any():
            values = np.where(dones & final["_" + key], final[key], values)
        return values

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]


def _split(infos: Mapping[str, Any], n: int, skip: Iterable[str] = ()) -> list[dict[str, Any]]:
    """Gymnasium vector info (arrays + masks) -> one dict per sub-env."""
    return [_member(infos, i, skip) for i in range(n)]


def _member(infos: Mapping[str, Any], i: int, skip: Iterable[str] = ()) -> dict[str, Any]:
    """Sub-env ``i``'s dict of a Gymnasium vector info (the keys its mask holds)."""
    out: dict[str, Any] = {}
    for key, values in infos.items():
        if key.startswith("_") or key in skip:
            continue
        mask = infos.get("_" + key)
        if mask is not None and not mask[i]:
            continue
        if isinstance(values, Mapping):
            out[key] = _member(values, i)
            continue
        v = values[i]
        out[key] = v.item() if isinstance(v, np.generic) else v
    return out
