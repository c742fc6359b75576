"""Passive vs active evaluation of damping policies on fixed-seed scenarios.

    wagon-env evaluate --policies passive skyhook --scenarios laden_120_kx3ky3_low
    python -m agents.evaluate --model runs/ppo/model.zip --out /tmp/eval

A scenario name ``<preset>_kx<i>ky<j>_<low|high>`` runs the env preset with the Table 3
suspension cases kx<i>/ky<j> and the low- (``s1002_50e3_1in30_1435``, lambda_e ~ 0.12) or
high-conicity (``s1002_bv50i30w_1431``, ~ 0.42) contact combination. Each (policy, scenario)
runs ``--episodes`` episodes with env seeds ``--seed``, ``--seed`` + 1, ... on the held-out
irregularity realisations ``HELD_OUT_SEED + seed + i`` (training presets draw their track
seeds below 500000); the metrics are pooled over all samples (one per control step).

Policies: ``passive`` (no supplementary dampers), ``kbps`` (the test's passive viscous
dampers), ``viscous`` / ``viscous-best`` (viscous damping through the actuators, Kbps values
/ best of ``python -m agents.passive_sweep``), ``skyhook``, ``lqr`` (full-state LQR on the
linearised model, ``agents/lqr.py``), ``reference`` (the committed
trained policy ``agents/reference/model.zip``) or a path to a model zip.

The critical speed of each (policy, scenario) comes from a speed ramp with the controller in
the loop (:func:`critical_speed`, thesis ch. 5): ideal tangent track, one lateral kick at
160 km/h, then down in ``--ramp-step`` km/h steps held ``--ramp-hold`` s each; the lowest
speed at which the leading-wheelset oscillation survives (amplitude above 0.5 mm).

Writes ``<out>/evaluation.csv`` and ``evaluation.md`` (atomically), one bar chart
``evaluation_<metric>.png`` per metric, ``bifurcation_<scenario>.png`` (ramp amplitude
against speed, every policy) and the ramp data ``ramps.csv`` (default ``--out
docs/results``), with a progress bar over the (scenario, policy) rows.
"""

from __future__ import annotations

import argparse
import math
import re
from collections.abc import Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.envs.rewards import OUTWARD
from wagon_env.resources import package_dir

METRICS: tuple[tuple[str, str], ...] = (
    ("rms_carbody_lat_acc", "m/s^2"),   # rms over both floor points and all samples
    ("max_carbody_lat_acc", "m/s^2"),   # max |a_y| of the floor points
    ("max_wheelset_lat_amp", "m"),      # max |y_ws| relative to the track centre line
    ("rms_wheelset_lat_amp", "m"),
    ("p99_Y", "N"),                     # 99th percentile of |Y| over the four wheels
    ("p99_sumY", "N"),                  # 99th percentile of |sum Y| over the two wheelsets
    ("max_Y_over_Q", "-"),              # max Y/Q, Y outward positive
    ("rms_actuator_force", "N"),        # rms over the six actuators
    ("mean_actuator_power", "W"),       # mean of sum over dampers of |F_act v|
    ("critical_speed", "m/s"),          # speed ramp with the controller (critical_speed)
)
COLUMNS = ("policy", "scenario", *(m for m, _ in METRICS))
CONTACT = {"low": "s1002_50e3_1in30_1435", "high": "s1002_bv50i30w_1431"}
#: the committed evaluation (docs/results): the issue-7 target scenario first, then speed,
#: wear (new kx4/ky1, worn kx1/ky5), conicity and load variations
DEFAULT_SCENARIOS = ("laden_120_kx3ky3_low", "laden_80_kx3ky3_low", "laden_160_kx3ky3_low",
                     "laden_120_kx4ky1_low", "laden_120_kx1ky5_low", "laden_120_kx3ky3_high",
                     "empty_100_kx3ky3_low", "empty_140_kx3ky3_low")
DEFAULT_POLICIES = ("passive", "kbps", "viscous", "viscous-best", "skyhook", "lqr",
                    "reference")
_SCENARIO = re.compile(r"(?P<preset>.+)_kx(?P<kx>[1-5])ky(?P<ky>[1-5])_(?P<con>low|high)")
#: first irregularity seed of the evaluation; training presets draw theirs below 500000
HELD_OUT_SEED = 900_000
#: first irregularity seed of the validation set (passive sweep, checkpoint selection):
#: inside the training range, disjoint from the held-out seeds
VALIDATION_SEED = 100_000
#: the committed reference policy, package data of ``agents`` (with its vecnormalize.pkl)
REFERENCE_MODEL = package_dir("agents") / "reference" / "model.zip"
#: oscillation amplitude of the leading wheelset that counts as surviving on a ramp [m]
SURVIVAL_AMPLITUDE = 5.0e-4


#: load names -> the env preset whose load case they run (speed from the name)
LOAD_PRESETS = {"laden": "laden_120", "empty": "empty_100", "test": "test_100"}
_LOAD_SPEED = re.compile(r"(?P<load>laden|empty|test)_(?P<kmh>\d+)")


def parse_scenario(name: str) -> tuple[str, dict[str, Any]]:
    """(preset, reset options) of a scenario name ``<preset>_kx<i>ky<j>_<low|high>``.

    ``<preset>`` is an env preset (``configs/env``) or ``<laden|empty|test>_<km/h>``: the
    preset of that load case (``LOAD_PRESETS``) run at that speed."""
    m = _SCENARIO.fullmatch(name)
    if m is None:
        raise ValueError(f"scenario {name!r}: expected <preset>_kx<1-5>ky<1-5>_<low|high>")
    options: dict[str, Any] = {"suspension_longitudinal": f"kx{m['kx']}",
                               "suspension_lateral": f"ky{m['ky']}",
                               "contact_combination": CONTACT[m["con"]]}
    preset = m["preset"]
    from wagon_env.config import config_path

    try:
        config_path(preset, folder="env")
    except (FileNotFoundError, ValueError):
        ls = _LOAD_SPEED.fullmatch(preset)
        if ls is None:
            raise ValueError(f"scenario {name!r}: {preset!r} is neither an env preset nor "
                             "<laden|empty|test>_<km/h>") from None
        kmh = float(ls["kmh"])
        if not 10.0 <= kmh <= 250.0:
            raise ValueError(f"scenario {name!r}: speed {kmh:g} km/h outside 10-250 km/h"
                             ) from None
        preset = LOAD_PRESETS[ls["load"]]
        options["speed"] = kmh / 3.6
    return preset, options


def make_policy(spec: str, control_period: float = 0.01) -> Any:
    """A controller name (``agents.controllers.CONTROLLERS``), ``reference`` or a model zip."""
    from agents.controllers import make_controller

    if spec == "reference":
        spec = str(REFERENCE_MODEL)
    if spec.endswith(".zip"):
        from agents.train import load_policy

        return load_policy(spec)
    return make_controller(spec, control_period=control_period)


def policy_name(spec: str) -> str:
    """Row label: the controller name, ``reference``, or the model file's stem."""
    if spec.endswith(".zip"):
        return "reference" if Path(spec).resolve() == REFERENCE_MODEL else Path(spec).stem
    return spec


def policy_env_overrides(spec: str) -> dict[str, Any]:
    """Env keyword arguments a policy needs: ``kbps`` runs on the ``active+passive`` mode,
    ``lqr`` reads the ``full`` (state) observation."""
    if spec == "kbps":
        return {"damper_mode": "active+passive"}
    if spec == "lqr":
        return {"observation": "full"}
    return {}


def _merge(a: Mapping[str, Any], b: Mapping[str, Any]) -> dict[str, Any]:
    from wagon_env.config import deep_merge

    return deep_merge(dict(a), dict(b))


def run_episode(env: Any, policy: Any, seed: int, options: Mapping[str, Any] | None = None
                ) -> dict[str, Any]:
    """One episode; per-step samples of the evaluation signals and the rewards."""
    from wagon_env.sim import layout as L
    from wagon_env.sim import outputs as O
    from wagon_env.sim import pindex as p

    obs, _ = env.reset(seed=seed, options=dict(options or {}))
    base = env.unwrapped
    semi = bool(base.sim.P[p.D_MODE] == p.DAMPER_SEMI)
    state, start = None, np.ones(1, dtype=bool)
    rec: dict[str, list[np.ndarray]] = {k: [] for k in ("acc", "ws_y", "Y", "yq", "F", "P")}
    rewards: list[float] = []
    reason = ""
    done = False
    while not done:
        action, state = policy.predict(obs, state=state, episode_start=start,
                                       deterministic=True)
        start = np.zeros(1, dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        rewards.append(reward)
        done = terminated or truncated
        reason = info["termination_reason"]
        if info["failure"]:
            break
        row = base.last_row
        x = base.sim.x
        rdy = row[O.O_RAIL_DY:O.O_RAIL_DY + 4]
        y = row[O.O_Y:O.O_Y + 4]
        q = row[O.O_Q:O.O_Q + 4]
        f = row[O.O_DAMP_F:O.O_DAMP_F + 6] if semi else x[L.D0:L.D0 + 6]
        rec["acc"].append(row[O.O_ACC_Y:O.O_ACC_Y + 2].copy())
        rec["ws_y"].append(0.5 * (rdy[0::2] + rdy[1::2]))
        rec["Y"].append(y.copy())
        rec["yq"].append(y * OUTWARD / np.maximum(q, 1.0))
        rec["F"].append(np.asarray(f, dtype=float).copy())
        rec["P"].append(np.abs(f * row[O.O_DAMP_V:O.O_DAMP_V + 6]))
    out: dict[str, Any] = {k: np.array(v).reshape(len(v), -1) for k, v in rec.items()}
    out["rewards"] = np.array(rewards)
    out["termination_reason"] = reason
    return out


def run_on_seeds(env: Any, policy: Any, options: Mapping[str, Any], track_seed: int,
                 episodes: int, env_seed: int = 0) -> list[dict[str, Any]]:
    """``episodes`` episodes with env seeds ``env_seed + i`` on the irregularity seeds
    ``track_seed + i`` (see :func:`run_episode`)."""
    return [run_episode(env, policy, env_seed + i, {**options, "track_seed": track_seed + i})
            for i in range(episodes)]


def target_score(m: Mapping[str, float], ref: Mapping[str, float]) -> float:
    """Mean of the two issue-7 target ratios against a reference (the passive wagon): rms
    carbody lateral acceleration and max leading-wheelset amplitude (lower is better)."""
    return 0.5 * (m["rms_carbody_lat_acc"] / ref["rms_carbody_lat_acc"]
                  + m["max_wheelset_lat_amp"] / ref["max_wheelset_lat_amp"])


def score_on_validation_seeds(candidates: Iterable[tuple[Any, Any]], scenario: str,
                              episodes: int, env_kwargs: Mapping[str, Any] | None = None
                              ) -> Iterator[tuple[Any, dict[str, float], float]]:
    """(key, metrics, :func:`target_score`) per ``(key, policy)`` candidate, each run on the
    validation seeds ``VALIDATION_SEED + i`` of ``scenario`` and scored against the passive
    wagon on the same seeds (the selection used by the passive sweep and the checkpoint
    choice, never the held-out seeds)."""
    import gymnasium

    import wagon_env  # noqa: F401
    from agents.controllers import PassivePolicy

    preset, options = parse_scenario(scenario)
    env = gymnasium.make("wagon_env/WagonDamping-v0", preset=preset, **(env_kwargs or {}))

    def run(policy: Any) -> dict[str, float]:
        return metrics(run_on_seeds(env, policy, options, VALIDATION_SEED, episodes))

    try:
        ref = run(PassivePolicy())
        for key, policy in candidates:
            m = run(policy)
            yield key, m, target_score(m, ref)
    finally:
        env.close()


def metrics(episodes: Sequence[Mapping[str, Any]]) -> dict[str, float]:
    """Pooled metrics (``METRICS``) of some episodes."""
    cat = {k: np.concatenate([e[k] for e in episodes]) for k in ("acc", "ws_y", "Y", "yq",
                                                                 "F", "P")}
    if len(cat["acc"]) == 0:
        return {m: float("nan") for m, _ in METRICS}
    sum_y = cat["Y"][:, 0::2] + cat["Y"][:, 1::2]
    return {
        "rms_carbody_lat_acc": float(np.sqrt(np.mean(cat["acc"] ** 2))),
        "max_carbody_lat_acc": float(np.max(np.abs(cat["acc"]))),
        "max_wheelset_lat_amp": float(np.max(np.abs(cat["ws_y"]))),
        "rms_wheelset_lat_amp": float(np.sqrt(np.mean(cat["ws_y"] ** 2))),
        "p99_Y": float(np.percentile(np.abs(cat["Y"]), 99)),
        "p99_sumY": float(np.percentile(np.abs(sum_y), 99)),
        "max_Y_over_Q": float(np.max(cat["yq"])),
        "rms_actuator_force": float(np.sqrt(np.mean(cat["F"] ** 2))),
        "mean_actuator_power": float(np.mean(cat["P"].sum(axis=1))),
        "critical_speed": float("nan"),
    }


def ramp_speeds(v_start_kmh: float = 160.0, v_stop_kmh: float = 50.0,
                step_kmh: float = 10.0) -> np.ndarray:
    """Down-ramp speeds [m/s] from ``v_start`` to ``v_stop`` km/h."""
    if not (0.0 < v_stop_kmh < v_start_kmh and step_kmh > 0.0):
        raise ValueError(f"ramp {v_start_kmh} -> {v_stop_kmh} km/h in {step_kmh} km/h steps: "
                         "need 0 < stop < start and a positive step")
    n = int(math.floor((v_start_kmh - v_stop_kmh) / step_kmh + 1e-9)) + 1
    return (v_start_kmh - step_kmh * np.arange(n)) / 3.6


def critical_speed(policy: Any, preset: str, options: Mapping[str, Any] | None = None, *,
                   env_kwargs: Mapping[str, Any] | None = None, step_kmh: float = 10.0,
                   hold: float = 6.0, v_start_kmh: float = 160.0, v_stop_kmh: float = 50.0,
                   kick: float = 0.006, seed: int = 0) -> dict[str, Any]:
    """Speed ramp with the controller in the loop (thesis ch. 5 method, coarse).

    Ideal tangent track with one lateral kick (``kick`` m) at the start, ``v_start`` first,
    then each lower speed for ``hold`` s from the last state. Per speed: amplitude (half peak
    to peak) of the leading wheelset's lateral displacement over the last third of the hold.
    The critical speed is the lowest speed whose oscillation survives
    (``SURVIVAL_AMPLITUDE``); NaN if none survives. A derailment stop counts as surviving
    and the ramp restarts from rest (with the kick) at the next speed.
    """
    import gymnasium

    import wagon_env  # noqa: F401
    from wagon_env.sim import outputs as O

    speeds = ramp_speeds(v_start_kmh, v_stop_kmh, step_kmh)
    over = {"randomise": {"track": ["tangent"], "speed": float(speeds[0])},
            "episode": {"duration": 3600.0, "distance": None},
            "disturbance": {"kind": "kick", "amplitude": [kick, kick], "random_sign": False,
                            "position": [15.0, 15.0]}}
    env = gymnasium.make("wagon_env/WagonDamping-v0", preset=preset,
                         **_merge(env_kwargs or {}, over))
    base = env.unwrapped
    opts = {k: v for k, v in dict(options or {}).items() if k != "track_seed"}
    n_hold = max(3, int(round(hold / base.control_period)))
    amps, stopped = [], []
    obs, fresh, state = None, True, None
    for v in speeds:
        if fresh:
            obs, _ = env.reset(seed=seed, options={**opts, "speed": float(v)})
            state, fresh = None, False
        else:
            base.set_speed(float(v))
        ys, stop = [], ""
        for k in range(n_hold):
            action, state = policy.predict(obs, state=state, episode_start=np.array([k == 0]),
                                           deterministic=True)
            obs, _, terminated, truncated, info = env.step(action)
            ys.append(float(base.last_row[O.O_WS_Y]))
            if terminated or truncated:
                stop = info["termination_reason"] or info["failure"] or "truncated"
                fresh = True
                break
        tail = np.array(ys[-max(2, n_hold // 3):])
        amps.append(float("inf") if stop else 0.5 * float(tail.max() - tail.min()))
        stopped.append(stop)
    env.close()
    amps_arr = np.array(amps)
    alive = amps_arr > SURVIVAL_AMPLITUDE
    v_crit = float(speeds[alive].min()) if alive.any() else float("nan")
    return {"speed": speeds, "amplitude": amps_arr, "stopped": stopped,
            "critical_speed": v_crit}


def evaluate(policies: Sequence[str], scenarios: Sequence[str], *, episodes: int = 2,
             seed: int = 0, env_kwargs: Mapping[str, Any] | None = None,
             ramp: Mapping[str, Any] | None = None, progress: bool = False
             ) -> list[dict[str, Any]]:
    """One result row (``COLUMNS``) per (policy, scenario); ``ramp``: keyword arguments of
    :func:`critical_speed` (``None``: no ramp, critical speed NaN). Rows carry the ramp
    arrays under ``"ramp"``."""
    import gymnasium
    from tqdm import tqdm

    import wagon_env  # noqa: F401  (registers the env ids)

    rows = []
    bar = tqdm(total=len(scenarios) * len(policies), desc="evaluate", unit="row",
               disable=not progress)
    for scenario in scenarios:
        preset, options = parse_scenario(scenario)
        for spec in policies:
            bar.set_postfix_str(f"{scenario} {policy_name(spec)}")
            kw = _merge(env_kwargs or {}, policy_env_overrides(spec))
            env = gymnasium.make("wagon_env/WagonDamping-v0", preset=preset, **kw)
            policy = make_policy(spec, control_period=env.unwrapped.control_period)
            eps = run_on_seeds(env, policy, options, HELD_OUT_SEED + seed, episodes, seed)
            env.close()
            row = {"policy": policy_name(spec), "scenario": scenario, **metrics(eps),
                   "mean_return": float(np.mean([e["rewards"].sum() for e in eps])),
                   "terminations": ";".join(e["termination_reason"] or "-" for e in eps)}
            if ramp is not None:
                res = critical_speed(policy, preset, options, env_kwargs=kw, seed=seed,
                                     **dict(ramp))
                row["critical_speed"] = res["critical_speed"]
                row["ramp"] = res
            rows.append(row)
            bar.update(1)
    bar.close()
    return rows


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.6g}"
    return str(v)


def write_results(rows: Sequence[Mapping[str, Any]], out: str | Path) -> list[Path]:
    """``evaluation.csv``, ``evaluation.md`` and one PNG per metric under ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wagon_env.io import atomic_savefig, atomic_write_text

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


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env evaluate``."""
    parser.add_argument("--policies", nargs="+", default=list(DEFAULT_POLICIES),
                        help="passive | kbps | viscous | viscous-best | skyhook | lqr | "
                        "reference | path/to/model.zip")
    parser.add_argument("--model", action="append", default=[],
                        help="trained model zip to add to the policies (repeatable)")
    parser.add_argument("--scenarios", nargs="+", default=list(DEFAULT_SCENARIOS))
    parser.add_argument("--episodes", type=int, default=3)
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
    from agents.controllers import CONTROLLERS

    for spec in [*args.policies, *args.model]:
        if spec not in (*CONTROLLERS, "reference") and not spec.endswith(".zip"):
            raise SystemExit(f"--policies: {spec!r} is not one of {', '.join(CONTROLLERS)}, "
                             "reference or a model .zip")
        if spec.endswith(".zip") and not Path(spec).exists():
            raise SystemExit(f"--policies: model {spec!r} does not exist")
        if spec == "reference" and not REFERENCE_MODEL.exists():
            raise SystemExit(f"--policies: the reference policy {REFERENCE_MODEL} is missing")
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
                    seed=args.seed, env_kwargs=kw, ramp=ramp, progress=not args.no_progress)
    for p in write_results(rows, args.out)[:2]:
        print(f"wrote {p}")
    return 0


def main(argv: list[str] | None = None) -> int:
    from wagon_env.cli import run_module

    return run_module("python -m agents.evaluate", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
