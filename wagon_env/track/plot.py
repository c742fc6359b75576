"""Plot a built track: design curvature and cant, rail irregularities, alignment PSD."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from wagon_env.io import atomic_savefig
from wagon_env.track.irregularities import estimate_psd, psd_cycles
from wagon_env.track.track import Track
from wagon_env.units import KMH_PER_M_S


def plot_track(track: Track, path: str | os.PathLike) -> Path:
    """Write a PNG: curvature, cant, y_L/y_R, z_L/z_R, gauge/cross level, PSD vs target.

    Units on the plot: km^-1, mm, mm^2/(1/m); the arrays stay SI.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = track.s
    y_l, y_r, z_l, z_r = (track.rails[i] * 1e3 for i in range(4))
    fig, ax = plt.subplots(3, 2, figsize=(12, 9), constrained_layout=True)
    ax[0, 0].plot(s, track.design.kappa * 1e3, color="k")
    ax[0, 0].set_ylabel("curvature [1/km]  (+ left)")
    ax[0, 1].plot(s, track.design.cant * 1e3, color="k", label="cant h [mm]")
    ax[0, 1].plot(s, track.design.phi * 1e3, color="tab:red", ls="--", label="phi_t [mrad]")
    ax[0, 1].set_ylabel("cant (b = 1.5 m)")
    ax[0, 1].legend(loc="best", fontsize=8)
    ax[1, 0].plot(s, y_l, lw=0.7, label="y_L")
    ax[1, 0].plot(s, y_r, lw=0.7, label="y_R")
    ax[1, 0].set_ylabel("lateral rail irregularity [mm]")
    ax[1, 1].plot(s, z_l, lw=0.7, label="z_L")
    ax[1, 1].plot(s, z_r, lw=0.7, label="z_R")
    ax[1, 1].set_ylabel("vertical rail irregularity [mm]")
    ax[2, 0].plot(s, y_l - y_r, lw=0.7, label="gauge y_L - y_R")
    ax[2, 0].plot(s, z_l - z_r, lw=0.7, label="cross level z_L - z_R")
    ax[2, 0].set_ylabel("gauge / cross level [mm]")
    for a in (ax[0, 0], ax[0, 1], ax[1, 0], ax[1, 1], ax[2, 0]):
        a.set_xlabel("s [m]")
        a.grid(alpha=0.3)
    for a in (ax[1, 0], ax[1, 1], ax[2, 0]):
        a.legend(loc="upper right", fontsize=8)

    pax = ax[2, 1]
    comps = track.irregularities
    if comps is None:
        pax.text(0.5, 0.5, "no stochastic irregularities", ha="center", va="center",
                 transform=pax.transAxes)
        pax.set_axis_off()
    else:
        i0 = int(round((comps.s[0] - s[0]) / track.ds))
        sl = slice(i0, i0 + comps.s.size)
        lo, hi = comps.band
        fband = np.geomspace(1.0 / hi, 1.0 / lo, 200)
        for name, sig, color in (("alignment", 0.5 * (track.rails[0] + track.rails[1]), "C0"),
                                 ("level", 0.5 * (track.rails[2] + track.rails[3]), "C1")):
            f, p = estimate_psd(sig[sl], track.ds)
            keep = (f >= fband[0]) & (f <= fband[-1])
            pax.loglog(f[keep], p[keep] * 1e6, color=color, lw=0.8, label=f"{name} (Welch)")
            pax.loglog(fband, psd_cycles(fband, name, comps.amplitude[name]) * 1e6,
                       color=color, ls="--", lw=1.5, label=f"{name} target (ERRI shape)")
        for lam in (3.0, 25.0):
            pax.axvline(1.0 / lam, color="grey", lw=0.6, ls=":")
        q = track.spec["irregularities"]
        pax.set_title(f"{q['quality']} {q['speed_band'] or ''} km/h, seed {q['seed']}: "
                      f"sigma_y {comps.sigma['alignment'] * 1e3:.2f} mm, "
                      f"sigma_z {comps.sigma['level'] * 1e3:.2f} mm (3-25 m)", fontsize=9)
        pax.set_xlabel("spatial frequency [1/m]  (dotted: 3 m and 25 m)")
        pax.set_ylabel("PSD [mm^2 / (1/m)]")
        pax.grid(alpha=0.3, which="both")
        pax.legend(loc="lower left", fontsize=7)
    fig.suptitle(f"track '{track.name}': {track.spec['description']}", fontsize=10)
    out = atomic_savefig(fig, path)
    plt.close(fig)
    return out


def plot_route(track: Track, path: str | os.PathLike) -> Path:
    """Write a PNG of a route: plan view, curvature, cant and the speed window per section
    (km/h) with the route's running speed, against distance."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wagon_env.track.routes import plan_view

    s = track.s
    pv = plan_view(s, track.design.kappa)
    route = track.route
    fig, ax = plt.subplots(4, 1, figsize=(10, 11), constrained_layout=True,
                           gridspec_kw={"height_ratios": [1.4, 1, 1, 1.2]})
    ax[0].plot(pv.x * 1e-3, pv.y * 1e-3, color="k")
    ax[0].set_aspect("equal", adjustable="datalim")
    ax[0].set_xlabel("x [km]")
    ax[0].set_ylabel("y [km]")
    ax[0].set_title("plan view (start at the origin, heading +x)", fontsize=9)
    ax[1].plot(s, track.design.kappa * 1e3, color="k")
    ax[1].set_ylabel("curvature [1/km]  (+ left)")
    ax[2].plot(s, track.design.cant * 1e3, color="k")
    ax[2].set_ylabel("cant h [mm]  (signed like the curve)")
    for w in route.windows:
        ax[3].fill_between([w.start, w.end], [w.v_min * KMH_PER_M_S] * 2,
                           [w.v_max * KMH_PER_M_S] * 2, color="tab:green", alpha=0.25, lw=0)
        ax[3].plot([w.start, w.end], [w.v_max * KMH_PER_M_S] * 2, color="tab:green")
    ax[3].plot([], [], color="tab:green", label="allowed speed window (cant deficiency, "
               f"excess, cant rate; I_lim {route.limits.cant_deficiency * 1e3:.0f} mm)")
    if route.speed is not None:
        ax[3].axhline(route.speed * KMH_PER_M_S, color="tab:red", ls="--",
                      label=f"running speed {route.speed * KMH_PER_M_S:.1f} km/h")
    ax[3].set_ylabel("speed [km/h]")
    ax[3].set_ylim(0.0, 1.35 * max(w.v_max for w in route.windows) * KMH_PER_M_S)
    ax[3].legend(loc="upper right", fontsize=8, ncol=2)
    for a in ax[1:]:
        a.set_xlabel("s [m]")
        a.grid(alpha=0.3)
    fig.suptitle(f"route '{track.name}': {track.spec['description']}", fontsize=10)
    out = atomic_savefig(fig, path)
    plt.close(fig)
    return out


def main(argv: list[str] | None = None) -> int:
    """``python -m wagon_env.track.plot TRACK [--seed N] --out PNG [--route]``."""
    import argparse

    from wagon_env.track.track import build_track

    parser = argparse.ArgumentParser(prog="python -m wagon_env.track.plot",
                                     description="PNG of a track config (configs/tracks)")
    parser.add_argument("track", help="track config name or path")
    parser.add_argument("--seed", type=int, default=None, help="irregularity / route seed")
    parser.add_argument("--out", required=True, help="PNG path")
    parser.add_argument("--route", action="store_true",
                        help="route view: plan, curvature, cant, speed window [km/h]")
    args = parser.parse_args(argv)
    track = build_track(args.track, seed=args.seed)
    out = (plot_route if args.route else plot_track)(track, args.out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
