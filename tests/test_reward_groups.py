"""Reward scaling per load case (agents.reward_groups, issue 26 item 2)."""

from __future__ import annotations

import numpy as np
import pytest

from agents.reward_groups import episode_groups, wrap
from agents.train import load_config, make_vec_env
from wagon_env.config import CONFIG_ROOT


def test_running_variance_matches_numpy_over_batches() -> None:
    """The per-group statistics (SB3's RunningMeanStd, scalar) over uneven batches."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd

    rng = np.random.default_rng(3)
    values = rng.normal(2.0, 5.0, 1000)
    stat = RunningMeanStd(shape=())
    for chunk in np.array_split(values, 7):
        stat.update(chunk)
    assert stat.mean == pytest.approx(values.mean(), rel=1e-3)
    assert stat.var == pytest.approx(values.var(), rel=1e-3)


def _venv(groups: list[str], rewards: np.ndarray):
    """A minimal VecEnv stand-in: fixed rewards and a load case per member."""
    from gymnasium import spaces
    from stable_baselines3.common.vec_env import VecEnv

    class Inner:
        episodes = [{"load_case": g} for g in groups]

    class Fake(VecEnv):
        def __init__(self) -> None:
            super().__init__(len(groups), spaces.Box(-1, 1, (1,)), spaces.Box(-1, 1, (1,)))
            self.venv = Inner()

        def reset(self):
            return np.zeros((self.num_envs, 1), np.float32)

        def step_async(self, actions):
            pass

        def step_wait(self):
            return (np.zeros((self.num_envs, 1), np.float32), rewards.astype(np.float32),
                    np.zeros(self.num_envs, bool), [{} for _ in groups])

        def close(self):
            pass

        def get_attr(self, *a, **k):
            return [None] * len(groups)

        def set_attr(self, *a, **k):
            pass

        def env_method(self, *a, **k):
            return []

        def env_is_wrapped(self, *a, **k):
            return [False] * self.num_envs

    return Fake()


def test_each_load_case_gets_its_own_return_scale() -> None:
    """Members of a case whose penalties are 100x larger see rewards of the same scale as
    the others: the divisor follows each case's returns, not the mixture's."""
    groups = ["kbps_empty", "kbps_empty", "kbps_laden", "kbps_laden"]
    raw = np.array([-100.0, -120.0, -1.0, -1.2])
    venv = wrap(_venv(groups, raw), "load_case", gamma=0.9)
    venv.reset()
    for _ in range(200):
        venv.step_async(np.zeros((4, 1)))
        _, scaled, _, _ = venv.step_wait()
    scales = venv.scales()
    assert scales["kbps_empty"] == pytest.approx(100 * scales["kbps_laden"], rel=0.05)
    assert abs(scaled[0]) == pytest.approx(abs(scaled[2]), rel=0.05)
    assert np.all(np.abs(scaled) <= 10.0)


def test_the_batched_env_reports_its_load_cases_and_the_config_is_checked(tmp_path) -> None:
    venv = make_vec_env("train_random", 4, 0, {"episode": {"duration": 0.5}})
    venv.reset()
    groups = episode_groups(venv, "load_case")
    assert len(groups) == 4 and set(groups) <= {"kbps_empty", "kbps_test", "kbps_laden"}
    cfg = load_config("ppo", CONFIG_ROOT / "agents" / "ppo_general_fast_load.yml")
    assert cfg["normalize"]["reward_groups"] == "load_case"
    bad = tmp_path / "bad.yml"
    bad.write_text((CONFIG_ROOT / "agents" / "ppo_general_fast_load.yml").read_text()
                   .replace("reward_groups: load_case", "reward_groups: speed"))
    with pytest.raises(ValueError, match="normalize.reward_groups = 'speed'; allowed: load_case"):
        load_config("ppo", bad)


def test_training_with_reward_groups_runs_and_resumes(tmp_path) -> None:
    """One PPO rollout per run on the mixed-load preset, then a resume: the wrapper sits
    under VecNormalize (which then normalises observations only)."""
    from agents.train import train

    cfg = CONFIG_ROOT / "agents" / "ppo_general_fast_load.yml"
    kw = {"preset": "train_random", "n_envs": 4, "env_kwargs": {"episode": {"duration": 0.3}},
          "hyperparams": {"n_steps": 32, "batch_size": 64, "n_epochs": 1},
          "eval_freq": 0, "progress": False}
    path = train("ppo", config=cfg, out=tmp_path / "a", timesteps=128, checkpoint_freq=128, **kw)
    import pickle

    with open(path.with_name("vecnormalize.pkl"), "rb") as f:
        assert pickle.load(f).norm_reward is False
    again = train("ppo", config=cfg, out=tmp_path / "b", timesteps=128, checkpoint_freq=0,
                  resume=tmp_path / "a" / "checkpoints" / "rl_model_128_steps.zip", **kw)
    assert again.exists()
