"""Writers of the evaluation: CSV and Markdown tables, bar charts, ramp data and plots.

The CSV keeps the units of ``agents.metrics.METRICS`` (SI, critical speed in km/h) with the
95 % confidence interval of every episode metric (``<metric>_ci_low``, ``<metric>_ci_high``);
the Markdown table and the charts show them in engineering units (``DISPLAY``: mm, kN, km/h),
with error bars, target lines where EN 14363 sets a limit and a marker for "no oscillation
survives up to the ramp top". All files are written atomically (``wagon_env.io``);
matplotlib loads only when writing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.metrics import EPISODE_METRICS, METRICS
from agents.scenarios import COMFORT_METRIC, LADEN_CHANGE, LADEN_TARGET
from wagon_env.analysis.controlled_ramp import SURVIVAL_AMPLITUDE
from wagon_env.io import atomic_savefig, atomic_write_text
from wagon_env.units import KMH_PER_M_S

#: metric -> (axis label, display unit, factor from the CSV unit, target line or None)
DISPLAY: dict[str, tuple[str, str, float, float | None]] = {
    "rms_carbody_lat_acc": ("rms carbody lateral acceleration", "m/s²", 1.0, None),
    "rms_carbody_lat_acc_filtered": ("rms carbody lat. acc., 0.4-10 Hz (EN 14363)", "m/s²",
                                     1.0, None),
    "max_carbody_lat_acc": ("max carbody lateral acceleration", "m/s²", 1.0, None),
    "max_wheelset_lat_amp": ("max wheelset lateral displacement", "mm", 1e3, None),
    "rms_wheelset_lat_amp": ("rms wheelset lateral displacement", "mm", 1e3, None),
    "max_wheelset_lat_amp_settled": ("max wheelset lat. displacement after the kick", "mm",
                                     1e3, None),
    "rms_wheelset_lat_amp_settled": ("rms wheelset lat. displacement after the kick", "mm",
                                     1e3, None),
    "p99_Y": ("99th percentile wheel lateral force Y", "kN", 1e-3, None),
    "p99_sumY": ("99th percentile track shift force ΣY", "kN", 1e-3, None),
    "p99_sumY_over_limit": ("p99 ΣY / Prud'homme limit", "-", 1.0, 1.0),
    "max_Y_over_Q": ("max derailment quotient Y/Q", "-", 1.0, 0.8),
    "min_wheel_load_ratio": ("min wheel load Q/Q0 (0: wheel lift)", "-", 1.0, 0.1),
    "rms_actuator_force": ("rms actuator force", "kN", 1e-3, None),
    "mean_actuator_power": ("mean actuator power", "kW", 1e-3, None),
    "critical_speed": ("critical speed with the controller", "km/h", 1.0, None),
}
assert set(DISPLAY) == {m for m, _ in METRICS}
#: columns of ``evaluation.csv``, one row per (policy, scenario)
COLUMNS = ("policy", "scenario",
           *(c for m in EPISODE_METRICS for c in (m, f"{m}_ci_low", f"{m}_ci_high")),
           "critical_speed", "stable_to_top", "terminations")


def series_colours(n: int) -> list[Any]:
    """``n`` distinct colours: matplotlib's default cycle up to 10, tab20 up to 20, then
    evenly spaced on the turbo map (no two series share a colour)."""
    import matplotlib

    if n <= 10:
        return [f"C{k}" for k in range(n)]
    cmap = matplotlib.colormaps["tab20" if n <= 20 else "turbo"]
    return [cmap(k if n <= 20 else k / (n - 1)) for k in range(n)]


def fmt_value(v: Any) -> str:
    """One CSV cell: bools lower case, floats to 6 significant digits, text quoted as RFC 4180
    (and Python's ``csv`` module) reads it back when it holds a comma, quote or line break."""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    text = str(v)
    if any(ch in text for ch in ',"\n\r'):
        return '"' + text.replace('"', '""') + '"'
    return text


def _cell(r: Mapping[str, Any], m: str) -> str:
    """Markdown cell: the mean and its 95 % CI in display units."""
    _, _, f, _ = DISPLAY[m]
    if m == "critical_speed":
        return ("stable to top" if r.get("stable_to_top")
                else fmt_value(float(r[m]) * f) if math.isfinite(r[m]) else "-")
    lo, hi = r.get(f"{m}_ci_low", math.nan), r.get(f"{m}_ci_high", math.nan)
    return f"{r[m] * f:.3g} [{lo * f:.3g}, {hi * f:.3g}]"


def write_table(rows: Sequence[Mapping[str, Any]], out: Path, stem: str, title: str,
                note: str, keys: Sequence[str] = ("policy", "scenario"),
                metrics: Sequence[str] | None = None) -> list[Path]:
    """``<stem>.csv`` (every column of the rows' ``COLUMNS``-like keys) and ``<stem>.md``
    (means with CIs in display units) under ``out``."""
    metrics = list(metrics or DISPLAY)
    cols = [*keys, *(c for m in metrics for c in ((m, f"{m}_ci_low", f"{m}_ci_high")
                                                   if m != "critical_speed" else (m,))),
            *(c for c in ("stable_to_top", "terminations") if c in rows[0])]
    csv = "\n".join([",".join(cols)] + [",".join(fmt_value(r.get(c, "")) for c in cols)
                                        for r in rows]) + "\n"
    paths = [atomic_write_text(out / f"{stem}.csv", csv)]
    head = [f"{DISPLAY[m][0]} [{DISPLAY[m][1]}]" for m in metrics]
    md = [f"# {title}", "", note, "", "| " + " | ".join([*keys, *head]) + " | end |",
          "|" + "---|" * (len(keys) + len(head) + 1)]
    for r in rows:
        md.append("| " + " | ".join([*(str(r[k]) for k in keys),
                                     *(_cell(r, m) for m in metrics)])
                  + f" | {r.get('terminations', '')} |")
    paths.append(atomic_write_text(out / f"{stem}.md", "\n".join(md) + "\n"))
    return paths


def bar_chart(rows: Sequence[Mapping[str, Any]], metric: str, path: Path,
              group: str = "scenario", series: str = "policy", ramp_top_kmh: float = 220.0,
              group_targets: Mapping[str, tuple[float, str]] | None = None,
              title: str = "", display: tuple[str, str, float, float | None] | None = None
              ) -> Path:
    """Grouped bars of ``metric`` (display units) with 95 % CI error bars, its EN 14363
    target line if any and per-group targets (``group_targets``: group -> (value in CSV
    units, label), a dashed segment over that group); critical speeds of a controller stable
    to the ramp top drawn as a hatched bar to the top with a marker."""
    import matplotlib.pyplot as plt

    label, unit, f, target = display or DISPLAY[metric]
    groups = list(dict.fromkeys(r[group] for r in rows))
    names = list(dict.fromkeys(r[series] for r in rows))
    width = 0.8 / max(len(names), 1)
    many = len(groups) > 10  # e.g. the robustness conditions: narrower groups, slanted names
    fig, ax = plt.subplots(figsize=(max(6.4, (0.55 if many else 1.2) * len(groups) + 2.0),
                                    5.2 if many else 4.4))
    stable_drawn = False
    colours = series_colours(len(names))
    for k, name in enumerate(names):
        sel = [next((r for r in rows if r[series] == name and r[group] == g), None)
               for g in groups]
        x = np.arange(len(groups)) + k * width
        val = np.array([np.nan if r is None else float(r[metric]) * f for r in sel])
        lo = np.array([np.nan if r is None else float(r.get(f"{metric}_ci_low", np.nan)) * f
                       for r in sel])
        hi = np.array([np.nan if r is None else float(r.get(f"{metric}_ci_high", np.nan)) * f
                       for r in sel])
        err = np.vstack([val - lo, hi - val])
        err = np.where(np.isfinite(err), err, 0.0)
        bars = ax.bar(x, val, width, yerr=err, capsize=2, label=name,
                      color=colours[k],
                      error_kw={"lw": 0.8})
        if metric == "critical_speed":
            top = np.array([r is not None and bool(r.get("stable_to_top")) for r in sel])
            if top.any():
                ax.bar(x[top], ramp_top_kmh, width, color=bars.patches[0].get_facecolor(),
                       alpha=0.35, hatch="//", edgecolor="k", lw=0.5)
                ax.plot(x[top], np.full(top.sum(), ramp_top_kmh), "^", color="k", ms=6,
                        label=None if stable_drawn else
                        f"no oscillation survives up to {ramp_top_kmh:g} km/h")
                stable_drawn = True
    if target is not None:
        ax.axhline(target, color="r", lw=1.0, ls="--",
                   label=(f"wheel-lift criterion {target:g}" if metric == "min_wheel_load_ratio"
                          else f"EN 14363 limit {target:g}"))
    for g, (value, text) in (group_targets or {}).items():
        if g in groups and math.isfinite(value):
            k = groups.index(g)
            ax.plot([k - width / 2, k + 0.8 - width / 2], [value * f] * 2, color="r", lw=1.4,
                    ls="--", label=text)
    if metric == "critical_speed":
        ax.axhline(ramp_top_kmh, color="0.5", lw=0.8, ls=":")
    ax.set_xticks(np.arange(len(groups)) + 0.4 - width / 2,
                  [str(g).replace("_kx", "\nkx") for g in groups], fontsize=8,
                  rotation=40 if many else 0, ha="right" if many else "center")
    ax.set_ylabel(f"{label} [{unit}]", fontsize=9)
    ax.set_title(f"{label}: mean and 95 % CI over episodes"
                 + (f" ({title})" if title else "") if metric != "critical_speed"
                 else f"{label} (down-ramps from {ramp_top_kmh:g} and 140 km/h; a group "
                      "without bars: no ramp run)", fontsize=9)
    ax.grid(axis="y", lw=0.3, alpha=0.6)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.005, 1.0), borderaxespad=0.0)
    fig.tight_layout()
    out = atomic_savefig(fig, path, dpi=90)
    plt.close(fig)
    return out


#: the metrics of the seed table (``seeds.md``)
SEED_METRICS = ("rms_carbody_lat_acc", "max_wheelset_lat_amp_settled", "p99_sumY",
                "max_Y_over_Q", "min_wheel_load_ratio")


def write_episodes(rows: Sequence[Mapping[str, Any]], out: Path) -> Path:
    """``evaluation_episodes.csv``: every metric of every episode (SI units of
    ``METRICS``), per (policy, member policy, scenario, episode index)."""
    cols = ["policy", "member", "scenario", "episode", *EPISODE_METRICS, "return", "steps",
            "termination_reason"]
    lines = [",".join(cols)]
    for r in rows:
        for e in r.get("episodes", ()):
            vals = {**e, "policy": r["policy"], "scenario": r["scenario"],
                    "member": policy_label(e["member"]),
                    "termination_reason": e["termination_reason"] or "-"}
            lines.append(",".join(fmt_value(vals.get(c, "")) for c in cols))
    return atomic_write_text(out / "evaluation_episodes.csv", "\n".join(lines) + "\n")


def policy_label(spec: str) -> str:
    """A member policy's label (``agents.policy_specs.policy_name``)."""
    from agents.policy_specs import policy_name

    return policy_name(spec)


def write_seeds(rows: Sequence[Mapping[str, Any]], out: Path) -> list[Path]:
    """``seeds.csv`` / ``seeds.md``: for every seed group (rows with several member
    policies), each seed's mean and 95 % CI over its episodes, its critical speed, and the
    group's spread (lowest and highest seed mean) beside the pooled mean over seeds x
    episodes; nothing without a group."""
    groups = [r for r in rows if len(r.get("members", ())) > 1]
    if not groups:
        return []
    cols = ["policy", "seed_policy", "scenario", "episodes",
            *(c for m in SEED_METRICS for c in (m, f"{m}_ci_low", f"{m}_ci_high")),
            "critical_speed", "stable_to_top"]
    lines = [",".join(cols)]
    md = ["# Seed spread", "",
          "Per seed group and scenario: each training seed's mean over its held-out episodes "
          "with the 95 % bootstrap CI, its critical speed (ramps from 220 and 140 km/h), "
          "then the spread of the seed means (lowest - highest) and the pooled mean over "
          "seeds x episodes with its CI (the group's row in `evaluation.md`).", "",
          "| policy | seed | scenario | "
          + " | ".join(f"{DISPLAY[m][0]} [{DISPLAY[m][1]}]" for m in SEED_METRICS)
          + " | critical speed [km/h] |", "|" + "---|" * (len(SEED_METRICS) + 4)]
    for r in groups:
        for mem in r["members"]:
            s = mem["summary"]
            n = sum(1 for e in r["episodes"] if e["member"] == mem["spec"])
            vals = {**s, "policy": r["policy"], "seed_policy": policy_label(mem["spec"]),
                    "scenario": r["scenario"], "episodes": n,
                    "critical_speed": mem["critical_speed"],
                    "stable_to_top": mem["stable_to_top"]}
            lines.append(",".join(fmt_value(vals[c]) for c in cols))
            md.append(f"| {r['policy']} | {vals['seed_policy']} | {r['scenario']} | "
                      + " | ".join(_cell(s, m) for m in SEED_METRICS)
                      + f" | {_cell(vals, 'critical_speed')} |")
        spread = []
        for m in SEED_METRICS:
            _, _, f, _ = DISPLAY[m]
            means = [mem["summary"][m] * f for mem in r["members"]]
            spread.append(f"{min(means):.3g} - {max(means):.3g}; pooled {_cell(r, m)}")
        crit = [mem["critical_speed"] for mem in r["members"]]
        crit_txt = ", ".join("top" if mem["stable_to_top"] else fmt_value(c)
                             for mem, c in zip(r["members"], crit))
        md.append(f"| {r['policy']} | **spread** | {r['scenario']} | " + " | ".join(spread)
                  + f" | {crit_txt} |")
    return [atomic_write_text(out / "seeds.csv", "\n".join(lines) + "\n"),
            atomic_write_text(out / "seeds.md", "\n".join(md) + "\n")]


def write_results(rows: Sequence[Mapping[str, Any]], out: str | Path) -> list[Path]:
    """``evaluation.csv``, ``evaluation.md`` and one PNG per metric under ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    n_eps = sorted({len(r.get("episodes", ())) for r in rows})
    note = ("Per (policy, scenario): mean over fixed-seed episodes on held-out irregularity "
            f"seeds ({'/'.join(map(str, n_eps))} per row; a seed group pools seeds x "
            "episodes, `seeds.md`) and, in brackets, its 95 % bootstrap confidence interval "
            "(each metric pooled within one episode; `agents/evaluate.py`, `agents/stats.py`;"
            " every episode in `evaluation_episodes.csv`). "
            "'after the kick': samples from 5 s after the episode start on. Critical speed: "
            "lowest speed of the down-ramps from 220 and 140 km/h with the controller in the "
            "loop at which an oscillation survives; 'stable to top': none survives up to "
            "220 km/h; '-': no ramp run.")
    paths = write_table(rows, out, "evaluation", "Evaluation", note)
    paths.append(write_episodes(rows, out))
    paths += write_seeds(rows, out)
    ramp_lines = ["policy,scenario,ramp_start_kmh,speed_kmh,amplitude_m,stopped"]
    for r in rows:
        res = r.get("ramp")
        if res is None:
            continue
        for part in (res, res.get("twin")):
            if part is None:
                continue
            v0 = part["speed"][0] * KMH_PER_M_S
            for v, a, stop in zip(part["speed"], part["amplitude"], part["stopped"]):
                ramp_lines.append(f"{r['policy']},{r['scenario']},{v0:.6g},{v * KMH_PER_M_S:.6g},"
                                  f"{a:.6g},{stop or '-'}")
    if len(ramp_lines) > 1:
        paths.append(atomic_write_text(out / "ramps.csv", "\n".join(ramp_lines) + "\n"))
    passive = {r["scenario"]: r for r in rows if r["policy"] == "passive"}
    acc_target = ({LADEN_TARGET: (passive[LADEN_TARGET][COMFORT_METRIC]
                                  * (1.0 + LADEN_CHANGE),
                                  f"target {LADEN_CHANGE:+.0%} of passive")}
                  if LADEN_TARGET in passive else {})
    for metric in DISPLAY:
        paths.append(bar_chart(rows, metric, out / f"evaluation_{metric}.png",
                               group_targets=acc_target if metric == COMFORT_METRIC
                               else None))
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        parts = [{"policy": r["policy"], "start_kmh": part["speed"][0] * KMH_PER_M_S,
                  "speed_kmh": np.asarray(part["speed"]) * KMH_PER_M_S,
                  "amplitude_m": np.asarray(part["amplitude"], dtype=float),
                  "stopped": list(part["stopped"])}
                 for r in rows if r["scenario"] == scenario and "ramp" in r
                 for part in (r["ramp"], r["ramp"].get("twin")) if part is not None]
        if parts:
            paths.append(ramp_figure(scenario, parts, out / f"bifurcation_{scenario}.png"))
    return paths


def ramp_parts_from_csv(path: str | Path) -> dict[str, list[dict[str, Any]]]:
    """The ramps of a ``ramps.csv`` (:func:`write_results`) per scenario, as the parts
    :func:`ramp_figure` draws (to redraw the figures without running the ramps)."""
    import csv

    out: dict[str, dict[tuple[str, float], dict[str, Any]]] = {}
    with open(path, encoding="utf-8", newline="") as f:
        for row in csv.DictReader(f):
            key = (row["policy"], float(row["ramp_start_kmh"]))
            part = out.setdefault(row["scenario"], {}).setdefault(key, {
                "policy": row["policy"], "start_kmh": key[1], "speed_kmh": [],
                "amplitude_m": [], "stopped": []})
            part["speed_kmh"].append(float(row["speed_kmh"]))
            part["amplitude_m"].append(float(row["amplitude_m"]))
            part["stopped"].append("" if row["stopped"] == "-" else row["stopped"])
    return {sc: [{**p, "speed_kmh": np.array(p["speed_kmh"]),
                  "amplitude_m": np.array(p["amplitude_m"])} for p in parts.values()]
            for sc, parts in out.items()}


def ramp_figure(scenario: str, parts: Sequence[Mapping[str, Any]], png: str | Path) -> Path:
    """Ramp amplitudes of one scenario: per policy (one colour) the down-ramp from the top
    (solid) and its twin (dotted, a lower start); a derailment stop as a cross in the
    policy's colour on its own row of the strip above the curves; the legend beside the
    axes so that it hides no curve."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    policies = list(dict.fromkeys(p["policy"] for p in parts))
    colour = dict(zip(policies, series_colours(len(policies)), strict=True))
    top = max(p["start_kmh"] for p in parts)
    finite = np.concatenate([p["amplitude_m"][np.isfinite(p["amplitude_m"])] for p in parts])
    a_max = max(float(finite.max()) * 1e3 if finite.size else 1.0, 1.0)
    stoppers = [n for n in policies
                if any((~np.isfinite(p["amplitude_m"])).any() for p in parts if p["policy"] == n)]
    row_y = {n: a_max * (1.10 + 0.07 * j) for j, n in enumerate(stoppers)}
    fig, ax = plt.subplots(figsize=(8.4, 4.0))
    for name in policies:
        labelled = False
        for p in (q for q in parts if q["policy"] == name):
            main = p["start_kmh"] == top
            amp = np.where(np.isfinite(p["amplitude_m"]), p["amplitude_m"], np.nan) * 1e3
            ax.plot(p["speed_kmh"], amp, "o", ls="-" if main else ":", ms=3,
                    color=colour[name], label=None if labelled else name)
            labelled = True
            bad = ~np.isfinite(p["amplitude_m"])
            if bad.any():
                ax.plot(p["speed_kmh"][bad], np.full(bad.sum(), row_y[name]), "X", ms=8,
                        mec="k", mew=0.6, color=colour[name], ls="none")
        if name in row_y:  # the row's policy, left of its first stop
            first = min(float(np.min(q["speed_kmh"][~np.isfinite(q["amplitude_m"])]))
                        for q in parts if q["policy"] == name
                        and (~np.isfinite(q["amplitude_m"])).any())
            ax.annotate(f"{name} stopped", (first, row_y[name]), xytext=(-8, 0),
                        textcoords="offset points", ha="right", va="center", fontsize=6,
                        color=colour[name])
    ax.axhline(SURVIVAL_AMPLITUDE * 1e3, color="0.6", lw=0.8, ls="--",
               label=f"survival threshold {SURVIVAL_AMPLITUDE * 1e3:g} mm")
    if stoppers:
        ax.plot([], [], "X", ms=7, mec="k", mew=0.6, color="0.8", ls="none",
                label="derailment stop (policy's colour)")
        ax.axhspan(a_max * 1.04, a_max * (1.10 + 0.07 * len(stoppers)), color="0.95", lw=0)
    ax.plot([], [], ":", color="0.4", label="twin ramp from a lower start")
    ax.set_ylim(-0.03 * a_max, a_max * (1.16 + 0.07 * len(stoppers)))
    ax.set_xlabel(f"speed [km/h] (down-ramps from {top:g} km/h)")
    ax.set_ylabel("leading wheelset lat. amplitude [mm]")
    ax.set_title(f"{scenario}: speed ramps with the controller in the loop", fontsize=9)
    ax.grid(lw=0.3, alpha=0.6)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    path = atomic_savefig(fig, Path(png), dpi=90)
    plt.close(fig)
    return path
