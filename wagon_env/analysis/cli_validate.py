"""``wagon-env validate --out docs/``: run the validation cases and write docs/VALIDATION.md.

    wagon-env validate --out docs [--step 2] [--reuse] [--workers 2] [--quick]
        [--executor local|ray] [--ray-address auto|ADDRESS]

Speed ramps (about 30 plus the 17 of the existence scan, on the executor: a local process
pool or Ray, the same numbers on either; progress bar) are cached per case as CSV in
``<out>/validation/cache``; ``--reuse`` reads every cached ramp whose case and model sources
are unchanged. Curving, the on-track runs, the step-size RMS runs and the linear stability
sweeps take seconds to minutes and are always recomputed. Figures go to
``<out>/validation/*.png``; the targets are declared in
``analysis.validation.targets_*``, the report is written by ``analysis.validation.report``.
The identification's table (calibration / held-out, value at the chosen point, range over the
consistent set) is read from ``<out>/identification/identify_heldout.json`` (written by
``wagon-env identify --heldout``) when it is there.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

from wagon_env.analysis.limit_cycle import ConvergenceCriterion
from wagon_env.analysis.validation.targets_ontrack import SEEDS as V_SEEDS
from wagon_env.units import KMH_PER_M_S

#: speeds of the linear stability sweeps of the report [km/h] (the model accepts <= 400)
STABILITY_SPEEDS_KMH = [float(v) for v in range(20, 401, 5)]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="docs", help="folder of VALIDATION.md")
    parser.add_argument("--step", type=float, default=2.0, help="speed step of the ramps "
                                                                "[km/h]")
    parser.add_argument("--reuse", action="store_true", help="reuse cached ramps (CSV)")
    parser.add_argument("--workers", type=int, default=2, help="parallel processes")
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: 20 km/h steps, 0.5 s windows (numbers meaningless)")
    parser.add_argument("--no-progress", action="store_true")
    from wagon_env.executor import add_executor_arguments

    add_executor_arguments(parser, workers=False)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from wagon_env.analysis import existence as E
    from wagon_env.analysis.cli_curve import pendulum_stiffness
    from wagon_env.analysis.curving import run_curve, thesis_cases, write_summary
    from wagon_env.analysis.limit_cycle import model_fingerprint, run_cached
    from wagon_env.analysis.plots import (
        plot_bifurcation,
        plot_curve_forces,
        plot_curve_longitudinal,
    )
    from wagon_env.analysis.stability import plot_stability, stability_sweep
    from wagon_env.analysis.validation import catalogue as C
    from wagon_env.analysis.validation import helpers as V
    from wagon_env.analysis.validation.figures import FIGURES, plot_klingel, plot_ontrack
    from wagon_env.analysis.validation.hints import dynamic_hints, scan_hints
    from wagon_env.analysis.validation.report import report, targets_csv
    from wagon_env.analysis.validation.targets_ontrack import run_ontrack_seeds
    from wagon_env.analysis.validation.targets_stepsize import dt_rms_rows
    from wagon_env.io import atomic_write_text

    if not (args.step > 0 and math.isfinite(args.step)):
        raise ValueError(f"--step = {args.step} must be > 0 km/h")
    t0 = time.perf_counter()
    out = Path(args.out)
    vdir = out / "validation"
    quick = args.quick
    step = 20.0 if quick else args.step
    crit = (ConvergenceCriterion(window=0.5, t_min=1.0, t_max=2.0) if quick
            else ConvergenceCriterion())
    cases = V.ramp_cases(step, crit)
    scan_cases = E.existence_cases(crit)
    stats: dict[str, int] = {}
    from wagon_env.analysis.cli_ramps import ramp_executor, report_runaways

    with ramp_executor(args, [*cases, *scan_cases]) as executor:
        ramps_list = run_cached(cases, vdir / "cache", reuse=args.reuse, workers=args.workers,
                                progress=not args.no_progress, desc="validate ramps",
                                stats=stats, executor=executor)
        scan = run_cached(scan_cases, vdir / "cache", reuse=args.reuse,
                          workers=args.workers, progress=not args.no_progress,
                          desc="existence scan", stats=stats, executor=executor)
    ramps = {r.name: r for r in ramps_list}
    scan_rows = E.rows({r.name: r for r in scan})
    curve_runs = [run_curve(c) for c in tqdm(thesis_cases(), desc="curving", unit="run",
                                             disable=args.no_progress)]
    curves = {r.case.name: r.summary for r in curve_runs}
    write_summary(vdir / "curve_summary.csv", [r.summary for r in curve_runs])
    ontrack, ontrack_res = run_ontrack_seeds((1,) if quick else V_SEEDS)
    dt_rows = dt_rms_rows(duration=2.0 if quick else 8.0)
    speeds = STABILITY_SPEEDS_KMH[::4] if quick else STABILITY_SPEEDS_KMH
    sweeps = {c: stability_sweep(c, [v / KMH_PER_M_S for v in speeds]) for c in ("kbps_empty",
                                                                         "kbps_laden")}
    stability = {c: s.critical_speed for c, s in sweeps.items()}
    stability["vmax"] = speeds[-1] / KMH_PER_M_S
    hints: dict[str, str] = {}
    facts = [V.contact_facts(c) for c in V.conicity_combinations()]
    empty_hc = [ramps[n] for n in V.with_twins(["empty_hc_down"], ramps) if n in ramps]
    if all(facts):
        text = "contact geometry: " + "; ".join(facts)
        if empty_hc and not any(V.oscillating(r).any() for r in empty_hc):
            text += ("; even the empty wagon, for which the thesis also finds the resonance "
                     "attractor, returns to rest on this head at every speed")
        hints["hc_gone_above_124"] = text
    for key, text in scan_hints(scan_rows, ramps).items():
        hints[key] = f"{hints[key]}; {text}" if key in hints else text
    for key, text in dynamic_hints(ramps, dt_rows).items():
        hints[key] = f"{hints[key]}. {text}" if key in hints and key != "*" else text
    targets = C.evaluate(ramps, curves, ontrack, dt_rows, hints,
                         conicity=V.conicity_function("kbps_empty"), stability=stability)

    # ------------------------------------------------------------ figures
    for name, members, title in tqdm(FIGURES, desc="figures", unit="png",
                                     disable=args.no_progress):
        res = [ramps[m] for m in members if m in ramps]
        if not res:
            continue
        crit_v = [r.critical_speed for r in res if r.direction == "down"]
        plot_bifurcation(res, vdir / name, title=title, vlines=crit_v)
    geo = curve_runs[0].geometry
    ideal = [(f"μ = {r.summary.mu:g}, ideal track", r.result) for r in curve_runs
             if r.case.name.startswith("mu") and not r.geometry.has_irregularities]
    plot_curve_forces(ideal, vdir / "fig49_forces.png", geo.curve_start, geo.transition_start,
                      title="kbps_laden 22.5 t, 92 km/h, R400, cant 150 mm (thesis Fig. 49)")
    fig50 = [("QN1" if r.geometry.has_irregularities else "ideal track", r.result)
             for r in curve_runs if r.case.name.startswith("kx5")]
    k2 = next((pendulum_stiffness(r.case) for r in curve_runs
               if r.case.name.startswith("kx5")), None)
    plot_curve_longitudinal(fig50, vdir / "fig50_longitudinal.png", k2_line=k2,
                            title="kx5/ky1, leading wheelset (thesis Fig. 50)")
    plot_klingel(ramps.get("empty_cb_down", ramps.get("empty_down")),
                 vdir / "fig27_klingel.png")
    plot_ontrack(ontrack_res, ontrack, vdir / "fig37_ontrack.png")
    for cfg, sw in sweeps.items():
        load = cfg.removeprefix("kbps_")
        plot_stability(sw, vdir / f"root_locus_{load}.png", vdir / f"stability_{load}.png")
    if scan_rows:
        E.plot_existence(scan_rows, vdir / "existence_laden.png")

    # ------------------------------------------------------------ report
    held = out / "identification" / "identify_heldout.json"
    heldout = json.loads(held.read_text(encoding="utf-8")) if held.is_file() else None
    text = report(targets, ramps, curves, ontrack, dt_rows, step, quick,
                  model_fingerprint(), time.perf_counter() - t0, scan_rows, stats, sweeps,
                  heldout)
    atomic_write_text(out / "VALIDATION.md", text)
    atomic_write_text(vdir / "targets.csv", targets_csv(targets))
    from wagon_env.analysis.validation.targets import tally

    print(f"{tally(targets).headline()}; wrote {out / 'VALIDATION.md'} "
          f"({time.perf_counter() - t0:.0f} s)")

    return report_runaways("validate", [(r.name, r.failure, f"{len(r)} speeds kept in "
                                         f"validation/cache/{r.name}.csv, STOPPED in "
                                         f"VALIDATION.md") for r in ramps_list], out)
