"""Routes (issue 18): shipped route configs, joint continuity of the geometry, the seeded
generator (determinism, cant-deficiency / excess / cant-rate limits), strict validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wagon_env.config import ConfigError, load_yaml
from wagon_env.track import routes
from wagon_env.track.design import GRAVITY, TRACK_BASE
from wagon_env.track.track import OUT_KAPPA, OUT_PHI, build_track

SHIPPED = ("route_mainline", "route_small_radius")


def _joints(track) -> list[float]:
    s, out = track.spec["s0"], []
    for sec in track.spec["sections"][:-1]:
        s += sec.length
        out.append(s)
    return out


def _check_route(track) -> None:
    """Every joint: curvature, cant angle continuous in the packed track; section ends
    meet; heading and chord of each section match the closed forms."""
    secs = track.spec["sections"]
    for a, b in zip(secs[:-1], secs[1:], strict=True):
        assert b.kappa0 == pytest.approx(a.kappa1, abs=1e-15)
        assert b.cant0 == pytest.approx(a.cant1, abs=1e-15)
    eps = 1e-6
    for sj in _joints(track):
        left, right = track.at(sj - eps), track.at(sj + eps)
        # a curvature jump would be >= 1/3000 1/m; the slopes give < 1e-10 over 2 eps
        assert abs(right[OUT_KAPPA] - left[OUT_KAPPA]) < 1e-9, sj
        assert abs(right[OUT_PHI] - left[OUT_PHI]) < 1e-8, sj
    pv = routes.plan_view(track.s, track.design.kappa)
    steps = np.hypot(np.diff(pv.x), np.diff(pv.y))
    np.testing.assert_allclose(steps, track.ds, rtol=1e-9)  # no jump in position
    s = track.spec["s0"]
    for sec in secs:
        i0, i1 = round((s - track.s[0]) / track.ds), round((s + sec.length - track.s[0])
                                                           / track.ds)
        turn = sec.length * 0.5 * (sec.kappa0 + sec.kappa1)
        assert pv.heading[i1] - pv.heading[i0] == pytest.approx(turn, abs=1e-9)
        if sec.kind == "curve":  # chord of a circular arc: 2 R sin(L / 2R)
            r = 1.0 / abs(sec.kappa1)
            chord = math.hypot(pv.x[i1] - pv.x[i0], pv.y[i1] - pv.y[i0])
            assert chord == pytest.approx(2 * r * math.sin(sec.length / (2 * r)), abs=1e-4)
        s += sec.length


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_routes_are_continuous_and_inside_the_limits(name: str) -> None:
    track = build_track(name)
    _check_route(track)
    route = track.route
    lo, hi = route.speed_window
    assert route.speed is not None and lo <= route.speed <= hi
    for sec in track.spec["sections"]:
        if sec.kind == "curve":
            r = abs(1.0 / sec.kappa1)
            assert routes.RADIUS_RANGE[0] <= r <= routes.RADIUS_RANGE[1]
            assert abs(sec.cant1) <= routes.CANT_MAX
            deficiency = TRACK_BASE * route.speed**2 / (GRAVITY * r) - abs(sec.cant1)
            assert deficiency <= route.limits.cant_deficiency
        if sec.kind == "transition":
            grad = abs(sec.cant1 - sec.cant0) / sec.length
            assert grad <= routes.CANT_GRADIENT_LIMIT
            assert route.speed * grad <= route.limits.cant_rate
    assert track.irregularities is not None


def test_shipped_routes_curve_both_ways() -> None:
    signs = {np.sign(sec.kappa1) for n in SHIPPED for sec in build_track(n).spec["sections"]
             if sec.kind == "curve"}
    assert signs == {-1.0, 1.0}


def test_a_curvature_jump_is_seen_by_the_joint_check() -> None:
    """Control: a curve straight after a tangent (allowed by parse_sections) fails."""
    raw = {"design": {"sections": [{"kind": "tangent", "length": 50.0},
                                   {"kind": "curve", "length": 60.0, "radius": 500.0}]}}
    with pytest.raises(AssertionError):
        _check_route(build_track(raw))


def test_permissible_and_minimum_speed() -> None:
    # R400, 150 mm, I 130 mm: sqrt(9.81 * 400 * 0.28 / 1.5) = 27.06 m/s (97.4 km/h)
    assert routes.permissible_speed(-400.0, 0.150) == pytest.approx(27.064, abs=1e-3)
    # the thesis case: 92 km/h on R400/150 mm is 100 mm deficiency, inside 130 mm
    assert routes.permissible_speed(400.0, 0.150, 0.0997) == pytest.approx(92 / 3.6, rel=1e-3)
    assert routes.minimum_speed(400.0, 0.150) == pytest.approx(
        math.sqrt(9.81 * 400 * 0.040 / 1.5))
    assert routes.minimum_speed(400.0, 0.100) == 0.0


def test_speed_limit_profile_follows_the_sections() -> None:
    track = build_track("route_small_radius")
    secs = track.spec["sections"]
    limits = routes.RouteLimits(line_speed=40.0)  # above every curve's limit
    v = routes.speed_limit_profile(secs, track.s, limits)
    r300 = next(sec for sec in secs if sec.kind == "curve" and sec.kappa1 < 0)
    v300 = routes.permissible_speed(1 / r300.kappa1, r300.cant1)  # 23.4 m/s (84 km/h)
    assert v300 == pytest.approx(23.43, abs=0.01)
    assert v.min() == pytest.approx(v300, rel=1e-12)
    i300 = np.flatnonzero(v == v.min())  # the R300 curve and its transitions (cant rate)
    assert track.design.kappa[i300].min() == pytest.approx(r300.kappa1)
    assert v[0] == 40.0 and v[-1] == 40.0


def _curves(sections):
    return [s for s in sections if s["kind"] == "curve"]


@pytest.mark.parametrize("seed", range(12))
def test_generator_respects_the_limits(seed: int) -> None:
    spec = routes.parse_generator(load_yaml("route_random", folder="tracks")["generator"])
    entries, v = routes.generate_route(spec, seed)
    assert spec.speed[0] <= v <= spec.speed[1]
    assert sum(e["length"] for e in entries) >= spec.length
    assert entries[0]["kind"] == entries[-1]["kind"] == "tangent"
    lim = spec.limits
    for e in entries:
        assert e["length"] / 0.25 == pytest.approx(round(e["length"] / 0.25))
    for c in _curves(entries):
        r, h = abs(c["radius"]), c["cant"]
        assert spec.radius[0] <= r <= spec.radius[1] and 0.0 <= h <= spec.cant_max
        hb = TRACK_BASE * v * v / (GRAVITY * r)
        assert hb - h <= lim.cant_deficiency + 1e-12  # v <= sqrt(g R (h + I) / b)
        assert h - hb <= lim.cant_excess + 1e-12
        assert v <= routes.permissible_speed(r, h, lim.cant_deficiency) + 1e-9
    for e in entries:
        if e["kind"] == "transition" and e.get("cant"):
            assert e["cant"] / e["length"] <= spec.cant_gradient + 1e-12
            assert v * e["cant"] / e["length"] <= lim.cant_rate + 1e-12
    track = build_track("route_random", seed=seed)
    lo, hi = track.route.speed_window
    assert lo <= track.route.speed <= hi
    _check_route(track)


def test_generator_is_deterministic_per_seed() -> None:
    a, b, c = (build_track("route_random", seed=s) for s in (7, 7, 8))
    assert a.spec["sections"] == b.spec["sections"] and a.route.speed == b.route.speed
    np.testing.assert_array_equal(a.array, b.array)
    assert a.spec["sections"] != c.spec["sections"]
    # the config's own seed is used without an override
    d = build_track("route_random")
    e = build_track("route_random", seed=load_yaml("route_random", "tracks")["generator"]["seed"])
    np.testing.assert_array_equal(d.array, e.array)


def test_generator_directions() -> None:
    raw = load_yaml("route_random", folder="tracks")["generator"]
    both = set()
    for seed in range(6):
        entries, _ = routes.generate_route(routes.parse_generator(raw), seed)
        both |= {np.sign(c["radius"]) for c in _curves(entries)}
    assert both == {-1.0, 1.0}
    right = routes.parse_generator({**raw, "direction": "right"})
    entries, _ = routes.generate_route(right, 3)
    assert all(c["radius"] < 0 for c in _curves(entries))


@pytest.mark.parametrize("patch, words", [
    ({"generator": {"radious": [300, 900]}}, ["generator", "'radious'",
                                                    "did you mean 'generator.radius'"]),
    ({"generator": {"radius": [200, 900]}}, ["generator.radius[0]", "200", "[300, 3000]"]),
    ({"generator": {"radius": [900, 500]}}, ["generator.radius", "min 900 > max 500"]),
    ({"generator": {"speed": [10.0, 27.7], "radius": [300, 400]}}, ["generator.speed",
                                                                     "v_max"]),
    ({"generator": {"direction": "up"}}, ["generator.direction", "'up'"]),
    ({"generator": {"seed": -1}}, ["generator.seed"]),
    ({"generator": {"cant_max": 0.2}}, ["generator.cant_max", "0.2"]),
])
def test_generator_config_errors(patch, words) -> None:
    raw = load_yaml("route_random", folder="tracks")
    raw["generator"] = {**raw["generator"], **patch["generator"]}
    with pytest.raises(ConfigError) as err:
        build_track(raw)
    for w in words:
        assert w in str(err.value)


@pytest.mark.parametrize("route, words", [
    ({"speed": 30.0}, ["route.speed", "30", "m/s"]),
    ({"cant_deficency_limit": 0.1}, ["route", "'cant_deficency_limit'",
                                     "did you mean 'route.cant_deficiency_limit'"]),
    ({"cant_deficiency_limit": 0.2}, ["route.cant_deficiency_limit", "[0, 0.15] m"]),
    ({"line_speed": "fast"}, ["route.line_speed", "'fast'", "not a number"]),
])
def test_route_block_errors(route, words) -> None:
    raw = load_yaml("route_small_radius", folder="tracks")
    raw["route"] = {**raw["route"], **route}
    with pytest.raises(ConfigError) as err:
        build_track(raw)
    for w in words:
        assert w in str(err.value)


def test_design_and_generator_together_is_an_error() -> None:
    raw = load_yaml("route_random", folder="tracks")
    raw["design"] = {"sections": [{"kind": "tangent", "length": 100.0}]}
    with pytest.raises(ConfigError, match="either 'design' or 'generator'"):
        build_track(raw)


def test_plot_route_writes_a_png(tmp_path) -> None:
    from wagon_env.track.plot import plot_route

    out = plot_route(build_track("route_random", seed=1), tmp_path / "r.png")
    assert out.stat().st_size > 20_000


def test_simulator_runs_on_a_route() -> None:
    """A route config is an ordinary track config for the Simulator (``simulate --track``)."""
    from wagon_env.sim.simulator import Simulator

    sim = Simulator("kbps_laden", speed=80 / 3.6, track="route_small_radius", track_seed=2)
    sim.reset()
    res = sim.run(0.5)
    assert np.isfinite(res.data).all() and res["distance"][-1] == pytest.approx(
        0.5 * 80 / 3.6, abs=0.2)
    assert res.meta["track"] == "route_small_radius" and res.meta["track_seed"] == 2
    # irregularities start ahead of the leading wheelset: no impact from the static start
    assert res["Q"].max() < 1.2 * sim.static_outputs()["Q"].max()


def test_zones_of_the_small_radius_route() -> None:
    track = build_track("route_small_radius")  # R450 at 250-500 m, R300 at 800-1100 m
    z = routes.section_zones(track.spec["sections"], np.array([0.0, 200.0, 300.0, 900.0,
                                                               1200.0, 5000.0]))
    assert list(z) == ["tangent", "transition", "small_radius", "very_small_radius",
                       "transition", "tangent"]
    assert routes.curve_zone(-600.0) == "large_radius"
    assert routes.curve_zone(599.9) == "small_radius"
    assert routes.curve_zone(250.0) == "very_small_radius"
    assert routes.curve_zone(200.0) == "below_zones"
