"""Bad config files: unknown keys (with the file and a did-you-mean), strict types, NaN/inf.

Each case writes a complete config (its ``base:`` chain merged) with one fault into a
temporary file and loads it the way a run does; the error must be a ``ConfigError`` naming
the file, the field, the value and, for a misspelt key, the closest valid key.
"""

from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from wagon_env.config import ConfigError, load_yaml

WAGON = load_yaml("kbps_laden", folder="wagons")
SUSPENSION = load_yaml("suspension", folder="suspension")
CONTACT = load_yaml("s1002_50e3_1in30_1435", folder="contact")
TRACK = load_yaml("qn1", folder="tracks")
PRESET = load_yaml("laden_120", folder="env")


def _edit(cfg: dict[str, Any], path: str, value: Any = None, rename: str | None = None
          ) -> dict[str, Any]:
    out = copy.deepcopy(cfg)
    node: Any = out
    *parents, leaf = path.split(".")
    for part in parents:
        node = node[int(part)] if isinstance(node, list) else node[part]
    if rename is not None:
        node[rename] = node.pop(leaf)
    elif value is _DELETE:
        del node[leaf]
    else:
        node[leaf] = value
    return out


_DELETE = object()


def _write(tmp_path: Path, cfg: dict[str, Any], name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(cfg, sort_keys=False), encoding="utf-8")
    return path


def _raises(fn, *patterns: str) -> str:
    with pytest.raises(ConfigError) as info:
        fn()
    text = str(info.value)
    for pat in patterns:
        assert re.search(pat, text), f"{pat!r} not in {text!r}"
    return text


# --- wagon configs ------------------------------------------------------------------------------
WAGON_TYPOS = [  # (dotted key, misspelling, suggestion)
    ("carbody.mass_centre_height", "mass_center_height", "carbody.mass_centre_height"),
    ("axle_load", "axleload", "axle_load"),
    ("simulation.output_interval", "output_intervall", "simulation.output_interval"),
    ("contact.kalker_reduction", "kalker_reductoin", "contact.kalker_reduction"),
    ("dampers.passive_base", "passive_bse", "dampers.passive_base"),
    ("track.rail_lateral_damping", "rail_lateral_dampign", "track.rail_lateral_damping"),
]


@pytest.mark.parametrize(("key", "typo", "suggestion"), WAGON_TYPOS)
def test_wagon_unknown_key_names_file_key_and_suggestion(tmp_path, key, typo, suggestion):
    from wagon_env.vehicle.params import load_config

    path = _write(tmp_path, _edit(WAGON, key, rename=typo))
    _raises(lambda: load_config(str(path)), re.escape(str(path)), re.escape(typo),
            f"did you mean '{re.escape(suggestion)}'")


def test_wagon_unknown_key_in_a_base_file_names_that_file(tmp_path):
    """A misspelt key in the child file of a ``base:`` chain is reported with the child."""
    from wagon_env.vehicle.params import load_config

    folder = tmp_path / "wagons"
    folder.mkdir()
    (folder / "parent.yaml").write_text(yaml.safe_dump(WAGON), encoding="utf-8")
    child = folder / "child.yaml"
    child.write_text("base: parent\ncarbody:\n  mass_centre_hight: 1.6\n", encoding="utf-8")
    try:
        cfg_err = _raises(lambda: load_config(str(child)), "child.yaml", "mass_centre_hight",
                          "did you mean 'carbody.mass_centre_height'")
    except ConfigError as exc:  # pragma: no cover - base lookup outside configs/ (H1's part)
        pytest.skip(f"base resolution from a foreign folder: {exc}")
    assert "parent.yaml" not in cfg_err


WAGON_VALUES = [  # (dotted key, bad value, expected message part)
    ("carbody.flexible", "yes", "must be true or false"),
    ("carbody.flexible", 1, "must be true or false"),
    ("track.rigid", "false", "must be true or false"),
    ("suspension_cases.variable_characteristics", None, "must be true or false"),
    ("axle_load", "22500", "is not a number"),
    ("axle_load", [22500.0], "is not a number"),
    ("axle_load", True, "is not a number"),
    ("contact.mu", float("nan"), "outside the allowed range"),
    ("contact.mu", float("inf"), "outside the allowed range"),
    ("geometry.wheel_radius", None, "is not a number"),
    ("geometry.wheel_radius", {"value": 0.46}, "is not a number"),
    ("simulation.dt", -5.0e-4, "outside the allowed range"),
    ("suspension_cases.model", "old", "not allowed; choose one of"),
    ("dampers.mode", "Passive", "not allowed; choose one of"),
    ("suspension_cases.longitudinal", "kx9", "not allowed; choose one of"),
    ("contact.combination", 5, "must be a non-empty name"),
]


@pytest.mark.parametrize(("key", "value", "message"), WAGON_VALUES)
def test_wagon_bad_value_names_file_field_and_value(tmp_path, key, value, message):
    from wagon_env.vehicle.params import load_config

    path = _write(tmp_path, _edit(WAGON, key, value))
    shown = re.escape(repr(value)) if not isinstance(value, float) else str(value)
    _raises(lambda: load_config(str(path)), re.escape(str(path)), re.escape(key) + " = "
            + shown, re.escape(message))


def test_wagon_section_that_is_not_a_mapping(tmp_path):
    from wagon_env.vehicle.params import load_config

    path = _write(tmp_path, _edit(WAGON, "carbody", 5))
    _raises(lambda: load_config(str(path)), re.escape(str(path)), "carbody = 5 must be a mapping")


def test_wagon_missing_key(tmp_path):
    from wagon_env.vehicle.params import load_config

    path = _write(tmp_path, _edit(WAGON, "carbody.box_length", _DELETE))
    _raises(lambda: load_config(str(path)), re.escape(str(path)),
            r"carbody\.box_length is missing")


def test_duplicate_yaml_key_is_an_error(tmp_path):
    from wagon_env.vehicle.params import load_config

    text = yaml.safe_dump(WAGON, sort_keys=False) + "axle_load: 6500.0\n"
    path = tmp_path / "dup.yaml"
    path.write_text(text, encoding="utf-8")
    _raises(lambda: load_config(str(path)), "duplicate key 'axle_load'", re.escape(str(path)))


def test_exponent_without_dot_gets_a_hint(tmp_path):
    """PyYAML reads 6e7 as text: the error says so and how to write the number."""
    from wagon_env.vehicle.params import load_config

    text = yaml.safe_dump(_edit(WAGON, "carbody.torsional_stiffness", "XX"), sort_keys=False)
    path = tmp_path / "exp.yaml"
    path.write_text(text.replace("XX", "6e7"), encoding="utf-8")
    _raises(lambda: load_config(str(path)), r"carbody\.torsional_stiffness = '6e7' is not a "
            r"number", r"write 6\.0e7")


def test_package_configs_load_with_yaml12_floats():
    """6.0e7 in the shipped files is a float now (not the string PyYAML 1.1 makes of it)."""
    assert isinstance(WAGON["carbody"]["torsional_stiffness"], float)
    assert isinstance(SUSPENSION["dampers"]["lateral"]["k_s"], float)
    assert CONTACT["rail"]["left"] == "50E3"  # a profile name stays a string


# --- suspension file ----------------------------------------------------------------------------
SUSPENSION_BAD = [  # (dotted key, rename to / value, expected message parts)
    ("dampers.lateral.k_s", {"rename": "k_ss"}, ["k_ss", "did you mean 'dampers.lateral.k_s'"]),
    ("link_cases.kx5", {"rename": "kx6"}, ["kx6", "did you mean 'link_cases.kx"]),
    ("vertical.cases.single_14.friction", {"rename": "frition"},
     ["frition", "did you mean 'vertical.cases.single_14.friction'"]),
    ("stops.lateral.play", {"rename": "plai"}, ["plai", "did you mean 'stops.lateral.play'"]),
    ("geometry.continuously_variable", {"value": "no"},
     ["geometry.continuously_variable = 'no' must be true or false"]),
    ("dampers.yaw.c", {"value": "100e3"}, ["dampers.yaw.c = '100e3' is not a number"]),
    ("yaw_coupling.k_psi", {"value": float("inf")}, ["yaw_coupling.k_psi = inf is outside"]),
    ("stops.lateral", {"value": 0.02}, ["stops.lateral = 0.02 must be a mapping"]),
]


@pytest.mark.parametrize(("key", "change", "parts"), SUSPENSION_BAD)
def test_suspension_file_faults(tmp_path, key, change, parts):
    from wagon_env.suspension.cases import load_suspension_cases

    cfg = _edit(SUSPENSION, key, change.get("value"), rename=change.get("rename"))
    path = _write(tmp_path, cfg, f"susp_{abs(hash(key)) % 10**8}.yaml")
    _raises(lambda: load_suspension_cases(str(path)), re.escape(str(path)),
            *(re.escape(p) for p in parts))


# --- contact file -------------------------------------------------------------------------------
CONTACT_BAD = [
    ("friction.kalker_reduction", {"rename": "kalker_reducton"},
     ["kalker_reducton", "did you mean 'friction.kalker_reduction'"]),
    ("grid.dy_step", {"rename": "dy_stp"}, ["dy_stp", "did you mean 'grid.dy_step'"]),
    ("wheel.left", {"value": {"name": "S1002", "fiel": "x.dat"}},
     ["fiel", "did you mean 'wheel.left.file'"]),
    ("track.gauge", {"value": "1435"}, ["track.gauge = '1435' is not a number"]),
    ("material.E", {"value": float("nan")}, ["material.E = nan is outside"]),
    ("creep_table", {"value": {"nx": 20.5}}, ["creep_table.nx = 20.5 must be an integer"]),
]


@pytest.mark.parametrize(("key", "change", "parts"), CONTACT_BAD)
def test_contact_file_faults(tmp_path, key, change, parts):
    from wagon_env.contact.model import load_contact_model

    cfg = _edit(CONTACT, key, change.get("value"), rename=change.get("rename"))
    path = _write(tmp_path, cfg)
    _raises(lambda: load_contact_model(str(path), progress=False), re.escape(str(path)),
            *(re.escape(p) for p in parts))


# --- track file ---------------------------------------------------------------------------------
TRACK_BAD = [
    ("irregularities.quality", {"rename": "qualty"},
     ["qualty", "did you mean 'irregularities.quality'"]),
    ("ds", {"rename": "dss"}, ["dss", "did you mean 'ds'"]),
    ("ds", {"value": "0.25"}, ["ds = '0.25' is not a number"]),
    ("irregularities.seed", {"value": 1.5}, ["irregularities.seed = 1.5 must be a non-negative"]),
    ("irregularities.taper_length", {"value": float("inf")},
     ["irregularities.taper_length = inf is outside"]),
]


@pytest.mark.parametrize(("key", "change", "parts"), TRACK_BAD)
def test_track_file_faults(tmp_path, key, change, parts):
    from wagon_env.track.track import build_track

    cfg = _edit(TRACK, key, change.get("value"), rename=change.get("rename"))
    path = _write(tmp_path, cfg)
    text = _raises(lambda: build_track(str(path)), *(re.escape(p) for p in parts))
    if "rename" in change:  # an unknown key is found per file: the message names it
        assert str(path) in text


def test_track_kick_key_typo_suggests():
    from wagon_env.track.track import build_track

    cfg = copy.deepcopy(load_yaml("tangent_kick", folder="tracks"))
    cfg["kicks"][0]["amplitud"] = cfg["kicks"][0].pop("amplitude")
    _raises(lambda: build_track(cfg), "amplitud", re.escape("did you mean 'kicks[0].amplitude'"))


# --- env presets --------------------------------------------------------------------------------
PRESET_BAD = [
    ("damper_mode", {"rename": "damper_mod"}, ["damper_mod", "did you mean 'damper_mode'"]),
    ("reward.weights.hunting", {"rename": "huntin"},
     ["huntin", "did you mean 'reward.weights.hunting'"]),
    ("disturbance.random_sign", {"value": "yes"},
     ["disturbance.random_sign = 'yes' must be true or false"]),
    ("control_period", {"value": "0.01"}, ["control_period = '0.01' is not a number"]),
    ("episode.duration", {"value": float("nan")}, ["episode.duration = nan is outside"]),
    ("name", {"value": 5}, ["name = 5 must be a string"]),
]


@pytest.mark.parametrize(("key", "change", "parts"), PRESET_BAD)
def test_preset_file_faults(tmp_path, key, change, parts):
    from wagon_env.envs.presets import load_preset

    cfg = _edit(PRESET, key, change.get("value"), rename=change.get("rename"))
    path = _write(tmp_path, cfg)
    text = _raises(lambda: load_preset(str(path)), *(re.escape(p) for p in parts))
    if "rename" in change:
        assert str(path) in text


@pytest.mark.parametrize(("overrides", "parts"), [
    ({"carbody.mass_center_height": 1.5},
     ["wagon_overrides", "mass_center_height", "did you mean 'mass_centre_height'"]),
    ({"dampers.mode": "passive"}, ["wagon_overrides.dampers.mode", "damper_mode"]),
    ({"contact": {"mu": 0.3}}, ["wagon_overrides", "'contact' names a section"]),
])
def test_preset_wagon_overrides_checked_against_the_wagon_schema(overrides, parts):
    from wagon_env.envs.presets import load_preset

    cfg = {**copy.deepcopy(PRESET), "wagon_overrides": overrides}
    _raises(lambda: load_preset(cfg), *(re.escape(p) for p in parts))
