"""Where the laden carbody-hunting attractor exists: a coarse down-ramp per parameter variant.

The ramp method of thesis ch. 5 (kick, settle, next speed from the last state), started at
``SCAN_VMAX_KMH`` = 250 km/h instead of 160 so that a critical speed pushed above the
thesis' range is still found, with ``SCAN_STEP_KMH`` steps down to 50 km/h. Scanned, one at
a time from the laden reference (kx3/ky3, h 1.4 m): the mass-centre height (sec. 5.7), the
roll moment arm h - h_link of the lateral link force at constant height and at constant roll
inertia (Eq. 67-68, 76), the leaf-spring yaw friction mu_lsa (Eq. 83) and the
lateral-element offset a_al (Fig. 18) that the previous model sets to zero (sec. 3.1.9).

It answers why a variant's 160 km/h down-ramp finds no attractor (targets "mass-centre
height" and "previous model" of docs/VALIDATION.md) with measured critical speeds instead of
a guess. Pure functions of the results except :func:`existence_cases`.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wagon_env.analysis.limit_cycle import (
    KMH,
    ConvergenceCriterion,
    RampCase,
    RampResult,
    ramp_settings,
)

SCAN_VMAX_KMH = 250.0  # km/h, start of the scan ramps (the laden reference hunts there too)
SCAN_VMIN_KMH = 50.0
SCAN_STEP_KMH = 5.0
THESIS_VMAX_KMH = 160.0  # km/h, start of the thesis' ramps
CONFIG = "kbps_laden"


@functools.lru_cache(maxsize=1)
def nominal() -> dict[str, float]:
    """Reference values of the scanned parameters, read from the configs: mass-centre height
    ``h`` [m], ``link`` height [m], roll ``arm`` h - h_link [m], ``mu_lsa`` [-], ``a_al`` [m]."""
    from wagon_env.vehicle.params import load_config, suspension_cases

    cfg = load_config(CONFIG)
    susp = suspension_cases(cfg)
    h = float(cfg["carbody"]["mass_centre_height"])
    link = float(cfg["geometry"]["link_height"])
    return {"h": h, "link": link, "arm": h - link,
            "mu_lsa": float(susp["yaw_coupling"]["mu_lsa"]),
            "a_al": float(susp["geometry"]["a_al"])}


@dataclass(frozen=True)
class Variant:
    """One scanned variant: cache ``name``, scanned ``group``, its x ``value``, overrides."""

    name: str
    group: str
    value: float
    overrides: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""


def _h(h: float, **extra: Any) -> dict[str, Any]:
    return {"carbody.mass_centre_height": h, **extra}


#: mass-centre height whose roll arm is swapped with the reference's: the highest scanned
#: height for which both swaps keep the link height inside its allowed range (0.5-1.5 m)
ARM_PARTNER = 1.7
#: reference link height [m] (configs kbps_base, geometry.link_height; checked in the tests)
LINK_REF = 1.2

#: the reference (no overrides: h 1.4 m, link height 1.2 m) and one change each; the arm
#: variants keep h - h_link of the other height (checked against the configs in the tests)
VARIANTS: list[Variant] = (
    [Variant("exist_h14", "h", 1.4, {}, "h = 1.4 m")]
    + [Variant(f"exist_h{round(h * 10):02d}", "h", h, _h(h), f"h = {h:g} m")
       for h in (1.5, 1.6, 1.7, 1.8, 2.2)]
    + [Variant("exist_h17_armref", "arm", round(1.4 - LINK_REF, 3),
               _h(ARM_PARTNER, **{"geometry.link_height": round(ARM_PARTNER - 1.4 + LINK_REF, 3)}),
               f"h = {ARM_PARTNER:g} m, h_link = {ARM_PARTNER - 1.4 + LINK_REF:g} m "
               f"(arm {1.4 - LINK_REF:g} m as at 1.4 m)"),
       Variant("exist_h14_arm17", "arm", round(ARM_PARTNER - LINK_REF, 3),
               {"geometry.link_height": round(1.4 - ARM_PARTNER + LINK_REF, 3)},
               f"h = 1.4 m, h_link = {1.4 - ARM_PARTNER + LINK_REF:g} m "
               f"(arm {ARM_PARTNER - LINK_REF:g} m as at {ARM_PARTNER:g} m)"),
       Variant("exist_h18_jxx14", "inertia", 1.8, _h(1.8, **{"carbody.low_height": 1.4}),
               "h = 1.8 m, roll inertia of h = 1.4 m (h_low 1.4 m)")]
    + [Variant(f"exist_mu{round(m * 10):02d}", "mu_lsa", m, {"suspension_cases.mu_lsa": m},
               f"mu_lsa = {m:g}") for m in (0.0, 0.1, 0.2, 0.3)]
    + [Variant(f"exist_aal{round(a * 100):03d}", "a_al", a, {"suspension_cases.a_al": a},
               f"a_al = {a:g} m") for a in (0.0, 0.4, 0.6)]
    + [Variant("exist_previous", "model", 0.0, {"suspension_cases.model": "previous"},
               "previous model (a_al = 0, mu_lsa = 0)")]
)


def existence_cases(convergence: ConvergenceCriterion | None = None,
                    step_kmh: float = SCAN_STEP_KMH) -> list[RampCase]:
    """The variants as down-ramps 250 -> 50 km/h (cached and run like the validation ramps)."""
    crit = convergence or ConvergenceCriterion()
    settings = ramp_settings("down", SCAN_VMIN_KMH, SCAN_VMAX_KMH, step_kmh, convergence=crit)
    return [RampCase(v.name, CONFIG, dict(v.overrides), "down", "tangent_kick", settings)
            for v in VARIANTS]


@dataclass(frozen=True)
class Row:
    """Measured outcome of one variant's scan ramp (SI; NaN where nothing oscillates)."""

    variant: Variant
    v_crit: float       # m/s, lowest speed with a surviving oscillation (NaN: none)
    classes: tuple[str, ...]    # attractor classes found on the ramp
    points: tuple[tuple[float, float, float], ...] = ()  # (speed, amp, freq) carbody points

    @property
    def hunts(self) -> bool:
        return "carbody" in self.classes

    @property
    def amp(self) -> tuple[float, float]:
        """Leading-wheelset amplitude range [m] of the carbody-hunting points."""
        return _span([q[1] for q in self.points])

    @property
    def freq(self) -> tuple[float, float]:
        """Frequency range [Hz] of the carbody-hunting points."""
        return _span([q[2] for q in self.points])

    @property
    def below_thesis_range(self) -> bool:
        """Hunting reachable on the thesis' 160 km/h ramp (critical speed <= 160 km/h)."""
        return bool(math.isfinite(self.v_crit) and self.v_crit <= THESIS_VMAX_KMH * KMH + 1e-6)


def _span(values: Sequence[float]) -> tuple[float, float]:
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    return (float(x.min()), float(x.max())) if x.size else (math.nan, math.nan)


def rows(results: Mapping[str, RampResult]) -> list[Row]:
    """One :class:`Row` per variant present in ``results`` (by name), in VARIANTS order."""
    out = []
    for v in VARIANTS:
        r = results.get(v.name)
        if r is None or len(r) == 0:
            continue
        m = r.where("carbody")
        classes = tuple(sorted({c for c in r.attractor if c not in ("none", "failed")}))
        pts = tuple((float(a), float(b), float(c))
                    for a, b, c in zip(r.speed[m], r.ws_amp[m], r.freq[m]))
        out.append(Row(v, r.critical_speed, classes, pts))
    return out


def _group(rs: Sequence[Row], group: str) -> list[Row]:
    return [r for r in rs if r.variant.group == group]


def reference(rs: Sequence[Row]) -> Row | None:
    """The row of the unchanged reference (the variant without overrides)."""
    return next((r for r in rs if not r.variant.overrides), None)


def _vc(r: Row) -> str:
    return f"{r.v_crit / KMH:.0f}" if math.isfinite(r.v_crit) else f"none to {SCAN_VMAX_KMH:g}"


def _outcome(r: Row) -> str:
    if not r.hunts:
        return f"no carbody hunting to {SCAN_VMAX_KMH:g} km/h"
    return (f"v_crit {_vc(r)} km/h, {r.amp[0] * 1e3:.1f}-{r.amp[1] * 1e3:.1f} mm, "
            f"{r.freq[0]:.2f}-{r.freq[1]:.2f} Hz")


def _series(rs: Sequence[Row], name: str, unit: str) -> str:
    return (f"{name} = " + "/".join(f"{r.variant.value:g}" for r in rs) + f"{unit}: v_crit "
            + "/".join(_vc(r) for r in rs) + " km/h")


def _preamble() -> str:
    return (f"down-ramps from {SCAN_VMAX_KMH:g} km/h ({SCAN_STEP_KMH:g} km/h steps, one change "
            "at a time from the reference)")


def common_frequencies(rs: Sequence[Row]) -> tuple[float, float, list[float]]:
    """Mean carbody-hunting frequency of each row over the speeds at which all of them hunt:
    (lowest common speed, highest, [mean frequency per row]); NaNs if there is none."""
    sets = [{round(p[0] / KMH, 3): p[2] for p in r.points} for r in rs]
    common = sorted(set.intersection(*(set(d) for d in sets))) if sets else []
    if not common:
        return math.nan, math.nan, [math.nan] * len(rs)
    return common[0], common[-1], [float(np.mean([d[v] for v in common])) for d in sets]


def height_text(rs: Sequence[Row], thesis_ramp_found: Mapping[float, bool] | None = None
                ) -> str:
    """Why the higher mass centre finds no attractor on the 160 km/h ramp (scan rows);
    ``thesis_ramp_found``: h -> whether the validation ramp from 160 km/h found hunting."""
    hs = _group(rs, "h")
    if not hs:
        return ""
    parts = [_preamble() + ": " + _series(hs, "h", " m")]
    by_h = {r.variant.value: r for r in hs}
    arm = {r.variant.name: r for r in _group(rs, "arm")}
    inertia = _group(rs, "inertia")
    same, swapped = arm.get("exist_h17_armref"), arm.get("exist_h14_arm17")
    if same is not None and swapped is not None:
        parts.append(f"h = {ARM_PARTNER:g} m with the arm h - h_link of 1.4 m "
                     f"({same.variant.value:g} m): v_crit {_vc(same)} km/h; h = 1.4 m with the "
                     f"arm of {ARM_PARTNER:g} m ({swapped.variant.value:g} m): v_crit "
                     f"{_vc(swapped)} km/h")
    if inertia:
        parts.append(f"h = 1.8 m with the roll inertia of 1.4 m: v_crit {_vc(inertia[0])} km/h")
    ref, h18, partner = reference(rs), by_h.get(1.8), by_h.get(ARM_PARTNER)
    text = "; ".join(parts)

    def near(a: Row, b: Row) -> bool:
        both = math.isfinite(a.v_crit) and math.isfinite(b.v_crit)
        return both and abs(a.v_crit - b.v_crit) <= 10.0 * KMH

    if (ref is not None and partner is not None and same is not None and swapped is not None
            and near(same, ref) and near(swapped, partner) and not near(ref, partner)):
        text += (". The critical speed follows the roll moment arm of the lateral link force "
                 "(the lower-sway coupling of Eq. 76), not the height or the roll inertia; the "
                 f"link height {LINK_REF:g} m is the bracket pin height of Eq. 61-62")
    if (h18 is not None and h18.below_thesis_range and thesis_ramp_found is not None
            and thesis_ramp_found.get(1.8) is False):
        text += (f". With h = 1.8 m the attractor exists down to {_vc(h18)} km/h but the "
                 "kick at 160 km/h does not reach it, so the thesis-method ramp finds none")
    if ref is not None and h18 is not None and ref.hunts and h18.hunts:
        lo, hi, (f14, f18) = common_frequencies([ref, h18])
        if math.isfinite(lo):
            text += (f"; at the speeds where both hunt ({lo:.0f}-{hi:.0f} km/h) the mean "
                     f"frequency is {f14:.2f} Hz at h = 1.4 m and {f18:.2f} Hz at 1.8 m"
                     + (" (lower, as in the thesis)" if f18 < f14 else
                        " (not lower, unlike the thesis)"))
    h22 = by_h.get(2.2)
    if h22 is not None and not h22.hunts:
        text += f"; h = 2.2 m: no carbody hunting down from {SCAN_VMAX_KMH:g} km/h"
    return text


def coupling_text(rs: Sequence[Row]) -> str:
    """Why the previous model has no attractor on the 160 km/h ramp (mu_lsa / a_al scan)."""
    ref = reference(rs)
    parts = []
    for group, unit in (("mu_lsa", ""), ("a_al", " m")):
        g = _group(rs, group)
        if g:
            if ref is not None:  # the reference at this parameter's nominal value
                at = Variant(ref.variant.name, group, nominal()[group])
                g = sorted(g + [Row(at, ref.v_crit, ref.classes, ref.points)],
                           key=lambda r: r.variant.value)
            parts.append(_series(g, group, unit))
    prev = _group(rs, "model")
    if prev:
        parts.append(f"previous model: {_outcome(prev[0])}")
        if ref is not None and ref.hunts:
            parts[-1] += f" (new model {_outcome(ref)})"
            if prev[0].hunts and prev[0].amp[1] < ref.amp[0]:
                parts[-1] += ": smaller wheelset amplitude than the new model, as in the thesis"
    if not parts:
        return ""
    text = _preamble() + ": " + "; ".join(parts)
    if prev and not prev[0].below_thesis_range:
        text += (". Weaker wheelset-carbody yaw coupling (leaf-spring yaw friction, Eq. 83, "
                 "and offset lateral elements, Fig. 18) raises the laden critical speed; the "
                 f"previous model removes both and its attractor lies above the thesis' "
                 f"{THESIS_VMAX_KMH:g} km/h, where in the thesis it hunts below 160 km/h "
                 "(Q_Klingel 35 %)")
    return text


def border_text(rs: Sequence[Row]) -> str:
    """One sentence for the fold-sensitivity targets: how far the reference's critical speed
    moves for small changes of the yaw coupling and the roll arm."""
    ref = reference(rs)
    if ref is None or not math.isfinite(ref.v_crit):
        return ""
    shifts = []
    for group in ("h", "mu_lsa", "a_al"):  # the smallest change of each parameter
        value = nominal()[group]
        g = [r for r in _group(rs, group) if r is not ref and r.variant.value != value
             and math.isfinite(r.v_crit)]
        if g:
            r = min(g, key=lambda r: abs(r.variant.value - value))
            shifts.append(f"{r.variant.label}: {(r.v_crit - ref.v_crit) / KMH:+.0f} km/h")
    if not shifts:
        return ""
    return ("the laden critical speed is sensitive to the yaw coupling and the roll arm (scan, "
            + ", ".join(shifts[:4]) + "), so small changes of the suspension such as bearing "
            "play or variable characteristics move its fold too")


def plot_existence(rs: Sequence[Row], path: str | os.PathLike) -> None:
    """Laden critical speed per scanned parameter: filled = carbody hunting found (at its
    critical speed), open at the top = no hunting down from 250 km/h."""
    from wagon_env.analysis.plots import _plt
    from wagon_env.io import atomic_savefig

    plt = _plt()
    groups = [("h", "mass-centre height h [m]"),
              ("arm", "roll moment arm h - h_link [m]"),
              ("mu_lsa", "leaf-spring yaw friction mu_lsa [-]"),
              ("a_al", "lateral-element offset a_al [m]")]
    nom = nominal()
    ref = reference(rs)
    top = SCAN_VMAX_KMH + 15.0
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.4), sharey=True)
    for ax, (group, xlabel) in zip(axes, groups):
        pts = [(r.variant.value, r, "s" if group == "arm" else "o") for r in _group(rs, group)]
        if group == "arm":  # the height variants at their arm (link height kept)
            pts += [(r.variant.value - nom["link"], r, "o") for r in _group(rs, "h")]
        elif ref is not None and group != "h":
            pts.append((nom[group], ref, "o"))
        for x, r, marker in sorted(pts, key=lambda t: t[0]):
            colour = "tab:blue" if marker == "o" else "tab:red"
            found = r.hunts and math.isfinite(r.v_crit)
            y = r.v_crit / KMH if found else top
            ax.plot(x, y, marker, ms=9, color=colour, mfc=colour if found else "white")
            if found:
                ax.annotate(f"{r.amp[1] * 1e3:.1f} mm", (x, y), textcoords="offset points",
                            xytext=(0, 8), ha="center", fontsize=8, color=colour)
        ax.axhline(THESIS_VMAX_KMH, color="k", ls="--", lw=0.8)
        ax.axhspan(90, 110, color="tab:green", alpha=0.12)
        ax.axvline(nom[group], color="gray", ls=":", lw=1)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    axes[1].set_title("circles: h varied; squares: link height varied", fontsize=9)
    axes[0].set_ylabel("laden critical speed [km/h]")
    axes[0].set_ylim(40, top + 20)
    axes[0].text(axes[0].get_xlim()[0], THESIS_VMAX_KMH + 3, " thesis ramps start here",
                 fontsize=8)
    fig.suptitle(f"kbps_laden 22.5 t, down-ramps from {SCAN_VMAX_KMH:g} km/h: filled = "
                 f"critical speed (max. amplitude), open at {top:g} = no carbody hunting; "
                 "green = thesis 100 ± 10 km/h; dotted = reference")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)
