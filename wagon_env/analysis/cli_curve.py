"""``wagon-env curve``: quasi-static curving in the R400 curve (thesis ch. 6, Fig. 49-51).

    wagon-env curve --out runs/curve [--config kbps_laden] [--speed 92] [--mu 0.4 0.3]
        [--set field=value ...] [--no-fig50]

Writes ``curve_summary.csv`` (averages over the circular curve), ``fig49_forces.png`` (Y, Q
vs distance on ideal track, one column per mu) and ``fig50_longitudinal.png`` (longitudinal
force vs displacement and displacement vs time, kx5/ky1, with and without irregularities).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from wagon_env.units import KMH_PER_M_S


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", default="kbps_laden", help="wagon config")
    parser.add_argument("--speed", type=float, default=92.0, help="speed [km/h]")
    parser.add_argument("--mu", type=float, nargs="+", default=[0.4, 0.3],
                        help="wheel-rail friction coefficients")
    parser.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                        help="config override for every run")
    parser.add_argument("--no-fig50", action="store_true", help="skip the kx5/ky1 runs")
    parser.add_argument("--out", default="runs/curve", help="output folder")
    parser.add_argument("--no-progress", action="store_true")


def pendulum_stiffness(case) -> float | None:
    """Longitudinal pendulum stiffness k2 [N/m] of a case (Table 3 k2/Fbox x Fbox), if the
    suspension module reports it."""
    from wagon_env.vehicle.params import load_config, static_loads, suspension_cases

    cfg = load_config(case.config, case.overrides)
    try:
        k2 = suspension_cases(cfg)["link_cases"][cfg["suspension_cases"]["longitudinal"]]["k2"]
    except (KeyError, TypeError):
        return None
    return float(k2) * static_loads(cfg)["box"]


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from wagon_env.analysis.curving import run_curve, thesis_cases, write_summary
    from wagon_env.analysis.plots import plot_curve_forces, plot_curve_longitudinal
    from wagon_env.config import parse_overrides

    if not (0 < args.speed <= 400):
        raise ValueError(f"--speed = {args.speed} km/h must be in (0, 400]")
    cases = thesis_cases(args.config, args.speed / KMH_PER_M_S, args.mu, parse_overrides(args.set),
                         fig50=not args.no_fig50)
    out = Path(args.out)
    runs = []
    for case in tqdm(cases, desc="curve", unit="run", disable=args.no_progress):
        runs.append(run_curve(case))
    summaries = [r.summary for r in runs]
    write_summary(out / "curve_summary.csv", summaries)
    geo = runs[0].geometry
    ideal = [(f"μ = {r.summary.mu:g}, ideal track", r.result) for r in runs
             if r.case.name.startswith("mu") and not r.geometry.has_irregularities]
    plot_curve_forces(ideal, out / "fig49_forces.png", geo.curve_start, geo.transition_start,
                      title=f"{args.config}, {args.speed:g} km/h, R {abs(geo.radius):.0f} m, "
                            f"cant {geo.cant * 1e3:.0f} mm (thesis Fig. 49)")
    fig50 = [(("QN1 irregularities" if r.geometry.has_irregularities else "ideal track"),
              r.result) for r in runs if r.case.name.startswith("kx5")]
    if fig50:
        plot_curve_longitudinal(fig50, out / "fig50_longitudinal.png",
                                k2_line=pendulum_stiffness(runs[-1].case),
                                title="kx5/ky1, leading wheelset (thesis Fig. 50)")
    print(f"{'run':<16}{'Q_out/Q0':>9}{'yaw1 mrad':>10}{'radial':>8}{'E_lo Nm/m':>11}")
    for s in summaries:
        print(f"{s.name:<16}{s.q_outer_ratio:>9.3f}{s.ws_yaw[0] * 1e3:>10.2f}"
              f"{s.radial_ratio[0]:>8.2f}{s.e_diss_leading_outer:>11.1f}"
              + (f"  STOPPED: {s.failure}" if s.failure else ""))
    s0 = summaries[0]
    print(f"Eq. 81 needed dr = {s0.dr_needed * 1e3:.2f} mm, Eq. 82 radial x = "
          f"{s0.x_needed * 1e3:.2f} mm; wrote {out}/curve_summary.csv and PNGs")
    return 0
