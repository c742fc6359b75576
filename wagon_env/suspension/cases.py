"""Suspension cases from ``configs/suspension.yaml``: validated values and packed arrays."""

from __future__ import annotations

import copy
import functools
import math
from typing import Any

import numpy as np

from ..config import (
    ConfigError,
    KeyTree,
    check_flag,
    check_range,
    check_tree,
    config_path,
    load_yaml,
)
from . import horizontal as H
from .coupling import CP_SIZE, make_params, params_from_characteristics
from .dampers import actuator_params, passive_params
from .elements import contact_mean_radius
from .links import LG_SIZE, link_geometry

CASE_NAMES_X = tuple(f"kx{i}" for i in range(1, 6))
CASE_NAMES_Y = tuple(f"ky{i}" for i in range(1, 6))

_LINK = {"k1": None, "k2": None, "fd": None}
_DAMPER = dict.fromkeys(("c", "k_s", "f_blowoff", "blowoff_ratio", "f_max", "tau", "c_min",
                         "c_max"))
#: every key a suspension file may hold (``"*"``: free case names)
SUSPENSION_TREE: KeyTree = {
    "name": None, "description": None,
    "link_cases": {name: _LINK for name in CASE_NAMES_X + CASE_NAMES_Y},
    "pairings": {"*": None},
    "geometry": dict.fromkeys(("b_l", "spring_length", "link_length", "link_horizontal", "a_al",
                               "h_box", "h_spring", "continuously_variable")),
    "yaw_coupling": dict.fromkeys(("mu_lsa", "contact_a", "contact_b", "pin_diameter", "k_psi")),
    "stops": {"longitudinal": {"play": None, "k": None}, "lateral": {"play": None, "k": None},
              "onset": None},
    "bearing_play": {"play": None, "k": None, "onset": None},
    "vertical": {"default": None,
                 "cases": {"*": dict.fromkeys(("ke", "kf", "friction", "ke2", "knee"))}},
    "dampers": {"lateral": _DAMPER, "yaw": {**_DAMPER, "lever": None}},
}


def _num(cfg: dict[str, Any], key: str, prefix: str, lo: float | None, hi: float | None,
         unit: str = "", lo_open: bool = False) -> float:
    if key not in cfg:
        raise ConfigError(f"{prefix}.{key} is missing")
    return check_range(f"{prefix}.{key}", cfg[key], lo, hi, unit, lo_open)


def _link_case(name: str, raw: Any) -> dict[str, float]:
    pre = f"link_cases.{name}"
    if not isinstance(raw, dict):
        raise ConfigError(f"{pre} must be a mapping with k1, k2, fd")
    k1 = _num(raw, "k1", pre, 0.0, 2000.0, "1/m", lo_open=True)
    k2 = _num(raw, "k2", pre, 0.0, 100.0, "1/m")
    fd = _num(raw, "fd", pre, 0.0, 1.0)
    if k1 < k2:
        raise ConfigError(f"{pre}.k1 = {k1!r} is below {pre}.k2 = {k2!r}; need k1 >= k2 (1/m)")
    return {"k1": k1, "k2": k2, "fd": fd}


def validate_suspension(cfg: dict[str, Any]) -> dict[str, Any]:
    """Validate a raw suspension config (unknown keys rejected); return plain dicts of floats
    (SI)."""
    check_tree(cfg, SUSPENSION_TREE)
    lc = cfg.get("link_cases")
    if not isinstance(lc, dict):
        raise ConfigError("link_cases must be a mapping kx1..kx5, ky1..ky5")
    out: dict[str, Any] = {"link_cases": {}}
    for name in CASE_NAMES_X + CASE_NAMES_Y:
        if name not in lc:
            raise ConfigError(f"link_cases.{name} is missing")
        out["link_cases"][name] = _link_case(name, lc[name])
    pairs = cfg.get("pairings", {})
    out["pairings"] = {}
    for key, val in pairs.items():
        if (not isinstance(val, list | tuple) or len(val) != 2 or val[0] not in CASE_NAMES_X
                or val[1] not in CASE_NAMES_Y):
            raise ConfigError(f"pairings.{key} = {val!r} must be [kxN, kyM]")
        out["pairings"][key] = (val[0], val[1])

    g = cfg.get("geometry", {})
    geo = {
        "b_l": _num(g, "b_l", "geometry", 0.5, 1.5, "m"),
        "spring_length": _num(g, "spring_length", "geometry", 0.5, 2.0, "m"),
        "link_length": _num(g, "link_length", "geometry", 0.1, 0.5, "m", lo_open=True),
        "link_horizontal": _num(g, "link_horizontal", "geometry", 0.0, 0.3, "m"),
        "a_al": _num(g, "a_al", "geometry", 0.0, 1.5, "m"),
        "h_box": _num(g, "h_box", "geometry", 0.0, 1.0, "m"),
        "h_spring": _num(g, "h_spring", "geometry", 0.0, 1.0, "m"),
        "continuously_variable": check_flag("geometry.continuously_variable",
                                            g.get("continuously_variable", False)),
    }
    if geo["link_horizontal"] >= geo["link_length"]:
        raise ConfigError(f"geometry.link_horizontal = {geo['link_horizontal']!r} must be "
                          f"below geometry.link_length = {geo['link_length']!r} m")
    geo["alpha0"] = math.asin(geo["link_horizontal"] / geo["link_length"])
    out["geometry"] = geo

    y = cfg.get("yaw_coupling", {})
    yc = {
        "mu_lsa": _num(y, "mu_lsa", "yaw_coupling", 0.0, 1.0),
        "contact_a": _num(y, "contact_a", "yaw_coupling", 0.0, 0.5, "m", lo_open=True),
        "contact_b": _num(y, "contact_b", "yaw_coupling", 0.0, 0.5, "m", lo_open=True),
        "pin_diameter": _num(y, "pin_diameter", "yaw_coupling", 0.0, 0.2, "m"),
        "k_psi": _num(y, "k_psi", "yaw_coupling", 0.0, 1e9, "Nm/rad", lo_open=True),
    }
    if yc["pin_diameter"] >= min(yc["contact_a"], yc["contact_b"]):
        raise ConfigError(f"yaw_coupling.pin_diameter = {yc['pin_diameter']!r} must be below "
                          "the contact width (m)")
    yc["r"] = contact_mean_radius(yc["contact_a"], yc["contact_b"], yc["pin_diameter"])
    out["yaw_coupling"] = yc

    s = cfg.get("stops", {})
    out["stops"] = {}
    for d in ("longitudinal", "lateral"):
        sd = s.get(d, {})
        out["stops"][d] = {"play": _num(sd, "play", f"stops.{d}", 0.0, 0.1, "m"),
                           "k": _num(sd, "k", f"stops.{d}", 0.0, 1e9, "N/m")}
    out["stops"]["onset"] = _num(s, "onset", "stops", 0.0, 0.02, "m")

    b = cfg.get("bearing_play", {})
    out["bearing_play"] = {"play": _num(b, "play", "bearing_play", 0.0, 0.005, "m"),
                           "k": _num(b, "k", "bearing_play", 0.0, 1e10, "N/m", lo_open=True),
                           "onset": _num(b, "onset", "bearing_play", 0.0, 0.001, "m")}

    v = cfg.get("vertical", {})
    vc = v.get("cases", {})
    if not isinstance(vc, dict) or not vc:
        raise ConfigError("vertical.cases must be a non-empty mapping")
    out["vertical"] = {"cases": {}}
    for name, raw in vc.items():
        pre = f"vertical.cases.{name}"
        case = {"ke": _num(raw, "ke", pre, 0.0, 1e8, "N/m", lo_open=True),
                "kf": _num(raw, "kf", pre, 0.0, 1e9, "N/m"),
                "friction": _num(raw, "friction", pre, 0.0, 0.5)}
        case["ke2"] = _num(raw, "ke2", pre, 0.0, 1e8, "N/m") if "ke2" in raw else case["ke"]
        case["knee"] = _num(raw, "knee", pre, 0.0, 0.5, "m") if "knee" in raw else None
        out["vertical"]["cases"][name] = case
    default = v.get("default", next(iter(vc)))
    if default not in vc:
        raise ConfigError(f"vertical.default = {default!r} is not one of {sorted(vc)}")
    out["vertical"]["default"] = default

    dm = cfg.get("dampers", {})
    out["dampers"] = {}
    for name in ("lateral", "yaw"):
        raw = dm.get(name, {})
        pre = f"dampers.{name}"
        d = {key: _num(raw, key, pre, lo, hi, unit, lo_open=lo_open) for key, lo, hi, unit, lo_open
             in (("c", 0.0, 1e7, "Ns/m", True), ("k_s", 0.0, 1e10, "N/m", True),
                 ("f_blowoff", 0.0, 1e6, "N", False), ("blowoff_ratio", 0.0, 1.0, "", True),
                 ("f_max", 0.0, 1e6, "N", True), ("tau", 0.0, 1.0, "s", True),
                 ("c_min", 0.0, 1e7, "Ns/m", False), ("c_max", 0.0, 1e7, "Ns/m", True))}
        if d["c_min"] > d["c_max"]:
            raise ConfigError(f"{pre}.c_min = {d['c_min']!r} exceeds {pre}.c_max = "
                              f"{d['c_max']!r} Ns/m")
        if name == "yaw":
            d["lever"] = _num(raw, "lever", pre, 0.0, 10.0, "", lo_open=True)
        out["dampers"][name] = d
    return out


def load_suspension_cases(name: str = "suspension") -> dict[str, Any]:
    """Load and validate ``configs/suspension.yaml`` (ValueError naming field/value/range).

    Parsed once per process and name; every call returns a fresh deep copy.
    """
    return copy.deepcopy(_load_suspension_cases(name))


@functools.lru_cache(maxsize=8)
def _load_suspension_cases(name: str) -> dict[str, Any]:
    path = config_path(name, folder="suspension")
    raw = load_yaml(name, folder="suspension",
                    check=lambda data, p: check_tree(data, {**SUSPENSION_TREE, "base": None}, p))
    try:
        return validate_suspension(raw)
    except ConfigError as exc:
        raise ConfigError(f"{path}: {exc}") from None


# --- packing into numba arrays -----------------------------------------------------------------
def wheelset_params(cfg: dict[str, Any], kx: str = "kx3", ky: str = "ky3", *,
                    previous_model: bool = False, mu_lsa: float | None = None,
                    a_al: float | None = None, variable: bool | None = None,
                    bearing_play: float | None = None) -> np.ndarray:
    """Parameter array (HP_SIZE) of one wheelset's horizontal suspension.

    ``previous_model`` (sec. 3.1.9) sets a_al = 0 and mu_lsa = 0.
    """
    lc = cfg["link_cases"]
    for field, val, names in (("kx", kx, CASE_NAMES_X), ("ky", ky, CASE_NAMES_Y)):
        if val not in names:
            raise ConfigError(f"{field} = {val!r} is not allowed; choose one of {list(names)}")
    geo = cfg["geometry"]
    yc = cfg["yaw_coupling"]
    st = cfg["stops"]
    bp = cfg["bearing_play"]
    p = np.zeros(H.HP_SIZE)
    p[H.HP_A_AL] = geo["a_al"] if a_al is None else a_al
    p[H.HP_B_L] = geo["b_l"]
    var = geo["continuously_variable"] if variable is None else variable
    p[H.HP_VARIABLE] = 1.0 if var else 0.0
    p[H.HP_MU_LSA] = yc["mu_lsa"] if mu_lsa is None else mu_lsa
    p[H.HP_R_LSA] = yc["r"]
    p[H.HP_K_PSI] = yc["k_psi"]
    if previous_model:
        p[H.HP_A_AL] = 0.0
        p[H.HP_MU_LSA] = 0.0
    p[H.HP_STOP_X_PLAY] = st["longitudinal"]["play"]
    p[H.HP_STOP_X_K] = st["longitudinal"]["k"]
    p[H.HP_STOP_Y_PLAY] = st["lateral"]["play"]
    p[H.HP_STOP_Y_K] = st["lateral"]["k"]
    p[H.HP_STOP_ONSET] = st["onset"]
    p[H.HP_PLAY] = bp["play"] if bearing_play is None else bearing_play
    p[H.HP_PLAY_K] = bp["k"]
    p[H.HP_PLAY_ONSET] = bp["onset"]
    p[H.HP_GEO:H.HP_GEO + LG_SIZE] = link_geometry(geo["spring_length"], geo["link_length"],
                                                   geo["alpha0"], geo["h_box"], geo["h_spring"])
    cx, cy = lc[kx], lc[ky]
    p[H.HP_CX:H.HP_CX + CP_SIZE] = params_from_characteristics(cx["k1"], cx["k2"], cx["fd"])
    p[H.HP_CY:H.HP_CY + CP_SIZE] = params_from_characteristics(cy["k1"], cy["k2"], cy["fd"])
    return p


def leaf_spring_params(cfg: dict[str, Any], case: str | None = None) -> np.ndarray:
    """Coupling-element parameters of the vertical leaf spring (Eq. 25-28), scale = Fz.

    Deflection = compression from the unloaded spring [m]; Ke, kf absolute [N/m]; friction
    limit FfA = friction * Fz (Eq. 26-27).
    """
    v = cfg["vertical"]
    name = v["default"] if case is None else case
    if name not in v["cases"]:
        raise ConfigError(f"vertical case = {name!r} is not allowed; choose one of "
                          f"{sorted(v['cases'])}")
    c = v["cases"][name]
    return make_params(c["ke"], c["kf"], c["friction"], ke2=c["ke2"], knee=c["knee"],
                       ke_scaled=False, kf_scaled=False)


def static_deflection(params: np.ndarray, fz: float) -> float:
    """Static deflection of the elastic part of the leaf spring under load fz [m]."""
    from .coupling import CP_DKNEE, CP_KE, CP_KE2

    ke, ke2, knee = params[CP_KE], params[CP_KE2], params[CP_DKNEE]
    d = fz / ke
    if d > knee:
        d = knee + (fz - ke * knee) / ke2
    return float(d)


def damper_params(cfg: dict[str, Any], which: str) -> tuple[np.ndarray, np.ndarray]:
    """(passive, actuator) parameter arrays of the ``lateral`` or ``yaw`` damper."""
    if which not in ("lateral", "yaw"):
        raise ConfigError(f"damper = {which!r} is not allowed; choose one of ['lateral', 'yaw']")
    d = cfg["dampers"][which]
    return (passive_params(d["c"], d["k_s"], d["f_blowoff"], d["blowoff_ratio"]),
            actuator_params(d["f_max"], d["tau"], d["c_min"], d["c_max"]))


def axlebox_load(axle_load_t: float, m_wheelset: float = 1300.0, g: float = 9.81) -> float:
    """Static vertical axlebox load Fbox from the axle load (wheelset mass unsprung) [N]."""
    return 0.5 * (axle_load_t * 1000.0 - m_wheelset) * g
