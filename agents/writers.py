"""Writers of the evaluation: CSV and Markdown tables, bar charts, ramp data and plots.

All files are written atomically (``wagon_env.io``); matplotlib loads only when writing.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.episodes import SURVIVAL_AMPLITUDE
from agents.metrics import METRICS
from wagon_env.io import atomic_savefig, atomic_write_text

#: columns of ``evaluation.csv``, one row per (policy, scenario)
COLUMNS = ("policy", "scenario", *(m for m, _ in METRICS))


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def write_results(rows: Sequence[Mapping[str, Any]], out: str | Path) -> list[Path]:
    """``evaluation.csv``, ``evaluation.md`` and one PNG per metric under ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    csv = "\n".join([",".join(COLUMNS)] + [",".join(_fmt(r[c]) for c in COLUMNS)
                                           for r in rows]) + "\n"
    paths = [atomic_write_text(out / "evaluation.csv", csv)]
    head = [f"{m} [{u}]" for m, u in METRICS]
    md = ["# Evaluation", "",
          "Pooled over fixed-seed episodes per scenario on held-out irregularity seeds "
          "(`agents/evaluate.py`). critical_speed: lowest speed of the down-ramp with the "
          "controller in the loop at which an oscillation survives (NaN: none survives, or "
          "no ramp run).", "",
          "| policy | scenario | " + " | ".join(head) + " | return | end |",
          "|" + "---|" * (len(COLUMNS) + 2)]
    for r in rows:
        md.append("| " + " | ".join(_fmt(r[c]) for c in COLUMNS) + f" | "
                  f"{_fmt(r.get('mean_return', float('nan')))} | {r.get('terminations', '')} |")
    paths.append(atomic_write_text(out / "evaluation.md", "\n".join(md) + "\n"))
    ramp_lines = ["policy,scenario,speed,amplitude,stopped"]
    for r in rows:
        res = r.get("ramp")
        if res is None:
            continue
        for v, a, stop in zip(res["speed"], res["amplitude"], res["stopped"]):
            ramp_lines.append(f"{r['policy']},{r['scenario']},{v:.6g},{a:.6g},{stop or '-'}")
    if len(ramp_lines) > 1:
        paths.append(atomic_write_text(out / "ramps.csv", "\n".join(ramp_lines) + "\n"))
    scenarios = list(dict.fromkeys(r["scenario"] for r in rows))
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    width = 0.8 / max(len(policies), 1)
    for metric, unit in METRICS:
        fig, ax = plt.subplots(figsize=(max(6.4, 1.1 * len(scenarios) + 1.5), 4.2))
        for k, pol in enumerate(policies):
            vals = [next((r[metric] for r in rows if r["policy"] == pol
                          and r["scenario"] == s), np.nan) for s in scenarios]
            ax.bar(np.arange(len(scenarios)) + k * width, vals, width, label=pol)
        ax.set_xticks(np.arange(len(scenarios)) + 0.4 - width / 2, scenarios, fontsize=7,
                      rotation=25, ha="right")
        ax.set_ylabel(f"{metric} [{unit}]")
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        paths.append(atomic_savefig(fig, out / f"evaluation_{metric}.png", dpi=80))
        plt.close(fig)
    for scenario in scenarios:
        ramps = [r for r in rows if r["scenario"] == scenario and "ramp" in r]
        if not ramps:
            continue
        fig, ax = plt.subplots(figsize=(6.4, 3.6))
        for r in ramps:
            res = r["ramp"]
            amp = np.where(np.isfinite(res["amplitude"]), res["amplitude"], np.nan)
            ax.plot(res["speed"] * 3.6, amp * 1e3, "o-", ms=3, label=r["policy"])
            bad = ~np.isfinite(res["amplitude"])
            if bad.any():
                ax.plot(res["speed"][bad] * 3.6, np.full(bad.sum(), 8.0), "x", color="k")
        ax.axhline(SURVIVAL_AMPLITUDE * 1e3, color="0.6", lw=0.8, ls="--")
        ax.set_xlabel("speed [km/h] (down-ramp, each speed from the last state)")
        ax.set_ylabel("leading wheelset lat. amplitude [mm]")
        ax.set_title(f"{scenario}: speed ramp, passive vs active (x: derailment stop)",
                     fontsize=9)
        ax.legend(fontsize=7)
        fig.tight_layout()
        paths.append(atomic_savefig(fig, out / f"bifurcation_{scenario}.png", dpi=80))
        plt.close(fig)
    return paths
