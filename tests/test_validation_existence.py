"""Existence scan of the laden carbody-hunting attractor (analysis.existence): the variants,
the mu_lsa / a_al config overrides, the texts drawn from synthetic rows, and two real runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wagon_env.analysis import existence as E
from wagon_env.analysis.limit_cycle import KMH, run_ramp
from wagon_env.config import ConfigError
from wagon_env.sim import pindex as p
from wagon_env.suspension.horizontal import HP_SIZE
from wagon_env.vehicle.params import load_config, pack_parameters


def _hp(overrides: dict) -> np.ndarray:
    return pack_parameters(load_config("kbps_laden", overrides))[p.HP0:p.HP0 + HP_SIZE]


def test_existence_variants_are_valid_one_speed_cases() -> None:
    cases = E.existence_cases()
    assert len({c.name for c in cases}) == len(cases) == len(E.VARIANTS)
    for c in cases:
        load_config(c.config, c.overrides)
        sp = c.resolved_settings().speed_list()
        assert sp.size == 1 and sp[0] == pytest.approx(E.SCAN_SPEED_KMH * KMH)
    arm = {v.value: v for v in E.VARIANTS if v.group == "arm"}
    for value, v in arm.items():  # the arm variants keep what their label says
        cfg = load_config("kbps_laden", v.overrides)
        h_arm = cfg["carbody"]["mass_centre_height"] - cfg["geometry"]["link_height"]
        assert h_arm == pytest.approx(value)


def test_mu_lsa_and_a_al_overrides_reach_the_suspension_parameters() -> None:
    ref = _hp({})
    assert np.array_equal(_hp({"suspension_cases.mu_lsa": 0.4, "suspension_cases.a_al": 0.75}),
                          ref)  # the suspension.yaml values
    both_zero = _hp({"suspension_cases.mu_lsa": 0.0, "suspension_cases.a_al": 0.0})
    assert np.array_equal(both_zero, _hp({"suspension_cases.model": "previous"}))
    assert not np.array_equal(_hp({"suspension_cases.mu_lsa": 0.2}), ref)


@pytest.mark.parametrize("field,value", [("mu_lsa", -0.1), ("mu_lsa", 1.5), ("a_al", 2.0)])
def test_bad_suspension_override_names_field_and_range(field: str, value: float) -> None:
    with pytest.raises(ConfigError, match=f"suspension_cases.{field} = {value}.*allowed range"):
        load_config("kbps_laden", {f"suspension_cases.{field}": value})


def _row(name: str, hunts: bool, freq: float = 2.0) -> E.Row:
    v = next(v for v in E.VARIANTS if v.name == name)
    return E.Row(v, 6e-3 if hunts else 1e-6, freq if hunts else math.nan,
                 "carbody" if hunts else "none", "constant" if hunts else "decayed")


def test_texts_follow_the_rows() -> None:
    rows = [_row("exist_h14", True, 1.99), _row("exist_h15", True, 1.94),
            _row("exist_h18", False), _row("exist_h18_arm05", True),
            _row("exist_h14_arm09", False), _row("exist_mu01", False),
            _row("exist_mu02", True), _row("exist_aal060", False),
            _row("exist_previous", False)]
    h = E.height_text(rows)
    assert "h = 1.4/1.5 m (1.99 / 1.94 Hz, falling with h" in h
    assert "at rest at h = 1.8 m" in h and "roll moment arm" in h
    c = E.coupling_text(rows)
    assert "mu_lsa = 0.2/0.4 hunts, 0.1 at rest" in c
    assert "a_al = 0.75 m hunts, 0.6 m at rest" in c and "previous model: at rest" in c
    assert "mu_lsa 0.1 instead of 0.4 or h 1.8 m" in E.border_text(rows)
    # an arm result that contradicts the conclusion does not get it
    flipped = [r for r in rows if r.variant.group != "arm"] + [
        _row("exist_h18_arm05", False), _row("exist_h14_arm09", True)]
    assert "roll moment arm" not in E.height_text(flipped)
    assert E.height_text([]) == "" and E.coupling_text([]) == "" and E.border_text([]) == ""


def test_validation_existence_reference_hunts_previous_model_rests() -> None:
    """Real runs at 130 km/h: the laden reference settles on 5-7 mm carbody hunting near
    2 Hz, the previous model (a_al = 0, mu_lsa = 0) returns to rest after the same kick."""
    cases = {c.name: c for c in E.existence_cases()}
    ref = run_ramp(cases["exist_h14"])
    prev = run_ramp(cases["exist_previous"])
    assert ref.attractor == ["carbody"] and 5e-3 < ref.ws_amp[0] < 7e-3
    assert 1.7 < ref.freq[0] < 2.3
    assert prev.attractor == ["none"] and prev.ws_amp[0] < 1e-4
