"""Robustness and safety table: a policy under the sim-to-real conditions of the env.

    wagon-env robustness                       # docs/results/robustness.csv / .md
    python -m agents.robustness --policy reference --episodes 10 --versus-passive --out /tmp/r
    python -m agents.robustness --conditions nominal noise_x4 --episodes 2 --duration 5

Each row runs the policy on one target scenario (``--scenarios``, default the laden 120 km/h
and the empty 100 km/h targets) under one condition of ``conditions()``: ``nominal``, sensor
noise and bias x1 / x2 / x4 of the defaults (``wagon_env.envs.realism.NOISE_STD``,
``BIAS_STD``), measurement latency 10 / 20 ms, and each single actuator failed in each mode
(``zero``, ``stuck``, ``passive``) ``FAULT_TIME`` s into the episode. Episodes and seeds as
``agents.evaluate`` (held-out irregularity seeds, the mean and 95 % bootstrap CI of every
metric over episodes). The EN 14363 safety quantities: max Y/Q against 0.8, p99 sum Y against
the Prud'homme limit (ratio against 1) and wheel lift (Q below 10 % of Q0, the env's
criterion); ``safety_exceedances`` counts the episodes that exceed any of them (target 0).

``--versus-passive`` (the committed table) also runs the passive wagon (zero action, no
realism layer: nothing of it is sensed or actuated) on the same scenarios and episode seeds
and marks each row's quantities of ``NO_WORSE`` that are worse than passive: the row's 95 %
CI wholly above passive's (overlapping intervals count as not worse), column ``worse``.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from agents.metrics import summarise_metrics
from agents.policies import GENERALIST
from agents.scenarios import parse_scenario
from agents.tasks import run_tasks
from wagon_env.cli import run_module
from wagon_env.config import deep_merge
from wagon_env.envs.layouts import ACTIONS
from wagon_env.envs.realism import FAULT_MODES
from wagon_env.executor import add_executor_arguments, executor_from_args

#: the laden and empty target scenarios of the evaluation
DEFAULT_SCENARIOS = ("laden_120_kx3ky3_low", "empty_100_kx3ky3_low")
#: time of the single-actuator faults after the episode start [s]: after the kick transient
FAULT_TIME = 2.0
#: EN 14363 limits of the table
YQ_LIMIT = 0.8
SUMY_RATIO_LIMIT = 1.0
LIFT_RATIO = 0.1  # Q / Q0 below this: wheel lift (the env's termination criterion)
#: the metrics of the table (``agents.writers.DISPLAY`` names)
TABLE_METRICS = ("rms_carbody_lat_acc", "max_wheelset_lat_amp_settled", "p99_sumY",
                 "p99_sumY_over_limit", "max_Y_over_Q", "min_wheel_load_ratio",
                 "rms_actuator_force")
#: the quantities a row must be no worse than passive on (issue 26 item 3)
NO_WORSE = ("rms_carbody_lat_acc", "p99_sumY", "max_Y_over_Q")
#: the baseline policy of ``--versus-passive``
PASSIVE = "passive"
#: the condition label of the passive rows (no realism layer; the group of the charts that
#: shows the baseline)
PASSIVE_CONDITION = "passive_wagon"
#: the ``worse`` entry of a row no worse than passive in every ``NO_WORSE`` quantity
NOT_WORSE = "-"
#: the charts ``robustness_<metric>.png``: the EN 14363 safety quantities (limit lines) and
#: the comfort figure
CHART_METRICS = ("max_Y_over_Q", "p99_sumY_over_limit", "min_wheel_load_ratio",
                 "rms_carbody_lat_acc")


def conditions() -> dict[str, dict[str, Any]]:
    """Condition name -> the env's ``realism`` block."""
    out: dict[str, dict[str, Any]] = {"nominal": {}}
    for k in (1, 2, 4):
        out[f"noise_x{k}"] = {"sensor_noise": float(k), "sensor_bias": float(k)}
    for ms in (10, 20):
        out[f"latency_{ms}ms"] = {"latency": ms / 1000.0}
    for j, name in enumerate(ACTIONS.names):
        for mode in FAULT_MODES:
            out[f"fault_{name}_{mode}"] = {"fault": {"probability": 1.0, "count": 1,
                                                     "actuators": [j], "modes": [mode],
                                                     "time": FAULT_TIME}}
    return out


def exceeds(m: Mapping[str, Any]) -> bool:
    """Whether an episode (its ``agents.metrics.episode_metrics`` and
    ``termination_reason``, an ``agents.tasks.EpisodeTask`` result) exceeds an EN 14363
    limit or ended by a derailment criterion."""
    return bool(m["max_Y_over_Q"] > YQ_LIMIT or m["p99_sumY_over_limit"] > SUMY_RATIO_LIMIT
                or m["min_wheel_load_ratio"] < LIFT_RATIO or m["termination_reason"])


def robustness(policy_spec: str, scenarios: Sequence[str], names: Sequence[str], *,
               episodes: int, seed: int = 0, env_kwargs: Mapping[str, Any] | None = None,
               progress: bool = False, executor: Any = None, store: Any = None,
               log: Any = None, keep_episodes: bool = False,
               versus_passive: bool = False) -> list[dict[str, Any]]:
    """One row per (scenario, condition); the episodes run as ``agents.tasks`` on
    ``executor`` (this process without one). ``keep_episodes``: each row also carries its
    episodes' metrics (``"episode_metrics"``, in seed order: rows of two policies pair).
    ``versus_passive``: first a ``passive`` row per scenario (condition ``PASSIVE_CONDITION``,
    the same episode seeds), then every row with its ``worse`` entry (:func:`compare`)."""
    from agents.evaluate import episode_tasks
    from agents.policy_specs import policy_name

    table = conditions()
    plan, tasks = [], []
    for scenario in scenarios:
        preset, options = parse_scenario(scenario)
        if versus_passive:
            eps = episode_tasks(PASSIVE, preset, options, dict(env_kwargs or {}), episodes,
                                seed)
            plan.append((PASSIVE, scenario, PASSIVE_CONDITION, len(tasks), len(eps)))
            tasks += eps
        for name in names:
            kw = deep_merge(dict(env_kwargs or {}), {"realism": table[name]})
            eps = episode_tasks(policy_spec, preset, options, kw, episodes, seed)
            plan.append((policy_spec, scenario, name, len(tasks), len(eps)))
            tasks += eps
    results = run_tasks(tasks, executor, desc="robustness", progress=progress, store=store,
                        log=log)
    rows = []
    for spec, scenario, name, at, n in plan:
        eps = results[at:at + n]
        rows.append({"policy": policy_name(spec), "scenario": scenario,
                     "condition": name, **summarise_metrics(eps),
                     "safety_exceedances": int(sum(exceeds(e) for e in eps)),
                     "episodes": len(eps),
                     "terminations": ";".join(e["termination_reason"] or "-" for e in eps),
                     **({"episode_metrics": list(eps)} if keep_episodes else {})})
    return compare(rows) if versus_passive else rows


def compare(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """``rows`` with ``worse``: per row of a policy other than passive, the ``NO_WORSE``
    quantities whose 95 % CI lies wholly above the CI of the passive row of its scenario
    (joined by ``;``; ``NOT_WORSE`` when none is), ``NOT_WORSE`` on the passive rows;
    KeyError naming the scenario without a passive row."""
    passive = {r["scenario"]: r for r in rows if r["policy"] == PASSIVE}
    out = []
    for r in rows:
        if r["policy"] == PASSIVE:
            out.append({**r, "worse": NOT_WORSE})
            continue
        if r["scenario"] not in passive:
            raise KeyError(f"robustness: no passive row for scenario {r['scenario']!r}")
        p = passive[r["scenario"]]
        bad = [m for m in NO_WORSE if r[f"{m}_ci_low"] > p[f"{m}_ci_high"]]
        out.append({**r, "worse": ";".join(bad) or NOT_WORSE})
    return out


def policy_rows(rows: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The rows of the evaluated policy, without the passive baseline's."""
    return [r for r in rows if r["policy"] != PASSIVE]


def worse_rows(rows: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The policy rows of :func:`compare` worse than passive in at least one quantity."""
    return [r for r in policy_rows(rows) if r.get("worse", NOT_WORSE) != NOT_WORSE]


def worst_row(rows: Sequence[Mapping[str, Any]]) -> Mapping[str, Any]:
    """The policy row (not the passive baseline) with the most safety exceedances, then the
    highest max Y/Q."""
    rows = policy_rows(rows) or list(rows)
    return max(rows, key=lambda r: (r["safety_exceedances"],
                                    np.nan_to_num(r["max_Y_over_Q"], nan=np.inf)))


def write(rows: Sequence[Mapping[str, Any]], out: str | Path) -> list[Path]:
    """``robustness.csv`` / ``.md`` under ``out``."""
    from agents.writers import bar_chart, write_table

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = [{**r, "exceed": f"{r['safety_exceedances']}/{r['episodes']}"} for r in rows]
    policy = (policy_rows(rows) or rows)[0]["policy"]
    compared = "worse" in rows[0]
    verdict = ""
    if compared:
        own = policy_rows(rows)
        verdict = (f" Against the passive wagon on the same episode seeds (the `passive` rows; "
                   f"'worse': the quantities of {', '.join(NO_WORSE)} whose 95 % CI lies "
                   f"wholly above passive's, overlapping intervals count as not worse): "
                   f"{len(own) - len(worse_rows(rows))} of {len(own)} rows no worse than "
                   "passive.")
    note = (f"Policy `{policy}` under the sim-to-real conditions of the env "
            "(`python -m agents.robustness`; `docs/model/env.md`, Sim-to-real options): sensor "
            "noise and bias x1/x2/x4 of the defaults, latency 10/20 ms, each single actuator "
            f"failed at {FAULT_TIME:g} s (zero force / stuck / passive damper). Mean over "
            "episodes and 95 % bootstrap CI. EN 14363 safety: max Y/Q < 0.8, p99 ΣY / "
            "Prud'homme limit < 1, no wheel lift (Q/Q0 >= 0.1); 'exceed': episodes over any "
            "of them (target 0)." + verdict)
    keys = ("policy", "scenario", "condition", "exceed", *(("worse",) if compared else ()))
    paths = write_table(rows, out, "robustness", "Robustness and safety", note, keys=keys,
                        metrics=TABLE_METRICS)
    import matplotlib

    matplotlib.use("Agg")
    for metric in CHART_METRICS:
        paths.append(bar_chart(rows, metric, out / f"robustness_{metric}.png",
                               group="condition", series="scenario",
                               title=f"policy {policy}"))
    return paths


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env robustness``."""
    parser.add_argument("--policy", default=GENERALIST,
                        help="a policy spec (default: the shipped generalist)")
    parser.add_argument("--scenarios", nargs="+", default=list(DEFAULT_SCENARIOS))
    parser.add_argument("--conditions", nargs="+", default=None,
                        help="subset of: " + " ".join(conditions()))
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--duration", type=float, default=None,
                        help="episode length override [s]")
    parser.add_argument("--out", default="docs/results")
    parser.add_argument("--versus-passive", action="store_true",
                        help="also run passive on the same episodes and mark every row "
                             "worse than it (column worse)")
    parser.add_argument("--no-progress", action="store_true")
    add_executor_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """``wagon-env robustness``."""
    from agents.policy_specs import check_policy_spec

    check_policy_spec(args.policy)
    names = args.conditions or list(conditions())
    unknown = [n for n in names if n not in conditions()]
    if unknown:
        raise SystemExit(f"--conditions: unknown {unknown}; choose from "
                         f"{' '.join(conditions())}")
    for s in args.scenarios:
        parse_scenario(s)
    if args.episodes < 1:
        raise SystemExit(f"--episodes = {args.episodes}: must be >= 1")
    kw = {} if args.duration is None else {"episode": {"duration": args.duration}}
    with executor_from_args(args) as executor:
        rows = robustness(args.policy, args.scenarios, names, episodes=args.episodes,
                          seed=args.seed, env_kwargs=kw, progress=not args.no_progress,
                          executor=executor, versus_passive=args.versus_passive)
    for p in write(rows, args.out):
        print(f"wrote {p}")
    worst = worst_row(rows)
    print(f"worst row: {worst['scenario']} {worst['condition']}: max Y/Q "
          f"{worst['max_Y_over_Q']:.3g}, exceedances {worst['safety_exceedances']}/"
          f"{worst['episodes']}")
    if args.versus_passive:
        own = policy_rows(rows)
        print(f"{len(own) - len(worse_rows(rows))} of {len(own)} rows no worse than passive")
        for r in worse_rows(rows):
            print(f"  worse: {r['scenario']} {r['condition']}: {r['worse']}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.robustness", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
