"""Identification of the link suspension (issue 23): a low-discrepancy sample over the
uncertain link characteristics and the track gauge, each point scored against the
calibration statements declared in ``configs/identification/calibration.yaml``.

The declaration (statements, bands, sampled ranges, the choice rule) is committed before the
study runs; this module only reads it. Every point is scored with cheap measures:

* the Table 4 statements compare the sampled characteristics with the values as given;
* the secant stiffness K_s per axlebox (Fig. 5b, sec. 5.1) of the lateral link element in a
  symmetric loop at the declared amplitude, with the empty wagon's box load
  (``analysis.linear.secant_stiffness``);
* the carbody yaw eigenfrequency of Eq. 74-75 with that K_s and the empty J_zz;
* the linear critical speed of the empty wagon (``analysis.stability``): the model
  linearised with the friction elements stuck, so that the initial stiffness k1 acts.

The identified cases are the average ones, kx3 and ky3 (the thesis' reference, sec. 5); the
link parameters are re-packed into the parameter vector of one linearised model per gauge
(the static state does not depend on them: no horizontal force at rest).

The consistent set is every point inside every calibration band; the chosen point is the
consistent point of least sum of squared normalised errors (the declared rule).
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.units import KMH_PER_M_S

#: the sampled link parameters (kx3 / ky3: k1, k2 per axlebox load [1/m], fd [-])
LINK_PARAMS = ("kx_k1", "ky_k1", "kx_k2", "ky_k2", "kx_fd", "ky_fd")
#: speeds of the linear sweep [km/h]; beyond the last the zero solution counts as stable
SWEEP_KMH = np.arange(30.0, 301.0, 10.0)
#: wheelset amplitudes of the diagnostic secant stiffnesses [m] (Fig. 25a: 3.8-6.2 mm)
SECANT_SPREAD = (0.0038, 0.0062)
DECLARATION = "calibration"


@dataclass(frozen=True)
class Statement:
    """One calibration statement: target value and inclusive band."""

    id: str
    value: float
    low: float
    high: float
    unit: str
    section: str
    quote: str
    amplitude: float | None = None

    @property
    def half_width(self) -> float:
        return 0.5 * (self.high - self.low)

    def error(self, value: float) -> float:
        """Normalised error (value - target) / half band width (inf when not finite)."""
        return (value - self.value) / self.half_width if math.isfinite(value) else math.inf

    def inside(self, value: float) -> bool:
        return math.isfinite(value) and self.low <= value <= self.high


@dataclass(frozen=True)
class Range:
    """One sampled parameter: [low, high], linear or log scale."""

    name: str
    low: float
    high: float
    log: bool


@dataclass(frozen=True)
class Declaration:
    """The committed declaration: calibration set, sampled space, held-out targets."""

    path: Path
    calibration: tuple[Statement, ...]
    ranges: tuple[Range, ...]
    gauges: tuple[float, ...]
    points: int
    seed: int
    rule: str
    held_out: tuple[Mapping[str, Any], ...]

    def statement(self, sid: str) -> Statement:
        for s in self.calibration:
            if s.id == sid:
                return s
        raise KeyError(f"calibration statement {sid!r} not declared in {self.path}")


def _float(d: Mapping[str, Any], key: str, where: str) -> float:
    try:
        v = float(d[key])
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{where}.{key} = {d.get(key)!r}: must be a number") from None
    if not math.isfinite(v):
        raise ValueError(f"{where}.{key} = {v!r}: must be finite")
    return v


def load_declaration(path: str | Path | None = None) -> Declaration:
    """Read and check the declaration (default ``configs/identification/calibration.yaml``)."""
    from wagon_env.config import config_path
    from wagon_env.yaml_load import read_yaml

    p = Path(path) if path is not None else config_path(DECLARATION, folder="identification")
    raw = read_yaml(p, "identification declaration")
    cal = []
    for i, s in enumerate(raw.get("calibration") or []):
        where = f"{p}: calibration[{i}]"
        band = s.get("band")
        if not (isinstance(band, list) and len(band) == 2):
            raise ValueError(f"{where}.band = {band!r}: must be [low, high]")
        lo, hi = float(band[0]), float(band[1])
        if not lo < hi:
            raise ValueError(f"{where}.band = {band!r}: need low < high")
        amp = s.get("amplitude")
        cal.append(Statement(str(s["id"]), _float(s, "value", where), lo, hi,
                             str(s.get("unit", "")), str(s.get("section", "")),
                             str(s.get("quote", "")), None if amp is None else float(amp)))
    if not cal:
        raise ValueError(f"{p}: no calibration statements")
    sample = raw.get("sample") or {}
    params = sample.get("parameters") or {}
    ranges = []
    for name in LINK_PARAMS:
        if name not in params:
            raise ValueError(f"{p}: sample.parameters.{name} is missing")
        r = params[name]
        lo, hi = _float(r, "low", f"sample.parameters.{name}"), _float(r, "high",
                                                                       f"sample.parameters.{name}")
        if not 0 < lo < hi:
            raise ValueError(f"{p}: sample.parameters.{name}: need 0 < low < high")
        ranges.append(Range(name, lo, hi, r.get("scale", "linear") == "log"))
    gauges = tuple(float(g) for g in (params.get("gauge") or {}).get("levels") or [1.435])
    n = int(sample.get("points", 256))
    if n < 1 or n & (n - 1):
        raise ValueError(f"{p}: sample.points = {n}: must be a power of two (Sobol)")
    return Declaration(p, tuple(cal), tuple(ranges), gauges, n, int(sample.get("seed", 0)),
                       str(sample.get("rule", "")), tuple(raw.get("held_out") or []))


def sample_points(decl: Declaration) -> list[dict[str, float]]:
    """The scrambled Sobol sample of the declared ranges (one extra dimension picks the
    gauge level); deterministic for the declared seed."""
    return sobol_points(decl.ranges, decl.gauges, decl.points, decl.seed)


def sobol_points(ranges: Sequence[Range], gauges: Sequence[float], n: int, seed: int
                 ) -> list[dict[str, float]]:
    """``n`` (a power of two) scrambled Sobol points over ``ranges`` (log or linear), one
    extra dimension picking a level of ``gauges``."""
    from scipy.stats import qmc

    d = len(ranges) + 1
    u = qmc.Sobol(d, scramble=True, seed=seed).random_base2(int(math.log2(n)))
    out = []
    for row in u:
        pt: dict[str, float] = {}
        for r, x in zip(ranges, row[:-1], strict=True):
            pt[r.name] = (math.exp(math.log(r.low) + x * math.log(r.high / r.low)) if r.log
                          else r.low + x * (r.high - r.low))
        pt["gauge"] = gauges[min(int(row[-1] * len(gauges)), len(gauges) - 1)]
        out.append(pt)
    return out


REFINEMENT = "refinement"


@dataclass(frozen=True)
class Refinement:
    """The committed refinement rule (``configs/identification/refinement.yaml``): a second
    Sobol sample in a box around the near-consistent points of the first study."""

    path: Path
    near_error: float
    widen: float
    points: int
    seed: int
    heldout_points: int
    held_out: tuple[Mapping[str, Any], ...]


def load_refinement(path: str | Path | None = None) -> Refinement:
    """Read and check the refinement declaration."""
    from wagon_env.config import config_path
    from wagon_env.yaml_load import read_yaml

    p = Path(path) if path is not None else config_path(REFINEMENT, folder="identification")
    raw = read_yaml(p, "identification refinement")
    r = raw.get("refine") or {}
    where = f"{p}: refine"
    near, widen = _float(r, "near_error", where), _float(r, "widen", where)
    if near <= 0 or not 0 <= widen <= 1:
        raise ValueError(f"{where}: need near_error > 0 (got {near}) and 0 <= widen <= 1 "
                         f"(got {widen})")
    n = int(r.get("points", 256))
    if n < 1 or n & (n - 1):
        raise ValueError(f"{where}.points = {n}: must be a power of two (Sobol)")
    k = int(r.get("heldout_points", 6))
    if k < 1:
        raise ValueError(f"{where}.heldout_points = {k}: must be >= 1")
    return Refinement(p, near, widen, n, int(r.get("seed", 0)), k,
                      tuple(raw.get("held_out") or []))


def refinement_box(rows: Sequence[Mapping[str, Any]], decl: Declaration, ref: Refinement
                   ) -> tuple[tuple[Range, ...], tuple[float, ...], list[int]]:
    """(ranges, gauge levels, indices of the near-consistent rows) of the refinement box:
    per parameter the near points' [min, max] widened by ``ref.widen`` x the declared
    width (in the declared scale), clipped to the declared range; the near points' gauges."""
    near = [r for r in rows if float(r["worst_error"]) <= ref.near_error]
    if not near:
        raise ValueError(f"no point with worst normalised error <= {ref.near_error} "
                         f"({ref.path}): nothing to refine around")
    out = []
    for d in decl.ranges:
        f = math.log if d.log else float
        x = [f(float(r[d.name])) for r in near]
        lo, hi = f(d.low), f(d.high)
        pad = ref.widen * (hi - lo)
        a, b = max(lo, min(x) - pad), min(hi, max(x) + pad)
        back = math.exp if d.log else float
        out.append(Range(d.name, back(a), back(b), d.log))
    gauges = tuple(g for g in decl.gauges if any(abs(float(r["gauge"]) - g) < 1e-9
                                                for r in near))
    return tuple(out), gauges, [int(r["index"]) for r in near]


def refine_points(rows: Sequence[Mapping[str, Any]], decl: Declaration, ref: Refinement
                  ) -> list[dict[str, float]]:
    """The refinement sample (``ref.points`` Sobol points in ``refinement_box``)."""
    ranges, gauges, _ = refinement_box(rows, decl, ref)
    return sobol_points(ranges, gauges, ref.points, ref.seed)


def contact_for_gauge(gauge: float) -> str:
    """Contact combination of the reference S1002/50E3 1:30 pair at ``gauge`` [m]."""
    return f"s1002_50e3_1in30_{round(gauge * 1000):d}"


def point_key(point: Mapping[str, float], fingerprint: str) -> str:
    """Hash of a point's inputs and the model sources (resume key)."""
    blob = json.dumps({k: round(float(v), 12) for k, v in sorted(point.items())}) + fingerprint
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def set_link_parameters(P: np.ndarray, point: Mapping[str, float]) -> None:
    """Write the point's kx3 / ky3 characteristics into a packed parameter vector."""
    from wagon_env.suspension import horizontal as H
    from wagon_env.suspension.coupling import params_from_characteristics
    from wagon_env.vehicle import pindex as p

    for block, d in ((H.HP_CX, "kx"), (H.HP_CY, "ky")):
        k1, k2 = point[f"{d}_k1"], point[f"{d}_k2"]
        values = params_from_characteristics(max(k1, k2), k2, point[f"{d}_fd"])
        P[p.HP0 + block:p.HP0 + block + values.size] = values


@dataclass(frozen=True)
class ScoreTask:
    """Points of one gauge (one linearised model serves them all)."""

    gauge: float
    points: tuple[tuple[int, dict[str, float]], ...]
    amplitude: float
    config: str = "kbps_empty"


def score_task(task: ScoreTask) -> list[dict[str, Any]]:
    """Measures of every point of ``task`` (see module doc); one dict per point."""
    import time

    from wagon_env.analysis import linear
    from wagon_env.analysis.linearise import LinearModelBuilder
    from wagon_env.analysis.stability import stability_sweep
    from wagon_env.vehicle.params import carbody_properties, static_loads

    builder = LinearModelBuilder(task.config, {"contact.combination":
                                               contact_for_gauge(task.gauge)})
    cfg = builder.sim.config
    f_box = static_loads(cfg)["box"]
    a = float(cfg["geometry"]["semi_wheelbase"])
    j_zz = carbody_properties(cfg)["J_zz"]
    rows = []
    for index, point in task.points:
        t0 = time.perf_counter()
        set_link_parameters(builder.sim.P, point)
        sweep = stability_sweep(task.config, SWEEP_KMH / KMH_PER_M_S, builder=builder)
        k1y, k2y, fdy = point["ky_k1"], point["ky_k2"], point["ky_fd"]
        k_s = f_box * linear.secant_stiffness(max(k1y, k2y), k2y, fdy, task.amplitude)
        mode = sweep.critical_mode
        rows.append({
            "index": index, **point,
            "vlin_empty_kmh": sweep.critical_speed * KMH_PER_M_S,
            "vlin_mode": mode.name if mode is not None else "",
            "vlin_mode_hz": mode.frequency if mode is not None else math.nan,
            "secant_n_per_m": k_s,
            "secant_38_n_per_m": f_box * linear.secant_stiffness(max(k1y, k2y), k2y, fdy,
                                                                 SECANT_SPREAD[0]),
            "secant_62_n_per_m": f_box * linear.secant_stiffness(max(k1y, k2y), k2y, fdy,
                                                                 SECANT_SPREAD[1]),
            "yaw_hz": linear.carbody_yaw_frequency(k_s, a, j_zz),
            "wall_s": time.perf_counter() - t0,
        })
    return rows


def linear_critical_speed(point: Mapping[str, float] | None, config: str) -> float:
    """v_lin [km/h] of ``config`` with ``point``'s link characteristics and gauge (None:
    today's default); inf when stable to the last sweep speed."""
    from wagon_env.analysis.linearise import LinearModelBuilder
    from wagon_env.analysis.stability import stability_sweep

    over = {} if point is None else {"contact.combination": contact_for_gauge(point["gauge"])}
    builder = LinearModelBuilder(config, over)
    if point is not None:
        set_link_parameters(builder.sim.P, point)
    sweep = stability_sweep(config, SWEEP_KMH / KMH_PER_M_S, builder=builder)
    v = sweep.critical_speed * KMH_PER_M_S
    return v if math.isfinite(v) else math.inf


def statement_values(row: Mapping[str, Any]) -> dict[str, float]:
    """Value of every calibration statement id at one scored point (model units of the
    declaration: 1/m, -, N/m, Hz, km/h)."""
    v = float(row["vlin_empty_kmh"])
    return {"table4_kx_k1": float(row["kx_k1"]), "table4_kx_k2": float(row["kx_k2"]),
            "table4_ky_fd": float(row["ky_fd"]), "secant_stiffness": float(row["secant_n_per_m"]),
            "yaw_eigenfrequency": float(row["yaw_hz"]),
            "vlin_empty": v if math.isfinite(v) else math.inf}


def scored(row: Mapping[str, Any], decl: Declaration) -> dict[str, Any]:
    """``row`` with each statement's value, normalised error and in-band flag, the
    consistency flag and the rule's objective (sum of squared normalised errors)."""
    vals = statement_values(row)
    out = dict(row)
    inside, obj, worst = True, 0.0, 0.0
    for s in decl.calibration:
        x = vals[s.id]
        e = s.error(x)
        out[f"{s.id}_value"] = x
        out[f"{s.id}_error"] = e
        out[f"{s.id}_ok"] = s.inside(x)
        inside &= s.inside(x)
        obj += e * e
        worst = max(worst, abs(e))
    out["consistent"] = inside
    out["objective"] = obj
    out["worst_error"] = worst
    return out


@dataclass(frozen=True)
class Choice:
    """The outcome of the declared rule."""

    consistent: tuple[int, ...]       # indices of the consistent set
    chosen: int | None                # index of the chosen point (None: set empty)
    closest: int                      # least maximum normalised error (always defined)
    rule: str


def choose(rows: Sequence[Mapping[str, Any]], decl: Declaration) -> Choice:
    """Apply the declared rule to scored rows (``scored``)."""
    if not rows:
        raise ValueError("no scored points")
    cons = [r for r in rows if r["consistent"]]
    chosen = None
    if cons:
        best = min(cons, key=lambda r: (r["objective"], abs(r["gauge"] - 1.435)))
        chosen = int(best["index"])
    closest = int(min(rows, key=lambda r: (r["worst_error"], r["objective"]))["index"])
    return Choice(tuple(int(r["index"]) for r in cons), chosen, closest, decl.rule)


def spread_sample(rows: Sequence[Mapping[str, Any]], n: int = 5,
                  names: Sequence[str] = LINK_PARAMS) -> list[int]:
    """Up to ``n`` indices of ``rows`` spread over the parameter space (greedy max-min
    distance in the unit cube of the rows' ranges, starting from the first row)."""
    if not rows:
        return []
    x = np.array([[float(r[k]) for k in names] for r in rows])
    lo, hi = x.min(axis=0), x.max(axis=0)
    u = (x - lo) / np.where(hi > lo, hi - lo, 1.0)
    pick = [0]
    d = np.linalg.norm(u - u[0], axis=1)
    while len(pick) < min(n, len(rows)):
        j = int(np.argmax(d))
        if d[j] <= 0:
            break
        pick.append(j)
        d = np.minimum(d, np.linalg.norm(u - u[j], axis=1))
    return [int(rows[j]["index"]) for j in pick]


def suspension_variant(point: Mapping[str, float], base: str = "suspension") -> dict[str, Any]:
    """The raw suspension file ``base`` with kx3 / ky3 replaced by the point's values (the
    other cases keep their ratios to kx3 / ky3: a case is scaled by the point's k1, k2, fd
    over the base's kx3 / ky3)."""
    import copy

    from wagon_env.config import config_path
    from wagon_env.yaml_load import read_yaml

    raw = read_yaml(config_path(base, folder="suspension"))
    out = copy.deepcopy(raw)
    for d in ("kx", "ky"):
        ref = raw["link_cases"][f"{d}3"]
        for i in range(1, 6):
            c = raw["link_cases"][f"{d}{i}"]
            new = {k: float(point[f"{d}_{k}"]) * float(c[k]) / float(ref[k])
                   for k in ("k1", "k2", "fd")}
            new["k1"] = max(new["k1"], new["k2"])
            out["link_cases"][f"{d}{i}"] = {k: round(v, 6) for k, v in new.items()}
    return out


__all__ = ["Choice", "Declaration", "LINK_PARAMS", "Range", "SWEEP_KMH", "ScoreTask",
           "Statement", "choose", "contact_for_gauge", "linear_critical_speed",
           "Refinement", "load_declaration", "load_refinement", "point_key",
           "refine_points", "refinement_box", "sobol_points",
           "sample_points", "score_task", "scored", "set_link_parameters", "spread_sample",
           "statement_values", "suspension_variant"]
