"""Markdown text of docs/VALIDATION.md from the judged targets (``validation.targets``) and
the results: headline tally by kind, target table, ramps, figures, existence scan, curving,
step size, linear stability."""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from wagon_env.analysis.limit_cycle import KMH
from wagon_env.analysis.validation.figures import FIGURES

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


def targets_csv(targets: list) -> str:
    lines = ["key,group,met,simulated,difference"]
    for t in targets:
        lines.append(f"{t.key},{t.group.replace(',', ';')},{t.met},"
                     f"{t.simulated.replace(',', ';')},{t.difference.replace(',', ';')}")
    return "\n".join(lines) + "\n"


def _md(s: str) -> str:
    return s.replace("|", "\\|")


#: labels of the identification's statements (configs/identification/*.yaml ids)
IDENT_LABELS = {
    "table4_kx_k1": "Table 4 longitudinal k1/Fbox [1/m]",
    "table4_kx_k2": "Table 4 longitudinal k2/Fbox [1/m]",
    "table4_ky_fd": "Table 4 lateral Fd/Fbox [-]",
    "secant_stiffness": "secant stiffness K_s at 4.5 mm [N/m]",
    "yaw_eigenfrequency": "carbody yaw eigenfrequency [Hz]",
    "vlin_empty": "empty v_lin, zero attractor 'up to around 100 km/h' [km/h]",
    "ramp160_sequence": "160 km/h ramp: flange > carbody hunting > rest",
    "vnlin_empty": "empty v_nlin, down from 160 [km/h]",
    "flange_lower_end": "lower end of the flange branch [km/h]",
    "carbody_frequency": "carbody-hunting frequency 80-160 km/h [Hz]",
    "f80_f160": "f80/f160 [-]",
    "carbody_amplitude": "carbody-hunting ws amplitude 80-160 km/h [mm]",
    "max_amplitude_speed": "speed of the largest ws amplitude [km/h]",
    "lower_sway_73_78": "lower sway dominating at 73-78 km/h [% of speeds]",
    "up_ramp_flange": "up-ramp flange-to-flange at 130-160 km/h [%]",
    "klingel_empty": "Q_Klingel empty [%]",
    "klingel_laden": "Q_Klingel laden [%]",
    "vnlin_laden": "laden v_nlin [km/h]",
    "lambda_e_3mm": "lambda_e at 3 mm [-]",
    "r400_longitudinal_displacement": "R400 kx5/ky1 longitudinal displacement [mm]",
    "r400_energy_ideal": "R400 kx5/ky1 energy, ideal track [Nm/m]",
    "r400_energy_qn1": "R400 kx5/ky1 energy, QN1 [Nm/m]",
    "rigid_in_phase": "laden wheelset phase rigid / flexible carbody [deg]",
    "klingel_laden_previous": "Q_Klingel of the previous model [%] (no such model here)",
    "laden_no_flange": "laden: no flange-to-flange below 160 km/h",
    "curve_q_outer": "R400 outer-wheel Q/Q0 (mu 0.4)",
    "curve_mu_direction": "R400 mu 0.3 -> 0.4: yaw, Y and E increase",
    "curve_ediss": "R400 energy ratio QN1/ideal, kx5/ky1",
}


def cell_text(v: Any) -> str:
    """Text of one table cell: numbers to 3 digits, ranges as low-high, flags yes/no."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, list | tuple) and not any(
            isinstance(x, list | tuple) or (isinstance(x, float | int) and math.isfinite(x))
            for x in v):
        return "-"  # a range without a finite end: not measured
    if isinstance(v, list | tuple):
        return " / ".join(cell_text(x) for x in v) if v and isinstance(v[0], list | tuple) \
            else "-".join(cell_text(x) for x in v)
    if isinstance(v, float | int):
        if v == math.inf:
            return "stable to 300"
        return "-" if not math.isfinite(v) else f"{v:.3g}"
    return _md(str(v))


def _verdict(ok: Any) -> str:
    return "" if ok is None else (" (met)" if ok else " (**not met**)")


def identification_section(heldout: Mapping[str, Any] | None,
                           readme: str = "identification/README.md") -> list[str]:
    """The identification's prediction bands (issue 23 item 3), generated from
    ``identification/identify_heldout.json`` (``wagon-env identify --heldout``): per
    statement calibration or held-out, the value at the chosen point and the range over the
    consistent points that ran it. ``readme``: the link to docs/identification/README.md
    relative to the file the section goes into."""
    if not heldout or "ranges" not in heldout:
        return ["> The identification's held-out stage has not been run into "
                "`identification/identify_heldout.json`; see "
                f"[docs/identification/README.md]({readme}).", ""]
    pts = heldout["points"]
    chosen = pts[1] if len(pts) > 1 else {}
    members = [p for p in pts[1:] if p.get("consistent")]
    cal = heldout.get("calibration", {})
    n_cons = heldout.get("consistent", 0)
    head = (f"**Identification of the link suspension (issue 23).** "
            f"{heldout.get('scored', '?')} points scored ({heldout.get('first_sample', '?')} "
            f"of the first sample + the refinement), **{n_cons} consistent**; chosen point "
            f"#{heldout.get('chosen')} (the declared rule). Held-out ramps (thesis protocol: "
            f"down from 160 km/h, up from 50 km/h, 1 km/h; laden down-ramps with flexible "
            f"and rigid carbody; R400 curving) ran at {len(members)} consistent points "
            f"({_md(heldout.get('picked', ''))}) and at today's default. Calibration "
            f"statements are never validation; their range is over all {n_cons} consistent "
            f"points. Held-out met: today's default **{pts[0]['met']} of {pts[0]['judged']}**, "
            f"chosen point **{chosen.get('met', '-')} of {chosen.get('judged', '-')}**. "
            f"Declarations: `configs/identification/calibration.yaml`, "
            f"`configs/identification/refinement.yaml`; details: "
            f"[docs/identification/README.md]({readme}).")
    L = ["## Identification: calibration, held-out and the range over the consistent set", "",
         head, "",
         f"| statement | kind | band | today's default | chosen #{heldout.get('chosen')} | "
         f"range over the consistent points | met at |", "|---|---|---|---|---|---|---|"]
    for k, c in cal.items():
        L.append(f"| {IDENT_LABELS.get(k, k)} | calibration | {cell_text(c['band'])} | - | "
                 f"{cell_text(c['chosen'])} | {cell_text(c['range'])} ({c['members']} points) | "
                 f"(not counted) |")
    for k, e in heldout["ranges"].items():
        band = e["band"]
        two = bool(band) and isinstance(band[0], list | tuple)  # one band per measure

        def value(v: Any, two: bool = two) -> str:
            return " / ".join(cell_text(x) for x in v) if two and v is not None \
                else cell_text(v)
        rng = "flag" if not band else cell_text(e["range"])
        L.append(f"| {IDENT_LABELS.get(k, k)} | held-out | "
                 f"{cell_text(band) if band else 'flag'} | "
                 f"{value(e['default'])}{_verdict(e['default_met'])} | "
                 f"{value(e['chosen'])}{_verdict(e['chosen_met'])} | {rng} | "
                 + (f"{e['met']} of {e['judged']} |" if e["judged"] else "not measured |"))
    L.append("")
    return L


def report(targets: list, ramps: dict, curves: dict, ontrack: dict, dt_rows: list,
           step: float, quick: bool, fingerprint: str,
           wall: float, scan_rows: list | None = None,
           stats: dict[str, int] | None = None, sweeps: dict | None = None,
           heldout: Mapping[str, Any] | None = None) -> str:
    """Markdown text of docs/VALIDATION.md."""
    from wagon_env.analysis.validation.targets import tally

    mark = {True: "met", False: "**not met**", None: "n/a"}
    L: list[str] = ["# Validation against the thesis", ""]
    L.append(f"Generated by `wagon-env validate --out docs --step {step:g}` on "
             f"{_dt.date.today().isoformat()} (model sources {fingerprint}, {wall:.0f} s"
             + (f"; {stats.get('computed', 0)} ramps computed, {stats.get('cached', 0)} "
                "read from the cache" if stats else "") + "). "
             "Targets: DESIGN.md \"Validation targets\", issues 5, 13 and 23 (declared one "
             "per target in `wagon_env/analysis/validation/targets_*.py`); reference case "
             "kx3/ky3, "
             "S1002 on 50E3 1:30, 1435 mm, μ 0.4 (Kalker factor μ/0.6: the denominator is "
             "reconstructed, the seed text reads \"reduced with the factor μ/\"), 14 % "
             "vertical friction. Method, criteria and thresholds: "
             "[docs/model/analysis.md](model/analysis.md).")
    L.append("")
    if quick:
        L += ["> **QUICK SMOKE RUN** (20 km/h steps, 0.5 s windows): the numbers below are "
              "not meaningful.", ""]
    dt_bad = [t for t in targets if t.key in ("dt_rms", "dt_vcrit") and t.met is False]
    if dt_bad:
        L += ["> **STEP SIZE NOT CONVERGED.** Halving dt changes the results (see the "
              "step-size section): every other number below depends on dt and is not a "
              "property of the model yet.", ""]
    L += identification_section(heldout)
    L += ["In the table below the ramp targets are scored on the thesis' protocol; the "
          "140 km/h ramps appear only as labelled diagnostics, targets 5 and 15 of the "
          "earlier tables are one row (empty_vlin) and the load effect (a difference of two "
          "rows) is shown as *derived*, not counted. The table is today's default model.", ""]
    tl = tally(targets)
    L += [f"**{tl.independent_met} of {tl.independent} independent targets met.** "
          f"Consistency checks: {tl.consistency_met} of {tl.consistency} passed. "
          f"Calibrated targets (a parameter was set from them; not counted): "
          f"{tl.calibrated}.", "",
          "Kinds: *independent* - the model was not adjusted to it; *calibrated* - a "
          "parameter was set from it (listed below as that parameter's source, never counted "
          "as met); *consistency* - a model-internal check. Bands are the thesis' own spread "
          "or a tolerance stated in the target's declaration, fixed before the run.", "",
          "| # | group | kind | target | thesis | simulated | difference | result | "
          "why (if not met) |", "|---|---|---|---|---|---|---|---|---|"]
    for i, t in enumerate(targets, 1):
        res = mark[t.met] if t.kind != "calibrated" else f"({mark[t.met]}, calibrated)"
        L.append(f"| {i} | {_md(t.group)} | {t.kind} | {_md(t.text)} | {_md(t.thesis)} | "
                 f"{_md(t.simulated)} | {_md(t.difference)} | {res} | {_md(t.why)} |")
    L.append("")
    cal = [t for t in targets if t.kind == "calibrated"]
    L += ["### Calibration sources", "",
          "Thesis statements that set a parameter (their rows above are not counted):", ""]
    L += [f"- {t.calibrates} <- {t.text}: {t.thesis}" for t in cal]
    L += ["- leaf-spring lateral k1/fd of ky3 (configs/suspension.yaml) <- sec. 5.1: "
          "secant stiffness 0.53 MN/m per axlebox at 4.5 mm, empty (no table row)",
          "- carbody.box_width (J_xx, Eq. 68) <- sec. 5.7: J_xx = 34000 kg m^2 laden at "
          "h = 1.4 m (no table row)",
          "- gauge-side radius of the constructed worn head s1002_bv50i30w_1431 <- Fig. 31: "
          "lambda_e = 0.42 (no table row)", ""]
    if sweeps:
        L += stability_section(sweeps)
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
             ("fig37_ontrack.png",
              "on-track test wagon on QN2 at 100 km/h (thesis sec. 4.1, Fig. 22)"),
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
          "speed: empty down-ramps from 160 and 140 km/h with dt and dt/2 (the ramp step limits "
          "the resolution). RMS "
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


def stability_section(sweeps: dict) -> list[str]:
    """Markdown lines: linear critical speeds and least-damped modes (``analysis.stability``)."""
    L = ["## Linear stability (zero attractor)", "",
         "`wagon-env stability`: the model linearised at steady rolling on ideal tangent "
         "track, friction elements stuck (initial stiffness k1, Fig. 5b), contact centred; "
         "eigenvalues named by the states carrying their kinetic energy. Sensitivity of v_lin "
         "to the estimates: [docs/model/analysis.md](model/analysis.md#linear-stability).", "",
         "| config | linear critical speed | least-damped lateral modes at 100 km/h |",
         "|---|---|---|"]
    for cfg, sw in sweeps.items():
        i = int(np.argmin(np.abs(sw.speeds - 100 * KMH)))
        lat = [m for m in sw.modes[i] if 0.3 < m.frequency < 15.0 and any(
            k in m.name for k in ("hunting", "sway", "yaw"))]
        lat = sorted(lat, key=lambda m: m.damping_ratio)[:3]
        modes = "; ".join(f"{m.name} {m.frequency:.2f} Hz, zeta {m.damping_ratio:.3f}"
                          for m in lat)
        L.append(f"| {cfg} | {sw.summary().removeprefix('linear critical speed: ')} | "
                 f"{_md(modes)} |")
    L += ["", "![stability_empty.png](validation/stability_empty.png)", "",
          "![stability_laden.png](validation/stability_laden.png)", ""]
    return L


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
