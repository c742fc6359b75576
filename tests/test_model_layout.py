"""A trained model carries the env layout it reads (``layout.json``), checked where it runs."""

from __future__ import annotations

import json
import warnings

import gymnasium
import numpy as np
import pytest

from agents.model_layout import (
    LAYOUT_FILE,
    check_policy_env,
    env_layout,
    mismatch,
    preset_layout,
    read_layout,
    run_layout,
)
from agents.policy_specs import package_policies
from wagon_env.envs import ENV_ID
from wagon_env.resources import package_dir

SHORT = {"episode": {"duration": 0.05}}
#: every shipped policy
REFERENCES = tuple(sorted(package_policies()))


@pytest.mark.parametrize("name", REFERENCES)
def test_shipped_policies_carry_the_layout_of_their_training_preset(name: str) -> None:
    folder = package_dir("agents") / name
    saved = json.loads((folder / LAYOUT_FILE).read_text())
    # the file records what the policy was trained on and is never rewritten; this code
    # must still build that layout from the policy's training preset (config.yml), else the
    # shipped policy no longer fits the env (retrain it, or keep the old layout selectable)
    assert mismatch(saved, run_layout(folder)) == []
    assert saved["env_id"].startswith("wagon_env/WagonDamping-v") and saved["reward_terms"]
    assert read_layout(folder / "model.zip") == saved


def test_the_env_and_its_preset_give_the_same_layout() -> None:
    env = gymnasium.make(ENV_ID, preset="laden_120", observation="sensors_load", **SHORT)
    assert env_layout(env) == preset_layout("laden_120", {"observation": "sensors_load", **SHORT})
    assert len(env_layout(env)["observation_names"]) == env.observation_space.shape[0] == 32


class _Policy:
    def __init__(self, layout=None, model=None) -> None:
        self.layout, self.model, self.source = layout, model, "runs/x/model.zip"


def test_a_layout_mismatch_names_what_the_model_expects_and_what_the_env_gives() -> None:
    expected = preset_layout("laden_120", {"observation": "sensors_load"})
    env = gymnasium.make(ENV_ID, preset="laden_120", **SHORT)  # sensors: 30 values
    with pytest.raises(ValueError) as err:
        check_policy_env(_Policy(expected), env)
    text = str(err.value)
    assert "runs/x/model.zip expects" in text and "'sensors_load' (32 values)" in text
    assert "the env gives" in text and "'sensors' (30 values)" in text
    assert "static_load_0" in text  # the entries only the model reads
    semi = gymnasium.make(ENV_ID, preset="laden_120", observation="sensors_load",
                          damper_mode="semi-active", **SHORT)
    with pytest.raises(ValueError, match="damper_mode: the model's 'active', the env's "
                       "'semi-active'"):
        check_policy_env(_Policy(expected), semi)
    good = gymnasium.make(ENV_ID, preset="laden_120", observation="sensors_load", **SHORT)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_policy_env(_Policy(expected), good)
    with pytest.warns(UserWarning, match="reward terms"):
        check_policy_env(_Policy({**expected, "reward_terms": ["hunting"]}), good)


def test_a_model_without_layout_file_is_checked_by_its_shapes() -> None:
    class Model:
        observation_space = gymnasium.spaces.Box(-1, 1, (32,), np.float32)
        action_space = gymnasium.spaces.Box(-1, 1, (6,), np.float32)

    env = gymnasium.make(ENV_ID, preset="laden_120", **SHORT)
    with pytest.raises(ValueError, match=r"reads observations of shape \(32,\) \(the size of "
                       "observation set 'sensors_load'.*env gives \\(30,\\)"):
        check_policy_env(_Policy(model=Model()), env)
    check_policy_env(_Policy(), env)  # a controller: nothing to check


def test_evaluating_a_policy_on_the_wrong_observation_set_fails_before_an_episode() -> None:
    from agents.episodes import run_episode
    from agents.policy_specs import make_policy

    policy = make_policy("reference")  # trained on sensors_load
    assert policy.layout["observation"] == "sensors_load"
    env = gymnasium.make(ENV_ID, preset="laden_120", **SHORT)
    with pytest.raises(ValueError, match="expects the layout of .* 'sensors_load'"):
        run_episode(env, policy, seed=0)
