"""Every result of ``docs/results`` from one command, for one set of policies.

    wagon-env results --out docs/results                       # the committed set
    wagon-env results --seeds agents/reference/model.zip runs/s1/model.zip runs/s2/model.zip
    wagon-env results --out /tmp/r --episodes 2 --robustness-episodes 1 --zone-episodes 1 \
        --tradeoff-episodes 1 --coarse                         # a reduced run

Stages, each written as soon as it is done (a stopped run keeps the finished stages, and
``--resume`` reuses every finished task of the store ``--store``):

1. ``passive_sweep.csv`` / ``.png`` (``agents.passive_sweep``, validation seeds); its best
   setting goes to ``<out>/viscous_best.yml`` (``viscous-best`` reads the committed
   ``configs/agents/viscous_best.yml``; a differing best is reported, not copied);
2. ``evaluation.*``, ``evaluation_episodes.csv``, the bar charts, speed-ramp plots,
   ``ramps.csv``, ``seeds.*`` (the seed group ``--seeds``) and ``targets.*`` (issue 17
   item 2: every trained policy against passive; ``agents.targets``);
3. ``robustness.*`` (``--robustness-policy`` under the sim-to-real conditions);
4. ``zones.csv`` / ``.md`` (EN 14363-style zones on the route presets);
5. ``tradeoff.csv`` / ``.md`` / ``.png`` (the passive sweep grid, none and Kbps against the
   active policies; its tangent ramps are the evaluation's, run once);
6. ``summary.md`` (the key rows of all of them) and ``RUN.md`` (the command, the sizes and
   the wall time of each stage).

All tasks run on one executor (``--executor local``: a process pool over every core).
"""

from __future__ import annotations

import argparse
import math
import os
import shlex
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from agents import robustness as rb
from agents import targets as tg
from agents import tradeoff as to
from agents import zones as zn
from agents.controllers import best_viscous_setting
from agents.evaluate import check_arguments, evaluate
from agents.passive_sweep import sweep
from agents.passive_sweep import write as write_sweep
from agents.policies import (
    GENERALIST,
    LOAD_GATED,
    LOAD_GATED_PREFIX,
    SUPERVISED_PREFIX,
    gate_file,
)
from agents.policy_specs import package_policies, policy_members
from agents.scenarios import DEFAULT_SCENARIOS
from agents.tasks import TaskStore, cpu_seconds
from agents.writers import DISPLAY, write_results
from wagon_env.cli import run_module
from wagon_env.executor import add_executor_arguments, executor_from_args
from wagon_env.io import atomic_write_text

#: classical controllers of the committed evaluation
CONTROLLER_POLICIES = ("passive", "kbps", "viscous", "viscous-best", "skyhook", "lqr")
SEED_GROUP = "reference_seeds"
STAGES = ("sweep", "evaluation", "robustness", "zones", "tradeoff")


#: the trained policies of the committed results, if shipped (``agents/<name>/model.zip``):
#: the laden-only policy of issue 7, the reference (the recurrent generalist of issue 26),
#: the same behind the safety supervisor (``agents.supervisor``: envelope and actuator
#: health), the memoryless generalist it replaced, the load-gated pair of the reference and
#: the laden policy (``agents.load_gate``) and the gate whose laden head was trained on
#: routes with the sim-to-real layer (``configs/agents/load_gate_routes.yml``); first the
#: shipped generalist (``GENERALIST``: the laden policy and the supervised reference, gated)
TRAINED = (GENERALIST, "reference_laden", "reference", SUPERVISED_PREFIX + "reference",
           "reference_mlp", LOAD_GATED, LOAD_GATED_PREFIX + "load_gate_routes")


def trained_policies() -> list[str]:
    """The policies of ``TRAINED`` that are shipped (``reference`` always is; a load-gated
    pair when both of its policies are; a supervised policy when its inner policy is)."""
    from agents.load_gate import load_gate

    shipped = set(package_policies())

    def is_shipped(name: str) -> bool:
        if name.startswith(SUPERVISED_PREFIX):
            return is_shipped(name[len(SUPERVISED_PREFIX):])
        gate = gate_file(name)
        if gate is None:
            return name in shipped
        g = load_gate(gate or None)
        return is_shipped(g.light) and is_shipped(g.heavy)

    return [name for name in TRAINED if is_shipped(name)]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env results``."""
    parser.add_argument("--out", default="docs/results")
    parser.add_argument("--policies", nargs="+", default=None,
                        help="evaluated policies (default: the classical controllers and "
                             "the shipped trained policies: " + " ".join(CONTROLLER_POLICIES)
                             + " " + " ".join(TRAINED) + ")")
    parser.add_argument("--seeds", nargs="*", default=[],
                        help="model zips (or package policy names) of the training seeds of "
                             f"the reference configuration: evaluated as the seed group "
                             f"{SEED_GROUP!r} (pooled and per seed)")
    parser.add_argument("--scenarios", nargs="+", default=list(DEFAULT_SCENARIOS))
    parser.add_argument("--episodes", type=int, default=10,
                        help="held-out episodes per (policy, scenario) and seed")
    parser.add_argument("--duration", type=float, default=None,
                        help="episode length override [s] (default: the presets' 20 s)")
    parser.add_argument("--ramp-step", type=float, default=10.0, help="ramp step [km/h]")
    parser.add_argument("--ramp-hold", type=float, default=6.0, help="time per speed [s]")
    parser.add_argument("--ramp-scenarios", nargs="+", default=None,
                        help="scenarios with critical-speed ramps (default: all; scenarios "
                             "that differ only in speed share one ramp)")
    parser.add_argument("--robustness-policy", default=GENERALIST,
                        help="the policy of the robustness stage (against passive on the "
                             "same episodes)")
    parser.add_argument("--robustness-episodes", type=int, default=8,
                        help="held-out episodes per robustness condition")
    parser.add_argument("--conditions", nargs="+", default=None,
                        help="robustness conditions (default: all)")
    parser.add_argument("--zone-policies", nargs="+", default=None,
                        help="default: passive kbps lqr and the shipped trained policies")
    parser.add_argument("--zone-episodes", type=int, default=3,
                        help="held-out episodes per route preset and load")
    parser.add_argument("--tradeoff-active", nargs="+", default=None,
                        help="default: lqr and the shipped trained policies")
    parser.add_argument("--tradeoff-episodes", type=int, default=3,
                        help="R450 curve episodes per policy of the trade-off stage")
    parser.add_argument("--coarse", action="store_true",
                        help="trade-off on the 3 x 3 coarse grid (default: the whole grid)")
    parser.add_argument("--sweep-episodes", type=int, default=2,
                        help="episodes per viscous setting of the passive sweep")
    parser.add_argument("--stages", nargs="+", default=list(STAGES), choices=STAGES,
                        help="stages to run")
    parser.add_argument("--store", default="runs/results_tasks.pkl",
                        help="finished tasks are appended here (for --resume)")
    parser.add_argument("--resume", action="store_true",
                        help="reuse the finished tasks in --store (same code and inputs)")
    parser.add_argument("--no-progress", action="store_true")
    add_executor_arguments(parser)


def plan(args: argparse.Namespace) -> dict[str, Any]:
    """The policies of every stage, checked."""
    trained = trained_policies()
    policies = list(args.policies or [*CONTROLLER_POLICIES, *trained])
    if args.seeds:
        policies.append(f"{SEED_GROUP}={','.join(args.seeds)}")
    zone = list(args.zone_policies or ["passive", "kbps", "lqr", *trained])
    active = list(args.tradeoff_active or ["lqr", *trained])
    ns = argparse.Namespace(policies=[*policies, *zone, *active, args.robustness_policy],
                            scenarios=args.scenarios, episodes=args.episodes,
                            ramp_step=args.ramp_step, ramp_hold=args.ramp_hold,
                            ramp_scenarios=args.ramp_scenarios, no_normalize=False)
    check_arguments(ns)
    for n, name in ((args.robustness_episodes, "--robustness-episodes"),
                    (args.zone_episodes, "--zone-episodes"),
                    (args.tradeoff_episodes, "--tradeoff-episodes"),
                    (args.sweep_episodes, "--sweep-episodes")):
        if n < 1:
            raise SystemExit(f"{name} = {n}: must be >= 1")
    conditions = args.conditions or list(rb.conditions())
    unknown = [c for c in conditions if c not in rb.conditions()]
    if unknown:
        raise SystemExit(f"--conditions: unknown {unknown}")
    return {"policies": policies, "zone": zone, "active": active, "conditions": conditions}


def run(args: argparse.Namespace) -> int:
    """``wagon-env results``."""
    p = plan(args)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    executor = executor_from_args(args)
    store = TaskStore(args.store, resume=args.resume)
    progress = not args.no_progress
    log_lines: list[str] = []

    def log(text: str) -> None:
        log_lines.append(text)
        print(text, flush=True)

    kw = {} if args.duration is None else {"episode": {"duration": args.duration}}
    ramp = {"step_kmh": args.ramp_step, "hold": args.ramp_hold}
    t_start = time.perf_counter()
    cpu_start = cpu_seconds()
    done: dict[str, Any] = {}
    with executor:
        try:
            if "sweep" in args.stages:
                rows = sweep(episodes=args.sweep_episodes, duration=args.duration,
                             progress=progress, executor=executor, store=store, log=log)
                write_sweep(rows, out, out / "viscous_best.yml", "laden_120_kx3ky3_low")
                best = min(rows, key=lambda r: r["score"])
                committed = best_viscous_setting()
                if (best["c_lateral"], best["c_yaw"]) != (committed["c_lateral"],
                                                          committed["c_yaw"]):
                    log(f"note: the sweep's best ({best['c_lateral']:g}, {best['c_yaw']:g} N s/m) "
                        f"differs from configs/agents/viscous_best.yml ({committed['c_lateral']:g}"
                        f", {committed['c_yaw']:g}); viscous-best used the committed one")
            if "evaluation" in args.stages:
                rows = evaluate(p["policies"], args.scenarios, episodes=args.episodes,
                                env_kwargs=kw, ramp=ramp, progress=progress, executor=executor,
                                store=store, log=log, ramp_scenarios=args.ramp_scenarios)
                write_results(rows, out)
                tg.write(tg.targets(rows, [policy_members(s)[0] for s in p["policies"]
                                           if _is_trained(s)]), out)
                done["evaluation"] = rows
            if "robustness" in args.stages:
                rows = rb.robustness(args.robustness_policy, rb.DEFAULT_SCENARIOS,
                                     p["conditions"], episodes=args.robustness_episodes,
                                     env_kwargs=kw, progress=progress, executor=executor,
                                     store=store, log=log, versus_passive=True)
                rb.write(rows, out)
                done["robustness"] = rows
            if "zones" in args.stages:
                rows = zn.evaluate_zones(p["zone"], episodes=args.zone_episodes,
                                         progress=progress, executor=executor, store=store,
                                         log=log)
                zn.write_zones(rows, out / "zones.csv")
                done["zones"] = rows
            if "tradeoff" in args.stages:
                tramp = {**ramp, "v_start_kmh": 220.0, "v_stop_kmh": 50.0}
                rows = to.tradeoff(args.coarse, p["active"], episodes=args.tradeoff_episodes,
                                   ramp=tramp, progress=progress, executor=executor,
                                   store=store, log=log)
                to.write(rows, out, to.describe(args.coarse, args.tradeoff_episodes, tramp))
                done["tradeoff"] = rows
        finally:
            wall = time.perf_counter() - t_start
            cpu = cpu_seconds() - cpu_start
            log(f"total: {wall:.0f} s wall, {cpu:.0f} CPU s (this process and its finished "
                f"workers), {os.cpu_count()} cores, load {os.getloadavg()[0]:.2f}")
            atomic_write_text(out / "RUN.md", run_md(args, log_lines))
    atomic_write_text(out / "summary.md", summary_md(done))
    print(f"wrote {out}/summary.md and {out}/RUN.md")
    return 0


def _is_trained(spec: str) -> bool:
    from agents.controllers import CONTROLLERS
    from agents.policy_specs import VISCOUS_GRID

    return spec not in CONTROLLERS and not VISCOUS_GRID.fullmatch(spec)


def run_md(args: argparse.Namespace, lines: Sequence[str]) -> str:
    """The run record: command, sizes, per-stage wall time."""
    cmd = "wagon-env results " + " ".join(shlex.quote(a) for a in sys.argv[2:]) \
        if len(sys.argv) > 1 and sys.argv[1] == "results" else \
        "python -m agents.results " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    sizes = (f"episodes {args.episodes} per (policy, scenario) and seed; robustness "
             f"{args.robustness_episodes}; zones {args.zone_episodes} per route and load; "
             f"trade-off {args.tradeoff_episodes} curving episodes, "
             f"{'coarse' if args.coarse else 'full'} grid; sweep {args.sweep_episodes}; "
             f"ramps {args.ramp_step:g} km/h steps held {args.ramp_hold:g} s; executor "
             f"{args.executor} ({args.workers or os.cpu_count()} workers)")
    return ("# Run record of docs/results\n\n```\n" + cmd + "\n```\n\n" + sizes + "\n\n"
            + "\n".join(f"- {t}" for t in lines) + "\n")


def _km(r: Mapping[str, Any]) -> str:
    if r.get("stable_to_top"):
        return "> 220"
    v = r.get("critical_speed", math.nan)
    return "-" if not math.isfinite(v) else f"{v:.0f}"


def _mci(r: Mapping[str, Any], m: str) -> str:
    f = DISPLAY[m][2]
    return f"{r[m] * f:.3g} [{r[m + '_ci_low'] * f:.3g}, {r[m + '_ci_high'] * f:.3g}]"


def summary_md(done: Mapping[str, Any]) -> str:
    """The key rows of every finished stage (docs/results.md quotes them)."""
    md = ["# Summary of docs/results", "", "Generated by `wagon-env results` "
          "(see `RUN.md`); means with 95 % bootstrap CIs.", ""]
    ev = done.get("evaluation")
    if ev:
        key = ("rms_carbody_lat_acc", "max_wheelset_lat_amp_settled", "p99_sumY",
               "max_Y_over_Q")
        md += ["## Evaluation, per scenario", "",
               "| scenario | policy | " + " | ".join(
                   f"{DISPLAY[m][0]} [{DISPLAY[m][1]}]" for m in key)
               + " | stops | critical speed [km/h] |", "|" + "---|" * (len(key) + 4)]
        for r in ev:
            stops = sum(1 for e in r["episodes"] if e["termination_reason"])
            md.append(f"| {r['scenario']} | {r['policy']} | "
                      + " | ".join(_mci(r, m) for m in key)
                      + f" | {stops}/{len(r['episodes'])} | {_km(r)} |")
        md += ["", "## Critical speed with the controller [km/h], per scenario", ""]
        scen = list(dict.fromkeys(r["scenario"] for r in ev))
        pols = list(dict.fromkeys(r["policy"] for r in ev))
        md += ["| policy | " + " | ".join(scen) + " |", "|" + "---|" * (len(scen) + 1)]
        for pol in pols:
            cells = [next((_km(r) for r in ev if r["policy"] == pol and r["scenario"] == s),
                          "") for s in scen]
            md.append(f"| {pol} | " + " | ".join(cells) + " |")
        md.append("")
    rbs = done.get("robustness")
    if rbs:
        w = rb.worst_row(rbs)
        own = rb.policy_rows(rbs)
        worse = rb.worse_rows(rbs)
        md += ["## Robustness: worst row", "",
               f"{w['policy']} on {w['scenario']} under {w['condition']}: max Y/Q "
               f"{_mci(w, 'max_Y_over_Q')}, p99 ΣY / limit {_mci(w, 'p99_sumY_over_limit')}, "
               f"min Q/Q0 {_mci(w, 'min_wheel_load_ratio')}, exceedances "
               f"{w['safety_exceedances']}/{w['episodes']}; rows with exceedances: "
               f"{sum(1 for r in own if r['safety_exceedances'])}/{len(own)}; rows no worse "
               f"than passive on the same episodes (CI wholly above passive's: worse): "
               f"{len(own) - len(worse)}/{len(own)}"
               + "".join(f"; worse: {r['scenario']} {r['condition']} ({r['worse']})"
                         for r in worse) + ".", ""]
    tr = done.get("tradeoff")
    if tr:
        md += ["## Trade-off", "", to.table_md(tr)]
    zs = done.get("zones")
    if zs:
        md += ["## Zones (see zones.md for every quantity)", "",
               "| policy | load | zone | Y max [kN] | ΣY max [kN] | Y/Q max | rms ÿ* [m/s²] | "
               "T·γ [N] |", "|---|---|---|---|---|---|---|---|"]
        for r in zs:
            def c(m: str, f: float = 1.0, r: Mapping[str, Any] = r) -> str:
                return ("-" if r[m] != r[m] else
                        f"{r[m] * f:.3g} [{r[m + '_ci_low'] * f:.3g}, "
                        f"{r[m + '_ci_high'] * f:.3g}]")
            md.append(f"| {r['policy']} | {r['load']} | {r['zone']} | {c('max_Y', 1e-3)} | "
                      f"{c('max_sumY', 1e-3)} | {c('max_Y_over_Q')} | {c('rms_carbody_acc')} |"
                      f" {c('mean_Tgamma')} |")
    return "\n".join(md) + "\n"


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.results", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
