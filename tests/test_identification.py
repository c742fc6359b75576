"""Identification study (issue 23): declaration, sample, scoring rule and the held-out
measures on synthetic ramps (no long simulation)."""

import math
import subprocess

import numpy as np
import pytest
from synthetic_ramps import ramp

from wagon_env.analysis import identification as ident
from wagon_env.analysis import identification_ramps as ir


@pytest.fixture(scope="module")
def decl():
    return ident.load_declaration()


def test_the_declaration_was_committed_before_the_study_code():
    """git history: the calibration set is declared in a commit that precedes the study."""
    log = subprocess.run(["git", "log", "--format=%H", "--reverse", "--",
                          "configs/identification/calibration.yaml"], capture_output=True,
                         text=True, check=False)
    code = subprocess.run(["git", "log", "--format=%H", "--reverse", "--",
                           "wagon_env/analysis/identification.py"], capture_output=True,
                          text=True, check=False)
    if log.returncode or not log.stdout.strip() or not code.stdout.strip():
        pytest.skip("no git history here")
    order = subprocess.run(["git", "merge-base", "--is-ancestor", log.stdout.split()[0],
                            code.stdout.split()[0]], check=False)
    assert order.returncode == 0


def test_declaration_holds_the_suggested_calibration_set(decl):
    ids = {s.id for s in decl.calibration}
    assert {"table4_kx_k1", "secant_stiffness", "yaw_eigenfrequency", "vlin_empty"} <= ids
    assert decl.statement("table4_kx_k1").value == pytest.approx(7.67 + 5.51)
    assert decl.statement("secant_stiffness").amplitude == pytest.approx(4.5e-3)
    held = {h["id"] for h in decl.held_out}
    assert not ids & held  # a statement is calibration or held-out, never both


def test_sample_is_deterministic_and_inside_the_declared_ranges(decl):
    a, b = ident.sample_points(decl), ident.sample_points(decl)
    assert a == b and len(a) == decl.points
    for r in decl.ranges:
        x = np.array([p[r.name] for p in a])
        assert x.min() >= r.low and x.max() <= r.high
        assert x.max() - x.min() > 0.9 * (r.high - r.low)  # the range is covered
    assert {p["gauge"] for p in a} == set(decl.gauges)


def _row(**kw):
    base = {"index": 0, "kx_k1": 13.18, "ky_k1": 40.0, "kx_k2": 5.51, "ky_k2": 6.5,
            "kx_fd": 0.05, "ky_fd": 0.08, "gauge": 1.435, "vlin_empty_kmh": 100.0,
            "secant_n_per_m": 0.53e6, "yaw_hz": 2.8}
    return {**base, **kw}


def test_a_point_on_every_target_is_consistent_and_one_outside_a_band_is_not(decl):
    assert ident.scored(_row(), decl)["consistent"]
    off = ident.scored(_row(vlin_empty_kmh=115.0), decl)
    assert not off["consistent"] and not off["vlin_empty_ok"]
    assert off["vlin_empty_error"] == pytest.approx(1.5)
    stable = ident.scored(_row(vlin_empty_kmh=math.nan), decl)  # stable to the sweep's end
    assert stable["vlin_empty_error"] == math.inf and not stable["consistent"]


def test_rule_chooses_the_least_squared_error_consistent_point(decl):
    rows = [ident.scored(_row(index=0, vlin_empty_kmh=108.0), decl),
            ident.scored(_row(index=1, vlin_empty_kmh=101.0), decl),
            ident.scored(_row(index=2, vlin_empty_kmh=150.0), decl)]
    c = ident.choose(rows, decl)
    assert c.chosen == 1 and set(c.consistent) == {0, 1}
    none = ident.choose([rows[2]], decl)
    assert none.chosen is None and none.closest == 2


def test_suspension_variant_scales_the_other_cases_with_kx3_and_ky3():
    pt = {"kx_k1": 41.0, "ky_k1": 30.0, "kx_k2": 5.5, "ky_k2": 6.5, "kx_fd": 0.05,
          "ky_fd": 0.07, "gauge": 1.435}
    v = ident.suspension_variant(pt)["link_cases"]
    assert v["kx3"]["k1"] == pytest.approx(41.0) and v["kx5"]["k1"] == pytest.approx(75.0)
    assert v["ky3"]["k1"] == pytest.approx(30.0) and v["ky1"]["k1"] == pytest.approx(20.0)


def test_ramp_sequence_of_the_thesis_is_recognised():
    v = np.arange(160.0, 49.0, -1.0)
    amp = np.where(v >= 120, 7.0, np.where(v >= 73, 4.5, 0.1))
    freq = np.where(v >= 120, 5.5, 2.4)
    r = ramp("x_empty_down", v, amp, freq)
    m = ir.measures({"x_empty_down": r}, "x", 1.435, 100.0)
    assert m["ramp160_sequence"] and m["down_sequence"] == "flange > carbody > none"
    assert m["vnlin_empty"] == pytest.approx(73.0)
    assert m["flange_lower_end"] == pytest.approx(120.0)
    only_flange = ramp("y_empty_down", v, np.where(v >= 126, 7.0, 0.1), 5.5)
    m2 = ir.measures({"y_empty_down": only_flange}, "y", 1.435, math.inf)
    assert not m2["ramp160_sequence"]
    bands = {"vnlin_empty": (65.0, 81.0), "flange_lower_end": (112.0, 128.0)}
    assert ir.verdicts(m, bands)["vnlin_empty"] and not ir.verdicts(m2, bands)["vnlin_empty"]


def test_a_small_consistent_set_is_filled_with_named_near_misses(decl):
    from wagon_env.analysis.identification_heldout import pick_points

    rows = [ident.scored(_row(index=0, vlin_empty_kmh=101.0), decl),
            ident.scored(_row(index=1, vlin_empty_kmh=130.0), decl),
            ident.scored(_row(index=2, vlin_empty_kmh=115.0), decl),
            ident.scored(_row(index=3, vlin_empty_kmh=200.0), decl)]
    picked, how = pick_points(rows, ident.choose(rows, decl), 3)
    assert picked == [0, 2, 1]
    assert "NOT members" in how


def test_window_bounds_hold_a_speed_read_back_from_the_csv_cache():
    """130 km/h saved as 36.1111 m/s reads back as 129.99996 km/h: still in 130-160."""
    from wagon_env.analysis.validation.helpers import select

    r = ramp("x", [129.99996, 145.0, 160.00004], 7.0, 5.5)
    assert select(r, "flange", 130.0, 160.0).all()


def test_identify_resumes_from_its_store_and_keeps_every_row(tmp_path):
    """Two short runs into one folder: the second scores nothing again; the store keeps the
    rows (wagon_env.store) and --heldout reads them back."""
    from wagon_env.analysis.identification_heldout import read_all
    from wagon_env.cli import main

    out = tmp_path / "id"
    assert main(["identify", "--out", str(out), "--points", "2", "--chunk", "1",
                 "--workers", "1", "--no-progress"]) == 0
    first = (out / "identify.csv").read_text()
    assert main(["identify", "--out", str(out), "--points", "2", "--workers", "1",
                 "--no-progress"]) == 0
    assert (out / "identify.csv").read_text() == first
    rows = read_all(out / "identify.csv", ident.load_declaration())
    assert [r["index"] for r in rows] == [0, 1]
    assert all(math.isfinite(r["secant_n_per_m"]) for r in rows)


def test_the_identification_declaration_is_no_model_input(tmp_path, monkeypatch):
    """Editing configs/identification/*.yaml (documents) keeps every cached ramp valid;
    editing a wagon config does not."""
    from wagon_env.analysis.limit_cycle import model_fingerprint

    (tmp_path / "identification").mkdir()
    (tmp_path / "wagons").mkdir()
    doc, wagon = tmp_path / "identification" / "x.yaml", tmp_path / "wagons" / "w.yaml"
    doc.write_text("a: 1\n")
    wagon.write_text("b: 1\n")
    monkeypatch.setenv("WAGON_ENV_CONFIGS", str(tmp_path))
    fp = model_fingerprint()
    doc.write_text("a: 2\n")
    assert model_fingerprint() == fp
    wagon.write_text("b: 2\n")
    assert model_fingerprint() != fp


def test_the_refinement_was_declared_before_its_code():
    """git history: refinement.yaml (rule + the two modal held-out measures) is committed
    before the refinement code (``refinement_box``) exists."""
    decl_log = subprocess.run(["git", "log", "--format=%H", "--reverse", "--",
                               "configs/identification/refinement.yaml"],
                              capture_output=True, text=True, check=False)
    code = subprocess.run(["git", "log", "--format=%H", "--reverse", "-S", "def refinement_box",
                           "--", "wagon_env/analysis/identification.py"],
                          capture_output=True, text=True, check=False)
    if decl_log.returncode or not decl_log.stdout.strip() or not code.stdout.strip():
        pytest.skip("no git history here")
    first_decl, first_code = decl_log.stdout.split()[0], code.stdout.split()[0]
    assert first_decl != first_code
    assert subprocess.run(["git", "merge-base", "--is-ancestor", first_decl, first_code],
                          check=False).returncode == 0


def test_refinement_box_spans_the_near_points_widened_and_clipped(decl):
    ref = ident.load_refinement()
    near = [{**_row(index=0, gauge=1.433), "kx_k1": 7.0, "ky_k1": 30.0, "worst_error": 1.0},
            {**_row(index=1, gauge=1.433), "kx_k1": 9.0, "ky_k1": 40.0, "worst_error": 1.9}]
    far = {**_row(index=2), "kx_k1": 100.0, "gauge": 1.437, "worst_error": 5.0}
    ranges, gauges, idx = ident.refinement_box([*near, far], decl, ref)
    box = {r.name: r for r in ranges}
    assert idx == [0, 1] and gauges == (1.433,)
    k1 = decl.ranges[0]
    pad = ref.widen * math.log(k1.high / k1.low)
    assert box["kx_k1"].low == pytest.approx(max(k1.low, 7.0 * math.exp(-pad)))
    assert box["kx_k1"].high == pytest.approx(9.0 * math.exp(pad))
    assert box["ky_k1"].low < 30.0 and box["ky_k1"].high > 40.0
    for r, d in zip(ranges, decl.ranges, strict=True):  # never outside the declared space
        assert d.low <= r.low < r.high <= d.high
    pts = ident.sobol_points(ranges, gauges, 16, ref.seed)
    assert all(box["kx_k1"].low <= p["kx_k1"] <= box["kx_k1"].high for p in pts)
    assert {p["gauge"] for p in pts} == {1.433}
    with pytest.raises(ValueError, match="nothing to refine"):
        ident.refinement_box([far], decl, ref)


def test_the_refinement_keeps_every_calibration_band(decl):
    """The refinement declaration changes the sample, never a band: it holds no
    calibration entry, and its held-out entries replace the loose ones by id."""
    from wagon_env.yaml_load import read_yaml

    raw = read_yaml(ident.load_refinement().path)
    assert "calibration" not in raw
    merged = ir.merged_held_out(decl.held_out, ident.load_refinement().held_out)
    by = {h["id"]: h for h in merged}
    assert by["lower_sway_73_78"]["band"] == [80.0, 100.0]
    assert ir.held_out_bands(merged)["rigid_in_phase"] == ((0.0, 45.0), (90.0, 180.0))
    assert len(merged) == len(decl.held_out)


def _phased(speeds, y2, yc, psi, phi, attractor="carbody"):
    """A synthetic ramp whose first harmonics are the complex amplitudes given (leading
    wheelset 4 mm, phase 0)."""
    r = ramp("x", speeds, 4.0, 2.3)
    n = len(r)

    def put(amp, ph, z):
        r.phases[amp] = np.full(n, abs(z))
        if ph:
            r.phases[ph] = np.full(n, np.angle(z))
    r.phases["ws_h1"] = np.full(n, 4e-3)
    put("ws_h1_trailing", "ws_phase_trailing", y2)
    put("cb_y_h1", "cb_y_phase", yc)
    put("cb_yaw_h1", "cb_yaw_phase", psi)
    put("cb_roll_h1", "cb_roll_phase", phi)
    r.attractor = [attractor] * n
    return r


def test_lower_sway_needs_sway_over_yaw_a_roll_centre_above_the_cog_and_phase():
    a = 2.25
    speeds = [73.0, 74.0, 75.0, 78.0, 90.0]
    # lateral 3 mm in phase with the wheelsets, roll in phase with it: the displacement
    # y_c - z phi vanishes at z = 3e-3 / 1e-3 = 3 m above the CoG
    low = _phased(speeds, 4e-3, 3e-3, 0.1e-3, 1e-3)
    m = ir.sway_modes(low, a)
    assert m["z_rc"] == pytest.approx(3.0) and list(m["mode"]) == ["lower sway"] * 5
    assert ir.lower_sway_share(low, a) == 100.0
    upper = _phased(speeds, 4e-3, 3e-3, 0.1e-3, -1e-3)  # roll against: centre 3 m below
    assert set(ir.sway_modes(upper, a)["mode"]) == {"upper sway"}
    assert ir.lower_sway_share(upper, a) == 0.0
    yaw = _phased(speeds, -4e-3, 0.5e-3, 1e-3, 1e-3)  # a |psi| = 2.25 mm > 0.5 mm
    assert set(ir.sway_modes(yaw, a)["mode"]) == {"yaw"}
    quiet = _phased(speeds, 4e-3, 3e-3, 0.1e-3, 1e-3, attractor="none")
    assert math.isnan(ir.lower_sway_share(quiet, a))


def test_wheelset_phase_is_the_median_over_the_oscillating_speeds():
    r = _phased([100.0, 110.0, 120.0], 4e-3 * np.exp(2.5j), 1e-3, 1e-3, 1e-3)
    assert ir.wheelset_phase_deg(r) == pytest.approx(np.degrees(2.5))
    r.attractor = ["none"] * 3
    assert math.isnan(ir.wheelset_phase_deg(r))
    bands = {"rigid_in_phase": ((0.0, 45.0), (90.0, 180.0))}
    assert ir.verdicts({"rigid_in_phase": (20.0, 150.0)}, bands)["rigid_in_phase"]
    assert not ir.verdicts({"rigid_in_phase": (20.0, 60.0)}, bands)["rigid_in_phase"]
    assert not ir.verdicts({"rigid_in_phase": (math.nan, 150.0)}, bands)["rigid_in_phase"]


def test_harmonic_recovers_amplitude_and_phase_of_a_window_of_non_whole_periods():
    from wagon_env.analysis.signals import harmonic

    fs, f = 200.0, 2.37
    t = np.arange(int(3.3 * fs)) / fs
    x = 0.004 * np.cos(2 * np.pi * f * t + 0.7) + 0.001
    h = harmonic(x, fs, f)
    assert abs(h) == pytest.approx(0.004, rel=1e-9) and np.angle(h) == pytest.approx(0.7)
    assert math.isnan(abs(harmonic(x, fs, math.nan)))


def test_ramp_csv_keeps_the_phases_and_reads_older_files_as_nan():
    from wagon_env.analysis.limit_cycle import PHASES, RampResult

    r = _phased([80.0, 90.0], 4e-3 * np.exp(0.3j), 1e-3, 1e-3, 1e-3)
    back = RampResult.from_csv(r.to_csv())
    assert np.allclose(back.phases["ws_phase_trailing"], 0.3, atol=1e-5)
    old = "\n".join(line for line in r.to_csv().splitlines())
    head, *rest = [x for x in old.splitlines() if not x.startswith("#")]
    cols = head.split(",")
    keep = [i for i, c in enumerate(cols) if not c.endswith(("_deg", "_mrad", "h1_mm",
                                                             "h1_trailing_mm"))]
    lines = [",".join(c for i, c in enumerate(row.split(",")) if i in keep)
             for row in [head, *rest]]
    older = RampResult.from_csv("\n".join(lines))
    assert set(older.phases) == set(PHASES)
    assert all(np.isnan(v).all() for v in older.phases.values())
