"""Load-gated policy: the measured static load picks, per episode, one of two policies.

The laden-only policy (``reference_laden``) reaches the laden comfort target but fails the
empty wagon; the generalist (``reference``) is safe on every load but gives up laden comfort
(docs/results.md). The gate runs, per wagon and episode, the ``heavy`` policy when the
measured axle load is at or above ``threshold`` and the ``light`` one otherwise
(``configs/agents/load_gate.yml``). The axle load is the mean over the wheelsets of the
observation block ``static_load`` (each wheelset's static load, what a load-weighing system
reads from the primary leaf springs; ``wagon_env.envs.layouts``) divided by g: 6.5 t empty,
18 t test, 22.5 t laden (the load cases' names). It is read at the episode's first
step and latched for the episode (the static load does not change while running; a latch
keeps sensor noise from switching policies). The env observes ``sensors_load``; a policy
trained on ``sensors`` gets that observation's first entries (the same names, in order).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.policies import LOAD_GATED, batch_obs, gate_file
from wagon_env.config import config_path
from wagon_env.vehicle.params import GRAVITY
from wagon_env.yaml_load import read_yaml

__all__ = ["LOAD_GATED", "Gate", "LoadGatedPolicy", "gate_path", "load_gate"]
#: the default gate file (``configs/agents/load_gate.yml``)
DEFAULT_CONFIG = "load_gate"
#: the observation set the gate reads (it carries the measured static load)
OBSERVATION = "sensors_load"


@dataclass(frozen=True)
class Gate:
    """Policy specs below (``light``) and at or above (``heavy``) the axle-load
    ``threshold`` [kg]."""

    light: str
    heavy: str
    threshold: float


def gate_path(path: str | Path | None = None) -> Path:
    """The gate file: a name in ``configs/agents`` or a path (default ``load_gate.yml``)."""
    return config_path(path or DEFAULT_CONFIG, "agents")


def load_gate(path: str | Path | None = None) -> Gate:
    """The gate file (a name in ``configs/agents`` or a path; default
    ``configs/agents/load_gate.yml``), checked: ValueError naming the field, its value and
    what is allowed."""
    path = gate_path(path)
    doc = read_yaml(path, "load gate config")
    where = f"load gate config {path}"
    if not isinstance(doc, Mapping):
        raise ValueError(f"{where}: needs light, heavy and threshold")
    for key in ("light", "heavy"):
        value = doc.get(key)
        if not isinstance(value, str) or not value or gate_file(value) is not None:
            raise ValueError(f"{where}: {key} = {value!r}, allowed: a policy spec that is "
                             f"not itself load-gated ({LOAD_GATED!r})")
    threshold = doc.get("threshold")
    if (not isinstance(threshold, int | float) or isinstance(threshold, bool)
            or not 0 < threshold < 1.0e5):
        raise ValueError(f"{where}: threshold = {threshold!r}, allowed an axle load in "
                         "(0, 1e5) kg")
    return Gate(doc["light"], doc["heavy"], float(threshold))


def _observation_of(policy: Any) -> str:
    layout = getattr(policy, "layout", None) or {}
    return str(layout.get("observation", "sensors"))


class LoadGatedPolicy:
    """``light`` below and ``heavy`` at or above ``threshold`` [kg] of measured axle load."""

    def __init__(self, light: Any, heavy: Any, threshold: float) -> None:
        from wagon_env.envs.layouts import OBSERVATION_LAYOUTS

        layout = OBSERVATION_LAYOUTS[OBSERVATION]
        block = next(b for b in layout.blocks if b.name == "static_load")
        self.load_slice = layout.slice("static_load")
        self.load_scale = float(block.scale)
        self.threshold = float(threshold)
        self.policies = (light, heavy)
        self.sizes = []
        for policy in self.policies:
            name = _observation_of(policy)
            sub = OBSERVATION_LAYOUTS[name]
            if list(sub.names) != list(layout.names[:sub.size]):
                raise ValueError(f"load gate: a policy reads observation {name!r}, which is "
                                 f"not the start of {OBSERVATION!r}")
            self.sizes.append(sub.size)
        self.layout = {**(getattr(light, "layout", None) or {}), "observation": OBSERVATION}
        self.source = (f"load-gated {getattr(light, 'source', 'light')} / "
                       f"{getattr(heavy, 'source', 'heavy')} at {threshold:g} kg")

    def axle_load(self, batch: np.ndarray) -> np.ndarray:
        """Measured axle load [kg] of each observation row: the wheelsets' mean."""
        return batch[:, self.load_slice].mean(axis=1) * self.load_scale / GRAVITY

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        batch, single = batch_obs(obs)
        n = batch.shape[0]
        inner, heavy = state if state is not None else ([None, None], None)
        inner = list(inner)
        reading = self.axle_load(batch) >= self.threshold
        if heavy is None:
            heavy = reading
        elif episode_start is not None:  # a new episode reads the load again
            heavy = np.where(np.asarray(episode_start, dtype=bool).reshape(n), reading, heavy)
        actions = []
        for k, (policy, size) in enumerate(zip(self.policies, self.sizes)):
            # both run every step: their states stay whole
            act, inner[k] = policy.predict(batch[:, :size], state=inner[k],
                                           episode_start=episode_start,
                                           deterministic=deterministic)
            actions.append(np.asarray(act, dtype=np.float64).reshape(n, -1))
        action = np.where(heavy[:, None], actions[1], actions[0])
        return (action[0] if single else action), (inner, heavy)
