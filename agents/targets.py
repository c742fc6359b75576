"""The generalist policy's targets (issue 17 item 2) against the passive wagon, per scenario.

Per (policy, scenario) and quantity, the relative change of the policy's mean against the
passive wagon's on the same held-out episodes (same irregularity seed and kick, pair k;
a seed group pairs each seed's episode i with the passive episode i) with its 95 %
bootstrap interval over the pairs (``agents.stats.paired_ratio_ci``):

* rms carbody lateral acceleration, p99 sum Y, max Y/Q: "no worse than passive within the
  95 % CI or better": met when the interval of the change reaches down to 0 or below
  (``ci_low <= 0``);
* terminations (derailment-criterion stops): not more stopped episodes than passive (a
  safety count: no interval slack);
* laden 120 km/h (``LADEN_TARGET``, issue 26 item 2): the rms carbody lateral
  acceleration band-limited as EN 14363 evaluates it (0.4-10 Hz, ``agents.comfort``;
  ``COMFORT_METRIC``) changes by ``LADEN_CHANGE`` = -60 % or better (the mean change) with
  its 95 % interval wholly below ``LADEN_CI_BOUND`` = -55 %; the unfiltered control-period
  figure is reported beside it, not judged;
* empty scenarios: better than passive, i.e. the whole interval of the band-limited rms
  carbody lateral acceleration change below 0 (and the conditions above).

Rows without the band-limited metric (episodes of an env that did not record its 200 Hz
outputs: NaN) do not meet a target judged on it.

Writes ``targets.csv`` and ``targets.md`` (atomically).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from agents.scenarios import COMFORT_METRIC, LADEN_CHANGE, LADEN_CI_BOUND, LADEN_TARGET
from agents.stats import paired_ratio_ci
from agents.writers import fmt_value
from wagon_env.io import atomic_write_text

#: (metric, label) of the "no worse than passive" checks
NO_WORSE = (("rms_carbody_lat_acc_filtered", "rms carbody lat. acc., 0.4-10 Hz"),
            ("rms_carbody_lat_acc", "rms carbody lat. acc., unfiltered"),
            ("p99_sumY", "p99 ΣY"), ("max_Y_over_Q", "max Y/Q"))
#: the unfiltered control-period comfort quantity, shown beside ``COMFORT_METRIC``
UNFILTERED = "rms_carbody_lat_acc"
REFERENCE = "passive"


def _pairs(row: Mapping[str, Any], ref: Mapping[str, Any], metric: str
           ) -> tuple[list[float], list[float]]:
    """(policy values, passive values) paired by episode index."""
    base = {e["episode"]: e[metric] for e in ref["episodes"]}
    x, y = [], []
    for e in row["episodes"]:
        if e["episode"] in base:
            x.append(e[metric])
            y.append(base[e["episode"]])
    return x, y


def stopped(row: Mapping[str, Any]) -> int:
    """Episodes of a row ended by a derailment criterion."""
    return sum(1 for e in row["episodes"] if e["termination_reason"])


def check(row: Mapping[str, Any], ref: Mapping[str, Any]) -> dict[str, Any]:
    """The target checks of one (policy, scenario) row against the passive row of the same
    scenario (rows of ``agents.evaluate.evaluate``)."""
    out: dict[str, Any] = {"policy": row["policy"], "scenario": row["scenario"],
                           "episodes": len(row["episodes"])}
    met = True
    for metric, _ in NO_WORSE:
        change, low, high = paired_ratio_ci(*_pairs(row, ref, metric))
        ok = bool(low <= 0.0) if low == low else False
        out.update({f"{metric}_change": change, f"{metric}_change_ci_low": low,
                    f"{metric}_change_ci_high": high, f"{metric}_no_worse": ok})
        met &= ok
    n_pol, n_ref = stopped(row), stopped(ref)
    frac_pol = n_pol / max(len(row["episodes"]), 1)
    frac_ref = n_ref / max(len(ref["episodes"]), 1)
    out.update({"stopped": n_pol, "stopped_passive": n_ref,
                "passive_episodes": len(ref["episodes"]),
                "terminations_no_worse": frac_pol <= frac_ref})
    met &= frac_pol <= frac_ref
    special, ok = "", True
    acc, acc_high = out[f"{COMFORT_METRIC}_change"], out[f"{COMFORT_METRIC}_change_ci_high"]
    raw = out[f"{UNFILTERED}_change"]
    if row["scenario"] == LADEN_TARGET:
        ok = bool(acc <= LADEN_CHANGE and acc_high < LADEN_CI_BOUND)
        special = (f"rms acc 0.4-10 Hz {acc:+.0%}, CI high {acc_high:+.0%} (target "
                   f"{LADEN_CHANGE:+.0%}, CI below {LADEN_CI_BOUND:+.0%}); unfiltered {raw:+.0%}")
    elif row["scenario"].startswith("empty"):
        ok = bool(acc_high < 0.0)
        special = ("better than passive" if ok
                   else "not better than passive (rms acc 0.4-10 Hz)")
    out.update({"special_target": special, "special_met": ok, "all_met": bool(met and ok)})
    return out


def targets(rows: Sequence[Mapping[str, Any]], policies: Sequence[str] | None = None
            ) -> list[dict[str, Any]]:
    """:func:`check` of every (policy, scenario) row of ``policies`` (default: every policy
    but passive) that has a passive row in its scenario."""
    ref = {r["scenario"]: r for r in rows if r["policy"] == REFERENCE}
    names = policies or [p for p in dict.fromkeys(r["policy"] for r in rows)
                         if p != REFERENCE]
    return [check(r, ref[r["scenario"]]) for p in names for r in rows
            if r["policy"] == p and r["scenario"] in ref]


def _pct(r: Mapping[str, Any], metric: str) -> str:
    c, lo, hi = (r[f"{metric}_change{s}"] for s in ("", "_ci_low", "_ci_high"))
    if c != c:
        return "n/a (not recorded)"
    mark = "yes" if r[f"{metric}_no_worse"] else "**no**"
    return f"{c:+.0%} [{lo:+.0%}, {hi:+.0%}] {mark}"


def write(checks: Sequence[Mapping[str, Any]], out: str | Path) -> list[Path]:
    """``targets.csv`` (every number) and ``targets.md`` under ``out``."""
    out = Path(out)
    if not checks:
        return []
    cols = list(checks[0])
    csv = "\n".join([",".join(cols)] + [",".join(fmt_value(r[c]) for c in cols)
                                        for r in checks])
    paths = [atomic_write_text(out / "targets.csv", csv + "\n")]
    md = ["# Targets of the generalist policy (issues 17 and 26)", "",
          "Per scenario: the change of the policy's mean against the passive wagon on the "
          "same held-out episodes, with the 95 % paired-bootstrap interval, and whether the "
          "target is met (`agents/targets.py`). No worse than passive: the interval reaches "
          "0 or below. Stops: episodes ended by a derailment criterion, policy vs passive "
          "(met when not more often). Laden 120 km/h: rms carbody lateral acceleration "
          "band-limited 0.4-10 Hz as EN 14363 evaluates it (4th-order Butterworth per edge, "
          f"200 Hz outputs; `agents/comfort.py`) {LADEN_CHANGE:+.0%} or better with the "
          f"interval wholly below {LADEN_CI_BOUND:+.0%}; the unfiltered figure (sampled at "
          "the control period) is shown beside it. Empty scenarios: the whole interval of "
          "the band-limited change below 0. n/a: the episodes did not record the 200 Hz "
          "outputs (the target is then not met).", "",
          "| policy | scenario | " + " | ".join(label for _, label in NO_WORSE)
          + " | stops (policy / passive) | scenario target | all met |",
          "|---|---|" + "---|" * (len(NO_WORSE) + 3)]
    for r in checks:
        stops = (f"{r['stopped']}/{r['episodes']} / {r['stopped_passive']}/"
                 f"{r['passive_episodes']}" + ("" if r["terminations_no_worse"] else " **no**"))
        special = (r["special_target"] + ("" if r["special_met"] else " **no**")
                   if r["special_target"] else "-")
        md.append(f"| {r['policy']} | {r['scenario']} | "
                  + " | ".join(_pct(r, m) for m, _ in NO_WORSE)
                  + f" | {stops} | {special} | {'yes' if r['all_met'] else '**no**'} |")
    by_policy: dict[str, list[bool]] = {}
    for r in checks:
        by_policy.setdefault(r["policy"], []).append(r["all_met"])
    md += ["", "Scenarios with every target met: " + ", ".join(
        f"{p} {sum(v)}/{len(v)}" for p, v in by_policy.items()) + "."]
    paths.append(atomic_write_text(out / "targets.md", "\n".join(md) + "\n"))
    return paths
