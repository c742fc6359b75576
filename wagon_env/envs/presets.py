"""Environment presets (``configs/env/*.yaml``): load, merge overrides, validate, normalise.

A preset fixes everything an episode needs: wagon load cases, damper mode, control period,
episode length, the ranges the episode parameters are drawn from, the initial disturbance,
the reward weights and references and the derailment criteria. Every value is checked here,
at construction, so an invalid value raises ``ConfigError`` (a ``ValueError``) naming the
field and the allowed range before any episode starts. SI units throughout.
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Callable, Mapping
from typing import Any

from wagon_env.config import (
    ConfigError,
    KeyTree,
    check_choice,
    check_dotted,
    check_flag,
    check_keys,
    check_range,
    check_tree,
    deep_merge,
    load_yaml,
    set_path,
)
from wagon_env.envs import realism
from wagon_env.envs.layouts import observation_names
from wagon_env.envs.rewards import (
    TERMS,
    WEIGHT_RANGE,
    reward_defaults,
    reward_settings,
    termination_defaults,
    termination_settings,
)
from wagon_env.units import KMH_PER_M_S
from wagon_env.vehicle.params import MAX_SPEED, check_speed

DAMPER_MODES = ("active", "semi-active", "active+passive")
ACTION_BOUNDS = ("clip", "raise")
DISTURBANCES = ("kick", "initial_state", "none")
# kicks and irregularities must start ahead of the leading wheelset (at +a <= 7 m, the
# semi-wheelbase limit of the wagon configs) so that the static equilibrium is on ideal track
MIN_TRACK_FEATURE_START = 10.0  # m
#: load names -> the env preset of that load case (scenario names ``<load>_<km/h>``, the
#: controlled ramps of a scan)
LOAD_PRESETS = {"laden": "laden_120", "empty": "empty_100", "test": "test_100"}
#: ``randomise.speed`` value: run each episode at its route's speed (``track.route.speed``)
ROUTE_SPEED = "route"
#: ``randomise.speed_on_routes``: ``band`` (``randomise.speed`` on every track, checked
#: against each route's speed window) or ``route`` (tracks with a ``route`` or ``generator``
#: block run at their route's speed, the band applies to the tangent tracks: mixed presets)
SPEED_ON_ROUTES = ("band", "route")

DEFAULTS: dict[str, Any] = {
    "name": "custom",
    "description": "",
    "damper_mode": "active",
    "control_period": 0.01,
    "observation": "sensors",
    "action_bounds": "clip",
    "episode": {"duration": 20.0, "distance": None},
    "randomise": {
        "load_case": ["kbps_laden"],
        "speed": 120.0 / KMH_PER_M_S,
        "speed_on_routes": "band",
        "suspension_longitudinal": None,
        "suspension_lateral": None,
        "contact_combination": None,
        "mu": None,
        "track": ["qn2"],
        "track_seed": None,
    },
    "track": {"irregularity_start": 10.0},
    "disturbance": {"kind": "kick", "amplitude": 0.006, "random_sign": False,
                    "position": 20.0, "length": 20.0},
    "wagon_overrides": {},
    "reward": reward_defaults(),  # from the term declarations (envs/rewards.py)
    "termination": termination_defaults(),  # from the declarations (envs/rewards.py)
    # sim-to-real options, all off (envs/realism.py validates the block)
    "realism": copy.deepcopy(realism.DEFAULTS),
}


def _key_tree(node: Mapping[str, Any]) -> KeyTree:
    return {k: _key_tree(v) if isinstance(v, Mapping) and k != "wagon_overrides" else None
            for k, v in node.items()}


#: every key a preset may hold (``wagon_overrides``: dotted wagon-config paths, checked
#: against the wagon schema)
PRESET_TREE: KeyTree = _key_tree(DEFAULTS)


def _unknown(field: str, given: Mapping[str, Any], allowed: Mapping[str, Any]) -> None:
    check_keys("" if field == "preset" else field, given, allowed)


def _check_preset_file(data: Mapping[str, Any], path: Any) -> None:
    """Unknown keys of one preset YAML file (before its ``base`` is merged)."""
    check_tree(data, {**PRESET_TREE, "base": None}, path)


def _interval(field: str, value: Any, lo: float, hi: float, unit: str,
              check: Callable[[Any, str], float] | None = None) -> tuple[float, float]:
    """A scalar (fixed) or a [low, high] pair, both inside [lo, hi] (or passing
    ``check(value, field)``)."""
    if check is None:
        def check(v: Any, f: str) -> float:
            return check_range(f, v, lo, hi, unit)

    if isinstance(value, Mapping):
        _unknown(field, value, {"low": 0, "high": 0})
        value = [value.get("low"), value.get("high")]
    if isinstance(value, list | tuple):
        if len(value) != 2:
            raise ConfigError(f"{field} = {value!r} must be a number or a [low, high] pair")
        a = check(value[0], f"{field}[0]")
        b = check(value[1], f"{field}[1]")
        if a > b:
            raise ConfigError(f"{field} = {value!r}: low must not exceed high")
        return (a, b)
    x = check(value, field)
    return (x, x)


def _names(field: str, value: Any, allow_none: bool = True) -> list[str] | None:
    if value is None:
        if allow_none:
            return None
        raise ConfigError(f"{field} must name at least one entry")
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list | tuple) or not value or not all(
            isinstance(v, str) and v for v in value):
        raise ConfigError(f"{field} = {value!r} must be a name or a non-empty list of names")
    return list(value)


def _seed_range(field: str, value: Any) -> tuple[int, int] | None:
    if value is None:
        return None
    vals = value if isinstance(value, list | tuple) else [value, value]
    if len(vals) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 0
                                 for v in vals):
        raise ConfigError(f"{field} = {value!r} must be null, a non-negative integer or a "
                          "[low, high] pair of them")
    if vals[0] > vals[1]:
        raise ConfigError(f"{field} = {value!r}: low must not exceed high")
    return (int(vals[0]), int(vals[1]))


def _flag(field: str, value: Any) -> bool:
    return check_flag(field, value)


def load_preset(preset: str | os.PathLike | Mapping[str, Any] = "laden_120",
                overrides: Mapping[str, Any] | None = None,
                dotted: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Load a preset (name in ``configs/env``, YAML path or mapping), deep-merge ``overrides``
    (top-level preset keys, e.g. ``{"episode": {"duration": 5.0}}``), apply ``dotted``
    overrides (``{"randomise.speed": 30.0}``) and return the validated, normalised spec."""
    if isinstance(preset, Mapping):
        raw = copy.deepcopy(dict(preset))
        raw.pop("base", None)
    else:
        raw = load_yaml(preset, folder="env", check=_check_preset_file)
    check_tree(raw, PRESET_TREE)
    merged = deep_merge(DEFAULTS, raw)
    over = dict(overrides or {})
    check_tree(over, PRESET_TREE, "environment keyword arguments")
    merged = deep_merge(merged, over)
    for key, value in (dotted or {}).items():
        check_dotted(key, PRESET_TREE)
        set_path(merged, key, value)
    return validate_preset(merged)


def validate_preset(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Check every preset field (ranges, choices, unknown keys); return the normalised spec.

    Fields that depend on the wagon configs (names of load cases, suspension and contact
    cases, dt multiples, mu range) are checked by ``episode.EpisodeFactory``.
    """
    _unknown("preset", cfg, DEFAULTS)
    for key in ("name", "description"):
        if not isinstance(cfg[key], str):
            raise ConfigError(f"{key} = {cfg[key]!r} must be a string")
    out: dict[str, Any] = {"name": cfg["name"], "description": cfg["description"]}
    out["damper_mode"] = check_choice("damper_mode", cfg["damper_mode"], DAMPER_MODES)
    out["control_period"] = check_range("control_period", cfg["control_period"], 1e-3, 1.0, "s")
    out["observation"] = check_choice("observation", cfg["observation"],
                                      observation_names())
    out["action_bounds"] = check_choice("action_bounds", cfg["action_bounds"], ACTION_BOUNDS)

    ep = cfg["episode"]
    _unknown("episode", ep, DEFAULTS["episode"])
    dist = ep.get("distance")
    out["episode"] = {
        "duration": check_range("episode.duration", ep["duration"], 0.0, 3600.0, "s",
                                lo_open=True),
        "distance": None if dist is None else check_range(
            "episode.distance", dist, 0.0, 1.0e5, "m", lo_open=True)}

    rnd = cfg["randomise"]
    _unknown("randomise", rnd, DEFAULTS["randomise"])
    r: dict[str, Any] = {}
    r["load_case"] = _names("randomise.load_case", rnd["load_case"], allow_none=False)
    # "route": each episode runs at its route's speed (track config ``route.speed``, the
    # generator's drawn speed on random routes; checked against the tracks by the factory)
    r["speed"] = (ROUTE_SPEED if rnd["speed"] == ROUTE_SPEED else
                  _interval("randomise.speed", rnd["speed"], 0.0, MAX_SPEED, "m/s", check_speed))
    r["speed_on_routes"] = check_choice("randomise.speed_on_routes", rnd["speed_on_routes"],
                                        SPEED_ON_ROUTES)
    for key in ("suspension_longitudinal", "suspension_lateral", "contact_combination"):
        r[key] = _names(f"randomise.{key}", rnd[key])
    r["mu"] = None if rnd["mu"] is None else _interval("randomise.mu", rnd["mu"], 0.05, 0.8, "-")
    r["track"] = _names("randomise.track", rnd["track"], allow_none=False)
    r["track_seed"] = _seed_range("randomise.track_seed", rnd["track_seed"])
    out["randomise"] = r

    tr = cfg["track"]
    _unknown("track", tr, DEFAULTS["track"])
    out["track"] = {"irregularity_start": check_range(
        "track.irregularity_start", tr["irregularity_start"], MIN_TRACK_FEATURE_START, 1.0e4,
        "m")}

    d = cfg["disturbance"]
    _unknown("disturbance", d, DEFAULTS["disturbance"])
    kind = check_choice("disturbance.kind", d["kind"], DISTURBANCES)
    out["disturbance"] = {
        "kind": kind,
        "amplitude": _interval("disturbance.amplitude", d["amplitude"], 0.0, 0.03, "m"),
        "random_sign": _flag("disturbance.random_sign", d["random_sign"]),
        "position": _interval("disturbance.position", d["position"], MIN_TRACK_FEATURE_START,
                              1.0e4, "m"),
        "length": check_range("disturbance.length", d["length"], 1.0, 500.0, "m"),
    }

    wo = cfg["wagon_overrides"] or {}
    if not isinstance(wo, Mapping):
        raise ConfigError(f"wagon_overrides = {wo!r} must be a mapping of dotted config paths")
    from wagon_env.vehicle.schema import check_override_path

    for key in wo:
        if not isinstance(key, str):
            raise ConfigError(f"wagon_overrides key {key!r} must be a dotted config path")
        check_override_path(key, what="wagon_overrides")
        if key.split(".")[0] == "dampers" and key.split(".")[-1] in ("mode", "passive_base"):
            raise ConfigError(f"wagon_overrides.{key}: set the damper mode with damper_mode "
                              f"(one of {list(DAMPER_MODES)})")
    out["wagon_overrides"] = dict(wo)

    rw = cfg["reward"]
    _unknown("reward", rw, DEFAULTS["reward"])
    weights = rw["weights"]
    _unknown("reward.weights", weights, DEFAULTS["reward"]["weights"])
    weights = {**DEFAULTS["reward"]["weights"], **weights}
    out["reward"] = {"weights": {k: check_range(f"reward.weights.{k}", weights[k], *WEIGHT_RANGE)
                                 for k in TERMS}}
    for st in reward_settings():
        field = f"reward.{st.key}"
        out["reward"][st.key] = (check_choice(field, rw[st.key], st.choices) if st.choices else
                                 check_range(field, rw[st.key], st.low, st.high, st.unit))

    te = cfg["termination"]
    _unknown("termination", te, termination_defaults())
    te = {**termination_defaults(), **te}
    out["termination"] = {st.key: check_range(f"termination.{st.key}", te[st.key], st.low,
                                              st.high, st.unit)
                          for st in termination_settings()}
    # sim-to-real block (one owner: envs/realism.py; its keys are strict with did-you-mean)
    out["realism"] = realism.validate(cfg["realism"], out["observation"])
    if not math.isfinite(out["control_period"]):  # pragma: no cover - check_range covers it
        raise ConfigError("control_period must be finite")
    return out
