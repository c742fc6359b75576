"""Configuration loading and validation."""

import pytest

from wagon_env.config import ConfigError, check_range, deep_merge


def test_deep_merge_overrides_nested_keys_only():
    base = {"a": {"x": 1, "y": 2}, "b": 3}
    out = deep_merge(base, {"a": {"y": 5}})
    assert out == {"a": {"x": 1, "y": 5}, "b": 3}
    assert base["a"]["y"] == 2


def test_check_range_names_field_value_and_range():
    with pytest.raises(ConfigError, match=r"carbody\.mass = -1.*\[0, 1e\+06\] kg"):
        check_range("carbody.mass", -1, 0, 1e6, "kg")
    with pytest.raises(ValueError, match="not a number"):
        check_range("x", "abc", 0, 1)
    assert check_range("x", 0.5, 0, 1) == 0.5


def test_kalker_factor_follows_mu_as_the_thesis_states():
    from wagon_env.vehicle import pindex as p
    from wagon_env.vehicle.params import kalker_factor, load_config, pack_parameters

    def factor(name, **ov):
        return pack_parameters(load_config(name, ov))[p.KALKER_RED]

    assert factor("kbps_laden") == 0.667  # exactly the configured value at mu 0.4
    assert factor("kbps_laden", **{"contact.mu": 0.3}) == pytest.approx(0.50025)
    assert factor("kbps_laden", **{"contact.mu": 0.8}) == 1.0  # never above Kalker's own
    assert factor("kbps_laden", **{"contact.kalker_reference_mu": None,
                                   "contact.mu": 0.3}) == 0.667  # constant when null
    # sec. 4.2: factors set to 1 (at mu 0.3); from the config's contact block (packing the
    # whole vector needs its contact combination s1002_60e1_1in30_1435, not in configs/contact)
    assert kalker_factor(load_config("hbbills")["contact"]) == 1.0
    assert kalker_factor({"mu": 0.2, "kalker_reduction": 0.5, "kalker_reference_mu": 0.4}) == 0.25
    with pytest.raises(ConfigError, match="contact.kalker_reference_mu = 0"):
        load_config("kbps_laden", {"contact.kalker_reference_mu": 0.0})


def test_every_wagon_names_an_existing_contact_combination() -> None:
    """A wagon config's contact.combination resolves to a contact config (hbbills named a
    missing one until the 60E1 1:30 combination of thesis sec. 4.2 was added)."""
    from wagon_env.config import CONFIG_ROOT, load_yaml
    from wagon_env.contact.model import parse_setup
    from wagon_env.vehicle.params import load_config

    for name in sorted(p.stem for p in (CONFIG_ROOT / "wagons").glob("*.yaml")):
        if name == "kbps_base":
            continue
        combination = load_config(name)["contact"]["combination"]
        assert parse_setup(load_yaml(combination, folder="contact")).name == combination
