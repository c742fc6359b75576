"""Metrics of the evaluation, pooled over episodes, and the validation-seed scorer.

Every metric pools all samples (one per control step) of the episodes it is given; units in
``METRICS``. :func:`target_score` is the issue-7 figure of merit against the passive wagon.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np

from agents.controllers import PassivePolicy
from agents.episodes import RECORDS, run_on_seeds
from agents.scenarios import VALIDATION_SEED, parse_scenario
from wagon_env.envs import ENV_ID

METRICS: tuple[tuple[str, str], ...] = (
    ("rms_carbody_lat_acc", "m/s^2"),   # rms over both floor points and all samples
    ("max_carbody_lat_acc", "m/s^2"),   # max |a_y| of the floor points
    ("max_wheelset_lat_amp", "m"),      # max |y_ws| relative to the track centre line
    ("rms_wheelset_lat_amp", "m"),
    ("p99_Y", "N"),                     # 99th percentile of |Y| over the four wheels
    ("p99_sumY", "N"),                  # 99th percentile of |sum Y| over the two wheelsets
    ("max_Y_over_Q", "-"),              # max Y/Q, Y outward positive
    ("rms_actuator_force", "N"),        # rms over the six actuators
    ("mean_actuator_power", "W"),       # mean of sum over dampers of |F_act v|
    ("critical_speed", "m/s"),          # speed ramp with the controller (critical_speed)
)


def target_score(m: Mapping[str, float], ref: Mapping[str, float]) -> float:
    """Mean of the two issue-7 target ratios against a reference (the passive wagon): rms
    carbody lateral acceleration and max leading-wheelset amplitude (lower is better)."""
    return 0.5 * (m["rms_carbody_lat_acc"] / ref["rms_carbody_lat_acc"]
                  + m["max_wheelset_lat_amp"] / ref["max_wheelset_lat_amp"])


def score_on_validation_seeds(candidates: Iterable[tuple[Any, Any]], scenario: str,
                              episodes: int, env_kwargs: Mapping[str, Any] | None = None
                              ) -> Iterator[tuple[Any, dict[str, float], float]]:
    """(key, metrics, :func:`target_score`) per ``(key, policy)`` candidate, each run on the
    validation seeds ``VALIDATION_SEED + i`` of ``scenario`` and scored against the passive
    wagon on the same seeds (the selection used by the passive sweep and the checkpoint
    choice, never the held-out seeds)."""
    preset, options = parse_scenario(scenario)
    env = gymnasium.make(ENV_ID, preset=preset, **(env_kwargs or {}))

    def run(policy: Any) -> dict[str, float]:
        return metrics(run_on_seeds(env, policy, options, VALIDATION_SEED, episodes))

    try:
        ref = run(PassivePolicy())
        for key, policy in candidates:
            m = run(policy)
            yield key, m, target_score(m, ref)
    finally:
        env.close()


def metrics(episodes: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Pooled metrics (``METRICS``) of some episodes."""
    cat = {k: np.concatenate([e[k] for e in episodes]) for k in RECORDS}
    if len(cat["acc"]) == 0:
        return {m: float("nan") for m, _ in METRICS}
    return {
        "rms_carbody_lat_acc": float(np.sqrt(np.mean(cat["acc"] ** 2))),
        "max_carbody_lat_acc": float(np.max(np.abs(cat["acc"]))),
        "max_wheelset_lat_amp": float(np.max(np.abs(cat["ws_y"]))),
        "rms_wheelset_lat_amp": float(np.sqrt(np.mean(cat["ws_y"] ** 2))),
        "p99_Y": float(np.percentile(np.abs(cat["Y"]), 99)),
        "p99_sumY": float(np.percentile(np.abs(cat["sumY"]), 99)),
        "max_Y_over_Q": float(np.max(cat["yq"])),
        "rms_actuator_force": float(np.sqrt(np.mean(cat["F"] ** 2))),
        "mean_actuator_power": float(np.mean(cat["P"].sum(axis=1))),
        "critical_speed": float("nan"),
    }
