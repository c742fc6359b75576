"""docs/VALIDATION.md's identification section (issue 23 item 3): generated from the held-out
stage's report, per statement calibration or held-out, value at the chosen point and the
range over the consistent points."""

import math

from wagon_env.analysis.identification_heldout import prediction_bands
from wagon_env.analysis.validation.report import identification_section


def _point(label, consistent, vnlin, seq, freq):
    m = {"vnlin_empty": vnlin, "ramp160_sequence": seq, "carbody_frequency": freq,
         "rigid_in_phase": (20.0, 100.0 if consistent else 30.0)}
    bands = {"vnlin_empty": (65.0, 81.0), "carbody_frequency": (2.0, 2.9)}
    v = {"vnlin_empty": math.isfinite(vnlin) and 65.0 <= vnlin <= 81.0,
         "carbody_frequency": all(bands["carbody_frequency"][0] <= f
                                  <= bands["carbody_frequency"][1] for f in freq),
         "ramp160_sequence": seq, "rigid_in_phase": m["rigid_in_phase"][1] >= 90.0}
    return {"label": label, "consistent": consistent, "measures": m, "verdicts": v,
            "met": sum(v.values()), "judged": len(v)}


def _report():
    return {"points": [_point("default", None, 126.0, False, (math.nan, math.nan)),
                       _point("chosen", True, 70.0, True, (2.2, 2.6)),
                       _point("p1", True, 60.0, True, (2.1, 3.1)),
                       _point("p2", False, 90.0, False, (1.0, 1.2))],
            "chosen": 7, "consistent": 3, "scored": 1536, "first_sample": 1024,
            "picked": "chosen + spread"}


BANDS = {"vnlin_empty": (65.0, 81.0), "carbody_frequency": (2.0, 2.9),
         "rigid_in_phase": ((0.0, 45.0), (90.0, 180.0))}


def test_the_range_is_over_the_consistent_points_only():
    r = prediction_bands(_report(), BANDS)
    assert r["vnlin_empty"]["range"] == [60.0, 70.0]  # p2 (not consistent) left out
    assert r["vnlin_empty"]["chosen"] == 70.0 and r["vnlin_empty"]["default"] == 126.0
    assert (r["vnlin_empty"]["met"], r["vnlin_empty"]["judged"]) == (1, 2)
    assert r["carbody_frequency"]["range"] == [2.1, 3.1]  # over both ends of each span
    assert r["rigid_in_phase"]["range"] == [[20.0, 20.0], [100.0, 100.0]]  # per measure
    assert r["ramp160_sequence"]["range"] is None and r["ramp160_sequence"]["met"] == 2


def test_section_lists_calibration_and_held_out_rows_with_their_ranges():
    rep = _report()
    rep["ranges"] = prediction_bands(rep, BANDS)
    rep["calibration"] = {"vlin_empty": {"band": [90.0, 110.0], "chosen": 101.4,
                                         "range": [90.5, 109.8], "members": 3}}
    text = "\n".join(identification_section(rep))
    assert "| empty v_lin, zero attractor 'up to around 100 km/h' [km/h] | calibration " \
           "| 90-110 | - | 101 | 90.5-110 (3 points) | (not counted) |" in text
    assert "| empty v_nlin, down from 160 [km/h] | held-out | 65-81 | 126 (**not met**) | " \
           "70 (met) | 60-70 | 1 of 2 |" in text
    assert "**3 consistent**" in text


def test_section_says_so_when_the_stage_has_not_run():
    assert "has not been run" in identification_section(None)[0]
