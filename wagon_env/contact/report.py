"""``wagon-env contact --out DIR``: PNGs of delta-r, contact angle, conicity and EN 15302."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

REFERENCE_COMBINATIONS = ("s1002_50e3_1in30_1435", "s1002_60e1_1in40_1435",
                          "s1002_60e1_1in20_1435", "s1002_bv50i30w_1431")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="runs/contact", help="output folder for the PNGs")
    parser.add_argument("--configs", nargs="*", default=list(REFERENCE_COMBINATIONS),
                        help="contact configs to plot")


def _en15302_figure(ref: Path, path: Path) -> float:
    import matplotlib.pyplot as plt

    from wagon_env.io import atomic_savefig

    from .conicity import conicity_curve, read_en15302_ben, read_en15302_dr

    fig, axes = plt.subplots(3, 3, figsize=(12, 10), sharex=True)
    worst = 0.0
    for k, ax in enumerate(axes.ravel(), start=1):
        y, dr = read_en15302_dr(ref / "en15302" / f"dr_E{k}.dat")
        ben = read_en15302_ben(ref / "en15302" / f"ben_E{k}.dat")
        lam = conicity_curve(y, dr, ben[:, 0] * 1e-3)
        ok = np.isfinite(lam)
        worst = max(worst, float(np.max(np.abs(lam[ok] - ben[ok, 1]))))
        ax.fill_between(ben[:, 0], ben[:, 3], ben[:, 2], color="0.85", label="tolerance")
        ax.plot(ben[:, 0], ben[:, 1], "k-", lw=1.5, label="EN 15302 reference")
        ax.plot(ben[ok, 0], lam[ok], "r--", lw=1.2, label="computed")
        ax.set_title(f"E{k}")
        ax.grid(alpha=0.3)
        if k > 6:
            ax.set_xlabel("amplitude y^ [mm]")
        if k % 3 == 1:
            ax.set_ylabel("tan gamma_e [-]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"EN 15302 Annex E: computed vs reference (worst |error| {worst:.4f})")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)
    return worst


def run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wagon_env.io import atomic_savefig
    from wagon_env.resources import data_dir

    from .model import load_contact_model

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    models = [load_contact_model(name) for name in args.configs]
    y = np.linspace(-0.010, 0.010, 401)
    amps = np.linspace(0.5e-3, 9e-3, 86)
    figs = {name: plt.subplots(figsize=(8, 5)) for name in ("delta_r", "contact_angle",
                                                            "conicity")}
    for m in models:
        label = f"{m.name}"
        figs["delta_r"][1].plot(y * 1e3, m.delta_r(y) * 1e3, label=label)
        gl, gr = m.contact_angles(y)
        figs["contact_angle"][1].plot(y * 1e3, np.degrees(gl), label=label)
        lam = m.conicity_curve(amps)
        lam3 = m.equivalent_conicity(3e-3)
        figs["conicity"][1].plot(amps * 1e3, lam, label=f"{label} (lambda_e(3 mm) = {lam3:.3f})")
        print(f"{m.name}: lambda_e(3 mm) = {lam3:.3f}")
    ax = figs["delta_r"][1]
    ax.set(xlabel="wheelset lateral displacement y [mm]", ylabel="r_left - r_right [mm]",
           title="Rolling radius difference (rigid wheelset, rails at nominal)")
    ax = figs["contact_angle"][1]
    ax.set(xlabel="wheelset lateral displacement y [mm]", ylabel="left contact angle [deg]",
           title="Contact angle, left wheel (flange contact at y > 0)")
    ax = figs["conicity"][1]
    ax.axhline(0.42, color="0.6", ls=":", lw=1)
    ax.axhline(0.12, color="0.6", ls=":", lw=1)
    ax.set(xlabel="amplitude y^ [mm]", ylabel="equivalent conicity lambda_e [-]",
           title="Equivalent conicity (EN 15302 kinematic method, e0 = 1.5 m)")
    for name, (fig, ax) in figs.items():
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        atomic_savefig(fig, out / f"{name}.png")
        plt.close(fig)
    worst = _en15302_figure(data_dir(), out / "en15302_check.png")
    print(f"EN 15302 E1..E9 worst |lambda_e error| = {worst:.4f}")
    print(f"wrote {out}/delta_r.png, contact_angle.png, conicity.png, en15302_check.png")
    return 0
