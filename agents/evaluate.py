"""Passive vs active evaluation of damping policies on fixed-seed scenarios.

    wagon-env evaluate --policies passive skyhook --scenarios laden_120_kx3ky3_low
    python -m agents.evaluate --model runs/ppo/model.zip --out /tmp/eval

A scenario name ``<preset>_kx<i>ky<j>_<low|high>`` runs the env preset with the Table 3
suspension cases kx<i>/ky<j> and the low- (``s1002_50e3_1in30_1435``, lambda_e ~ 0.12) or
high-conicity (``s1002_bv50i30w_1431``, ~ 0.42) contact combination. Each (policy, scenario)
runs ``--episodes`` episodes with env seeds ``--seed``, ``--seed`` + 1, ... on the held-out
irregularity realisations ``HELD_OUT_SEED + seed + i`` (training presets draw their track
seeds below 500000). Every metric pools the samples (one per control step) of one episode;
a row gives the mean over its episodes and the 95 % bootstrap confidence interval
(``<metric>_ci_low`` / ``<metric>_ci_high``, ``agents.stats``). The default of 10 episodes
is the committed evaluation's; quick looks use ``--episodes 2 --no-ramp``.

Policies: ``passive`` (no supplementary dampers), ``kbps`` (the test's passive viscous
dampers), ``viscous`` / ``viscous-best`` (viscous damping through the actuators, Kbps values
/ best of ``python -m agents.passive_sweep``), ``viscous_cl<kN s/m>_cy<kN s/m>`` (any
viscous setting), ``skyhook``, ``lqr`` (full-state LQR on the linearised model,
``agents/lqr.py``), ``reference`` (the committed trained policy
``agents/reference/model.zip``), ``load_gated:load_gate_generalist`` (the shipped
generalist, ``agents.policies.GENERALIST``), any other policy shipped as ``agents/<name>/model.zip``
(e.g. ``reference_laden``), a path to a model zip, or a seed group ``NAME=SPEC,SPEC,...``
(several training seeds of one configuration: its row pools seeds x episodes, the mean and
the 95 % bootstrap CI over all of them, and ``seeds.csv`` / ``seeds.md`` give each seed's
means and the spread). A trained model runs on the env with the observation set, control
period and damper mode of its training preset (``config.yml`` beside the model).

The critical speed of each (policy, scenario) comes from a speed ramp with the controller in
the loop (``wagon_env.analysis.controlled_ramp``, thesis ch. 5): ideal tangent track, one
lateral kick at 220 km/h (and a twin ramp kicked at 140 km/h, as the validation's), then down in
``--ramp-step`` km/h steps held ``--ramp-hold`` s each; the lowest speed [km/h] at which the
leading-wheelset oscillation survives (amplitude above 0.5 mm) on either ramp.
``stable_to_top`` marks a controller with which no oscillation survives up to 220 km/h.

Modules: policy specs ``agents.policy_specs``, scenario names and seeds ``agents.scenarios``,
episode runner ``agents.episodes``, the controlled speed ramp
``wagon_env.analysis.controlled_ramp``, metrics ``agents.metrics``, writers
``agents.writers``; this module runs the (scenario, policy) rows.

The episodes and ramps run as tasks (``agents.tasks``) on ``--executor local`` (a process
pool over every core, the default) or ``ray``; the numbers do not depend on it.

Writes ``<out>/evaluation.csv`` and ``evaluation.md`` (atomically), every metric of every
episode in ``evaluation_episodes.csv``, one bar chart
``evaluation_<metric>.png`` per metric, ``bifurcation_<scenario>.png`` (ramp amplitude
against speed, every policy) and the ramp data ``ramps.csv`` (default ``--out
docs/results``), with a progress bar over the (scenario, policy) rows.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents import targets as tg
from agents.controllers import CONTROLLERS
from agents.episodes import TWIN_START_KMH, combine_twin
from agents.metrics import summarise_metrics
from agents.policies import GENERALIST
from agents.policy_specs import (  # noqa: F401  (also the names callers of this command used)
    REFERENCE_MODEL,
    VISCOUS_GRID,
    check_policy_spec,
    load_model_policy,
    make_policy,
    model_env_overrides,
    model_path,
    package_policies,
    policy_env_overrides,
    policy_members,
    policy_name,
)
from agents.scenarios import DEFAULT_SCENARIOS, HELD_OUT_SEED, parse_scenario
from agents.tasks import EpisodeTask, RampTask, TaskStore, run_tasks
from agents.writers import write_results
from wagon_env.cli import run_module
from wagon_env.config import deep_merge
from wagon_env.executor import add_executor_arguments, executor_from_args
from wagon_env.units import KMH_PER_M_S

DEFAULT_POLICIES = ("passive", "kbps", "viscous", "viscous-best", "skyhook", "lqr",
                    "reference", GENERALIST)


def episode_tasks(spec: str, preset: str, options: Mapping[str, Any],
                  env_kwargs: Mapping[str, Any] | None, episodes: int, seed: int = 0,
                  track_seed0: int = HELD_OUT_SEED, normalize: bool = True
                  ) -> list[EpisodeTask]:
    """The ``episodes`` episode tasks of one member policy ``spec`` on a scenario: env seeds
    ``seed + i``, irregularity seeds ``track_seed0 + seed + i`` (held out by default), on
    the env ``env_kwargs`` merged with the policy's needs
    (``agents.policy_specs.policy_env_overrides``)."""
    kw = json.dumps(deep_merge(dict(env_kwargs or {}), policy_env_overrides(spec)),
                    sort_keys=True)
    opts = json.dumps(dict(options), sort_keys=True)
    return [EpisodeTask(spec, preset, opts, kw, seed + i, track_seed0 + seed + i, normalize)
            for i in range(episodes)]


def ramp_tasks(spec: str, preset: str, options: Mapping[str, Any],
               env_kwargs: Mapping[str, Any] | None, *, step_kmh: float = 10.0,
               hold: float = 6.0, v_start_kmh: float = 220.0, v_stop_kmh: float = 50.0,
               twin_start_kmh: float = TWIN_START_KMH, seed: int = 0, normalize: bool = True
               ) -> list[RampTask]:
    """The down-ramp from ``v_start_kmh`` and its twin from ``twin_start_kmh`` (if lower) of
    one member policy (``controlled_ramp``, combined by ``agents.episodes.combine_twin``).
    The ramp runs on tangent track whatever the scenario's speed and seed, so scenarios
    that differ only in those share it."""
    kw = json.dumps(deep_merge(dict(env_kwargs or {}), policy_env_overrides(spec)),
                    sort_keys=True)
    opts = json.dumps({k: v for k, v in dict(options).items()
                       if k not in ("speed", "track_seed")}, sort_keys=True)
    starts = [v_start_kmh] + ([twin_start_kmh] if twin_start_kmh < v_start_kmh else [])
    return [RampTask(spec, preset, opts, kw, float(v0), v_stop_kmh, step_kmh, hold, seed,
                     normalize) for v0 in starts]


def evaluate(policies: Sequence[str], scenarios: Sequence[str], *, episodes: int = 2,
             seed: int = 0, env_kwargs: Mapping[str, Any] | None = None,
             ramp: Mapping[str, Any] | None = None, progress: bool = False,
             normalize: bool = True, executor: Any = None, store: TaskStore | None = None,
             log: Any = None, ramp_scenarios: Sequence[str] | None = None
             ) -> list[dict[str, Any]]:
    """One result row (``agents.writers.COLUMNS``) per (policy, scenario); ``ramp``: keyword
    arguments of :func:`ramp_tasks` (``None``: no ramp, critical speed NaN), run on the
    scenarios ``ramp_scenarios`` (default: all). A row carries
    its ramps under ``"ramp"`` (the first member's), every episode's metrics under
    ``"episodes"`` and, per member policy, ``"members"``: (spec, its summary, its critical
    speed [km/h], stable to top)."""
    plan = []
    tasks: list[Any] = []
    for scenario in scenarios:
        preset, options = parse_scenario(scenario)
        for spec in policies:
            label, members = policy_members(spec)
            for member in members:
                eps = episode_tasks(member, preset, options, env_kwargs, episodes, seed,
                                    normalize=normalize)
                rmp = ([] if ramp is None or (ramp_scenarios is not None
                                              and scenario not in ramp_scenarios) else
                       ramp_tasks(member, preset, options, env_kwargs, seed=seed,
                                  normalize=normalize, **dict(ramp)))
                plan.append((scenario, label, member, len(tasks), len(eps), len(rmp)))
                tasks += [*eps, *rmp]
    results = run_tasks(tasks, executor, desc="evaluate", progress=progress, store=store,
                        log=log)
    rows: dict[tuple[str, str], dict[str, Any]] = {}
    for scenario, label, member, at, n_eps, n_ramp in plan:
        eps = results[at:at + n_eps]
        row = rows.setdefault((label, scenario), {
            "policy": label, "scenario": scenario, "episodes": [], "members": []})
        for i, e in enumerate(eps):
            row["episodes"].append({"member": member, "episode": i, **e})
        res = combine_twin(results[at + n_eps:at + n_eps + n_ramp]) if n_ramp else None
        row["members"].append({"spec": member, "summary": summarise_metrics(eps),
                               "critical_speed": (res["critical_speed"] * KMH_PER_M_S if res
                                                  else float("nan")),
                               "stable_to_top": bool(res and res["stable_to_top"])})
        if res is not None and "ramp" not in row:
            row["ramp"] = res
    out = []
    for row in rows.values():
        eps = row["episodes"]
        crit = [m["critical_speed"] for m in row["members"]]
        finite = [c for c in crit if math.isfinite(c)]
        has_ramp = "ramp" in row
        row.update({
            **summarise_metrics(eps),
            "critical_speed": min(finite) if finite else float("nan"),
            "stable_to_top": has_ramp and all(m["stable_to_top"] for m in row["members"]),
            "mean_return": float(np.mean([e["return"] for e in eps])),
            "terminations": ";".join(e["termination_reason"] or "-" for e in eps)})
        out.append(row)
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env evaluate``."""
    parser.add_argument("--policies", nargs="+", default=list(DEFAULT_POLICIES),
                        help=" | ".join((*CONTROLLERS, "reference", "path/to/model.zip",
                                         "NAME=SPEC,SPEC,... (seed group)",
                                         "rllib:RUN_OR_CHECKPOINT")))
    parser.add_argument("--model", action="append", default=[],
                        help="trained model zip to add to the policies (repeatable)")
    parser.add_argument("--no-normalize", action="store_true",
                        help="evaluate model zips on raw observations (no vecnormalize.pkl)")
    parser.add_argument("--scenarios", nargs="+", default=list(DEFAULT_SCENARIOS))
    parser.add_argument("--episodes", type=int, default=10,
                        help="episodes per (policy, scenario); 10 for docs/results")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--duration", type=float, default=None,
                        help="episode length override [s]")
    parser.add_argument("--out", default="docs/results")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--targets", action="store_true",
                        help="also write targets.csv / targets.md (every policy against "
                             "passive, which must be among --policies; agents.targets)")
    parser.add_argument("--no-ramp", action="store_true",
                        help="skip the critical-speed ramps (critical_speed = NaN)")
    parser.add_argument("--ramp-step", type=float, default=10.0, help="ramp step [km/h]")
    parser.add_argument("--ramp-hold", type=float, default=6.0,
                        help="time at each ramp speed [s]")
    parser.add_argument("--ramp-scenarios", nargs="+", default=None,
                        help="scenarios with ramps (default: all)")
    add_executor_arguments(parser)


def check_arguments(args: argparse.Namespace) -> None:
    """Every policy, scenario and number of ``wagon-env evaluate`` (and ``results``),
    before any run."""
    for spec in [*args.policies, *getattr(args, "model", [])]:
        check_policy_spec(spec, normalize=not args.no_normalize)
    for name in args.scenarios:
        parse_scenario(name)
    if getattr(args, "targets", False) and tg.REFERENCE not in args.policies:
        raise SystemExit(f"--targets: the targets are judged against {tg.REFERENCE!r}; "
                         f"add it to --policies (given: {' '.join(args.policies)})")
    extra = set(getattr(args, "ramp_scenarios", None) or ()) - set(args.scenarios)
    if extra:
        raise SystemExit(f"--ramp-scenarios: {sorted(extra)} are not in --scenarios")
    if args.episodes < 1:
        raise SystemExit(f"--episodes = {args.episodes}: must be >= 1")
    if not (args.ramp_step > 0 and args.ramp_hold > 0):
        raise SystemExit(f"--ramp-step = {args.ramp_step} km/h and --ramp-hold = "
                         f"{args.ramp_hold} s must be > 0")


def warm_scenarios(scenarios: Sequence[str]) -> dict[str, float]:
    """The warm-up before the tasks (once in this process before a local pool starts, once
    per Ray node): the env kernels and tables of the scenarios' presets, so that the workers
    load them from the caches instead of each compiling them at once."""
    from wagon_env.warm import warm_cache

    return warm_cache(presets=sorted({parse_scenario(s)[0] for s in scenarios}))


def run(args: argparse.Namespace) -> int:
    """``wagon-env evaluate``."""
    check_arguments(args)
    executor = executor_from_args(args, warm=functools.partial(warm_scenarios,
                                                               tuple(args.scenarios)))
    kw = {} if args.duration is None else {"episode": {"duration": args.duration}}
    ramp = None if args.no_ramp else {"step_kmh": args.ramp_step, "hold": args.ramp_hold}
    with executor:
        rows = evaluate([*args.policies, *args.model], args.scenarios, episodes=args.episodes,
                        seed=args.seed, env_kwargs=kw, ramp=ramp,
                        progress=not args.no_progress, normalize=not args.no_normalize,
                        executor=executor, ramp_scenarios=args.ramp_scenarios)
    for p in write_results(rows, args.out)[:2]:
        print(f"wrote {p}")
    if args.targets:
        for p in tg.write(tg.targets(rows), args.out):
            print(f"wrote {p}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.evaluate", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
