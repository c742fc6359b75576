"""Agent hyperparameters, JSON options and run lengths checked before SB3 or torch run
(issue 24 item 4)."""

from __future__ import annotations

import sys

import pytest

from agents.hyperparams import check_hyperparameter_values, parse_json_option
from agents.train import load_config
from wagon_env.cli import main
from wagon_env.config import ConfigError
from wagon_env.envs import ENV_ID


@pytest.fixture
def no_training(monkeypatch):
    """Any attempt to build the training env fails the test: the checks must come first."""
    import agents.train

    monkeypatch.setattr(agents.train, "make_vec_env",
                        lambda *a, **k: pytest.fail("an env was built before the checks"))


def _config(tmp_path, lines: str):
    f = tmp_path / "agent.yml"
    f.write_text(f"{ENV_ID}:\n  policy: MlpPolicy\n  n_timesteps: 1000\n" + lines)
    return f


@pytest.mark.parametrize(("line", "message"), [
    ("  gamma: 1.02\n", r"gamma = 1.02 is outside the allowed range \[0, 1\]"),
    ("  learning_rate: 0\n", r"learning_rate = 0 is outside the allowed range \(0, 1\]"),
    ("  n_epochs: '8'\n", r"n_epochs = '8' must be an integer in \[1, 1000\]"),
    ("  batch_size: 64.5\n", r"batch_size = 64.5 must be an integer"),
    ("  clip_range: -0.1\n", r"clip_range = -0.1 is outside"),
    ("  use_sde: 'no'\n", r"use_sde = 'no' must be true or false"),
    ("  n_envs: 0\n", r"n_envs = 0 is outside the allowed range \[1, 4096\]"),
    ("  policy_kwargs:\n    net_arc: [64, 64]\n", r"policy_kwargs.net_arc is not a known "
                                                   r"key \(did you mean 'net_arch'\?\)"),
    ("  normalize:\n    norm_rewards: true\n", r"normalize.norm_rewards .*'norm_reward'"),
])
def test_agent_config_values_are_range_checked_with_the_file(tmp_path, line, message):
    f = _config(tmp_path, line)
    with pytest.raises(ValueError, match=message) as info:
        load_config("ppo", f)
    assert str(f) in str(info.value)


def test_schedules_and_auto_pass_as_sb3_takes_them():
    check_hyperparameter_values("x", {"learning_rate": "lin_3e-4", "ent_coef": "auto_0.1",
                                      "train_freq": [1, "episode"], "target_kl": None,
                                      "gradient_steps": -1})
    with pytest.raises(ConfigError, match="gradient_steps = 0"):
        check_hyperparameter_values("x", {"gradient_steps": 0})
    with pytest.raises(ConfigError, match=r"train_freq = 0"):
        check_hyperparameter_values("x", {"train_freq": [0, "step"]})


@pytest.mark.parametrize(("text", "message"), [
    ('{"n_steps": 64,}', r"--hyperparams .* is not valid JSON: .* at character"),
    ("n_steps=64", r"is not valid JSON"),
    ('"gamma"', r"give a JSON object"),
])
def test_malformed_json_names_the_option(text, message):
    with pytest.raises(ConfigError, match=message):
        parse_json_option("--hyperparams", text)


@pytest.mark.parametrize(("argv", "message"), [
    (["--timesteps", "0"], "--timesteps = 0: must be >= 1"),
    (["--timesteps", "-5"], "--timesteps = -5"),
    (["--timesteps", "70000000"], "exceeds 50,000,000 environment steps"),
    (["--hyperparams", '{"vf_coef": -1}'], "--hyperparams: vf_coef = -1 is outside"),
    (["--hyperparams", '{"n_step": 64}'], "did you mean 'n_steps'"),
    (["--env-kwargs", "{'preset': 1}"], "--env-kwargs .* is not valid JSON"),
    (["--n-envs", "0"], "--n-envs = 0 is outside"),
])
def test_train_rejects_bad_options_before_any_env(argv, message, capsys, no_training):
    assert main(["train", *argv]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert "error:" in err
    import re

    assert re.search(message, err), err


@pytest.mark.parametrize(("argv", "message"), [
    (["simulate", "--duration", "86400"], "--duration = 86400 exceeds 3,600 s"),
    (["scan", "--grid", "contact.mu=0.2", "--tmax", "7200"], "--tmax = 7200 exceeds"),
    (["evaluate", "--episodes", "100000"], "--episodes = 100,000 exceeds 10,000"),
])
def test_values_that_would_run_for_days_need_allow_long(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and "--allow-long" in err


def test_tune_grid_values_are_range_checked_before_ray(tmp_path, capsys):
    assert main(["tune", "--grid", "gamma=0.9,1.3", "--out", str(tmp_path)]) == 2
    assert "gamma = 1.3 is outside the allowed range" in capsys.readouterr().err


# --------------------------------------------------------------------- trained models
def test_a_policy_on_an_env_of_another_layout_names_both(bare_model):
    import numpy as np

    from agents.policy_specs import make_policy
    from wagon_env.envs.layouts import OBSERVATION_LAYOUTS

    policy = make_policy(str(bare_model), normalize=False)
    n_model = policy.model.observation_space.shape[0]
    other = next(v.size for v in OBSERVATION_LAYOUTS.values() if v.size != n_model)
    for obs in (np.zeros(other), np.zeros((4, other))):   # single and batched
        with pytest.raises(ValueError, match=rf"policy layout mismatch: the model reads "
                                             rf"observations of shape \({n_model},\).*the env "
                                             rf"gives .*{other} values"):
            policy.predict(obs)
    action, _ = policy.predict(np.zeros(n_model))
    assert np.all(np.isfinite(action))


def test_a_vecnormalize_that_is_not_a_pickle_names_the_file(bare_model):
    from agents.policy_specs import make_policy, model_env_overrides

    (bare_model.parent / "vecnormalize.pkl").write_bytes(b"\x00not a pickle" * 20)
    with pytest.raises(ValueError, match="vecnormalize.pkl"):
        model_env_overrides(bare_model)
    with pytest.raises(ValueError, match=r"cannot load .*vecnormalize.pkl"):
        make_policy(str(bare_model))


@pytest.mark.parametrize("ray_installed", [True, False], ids=["ray", "no_ray"])
def test_rllib_training_values_are_range_checked_before_ray(capsys, monkeypatch, ray_installed):
    """The values are checked before anything needs ray: where the RLlib extra is missing
    (the README's install), a bad value is still named, not hidden by the missing extra."""
    if ray_installed:
        pytest.importorskip("ray", reason="the RLlib extra is not installed (README install)")
    else:
        for name in ("ray", "ray.rllib"):
            monkeypatch.setitem(sys.modules, name, None)  # import ray -> ImportError
    assert main(["train", "--framework", "rllib", "--hyperparams", '{"lambda_": 1.5}']) == 2
    assert "training: lambda_ = 1.5 is outside the allowed range [0, 1]" in (
        capsys.readouterr().err)
    assert main(["train", "--framework", "rllib", "--hyperparams", "{lr: 1}"]) == 2
    assert "--hyperparams '{lr: 1}' is not valid JSON" in capsys.readouterr().err
