"""The SB3 VecEnv adapter of the native batched env (wagon_env.envs.sb3) against SB3's VecEnv
contract and the single env, and the learner's thread setting (agents.train)."""

from __future__ import annotations

import numpy as np
import pytest

from wagon_env.envs.damping import WagonDampingEnv

pytest.importorskip("stable_baselines3")

KW = {"episode": {"duration": 0.15}}  # 15 steps: every member ends and autoresets


def test_member_i_is_the_single_env_bit_for_bit_through_autoreset() -> None:
    from wagon_env.envs.sb3 import WagonDampingSB3VecEnv

    n, seed, steps = 3, 11, 20
    venv = WagonDampingSB3VecEnv(n, preset="test_100", **KW)
    venv.seed(seed)
    obs = venv.reset()
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, (steps, n, 6)).astype(np.float32)
    got = [(obs.copy(), None, None, None)]
    for a in actions:
        venv.step_async(a)
        got.append(venv.step_wait())
    venv.close()
    ended = 0
    for i in range(n):
        env = WagonDampingEnv("test_100", **KW)
        o, _ = env.reset(seed=seed + i)
        np.testing.assert_array_equal(got[0][0][i], o)
        for k, a in enumerate(actions):
            o, r, term, trunc, _ = env.step(a[i])
            v_obs, v_rew, v_done, v_info = got[k + 1]
            assert v_rew[i] == np.float32(r)
            assert bool(v_done[i]) == (term or trunc)
            if term or trunc:  # SB3: the last observation in the info, the reset one returned
                np.testing.assert_array_equal(v_info[i]["terminal_observation"], o)
                assert v_info[i]["TimeLimit.truncated"] == (trunc and not term)
                ended += 1
                o, _ = env.reset()  # the member's own rng continues, as in the vector env
            np.testing.assert_array_equal(v_obs[i], o)
        env.close()
    assert ended >= n  # every member went through an autoreset


def test_vecenv_contract() -> None:
    from stable_baselines3.common.vec_env import VecEnv

    from wagon_env.envs.sb3 import WagonDampingSB3VecEnv

    venv = WagonDampingSB3VecEnv(2, preset="test_100", **KW)
    assert isinstance(venv, VecEnv) and venv.num_envs == 2
    with pytest.raises(RuntimeError, match="step_async"):
        venv.step_wait()
    venv.seed(3)
    first = venv.reset()
    venv.seed(3)
    np.testing.assert_array_equal(venv.reset(), first)  # seeding reproduces the reset
    obs, rew, dones, infos = venv.step(np.zeros((2, 6), dtype=np.float32))
    assert obs.shape == (2, 30) and rew.shape == (2,) and dones.dtype == np.bool_
    assert len(infos) == 2 and all(isinstance(d, dict) for d in infos)
    assert venv.get_attr("control_period") == [0.01, 0.01]
    assert venv.env_is_wrapped(object) == [False, False]
    venv.close()


def test_learner_thread_setting(tmp_path) -> None:
    import torch

    from agents.train import train
    from wagon_env.config import ConfigError

    with pytest.raises((ConfigError, ValueError), match="torch-threads"):
        train("ppo", preset="test_100", out=tmp_path, timesteps=32, n_envs=2,
              torch_threads=-1, progress=False)
    train("ppo", preset="test_100", out=tmp_path, timesteps=32, n_envs=2, env_kwargs=KW,
          eval_freq=0, checkpoint_freq=0, progress=False, torch_threads=1,
          hyperparams={"n_steps": 16, "batch_size": 16, "n_epochs": 1})
    assert torch.get_num_threads() == 1


def _rollout(full_infos: bool, steps: int = 20) -> list:
    from wagon_env.envs.sb3 import WagonDampingSB3VecEnv

    venv = WagonDampingSB3VecEnv(3, preset="test_100", full_infos=full_infos, **KW)
    venv.seed(7)
    venv.reset()
    rng = np.random.default_rng(1)
    got = []
    for _ in range(steps):
        obs, rew, dones, infos = venv.step(rng.uniform(-1.0, 1.0, (3, 6)).astype(np.float32))
        arrays = {k: venv.step_info(k).copy() for k in ("reward_hunting", "cb_acc_y_max",
                                                         "termination_reason", "time")}
        got.append((obs, rew, dones, infos, [dict(r) for r in venv.reset_infos], arrays))
    venv.close()
    return got


def test_lean_infos_hold_what_sb3_reads_and_step_info_every_value() -> None:
    lean, full = _rollout(False), _rollout(True)
    ended = 0
    for (o, r, d, li, lr, la), (fo, fr, fd, fi, fr_, fa) in zip(lean, full):
        np.testing.assert_array_equal(o, fo)
        np.testing.assert_array_equal(r, fr)
        np.testing.assert_array_equal(d, fd)
        assert lr == fr_  # the reset infos of the autoreset members
        for i in range(3):
            if d[i]:  # an ended episode: the full last info, terminal observation included
                ended += 1
                assert li[i].keys() == fi[i].keys() and "termination_reason" in li[i]
                np.testing.assert_array_equal(li[i].pop("terminal_observation"),
                                              fi[i].pop("terminal_observation"))
                assert li[i] == fi[i]
            else:
                assert li[i] == {"TimeLimit.truncated": False}
                assert "reward_hunting" in fi[i]
            for k, v in la.items():  # the step's value, the ending step's for an ended one
                assert v[i] == fi[i][k] and fa[k][i] == v[i], (k, i)
    assert ended >= 3


def test_step_info_errors() -> None:
    from wagon_env.envs.sb3 import WagonDampingSB3VecEnv

    with pytest.raises(TypeError, match="full_infos"):
        WagonDampingSB3VecEnv(2, preset="test_100", full_infos="yes", **KW)
    venv = WagonDampingSB3VecEnv(2, preset="test_100", **KW)
    venv.reset()
    with pytest.raises(RuntimeError, match="step"):
        venv.step_info("time")
    venv.step(np.zeros((2, 6), dtype=np.float32))
    with pytest.raises(KeyError, match="no_such_key"):
        venv.step_info("no_such_key")
    venv.close()


def test_rollout_log_from_arrays_equals_from_info_dicts() -> None:
    from agents.rollout_log import RolloutLogCallback
    from wagon_env.envs.sb3 import WagonDampingSB3VecEnv

    venv = WagonDampingSB3VecEnv(3, preset="test_100", full_infos=True, **KW)
    venv.seed(2)
    venv.reset()
    dicts, arrays = RolloutLogCallback(), RolloutLogCallback()
    rng = np.random.default_rng(4)
    for _ in range(40):
        _, _, dones, infos = venv.step(rng.uniform(-1.0, 1.0, (3, 6)).astype(np.float32))
        dicts.add_infos(infos, dones)
        arrays.add_arrays(venv.step_info, infos, dones)
    venv.close()
    assert arrays.samples == dicts.samples == 120
    assert arrays.ended == dicts.ended and sum(arrays.ended.values()) >= 6
    for name in ("yq_max", "sum_y_max", "q_min"):  # extremes: exact
        assert getattr(arrays, name) == getattr(dicts, name)
    np.testing.assert_allclose(arrays.acc_sq, dicts.acc_sq, rtol=1e-12)  # summation order
    for t, value in dicts.sums.items():
        np.testing.assert_allclose(arrays.sums[t], value, rtol=1e-12, atol=1e-300)


def test_ppo_learns_bit_for_bit_the_same_with_lean_and_full_infos() -> None:
    """Lean infos change no observation, reward, done or bootstrap: the same parameters."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from agents.rollout_log import RolloutLogCallback
    from wagon_env.envs.sb3 import WagonDampingSB3VecEnv

    params = []
    for full in (False, True):
        # 0.1 s episodes: truncations, bootstrapped from terminal_observation
        venv = WagonDampingSB3VecEnv(4, preset="test_100", full_infos=full,
                                     episode={"duration": 0.1})
        venv.seed(0)
        env = VecNormalize(VecMonitor(venv, info_keywords=("termination_reason",)))
        model = PPO("MlpPolicy", env, n_steps=16, batch_size=32, n_epochs=2, seed=0,
                    device="cpu", policy_kwargs={"net_arch": [16]})
        model.learn(256, callback=RolloutLogCallback())
        params.append({k: v.clone() for k, v in model.policy.state_dict().items()})
        assert len(model.ep_info_buffer) > 0  # VecMonitor saw the ended episodes
        env.close()
    assert params[0].keys() == params[1].keys()
    for k in params[0]:
        assert torch.equal(params[0][k], params[1][k]), k
