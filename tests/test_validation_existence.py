"""Existence scan of the laden carbody-hunting attractor (analysis.existence): the variants,
the mu_lsa / a_al config overrides, the texts drawn from synthetic rows, and two real
coarse ramps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wagon_env.analysis import existence as E
from wagon_env.analysis.limit_cycle import KMH, run_ramp
from wagon_env.config import ConfigError
from wagon_env.suspension.horizontal import HP_SIZE
from wagon_env.vehicle import pindex as p
from wagon_env.vehicle.params import load_config, pack_parameters


def _hp(overrides: dict) -> np.ndarray:
    return pack_parameters(load_config("kbps_laden", overrides))[p.HP0:p.HP0 + HP_SIZE]


def test_existence_variants_are_valid_down_ramps_from_250_kmh() -> None:
    cases = E.existence_cases()
    assert len({c.name for c in cases}) == len(cases) == len(E.VARIANTS)
    for c in cases:
        load_config(c.config, c.overrides)
        sp = c.resolved_settings().speed_list() / KMH
        assert c.direction == "down" and c.track == "tangent_kick"
        assert sp[0] == pytest.approx(250.0) and sp[-1] == pytest.approx(50.0)
        assert np.allclose(np.diff(sp), -5.0)
    cfg = load_config("kbps_laden")
    nominal = E.nominal()  # the reference values are the configs'
    assert nominal["h"] == cfg["carbody"]["mass_centre_height"] == E.VARIANTS[0].value
    assert nominal["arm"] == pytest.approx(nominal["h"] - cfg["geometry"]["link_height"])
    assert (nominal["mu_lsa"], nominal["a_al"]) == (0.4, 0.75)  # configs/suspension.yaml
    assert E.VARIANTS[0].overrides == {}  # the reference
    assert E.LINK_REF == cfg["geometry"]["link_height"]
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


def _row(name: str, v_crit_kmh: float | None, amp_mm: float = 6.0, freq: float = 2.0
         ) -> E.Row:
    v = next(v for v in E.VARIANTS if v.name == name)
    if v_crit_kmh is None:
        return E.Row(v, math.nan, ())
    speeds = np.arange(250.0, v_crit_kmh - 1, -5.0) * KMH
    pts = tuple((float(x), amp_mm * 1e-3, freq) for x in speeds)
    return E.Row(v, v_crit_kmh * KMH, ("carbody",), pts)


def test_texts_follow_the_rows() -> None:
    rows = [_row("exist_h14", 110, 6.0, 2.05), _row("exist_h15", 115), _row("exist_h17", 135),
            _row("exist_h18", 145, 6.0, 1.95), _row("exist_h22", None),
            _row("exist_h17_armref", 110), _row("exist_h14_arm17", 135),
            _row("exist_mu01", 130), _row("exist_mu00", 230, 1.9),
            _row("exist_aal060", 125), _row("exist_previous", 235, 1.9)]
    h = E.height_text(rows, {1.8: False})
    assert "h = 1.4/1.5/1.7/1.8/2.2 m: v_crit 110/115/135/145/none to 250 km/h" in h
    assert "follows the roll moment arm" in h
    assert "exists down to 145 km/h but the kick at 160 km/h does not reach it" in h
    assert "(145-250 km/h) the mean frequency is 2.05 Hz at h = 1.4 m and 1.95 Hz at 1.8 m " \
           "(lower, as in the thesis)" in h
    assert "h = 2.2 m: no carbody hunting" in h
    assert "does not reach it" not in E.height_text(rows, {1.8: True})  # the ramp found it
    c = E.coupling_text(rows)
    assert "mu_lsa = 0/0.1/0.4: v_crit 230/130/110 km/h" in c
    assert "a_al = 0.6/0.75 m: v_crit 125/110 km/h" in c
    assert "previous model: v_crit 235 km/h" in c and "smaller wheelset amplitude" in c
    assert "lies above the thesis' 160 km/h" in c
    b = E.border_text(rows)
    assert "h = 1.5 m: +5 km/h" in b and "mu_lsa = 0.1: +20 km/h" in b
    assert "a_al = 0.6 m: +15 km/h" in b
    # an arm result that contradicts the conclusion does not get it
    flipped = [r for r in rows if r.variant.group != "arm"] + [
        _row("exist_h17_armref", 145), _row("exist_h14_arm17", 110)]
    assert "roll moment arm of" not in E.height_text(flipped)
    assert E.height_text([]) == "" and E.coupling_text([]) == "" and E.border_text([]) == ""
    lo, hi, means = E.common_frequencies([rows[0], rows[4]])  # h 2.2 never hunts
    assert math.isnan(lo) and math.isnan(means[0])


def test_validation_existence_reference_hunts_previous_model_only_above_160() -> None:
    """Real coarse ramps 250 -> 50 km/h (50 km/h steps): the laden reference keeps 5-7 mm
    carbody hunting near 2 Hz down to 150 km/h or below; the previous model (a_al = 0,
    mu_lsa = 0) hunts only above 160 km/h, with a smaller amplitude."""
    cases = {c.name: c for c in E.existence_cases(step_kmh=50.0)}
    rows = E.rows({n: run_ramp(cases[n]) for n in ("exist_h14", "exist_previous")})
    ref, prev = rows
    assert ref.hunts and ref.v_crit <= 150 * KMH + 1e-6
    assert 5e-3 < ref.amp[0] <= ref.amp[1] < 7e-3 and 1.7 < ref.freq[0] <= ref.freq[1] < 2.3
    assert not prev.below_thesis_range
    assert not prev.hunts or prev.amp[1] < ref.amp[0]
