"""Where the laden carbody-hunting attractor exists: one kicked speed per parameter variant.

The ramp method of thesis ch. 5 at a single speed (``SCAN_SPEED_KMH``, inside the nominal
laden attractor band): kick on ideal tangent track, settle with the ramp's convergence
criterion, measure and classify as a ramp point. Scanned, one at a time from the laden
reference (kx3/ky3, h 1.4 m): the mass-centre height (sec. 5.7), the roll moment arm
h - h_link of the lateral link force at constant height and at constant roll inertia
(Eq. 67-68, 76), the leaf-spring yaw friction mu_lsa (Eq. 83) and the lateral-element offset
a_al (Fig. 18) that the previous model sets to zero (sec. 3.1.9).

It answers why a variant's down-ramp finds no attractor (targets "mass-centre height" and
"previous model" of docs/VALIDATION.md) with measured numbers instead of a guess.
Pure functions of the results except :func:`existence_cases`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from wagon_env.analysis.limit_cycle import (
    KMH,
    ConvergenceCriterion,
    RampCase,
    RampResult,
    RampSettings,
)

SCAN_SPEED_KMH = 130.0  # km/h: mid-band of the laden carbody-hunting attractor (108-160 km/h)
CONFIG = "kbps_laden"
NOMINAL_H = 1.4        # m, kbps_laden mass-centre height
NOMINAL_LINK = 0.90    # m, kbps_base geometry.link_height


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


VARIANTS: list[Variant] = (
    [Variant(f"exist_h{round(h * 10):02d}", "h", h, _h(h) if h != NOMINAL_H else {},
             f"h = {h:g} m") for h in (1.4, 1.5, 1.6, 1.7, 1.8, 2.2)]
    + [Variant("exist_h18_arm05", "arm", 0.5,
               _h(1.8, **{"geometry.link_height": NOMINAL_LINK + 0.4}),
               "h = 1.8 m, h_link = 1.3 m (arm 0.5 m as at 1.4 m)"),
       Variant("exist_h14_arm09", "arm", 0.9, {"geometry.link_height": NOMINAL_LINK - 0.4},
               "h = 1.4 m, h_link = 0.5 m (arm 0.9 m as at 1.8 m)"),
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
                    speed_kmh: float = SCAN_SPEED_KMH) -> list[RampCase]:
    """The variants as one-speed :class:`RampCase` (cached and run like the ramps)."""
    crit = convergence or ConvergenceCriterion()
    settings = RampSettings(speeds=(speed_kmh * KMH,), convergence=crit)
    return [RampCase(v.name, CONFIG, dict(v.overrides), "down", "tangent_kick", settings)
            for v in VARIANTS]


@dataclass(frozen=True)
class Row:
    """Measured outcome of one variant (SI)."""

    variant: Variant
    ws_amp: float     # m, leading wheelset lateral amplitude after settling
    freq: float       # Hz, dominating carbody lateral acceleration frequency (NaN at rest)
    attractor: str    # class of the settled motion (attractors.classify)
    status: str       # convergence status

    @property
    def hunts(self) -> bool:
        return self.attractor == "carbody"


def rows(results: Mapping[str, RampResult]) -> list[Row]:
    """One :class:`Row` per variant present in ``results`` (by name), in VARIANTS order."""
    out = []
    for v in VARIANTS:
        r = results.get(v.name)
        if r is None or len(r) == 0:
            continue
        out.append(Row(v, float(r.ws_amp[0]), float(r.freq[0]), r.attractor[0], r.status[0]))
    return out


def _group(rs: Sequence[Row], group: str) -> list[Row]:
    return [r for r in rs if r.variant.group == group]


def _outcome(r: Row) -> str:
    if r.hunts:
        return f"{r.ws_amp * 1e3:.1f} mm, {r.freq:.2f} Hz"
    return "at rest" if r.attractor == "none" else r.attractor


def _values(rs: Sequence[Row], unit: str) -> str:
    return "/".join(f"{r.variant.value:g}" for r in rs) + f" {unit}" if rs else "-"


def height_text(rs: Sequence[Row]) -> str:
    """Why the higher mass centre has no attractor, from the scan (empty string if absent)."""
    hs = _group(rs, "h")
    if not hs:
        return ""
    yes, no = [r for r in hs if r.hunts], [r for r in hs if not r.hunts]
    parts = [f"scan at {SCAN_SPEED_KMH:g} km/h (kicked): carbody hunting at h = "
             f"{_values(yes, 'm')}"]
    if yes:
        parts[-1] += (" (" + " / ".join(f"{r.freq:.2f}" for r in yes) + " Hz"
                      + (", falling with h as in the thesis" if len(yes) > 1 and all(
                          a.freq > b.freq for a, b in zip(yes, yes[1:])) else "") + ")")
    parts.append(f"at rest at h = {_values(no, 'm')}")
    arm = {r.variant.value: r for r in _group(rs, "arm")}
    inertia = _group(rs, "inertia")
    if 0.5 in arm and 0.9 in arm:
        parts.append(f"h = 1.8 m with the arm h - h_link kept at 0.5 m: "
                     f"{_outcome(arm[0.5])}; h = 1.4 m with the arm of 1.8 m (0.9 m): "
                     f"{_outcome(arm[0.9])}")
    if inertia:
        parts.append(f"h = 1.8 m with the roll inertia of 1.4 m: {_outcome(inertia[0])}")
    text = "; ".join(parts)
    if 0.5 in arm and 0.9 in arm and arm[0.5].hunts and not arm[0.9].hunts:
        text += (". So the roll moment arm of the lateral link force (the lower-sway "
                 "coupling of Eq. 76), not the larger roll inertia, removes the laden "
                 "attractor; the link height 0.9 m is an estimate (Fig. 6) and this model's "
                 "attractor is more fragile in it than the thesis', where h = 1.8 m still "
                 "hunts like 1.4 m")
    return text


def coupling_text(rs: Sequence[Row]) -> str:
    """Why the previous model has no attractor, from the mu_lsa / a_al scan."""
    parts = []
    for group, name, unit, nominal in (("mu_lsa", "mu_lsa", "", 0.4),
                                       ("a_al", "a_al", " m", 0.75)):
        g = _group(rs, group)
        if not g:
            continue
        yes = [r.variant.value for r in g if r.hunts] + [nominal]
        no = [r.variant.value for r in g if not r.hunts]
        parts.append(f"{name} = " + "/".join(f"{x:g}" for x in sorted(yes)) + f"{unit} hunts, "
                     + ("/".join(f"{x:g}" for x in sorted(no)) + f"{unit} at rest"
                        if no else "none at rest"))
    prev = _group(rs, "model")
    if prev:
        parts.append(f"previous model: {_outcome(prev[0])}")
    if not parts:
        return ""
    return (f"scan at {SCAN_SPEED_KMH:g} km/h (kicked), one change at a time from the new "
            "model: " + "; ".join(parts) + ". The laden attractor needs both couplings of "
            "the new model (the leaf-spring yaw friction, Eq. 83, and the offset lateral "
            "elements, Fig. 18); the previous model removes both. In the thesis the previous "
            "model still hunts (Q_Klingel 35 %), so this model's laden attractor sits closer "
            "to the border of its existence than the thesis'")


def border_text(rs: Sequence[Row]) -> str:
    """One sentence for the fold-sensitivity targets: how close the reference is to the
    border of the attractor's existence."""
    mu = [r for r in _group(rs, "mu_lsa") if not r.hunts]
    hs = [r for r in _group(rs, "h") if not r.hunts]
    bits = []
    if mu:
        bits.append(f"mu_lsa {max(r.variant.value for r in mu):g} instead of 0.4")
    if hs:
        bits.append(f"h {min(r.variant.value for r in hs):g} m instead of 1.4 m")
    if not bits:
        return ""
    return ("the reference lies close to the border of the attractor's existence (scan: "
            + " or ".join(bits) + " removes it at "
            f"{SCAN_SPEED_KMH:g} km/h), where a fold moves far for a small change")


def plot_existence(rs: Sequence[Row], path: str | os.PathLike) -> None:
    """Amplitude of the settled motion per scanned parameter (filled: carbody hunting)."""
    from wagon_env.analysis.plots import _plt
    from wagon_env.io import atomic_savefig

    plt = _plt()
    groups = [("h", "mass-centre height h [m]"),
              ("arm", "roll moment arm h - h_link [m]"),
              ("mu_lsa", "leaf-spring yaw friction mu_lsa [-]"),
              ("a_al", "lateral-element offset a_al [m]")]
    nominal = {"h": NOMINAL_H, "arm": NOMINAL_H - NOMINAL_LINK, "mu_lsa": 0.4, "a_al": 0.75}
    ref = next((r for r in rs if r.variant.group == "h" and r.variant.value == NOMINAL_H), None)
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.2), sharey=True)
    for ax, (group, xlabel) in zip(axes, groups):
        pts = [(r.variant.value, r, "s") for r in _group(rs, group)]
        if group == "arm":  # the height variants at their arm (link height kept)
            pts += [(r.variant.value - NOMINAL_LINK, r, "o") for r in _group(rs, "h")]
        elif ref is not None and group != "h":
            pts.append((nominal[group], ref, "o"))
        if group != "arm":
            pts = [(x, r, "o") for x, r, _ in pts]
        for x, r, marker in sorted(pts, key=lambda t: t[0]):
            amp = r.ws_amp * 1e3 if math.isfinite(r.ws_amp) else 0.0
            ax.plot(x, amp, marker, ms=9, color="tab:blue" if marker == "o" else "tab:red",
                    mfc=("tab:blue" if marker == "o" else "tab:red") if r.hunts else "white")
            if r.hunts:
                ax.annotate(f"{r.freq:.2f} Hz", (x, amp), textcoords="offset points",
                            xytext=(0, 8), ha="center", fontsize=8)
        ax.axvline(nominal[group], color="gray", ls=":", lw=1)
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
    axes[1].set_title("circles: h varied; squares: link height varied", fontsize=9)
    axes[0].set_ylabel("leading wheelset amplitude [mm]")
    axes[0].set_ylim(-0.5, 8.0)
    fig.suptitle(f"kbps_laden 22.5 t at {SCAN_SPEED_KMH:g} km/h after the kick: filled = "
                 "carbody hunting, open = back at rest; dotted = reference")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)
