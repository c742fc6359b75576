"""Linear stability of the wagon on ideal tangent track: eigenvalues, named modes, v_lin.

The model linearised at steady rolling (``analysis.linearise``, friction elements stuck,
contact centred) has eigenvalues lambda = sigma + i omega; a mode is named by the state groups
that carry most of its kinetic energy (mass or inertia times |eigenvector entry|^2 per
position). The linear critical speed v_lin (thesis Fig. 24) is the lowest speed at which a
mode's real part crosses zero; it is interpolated between sweep points and refined by bisection.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wagon_env.analysis.linearise import LinearModel, LinearModelBuilder
from wagon_env.units import KMH_PER_M_S

#: modes above this frequency (track, contact, leaf-spring yaw) are not reported [Hz]
MAX_FREQUENCY = 30.0
#: eigenvalues below this magnitude are rigid-body modes (longitudinal position, spin) [1/s]
RIGID_BODY = 1e-3
#: a real part above this counts as unstable [1/s] (numerical zero of the rigid modes ~1e-8)
UNSTABLE = 1e-4
#: a state is listed among the dominant states from this share of the weighted eigenvector
DOMINANT_SHARE = 0.10
#: a second state group with this share is added to the mode name ("... + carbody yaw")
SECOND_SHARE = 0.25


@dataclass(frozen=True)
class Mode:
    """One eigenvalue at one speed (upper half plane only)."""

    speed: float            # m/s
    eigenvalue: complex     # 1/s
    name: str
    dominant_states: tuple[str, ...]
    shares: tuple[float, ...]

    @property
    def frequency(self) -> float:
        """Damped frequency [Hz]."""
        return abs(self.eigenvalue.imag) / (2.0 * math.pi)

    @property
    def damping_ratio(self) -> float:
        """zeta = -sigma / |lambda| (negative: unstable)."""
        return -self.eigenvalue.real / abs(self.eigenvalue)

    @property
    def growth_rate(self) -> float:
        """sigma [1/s]."""
        return self.eigenvalue.real


def modal_masses(P: np.ndarray) -> np.ndarray:
    """Mass or inertia [kg, kg m^2] of every position entry: kinetic energy ~ m |q|^2."""
    from wagon_env.sim import layout as L
    from wagon_env.vehicle import pindex as p

    m = np.empty(L.N_POS)
    m[:L.N_CB] = [P[p.M_C], P[p.M_C], P[p.M_C], P[p.J_CX], P[p.J_CY], P[p.J_CZ],
                  P[p.J_TWIST], P[p.M_BEND]]
    for ws in range(L.N_WS):
        i = L.ws(ws, 0)
        m[i:i + L.N_WS_POS] = [P[p.M_W], P[p.M_W], P[p.M_W], P[p.J_WX], P[p.J_WZ]]
    for k in range(L.N_BOX):
        m[L.ls(k, L.LS_Y)] = P[p.M_LS]
        m[L.ls(k, L.LS_YAW)] = P[p.J_LS]
    for w in range(L.N_WS):
        for dof in (L.TR_LY, L.TR_LZ, L.TR_RY, L.TR_RZ):
            m[L.tr(w, dof)] = P[p.TR_MR]
        m[L.tr(w, L.TR_SY)] = P[p.TR_MS]
    return np.maximum(m, 1e-9)


def _group(name: str) -> str:
    body, dof = name.split(".", 1)
    dof = dof.removesuffix("_dot")
    if body.startswith("track"):
        return "track"
    if body.startswith("leafspring"):  # sits on the axlebox: lateral moves with the wheelset
        return "wheelset lateral" if dof == "y" else "leaf spring yaw"
    if body.startswith("damper"):
        return "damper"
    if dof == "spin":
        return "wheelset spin"
    if dof == "x":
        return "longitudinal"
    if body.startswith("wheelset"):
        return {"y": "wheelset lateral", "yaw": "wheelset lateral", "z": "wheelset vertical",
                "roll": "wheelset vertical"}[dof]
    return {"y": "carbody sway", "roll": "carbody sway", "yaw": "carbody yaw",
            "z": "carbody bounce", "pitch": "carbody pitch", "twist": "carbody torsion",
            "bend": "carbody bending"}[dof]


def name_mode(vector: np.ndarray, P: np.ndarray, names: Sequence[str],
              oscillatory: bool = True) -> tuple[str, tuple[str, ...], tuple[float, ...]]:
    """(mode name, dominant states, their shares) of one eigenvector; ``oscillatory``:
    complex eigenvalue (a real one is named "aperiodic")."""
    from wagon_env.sim import layout as L
    from wagon_env.vehicle import pindex as p

    energy = modal_masses(P) * np.abs(vector[:L.N_POS]) ** 2
    if energy.sum() < 1e-6 * float(np.sum(np.abs(vector) ** 2)):  # first-order mode
        energy = np.abs(vector) ** 2
        labels = list(names)
    else:
        labels = list(names[:L.N_POS])
    share = energy / energy.sum()
    order = np.argsort(-share)
    dominant = [i for i in order[:4] if share[i] >= DOMINANT_SHARE] or [int(order[0])]
    groups: dict[str, float] = {}
    for i, s in enumerate(share):
        groups[_group(labels[i])] = groups.get(_group(labels[i]), 0.0) + float(s)
    ranked = sorted(groups, key=groups.__getitem__, reverse=True)
    top = ranked[0]
    name = top
    if top == "wheelset lateral" and not oscillatory:
        name = "wheelset lateral/yaw (aperiodic)"
    elif top == "wheelset lateral":
        y0, y1 = vector[L.ws(0, L.WS_Y)], vector[L.ws(1, L.WS_Y)]
        phase = "in phase" if (y0 * np.conj(y1)).real >= 0 else "anti-phase"
        name = f"wheelset hunting ({phase})"
    elif top == "carbody sway":
        y, roll = vector[L.CB_Y], vector[L.CB_ROLL]
        # lateral displacement at height z: y - (z - h_cg) roll; zero at the roll centre
        centre = P[p.H_CG] + (y / roll).real if abs(roll) > 0 else math.inf
        name = "carbody lower sway" if centre < P[p.H_CG] else "carbody upper sway"
    if len(ranked) > 1 and groups[ranked[1]] >= SECOND_SHARE:
        name += f" + {ranked[1]}"
    return (name, tuple(labels[i] for i in dominant),
            tuple(float(share[i]) for i in dominant))


def modes_of(model: LinearModel, max_frequency: float = MAX_FREQUENCY) -> list[Mode]:
    """Named modes (upper half plane, no rigid-body modes, below ``max_frequency``)."""
    lam, vec = np.linalg.eig(model.A)
    out = []
    for k in np.argsort(lam.imag):
        ev = complex(lam[k])
        if ev.imag < 0 or abs(ev) < RIGID_BODY or abs(ev) > 2.0 * math.pi * max_frequency:
            continue
        name, dom, share = name_mode(vec[:, k], model.P, model.names, ev.imag > 0)
        out.append(Mode(model.speed, ev, name, dom, share))
    return sorted(out, key=lambda m: (m.frequency, m.growth_rate))


@dataclass(frozen=True)
class StabilitySweep:
    """Modes over a speed sweep and the linear critical speed found in it."""

    config: str
    overrides: dict[str, Any]
    speeds: np.ndarray                   # m/s
    modes: list[list[Mode]]              # per speed
    critical_speed: float                # m/s, nan when no mode goes unstable in the range
    critical_mode: Mode | None           # the unstable mode just above critical_speed

    def summary(self) -> str:
        """``linear critical speed: X km/h (mode ...)`` or ``... above Y km/h``."""
        if self.critical_mode is None:
            return f"linear critical speed: above {self.speeds[-1] * KMH_PER_M_S:.0f} km/h"
        m = self.critical_mode
        return (f"linear critical speed: {self.critical_speed * KMH_PER_M_S:.1f} km/h "
                f"(mode {m.name}, {m.frequency:.2f} Hz; {', '.join(m.dominant_states)})")


def max_growth(builder: LinearModelBuilder, speed: float) -> tuple[float, Mode]:
    """Largest real part [1/s] at ``speed`` and its mode."""
    m = max(modes_of(builder.at(speed)), key=lambda mode: mode.growth_rate)
    return m.growth_rate, m


def stability_sweep(config: str | Mapping[str, Any], speeds: Sequence[float],
                    overrides: Mapping[str, Any] | None = None, refine: bool = True,
                    builder: LinearModelBuilder | None = None,
                    progress: bool = False) -> StabilitySweep:
    """Eigen-analysis at every speed [m/s]; ``refine``: bisect the first stability crossing
    to 0.05 km/h."""
    speeds = np.asarray(sorted(float(v) for v in speeds))
    if speeds.size == 0 or not np.all(speeds > 0):
        raise ValueError(f"speeds must be positive, got {speeds.tolist()}")
    b = builder or LinearModelBuilder(config, overrides)
    from tqdm import tqdm

    per_speed = [modes_of(b.at(v)) for v in tqdm(speeds, unit="speed", desc="stability",
                                                   disable=not progress)]
    growth = [max(ms, key=lambda m: m.growth_rate).growth_rate for ms in per_speed]
    v_crit, crit_mode = math.nan, None
    for i, g in enumerate(growth):
        if g <= UNSTABLE:
            continue
        crit_mode = max(per_speed[i], key=lambda m: m.growth_rate)
        if i == 0:
            v_crit = float(speeds[0])
        else:
            lo, hi = float(speeds[i - 1]), float(speeds[i])
            v_crit = lo + (hi - lo) * (UNSTABLE - growth[i - 1]) / (g - growth[i - 1])
            while refine and hi - lo > 0.05 / KMH_PER_M_S:
                mid = 0.5 * (lo + hi)
                gm, mode = max_growth(b, mid)
                if gm > UNSTABLE:
                    hi, crit_mode = mid, mode
                else:
                    lo = mid
            v_crit = 0.5 * (lo + hi) if refine else v_crit
        break
    name = config if isinstance(config, str) else str(config.get("name", "?"))
    return StabilitySweep(name, dict(overrides or {}), speeds, per_speed, v_crit, crit_mode)


def sweep_rows(sweep: StabilitySweep) -> list[dict[str, Any]]:
    """CSV rows: speed_kmh, mode, frequency_hz, damping_ratio, growth_rate, dominant_states."""
    rows = []
    for v, ms in zip(sweep.speeds, sweep.modes, strict=True):
        for m in ms:
            rows.append({"speed_kmh": round(v * KMH_PER_M_S, 3), "mode": m.name,
                         "frequency_hz": round(m.frequency, 5),
                         "damping_ratio": round(m.damping_ratio, 6),
                         "growth_rate": round(m.growth_rate, 6),
                         "dominant_states": " ".join(
                             f"{s}:{sh:.2f}" for s, sh in zip(m.dominant_states, m.shares,
                                                               strict=True))})
    return rows


def write_csv(sweep: StabilitySweep, path: Any) -> None:
    """Write ``sweep_rows`` atomically."""
    import csv
    import io

    from wagon_env.io import atomic_write_text

    rows = sweep_rows(sweep)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]) if rows else ["speed_kmh"])
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buf.getvalue())


#: half height of the near-zero band of the damping figure's lower panel [-]
ZOOM_DAMPING = 0.05


def plot_stability(sweep: StabilitySweep, root_locus: Any, damping: Any,
                   max_frequency: float = 15.0) -> None:
    """Root locus (real part vs frequency, colour = speed) and damping ratio vs speed per
    mode family, for modes below ``max_frequency`` [Hz]: the whole range and the band
    ``|zeta| < ZOOM_DAMPING`` around the stability limit, with v_lin marked (or the sweep's
    top speed when no mode goes unstable)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wagon_env.io import atomic_savefig

    ms = [m for per in sweep.modes for m in per if m.frequency <= max_frequency]
    title = sweep.config + (" | " + ", ".join(f"{k}={v}" for k, v in sweep.overrides.items())
                            if sweep.overrides else "")
    fig, ax = plt.subplots(figsize=(8, 6))
    sc = ax.scatter([m.growth_rate for m in ms], [m.frequency for m in ms],
                    c=[m.speed * KMH_PER_M_S for m in ms], s=8, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="speed [km/h]")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("real part sigma [1/s]")
    ax.set_ylabel("damped frequency [Hz]")
    ax.set_title(f"root locus, {title}\n{sweep.summary()}", fontsize=9)
    ax.set_xlim(left=max(-40.0, min(m.growth_rate for m in ms) if ms else -40.0))
    ax.grid(alpha=0.3)
    atomic_savefig(fig, root_locus, dpi=110)
    plt.close(fig)

    # full range (every mode below max_frequency) above, the band around zero that decides
    # the linear critical speed below
    fig, (ax, zoom) = plt.subplots(2, 1, figsize=(11, 8), sharex=True,
                                   gridspec_kw={"height_ratios": (3, 2)})
    names = sorted({m.name for m in ms if m.frequency > 0})
    colours = plt.cm.tab20(np.linspace(0.0, 1.0, max(len(names), 1)))
    for k, name in enumerate(names):
        sel = [m for m in ms if m.name == name and m.frequency > 0]
        for a in (ax, zoom):
            a.plot([m.speed * KMH_PER_M_S for m in sel], [m.damping_ratio for m in sel],
                   "os^vD<>"[k % 7], ms=3, color=colours[k], ls="none",
                   label=name if a is ax else None)
    ratios = [m.damping_ratio for m in ms if m.frequency > 0] or [0.0]
    ax.set_ylim(min(-0.05, min(ratios) - 0.02), max(0.1, max(ratios) + 0.03))
    zoom.set_ylim(-ZOOM_DAMPING, ZOOM_DAMPING)
    top = sweep.speeds[-1] * KMH_PER_M_S
    if math.isfinite(sweep.critical_speed):
        text = f"v_lin = {sweep.critical_speed * KMH_PER_M_S:.1f} km/h"
        for a in (ax, zoom):
            a.axvline(sweep.critical_speed * KMH_PER_M_S, color="r", ls="--", lw=1.2,
                      label=text if a is ax else None)
    else:
        text = f"v_lin > {top:.0f} km/h (no mode unstable in the sweep)"
        for a in (ax, zoom):
            a.axvline(top, color="r", ls=":", lw=1.2, label=text if a is ax else None)
        zoom.annotate(text, (top, 0.0), xytext=(-10, 0.6 * ZOOM_DAMPING), fontsize=8,
                      color="r", ha="right", textcoords=("offset points", "data"),
                      arrowprops={"arrowstyle": "->", "color": "r"})
    for a in (ax, zoom):
        a.axhline(0.0, color="k", lw=0.8)
        a.grid(alpha=0.3)
    zoom.set_xlabel("speed [km/h]")
    ax.set_ylabel("damping ratio [-]")
    zoom.set_ylabel(f"damping ratio [-], |ζ| < {ZOOM_DAMPING:g}")
    ax.set_title(f"damping of the modes below {max_frequency:g} Hz, {title}: {text}",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    atomic_savefig(fig, damping, dpi=110)
    plt.close(fig)
