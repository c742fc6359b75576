"""Agent hyperparameter files in rl-zoo3 format, their one reader, the rollout logger."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from agents.train import ALGOS, load_config, zoo_mapping
from wagon_env.config import CONFIG_ROOT
from wagon_env.envs import ENV_ID
from wagon_env.envs.rewards import TERMS


@pytest.mark.parametrize("name", ["ppo", "ppo_reference", "sac", "td3", "sac_fast",
                                  "td3_fast"])
def test_agent_configs_are_rl_zoo3_blocks_under_the_env_id(name: str) -> None:
    import yaml

    path = CONFIG_ROOT / "agents" / f"{name}.yml"
    doc = yaml.safe_load(path.read_text())
    assert list(doc) == [ENV_ID]  # rl_zoo3 looks the block up by the env id
    block = doc[ENV_ID]
    assert "total_timesteps" not in block and "hyperparams" not in block  # flat, zoo names
    algo = name.split("_")[0]
    cfg = load_config(algo, path)
    assert cfg["n_timesteps"] == int(block["n_timesteps"]) > 0
    assert cfg["env_kwargs"]["preset"] in ("train_random", "train_laden")
    assert set(cfg["hyperparams"]).isdisjoint({"n_envs", "n_timesteps", "normalize",
                                               "env_kwargs", "noise_type", "callback"})
    assert cfg["normalize"]["gamma"] == block["gamma"]  # as rl-zoo3 sets it
    if algo == "td3":
        assert cfg["action_noise"] == {"type": "normal", "sigma": 0.1}
    else:
        assert cfg["action_noise"] is None
    assert isinstance(cfg["policy_kwargs"]["net_arch"], list)


def test_agent_config_reader_rejects_what_rl_zoo3_would_not_read(tmp_path) -> None:
    assert zoo_mapping("policy_kwargs", "dict(net_arch=[64, 64], log_std_init=-1.0)") == {
        "net_arch": [64, 64], "log_std_init": -1.0}
    assert zoo_mapping("normalize", "{'norm_obs': True}") == {"norm_obs": True}
    with pytest.raises(ValueError, match="policy_kwargs"):
        zoo_mapping("policy_kwargs", "dict(activation_fn=nn.ReLU)")  # not a literal
    old = tmp_path / "old.yml"
    old.write_text("policy: MlpPolicy\ntotal_timesteps: 10\nhyperparams: {}\n")
    with pytest.raises(ValueError, match="rl-zoo3 format"):
        load_config("ppo", old)
    noise = tmp_path / "noise.yml"
    noise.write_text(f"{ENV_ID}:\n  policy: MlpPolicy\n  n_timesteps: 10\n"
                     "  noise_type: pink\n  noise_std: 0.1\n")
    with pytest.raises(ValueError, match="noise_type"):
        load_config("td3", noise)
    with pytest.raises(ValueError, match="unknown algo"):
        load_config("a2c")
    typo = tmp_path / "typo.yml"
    typo.write_text(f"{ENV_ID}:\n  policy: MlpPolicy\n  n_timesteps: 10\n"
                    "  learnin_rate: 0.001\n")
    with pytest.raises(ValueError, match=r"'learnin_rate' is not a PPO hyperparameter.*"
                                         r"did you mean 'learning_rate'\?"):
        load_config("ppo", typo)
    assert ALGOS == ("ppo", "sac", "td3", "tqc", "recurrentppo")


def test_rollout_log_records_every_reward_term_and_the_physics(tmp_path) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import configure

    from agents.rollout_log import RolloutLogCallback, logged_keys
    from agents.train import make_vec_env

    venv = make_vec_env("test_100", 2, 0, {"episode": {"duration": 0.3}})
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=1, seed=0,
                policy_kwargs={"net_arch": [8]})
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.learn(256, callback=RolloutLogCallback())
    model.logger.close()  # the CSV writer's file, not left to the garbage collector
    with open(tmp_path / "progress.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2  # one line per rollout
    assert set(logged_keys()) <= set(rows[0])
    assert {f"reward/{t}" for t in TERMS} <= set(rows[0])
    for r in rows:
        assert float(r["physics/rms_carbody_lat_acc"]) > 0.0
        assert 0.0 < float(r["physics/min_wheel_load_ratio"]) <= 1.5
        # 64 steps x 2 wagons of 30 steps each: 4 ended episodes, none derailed
        assert int(float(r["terminations/episodes"])) == 4
        assert int(float(r["terminations/none"])) == 4
    assert np.isfinite(float(rows[0]["reward/weighted_" + TERMS[0]]))


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_fast_off_policy_configs_batch_the_env_and_lower_the_replay_ratio(algo: str) -> None:
    """``<algo>_fast.yml``: 64 wagons per vector step, an update every vector step with a
    replay ratio (gradient steps per transition) well below ``<algo>.yml``'s 1, the raw
    reward in the buffer, every hyperparameter line commented."""
    path = CONFIG_ROOT / "agents" / f"{algo}_fast.yml"
    base, fast = load_config(algo), load_config(algo, path)
    ratio = {name: c["hyperparams"]["gradient_steps"] / c["n_envs"]
             for name, c in (("base", base), ("fast", fast))}
    assert ratio["base"] == 1.0 and ratio["fast"] == 0.125
    assert fast["n_envs"] == 64 and fast["hyperparams"]["train_freq"] == 1
    assert fast["normalize"]["norm_reward"] is False and fast["normalize"]["norm_obs"]
    assert fast["hyperparams"]["buffer_size"] >= 1_000_000  # a 1 M budget kept whole
    assert 0 < fast["hyperparams"]["learning_starts"] < 65536 // 8  # updates most of a cell
    assert fast["hyperparams"]["learning_starts"] % fast["n_envs"] == 0
    for ln in path.read_text().splitlines():  # the flat hyperparameters, 2-space indented
        if ln.startswith("  ") and not ln.startswith("   ") and ":" in ln:
            assert "#" in ln, f"{path.name}: uncommented line {ln!r}"


@pytest.mark.parametrize("algo", ["sac", "td3"])
def test_fast_off_policy_config_trains_on_64_batched_wagons(tmp_path, algo: str) -> None:
    """``agents.train.train`` with ``<algo>_fast.yml``: all 64 wagons into one replay buffer
    (SB3 keeps buffer_size // n_envs rows of n_envs), gradient_steps per vector step once
    learning_starts is passed, VecNormalize without reward scaling."""
    import json
    import pickle
    import zipfile

    from agents.train import load_policy, train

    path = train(algo, preset="test_100", out=tmp_path, timesteps=256,
                 config=CONFIG_ROOT / "agents" / f"{algo}_fast.yml",
                 env_kwargs={"episode": {"duration": 0.5}}, eval_freq=0, checkpoint_freq=0,
                 progress=False, hyperparams={"learning_starts": 64, "batch_size": 32})
    with zipfile.ZipFile(path) as z:
        data = json.loads(z.read("data"))
    assert data["n_envs"] == 64 and data["num_timesteps"] == 256
    # 4 vector steps of 64; updates after those ending at 128 and 192 steps (past
    # learning_starts = 64), none after the last, where the budget stops the run: 2 x 8
    assert data["_n_updates"] == 2 * 8
    with open(tmp_path / "vecnormalize.pkl", "rb") as f:
        vecnorm = pickle.load(f)
    assert vecnorm.norm_obs and not vecnorm.norm_reward
    act, _ = load_policy(path).predict(np.zeros((64, 30), dtype=np.float32))
    assert act.shape == (64, 6) and np.all(np.abs(act) <= 1.0)
