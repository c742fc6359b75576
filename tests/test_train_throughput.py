"""agents/train_throughput.py without training: variant parsing, checkpoint discovery and the
learning figure at equal env steps."""

from __future__ import annotations

import pytest

from agents.train_throughput import (
    _algos,
    checkpoint_steps,
    parse_variant,
    plot,
    plot_learning,
    variant_algo,
)


def test_variants_name_threads_config_and_overrides() -> None:
    assert parse_variant("ppo=1") == ("ppo", 1, None, {})
    assert parse_variant("fast=1:configs/agents/ppo_fast.yml") == (
        "fast", 1, "configs/agents/ppo_fast.yml", {})
    assert parse_variant('x=default:{"n_epochs": 3}') == ("x", 0, None, {"n_epochs": 3})
    assert parse_variant('y=2:c.yml:{"batch_size": 64}') == ("y", 2, "c.yml", {"batch_size": 64})
    with pytest.raises(ValueError, match="label=threads"):
        parse_variant("nolabel")
    with pytest.raises(ValueError, match="variant 'z=one'"):
        parse_variant("z=one")


def test_checkpoints_by_steps_and_the_learning_figure(tmp_path) -> None:
    ck = tmp_path / "run" / "checkpoints"
    ck.mkdir(parents=True)
    for n in (32768, 16384):
        (ck / f"rl_model_{n}_steps.zip").write_bytes(b"")
    (ck / "rl_model_vecnormalize_16384_steps.pkl").write_bytes(b"")
    assert [n for n, _ in checkpoint_steps(tmp_path / "run")] == [16384, 32768]
    record = {"algo": "ppo", "preset": "laden_120", "seeds": [0, 1], "eval_episodes": 2,
              "timesteps": 32768, "cores": 2, "cpu": "test",
              "runs": [{"label": lab, "seed": s, "steps_per_s": rate,
                        "curve": [[16384, -1200.0 + 10 * s], [32768, -1000.0 - 10 * s]]}
                       for lab, rate in (("ppo", 500.0), ("fast", 1500.0)) for s in (0, 1)]}
    assert plot_learning(record, tmp_path / "learning.png").stat().st_size > 5000
    assert plot([record], tmp_path / "throughput.png").stat().st_size > 5000


def test_fast_config_keeps_the_rollout_size_of_ppo_yml() -> None:
    from agents.train import load_config

    base, fast = load_config("ppo"), load_config("ppo", "configs/agents/ppo_fast.yml")
    rollout = {c["n_envs"] * c["hyperparams"]["n_steps"] for c in (base, fast)}
    assert rollout == {8192} and fast["n_envs"] == 64
    assert rollout.pop() % fast["hyperparams"]["batch_size"] == 0  # whole minibatches
    assert fast["normalize"] == base["normalize"]


def test_a_variant_may_name_its_own_algorithm() -> None:
    assert variant_algo("sac_fast@sac", "ppo") == ("sac_fast", "sac")
    assert variant_algo("ppo_fast", "ppo") == ("ppo_fast", "ppo")
    label, *_ = parse_variant("td3@td3=1:configs/agents/td3.yml")
    assert variant_algo(label, "ppo") == ("td3", "td3")
    for bad in ("x@dqn", "@sac"):
        with pytest.raises(ValueError, match="name\\[@algo\\]"):
            variant_algo(bad, "ppo")
    record = {"algo": "ppo", "runs": [{"algo": "sac"}, {"algo": "td3"}, {"algo": "sac"}]}
    assert _algos(record) == "SAC / TD3"
    assert _algos({"algo": "ppo", "runs": [{}]}) == "PPO"  # records before per-run algos


def test_a_baseline_runs_in_its_own_checkout(tmp_path) -> None:
    """The baseline's runs get its folder as working folder and import path; a folder that
    is no checkout is refused before any training starts."""
    from agents.train_throughput import _source_env, _train_command, measure

    assert _source_env(None) == (None, None)
    cwd, env = _source_env(tmp_path)
    assert cwd == tmp_path and env["PYTHONPATH"] == str(tmp_path)
    cmd = _train_command("ppo", "laden_120", 8192, 3, 0, 1, "c.yml", {"n_epochs": 2},
                         tmp_path / "run")
    assert cmd[cmd.index("--timesteps") + 1] == "8192" and cmd[cmd.index("--seed") + 1] == "3"
    assert cmd[-4:] == ["--config", "c.yml", "--hyperparams", '{"n_epochs": 2}']
    with pytest.raises(ValueError, match="not a source checkout"):
        measure(["ppo=1"], "laden_120", 8192, 1, 0, tmp_path / "out", 0,
                baseline=tmp_path)
    assert not (tmp_path / "out").exists()
