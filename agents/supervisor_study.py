"""The safety supervisor evaluated as part of the policy: a policy with and without
``agents.supervisor`` against the passive wagon under the robustness conditions.

    python -m agents.supervisor_study --episodes 6 --out docs/results
    python -m agents.supervisor_study --policy reference --conditions nominal latency_20ms \
        --scenarios empty_100_kx3ky3_low --episodes 2 --out /tmp/sup

Per (scenario, condition): ``agents.robustness`` rows of passive, the policy and
``supervised:<policy>`` on the same held-out episodes, and the paired change of the policy
and the supervised policy against passive (``agents.stats.paired_ratio_ci``; "no worse" when
the 95 % interval reaches 0 or below, as ``agents.targets``) of the rms carbody lateral
acceleration (0.4-10 Hz and unfiltered), p99 sum Y and max Y/Q. Writes ``supervisor.csv``,
``supervisor.md`` and ``supervisor.png`` under ``--out``.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents import robustness as rb
from agents.stats import paired_ratio_ci
from agents.supervisor import SUPERVISED_PREFIX, load_envelope
from agents.targets import NO_WORSE
from agents.writers import fmt_value
from wagon_env.cli import run_module
from wagon_env.executor import add_executor_arguments, executor_from_args
from wagon_env.io import atomic_savefig, atomic_write_text

CONDITIONS = ("nominal", "noise_x4", "latency_10ms", "latency_20ms")


def study(policy: str, scenarios: Sequence[str], conditions: Sequence[str], episodes: int,
          env_kwargs: Mapping[str, Any] | None = None, executor: Any = None
          ) -> list[dict[str, Any]]:
    """One row per (scenario, condition, policy of passive / policy / supervised policy),
    with the paired changes against passive."""
    specs = ("passive", policy, SUPERVISED_PREFIX + policy)
    rows = {s: rb.robustness(s, scenarios, conditions, episodes=episodes,
                             env_kwargs=env_kwargs, executor=executor, keep_episodes=True)
            for s in specs}
    out = []
    for k, ref in enumerate(rows["passive"]):
        for s in specs:
            r = rows[s][k]
            row = {"policy": r["policy"], "scenario": r["scenario"],
                   "condition": r["condition"], "episodes": r["episodes"],
                   "exceed": r["safety_exceedances"],
                   "rms_actuator_force": r["rms_actuator_force"]}
            for metric, _ in NO_WORSE:
                x = [e[metric] for e in r["episode_metrics"]]
                y = [e[metric] for e in ref["episode_metrics"]]
                change, low, high = paired_ratio_ci(x, y)
                row.update({metric: r[metric], f"{metric}_change": change,
                            f"{metric}_change_ci_low": low, f"{metric}_change_ci_high": high,
                            f"{metric}_no_worse": bool(low <= 0.0) if low == low else False})
            out.append(row)
    return out


def _pct(r: Mapping[str, Any], metric: str) -> str:
    c, lo, hi = (r[f"{metric}_change{s}"] for s in ("", "_ci_low", "_ci_high"))
    if c != c:
        return "n/a"
    return f"{c:+.0%} [{lo:+.0%}, {hi:+.0%}]" + ("" if r[f"{metric}_no_worse"] else " **worse**")


def write(rows: Sequence[Mapping[str, Any]], out: str | Path, command: str = "") -> list[Path]:
    """``supervisor.csv`` (every number), ``supervisor.md`` and ``supervisor.png``."""
    out = Path(out)
    cols = list(rows[0])
    csv = "\n".join([",".join(cols)] + [",".join(fmt_value(r[c]) for c in cols) for r in rows])
    paths = [atomic_write_text(out / "supervisor.csv", csv + "\n")]
    env = load_envelope()
    sig = "; ".join(f"`{n}` running rms in {s.band[0]:g}-{s.band[1]:g} Hz above {s.trip:g}"
                    if s.band else f"`{n}` running rms above {s.trip:g}"
                    for n, s in env.signals.items())
    md = ["# Safety supervisor, evaluated as part of the policy (issue 26 item 3)", "",
          "The policy with and without the safety supervisor (`agents/supervisor.py`, "
          "envelope `configs/agents/supervisor.yml`: trip when " + sig + f" (tau {env.tau:g} s)"
          f"; zero action for {env.hold:g} s, x{env.hold_growth:g} per further trip in the "
          f"episode; release below {env.release:g} x the trip level) against the passive wagon "
          "under the robustness conditions (`agents.robustness`), on the same held-out "
          "episodes. Change against passive with its 95 % paired-bootstrap interval; "
          "**worse**: the whole interval above 0 (the test of `agents/targets.py`: an "
          "interval reaching 0 or below counts as no worse).", ""]
    if command:
        md += [f"    {command}", ""]
    md += ["| scenario | condition | policy | " + " | ".join(lab for _, lab in NO_WORSE)
           + " | rms actuator force [kN] | EN 14363 exceedances |",
           "|---|---|---|" + "---|" * (len(NO_WORSE) + 2)]
    for r in rows:
        vals = [f"{r[m]:.3g}" + ("" if r["policy"] == "passive" else f" ({_pct(r, m)})")
                for m, _ in NO_WORSE]
        md.append(f"| {r['scenario']} | {r['condition']} | {r['policy']} | " + " | ".join(vals)
                  + f" | {r['rms_actuator_force'] / 1e3:.2f} | {r['exceed']}/{r['episodes']} |")
    paths.append(plot(rows, out / "supervisor.png"))
    md += ["", "![supervisor](supervisor.png)", ""]
    paths.append(atomic_write_text(out / "supervisor.md", "\n".join(md)))
    return paths


def plot(rows: Sequence[Mapping[str, Any]], png: Path) -> Path:
    """Change of every ``NO_WORSE`` quantity against passive per (scenario, condition),
    policy and supervised policy, with 95 % CIs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metrics = NO_WORSE
    active = [r for r in rows if r["policy"] != "passive"]
    groups = list(dict.fromkeys((r["scenario"], r["condition"]) for r in active))
    policies = list(dict.fromkeys(r["policy"] for r in active))
    fig, axes = plt.subplots(1, len(metrics), figsize=(12.8, 0.5 * len(groups) + 1.8),
                             sharey=True)
    y = np.arange(len(groups))
    for ax, (metric, label) in zip(axes, metrics):
        for k, pol in enumerate(policies):
            by = {(r["scenario"], r["condition"]): r for r in active if r["policy"] == pol}
            c = np.array([by[g][f"{metric}_change"] for g in groups]) * 100
            lo = np.array([by[g][f"{metric}_change_ci_low"] for g in groups]) * 100
            hi = np.array([by[g][f"{metric}_change_ci_high"] for g in groups]) * 100
            ax.errorbar(c, y + (k - 0.5) * 0.3, xerr=[c - lo, hi - c], fmt="o", ms=4,
                        capsize=2, color=f"C{k}", label=pol)
        ax.axvline(0.0, color="k", lw=0.8, ls="--", label="passive")
        ax.set_xlabel(f"{label}:\nchange vs passive [%]", fontsize=8)
        ax.grid(axis="x", alpha=0.3)
    axes[0].set_yticks(y, [f"{s}\n{c}" for s, c in groups], fontsize=7)
    axes[0].invert_yaxis()
    fig.suptitle("policy with and without the safety supervisor; bars: 95 % paired-bootstrap "
                 "CI", fontsize=9, x=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="upper right", ncol=3, fontsize=7)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.95))
    out = atomic_savefig(fig, png, dpi=90)
    plt.close(fig)
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", default="reference")
    parser.add_argument("--scenarios", nargs="+", default=list(rb.DEFAULT_SCENARIOS))
    parser.add_argument("--conditions", nargs="+", default=list(CONDITIONS),
                        choices=list(rb.conditions()))
    parser.add_argument("--episodes", type=int, default=6)
    parser.add_argument("--duration", type=float, default=None, help="episode length [s]")
    parser.add_argument("--out", default="docs/results")
    add_executor_arguments(parser)


def run(args: argparse.Namespace) -> int:
    import shlex
    import sys

    if args.episodes < 1:
        raise ValueError(f"--episodes = {args.episodes}: must be >= 1")
    kw = {} if args.duration is None else {"episode": {"duration": args.duration}}
    with executor_from_args(args) as executor:
        rows = study(args.policy, args.scenarios, args.conditions, args.episodes, kw, executor)
    cmd = "python -m agents.supervisor_study " + shlex.join(sys.argv[1:])
    for p in write(rows, args.out, cmd):
        print(f"wrote {p}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.supervisor_study", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
