"""``wagon-env validate --out docs/``: run the validation cases and write docs/VALIDATION.md.

    wagon-env validate --out docs [--step 2] [--reuse] [--workers 2] [--quick]

Speed ramps (about 20, in parallel processes, progress bar) are cached per case as CSV in
``<out>/validation/cache``; ``--reuse`` reads every cached ramp whose case and model sources
are unchanged. Curving, the on-track run and the step-size RMS runs take seconds and are
always recomputed. Figures go to ``<out>/validation/*.png``.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.analysis.limit_cycle import KMH, ConvergenceCriterion

# (file, ramps, title) of the limit-cycle figures, thesis numbering
FIGURES: list[tuple[str, list[str], str]] = [
    ("fig25_empty.png", ["empty_down", "empty_cb_down", "empty_up"],
     "empty 6.5 t, kx3/ky3 (thesis Fig. 25): down-ramps from 160 and 140 km/h, up-ramp"),
    ("fig30_load.png", ["empty_down", "empty_cb_down", "empty_up", "laden_down", "laden_up"],
     "6.5 t vs 22.5 t, nominal conicity (Fig. 30)"),
    ("fig29_model.png", ["laden_down", "laden_previous_down"],
     "laden: new vs previous model (Fig. 29)"),
    ("fig31_conicity.png", ["laden_down", "laden_up", "laden_hc_down", "laden_hc_up",
                            "empty_hc_down", "empty_hc_cb_down"],
     "nominal vs high conicity s1002_bv50i30w_1431, laden and empty (Fig. 31)"),
    ("fig31_conicity_320.png", ["laden_up320", "laden_hc_up320"],
     "laden up-ramps to 320 km/h: flange-to-flange onset (sec. 5.3)"),
    ("fig36_flexibility.png", ["laden_down", "laden_rigid_down", "empty_down",
                               "empty_rigid_down"], "flexible vs rigid carbody and track "
                                                    "(Fig. 36)"),
    ("fig38_39_wear_laden.png", ["laden_new_down", "laden_down", "laden_worn_down"],
     "laden: new kx4/ky1, intermediate kx3/ky3, worn kx1/ky5 (Fig. 38)"),
    ("fig38_39_wear_empty.png", ["empty_new_down", "empty_new_cb_down", "empty_down",
                                 "empty_cb_down", "empty_worn_down", "empty_worn_cb_down"],
     "empty: new, intermediate, worn (Fig. 39)"),
    ("fig40_vertical.png", ["laden_down", "laden_v6_down"],
     "laden: 14 % vs 6 % vertical friction (Fig. 40)"),
    ("fig42_height.png", ["laden_down", "laden_h18_down", "laden_h22_down"],
     "laden: mass-centre height 1.4 / 1.8 / 2.2 m (Fig. 42)"),
    ("fig43_variable.png", ["laden_down", "laden_variable_down"],
     "laden: constant vs variable characteristics (Fig. 43)"),
    ("fig44_45_play.png", ["laden_down", "laden_play_down", "empty_cb_down",
                           "empty_play_cb_down"],
     "rigid connection vs 0.4 mm bearing play (Fig. 44-45)"),
    ("fig_dt.png", ["empty_down", "empty_halfdt_down"], "empty: dt vs dt/2 (step-size study)"),
]

# per-target extra "why" when not met (the model parts they depend on)
HINTS = {
    "empty_flange": "no flange-bounded 4.5-6 Hz motion: depends on the contact geometry "
                    "(amplitude-dependent conicity, flange) of the contact module",
    "curve_q_outer": "quasi-static load transfer: mass-centre height, cant, contact angles",
    "hc_gone_above_124": "the measured worn BV50i30w rail of the thesis is not available; the "
                         "constructed head matches lambda_e = 0.41 at 3 mm only, not the "
                         "amplitude dependence nor the contact geometry that shape the "
                         "thesis' resonance attractor; with it the laden wagon returns to rest "
                         "after the kick at every speed",
    "laden_play_down": "both keep the same carbody-hunting cycle (amplitudes and frequencies "
                       "agree above the fold, ramps below) down to a fold where it "
                       "vanishes abruptly, and the fold speed moves",
    "laden_variable_down": "as for the bearing play: the same cycle down to an abrupt fold "
                           "that moves",
    "hc_flange_onset": "neither the nominal nor the high-conicity laden wagon reaches "
                       "flange-to-flange motion on the up-ramp to 318 km/h (thesis: above "
                       "300 and 240 km/h), so the direction cannot be shown; the constructed "
                       "worn head differs from the measured rail in lambda_e(amplitude) (see "
                       "the high-conicity target)",
    "ontrack_freq": "carbody modes (lower sway) of the 18 t test wagon on QN2",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default="docs", help="folder of VALIDATION.md")
    parser.add_argument("--step", type=float, default=2.0, help="speed step of the ramps "
                                                                "[km/h]")
    parser.add_argument("--reuse", action="store_true", help="reuse cached ramps (CSV)")
    parser.add_argument("--workers", type=int, default=2, help="parallel processes")
    parser.add_argument("--quick", action="store_true",
                        help="smoke run: 20 km/h steps, 0.5 s windows (numbers meaningless)")
    parser.add_argument("--no-progress", action="store_true")


def provisional_parts() -> list[str]:
    """Modules of main that still declare themselves PROVISIONAL stand-ins."""
    import importlib

    out = []
    for name in ("wagon_env.sim.interfaces", "wagon_env.vehicle.parts"):
        try:
            mod = importlib.import_module(name)
        except ImportError:
            continue
        if "PROVISIONAL" in (mod.__doc__ or ""):
            out.append(name)
    return out


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from wagon_env.analysis import existence as E
    from wagon_env.analysis import validation as V
    from wagon_env.analysis.curving import run_curve, thesis_cases, write_summary
    from wagon_env.analysis.limit_cycle import _model_fingerprint, run_cached
    from wagon_env.analysis.plots import (
        plot_bifurcation,
        plot_curve_forces,
        plot_curve_longitudinal,
    )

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
    stats: dict[str, int] = {}
    ramps_list = run_cached(cases, vdir / "cache", reuse=args.reuse, workers=args.workers,
                            progress=not args.no_progress, desc="validate ramps", stats=stats)
    ramps = {r.name: r for r in ramps_list}
    scan = run_cached(E.existence_cases(crit), vdir / "cache", reuse=args.reuse,
                      workers=args.workers, progress=not args.no_progress,
                      desc="existence scan", stats=stats)
    scan_rows = E.rows({r.name: r for r in scan})
    curve_runs = [run_curve(c) for c in tqdm(thesis_cases(), desc="curving", unit="run",
                                             disable=args.no_progress)]
    curves = {r.case.name: r.summary for r in curve_runs}
    write_summary(vdir / "curve_summary.csv", [r.summary for r in curve_runs])
    ontrack, ontrack_res = V.run_ontrack()
    dt_rows = V.dt_rms_rows(duration=2.0 if quick else 8.0)
    prov = provisional_parts()
    hints = dict(HINTS)
    if prov:
        hints["*"] = "provisional stand-ins in main (" + ", ".join(prov) + ")"
    facts = [V.contact_facts(c) for c in V.conicity_combinations()]
    empty_hc = [ramps[n] for n in V.with_twins(["empty_hc_down"], ramps) if n in ramps]
    if all(facts):
        text = "; contact geometry: " + "; ".join(facts)
        if empty_hc and not any(V._oscillating(r).any() for r in empty_hc):
            text += ("; even the empty wagon, for which the thesis also finds the resonance "
                     "attractor, returns to rest on this head at every speed")
        hints["hc_gone_above_124"] += text
    for key, text in scan_hints(scan_rows, ramps).items():
        hints[key] = f"{hints[key]}; {text}" if key in hints else text
    for key, text in dynamic_hints(ramps, dt_rows).items():  # model reason first, then facts
        hints[key] = f"{hints[key]}. {text}" if key in hints and key != "*" else text
    targets = V.evaluate(ramps, curves, ontrack, dt_rows, hints,
                         conicity=V.conicity_function("kbps_empty"))
    if prov:
        for t in targets:
            if t.met is False and "provisional" not in t.why:
                t.why = (t.why + "; " if t.why else "") + "provisional contact/suspension"

    # ------------------------------------------------------------ figures
    figs = list(FIGURES)
    for name, members, title in tqdm(figs, desc="figures", unit="png",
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
    from wagon_env.analysis.cli_curve import _pendulum_stiffness

    k2 = next((_pendulum_stiffness(r.case) for r in curve_runs
               if r.case.name.startswith("kx5")), None)
    plot_curve_longitudinal(fig50, vdir / "fig50_longitudinal.png", k2_line=k2,
                            title="kx5/ky1, leading wheelset (thesis Fig. 50)")
    _plot_klingel(ramps.get("empty_cb_down", ramps.get("empty_down")),
                  vdir / "fig27_klingel.png")
    _plot_ontrack(ontrack_res, ontrack, vdir / "fig37_ontrack.png")
    if scan_rows:
        E.plot_existence(scan_rows, vdir / "existence_laden.png")

    # ------------------------------------------------------------ report
    text = report(targets, ramps, curves, ontrack, dt_rows, prov, step, quick,
                  _model_fingerprint(), time.perf_counter() - t0, scan_rows, stats)
    from wagon_env.io import atomic_write_text

    atomic_write_text(out / "VALIDATION.md", text)
    atomic_write_text(vdir / "targets.csv", _targets_csv(targets))
    n_met = sum(t.met is True for t in targets)
    print(f"{n_met}/{len(targets)} targets met; wrote {out / 'VALIDATION.md'} "
          f"({time.perf_counter() - t0:.0f} s)")
    return 0


def scan_hints(scan_rows: list, ramps: dict | None = None) -> dict[str, str]:
    """"why" texts measured by the laden existence scan (``analysis.existence``); ``ramps``
    (the validation ramps) tell whether the 160 km/h ramps found the variants' hunting."""
    from wagon_env.analysis import existence as E
    from wagon_env.analysis.validation import MASS_CENTRE, RAMPS, _oscillating

    found = {float(spec.overrides[MASS_CENTRE]): bool(_oscillating(ramps[spec.name]).any())
             for spec in RAMPS if MASS_CENTRE in spec.overrides and ramps and spec.name in ramps}
    out = {"height_freq": E.height_text(scan_rows, found),
           "previous_model": E.coupling_text(scan_rows)}
    border = E.border_text(scan_rows)
    for key in ("laden_play_down", "laden_variable_down"):
        out[key] = border
    return {k: v for k, v in out.items() if v}


def dynamic_hints(ramps: dict, dt_rows: list) -> dict[str, str]:
    """"why" texts that follow from the results themselves: no surviving oscillation,
    a step size that is not converged."""
    from wagon_env.analysis.validation import _oscillating, with_twins

    out: dict[str, str] = {}
    dead = {load for load in ("empty", "laden") if f"{load}_down" in ramps
            and not _oscillating(ramps[f"{load}_down"]).any()}
    for load in dead:
        text = (f"no oscillation survives the kick on the {load} down-ramp (the motion decays "
                "at every speed 160-50 km/h)")
        for key in (f"{load}_vcrit", f"{load}_cb_freq", f"{load}_cb_amp", "load_vcrit",
                    "load_freq", "v6_direction", "height_freq", f"wear_{load}",
                    f"flex_{load}", "previous_model"):
            if load == "empty" and key in ("v6_direction", "height_freq", "previous_model"):
                continue
            out.setdefault(key, text)
    crit_rows = [r for r in dt_rows if r.get("criterion", True)]
    if crit_rows and max(abs(r["rel_change"]) for r in crit_rows) >= 0.01:
        worst = max(crit_rows, key=lambda r: abs(r["rel_change"]))
        text = (f"the integration is not converged at this dt: {worst['signal']} at "
                f"{worst['speed_kmh']:g} km/h changes {worst['rel_change'] * 100:+.1f} % with "
                "dt/2")
        out["dt_rms"] = text
        out["dt_vcrit"] = text
    # every other target not met: what its ramps did (facts, so the reader sees why)
    for key, names in TARGET_RAMPS.items():
        facts = [ramp_facts(ramps[n]) for n in with_twins(names, ramps) if n in ramps]
        if facts:
            out.setdefault(key, "ramps: " + "; ".join(facts))
    return out


#: the ramps a target is decided on (for the "why" of targets not met); empty down-ramps
#: bring their 140 km/h twins along (``validation.with_twins``)
TARGET_RAMPS = {
    "empty_vcrit": ["empty_down"],
    "empty_cb_freq": ["empty_down"],
    "empty_cb_amp": ["empty_down"],
    "load_vcrit": ["empty_down", "laden_down"],
    "hc_gone_above_124": ["laden_hc_down", "laden_hc_up", "empty_hc_down"],
    "hc_flange_onset": ["laden_up320", "laden_hc_up320"],
    "height_freq": ["laden_down", "laden_h18_down", "laden_h22_down"],
    "flex_laden": ["laden_down", "laden_rigid_down"],
    "flex_empty": ["empty_down", "empty_rigid_down"],
    "previous_model": ["laden_down", "laden_previous_down"],
    "wear_laden": ["laden_new_down", "laden_down", "laden_worn_down"],
    "wear_empty": ["empty_new_down", "empty_down", "empty_worn_down"],
    "laden_play_down": ["laden_down", "laden_play_down"],
    "empty_play_down": ["empty_down", "empty_play_down"],
    "laden_variable_down": ["laden_down", "laden_variable_down"],
}

ATTRACTOR_CLASSES = ("carbody", "flange", "other", "failed")


def attractor_bands(r: Any) -> list[tuple[str, np.ndarray]]:
    """(class, mask of its speeds) for every attractor class the ramp found, in order."""
    return [(cls, m) for cls in ATTRACTOR_CLASSES if (m := r.where(cls)).any()]


def ramp_facts(r: Any) -> str:
    """One-line summary of a ramp: attractor bands with amplitude and frequency, v_crit."""
    parts = []
    for cls, m in attractor_bands(r):
        v = r.speed[m] / KMH
        txt = f"{cls} {v.min():.0f}-{v.max():.0f} km/h"
        if cls != "failed":
            a = r.ws_amp[m] * 1e3
            f = r.freq[m]
            txt += f" ({a.min():.1f}-{a.max():.1f} mm"
            if np.isfinite(f).any():
                txt += f", {np.nanmin(f):.1f}-{np.nanmax(f):.1f} Hz"
            txt += ")"
        parts.append(txt)
    body = ", ".join(parts) if parts else "no oscillation survives the kick (decays at every speed)"
    return f"{r.name}: {body}"


def _targets_csv(targets: list) -> str:
    lines = ["key,group,met,simulated,difference"]
    for t in targets:
        lines.append(f"{t.key},{t.group.replace(',', ';')},{t.met},"
                     f"{t.simulated.replace(',', ';')},{t.difference.replace(',', ';')}")
    return "\n".join(lines) + "\n"


def _md(s: str) -> str:
    return s.replace("|", "\\|")


def report(targets: list, ramps: dict, curves: dict, ontrack: dict, dt_rows: list,
           provisional: list[str], step: float, quick: bool, fingerprint: str,
           wall: float, scan_rows: list | None = None,
           stats: dict[str, int] | None = None) -> str:
    """Markdown text of docs/VALIDATION.md."""
    mark = {True: "met", False: "**not met**", None: "n/a"}
    n_met = sum(t.met is True for t in targets)
    L: list[str] = ["# Validation against the thesis", ""]
    L.append(f"Generated by `wagon-env validate --out docs --step {step:g}` on "
             f"{_dt.date.today().isoformat()} (model sources {fingerprint}, {wall:.0f} s"
             + (f"; {stats.get('computed', 0)} ramps computed, {stats.get('cached', 0)} "
                "read from the cache" if stats else "") + "). "
             "Targets: DESIGN.md \"Validation targets\" and issue 5; reference case kx3/ky3, "
             "S1002 on 50E3 1:30, 1435 mm, μ 0.4, 14 % vertical friction. Method, criteria "
             "and thresholds: [docs/model/analysis.md](model/analysis.md).")
    L.append("")
    if quick:
        L += ["> **QUICK SMOKE RUN** (20 km/h steps, 0.5 s windows): the numbers below are "
              "not meaningful.", ""]
    if provisional:
        L += ["> **PROVISIONAL MODEL.** These modules are still stand-ins: "
              + ", ".join(f"`{p}`" for p in provisional) + ". Contact geometry (constant "
              "conicity) and suspension characteristics (Table 3 cases) are not the final ones, "
              "so the numbers are not the calibration; rerun after they land.", ""]
    dt_bad = [t for t in targets if t.key in ("dt_rms", "dt_vcrit") and t.met is False]
    if dt_bad:
        L += ["> **STEP SIZE NOT CONVERGED.** Halving dt changes the results (see the "
              "step-size section): every other number below depends on dt and is not a "
              "property of the model yet.", ""]
    L += [f"**{n_met} of {len(targets)} targets met.**", "",
          "| # | group | target | thesis | simulated | difference | result | why (if not met) |",
          "|---|---|---|---|---|---|---|---|"]
    for i, t in enumerate(targets, 1):
        L.append(f"| {i} | {_md(t.group)} | {_md(t.text)} | {_md(t.thesis)} | "
                 f"{_md(t.simulated)} | {_md(t.difference)} | {mark[t.met]} | "
                 f"{_md(t.why)} |")
    L.append("")
    L += ["## Critical speeds and attractors per ramp", "",
          "| ramp | config | overrides | speeds | v_crit (down) | attractors found | wall |",
          "|---|---|---|---|---|---|---|"]
    for r in ramps.values():
        kinds = [f"{cls} {r.speed[m].min() / KMH:.0f}-{r.speed[m].max() / KMH:.0f}"
                 for cls, m in attractor_bands(r)]
        ov = ", ".join(f"{k}={v}" for k, v in r.overrides.items()) or "-"
        vc = r.critical_speed
        vtxt = "-" if r.direction != "down" else (f"{vc / KMH:.0f}" if math.isfinite(vc)
                                                  else "none")
        span = f"{r.speed.min() / KMH:.0f}-{r.speed.max() / KMH:.0f}" if len(r) else "-"
        found = "; ".join(kinds) or "none"
        if r.failure:
            found += f"; STOPPED: {_md(r.failure[:160])}"
        L.append(f"| {r.name} | {r.config} | {_md(ov)} | {span} | {vtxt} | {found} | "
                 f"{r.wall_time:.0f} s |")
    L.append("")
    L += ["## Figures", "",
          "Each panel set follows thesis Fig. 25: a) lateral amplitude of the leading wheelset, "
          "b) carbody lateral acceleration amplitude above it, c) 99.85 % percentile of Y11r "
          "(outward), d) dominating frequency of the carbody lateral acceleration; '+' "
          "down-ramp from 160 km/h, 'o' up-ramp from 50 km/h; dotted lines: critical speeds. "
          "The thesis figures are not reproduced (text only); their numbers are in the "
          "table above.", ""]
    by_fig: dict[str, list] = {}
    for t in targets:
        if t.figure:
            by_fig.setdefault(t.figure, []).append(t)
    for name, members, title in FIGURES:
        if not any(m in ramps for m in members):
            continue
        L += [f"### {title}", "", f"![{name}](validation/{name})", ""]
        for t in by_fig.get(name, []):
            L.append(f"- {t.text}: thesis {t.thesis}; simulated {t.simulated} -> "
                     f"{mark[t.met]}")
        L.append("")
    extra = [("fig27_klingel.png", "Klingel frequencies vs simulation (thesis Fig. 27)"),
             ("fig37_ontrack.png", "on-track test wagon on QN2 at 100 km/h (thesis Fig. 37)"),
             ("fig49_forces.png", "R400 curve entry, Y and Q (thesis Fig. 49)"),
             ("fig50_longitudinal.png", "longitudinal suspension, kx5/ky1 with and without "
                                        "irregularities (thesis Fig. 50)")]
    for name, title in extra:
        L += [f"### {title}", "", f"![{name}](validation/{name})", ""]
        for t in by_fig.get(name, []):
            L.append(f"- {t.text}: thesis {t.thesis}; simulated {t.simulated} -> "
                     f"{mark[t.met]}")
        L.append("")
    if scan_rows:
        L += existence_section(scan_rows)
    L += ["## Quasi-static curving, R400 (thesis Table 9, Fig. 48-51)", "",
          "Averages over the circular curve (from 30 m after its start). Leading outer wheel = "
          "wheel 1 right (left curve). Radial ratio = box displacement (dx_r - dx_l)/2 over "
          "Eq. 82.", "",
          "| run | Q_out/Q0 | Y_out [kN] | ws1 yaw [mrad] | radial ratio ws1 | E leading outer "
          "[Nm/m] | note |", "|---|---|---|---|---|---|---|"]
    for s in curves.values():
        L.append(f"| {s.name} | {s.q_outer_ratio:.3f} | {s.Y[s.outer] * 1e-3:.1f} | "
                 f"{s.ws_yaw[0] * 1e3:.2f} | {s.radial_ratio[0]:.2f} | "
                 f"{s.e_diss_leading_outer:.1f} | {_md(s.failure[:90])} |")
    if curves:
        s0 = next(iter(curves.values()))
        L += ["", f"Thesis estimates: needed Δr (Eq. 81) = {s0.dr_needed * 1e3:.2f} mm, "
                  f"radial displacement (Eq. 82) = {s0.x_needed * 1e3:.2f} mm per box.", ""]
    L += ["## Step-size convergence", "",
          "Halving dt (DESIGN.md: critical speed change < 1 km/h, RMS change < 1 %). Critical "
          "speed: empty down-ramp with dt and dt/2 (the ramp step limits the resolution). RMS "
          "about the mean over the kick response at fixed speed, every step recorded; wheel-rail "
          "forces low-pass filtered at 20 Hz as EN 14363 evaluates them (the raw rows, marked "
          "*, are dominated by the 300-500 Hz wheel-on-rail vertical mode and are not a "
          "criterion):", "",
          "| speed [km/h] | signal | RMS dt | RMS dt/2 | change |", "|---|---|---|---|---|"]
    for r in dt_rows:
        star = "" if r.get("criterion", True) else " *"
        L.append(f"| {r['speed_kmh']:g} | {r['signal']}{star} | {r['rms_dt']:.4g} | "
                 f"{r['rms_dt2']:.4g} | {r['rel_change'] * 100:+.3f} % |")
    L += ["", "## Regenerate", "", "```", "wagon-env validate --out docs --step 1 --reuse",
          "```", "Cached ramps: `docs/validation/cache/*.csv` (key = case + model sources).", ""]
    return "\n".join(L)


def existence_section(scan_rows: list) -> list[str]:
    """Markdown lines: where the laden carbody-hunting attractor exists (table + figure)."""
    from wagon_env.analysis.existence import SCAN_STEP_KMH, SCAN_VMAX_KMH

    L = ["## Where the laden carbody-hunting attractor exists", "",
         f"A down-ramp from {SCAN_VMAX_KMH:g} km/h ({SCAN_STEP_KMH:g} km/h steps, the thesis "
         "method started higher than its 160 km/h) per variant, one parameter changed at a "
         "time from the laden reference. It measures why the mass-centre-height and "
         "previous-model ramps from 160 km/h find no attractor, and how far small "
         "suspension changes move the laden critical speed (the bearing-play and "
         "variable-characteristics targets).", "",
         "![existence_laden.png](validation/existence_laden.png)", "",
         "| variant | overrides | critical speed [km/h] | carbody-hunting amplitude [mm] | "
         "frequency [Hz] | attractors |", "|---|---|---|---|---|---|"]
    for r in scan_rows:
        ov = ", ".join(f"{k}={v}" for k, v in r.variant.overrides.items()) or "- (reference)"
        vc = f"{r.v_crit / KMH:.0f}" if math.isfinite(r.v_crit) else f"none to {SCAN_VMAX_KMH:g}"
        amp = f"{r.amp[0] * 1e3:.1f}-{r.amp[1] * 1e3:.1f}" if r.hunts else "-"
        fr = f"{r.freq[0]:.2f}-{r.freq[1]:.2f}" if r.hunts else "-"
        L.append(f"| {_md(r.variant.label)} | {_md(ov)} | {vc} | {amp} | {fr} | "
                 f"{', '.join(r.classes) or 'none'} |")
    return L + [""]


def _plot_klingel(res: Any, path: Path) -> None:
    """Thesis Fig. 27: f_free, f_stiff (Eq. 71-72, lambda_e 0.12) and simulated frequencies."""
    from wagon_env.analysis import linear
    from wagon_env.analysis.plots import _plt
    from wagon_env.analysis.validation import NOMINAL_CONICITY
    from wagon_env.io import atomic_savefig

    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    v = np.linspace(50, 160, 50) * KMH
    ax.plot(v / KMH, [linear.klingel_free(x, NOMINAL_CONICITY) for x in v], "k-",
            label=f"f_free (Eq. 71, λe {NOMINAL_CONICITY})")
    ax.plot(v / KMH, [linear.klingel_stiff(x, NOMINAL_CONICITY, 4.5) for x in v], "k--",
            label="f_stiff (Eq. 72, a 4.5 m)")
    if res is not None:
        m = np.array([c not in ("none", "failed") for c in res.attractor], dtype=bool)
        ax.plot(res.speed[m] / KMH, res.freq[m], "+", color="tab:blue",
                label="f_sim, empty down-ramp")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("frequency [Hz]")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Klingel frequencies vs simulation (thesis Fig. 27)")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)


def _plot_ontrack(res: Any, measures: dict, path: Path) -> None:
    """Thesis Fig. 37: lateral carbody acceleration above both wheelsets (10 s window) and
    their amplitude spectra."""
    from wagon_env.analysis.plots import _plt
    from wagon_env.io import atomic_savefig

    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(9, 7))
    t = res.time
    acc = res["cb_acc_y"]
    m = (t >= t[-1] / 2) & (t <= t[-1] / 2 + 10.0)
    axes[0].plot(t[m], acc[m, 0], "--", label="above leading wheelset")
    axes[0].plot(t[m], acc[m, 1], "-", label="above trailing wheelset")
    axes[0].set_xlabel("time [s]")
    axes[0].set_ylabel("lateral carbody acc. [m/s²]")
    from scipy.signal import welch

    fs = 1.0 / float(np.median(np.diff(t)))
    sel = res["distance"] > 50.0
    for k, ls in ((0, "--"), (1, "-")):
        x = acc[sel, k] - acc[sel, k].mean()
        f, psd = welch(x, fs=fs, nperseg=min(x.size, int(20 * fs)))
        keep = f <= 10.0
        axes[1].plot(f[keep], psd[keep], ls)
    axes[1].axvline(1.8, color="k", ls=":", label="thesis 1.8 Hz")
    axes[1].axvline(measures.get("freq", math.nan), color="tab:red", ls=":",
                    label=f"dominating {measures.get('freq', math.nan):.2f} Hz")
    axes[1].set_xlabel("frequency [Hz]")
    axes[1].set_ylabel("Welch PSD [(m/s²)²/Hz]")
    for a in axes:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("kbps_test 18 t, h 1.3 m, QN2, 100 km/h (thesis Fig. 37)")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)
