"""What every policy shares: the SB3-like ``predict`` convention and the controller registry.

A policy has ``predict(obs, state=None, episode_start=None, deterministic=True) ->
(action, state)`` and accepts one observation (shape ``(n_obs,)``) or a batch (``(n_envs,
n_obs)``); the action has the matching shape ``(N_ACTIONS,)`` or ``(n_envs, N_ACTIONS)``, in
[-1, 1] (``wagon_env.envs.layouts.ACTIONS``).

A controller is registered next to its class with :func:`register_controller`: its name, a
factory ``(control_period) -> policy`` and what it needs from the env (``env_kwargs``:
observation mode, damper mode or any other preset key, passed to ``gymnasium.make``).
``agents.controllers.make_controller`` and the evaluation read the registry. This module
imports no controller, so controller modules import it without a cycle.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

State = Any
#: policy spec prefix of an RLlib checkpoint (``rllib:PATH``, ``agents.rllib_train``)
RLLIB_PREFIX = "rllib:"
#: policy spec prefix of a policy behind the safety supervisor (``supervised:SPEC``,
#: ``agents.supervisor``)
SUPERVISED_PREFIX = "supervised:"
#: the load-gated policy (``agents.load_gate``, ``configs/agents/load_gate.yml``)
LOAD_GATED = "load_gated"
#: a load-gated policy with its own gate file: ``load_gated:NAME`` (configs/agents/NAME.yml)
#: or ``load_gated:path/to/gate.yml``
LOAD_GATED_PREFIX = LOAD_GATED + ":"
#: the shipped generalist: the laden specialist at or above 20.25 t of measured axle load,
#: the recurrent generalist behind the safety supervisor below it
#: (``configs/agents/load_gate_generalist.yml``; docs/model/agents.md, "Product stage")
GENERALIST = LOAD_GATED_PREFIX + "load_gate_generalist"


def gate_file(spec: str) -> str | None:
    """The gate file a load-gated spec names (``""``: the default file of ``load_gated``),
    None when ``spec`` is not load-gated."""
    if spec == LOAD_GATED:
        return ""
    if spec.startswith(LOAD_GATED_PREFIX) and spec[len(LOAD_GATED_PREFIX):]:
        return spec[len(LOAD_GATED_PREFIX):]
    return None


#: the env settings a trained model takes from its training preset
MODEL_ENV_KEYS = ("observation", "control_period", "damper_mode")


@dataclass(frozen=True)
class ControllerSpec:
    """A registered controller: ``factory(control_period) -> policy`` and the env keyword
    arguments it needs (``{}``: the preset as it is)."""

    name: str
    factory: Callable[[float], Any]
    env_kwargs: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""


#: name -> spec, in registration order
REGISTRY: dict[str, ControllerSpec] = {}


def register_controller(name: str, factory: Callable[[float], Any], description: str,
                        env_kwargs: Mapping[str, Any] | None = None) -> ControllerSpec:
    """Register a controller (once per name)."""
    if name in REGISTRY:
        raise ValueError(f"controller {name!r} registered twice")
    spec = ControllerSpec(name, factory, dict(env_kwargs or {}), description)
    REGISTRY[name] = spec
    return spec


def batch_obs(obs: np.ndarray) -> tuple[np.ndarray, bool]:
    """(batch (n, n_obs) float64, True if ``obs`` was a single observation)."""
    arr = np.asarray(obs, dtype=np.float64)
    if arr.ndim == 1:
        return arr[None, :], True
    if arr.ndim != 2:
        raise ValueError(f"observation of shape {arr.shape}: expected (n_obs,) or (n, n_obs)")
    return arr, False
