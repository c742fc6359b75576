"""Zone evaluation and the stability-vs-curving trade-off (issue 18 items 3, 4): the zone of
each sample, the zone metrics on synthetic episodes, a zone episode on a route, the
trade-off's settings and its CSV / PNG."""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np
import pytest

from agents import tradeoff as T
from agents.controllers import PassivePolicy
from agents.episodes import leading_zones, run_zone_episode
from agents.metrics import ZONE_METRICS, zone_metrics
from agents.policy_specs import make_policy
from wagon_env.envs import ENV_ID
from wagon_env.track.track import build_track

ROOT = Path(__file__).resolve().parents[1]


def test_leading_zones_classify_the_small_radius_route() -> None:
    track = build_track("route_small_radius")  # tangent 150, tr 100, R450 250, tr 100, ...
    zones = leading_zones(track, np.array([100.0, 146.0, 300.0, 560.0, 640.0, 900.0, 1300.0]), 4.5)
    assert list(zones) == ["tangent", "transition", "small_radius", "transition", "tangent",
                           "very_small_radius", "tangent"]


def test_zone_metrics_pool_only_the_zone_samples() -> None:
    n = 2000
    rng = np.random.default_rng(0)
    ep = {"zone": np.array(["tangent"] * n + ["small_radius"] * n, dtype=object),
          "guiding_force": np.r_[np.full(n, 5e3), 40e3 + 1e3 * rng.standard_normal(n)],
          "sum_y_lead": np.r_[np.zeros(n), np.full(n, 20e3)],
          "y_over_q": np.r_[np.full(n, 0.05), np.linspace(0.2, 0.4, n)],
          "acc": np.r_[np.full(n, 0.3), np.full(n, 0.5)],
          "wear_lead_outer": np.r_[np.full(n, 2.0), np.full(n, 100.0)]}
    m = zone_metrics([ep, ep], "small_radius")
    assert set(m) == {k for k, _ in ZONE_METRICS}
    assert m["zone_samples"] == 2 * n
    assert m["qst_Y"] == pytest.approx(40e3, rel=0.01)
    assert 42e3 < m["max_Y"] < 45e3  # 99.85 % of N(40 kN, 1 kN): about +3 sigma
    assert m["qst_sumY"] == pytest.approx(20e3)
    assert m["qst_Y_over_Q"] == pytest.approx(0.3, rel=1e-3)
    assert m["max_Y_over_Q"] == pytest.approx(0.4, abs=1e-3)
    assert m["rms_carbody_acc"] == pytest.approx(0.5) and m["mean_Tgamma"] == pytest.approx(100)
    empty = zone_metrics([ep], "very_small_radius")
    assert empty["zone_samples"] == 0 and np.isnan(empty["mean_Tgamma"])


def test_zone_episode_wears_more_in_the_r450_curve_than_on_tangent() -> None:
    env = gymnasium.make(ENV_ID, preset="route_small_radius", episode={"distance": 430.0},
                         disturbance={"kind": "none"})
    ep = run_zone_episode(env, PassivePolicy(), 0, {"load_case": "kbps_laden",
                                                     "track_seed": 5})
    env.close()
    zones = ep["zone"]
    assert {"tangent", "transition", "small_radius"} <= set(zones)
    curve = zones == "small_radius"
    tangent = zones == "tangent"
    assert ep["wear_lead_outer"][curve].mean() > 2.0 * ep["wear_lead_outer"][tangent].mean()
    assert ep["guiding_force"][curve].mean() > 5e3  # the outer wheel is pushed outward


def test_tradeoff_settings_cover_none_kbps_and_the_sweep_grid() -> None:
    coarse = T.settings(coarse=True)
    names = [s[0] for s in coarse]
    assert names[:2] == ["passive", "kbps"] and len(names) == len(set(names)) == 2 + 8
    full = T.settings(coarse=False)
    assert len(full) == 2 + len(T.C_LATERAL) * len(T.C_YAW) - 1
    assert ("viscous_cl120_cy400", "viscous_cl120_cy400", 120e3, 400e3) in full
    # the spec is a policy the evaluation builds: the same coefficients
    pol = make_policy("viscous_cl120_cy400")
    assert (pol.c_lateral, pol.c_yaw) == (120e3, 400e3)


def _tradeoff_row(policy, kind, cl, cy, v, t):
    return {"policy": policy, "kind": kind, "c_lateral": cl, "c_yaw": cy,
            "critical_speed_kmh": v, "stable_over_ramp": bool(np.isnan(v)),
            "ramp_start_kmh": 220.0, "mean_Tgamma_Nm_m": t, "mean_Tgamma_Nm_m_ci_low": t - 1,
            "mean_Tgamma_Nm_m_ci_high": t + 1, "min_episode_Tgamma_Nm_m": t - 1,
            "max_episode_Tgamma_Nm_m": t + 1, "std_Tgamma_Nm_m": 5.0,
            "mean_guiding_force_kN": 10.0, "curve_samples": 100, "curve_episodes": 2,
            "curve_stops": 0}


def test_tradeoff_writes_csv_with_a_policy_column_and_a_png(tmp_path) -> None:
    rows = [_tradeoff_row(*r) for r in (("passive", "passive", 0.0, 0.0, 100.0, 50.0),
                                        ("viscous_cl10_cy30", "passive", 1e4, 3e4, 120.0, 60.0),
                                        ("viscous_cl0_cy30", "passive", 0.0, 3e4, 90.0, 70.0),
                                        ("lqr", "active", np.nan, np.nan, np.nan, 55.0))]
    paths = T.write(rows, tmp_path, "test note")
    text = (tmp_path / "tradeoff.csv").read_text().splitlines()
    assert text[0] == "# test note" and text[1].split(",")[0] == "policy"
    assert [line.split(",")[0] for line in text[2:]] == ["passive", "viscous_cl10_cy30",
                                                         "viscous_cl0_cy30", "lqr"]
    assert text[-1].split(",")[4:6] == ["nan", "true"]  # above the ramp, said so
    assert (tmp_path / "tradeoff.png").stat().st_size > 1000 and len(paths) == 3
    md = (tmp_path / "tradeoff.md").read_text()
    assert "> 220 (stable to top)" in md and "| viscous_cl0_cy30 |" in md
    # the front: passive and cl10/cy30 (each better on one axis); cl0/cy30 is beaten by both
    assert [r["policy"] for r in T.passive_front(rows)] == ["passive", "viscous_cl10_cy30"]


def test_tradeoff_rows_take_the_lower_critical_speed_of_the_seeds_and_pool_the_curves():
    ramps = [{"critical_speed": 100 / 3.6, "stable_to_top": False, "ramp_top": 220 / 3.6},
             {"critical_speed": 90 / 3.6, "stable_to_top": False, "ramp_top": 220 / 3.6}]
    curves = [{"small_radius": {"zone_samples": 10.0, "mean_Tgamma": t, "std_Tgamma": 1.0,
                                "mean_guiding_force": 9e3}} for t in (40.0, 60.0)]
    curves.append({"small_radius": {"zone_samples": 0.0, "mean_Tgamma": float("nan"),
                                    "std_Tgamma": float("nan"),
                                    "mean_guiding_force": float("nan")}})  # stopped before
    row = T.summarise_policy(ramps, curves)
    assert row["critical_speed_kmh"] == pytest.approx(90.0) and not row["stable_over_ramp"]
    assert row["mean_Tgamma_Nm_m"] == pytest.approx(50.0)
    assert row["mean_Tgamma_Nm_m_ci_low"] >= 40.0 and row["mean_Tgamma_Nm_m_ci_high"] <= 60.0
    assert row["curve_episodes"] == 2 and row["curve_stops"] == 1
    assert row["mean_guiding_force_kN"] == pytest.approx(9.0)


def test_zone_table_has_edge_units_cis_and_the_terminations(tmp_path) -> None:
    from agents.zones import ZONE_VALUES, write_zones, zone_rows

    per_zone = {m: 2000.0 if unit == "N" else 0.5 for m, unit in ZONE_METRICS}
    other = {**per_zone, "zone_samples": 0.0}
    results = [{"termination_reason": reason, **{z: dict(other) for z in
                                                 ("tangent", "large_radius",
                                                  "very_small_radius")},
                "small_radius": {**per_zone, "mean_Tgamma": tg}}
               for reason, tg in (("", 2000.0), ("y_over_q", 3000.0))]
    rows = zone_rows("passive", "laden", results)
    small = next(r for r in rows if r["zone"] == "small_radius")
    assert small["episodes"] == 2 and small["zone_samples"] == 2 * per_zone["zone_samples"]
    assert small["mean_Tgamma"] == pytest.approx(2500.0)
    assert small["mean_Tgamma_ci_low"] >= 2000.0 and small["mean_Tgamma_ci_high"] <= 3000.0
    tangent = next(r for r in rows if r["zone"] == "tangent")
    assert tangent["episodes"] == 0 and np.isnan(tangent["qst_Y"])
    assert set(ZONE_VALUES) < set(small)
    csv_path, md_path, *charts = write_zones(rows, tmp_path / "zones.csv")
    assert [c.name for c in charts][:2] == ["zones_laden_mean_Tgamma.png", "zones_laden_max_Y.png"]
    assert all(c.stat().st_size > 1000 for c in charts)
    head, *lines = csv_path.read_text().splitlines()
    values = dict(zip(head.split(","), lines[2].split(",")))
    assert values["zone"] == "small_radius"
    assert values["qst_Y_kN"] == "2" and values["mean_Tgamma_Nm_m"] == "2500"
    assert values["max_Y_over_Q"] == "0.5" and values["terminations"] == "-;y_over_q"
    assert "mean_Tgamma_Nm_m_ci_high" in head
    assert "| passive | laden | small_radius | 2 |" in md_path.read_text()


def test_tradeoff_figure_redraws_from_its_csv(tmp_path) -> None:
    from agents.tradeoff import COLUMNS, plot, read_csv, write

    rows = [{"policy": name, "kind": kind, "c_lateral": cl, "c_yaw": cy,
             "critical_speed_kmh": v, "stable_over_ramp": up, "mean_Tgamma_Nm_m": t,
             "mean_Tgamma_Nm_m_ci_low": t - 1.0, "mean_Tgamma_Nm_m_ci_high": t + 1.0,
             "min_episode_Tgamma_Nm_m": t - 1.0, "max_episode_Tgamma_Nm_m": t + 1.0,
             "std_Tgamma_Nm_m": 1.0, "mean_guiding_force_kN": 9.0, "curve_samples": 10,
             "curve_episodes": 2, "curve_stops": 0, "ramp_start_kmh": 220.0}
            for name, kind, cl, cy, v, up, t in (
                ("passive", "passive", 0.0, 0.0, 100.0, False, 61.6),
                ("viscous_cl120_cy200", "passive", 1.2e5, 2e5, 140.0, False, 67.0),
                ("viscous_cl60_cy30", "passive", 6e4, 3e4, 100.0, False, 70.0),
                ("lqr", "active", float("nan"), float("nan"), float("nan"), True, 44.0),
                ("reference", "active", float("nan"), float("nan"), float("nan"), True, 39.7))]
    write(rows, tmp_path, "agents.tradeoff test grid: ramps 220 (and twin 140) -> 50 km/h")
    back, note = read_csv(tmp_path / "tradeoff.csv")
    assert note.startswith("agents.tradeoff test grid")
    for a, b in zip(rows, back):
        for c in (*COLUMNS, "ramp_start_kmh"):
            assert a[c] == b[c] or (a[c] != a[c] and b[c] != b[c]), c  # nan == nan
    assert plot(back, tmp_path / "again.png", note).stat().st_size > 10_000


def test_ramp_figures_redraw_from_the_committed_ramps_csv(tmp_path) -> None:
    from agents.writers import ramp_figure, ramp_parts_from_csv

    parts = ramp_parts_from_csv(ROOT / "docs" / "results" / "ramps.csv")
    assert "empty_100_kx3ky3_low" in parts
    ramps = parts["empty_100_kx3ky3_low"]
    assert {p["start_kmh"] for p in ramps} == {220.0, 140.0}  # the ramp and its twin
    stopped = [p for p in ramps if not np.isfinite(p["amplitude_m"]).all()]
    assert stopped and all(len(p["stopped"]) == p["speed_kmh"].size for p in ramps)
    assert any(s for p in stopped for s in p["stopped"])  # the stop reason is kept
    png = ramp_figure("empty_100_kx3ky3_low", ramps, tmp_path / "ramps.png")
    assert png.stat().st_size > 10_000


def test_bar_chart_gives_every_policy_its_own_colour(tmp_path, monkeypatch) -> None:
    import matplotlib.colors as mcolors

    import agents.writers as W

    seen = {}

    def capture(fig, path, **kw):
        handles, labels = fig.axes[0].get_legend_handles_labels()
        seen["colours"] = {lab: mcolors.to_hex(h.patches[0].get_facecolor())
                           for h, lab in zip(handles, labels) if hasattr(h, "patches")}
        return path

    monkeypatch.setattr(W, "atomic_savefig", capture)
    rows = [{"policy": f"p{k}", "scenario": s, "rms_carbody_lat_acc": 0.1 * k + 0.05}
            for k in range(13) for s in ("a", "b")]
    W.bar_chart(rows, "rms_carbody_lat_acc", tmp_path / "x.png")
    assert len(seen["colours"]) == 13 and len(set(seen["colours"].values())) == 13
    assert len(set(map(str, W.series_colours(25)))) == 25
