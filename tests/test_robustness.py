"""The robustness and safety table (agents/robustness.py), short version."""

from __future__ import annotations

import csv

import pytest

from agents import robustness as rb


def test_conditions_cover_noise_latency_and_every_single_actuator_fault() -> None:
    c = rb.conditions()
    assert c["nominal"] == {}
    assert c["noise_x4"] == {"sensor_noise": 4.0, "sensor_bias": 4.0}
    assert c["latency_20ms"] == {"latency": 0.02}
    faults = [n for n in c if n.startswith("fault_")]
    assert len(faults) == 6 * 3
    assert c["fault_yaw_damper_1_stuck"]["fault"]["actuators"] == [5]


def test_short_robustness_table(tmp_path) -> None:
    rc = rb.main(["--policy", "viscous", "--scenarios", "laden_120_kx3ky3_low",
                  "--conditions", "nominal", "noise_x4", "latency_20ms",
                  "fault_lateral_damper_0_zero", "--episodes", "1", "--duration", "2.3",
                  "--out", str(tmp_path), "--no-progress"])
    assert rc == 0
    with open(tmp_path / "robustness.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["condition"] for r in rows] == ["nominal", "noise_x4", "latency_20ms",
                                             "fault_lateral_damper_0_zero"]
    for r in rows:
        assert float(r["max_Y_over_Q_ci_low"]) <= float(r["max_Y_over_Q"]) <= float(
            r["max_Y_over_Q_ci_high"])
        assert r["exceed"] in ("0/1", "1/1")
    nominal, noisy, late, fault = rows
    # noise reaches the actuators through the viscous law (F = c v of the measured rate)
    assert float(noisy["rms_actuator_force"]) != float(nominal["rms_actuator_force"])
    assert float(late["rms_actuator_force"]) != float(nominal["rms_actuator_force"])
    # one of six actuators without force after 2 s: less force overall
    assert float(fault["rms_actuator_force"]) < float(nominal["rms_actuator_force"])
    assert "p99 ΣY / Prud'homme limit" in (tmp_path / "robustness.md").read_text()
    with pytest.raises(SystemExit, match="unknown"):
        rb.main(["--conditions", "melted", "--policy", "viscous"])


def _row(policy, scenario, lo, hi):
    r = {"policy": policy, "scenario": scenario}
    for m in rb.NO_WORSE:
        r.update({m: (lo + hi) / 2, f"{m}_ci_low": lo, f"{m}_ci_high": hi})
    return r


def test_compare_marks_rows_whose_interval_lies_wholly_above_passive() -> None:
    rows = [_row("passive", "s", 1.0, 2.0), _row("p", "s", 1.5, 2.5),  # overlap: not worse
            _row("p", "s", 2.01, 3.0)]
    rows[2]["max_Y_over_Q_ci_low"] = 0.5  # only two quantities wholly above passive
    out = rb.compare(rows)
    assert [r["worse"] for r in out] == ["-", "-", "rms_carbody_lat_acc;p99_sumY"]
    assert rb.worse_rows(out) == [out[2]]
    with pytest.raises(KeyError, match="no passive row for scenario 'other'"):
        rb.compare([_row("p", "other", 1.0, 2.0)])


def test_versus_passive_adds_the_baseline_on_the_same_seeds(tmp_path) -> None:
    rc = rb.main(["--policy", "viscous", "--scenarios", "laden_120_kx3ky3_low",
                  "--conditions", "nominal", "--episodes", "1", "--duration", "2.3",
                  "--out", str(tmp_path), "--no-progress", "--versus-passive"])
    assert rc == 0
    with open(tmp_path / "robustness.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["policy"], r["condition"]) for r in rows] == [
        ("passive", rb.PASSIVE_CONDITION), ("viscous", "nominal")]
    assert float(rows[0]["rms_actuator_force"]) == 0.0  # the wagon without dampers
    assert set(rows[1]["worse"].split(";")) <= {*rb.NO_WORSE, rb.NOT_WORSE}
    assert "rows no worse than passive" in (tmp_path / "robustness.md").read_text()
