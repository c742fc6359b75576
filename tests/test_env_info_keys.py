"""The env's ``info`` leaves the key ``episode`` to Gymnasium's RecordEpisodeStatistics."""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium.wrappers import RecordEpisodeStatistics
from gymnasium.wrappers.vector import RecordEpisodeStatistics as VectorRecordEpisodeStatistics

from wagon_env.envs import ENV_ID

SHORT = {"episode": {"duration": 0.03}}  # 3 control steps


def test_single_env_episode_statistics_not_clobbered() -> None:
    env = RecordEpisodeStatistics(gymnasium.make(ENV_ID, preset="laden_120", **SHORT))
    _, info = env.reset(seed=0)
    assert "episode" not in info and info["episode_params"]["load_case"] == "kbps_laden"
    total, steps, done = 0.0, 0, False
    while not done:
        _, reward, terminated, truncated, info = env.step(np.zeros(6, dtype=np.float32))
        total += reward
        steps += 1
        done = terminated or truncated
    assert "episode_params" not in info  # per-episode parameters come with reset only
    assert info["episode"]["l"] == steps == 3
    assert np.isclose(info["episode"]["r"], total)
    env.close()


def test_vector_env_episode_statistics_not_clobbered() -> None:
    venv = VectorRecordEpisodeStatistics(
        gymnasium.make_vec(ENV_ID, num_envs=2, preset="laden_120", **SHORT))
    _, infos = venv.reset(seed=0)
    assert "episode" not in infos and list(infos["_episode_params"]) == [True, True]
    total = np.zeros(2)
    for _ in range(3):
        _, rewards, terminated, truncated, infos = venv.step(np.zeros((2, 6), np.float32))
        total += rewards
    assert (terminated | truncated).all()
    assert list(infos["episode"]["l"]) == [3, 3]
    np.testing.assert_allclose(infos["episode"]["r"], total, rtol=1e-6)
    venv.close()
