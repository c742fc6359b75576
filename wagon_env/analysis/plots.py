"""Figures of the analysis tools: the four-panel limit-cycle diagram of thesis Fig. 25 and
the curving figures of Fig. 49-50. SI in, km/h / mm / kN on the axes."""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from wagon_env.analysis.limit_cycle import RampResult
from wagon_env.analysis.signals import PERCENTILE
from wagon_env.io import atomic_savefig
from wagon_env.units import KMH_PER_M_S

MARKERS = {"down": "+", "up": "o"}
COLOURS = ("tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown",
           "tab:pink", "tab:gray")


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_bifurcation(results: Sequence[RampResult], path: str | os.PathLike, title: str = "",
                     labels: Sequence[str] | None = None, vlines: Sequence[float] = ()) -> None:
    """Thesis Fig. 25: a) lateral amplitude of the leading wheelset [mm], b) carbody lateral
    acceleration amplitude above it [m/s²], c) Y11r percentile [kN], d) dominating frequency
    [Hz], all against speed [km/h]; '+' down-ramp, 'o' up-ramp, one colour per case.
    ``vlines`` [m/s] marks speeds (e.g. critical speeds) in every panel."""
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    ax = axes.ravel()
    names: list[str] = []
    for r in results:
        if r.name.rsplit("_", 1)[0] not in names:
            names.append(r.name.rsplit("_", 1)[0])
    for k, r in enumerate(results):
        base = r.name.rsplit("_", 1)[0]
        colour = COLOURS[names.index(base) % len(COLOURS)]
        label = labels[k] if labels is not None else f"{r.name} ({r.direction})"
        v = r.speed * KMH_PER_M_S
        m = MARKERS.get(r.direction, "x")
        kw = dict(marker=m, linestyle="none", color=colour, markersize=5 if m == "o" else 7)
        if m == "o":
            kw.update(markerfacecolor="none")
        ax[0].plot(v, r.ws_amp * 1e3, label=label, **kw)
        ax[1].plot(v, r.acc_amp, **kw)
        ax[2].plot(v, r.y11r * 1e-3, **kw)
        alive = np.array([c not in ("none", "failed") for c in r.attractor], dtype=bool)
        ax[3].plot(v[alive], r.freq[alive], **kw)  # no frequency for a dead oscillation
    ylab = ("a) lateral amplitude leading wheelset [mm]",
            "b) carbody lateral acc. amplitude above leading ws [m/s²]",
            f"c) {PERCENTILE:g} % percentile Y11r (outward) [kN]",
            "d) dominating frequency carbody lateral acc. [Hz]")
    for a, lab in zip(ax, ylab):
        a.set_ylabel(lab, fontsize=9)
        a.grid(alpha=0.3)
        for s in vlines:
            if np.isfinite(s):
                a.axvline(s * KMH_PER_M_S, color="k", lw=0.8, ls=":")
        tops = [np.nanmax(ln.get_ydata()) for ln in a.get_lines()
                if len(ln.get_ydata()) and np.any(np.isfinite(ln.get_ydata()))
                and ln.get_linestyle() == "None"]
        top = max(tops) if tops else 1.0
        a.set_ylim(0.0, 1.08 * top if top > 0 else 1.0)
    for a in axes[1]:
        a.set_xlabel("speed [km/h]")
    ax[0].legend(fontsize=8, loc="best")
    fig.suptitle(title or "speed-ramp limit cycles (thesis Fig. 25)")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)


def plot_curve_forces(runs: Sequence[tuple[str, object]], path: str | os.PathLike,
                      curve_start: float, transition_start: float, title: str = "") -> None:
    """Thesis Fig. 49: Y and Q of every wheel against distance, one column per run
    (``(label, SimulationResult)``); '--' outer (right) wheels of the left curve."""
    plt = _plt()
    n = len(runs)
    fig, axes = plt.subplots(2, n, figsize=(5.5 * n, 7), sharex=True, squeeze=False)
    names = ("ws1 left (inner)", "ws1 right (outer)", "ws2 left (inner)", "ws2 right (outer)")
    styles = ("-", "--", "-", "--")
    colours = ("tab:blue", "tab:blue", "tab:red", "tab:red")
    for c, (label, res) in enumerate(runs):
        s = res["distance"]
        for k in range(4):
            axes[0, c].plot(s, res["Y"][:, k] * 1e-3, styles[k], color=colours[k], lw=0.9,
                            label=names[k])
            axes[1, c].plot(s, res["Q"][:, k] * 1e-3, styles[k], color=colours[k], lw=0.9)
        axes[0, c].set_title(label, fontsize=10)
        axes[0, c].set_ylabel("Y wheel→rail (+left) [kN]")
        axes[1, c].set_ylabel("Q [kN]")
        axes[1, c].set_xlabel("distance [m]")
        for a in axes[:, c]:
            a.grid(alpha=0.3)
            a.axvline(transition_start, color="k", lw=0.7, ls=":")
            a.axvline(curve_start, color="k", lw=0.7, ls=":")
    axes[0, 0].legend(fontsize=7, loc="best")
    fig.suptitle(title or "R400 curve entry (thesis Fig. 49)")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)


def plot_curve_longitudinal(runs: Sequence[tuple[str, object]], path: str | os.PathLike,
                            k2_line: float | None = None, title: str = "") -> None:
    """Thesis Fig. 50: longitudinal force vs displacement in the leading wheelset's left and
    right suspension (upper), displacement vs time (lower); ``k2_line`` [N/m] draws the
    pendulum stiffness as a dash-dotted line."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(9, 8))
    for i, (label, res) in enumerate(runs):
        col = COLOURS[i % len(COLOURS)]
        st = res["susp_lon_stroke"]
        fo = res["susp_lon_force"]
        for j, ls in ((0, "-"), (1, "--")):
            side = "left" if j == 0 else "right"
            axes[0].plot(st[:, j] * 1e3, fo[:, j] * 1e-3, ls, color=col, lw=0.7,
                         label=f"{label}, {side} box")
            axes[1].plot(res.time, st[:, j] * 1e3, ls, color=col, lw=0.8,
                         label=f"{label}, {side} box")
    if k2_line is not None:
        lim = max(1e-3, float(np.nanmax(np.abs(axes[0].get_xlim())))) * 1e-3
        x = np.linspace(-lim, lim, 3)
        axes[0].plot(x * 1e3, k2_line * x * 1e-3, "-.", color="k", lw=1.0,
                     label="pendulum stiffness k2")
    axes[0].set_xlabel("longitudinal displacement box - carbody [mm]")
    axes[0].set_ylabel("longitudinal force [kN]")
    axes[1].set_xlabel("time [s]")
    axes[1].set_ylabel("longitudinal displacement [mm]")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="best")
    fig.suptitle(title or "longitudinal suspension, leading wheelset (thesis Fig. 50)")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)
