"""Bad ``--set`` overrides and dotted env overrides: unknown paths (did-you-mean), bad
syntax and values, each a ``ConfigError`` naming the field and the value."""

from __future__ import annotations

import re

import pytest

from wagon_env.config import ConfigError, parse_overrides
from wagon_env.vehicle.schema import WAGON_TREE


def _load(items: list[str]):
    from wagon_env.vehicle.params import load_config

    return load_config("kbps_laden", parse_overrides(items))


BAD_SET = [  # (--set items, expected message parts)
    (["carbody.mass_center_height=1.5"],
     ["carbody.mass_center_height", "did you mean 'mass_centre_height'"]),
    (["contact.muu=0.3"], ["contact.muu", "did you mean 'mu'"]),
    (["carbdy.flexible=false"], ["carbdy.flexible", "did you mean 'carbody'"]),
    (["contact.mu"], ["override 'contact.mu' must look like FIELD=VALUE"]),
    (["=0.3"], ["override '=0.3': FIELD is empty"]),
    (["contact.mu=abc"], ["contact.mu = 'abc' is not a number"]),
    (["contact.mu=[0.3, 0.4]"], ["contact.mu = [0.3, 0.4] is not a number"]),
    (["contact.mu=.nan"], ["contact.mu = nan is outside the allowed range"]),
    (["contact.mu=-.inf"], ["contact.mu = -inf is outside the allowed range"]),
    (["contact.mu={a: 1"], ["override 'contact.mu={a: 1': value '{a: 1' is not valid YAML"]),
    (["carbody.flexible=1"], ["carbody.flexible = 1 must be true or false"]),
    (["carbody.flexible=yes please"], ["carbody.flexible = 'yes please' must be true or false"]),
    (["carbody.mass_centre_height.x=1"],
     ["carbody.mass_centre_height.x", "carbody.mass_centre_height is a value, not a section"]),
    (["carbody=1"], ["override 'carbody' names a section"]),
    (["axle_load=2.25e4", "axle_load_t=22.5"], ["axle_load_t", "did you mean 'axle_load'"]),
    (["simulation.dt=0"], ["simulation.dt = 0 is outside the allowed range"]),
]


@pytest.mark.parametrize(("items", "parts"), BAD_SET)
def test_set_overrides_rejected_with_field_and_value(items, parts):
    with pytest.raises(ConfigError) as info:
        _load(items)
    for part in parts:
        assert part in str(info.value), str(info.value)


def test_parse_overrides_with_a_tree_checks_paths_before_any_loading():
    with pytest.raises(ConfigError, match="did you mean 'output_interval'"):
        parse_overrides(["simulation.output_intervall=0.01"], WAGON_TREE)
    assert parse_overrides(["contact.mu=0.3", "suspension_cases.mu_lsa=null"],
                           WAGON_TREE) == {"contact.mu": 0.3, "suspension_cases.mu_lsa": None}


def test_set_values_parse_as_the_config_files_do():
    """1e-3 is a float (YAML 1.2), 50E3 a name: as in the config files."""
    assert parse_overrides(["simulation.dt=1e-4", "contact.combination=50E3"]) == {
        "simulation.dt": 1e-4, "contact.combination": "50E3"}


def test_simulate_cli_reports_a_misspelt_set_without_traceback(capsys, tmp_path):
    from wagon_env.cli import main

    rc = main(["simulate", "--set", "carbody.mass_center_height=1.5", "--duration", "0.1",
               "--out", str(tmp_path / "x.npz"), "--no-progress"])
    err = capsys.readouterr().err
    assert rc != 0
    assert "did you mean 'mass_centre_height'" in err and "Traceback" not in err
    assert not (tmp_path / "x.npz").exists()


ENV_BAD = [  # (env keyword arguments, dotted overrides, expected parts)
    ({}, {"randomise.sped": 30.0}, ["randomise.sped", "did you mean 'speed'"]),
    ({}, {"reward.weights.efort": 0.5}, ["reward.weights.efort", "did you mean 'effort'"]),
    ({}, {"episode": 5.0}, ["override 'episode' names a section"]),
    ({"reward": {"weigths": {"effort": 0.5}}}, None,
     ["weigths", "did you mean 'reward.weights'"]),
    ({"episod": {"duration": 5.0}}, None, ["episod", "did you mean 'episode'"]),
    ({}, {"randomise.speed": "fast"}, ["randomise.speed = 'fast' is not a number"]),
    ({}, {"randomise.track_seed": [0.5, 10]}, ["randomise.track_seed = [0.5, 10]"]),
]


@pytest.mark.parametrize(("kwargs", "dotted", "parts"), ENV_BAD)
def test_env_overrides_rejected(kwargs, dotted, parts):
    from wagon_env.envs.presets import load_preset

    with pytest.raises(ConfigError) as info:
        load_preset("laden_120", kwargs, dotted)
    for part in parts:
        assert re.search(re.escape(part), str(info.value)), str(info.value)
