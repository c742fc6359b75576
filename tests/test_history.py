"""Policies with memory: an observation history (rl-zoo3's frame_stack; training stacks
normalised observations with SB3's VecFrameStack, evaluation rebuilds the same history in
the policy's state) and RecurrentPPO (its LSTM state in the policy's state)."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium import spaces

import wagon_env  # noqa: F401  (registers the env ids)
from agents.history import stack_frames

SHORT = {"episode": {"duration": 0.5}}  # s: 50 control steps


def test_stack_frames_is_sb3s_stacking_with_resets_per_member() -> None:
    """The same histories as SB3's StackedObservations for random observations and episode
    ends of a 3-member batch (a member's new episode starts from zeros)."""
    from stable_baselines3.common.vec_env.stacked_observations import StackedObservations

    rng = np.random.default_rng(0)
    n, size, frames = 3, 5, 4
    space = spaces.Box(-np.inf, np.inf, (size,), np.float32)
    sb3 = StackedObservations(n, frames, space)
    obs = rng.normal(size=(n, size)).astype(np.float32)
    want = sb3.reset(obs)
    ours = stack_frames(None, obs, np.ones(n, dtype=bool), frames)
    np.testing.assert_array_equal(ours, want)
    assert np.all(ours[:, :-size] == 0)
    for _ in range(12):
        obs = rng.normal(size=(n, size)).astype(np.float32)
        dones = rng.random(n) < 0.3
        infos = [{"terminal_observation": obs[i]} if dones[i] else {} for i in range(n)]
        want, _ = sb3.update(obs, dones, infos)
        ours = stack_frames(ours, obs, dones, frames)   # a done env's obs is the reset one
        np.testing.assert_array_equal(ours, want)
    # a single observation: one row; another batch size starts afresh
    assert stack_frames(None, obs[0], None, frames).shape == (1, frames * size)
    assert np.all(stack_frames(ours, obs[:2], None, frames)[:, :-size] == 0)


def test_frame_stack_is_checked_and_recorded(tmp_path) -> None:
    from agents.train import load_config

    base = "configs/agents/ppo_general_fast_history.yml"
    assert load_config("ppo", base)["frame_stack"] == 4
    assert load_config("ppo", "configs/agents/ppo_general_fast.yml")["frame_stack"] is None
    bad = tmp_path / "bad.yml"
    bad.write_text(open(base).read().replace("frame_stack: 4", "frame_stack: 0"))
    with pytest.raises(ValueError, match="frame_stack"):
        load_config("ppo", bad)


def test_a_history_policy_acts_in_evaluation_as_in_training(tmp_path) -> None:
    """A model trained with frame_stack 3: its policy reads 3 frames, keeps them as its
    state, and its actions along an episode are those of the model on the training
    wrappers' stacked observations (VecFrameStack over VecNormalize)."""
    from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

    from agents import episodes
    from agents.policy_specs import make_policy, policy_files
    from agents.train import load_config, make_vec_env, train

    cfg = tmp_path / "ppo_history.yml"
    cfg.write_text(open("configs/agents/ppo_fast.yml").read().replace(
        "  n_envs:", "  frame_stack: 3\n  n_envs:", 1))
    assert load_config("ppo", cfg)["frame_stack"] == 3
    path = train("ppo", preset="test_100", out=tmp_path / "run", config=cfg, timesteps=256,
                 n_envs=2, env_kwargs=SHORT, eval_freq=128, eval_episodes=1,
                 checkpoint_freq=0, progress=False, hyperparams={"n_steps": 64,
                                                                "batch_size": 64})
    policy = make_policy(str(path))
    assert policy.frame_stack == 3
    assert policy.model.observation_space.shape == (90,)
    assert path.with_name("config.yml") in policy_files(str(path))
    # the training wrappers, stepped with the policy's own actions
    venv = make_vec_env("test_100", 1, 7, SHORT)
    norm = VecNormalize.load(str(path.with_name("vecnormalize.pkl")), venv)
    norm.training = False
    stacked = VecFrameStack(norm, 3)
    obs_stacked = stacked.reset()
    raw = norm.get_original_obs()
    state, start = None, np.ones(1, dtype=bool)
    for _ in range(20):
        act, state = policy.predict(raw[0], state=state, episode_start=start)
        want, _ = policy.model.predict(obs_stacked, deterministic=True)
        np.testing.assert_array_equal(act, want[0])
        np.testing.assert_array_equal(state, obs_stacked)
        obs_stacked, _, dones, _ = stacked.step(want)
        raw, start = norm.get_original_obs(), dones
    stacked.close()
    # the evaluators run it as they run any policy
    import gymnasium

    env = gymnasium.make("wagon_env/WagonDamping-v1", preset="test_100", **SHORT)
    out = episodes.run_episode(env, policy, seed=0)
    assert len(out["rewards"]) == 50
    with pytest.raises(ValueError, match="layout mismatch"):
        policy.predict(np.zeros(31, dtype=np.float32))


def test_a_recurrent_policy_keeps_its_lstm_state_through_an_episode(tmp_path) -> None:
    """RecurrentPPO trains on the batched env; its policy returns the LSTM state, which the
    evaluators pass back, and resets it at an episode's start."""
    import gymnasium

    from agents import episodes
    from agents.policy_specs import make_policy
    from agents.train import algo_class, load_config, train

    cfg = load_config("recurrentppo")
    assert cfg["policy"] == "MlpLstmPolicy" and cfg["env_kwargs"]["preset"] == "train_general"
    assert algo_class("recurrentppo").__name__ == "RecurrentPPO"
    path = train("recurrentppo", preset="test_100", out=tmp_path / "run", timesteps=256,
                 n_envs=2, env_kwargs=SHORT, eval_freq=0, checkpoint_freq=0, progress=False,
                 hyperparams={"n_steps": 64, "batch_size": 64})
    policy = make_policy(str(path))
    obs = np.full(30, 0.5, dtype=np.float32)   # test_100 observes the 30 sensors
    a0, state = policy.predict(obs, episode_start=np.ones(1, dtype=bool))
    assert state is not None and a0.shape == (6,)
    a1, _ = policy.predict(obs, state=state, episode_start=np.zeros(1, dtype=bool))
    again, _ = policy.predict(obs, state=state, episode_start=np.ones(1, dtype=bool))
    np.testing.assert_array_equal(again, a0)          # a new episode forgets the state
    assert not np.array_equal(a1, a0)                 # within one it is remembered
    env = gymnasium.make("wagon_env/WagonDamping-v1", preset="test_100", **SHORT)
    out = episodes.run_episode(env, policy, seed=0)
    assert len(out["rewards"]) == 50
    # the zip alone (no config.yml beside it) loads as what it is
    from agents.train import algo_of_zip, load_policy

    bare = tmp_path / "bare" / "model.zip"
    bare.parent.mkdir()
    bare.write_bytes(path.read_bytes())
    assert algo_of_zip(bare) == "recurrentppo"
    assert type(load_policy(bare).model).__name__ == "RecurrentPPO"
    assert algo_of_zip(tmp_path / "nothing.zip") == "ppo"
