"""TensorBoard logging of the reward terms and the physical metrics, once per rollout.

:class:`RolloutLogCallback` (an SB3 callback) reads every step's ``info`` of every wagon and
records at the end of each rollout (PPO: ``n_steps`` per env; SAC/TD3: each collection).
On the batched adapter (``wagon_env.envs.sb3``, lean infos) it reads the step's values of all
wagons as arrays (``step_info``), elsewhere the per-wagon info dicts:

- ``reward/<term>``: the mean of ``info["reward_<term>"]`` for every term of the registry
  (``wagon_env.envs.rewards.TERMS``) and ``reward/weighted_<term>`` (times its weight);
- ``physics/rms_carbody_lat_acc`` [m/s^2]: rms of the per-sample largest floor lateral
  acceleration (``info["cb_acc_y_max"]``), ``physics/max_y_over_q`` [-],
  ``physics/max_sum_y`` [N], ``physics/min_wheel_load_ratio`` [-];
- ``terminations/<reason>``: episodes ended by each derailment criterion in the rollout,
  and ``terminations/episodes`` (all ended episodes).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from wagon_env.envs.rewards import REASONS, TERMS


class RolloutLogCallback(BaseCallback):
    """Per-rollout reward terms, physics and terminations to SB3's logger (TensorBoard)."""

    def __init__(self, verbose: int = 0) -> None:
        super().__init__(verbose)
        self._clear()

    def _clear(self) -> None:
        self.sums = dict.fromkeys(TERMS, 0.0)
        self.acc_sq = 0.0
        self.samples = 0
        self.yq_max = -np.inf
        self.sum_y_max = 0.0
        self.q_min = np.inf
        self.ended: Counter[str] = Counter()

    def _on_step(self) -> bool:
        infos = self.locals.get("infos", ())
        dones = self.locals.get("dones", np.zeros(len(infos), dtype=bool))
        env = self.training_env.unwrapped
        if callable(getattr(env, "step_info", None)):
            self.add_arrays(env.step_info, infos, dones)
        else:
            self.add_infos(infos, dones)
        return True

    def add_infos(self, infos: Sequence[Mapping[str, Any]], dones: np.ndarray) -> None:
        """Accumulate one step from per-wagon info dicts (a wagon without the reward terms
        in its info is skipped)."""
        for info, done in zip(infos, dones):
            if "reward_" + TERMS[0] not in info:
                continue
            for t in TERMS:
                self.sums[t] += float(info["reward_" + t])
            acc = float(info.get("cb_acc_y_max", np.nan))
            if np.isfinite(acc):
                self.acc_sq += acc * acc
                self.yq_max = max(self.yq_max, float(info["y_over_q_max"]))
                self.sum_y_max = max(self.sum_y_max, float(info["sum_y_max"]))
                self.q_min = min(self.q_min, float(info["q_min_ratio"]))
            self.samples += 1
            if done:
                self.ended[info.get("termination_reason") or "none"] += 1

    def add_arrays(self, step_info: Callable[[str], np.ndarray],
                   infos: Sequence[Mapping[str, Any]], dones: np.ndarray) -> None:
        """Accumulate one step of every wagon from ``step_info(key)`` (the key's values of
        all wagons); the ended episodes' reasons from their info dicts."""
        for t in TERMS:
            self.sums[t] += float(np.sum(step_info("reward_" + t)))
        acc = np.asarray(step_info("cb_acc_y_max"), dtype=float)
        ok = np.isfinite(acc)
        if ok.any():
            a = acc[ok]
            self.acc_sq += float(a @ a)
            self.yq_max = max(self.yq_max, float(np.max(step_info("y_over_q_max")[ok])))
            self.sum_y_max = max(self.sum_y_max, float(np.max(step_info("sum_y_max")[ok])))
            self.q_min = min(self.q_min, float(np.min(step_info("q_min_ratio")[ok])))
        self.samples += acc.size
        for i in np.flatnonzero(dones):
            self.ended[infos[i].get("termination_reason") or "none"] += 1

    def _on_rollout_end(self) -> None:
        if self.samples == 0:
            return
        try:
            w = self.training_env.get_attr("reward_weights")[0]
        except (AttributeError, IndexError, TypeError):
            w = None
        for t in TERMS:
            mean = self.sums[t] / self.samples
            self.logger.record(f"reward/{t}", mean)
            if w is not None:
                self.logger.record(f"reward/weighted_{t}", w[t] * mean)
        self.logger.record("physics/rms_carbody_lat_acc", float(np.sqrt(self.acc_sq
                                                                          / self.samples)))
        self.logger.record("physics/max_y_over_q", self.yq_max)
        self.logger.record("physics/max_sum_y", self.sum_y_max)
        self.logger.record("physics/min_wheel_load_ratio", self.q_min)
        self.logger.record("terminations/episodes", sum(self.ended.values()))
        for reason in (r or "none" for r in REASONS):
            self.logger.record(f"terminations/{reason}", self.ended.get(reason, 0))
        self._clear()


def logged_keys() -> tuple[str, ...]:
    """Every scalar tag the callback writes (for the docs and the test)."""
    return (*(f"reward/{t}" for t in TERMS), "physics/rms_carbody_lat_acc",
            "physics/max_y_over_q", "physics/max_sum_y", "physics/min_wheel_load_ratio",
            "terminations/episodes", *(f"terminations/{r or 'none'}" for r in REASONS))
