"""Figure of the held-out modal statements (sec. 5.1 lower sway, sec. 5.4 wheelset phase):
the carbody's modal content and the wheelsets' phase in the ramps' limit cycles, per point of
the held-out stage (``identification_ramps.sway_modes`` / ``wheelset_phase_deg``)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.analysis import identification_ramps as ir
from wagon_env.units import KMH_PER_M_S


def plot_modes(ramps: Mapping[str, Any], labels: Sequence[str], path: Path) -> Path:
    """Three panels over speed [km/h]: a) roll-centre height above the carbody mass centre
    and b) sway-over-yaw ratio on the empty down-ramp from 160 km/h (the 73-78 km/h window
    shaded; filled markers: lower sway), c) phase between the laden wagon's wheelsets,
    flexible (solid) and rigid (dashed) carbody, with the declared bands."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wagon_env.io import atomic_savefig
    from wagon_env.vehicle.params import load_config

    a = float(load_config("kbps_empty")["geometry"]["semi_wheelbase"])
    fig, axes = plt.subplots(3, 1, figsize=(10, 11), sharex=True)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, label in enumerate(labels):
        col = colours[i % len(colours)]
        down = ramps.get(f"{label}_empty_down")
        if down is not None:
            m = ir.sway_modes(down, a)
            v = down.speed * KMH_PER_M_S
            osc = m["mode"] != ""
            low = m["mode"] == "lower sway"
            for ax, y in ((axes[0], m["z_rc"]), (axes[1], m["sway_over_yaw"])):
                ax.plot(v[osc], y[osc], "o", color=col, ms=4, mfc="none",
                        label=f"{label}" if ax is axes[0] else None)
                ax.plot(v[low], y[low], "o", color=col, ms=4)
        for name, ls in ((f"{label}_laden_down", "-"), (f"{label}_laden_rigid_down", "--")):
            r = ramps.get(name)
            if r is None:
                continue
            osc = np.array([c not in ("none", "failed") for c in r.attractor], dtype=bool)
            ph = np.degrees(np.abs(r.phases["ws_phase_trailing"]))
            kind = "rigid" if "rigid" in name else "flexible"
            axes[2].plot(r.speed[osc] * KMH_PER_M_S, ph[osc], ls, marker=".", color=col,
                         label=f"{label}, {kind} carbody")
    for ax in axes[:2]:
        ax.axvspan(*ir.LOWER_SWAY_KMH, color="0.85", label="73-78 km/h (sec. 5.1)"
                   if ax is axes[0] else None)
    axes[0].axhline(0.0, color="k", lw=0.8)
    axes[0].set_ylim(-10, 10)
    axes[0].set_ylabel("roll centre above carbody CoG [m]\n(> 0: lower sway)")
    axes[0].set_title("empty wagon, down-ramp from 160 km/h: carbody mode in the limit cycle "
                      "(filled: lower sway)", fontsize=10)
    axes[1].axhline(1.0, color="k", lw=0.8)
    axes[1].set_yscale("log")
    axes[1].set_ylabel("sway / yaw  |Yc| / (a |Psi|) [-]")
    axes[2].axhspan(0, 45, color="tab:green", alpha=0.1, label="rigid band <= 45 deg")
    axes[2].axhspan(90, 180, color="tab:red", alpha=0.08, label="flexible band >= 90 deg")
    axes[2].set_ylim(0, 180)
    axes[2].set_ylabel("|phase ws2 - ws1| [deg]")
    axes[2].set_title("laden wagon, down-ramp from 160 km/h: phase between the wheelsets' "
                      "lateral displacement (sec. 5.4)", fontsize=10)
    axes[2].set_xlabel("speed [km/h]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.set_xlim(45, 165)
    axes[0].legend(fontsize=6, ncol=4, loc="upper right", title="point (open: oscillating, "
                   "filled: lower sway)", title_fontsize=6)
    axes[1].text(0.01, 0.02, "> 1: sway dominates the carbody yaw", transform=axes[1].transAxes,
                 fontsize=7)
    axes[2].legend(fontsize=6, ncol=3, loc="center right")
    fig.tight_layout()
    path = atomic_savefig(fig, path, dpi=90)
    plt.close(fig)
    return path
