"""``wagon-env suspension --out DIR``: PNGs of the suspension characteristics.

Figures (thesis counterparts in brackets): link loops of the cases kx1..5 / ky1..5 [Fig. 5b,
33], the friction law with inner reversals [Fig. 7], superimposed high-frequency excitation
[Fig. 8], new vs previous model under 1 mrad carbody yaw [Fig. 28], longitudinal force in the
R400 curve [Fig. 47], vertical leaf spring [Fig. 4], bump stops and bearing play [Fig. 17b],
hydraulic dampers.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from ..io import atomic_savefig
from . import horizontal as H
from .cases import (
    CASE_NAMES_X,
    CASE_NAMES_Y,
    axlebox_load,
    damper_params,
    leaf_spring_params,
    load_suspension_cases,
    static_deflection,
    wheelset_params,
)
from .coupling import (
    hysteresis_loop,
    make_params,
    new_memory,
    run_element,
)
from .dampers import passive_force, passive_rate
from .elements import bearing_play_force, bumpstop_force


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """CLI options of ``wagon-env suspension``."""
    parser.add_argument("--out", required=True, type=Path, help="output folder for the PNGs")
    parser.add_argument("--config", default="suspension", help="suspension config name/path")
    parser.add_argument("--axle-load", type=float, default=22.5,
                        help="axle load [t] for the load-scaled plots (default 22.5)")


def cyclic(amplitude: float, cycles: int = 3, n: int = 400) -> np.ndarray:
    """Triangular displacement from rest: 0 -> +A -> -A ... [m]."""
    t = np.arange(cycles * n + 1) / n
    return amplitude * (2.0 / np.pi) * np.arcsin(np.sin(2.0 * np.pi * t))


def fig28_data(cfg: dict[str, Any], fz: float, kx: str = "kx3", ky: str = "ky3",
               a_ca: float = 4.5, amplitude: float = 1e-3, cycles: int = 3,
               n: int = 800) -> dict[str, dict[str, np.ndarray]]:
    """Wheelsets fixed, carbody yaw +-amplitude (Fig. 28): previous model, mu_lsa 0.1, 0.4.

    Returns per variant the carbody yaw, the element forces and the wheelset yaw moment of the
    leading wheelset at x = +a_ca (element 1 outer, element 2 inner, left side).
    """
    t = np.arange(cycles * n + 1) / n
    psi = amplitude * np.sin(2.0 * np.pi * t)
    loads = np.full(H.HL_SIZE, fz)
    variants = {"previous model": dict(previous_model=True),
                "new, mu_lsa = 0.1": dict(mu_lsa=0.1),
                "new, mu_lsa = 0.4": dict(mu_lsa=0.4)}
    out = {}
    for label, kw in variants.items():
        p = wheelset_params(cfg, kx, ky, **kw)
        mem = H.new_horizontal_memory()
        res = np.zeros((psi.size, H.QS_SIZE))
        H.quasi_static_carbody_yaw(psi, a_ca, p, loads, mem, res)
        a_al = p[H.HP_A_AL]
        psi_ls = res[:, H.QS_PSILS_L]
        out[label] = {"psi_c": psi, "f_outer": res[:, H.HO_F1], "f_inner": res[:, H.HO_F2],
                      "fx_right": res[:, H.HO_FX_R], "mz_ws": res[:, H.HO_MZ_WS],
                      "psi_ls": psi_ls,
                      # element deflections (leaf spring / wheelset minus carbody), Eq. 36-47
                      "d_outer": a_al * psi_ls - (a_ca + a_al) * psi,
                      "d_inner": -a_al * psi_ls - (a_ca - a_al) * psi,
                      "d_right": -p[H.HP_B_L] * psi}
    return out


def _plot_link_cases(cfg: dict[str, Any], out: Path) -> Path:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for col, names in enumerate((CASE_NAMES_X, CASE_NAMES_Y)):
        for row, amp in enumerate((10e-3, 2e-3)):
            ax = axes[row, col]
            x = cyclic(amp, cycles=3)
            for name in names:
                c = cfg["link_cases"][name]
                f = hysteresis_loop(x, c["k1"], c["k2"], c["fd"])
                sel = slice(x.size // 3, None)
                ax.plot(1e3 * x[sel], f[sel], label=f"{name}: k1={c['k1']:g}, k2={c['k2']:g}, "
                        f"Fd={c['fd']:g}")
            ax.set_xlabel("displacement [mm]")
            ax.set_ylabel("F / Fbox [-]")
            d = "longitudinal" if col == 0 else "lateral"
            ax.set_title(f"{d} link characteristics, +-{amp * 1e3:g} mm (Fig. 5b)")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    path = atomic_savefig(fig, out / "fig5b_link_cases.png")
    plt.close(fig)
    return path


def _plot_friction_law(cfg: dict[str, Any], out: Path) -> Path:
    import matplotlib.pyplot as plt

    c = cfg["link_cases"]["ky3"]
    p = make_params(0.0, c["k1"] - c["k2"], c["fd"])
    # big loop with inner reversals on both branches
    seq = [0, 6, -6, 2, 0.5, 6, -6, -2, -4, -1.5, 6]
    x = np.concatenate([np.linspace(a, b, 300) for a, b in zip(seq[:-1], seq[1:])]) * 1e-3
    mem = new_memory(1)[0]
    f = run_element(x, p, 1.0, mem)
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(1e3 * x, f, "k-")
    ax.axhline(c["fd"], ls="--", color="gray")
    ax.axhline(-c["fd"], ls="--", color="gray")
    ax.text(-6, c["fd"] * 1.03, "+Ff_A = Fd", fontsize=8)
    ax.text(-6, -c["fd"] * 0.94, "Ff_B = -Fd", fontsize=8)
    ax.set_xlabel("deformation [mm]")
    ax.set_ylabel("Ff / Fbox [-]")
    ax.set_title("Friction force, Eq. 11-12 (ky3): gradient kf after every reversal (Fig. 7)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    path = atomic_savefig(fig, out / "fig7_friction_law.png")
    plt.close(fig)
    return path


def fig8_signals(amp: float = 5e-3, amp_hf: float = 0.4e-3, ratio: int = 25, cycles: int = 2,
                 n: int = 4000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Slow triangle and the same with a superimposed small fast triangle (Fig. 8b)."""
    t = np.arange(cycles * n + 1) / n
    slow = amp * (2.0 / np.pi) * np.arcsin(np.sin(2.0 * np.pi * t))
    fast = amp_hf * (2.0 / np.pi) * np.arcsin(np.sin(2.0 * np.pi * ratio * t))
    return t, slow, slow + fast


def _plot_fig8(cfg: dict[str, Any], out: Path) -> Path:
    import matplotlib.pyplot as plt

    c = cfg["link_cases"]["ky3"]
    t, x1, x2 = fig8_signals()
    f1 = hysteresis_loop(x1, c["k1"], c["k2"], c["fd"])
    f2 = hysteresis_loop(x2, c["k1"], c["k2"], c["fd"])
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    a.plot(1e3 * x2, f2, label="with superimposed HF")
    a.plot(1e3 * x1, f1, label="low-frequency triangle")
    a.set_xlabel("displacement [mm]")
    a.set_ylabel("F / Fbox [-]")
    a.set_title("Coupling element, Eq. 9 (ky3) (Fig. 8a)")
    a.legend()
    a.grid(True, alpha=0.3)
    b.plot(t, 1e3 * x2, label="with HF")
    b.plot(t, 1e3 * x1, label="triangle")
    b.set_xlabel("time [-]")
    b.set_ylabel("displacement [mm]")
    b.set_title("Excitation signals (Fig. 8b)")
    b.legend()
    b.grid(True, alpha=0.3)
    fig.tight_layout()
    path = atomic_savefig(fig, out / "fig8_superimposed.png")
    plt.close(fig)
    return path


def _plot_fig28(cfg: dict[str, Any], fz: float, out: Path) -> Path:
    import matplotlib.pyplot as plt

    data = fig28_data(cfg, fz)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    styles = {"previous model": "-", "new, mu_lsa = 0.1": "-.", "new, mu_lsa = 0.4": "--"}
    n = next(iter(data.values()))["psi_c"].size
    sel = slice(2 * n // 3, None)  # last of three cycles
    for label, d in data.items():
        ls = styles[label]
        axes[0, 0].plot(1e3 * d["d_inner"][sel], 1e-3 * d["f_inner"][sel], ls, label=label)
        axes[0, 1].plot(1e3 * d["d_outer"][sel], 1e-3 * d["f_outer"][sel], ls, label=label)
        axes[1, 0].plot(1e3 * d["d_right"][sel], 1e-3 * d["fx_right"][sel], ls, label=label)
        axes[1, 1].plot(1e3 * d["psi_c"][sel], 1e-3 * d["mz_ws"][sel], ls, label=label)
    titles = ("a) lateral element, inner", "b) lateral element, outer",
              "c) longitudinal element, right", "d) yaw moment on wheelset")
    xl = ("element deflection [mm]", "element deflection [mm]", "element deflection [mm]",
          "carbody yaw [mrad]")
    yl = ("force [kN]", "force [kN]", "force [kN]", "moment [kNm]")
    for ax, ti, xa, ya in zip(axes.flat, titles, xl, yl):
        ax.set_title(ti + " (Fig. 28)")
        ax.set_xlabel(xa)
        ax.set_ylabel(ya)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Wheelset fixed, carbody yaw 1 mrad, kx3/ky3, Fbox = {fz / 1e3:.1f} kN")
    fig.tight_layout()
    path = atomic_savefig(fig, out / "fig28_new_vs_previous.png")
    plt.close(fig)
    return path


def _plot_fig47(cfg: dict[str, Any], fz: float, out: Path) -> Path:
    import matplotlib.pyplot as plt

    x = np.linspace(0.0, 12e-3, 600)
    fig, ax = plt.subplots(figsize=(7, 5))
    for name in ("kx1", "kx3", "kx5"):
        c = cfg["link_cases"][name]
        ax.plot(1e3 * x, 1e-3 * hysteresis_loop(x, c["k1"], c["k2"], c["fd"], fz), label=name)
    b_l = cfg["geometry"]["b_l"]
    x_rad = 4.5 * b_l / 400.0
    ax.axvline(1e3 * x_rad, color="gray", ls=":", label="radial, R = 400 m (Eq. 82)")
    q0 = 0.5 * 22.5e3 * 9.81
    for mu in (0.4, 0.3):
        fx_cap = 0.4 * mu * q0 * 0.75 / b_l
        ax.axhline(1e-3 * fx_cap, ls="--", color="gray")
        ax.text(0.3, 1e-3 * fx_cap * 1.02, f"0.4 mu Q0 b0/b_l, mu = {mu}", fontsize=8)
    ax.set_xlabel("longitudinal displacement [mm]")
    ax.set_ylabel("Fx [kN]")
    ax.set_title(f"Longitudinal force vs displacement (Fig. 47), Fbox = {fz / 1e3:.0f} kN")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    path = atomic_savefig(fig, out / "fig47_longitudinal_curving.png")
    plt.close(fig)
    return path


def _plot_vertical(cfg: dict[str, Any], out: Path) -> Path:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    for ax, (t_axle, title) in zip(axes, ((22.5, "laden 22.5 t"), (6.5, "empty 6.5 t"))):
        fz = axlebox_load(t_axle)
        for name in cfg["vertical"]["cases"]:
            p = leaf_spring_params(cfg, name)
            d0 = static_deflection(p, fz)
            # quasi-static load: from unloaded to static, then +-15 mm cycles
            up = np.linspace(0.0, d0, 400)
            cyc = d0 + cyclic(15e-3, cycles=2, n=400)
            x = np.concatenate([up, cyc[1:]])
            f = run_element(x, p, fz)
            sel = slice(up.size + 400, None)
            ax.plot(1e3 * x[sel], 1e-3 * f[sel], label=name)
        ax.set_xlabel("spring deflection [mm]")
        ax.set_ylabel("vertical force [kN]")
        ax.set_title(f"Leaf spring, Eq. 25-28, {title}, Fz = {fz / 1e3:.0f} kN (Fig. 4)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = atomic_savefig(fig, out / "fig4_vertical_leaf_spring.png")
    plt.close(fig)
    return path


def _plot_stops(cfg: dict[str, Any], out: Path) -> Path:
    import matplotlib.pyplot as plt

    st = cfg["stops"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.5))
    x = np.linspace(-0.03, 0.03, 1201)
    for d in ("longitudinal", "lateral"):
        f = [bumpstop_force(v, st[d]["play"], st[d]["k"], st["onset"]) for v in x]
        a.plot(1e3 * x, 1e-3 * np.array(f), label=f"{d}: play {st[d]['play'] * 1e3:g} mm, "
               f"k = {st[d]['k'] / 1e6:g} MN/m")
    a.set_xlabel("displacement wheelset - carbody [mm]")
    a.set_ylabel("force [kN]")
    a.set_title(f"Bump stops, onset {st['onset'] * 1e3:g} mm (Fig. 17b)")
    a.grid(True, alpha=0.3)
    a.legend(fontsize=8)
    bp = cfg["bearing_play"]
    x = np.linspace(-1e-3, 1e-3, 801)
    for play in (0.0, 0.4e-3):
        f = [bearing_play_force(v, play, bp["k"], bp["onset"]) for v in x]
        b.plot(1e3 * x, 1e-3 * np.array(f), label=f"play {play * 1e3:g} mm")
    b.set_xlabel("leaf spring - axlebox lateral [mm]")
    b.set_ylabel("force [kN]")
    b.set_title("Lateral bearing play (sec. 3.1.8, 5.9)")
    b.grid(True, alpha=0.3)
    b.legend()
    fig.tight_layout()
    path = atomic_savefig(fig, out / "fig17_stops_play.png")
    plt.close(fig)
    return path


def damper_loop(p: np.ndarray, amp: float, freq: float, cycles: int = 4,
                n: int = 2000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Passive damper with series stiffness under x = amp sin(2 pi f t), RK4 on x_d."""
    dt = 1.0 / (freq * n)
    t = np.arange(cycles * n + 1) * dt
    w = 2.0 * np.pi * freq
    xd = 0.0
    f = np.empty_like(t)
    for i, ti in enumerate(t):
        f[i] = passive_force(amp * np.sin(w * ti), xd, p)
        x0, xm, x1 = (amp * np.sin(w * ti), amp * np.sin(w * (ti + dt / 2)),
                      amp * np.sin(w * (ti + dt)))
        k1 = passive_rate(x0, xd, p)
        k2 = passive_rate(xm, xd + dt / 2 * k1, p)
        k3 = passive_rate(xm, xd + dt / 2 * k2, p)
        k4 = passive_rate(x1, xd + dt * k3, p)
        xd += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return t, amp * np.sin(w * t), f


def _plot_dampers(cfg: dict[str, Any], out: Path) -> Path:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for ax, which in zip(axes, ("lateral", "yaw")):
        pp, _ = damper_params(cfg, which)
        for freq, amp in ((1.0, 10e-3), (5.0, 3e-3), (20.0, 1e-3)):
            t, x, f = damper_loop(pp, amp, freq)
            v = amp * 2 * np.pi * freq * np.cos(2 * np.pi * freq * t)
            sel = slice(t.size // 2, None)
            ax.plot(v[sel], 1e-3 * f[sel], label=f"{freq:g} Hz, +-{amp * 1e3:g} mm")
        d = cfg["dampers"][which]
        ax.set_xlabel("stroke velocity [m/s]")
        ax.set_ylabel("force [kN]")
        ax.set_title(f"{which} damper: c = {d['c'] / 1e3:g} kNs/m, k_s = {d['k_s'] / 1e6:g} MN/m, "
                     f"blow-off {d['f_blowoff'] / 1e3:g} kN", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = atomic_savefig(fig, out / "dampers.png")
    plt.close(fig)
    return path


def run(args: argparse.Namespace) -> int:
    """Write all suspension PNGs to ``args.out``."""
    import matplotlib

    matplotlib.use("Agg")
    cfg = load_suspension_cases(args.config)
    out = Path(args.out)
    fz = axlebox_load(args.axle_load)
    paths = [_plot_link_cases(cfg, out), _plot_friction_law(cfg, out), _plot_fig8(cfg, out),
             _plot_fig28(cfg, fz, out), _plot_fig47(cfg, fz, out), _plot_vertical(cfg, out),
             _plot_stops(cfg, out), _plot_dampers(cfg, out)]
    for p in paths:
        print(p)
    return 0


__all__ = ["add_arguments", "run", "fig28_data", "fig8_signals", "cyclic", "damper_loop"]
