"""Reward scaling per load case for training (issue 26 item 2).

SB3's ``VecNormalize`` divides every reward by one running standard deviation of the
discounted return. On a preset that mixes load cases the empty wagon's returns (wheel lift,
flange contact, hunting above its ~100 km/h critical speed) are several times the laden
wagon's, so one scale lets the empty episodes dominate the policy gradient and the laden
comfort term is learned last. :class:`GroupRewardNormalize` keeps one running variance of
the discounted return per load case (the episode's ``load_case``, read from the batched
env's episode parameters) and divides each wagon's reward by its own case's standard
deviation, clipped as ``VecNormalize`` clips (``clip_reward``). Each load case then
contributes returns of unit scale, whatever its raw penalties.

It changes what the learner sees during training only: the env, its reward terms and every
evaluation are unchanged. The statistics live with the training process (a ``--resume``
starts them afresh; they settle within a few rollouts).
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: the grouping keys of a ``normalize.reward_groups`` setting
GROUP_KEYS = ("load_case",)


def episode_groups(venv: Any, key: str) -> list[str]:
    """Each wagon's current episode ``key`` (e.g. its load case), read from the batched env
    under the SB3 wrappers (``wagon_env.envs.sb3.WagonDampingSB3VecEnv``)."""
    from stable_baselines3.common.vec_env import VecEnvWrapper

    while isinstance(venv, VecEnvWrapper):
        venv = venv.venv
    return [str(e.get(key)) for e in venv.venv.episodes]


def wrap(venv: Any, key: str, gamma: float, clip_reward: float = 10.0,
         epsilon: float = 1.0e-8) -> Any:
    """``venv`` with :class:`GroupRewardNormalize` (built here so SB3 is imported late); each
    group's statistics are SB3's ``RunningMeanStd``, as ``VecNormalize``'s."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class GroupRewardNormalize(VecEnvWrapper):
        """Rewards divided by the running std of the discounted return of their group."""

        def __init__(self) -> None:
            super().__init__(venv)
            self.key, self.gamma = key, float(gamma)
            self.clip_reward, self.epsilon = float(clip_reward), float(epsilon)
            self.returns = np.zeros(venv.num_envs)
            self.stats: dict[str, RunningMeanStd] = {}
            self.groups: list[str] = []

        def reset(self) -> np.ndarray:
            obs = self.venv.reset()
            self.returns[:] = 0.0
            self.groups = episode_groups(self.venv, self.key)
            return obs

        def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]]:
            obs, rewards, dones, infos = self.venv.step_wait()
            # this step's rewards belong to the episodes running before it: a finished
            # episode's member already holds its next episode's parameters
            groups = self.groups
            self.returns = self.returns * self.gamma + rewards
            scaled = np.empty_like(rewards, dtype=np.float64)
            names = np.asarray(groups)
            for name in set(groups):
                members = names == name
                stat = self.stats.setdefault(name, RunningMeanStd(shape=()))
                stat.update(self.returns[members])
                scaled[members] = rewards[members] / np.sqrt(stat.var + self.epsilon)
            self.returns[dones] = 0.0
            self.groups = episode_groups(self.venv, self.key)
            return obs, np.clip(scaled, -self.clip_reward, self.clip_reward).astype(
                rewards.dtype), dones, infos

        def scales(self) -> dict[str, float]:
            """Each group's current reward divisor."""
            return {k: float(np.sqrt(s.var + self.epsilon)) for k, s in self.stats.items()}

    return GroupRewardNormalize()
