"""targets.csv reads back with the csv module: text cells with commas are quoted."""

from __future__ import annotations

import csv

from agents import targets
from agents.writers import fmt_value


def test_text_cells_with_commas_and_quotes_are_quoted() -> None:
    assert fmt_value("better than passive") == "better than passive"
    assert fmt_value('a, "b"') == '"a, ""b"""'
    assert fmt_value(True) == "true" and fmt_value(0.1234567) == "0.123457"


def test_targets_csv_round_trips_through_the_csv_module(tmp_path) -> None:
    special = "rms acc 0.4-10 Hz -86%, CI high -85% (target -60%, CI below -55%)"
    numbers = {k: v for m, _ in targets.NO_WORSE
               for k, v in ((f"{m}_change", -0.5), (f"{m}_change_ci_low", -0.6),
                            (f"{m}_change_ci_high", -0.4), (f"{m}_no_worse", True))}
    numbers.update(stopped=0, stopped_passive=0, passive_episodes=10,
                   terminations_no_worse=True)
    checks = [{"policy": "load_gated", "scenario": "laden_120_kx3ky3_low", "episodes": 10,
               **numbers, "special_target": special, "special_met": True, "all_met": True},
              {"policy": "reference", "scenario": "empty_100_kx3ky3_low", "episodes": 10,
               **numbers, "special_target": "better than passive", "special_met": True,
               "all_met": False}]
    targets.write(checks, tmp_path)
    rows = list(csv.DictReader(open(tmp_path / "targets.csv", newline="")))
    assert [r["special_target"] for r in rows] == [special, "better than passive"]
    assert [r["all_met"] for r in rows] == ["true", "false"]
    assert all(None not in r for r in rows)  # no cell spilled into an extra column
