"""Bad env inputs: actions (shape, type, NaN/inf, bounds) and ``reset(options=...)`` (type,
unknown keys with a did-you-mean, bad values), each rejected with the entry and the value."""

from __future__ import annotations

import re

import numpy as np
import pytest

from wagon_env.config import ConfigError
from wagon_env.envs.damping import WagonDampingEnv
from wagon_env.envs.vector import WagonDampingVectorEnv

LAX = {"wheel_lift_fraction": 0.0, "y_over_q_limit": 5.0, "y_over_q_distance": 100.0,
       "flange_climb_offset": 0.1}
SHORT = {"episode": {"duration": 1.0}, "termination": LAX}


@pytest.fixture(scope="module")
def env() -> WagonDampingEnv:
    e = WagonDampingEnv("laden_120", **SHORT)
    e.reset(seed=0)
    return e


@pytest.fixture(scope="module")
def strict_env() -> WagonDampingEnv:
    e = WagonDampingEnv("laden_120", action_bounds="raise", **SHORT)
    e.reset(seed=0)
    return e


BAD_ACTIONS = [  # (action, expected message parts)
    (np.zeros(5), [r"shape \(6,\)", r"got shape \(5,\)"]),
    (np.zeros((1, 6)), [r"got shape \(1, 6\)"]),
    ([0.0] * 7, [r"got shape \(7,\)"]),
    (np.array([0, 0, np.nan, 0, 0, 0]), [r"action\[2\] = nan is not finite"]),
    (np.array([0, 0, 0, 0, 0, -np.inf]), [r"action\[5\] = -inf is not finite"]),
    ("left", ["6 numbers", "'left'"]),
    ([True] * 6, ["6 numbers", "dtype bool"]),
    (["0.5"] * 6, ["6 numbers", "dtype <U3"]),
    (None, ["6 numbers", "None"]),
    ([0.0, 0.0, 0.0, 0.0, 0.0, "x"], ["6 numbers"]),
    (np.zeros(6, dtype=complex), ["6 numbers", "complex"]),
]


@pytest.mark.parametrize(("action", "parts"), BAD_ACTIONS)
def test_bad_actions_rejected(env, action, parts):
    with pytest.raises(ValueError) as info:
        env.step(action)
    for part in parts:
        assert re.search(part, str(info.value)), str(info.value)


def test_out_of_bounds_action_names_entry_with_raise(strict_env):
    with pytest.raises(ValueError, match=r"action\[3\] = 1.5 is outside the action space"):
        strict_env.step(np.array([0.0, 0.0, 0.0, 1.5, 0.0, 0.0]))


def test_out_of_bounds_action_clipped_and_flagged(env):
    _, _, _, _, info = env.step(np.array([2.0, 0.0, 0.0, 0.0, 0.0, -7.0], dtype=np.float32))
    assert info["action_clipped"] is True
    _, _, _, _, info = env.step(np.zeros(6, dtype=np.int64))  # integers are numbers
    assert info["action_clipped"] is False


BAD_OPTIONS = [  # (options, error class, expected message parts)
    ([("speed", 30.0)], TypeError, ["reset options must be a mapping", "list"]),
    ("speed=30", TypeError, ["reset options must be a mapping", "'speed=30'"]),
    ({"sped": 30.0}, ConfigError, ["unknown keys ['sped']", "did you mean 'speed'"]),
    ({"track_sed": 3}, ConfigError, ["track_sed", "did you mean 'track_seed'"]),
    ({"speed": "fast"}, ConfigError, ["options.speed = 'fast' is not a number"]),
    ({"speed": -1.0}, ConfigError, ["options.speed = -1.0 is outside the allowed range"]),
    ({"speed": None}, ConfigError, ["options.speed = None is not a number"]),
    ({"mu": float("nan")}, ConfigError, ["options.mu = nan is outside"]),
    ({"mu": [0.3]}, ConfigError, ["options.mu = [0.3] is not a number"]),
    ({"mu": None}, ConfigError, ["options.mu = None is not a number"]),
    ({"track_seed": -1}, ConfigError, ["options.track_seed = -1 is outside"]),
    ({"track_seed": 1.5}, ConfigError, ["options.track_seed = 1.5 must be an integer"]),
    ({"track_seed": True}, ConfigError, ["options.track_seed = True must be an integer"]),
    ({"disturbance_kind": "bump"}, ValueError, ["options.disturbance_kind = 'bump'",
                                                "choose one of"]),
    ({"disturbance_amplitude": 0.5}, ConfigError, ["options.disturbance_amplitude = 0.5"]),
    ({"disturbance_length": "20 m"}, ConfigError, ["options.disturbance_length = '20 m'"]),
    ({"load_case": 5}, ValueError, ["options.load_case = 5 must be a config name"]),
    ({"load_case": "kbps_empty"}, ValueError, ["options.load_case = 'kbps_empty' is not one of"]),
    ({"track": "qn9"}, ValueError, ["options.track = 'qn9' is not one of the preset's tracks"]),
    ({"contact_combination": 1435}, ValueError, ["options.contact_combination = 1435"]),
]


@pytest.mark.parametrize(("options", "error", "parts"), BAD_OPTIONS)
def test_bad_reset_options_rejected(env, options, error, parts):
    with pytest.raises(error) as info:
        env.reset(seed=1, options=options)
    assert type(info.value) is error
    for part in parts:
        assert part in str(info.value), str(info.value)


def test_env_still_works_after_rejected_inputs(env):
    obs, info = env.reset(seed=3, options={"speed": 25.0, "mu": 0.35})
    assert np.all(np.isfinite(obs)) and info["speed"] == 25.0


@pytest.fixture(scope="module")
def venv() -> WagonDampingVectorEnv:
    v = WagonDampingVectorEnv(2, "laden_120", **SHORT)
    v.reset(seed=0)
    return v


@pytest.mark.parametrize(("options", "error", "part"), [
    ("abc", TypeError, "options must be a mapping, a list of 2 mappings or None"),
    ([{"reset_mask": np.array([True, False])}, None], ConfigError, "unknown keys ['reset_mask']"),
    ([{"sped": 1.0}, None], ConfigError, "did you mean 'speed'"),
    ({"reset_mask": [1, 0]}, ValueError, "options['reset_mask'] must be a bool array"),
])
def test_vector_bad_reset_options(venv, options, error, part):
    with pytest.raises(error) as info:
        venv.reset(seed=0, options=options)
    assert part in str(info.value)


@pytest.mark.parametrize(("actions", "part"), [
    (np.zeros(6), r"shape \(2, 6\)"),
    (np.full((2, 6), "0"), "12 numbers"),
    (np.array([[0.0] * 6, [0.0] * 5 + [np.nan]]), r"actions\[1, 5\] = nan is not finite"),
])
def test_vector_bad_actions(venv, actions, part):
    with pytest.raises(ValueError, match=part):
        venv.step(actions)
