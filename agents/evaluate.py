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
/ best of ``python -m agents.passive_sweep``), ``skyhook``, ``lqr`` (full-state LQR on the
linearised model, ``agents/lqr.py``), ``reference`` (the committed
trained policy ``agents/reference/model.zip``) or a path to a model zip.

The critical speed of each (policy, scenario) comes from a speed ramp with the controller in
the loop (:func:`critical_speed_twin`, thesis ch. 5): ideal tangent track, one lateral kick
at 220 km/h (and a twin ramp kicked at 140 km/h, as the validation's), then down in
``--ramp-step`` km/h steps held ``--ramp-hold`` s each; the lowest speed [km/h] at which the
leading-wheelset oscillation survives (amplitude above 0.5 mm) on either ramp.
``stable_to_top`` marks a controller with which no oscillation survives up to 220 km/h.

Modules: scenario names and seeds ``agents.scenarios``, episode runner and speed ramp
``agents.episodes``, metrics ``agents.metrics``, writers ``agents.writers``; this module loads
the policies and runs the (scenario, policy) rows.

Writes ``<out>/evaluation.csv`` and ``evaluation.md`` (atomically), one bar chart
``evaluation_<metric>.png`` per metric, ``bifurcation_<scenario>.png`` (ramp amplitude
against speed, every policy) and the ramp data ``ramps.csv`` (default ``--out
docs/results``), with a progress bar over the (scenario, policy) rows.
"""

from __future__ import annotations

import argparse
import difflib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from tqdm import tqdm

from agents.controllers import CONTROLLERS, controller_env_kwargs, make_controller
from agents.episodes import critical_speed_twin, run_on_seeds
from agents.metrics import summarise
from agents.scenarios import DEFAULT_SCENARIOS, HELD_OUT_SEED, parse_scenario
from agents.writers import write_results
from wagon_env.cli import run_module
from wagon_env.config import deep_merge
from wagon_env.envs import ENV_ID
from wagon_env.resources import package_dir

DEFAULT_POLICIES = ("passive", "kbps", "viscous", "viscous-best", "skyhook", "lqr",
                    "reference")
#: the committed reference policy, package data of ``agents`` (with its vecnormalize.pkl)
REFERENCE_MODEL = package_dir("agents") / "reference" / "model.zip"
#: policy spec prefix of an RLlib checkpoint (``rllib:PATH``, agents.rllib_train)
RLLIB_PREFIX = "rllib:"


def make_policy(spec: str, control_period: float = 0.01, normalize: bool = True) -> Any:
    """A controller name (``agents.controllers.CONTROLLERS``), ``reference`` or a model zip
    (with its VecNormalize statistics; ``normalize=False``: on raw observations)."""
    if spec in CONTROLLERS:
        return make_controller(spec, control_period=control_period)
    if spec.startswith(RLLIB_PREFIX):  # an RLlib checkpoint (agents.rllib_train)
        from agents.rllib_train import load_policy as load_rllib_policy

        return load_rllib_policy(spec)
    return load_model_policy(spec, normalize)


def check_policy_spec(spec: str, normalize: bool = True) -> Path | None:
    """Fail (ValueError naming the path) before any run on a policy that cannot be evaluated
    as asked: unknown name, a folder, a missing zip, or a model without the VecNormalize
    statistics it was trained with (unless ``normalize`` is False). Returns the model path
    (None for a controller)."""
    from agents.train import vecnormalize_path_for

    if spec in CONTROLLERS:
        return None
    if spec.startswith(RLLIB_PREFIX):
        from agents.rllib_train import checkpoint_module_dir

        return checkpoint_module_dir(spec)
    path = REFERENCE_MODEL if spec == "reference" else Path(spec)
    if path.is_dir():
        inside = path / "model.zip"
        hint = f"; did you mean {inside}?" if inside.is_file() else ""
        raise ValueError(f"--policies: {spec!r} is a folder, not a model zip{hint}")
    if not spec.endswith(".zip") and spec != "reference":
        close = difflib.get_close_matches(spec, [*CONTROLLERS, "reference"], n=1)
        hint = f"; did you mean {close[0]}?" if close else ""
        raise ValueError(f"--policies: {spec!r} is not one of {', '.join(CONTROLLERS)}, "
                         f"reference or a model .zip{hint}")
    if not path.is_file():
        raise ValueError(f"--policies: model {str(path)!r} does not exist")
    norm = vecnormalize_path_for(path)
    if normalize and not norm.is_file():
        raise ValueError(f"--policies: {str(path)!r} has no VecNormalize statistics ({norm} "
                         "is missing): it would see raw observations it was not trained on. "
                         "Give --no-normalize to evaluate it on raw observations anyway")
    return path


def load_model_policy(spec: str | Path, normalize: bool = True) -> Any:
    """A checked model zip (see :func:`check_policy_spec`) as a policy on raw observations;
    a VecNormalize whose observation shape differs from the model's is an error."""
    from agents.train import load_policy, vecnormalize_path_for

    path = check_policy_spec(str(spec), normalize)
    try:
        policy = load_policy(path)
    except Exception as exc:  # noqa: BLE001 - a broken zip or pickle: name the file
        raise ValueError(f"--policies: cannot load {str(path)!r} or its "
                         f"{vecnormalize_path_for(path).name} ({type(exc).__name__}: {exc})"
                         ) from None
    if not normalize:
        policy.vecnorm = None
    elif policy.vecnorm is not None:
        got = tuple(np.shape(policy.vecnorm.obs_rms.mean))
        want = tuple(policy.model.observation_space.shape)
        if got != want:
            raise ValueError(f"--policies: {vecnormalize_path_for(path)} normalises observations "
                             f"of shape {got}, but the model {str(path)!r} reads shape {want}: "
                             "statistics of another observation layout")
    return policy


def policy_name(spec: str) -> str:
    """Row label: the controller name, ``reference``, the model file's stem, or
    ``rllib-<run folder>`` for an RLlib checkpoint."""
    if spec.startswith(RLLIB_PREFIX):
        path = Path(spec[len(RLLIB_PREFIX):]).resolve()
        return f"rllib-{(path.parent if path.name == 'checkpoint' else path).name}"
    if spec.endswith(".zip"):
        return "reference" if Path(spec).resolve() == REFERENCE_MODEL else Path(spec).stem
    return spec


def policy_env_overrides(spec: str) -> dict[str, Any]:
    """Env keyword arguments a policy needs: what its controller registered
    (``agents.policies``; e.g. ``kbps`` runs on the ``active+passive`` mode, ``lqr`` reads
    the ``full`` observation), nothing for a trained model."""
    return controller_env_kwargs(spec) if spec in CONTROLLERS else {}


def held_out_episodes(spec: str, preset: str, options: Mapping[str, Any],
                      env_kwargs: Mapping[str, Any], episodes: int, seed: int,
                      normalize: bool = True) -> tuple[Any, list[dict[str, Any]]]:
    """The policy ``spec`` (:func:`make_policy`) and its ``episodes`` episodes
    (``agents.episodes.run_on_seeds``) with env seeds ``seed + i`` on the held-out
    irregularity seeds ``HELD_OUT_SEED + seed + i`` of the scenario ``preset`` / ``options``,
    on an env made with ``env_kwargs`` (the runner of one evaluation or robustness row)."""
    env = gymnasium.make(ENV_ID, preset=preset, **env_kwargs)
    policy = make_policy(spec, control_period=env.unwrapped.control_period,
                         normalize=normalize)
    eps = run_on_seeds(env, policy, options, HELD_OUT_SEED + seed, episodes, seed)
    env.close()
    return policy, eps


def evaluate(policies: Sequence[str], scenarios: Sequence[str], *, episodes: int = 2,
             seed: int = 0, env_kwargs: Mapping[str, Any] | None = None,
             ramp: Mapping[str, Any] | None = None, progress: bool = False,
             normalize: bool = True) -> list[dict[str, Any]]:
    """One result row (``COLUMNS``) per (policy, scenario); ``ramp``: keyword arguments of
    :func:`critical_speed` (``None``: no ramp, critical speed NaN). Rows carry the ramp
    arrays under ``"ramp"``."""
    rows = []
    bar = tqdm(total=len(scenarios) * len(policies), desc="evaluate", unit="row",
               disable=not progress)
    for scenario in scenarios:
        preset, options = parse_scenario(scenario)
        for spec in policies:
            bar.set_postfix_str(f"{scenario} {policy_name(spec)}")
            kw = deep_merge(dict(env_kwargs or {}), policy_env_overrides(spec))
            policy, eps = held_out_episodes(spec, preset, options, kw, episodes, seed,
                                            normalize)
            row = {"policy": policy_name(spec), "scenario": scenario, **summarise(eps),
                   "critical_speed": float("nan"), "stable_to_top": False,
                   "mean_return": float(np.mean([e["rewards"].sum() for e in eps])),
                   "terminations": ";".join(e["termination_reason"] or "-" for e in eps)}
            if ramp is not None:
                res = critical_speed_twin(policy, preset, options, env_kwargs=kw, seed=seed,
                                          **dict(ramp))
                row["critical_speed"] = res["critical_speed"] * 3.6
                row["stable_to_top"] = res["stable_to_top"]
                row["ramp"] = res
            rows.append(row)
            bar.update(1)
    bar.close()
    return rows


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env evaluate``."""
    parser.add_argument("--policies", nargs="+", default=list(DEFAULT_POLICIES),
                        help=" | ".join((*CONTROLLERS, "reference", "path/to/model.zip",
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
    parser.add_argument("--no-ramp", action="store_true",
                        help="skip the critical-speed ramps (critical_speed = NaN)")
    parser.add_argument("--ramp-step", type=float, default=10.0, help="ramp step [km/h]")
    parser.add_argument("--ramp-hold", type=float, default=6.0,
                        help="time at each ramp speed [s]")


def run(args: argparse.Namespace) -> int:
    """``wagon-env evaluate``."""
    for spec in [*args.policies, *args.model]:
        check_policy_spec(spec, normalize=not args.no_normalize)
    for name in args.scenarios:
        parse_scenario(name)  # fail before any run
    if args.episodes < 1:
        raise SystemExit(f"--episodes = {args.episodes}: must be >= 1")
    if not (args.ramp_step > 0 and args.ramp_hold > 0):
        raise SystemExit(f"--ramp-step = {args.ramp_step} km/h and --ramp-hold = "
                         f"{args.ramp_hold} s must be > 0")
    kw = {} if args.duration is None else {"episode": {"duration": args.duration}}
    ramp = None if args.no_ramp else {"step_kmh": args.ramp_step, "hold": args.ramp_hold}
    rows = evaluate([*args.policies, *args.model], args.scenarios, episodes=args.episodes,
                    seed=args.seed, env_kwargs=kw, ramp=ramp, progress=not args.no_progress,
                    normalize=not args.no_normalize)
    for p in write_results(rows, args.out)[:2]:
        print(f"wrote {p}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.evaluate", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
