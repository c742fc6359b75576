"""``wagon-env identify --heldout``: the held-out stage of the identification study.

Reads the finished ``identify.csv`` (the study's result; nothing is re-scored), applies the
declared rule, and runs the thesis' ramps (``identification_ramps``) at the chosen point, a
spread sample of the consistent set (``--spread`` points in all, the chosen one included)
and today's default; the chosen point and the default also run the laden down-ramp and the
R400 curving cases (``identification_ramps.curving_measures``). Writes
``identify_heldout.json`` (per point: parameters, measures, verdicts against the declared
held-out bands, tally), ``identify_heldout.md`` (the table), ``identify_ramps.png`` and
``identify_gauge.png``. When the consistent set is empty the points of least maximum
normalised error stand in for it, and the files say so.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.analysis import identification as ident
from wagon_env.analysis import identification_ramps as ir
from wagon_env.analysis.identification_store import read_all
from wagon_env.analysis.validation.report import cell_text, identification_section
from wagon_env.units import KMH_PER_M_S


def pick_points(rows: Sequence[Mapping[str, Any]], choice: ident.Choice, n: int
                ) -> tuple[list[int], str]:
    """(indices with ramps, how they were picked): the chosen point first, then a spread
    sample of the rest of the consistent set; the closest misses when the set is empty."""
    by = {int(r["index"]): r for r in rows}
    if choice.chosen is None:
        order = sorted(rows, key=lambda r: (r["worst_error"], r["objective"]))
        return ([int(r["index"]) for r in order[:n]],
                f"consistent set EMPTY: the {n} points of least maximum normalised error")
    rest = [by[i] for i in choice.consistent if i != choice.chosen]
    picked = [choice.chosen, *ident.spread_sample(rest, n - 1)]
    how = (f"chosen point + spread sample of {len(picked) - 1} of the other "
           f"{len(rest)} consistent points (greedy max-min distance over the link parameters)")
    if len(picked) < n:  # a small set: every member, then the nearest misses, said so
        misses = sorted((r for r in rows if not r["consistent"]),
                        key=lambda r: (r["worst_error"], r["objective"]))
        extra = [int(r["index"]) for r in misses[:n - len(picked)]]
        how = (f"the consistent set has only {len(picked)} point(s), all with ramps; "
               f"{len(extra)} nearest misses outside it added (least maximum normalised "
               f"error: {', '.join(f'p{i}' for i in extra)}), NOT members of the set")
        picked += extra
    return picked, how


def _point(row: Mapping[str, Any]) -> dict[str, float]:
    return {k: float(row[k]) for k in (*ident.LINK_PARAMS, "gauge")}


def run_heldout(args: argparse.Namespace) -> int:
    from wagon_env.io import atomic_write_text

    decl = ident.load_declaration(args.declaration)
    out = Path(args.out)
    rows = read_all(out / "identify.csv", decl)
    if not rows:
        raise ValueError(f"{out / 'identify.csv'} holds no rows")
    choice = ident.choose(rows, decl)
    ref = _refinement(args)
    held_out = decl.held_out if ref is None else ir.merged_held_out(decl.held_out,
                                                                    ref.held_out)
    n = args.spread if args.spread is not None else (ref.heldout_points if ref else 5)
    picked, how = pick_points(rows, choice, max(1, n))
    by = {int(r["index"]): r for r in rows}
    labels = {i: ("chosen" if i == choice.chosen else f"p{i}") for i in picked}
    cases = ir.point_cases(ir.DEFAULT_POINT, None, out, laden=True)
    for i in picked:
        cases += ir.point_cases(labels[i], _point(by[i]), out, laden=True)
    first = _point(by[picked[0]])
    gauge_cases = {g: ir.point_cases(f"gauge{round(g * 1e3)}", {**first, "gauge": g}, out)[0]
                   for g in decl.gauges if g != first["gauge"]}
    cases += list(gauge_cases.values())  # last: the essential ramps finish first
    workers = args.workers or 2
    ramps = ir.run_cases(cases, out / "ramps", workers=workers,
                         progress=not args.no_progress)
    bands = ir.held_out_bands(held_out)
    report: dict[str, Any] = {"declaration": str(decl.path),
                              "refinement": None if ref is None else str(ref.path),
                              "first_sample": decl.points, "scored": len(rows),
                              "picked": how,
                              "chosen": choice.chosen, "consistent": len(choice.consistent),
                              "points": []}
    entries = [(ir.DEFAULT_POINT, None)] + [(labels[i], by[i]) for i in picked]
    for label, row in entries:
        point = None if row is None else _point(row)
        gauge = 1.435 if point is None else point["gauge"]
        v_empty = (ident.linear_critical_speed(None, "kbps_empty") if row is None
                   else float(row["vlin_empty_kmh"]) if math.isfinite(row["vlin_empty_kmh"])
                   else math.inf)
        m = ir.measures(ramps, label, gauge, v_empty)
        if f"{label}_laden_down" in ramps:
            m["vlin_laden"] = ident.linear_critical_speed(point, "kbps_laden")
            m.update(ir.curving_measures(point, out))
        v = ir.verdicts(m, bands)
        judged = [x for x in v.values() if x is not None]
        report["points"].append({
            "label": label, "index": None if row is None else int(row["index"]),
            "parameters": point, "consistent": None if row is None else bool(row["consistent"]),
            "measures": m, "verdicts": v, "met": sum(judged), "judged": len(judged)})
    report["ranges"] = prediction_bands(report, bands)
    report["calibration"] = calibration_ranges(rows, choice, decl)
    atomic_write_text(out / "identify_heldout.json",
                      json.dumps(report, indent=2, default=_json_default))
    atomic_write_text(out / "identify_heldout.md", markdown(report, bands))
    fig = plot_ramps(ramps, [e[0] for e in entries], out / "identify_ramps.png")
    from wagon_env.analysis.identification_modes import plot_modes

    mfig = plot_modes(ramps, [e[0] for e in entries], out / "identify_modes.png")
    print(f"wrote {mfig}")
    from wagon_env.analysis.identification_gauge import plot_gauge_sensitivity

    nlin = {g: ramps[c.name].critical_speed * KMH_PER_M_S for g, c in gauge_cases.items()
            if c.name in ramps}
    nlin[first["gauge"]] = report["points"][1]["measures"].get("vnlin_empty", math.nan)
    gfig = plot_gauge_sensitivity(first, decl.gauges, nlin, out / "identify_gauge.png")
    print(f"wrote {gfig}")
    for p in report["points"]:
        print(f"{p['label']}: {p['met']} of {p['judged']} held-out measures met; down: "
              f"{p['measures'].get('down_sequence', '-')}; v_nlin "
              f"{p['measures'].get('vnlin_empty', math.nan):.0f} km/h, v_lin "
              f"{p['measures'].get('vlin_empty', math.nan):.0f} km/h")
    print(f"wrote {out / 'identify_heldout.json'}, {out / 'identify_heldout.md'}, {fig}")
    return 0


def _refinement(args: argparse.Namespace) -> ident.Refinement | None:
    """The refinement declaration (its held-out measures), None where there is none."""
    path = getattr(args, "refinement", None)
    try:
        return ident.load_refinement(path)
    except FileNotFoundError:
        if path is not None:
            raise
        return None


def _finite(v: Any) -> list[float]:
    xs = v if isinstance(v, tuple | list) else [v]
    return [float(x) for x in xs if isinstance(x, int | float) and not isinstance(x, bool)
            and math.isfinite(float(x))]


def prediction_bands(report: Mapping[str, Any], bands: Mapping[str, Any]
                     ) -> dict[str, dict[str, Any]]:
    """Per held-out measure: the value at the chosen point (the first point after today's
    default), the [min, max] over the consistent points with ramps (a range measure: over
    both its ends; a two-measure statement: per measure), how many of them meet it, and
    today's default."""
    pts = report["points"]
    default = pts[0]
    chosen = pts[1] if len(pts) > 1 else None
    members = [p for p in pts[1:] if p.get("consistent")]
    out: dict[str, dict[str, Any]] = {}
    for k in [*bands, *ir.HELD_OUT_FLAGS]:
        if k == "up_ramp_zero_kept":
            continue
        vals = [p["measures"].get(k) for p in members]
        entry: dict[str, Any] = {
            "band": bands.get(k), "default": default["measures"].get(k),
            "default_met": default["verdicts"].get(k),
            "chosen": None if chosen is None else chosen["measures"].get(k),
            "chosen_met": None if chosen is None else chosen["verdicts"].get(k),
            "members": len(members),
            "met": sum(bool(p["verdicts"].get(k)) for p in members),
            "judged": sum(p["verdicts"].get(k) is not None for p in members)}
        if k in ir.HELD_OUT_FLAGS:
            entry["range"] = None
        elif isinstance(bands.get(k), tuple) and isinstance(bands[k][0], tuple):
            per = [[_finite(v[j]) if isinstance(v, tuple | list) else [] for v in vals]
                   for j in range(len(bands[k]))]
            entry["range"] = [_span([x for xs in col for x in xs]) for col in per]
        else:
            entry["range"] = _span([x for v in vals for x in _finite(v)])
        out[k] = entry
    return out


def calibration_ranges(rows: Sequence[Mapping[str, Any]], choice: ident.Choice,
                       decl: ident.Declaration) -> dict[str, dict[str, Any]]:
    """Per calibration statement: band, value at the chosen point and [min, max] over the
    whole consistent set (scored for every point; no ramps needed)."""
    by = {int(r["index"]): r for r in rows}
    members = [by[i] for i in choice.consistent]
    out = {}
    for st in decl.calibration:
        vals = [float(r[f"{st.id}_value"]) for r in members]
        out[st.id] = {"band": [st.low, st.high], "unit": st.unit, "target": st.value,
                      "chosen": (None if choice.chosen is None
                                 else float(by[choice.chosen][f"{st.id}_value"])),
                      "range": _span([v for v in vals if math.isfinite(v)]),
                      "members": len(members)}
    return out


def _span(xs: Sequence[float]) -> list[float] | None:
    return [min(xs), max(xs)] if xs else None


def _json_default(x: Any) -> Any:
    if isinstance(x, np.generic):
        return x.item()
    return str(x)


def markdown(report: Mapping[str, Any], bands: Mapping[str, tuple[float, float]]) -> str:
    """One column per point, one row per held-out measure (value and verdict)."""
    pts = report["points"]
    keys = [*bands, *ir.HELD_OUT_FLAGS]
    keys = [k for k in keys if k != "up_ramp_zero_kept"]
    head = "| measure | band | " + " | ".join(p["label"] for p in pts) + " |"
    lines = [f"Points with ramps: {report['picked']}.", "", head,
             "|---|---|" + "---|" * len(pts)]
    for k in keys:
        cells = []
        for p in pts:
            v, ok = p["measures"].get(k), p["verdicts"].get(k)
            mark = "" if ok is None else (" (met)" if ok else " (**not met**)")
            cells.append(cell_text(v) + mark)
        band = bands.get(k)
        lines.append(f"| {k} | {cell_text(band) if band else 'flag'} | " + " | ".join(cells) + " |")
    for k in ("down_sequence", "up_sequence", "laden_sequence", "vlin_empty", "vlin_laden",
              "up_ramp_zero_kept", "lambda_e_1mm", "curve_q_outer_text",
              "curve_mu_direction_text", "curve_ediss_text"):
        lines.append(f"| {k} (diagnostic) | - | "
                     + " | ".join(cell_text(p["measures"].get(k)) for p in pts) + " |")
    lines.append("| **held-out met** | | " + " | ".join(
        f"**{p['met']} of {p['judged']}**" for p in pts) + " |")
    if "ranges" in report:
        lines += ["", *identification_section(report, readme="README.md")]
    return "\n".join(lines) + "\n"


def plot_ramps(ramps: Mapping[str, Any], labels: Sequence[str], path: Path) -> Path:
    """Leading-wheelset amplitude and dominating frequency over speed, down ('+', from
    160 km/h) and up ('o', from 50 km/h), one row per point; colour = attractor class."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wagon_env.io import atomic_savefig

    colours = {"none": "0.6", "carbody": "tab:blue", "flange": "tab:red", "other": "tab:olive",
               "failed": "k"}
    fig, axes = plt.subplots(len(labels), 2, figsize=(12, 2.6 * len(labels)), squeeze=False)
    for row, label in zip(axes, labels, strict=True):
        for name, marker in ((f"{label}_empty_down", "+"), (f"{label}_empty_up", "o")):
            r = ramps.get(name)
            if r is None:
                continue
            for cls, col in colours.items():
                sel = r.where(cls)
                if not sel.any():
                    continue
                lab = f"{'down' if marker == '+' else 'up'}: {cls}"
                row[0].plot(r.speed[sel] * KMH_PER_M_S, r.ws_amp[sel] * 1e3, marker, color=col,
                            ms=4, ls="none", mfc="none", label=lab)
                row[1].plot(r.speed[sel] * KMH_PER_M_S, r.freq[sel], marker, color=col, ms=4,
                            ls="none", mfc="none")
        row[0].set_ylabel(f"{label}\nws amplitude [mm]")
        row[1].set_ylabel("dominating frequency [Hz]")
        row[0].legend(fontsize=6, ncol=2, loc="upper left")
        for ax in row:
            ax.grid(alpha=0.3)
            ax.set_xlim(45, 165)
    axes[-1][0].set_xlabel("speed [km/h]")
    axes[-1][1].set_xlabel("speed [km/h]")
    fig.suptitle("empty wagon, thesis protocol: '+' down from 160 km/h, 'o' up from 50 km/h, "
                 "1 km/h steps (Fig. 25: flange-to-flange above 120, carbody hunting down to "
                 "73 km/h)", fontsize=10)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.25 / len(labels)))
    path = atomic_savefig(fig, path, dpi=90)
    plt.close(fig)
    return path
