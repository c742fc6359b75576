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


# --------------------------------------------------------------------------- zones (issue 18)
#: quantities of an EN 14363-style zone (``agents.zones``), pooled over the samples whose
#: leading wheelset runs in the zone: "qst" the quasi-static value (50 % quantile), "max" the
#: 99.85 % quantile (EN 14363's estimators, here over the pooled samples, not per section)
ZONE_METRICS: tuple[tuple[str, str], ...] = (
    ("qst_Y", "N"), ("max_Y", "N"),                # guiding force, leading outer wheel
    ("qst_sumY", "N"), ("max_sumY", "N"),          # sum Y of the leading wheelset, outward +
    ("qst_Y_over_Q", "-"), ("max_Y_over_Q", "-"),  # largest Y/Q of the four wheels
    ("rms_carbody_acc", "m/s^2"), ("max_carbody_acc", "m/s^2"),  # max |a_y| of the floor points
    ("mean_Tgamma", "N"),                          # T*gamma of the leading outer wheel [Nm/m]
    ("zone_samples", "-"),
)
_ZONE_SOURCES = {"Y": "guiding_force", "sumY": "sum_y_lead", "Y_over_Q": "y_over_q"}


def zone_metrics(episodes: Sequence[Mapping[str, Any]], zone: str) -> dict[str, float]:
    """``ZONE_METRICS`` of the samples of ``zone`` in episodes of
    ``agents.zones.run_zone_episode`` (NaN where the zone has no samples)."""
    pick = [np.asarray(e["zone"]) == zone for e in episodes]
    cat = {k: np.concatenate([np.asarray(e[k])[m] for e, m in zip(episodes, pick)])
           for k in ("guiding_force", "sum_y_lead", "y_over_q", "acc", "wear_lead_outer")}
    n = len(cat["acc"])
    if n == 0:
        return {**{m: float("nan") for m, _ in ZONE_METRICS}, "zone_samples": 0.0}
    out: dict[str, float] = {}
    for name, key in _ZONE_SOURCES.items():
        out[f"qst_{name}"] = float(np.percentile(cat[key], 50.0))
        out[f"max_{name}"] = float(np.percentile(cat[key], 99.85))
    out["rms_carbody_acc"] = float(np.sqrt(np.mean(cat["acc"] ** 2)))
    out["max_carbody_acc"] = float(np.percentile(cat["acc"], 99.85))
    out["mean_Tgamma"] = float(np.mean(cat["wear_lead_outer"]))
    out["zone_samples"] = float(n)
    return {m: out[m] for m, _ in ZONE_METRICS}
