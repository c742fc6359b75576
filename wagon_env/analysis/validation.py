"""Validation against the thesis (DESIGN.md "Validation targets", issue 5): the cases to run,
the targets evaluated from their results, and the step-size convergence study.

Everything here is a pure function of results (``RampResult``, ``CurveSummary`` ...) except
the ``run_*`` helpers, so the target logic is tested on synthetic results.
Reference case: kx3/ky3, S1002 on 50E3 (BV50) 1:30, 1435 mm, mu 0.4, 14 % vertical friction.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Container, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wagon_env.analysis import linear
from wagon_env.analysis.limit_cycle import (
    KMH,
    ConvergenceCriterion,
    RampCase,
    RampResult,
    ramp_settings,
)

HIGH_CONICITY = {"contact.combination": "s1002_bv50i30w_1431"}  # lambda_e ~ 0.42, 1431 mm
MASS_CENTRE = "carbody.mass_centre_height"
NOMINAL_CONICITY = 0.12  # lambda_e of S1002 / BV50 1:30 / 1435 mm (thesis Fig. 25)
LIMITED = 5.0            # km/h, "influence limited" (sec. 5.8, 5.9): |dv_crit| at most this
CONSIDERABLE = 10.0      # km/h, "variation considerable" (Table 7, sec. 5.2)


# --------------------------------------------------------------------------- cases
@dataclass(frozen=True)
class RampSpec:
    """A validation ramp: name -> (config, overrides, direction, speed range)."""

    name: str
    config: str
    overrides: Mapping[str, Any] = field(default_factory=dict)
    direction: str = "down"
    vmax: float = 160.0  # km/h
    vmin: float = 50.0
    min_step: float = 0.0  # km/h, coarser step for the long extended ramps


RAMPS: list[RampSpec] = [
    RampSpec("empty_down", "kbps_empty"),
    RampSpec("empty_up", "kbps_empty", direction="up"),
    RampSpec("laden_down", "kbps_laden"),
    RampSpec("laden_up", "kbps_laden", direction="up"),
    RampSpec("laden_v6_down", "kbps_laden", {"suspension_cases.vertical": "single_06"}),
    RampSpec("laden_hc_down", "kbps_laden", HIGH_CONICITY),
    RampSpec("empty_hc_down", "kbps_empty", HIGH_CONICITY),
    RampSpec("laden_hc_up", "kbps_laden", HIGH_CONICITY, direction="up"),
    RampSpec("laden_up320", "kbps_laden", direction="up", vmax=320.0, min_step=4.0),
    RampSpec("laden_hc_up320", "kbps_laden", HIGH_CONICITY, direction="up", vmax=320.0,
             min_step=4.0),
    RampSpec("laden_h18_down", "kbps_laden", {MASS_CENTRE: 1.8}),
    RampSpec("laden_h22_down", "kbps_laden", {MASS_CENTRE: 2.2}),
    RampSpec("laden_new_down", "kbps_laden", {"suspension_cases.longitudinal": "kx4",
                                              "suspension_cases.lateral": "ky1"}),
    RampSpec("laden_worn_down", "kbps_laden", {"suspension_cases.longitudinal": "kx1",
                                               "suspension_cases.lateral": "ky5"}),
    RampSpec("empty_new_down", "kbps_empty", {"suspension_cases.longitudinal": "kx4",
                                              "suspension_cases.lateral": "ky1"}),
    RampSpec("empty_worn_down", "kbps_empty", {"suspension_cases.longitudinal": "kx1",
                                               "suspension_cases.lateral": "ky5"}),
    RampSpec("laden_rigid_down", "kbps_laden", {"carbody.flexible": False, "track.rigid": True}),
    RampSpec("empty_rigid_down", "kbps_empty", {"carbody.flexible": False, "track.rigid": True}),
    RampSpec("laden_previous_down", "kbps_laden", {"suspension_cases.model": "previous"}),
    RampSpec("laden_play_down", "kbps_laden", {"suspension_cases.bearing_play": 0.0004}),
    RampSpec("empty_play_down", "kbps_empty", {"suspension_cases.bearing_play": 0.0004}),
    RampSpec("laden_variable_down", "kbps_laden",
             {"suspension_cases.variable_characteristics": True}),
    RampSpec("empty_halfdt_down", "kbps_empty"),  # dt / 2 (set in ramp_cases)
]
#: the step-size ramps: dt / 2, the 160 km/h ramp and its 140 km/h twin
HALF_DT = ("empty_halfdt_down", "empty_halfdt_cb_down")


def branch_twin(name: str) -> str:
    """Name of the 140 km/h twin of an empty down-ramp (``empty_down`` -> ``empty_cb_down``)."""
    return name[:-len("_down")] + "_cb_down"


# Every empty down-ramp has a twin started at 140 km/h, where the kick from rest settles on
# the carbody-hunting branch: from 160 km/h the empty wagon runs flange to flange down to
# ~125 km/h, and the collapse of that branch passes below the unstable cycle that bounds
# the carbody-hunting basin, so the 160 km/h ramp alone never sees carbody hunting
# (docs/model/analysis.md). A critical speed is the lowest over a ramp and its twin.
RAMPS += [RampSpec(branch_twin(s.name), s.config, dict(s.overrides), vmax=140.0)
          for s in list(RAMPS) if s.name.startswith("empty") and s.name.endswith("_down")]


def with_twins(names: Sequence[str], available: Container[str]) -> list[str]:
    """``names`` with the 140 km/h twin of each (present in ``available``) after it."""
    out = []
    for n in names:
        out.append(n)
        if n.startswith("empty") and n.endswith("_down") and branch_twin(n) in available:
            out.append(branch_twin(n))
    return out


def branch_critical_speed(R: Mapping[str, RampResult], name: str) -> float:
    """Lowest critical speed of ramp ``name`` and its 140 km/h twin (NaN if neither)."""
    vals = [R[n].critical_speed for n in (name, branch_twin(name)) if n in R]
    vals = [v for v in vals if math.isfinite(v)]
    return min(vals) if vals else math.nan


def ramp_cases(step_kmh: float = 2.0, convergence: ConvergenceCriterion | None = None,
               dt: float | None = None, only: Sequence[str] | None = None) -> list[RampCase]:
    """The validation ramps as :class:`RampCase` (``dt`` = reference step for the study)."""
    from wagon_env.vehicle.params import load_config

    crit = convergence or ConvergenceCriterion()
    out = []
    for spec in RAMPS:
        if only is not None and spec.name not in only:
            continue
        kw: dict[str, Any] = {"convergence": crit}
        if spec.name in HALF_DT:
            base_dt = dt or float(load_config(spec.config)["simulation"]["dt"])
            kw["dt"] = 0.5 * base_dt
        elif dt is not None:
            kw["dt"] = dt
        s = ramp_settings(spec.direction, spec.vmin, spec.vmax, max(step_kmh, spec.min_step),
                          **kw)
        out.append(RampCase(spec.name, spec.config, dict(spec.overrides), spec.direction,
                            "tangent_kick", s))
    return out


# --------------------------------------------------------------------------- targets
@dataclass
class Target:
    """One validation target: what the thesis says, what we get, met or not, why."""

    key: str
    group: str
    text: str
    thesis: str
    simulated: str
    met: bool | None  # None: could not be evaluated
    why: str = ""
    figure: str = ""
    difference: str = "-"  # simulated minus thesis, where both are numbers


def _diff(x: float, ref: float, unit: str, fmt: str = "{:+.0f}") -> str:
    """``x - ref`` with unit, "-" when x is not finite."""
    if not math.isfinite(x):
        return "-"
    text = fmt.format(x - ref)
    return f"{'+' + text[1:] if float(text) == 0.0 else text} {unit}"  # no "-0.00"


def _band_diff(x: np.ndarray, lo: float, hi: float, unit: str, fmt: str = "{:+.2f}") -> str:
    """Ends of a simulated range minus the ends of the thesis range."""
    if not x.size:
        return "-"
    return f"{fmt.format(float(x.min()) - lo)} / {fmt.format(float(x.max()) - hi)} {unit}"


def _kmh(v: float) -> str:
    return "none" if not math.isfinite(v) else f"{v / KMH:.0f} km/h"


def _sel(r: RampResult, cls: str, vlo: float = 0.0, vhi: float = 1e9) -> np.ndarray:
    v = r.speed / KMH
    return r.where(cls) & (v >= vlo - 1e-6) & (v <= vhi + 1e-6)


def _oscillating(r: RampResult) -> np.ndarray:
    return np.array([c not in ("none", "failed") for c in r.attractor], dtype=bool)


def _range(x: np.ndarray, fmt: str) -> str:
    x = x[np.isfinite(x)]
    if x.size == 0:
        return "-"
    return f"{fmt.format(x.min())}-{fmt.format(x.max())}"


def _mean_freq(r: RampResult) -> float:
    m = _oscillating(r) & np.isfinite(r.freq)
    return float(np.mean(r.freq[m])) if m.any() else math.nan


def identical(a: RampResult, b: RampResult) -> bool:
    """Two ramps gave the same numbers: the variant's override had no effect."""
    if a.speed.shape != b.speed.shape:
        return False
    return bool(np.allclose(a.ws_amp, b.ws_amp, rtol=0, atol=1e-12, equal_nan=True)
                and np.allclose(a.acc_amp, b.acc_amp, rtol=0, atol=1e-12, equal_nan=True))


def _failures(*ramps: RampResult) -> str:
    """Failure texts of ramps that stopped (first 160 characters each)."""
    return "; ".join(f"{r.name} stopped: {r.failure[:160]}" for r in ramps if r.failure)


def _no_effect(ref: RampResult, var: RampResult) -> str:
    fails = _failures(ref, var)
    if fails:
        return fails
    if identical(ref, var):
        keys = ", ".join(f"{k}={v}" for k, v in var.overrides.items()) or "(none)"
        return f"identical results: the model ignores {keys} at present"
    return ""


def evaluate(ramps: Mapping[str, RampResult], curves: Mapping[str, Any] | None = None,
             ontrack: Mapping[str, float] | None = None,
             dt_rms: Sequence[Mapping[str, Any]] | None = None,
             hints: Mapping[str, str] | None = None,
             conicity: Callable[[float], float] | None = None) -> list[Target]:
    """All validation targets that the given results allow (missing inputs are skipped).

    ``curves``: name -> CurveSummary (names of ``curving.thesis_cases``); ``ontrack``:
    {"freq": Hz, "freq_trailing": Hz}; ``dt_rms``: rows of :func:`dt_rms_rows`; ``hints``:
    target key -> extra "why" text for targets not met; ``conicity``: equivalent conicity
    as a function of the wheelset amplitude [m] for Eq. 71-73 (thesis Fig. 26), default the
    nominal 0.12 at every amplitude.
    """
    T: list[Target] = []
    R = ramps
    hints = hints or {}

    def add(key: str, group: str, text: str, thesis: str, sim: str, met: bool | None,
            why: str = "", fig: str = "", diff: str = "-") -> None:
        if met is False and not why:
            why = hints.get(key, hints.get("*", ""))
        T.append(Target(key, group, text, thesis, sim, met, why, fig, diff))

    # ---------------- empty wagon (Fig. 25): both down-ramps (160 and 140 km/h starts)
    if "empty_down" in R:
        eds = [R[n] for n in ("empty_down", branch_twin("empty_down")) if n in R]
        vc = branch_critical_speed(R, "empty_down")
        add("empty_vcrit", "empty 6.5 t (Fig. 25)", "non-linear critical speed (lowest speed "
            "with a surviving oscillation on the down-ramps from 160 and 140 km/h)",
            "73 km/h (± 8)", _kmh(vc) + " (" + " / ".join(
                f"{r.name} {_kmh(r.critical_speed)}" for r in eds) + ")",
            bool(math.isfinite(vc) and abs(vc / KMH - 73) <= 8), fig="fig25_empty.png",
            diff=_diff(vc / KMH, 73, "km/h"))
        sel = [(r, _sel(r, "carbody", 80, 160)) for r in eds]
        f = np.concatenate([r.freq[m] for r, m in sel])
        a = np.concatenate([r.ws_amp[m] for r, m in sel]) * 1e3
        add("empty_cb_freq", "empty 6.5 t (Fig. 25)",
            "carbody-hunting frequency over 80-160 km/h", "2.28-2.63 Hz (band 2.0-2.9)",
            _range(f, "{:.2f}") + " Hz" if f.size else "no carbody hunting",
            bool(f.size and np.all((f >= 2.0) & (f <= 2.9))), fig="fig25_empty.png",
            diff=_band_diff(f, 2.28, 2.63, "Hz"))
        add("empty_cb_amp", "empty 6.5 t (Fig. 25)",
            "leading-wheelset amplitude of the carbody-hunting attractor",
            "3.8-6.2 mm (band 3-7)", _range(a, "{:.1f}") + " mm" if a.size else "-",
            bool(a.size and np.all((a >= 3.0) & (a <= 7.0))), fig="fig25_empty.png",
            diff=_band_diff(a, 3.8, 6.2, "mm", "{:+.1f}"))
        found = []
        for name in ("empty_down", "empty_up"):
            if name in R:
                r = R[name]
                mm = _sel(r, "flange", 130, 160) & (r.freq >= 4.5) & (r.freq <= 6.0)
                found += [f"{v / KMH:.0f}" for v in r.speed[mm]]
        add("empty_flange", "empty 6.5 t (Fig. 25)",
            "flange-to-flange attractor (4.5-6 Hz, flange-bounded) at 130-160 km/h",
            "present from ~120 km/h", f"at {min(found)}-{max(found)} km/h" if found
            else "not found", bool(found), fig="fig25_empty.png")
    # ---------------- laden wagon
    if "laden_down" in R:
        ld = R["laden_down"]
        vc = ld.critical_speed
        add("laden_vcrit", "laden 22.5 t (Fig. 29-30)", "non-linear critical speed",
            "100 km/h (± 10)", _kmh(vc), bool(math.isfinite(vc) and abs(vc / KMH - 100) <= 10),
            fig="fig30_load.png", diff=_diff(vc / KMH, 100, "km/h"))
        fl = [f"{v / KMH:.0f}" for n in ("laden_down", "laden_up") if n in R
              for v in R[n].speed[_sel(R[n], "flange", 0, 160)]]
        add("laden_no_flange", "laden 22.5 t (Fig. 29-30)",
            "no flange-to-flange attractor below 160 km/h", "only above 300 km/h",
            "none" if not fl else f"flange at {', '.join(fl)} km/h", not fl,
            fig="fig30_load.png")
        if "laden_v6_down" in R:
            v6 = R["laden_v6_down"]
            d = v6.critical_speed - vc
            add("v6_direction", "parameter effects", "6 % instead of 14 % vertical friction "
                "raises the critical speed (sec. 5.6)", "100 -> 114 km/h",
                f"{_kmh(vc)} -> {_kmh(v6.critical_speed)}",
                bool(math.isfinite(d) and d > 0), _no_effect(ld, v6), "fig40_vertical.png",
                f"shift {_diff(d / KMH, 0, 'km/h')} vs +14 km/h")
    # ---------------- high conicity
    hc = [R[n] for n in ("laden_hc_down", "laden_hc_up") if n in R]
    if hc:
        above = [v / KMH for r in hc for v in r.speed[_oscillating(r) & (r.speed / KMH > 130)]]
        below = [v / KMH for r in hc for v in r.speed[_oscillating(r) & (r.speed / KMH <= 124)]]
        sim = (f"oscillating at {min(below):.0f}-{max(below):.0f} km/h" if below
               else "no attractor at or below 124 km/h")
        sim += "; above 130 km/h: " + (f"at {min(above):.0f}-{max(above):.0f} km/h" if above
                                       else "none")
        why = _failures(*hc) or (_no_effect(R["laden_down"], R["laden_hc_down"]) if (
            "laden_down" in R and "laden_hc_down" in R) else "")
        add("hc_gone_above_124", "high conicity (Fig. 31)",
            "laden resonance attractor present below and gone above ~124 km/h",
            "drops to zero above 124 km/h", sim, bool(below) and not above, why,
            "fig31_conicity.png")
    if "laden_up320" in R and "laden_hc_up320" in R:
        on_n = _onset(R["laden_up320"], "flange")
        on_h = _onset(R["laden_hc_up320"], "flange")
        vmax = float(R["laden_up320"].speed.max())
        met = math.isfinite(on_h) and (not math.isfinite(on_n) or on_h < on_n)
        add("hc_flange_onset", "parameter effects",
            "high conicity lowers the laden flange-to-flange onset (up-ramp to 320 km/h)",
            "> 300 -> > 240 km/h",
            f"{_kmh(on_n) if math.isfinite(on_n) else f'none to {vmax / KMH:.0f} km/h'} -> "
            f"{_kmh(on_h) if math.isfinite(on_h) else f'none to {vmax / KMH:.0f} km/h'}",
            bool(met), _no_effect(R["laden_up320"], R["laden_hc_up320"]),
            "fig31_conicity_320.png")
    # ---------------- on-track test
    if ontrack:
        f = ontrack.get("freq", math.nan)
        add("ontrack_freq", "on-track test (sec. 4, Fig. 37)",
            "kbps_test 18 t, h 1.3 m, QN2, 100 km/h: dominating lateral carbody frequency",
            "1.8 Hz (± 0.4)", f"{f:.2f} Hz (trailing {ontrack.get('freq_trailing', math.nan):.2f}"
            " Hz)", bool(math.isfinite(f) and abs(f - 1.8) <= 0.4), fig="fig37_ontrack.png",
            diff=_diff(f, 1.8, "Hz", "{:+.2f}"))
    # ---------------- curving
    if curves:
        c4 = curves.get("mu0.4_ideal")
        c3 = curves.get("mu0.3_ideal")
        if c4 is not None:
            q = c4.q_outer_ratio
            add("curve_q_outer", "R400 curve (Fig. 49)",
                "outer-wheel Q over static, circular curve, mu 0.4", "128.7/110.4 = 1.17 (± 0.05)",
                f"{q:.3f}", bool(math.isfinite(q) and abs(q - 1.17) <= 0.05),
                f"run stopped: {c4.failure[:160]}" if c4.failure else "", "fig49_forces.png",
                _diff(q, 1.17, "", "{:+.3f}").strip())
        if c4 is not None and c3 is not None:
            r4, r3 = c4.radial_ratio[0], c3.radial_ratio[0]
            why = "; ".join(f"{c.name} stopped: {c.failure[:120]}" for c in (c4, c3)
                            if c.failure)
            if not why and r3 >= 0.7 and np.isfinite(c3.f_xi_eq83):
                fxi = abs(c3.f_xi_eq83)
                q_static = c3.Q0
                why = (f"with mu {c3.mu:g} the box displacement still reaches {r3 * 100:.0f} % of "
                       "Eq. 82 (the thesis' under-radial kx5 case: 6.5 of 11.25 mm = 58 %); "
                       f"radial steering needs F_xi = {fxi * 1e-3:.1f} kN per wheel (Eq. 83, "
                       f"from the simulated box forces {np.abs(c3.lon_force[:2]).mean() * 1e-3:.1f}"
                       f" kN at {np.abs(c3.lon_stroke[:2]).mean() * 1e3:.1f} mm), "
                       f"{fxi / (c3.mu * q_static) * 100:.0f} % of mu Q0 at mu {c3.mu:g} and "
                       f"{fxi / (c4.mu * q_static) * 100:.0f} % at {c4.mu:g}: the thesis' rule "
                       "of thumb "
                       "(sec. 6.1: about 40 % of mu Q0 is usable longitudinally) puts this "
                       "kx3 estimate (Table 3 values lost) on the border, where the thesis' "
                       "kx3 lies beyond it")
            add("curve_radial", "R400 curve (Fig. 48-49)",
                "radial steering of the leading wheelset with mu 0.4, lost with mu 0.3 "
                "(ratio = box displacement / Eq. 82)", "radial / not radial",
                f"ratio {r4:.2f} / {r3:.2f}", bool(r4 >= 0.7 > r3), why, "fig49_forces.png")
            y4, y3 = abs(c4.Y[c4.outer]), abs(c3.Y[c3.outer])
            p4, p3 = abs(c4.ws_yaw[0]), abs(c3.ws_yaw[0])
            e4, e3 = c4.e_diss_leading_outer, c3.e_diss_leading_outer
            add("curve_mu_direction", "R400 curve (Fig. 48-49)",
                "mu 0.3 instead of 0.4: yaw angle of the leading wheelset, lateral force and "
                "energy dissipation of its outer wheel increase (sec. 6.1)",
                "yaw, Y and E increase",
                f"|yaw| {p4 * 1e3:.2f} -> {p3 * 1e3:.2f} mrad, Y {y4 * 1e-3:.1f} -> "
                f"{y3 * 1e-3:.1f} kN, E {e4:.0f} -> {e3:.0f} Nm/m",
                bool(p3 > p4 and y3 > y4 and e3 > e4),
                "; ".join(f"{c.name} stopped: {c.failure[:120]}" for c in (c4, c3)
                          if c.failure), "fig49_forces.png")
        ci, cq = curves.get("kx5ky1_ideal"), curves.get("kx5ky1_qn1")
        if ci is not None and cq is not None:
            ei, eq = ci.e_diss_leading_outer, cq.e_diss_leading_outer
            why = f"QN1 run stopped: {cq.failure}" if cq.failure else ""
            add("curve_ediss", "R400 curve (Fig. 50-51)",
                "contact energy dissipation (Eq. 80, leading outer wheel) falls sharply with "
                "irregularities, kx5/ky1", "467 -> 53 Nm/m (ratio 0.11)",
                f"{ei:.0f} -> {eq:.0f} Nm/m (ratio {eq / ei:.2f})" if ei > 0 else "-",
                bool(math.isfinite(eq) and ei > 0 and eq / ei < 0.5), why,
                "fig50_longitudinal.png",
                _diff(eq / ei, 0.11, "", "{:+.2f}").strip() if ei > 0 else "-")
    # ---------------- linear estimates
    # carbody-hunting points: the 140 km/h branch ramp when present
    lin = linear_checks(R.get("empty_cb_down", R.get("empty_down")), conicity,
                        R.get("laden_down"))
    for t in lin:
        add(*t)
    # ---------------- parameter effects (directions)
    _effects(R, add)
    # ---------------- step size
    if "empty_down" in R and "empty_halfdt_down" in R:
        v1, v2 = R["empty_down"].critical_speed, R["empty_halfdt_down"].critical_speed
        d = abs(v1 - v2) / KMH if math.isfinite(v1) and math.isfinite(v2) else math.nan
        both_nan = not math.isfinite(v1) and not math.isfinite(v2)
        add("dt_vcrit", "step size", "halving dt moves the empty critical speed < 1 km/h",
            "< 1 km/h", f"{_kmh(v1)} (dt) vs {_kmh(v2)} (dt/2)",
            bool(both_nan or (math.isfinite(d) and d < 1.0)), fig="fig_dt.png")
    if dt_rms:
        crit = [r for r in dt_rms if r.get("criterion", True)]
        top = max(crit, key=lambda r: abs(r["rel_change"]))
        worst = abs(top["rel_change"])
        raw = [abs(r["rel_change"]) for r in dt_rms if not r.get("criterion", True)]
        note = (f"; unfiltered forces (300-500 Hz wheel-on-rail mode, not a criterion) up to "
                f"{max(raw) * 100:.1f} %" if raw else "")
        add("dt_rms", "step size", "halving dt changes RMS outputs < 1 % (forces 20 Hz "
            "low-pass, EN 14363)", "< 1 %",
            f"largest {worst * 100:.2f} % ({top['signal']}, {top['speed_kmh']:g} km/h){note}",
            bool(worst < 0.01))
    return T


def conicity_function(config: str = "kbps_empty") -> Callable[[float], float] | None:
    """lambda_e(amplitude) of a wagon's contact combination (EN 15302 / UIC 519 from the
    contact module), for Eq. 71-73 at the simulated amplitude; None if unavailable."""
    try:
        from wagon_env.contact import load_contact_model
        from wagon_env.vehicle.params import load_config

        model = load_contact_model(load_config(config)["contact"]["combination"],
                                   progress=False)
    except (ImportError, AttributeError, KeyError, ValueError):
        return None

    def lam(amplitude: float) -> float:
        return float(model.equivalent_conicity(max(float(amplitude), 1e-4)))

    return lam


FLANGE_ANGLE = 0.5  # rad, contact angle beyond which a contact counts as on the flange


def conicity_combinations() -> tuple[str, str]:
    """(high-conicity, reference) profile combinations of the conicity targets."""
    from wagon_env.vehicle.params import load_config

    return (HIGH_CONICITY["contact.combination"],
            load_config("kbps_laden")["contact"]["combination"])


def contact_facts(combination: str) -> str:
    """Contact angle at the centred wheelset and the lateral offset of flange contact of a
    profile combination (from its contact model), for the "why" of the conicity targets."""
    try:
        from wagon_env.contact import load_contact_model

        m = load_contact_model(combination, progress=False)
    except (ImportError, AttributeError, KeyError, ValueError, OSError):
        return ""
    y = np.arange(0.0, 0.010 + 1e-9, 5e-5)
    gl, _ = m.contact_angles(y)
    flange = y[gl > FLANGE_ANGLE]
    onset = f"flange contact from {flange[0] * 1e3:.1f} mm" if flange.size else "no flange contact"
    lam = "/".join(f"{m.equivalent_conicity(a * 1e-3):.2f}" for a in (1, 2, 3, 4, 5))
    return (f"{combination}: contact angle {gl[0] * 1e3:.0f} mrad at the centre, {onset}, "
            f"lambda_e {lam} at 1/2/3/4/5 mm")


def _onset(r: RampResult, cls: str) -> float:
    """Lowest speed [m/s] at which ``cls`` appears on an up-ramp; NaN if never."""
    v = r.speed[r.where(cls)]
    return float(v.min()) if v.size else math.nan


def klingel_ratios(r: RampResult, conicity: Callable[[float], float] | None, a: float,
                   r0: float, b0: float = 0.75) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(f_sim, f_free, Q_Klingel) per oscillating point of ``r`` (Eq. 71-73), lambda_e at
    each point's wheelset amplitude (nominal lambda_e when ``conicity`` is None)."""
    m = _oscillating(r) & np.isfinite(r.freq)
    v, fs = r.speed[m], r.freq[m]
    lam = np.array([conicity(x) if conicity else NOMINAL_CONICITY for x in r.ws_amp[m]])
    ff = np.array([linear.klingel_free(x, c, b0, r0) for x, c in zip(v, lam)])
    fk = np.array([linear.klingel_stiff(x, c, a, b0, r0) for x, c in zip(v, lam)])
    q = np.array([linear.q_klingel(*f) for f in zip(fs, ff, fk)])
    return fs, ff, q


Q_KLINGEL_TOL = 0.10  # -, +-10 %-points on the thesis' mean Q_Klingel (its digits are exact)


def linear_checks(empty_down: RampResult | None,
                  conicity: Callable[[float], float] | None = None,
                  laden_down: RampResult | None = None) -> list[tuple]:
    """Eq. 74-75 with k_y = 0.53 MN/m (2.8 Hz) and Klingel (Eq. 71-73) vs the simulation,
    the conicity taken at each point's wheelset amplitude (thesis sec. 5.1-5.2, Fig. 26-27):
    empty Q_Klingel 61 %, laden (new model) 24 %."""
    from wagon_env.vehicle.params import carbody_properties, load_config

    cfg = load_config("kbps_empty")
    a = float(cfg["geometry"]["semi_wheelbase"])
    r0 = float(cfg["geometry"]["wheel_radius"])  # b0 0.75 m as thesis Table 8
    f = linear.carbody_yaw_frequency(0.53e6, a, carbody_properties(cfg)["J_zz"])
    out: list[tuple] = [("yaw_eigenfrequency", "linear estimates (Eq. 71-79)",
                         "carbody yaw eigenfrequency, Eq. 74-75, k_y = 0.53 MN/m, empty J_zz",
                         "2.8 Hz", f"{f:.2f} Hz", abs(f - 2.8) <= 0.1, "", "",
                         _diff(f, 2.8, "Hz", "{:+.2f}"))]
    which = ("lambda_e(amplitude)" if conicity else
             f"nominal lambda_e {NOMINAL_CONICITY} (no lambda_e(amplitude) given)")
    q_empty = math.nan
    if empty_down is not None:
        fs, ff, q = klingel_ratios(empty_down, conicity, a, r0)
        if q.size:
            q_empty = float(np.mean(q))
            out.append(("klingel", "linear estimates (Eq. 71-79)",
                        "simulated hunting frequency below the free-wheelset Klingel "
                        f"frequency, {which}; mean Q_Klingel (Eq. 73)",
                        "below f_free; Q_Klingel 61 %",
                        f"{np.mean(fs < ff) * 100:.0f} % of points below; Q_Klingel "
                        f"{q_empty * 100:.0f} %", bool(np.all(fs < ff)), "",
                        "fig27_klingel.png", _diff(q_empty * 100, 61, "%-points")))
    if laden_down is not None:
        _, _, q = klingel_ratios(laden_down, conicity, a, r0)
        if q.size:
            ql = float(np.mean(q))
            ok = abs(ql - 0.24) <= Q_KLINGEL_TOL and not ql >= q_empty
            out.append(("klingel_laden", "linear estimates (Eq. 71-79)",
                        f"laden hunting: mean Q_Klingel (Eq. 73, {which}) far below the "
                        "empty wagon's (more sliding, sec. 5.2)",
                        f"24 % (± {Q_KLINGEL_TOL * 100:.0f}), empty 61 %",
                        f"{ql * 100:.0f} % ({np.min(q) * 100:.0f}-{np.max(q) * 100:.0f} %), "
                        f"empty {q_empty * 100:.0f} %", bool(ok), "", "fig30_load.png",
                        _diff(ql * 100, 24, "%-points")))
        else:
            out.append(("klingel_laden", "linear estimates (Eq. 71-79)",
                        "laden hunting: mean Q_Klingel (Eq. 73) far below the empty wagon's",
                        "24 %, empty 61 %", "no laden hunting", False,
                        "no oscillation on the laden down-ramp", "fig30_load.png"))
    return out


def _effects(R: Mapping[str, RampResult], add: Callable[..., None]) -> None:
    g = "parameter effects"

    def vc(n: str) -> float:
        return branch_critical_speed(R, n) if n in R else math.nan

    if "empty_down" in R and "laden_down" in R:
        e, l_ = vc("empty_down"), vc("laden_down")
        add("load_vcrit", g, "load raises the critical speed (sec. 5.3)", "73 -> 100 km/h",
            f"{_kmh(e)} -> {_kmh(l_)}", bool(math.isfinite(e) and math.isfinite(l_) and l_ > e),
            fig="fig30_load.png", diff=f"shift {_diff((l_ - e) / KMH, 0, 'km/h')} vs +27 km/h")
        fe, fl = _mean_freq(R["empty_down"]), _mean_freq(R["laden_down"])
        add("load_freq", g, "the laden wagon hunts at a lower frequency (sec. 5.3)",
            "laden lower", f"{fe:.2f} -> {fl:.2f} Hz (mean)",
            bool(math.isfinite(fe) and math.isfinite(fl) and fl < fe), fig="fig30_load.png")
    hs = [n for n in ("laden_down", "laden_h18_down", "laden_h22_down") if n in R]
    if len(hs) == 3:
        f = [_mean_freq(R[n]) for n in hs]
        ok = all(math.isfinite(x) for x in f) and f[0] >= f[1] >= f[2] and f[0] > f[2]
        add("height_freq", g, "higher mass centre lowers the dominating frequency (sec. 5.7)",
            "1.4 > 1.8 > 2.2 m", " > ".join(f"{x:.2f}" for x in f) + " Hz", bool(ok),
            _no_effect(R["laden_down"], R["laden_h22_down"]), "fig42_height.png")
    for load in ("laden", "empty"):
        names = [f"{load}_new_down", f"{load}_down", f"{load}_worn_down"]
        if all(n in R for n in names):
            v = [vc(n) for n in names]
            fin = [x for x in v if math.isfinite(x)]
            spread = (max(fin) - min(fin)) / KMH if len(fin) >= 2 else math.nan
            if len(fin) < len(v) and fin:
                spread = math.inf  # an attractor present in one case, absent in another
            add(f"wear_{load}", g, f"suspension wear cases vary the {load} critical speed "
                "considerably (Table 7, new kx4/ky1, intermediate kx3/ky3, worn kx1/ky5)",
                f"spread >= {CONSIDERABLE:.0f} km/h", " / ".join(_kmh(x) for x in v),
                bool(spread >= CONSIDERABLE), _no_effect(R[names[1]], R[names[0]]),
                f"fig38_39_wear_{load}.png")
    if "laden_down" in R and "laden_rigid_down" in R:
        fx, rg = R["laden_down"], R["laden_rigid_down"]
        af, ar = np.nanmax(fx.acc_amp), np.nanmax(rg.acc_amp)
        add("flex_laden", g, "laden: carbody flexibility raises lateral acceleration (Fig. 36)",
            "flexible > rigid", f"max {af:.2f} vs {ar:.2f} m/s²", bool(af > ar),
            _no_effect(fx, rg), "fig36_flexibility.png")
    if "empty_down" in R and "empty_rigid_down" in R:
        d = abs(vc("empty_down") - vc("empty_rigid_down")) / KMH
        add("flex_empty", g, "empty: flexible vs rigid carbody, small difference (Fig. 36)",
            f"|dv_crit| <= {LIMITED:.0f} km/h",
            f"{_kmh(vc('empty_down'))} vs {_kmh(vc('empty_rigid_down'))}",
            bool(d <= LIMITED) if math.isfinite(d) else None, fig="fig36_flexibility.png",
            diff=f"dv_crit {_diff((vc('empty_rigid_down') - vc('empty_down')) / KMH, 0, 'km/h')}")
    if "laden_down" in R and "laden_previous_down" in R:
        new, prev = R["laden_down"], R["laden_previous_down"]
        m_n, m_p = new.speed / KMH >= 110, prev.speed / KMH >= 110
        an, ap = np.nanmean(new.ws_amp[m_n]) * 1e3, np.nanmean(prev.ws_amp[m_p]) * 1e3
        fn, fp = _mean_freq(new), _mean_freq(prev)
        dv = abs(vc("laden_down") - vc("laden_previous_down")) / KMH
        ok = an > ap and (fn < fp if math.isfinite(fn) and math.isfinite(fp) else False)
        add("previous_model", g, "new vs previous model (Fig. 29): larger wheelset amplitude "
            "above 110 km/h, slightly lower frequency, different critical speed",
            "amp new > prev, f new < prev", f"amp {an:.1f} vs {ap:.1f} mm, f {fn:.2f} vs "
            f"{fp:.2f} Hz, v_crit {_kmh(vc('laden_down'))} vs {_kmh(vc('laden_previous_down'))}"
            f" (|dv| {dv:.0f})", bool(ok), _no_effect(new, prev), "fig29_model.png")
    for load, ref, var, label, fig in (
            ("laden", "laden_down", "laden_play_down", "0.4 mm bearing play", "fig44_45_play"),
            ("empty", "empty_down", "empty_play_down", "0.4 mm bearing play", "fig44_45_play"),
            ("laden", "laden_down", "laden_variable_down", "variable characteristics",
             "fig43_variable")):
        if ref in R and var in R:
            a, b = vc(ref), vc(var)
            d = abs(a - b) / KMH if math.isfinite(a) and math.isfinite(b) else (
                0.0 if not math.isfinite(a) and not math.isfinite(b) else math.inf)
            add(f"{var}", g, f"{load}: {label} has limited influence (sec. 5.8-5.9)",
                f"|dv_crit| <= {LIMITED:.0f} km/h", f"{_kmh(a)} vs {_kmh(b)}",
                bool(d <= LIMITED), fig=f"{fig}.png",
                diff=f"dv_crit {_diff((b - a) / KMH, 0, 'km/h')}")


# --------------------------------------------------------------------------- runs
def run_ontrack(speed: float = 100 * KMH, config: str = "kbps_test", track: str = "qn2",
                seed: int | None = None) -> tuple[dict[str, float], Any]:
    """Thesis sec. 4 / Fig. 37: the loaded test wagon on QN2 track; dominating frequency of
    the lateral carbody acceleration above each wheelset (Welch PSD peak, 0.3-10 Hz)."""
    from wagon_env.analysis.signals import welch_dominant_frequency
    from wagon_env.sim.simulator import Simulator
    from wagon_env.track.track import build_track

    length = float(sum(s.length for s in build_track(track, seed).spec["sections"]))
    sim = Simulator(config, speed=speed, track=track, track_seed=seed)
    sim.reset()
    res = sim.run(length / speed)
    m = res["distance"] > 50.0  # skip the start-up
    fs = 1.0 / float(sim.config["simulation"]["output_interval"])
    acc = res["cb_acc_y"][m]
    return {"freq": welch_dominant_frequency(acc[:, 0], fs),
            "freq_trailing": welch_dominant_frequency(acc[:, 1], fs),
            "rms": float(np.sqrt(np.mean(acc[:, 0] ** 2)))}, res


DT_SIGNALS = (("ws_y", 0, "leading wheelset lateral"), ("cb_acc_y", 0, "carbody lat. acc."),
              ("Y", 1, "Y11r"), ("Q", 1, "Q11r"))
#: EN 14363 processing of the wheel-rail forces: 20 Hz low-pass before any statistic
FORCE_LOWPASS_HZ = 20.0


def lowpass(x: np.ndarray, fs: float, fc: float = FORCE_LOWPASS_HZ) -> np.ndarray:
    """Zero-phase 4th-order Butterworth low-pass (EN 14363 force processing)."""
    from scipy.signal import butter, sosfiltfilt

    return sosfiltfilt(butter(4, fc, fs=fs, output="sos"), x)


def dt_rms_rows(config: str = "kbps_empty", speeds_kmh: Sequence[float] = (80, 120, 160),
                duration: float = 8.0, dt: float | None = None) -> list[dict[str, Any]]:
    """Step-size study: RMS (about the mean) of a few outputs over ``duration`` s on the kick
    track with dt and dt/2, relative change per output and speed (DESIGN.md: < 1 %).

    Every RK4 step is recorded (no aliasing by the output interval). The wheel-rail forces
    are judged as EN 14363 evaluates them, after a 20 Hz low-pass: their unfiltered RMS is
    dominated by the 300-500 Hz wheel-on-rail vertical mode (Hertz stiffness against the
    175 kg rail mass), which no running-behaviour statistic uses; those raw rows are listed
    too, marked ``criterion = False``.
    """
    from wagon_env.sim.simulator import Simulator
    from wagon_env.vehicle.params import load_config

    base = dt or float(load_config(config)["simulation"]["dt"])
    rows = []
    for v in speeds_kmh:
        rms: dict[float, dict[str, float]] = {}
        for h in (base, 0.5 * base):
            sim = Simulator(config, speed=v * KMH, track="tangent_kick",
                            overrides={"simulation.dt": h, "simulation.output_interval": h})
            sim.reset()
            res = sim.run(duration)
            vals = {}
            for f, k, name in DT_SIGNALS:
                sig = np.asarray(res[f][:, k], dtype=float)
                if f in ("Y", "Q"):
                    vals[f"{name} (raw)"] = float(np.std(sig))
                    sig = lowpass(sig, 1.0 / h)
                    name = f"{name} (20 Hz low-pass)"
                vals[name] = float(np.std(sig))
            rms[h] = vals
        for name in rms[base]:
            a, b = rms[base][name], rms[0.5 * base][name]
            rows.append({"speed_kmh": v, "signal": name, "rms_dt": a, "rms_dt2": b,
                         "rel_change": (a - b) / b if b else 0.0,
                         "criterion": not name.endswith("(raw)")})
    return rows
