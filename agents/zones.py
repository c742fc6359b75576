"""EN 14363-style evaluation zones on routes (issue 18 item 3): which zone each control step's
leading wheelset runs in, the episode runner that records the zone's quantities, and the
zone table per (policy, load, zone).

Zones (``wagon_env.track.routes.CURVE_ZONES``): ``tangent``, ``large_radius`` (R >= 600 m),
``small_radius`` (400-600 m), ``very_small_radius`` (250-400 m); transitions are
``transition`` and count in no zone. A zone scenario (load, zone) runs both route presets
(``ROUTE_PRESETS``, ``configs/env/route_*.yaml``) with the load case fixed; the zone metrics
(``agents.metrics.zone_metrics``) pool the samples of the zone.

    python -m agents.zones     # (or wagon-env zones) writes docs/results/zones.csv
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from tqdm import tqdm

from agents.evaluate import make_policy, policy_env_overrides, policy_name
from agents.metrics import ZONE_METRICS, zone_metrics
from agents.scenarios import HELD_OUT_SEED
from wagon_env.cli import run_module
from wagon_env.envs import ENV_ID
from wagon_env.io import atomic_write_text
from wagon_env.sim import outputs as O
from wagon_env.track.routes import section_zones
from wagon_env.vehicle import pindex as p

ZONES = ("tangent", "large_radius", "small_radius", "very_small_radius")
LOADS = {"laden": "kbps_laden", "empty": "kbps_empty"}
#: the route presets a zone scenario pools; together they cover the zones
#: (route_mainline: tangents, R1200 / R600 / R2500 large; route_small_radius: R450 small,
#: R300 very small)
ROUTE_PRESETS = ("route_mainline", "route_small_radius")
#: per-step records of :func:`run_zone_episode`
ZONE_RECORDS = ("zone", "guiding_force", "sum_y_lead", "y_over_q", "acc", "wear_lead_outer")


def leading_zones(track: Any, distance: np.ndarray, a: float) -> np.ndarray:
    """Zone name (object array) of the leading wheelset (at s + a) for carbody positions
    ``distance`` [m] on a built track."""
    return section_zones(track.spec["sections"], np.asarray(distance) + a, track.spec["s0"])


def run_zone_episode(env: Any, policy: Any, seed: int,
                     options: Mapping[str, Any] | None = None) -> dict[str, np.ndarray]:
    """One episode on a route; per control step: the leading wheelset's zone, the guiding
    force [N], sum Y of the leading wheelset [N] (outward +), the largest Y/Q of the four
    wheels (outward +), the largest |carbody floor lateral acceleration| [m/s^2] and the
    leading outer wheel's T*gamma [N] (``info`` of the env, ``envs/curving_info.py``); and
    the episode's ``termination_reason`` ("" when it ran to its end)."""
    obs, _ = env.reset(seed=seed, options=dict(options or {}))
    base = env.unwrapped
    a = float(base.sim.P[p.A])
    rec: dict[str, list[Any]] = {k: [] for k in ZONE_RECORDS}
    state, done, k = None, False, 0
    while not done:
        action, state = policy.predict(obs, state=state, episode_start=np.array([k == 0]),
                                       deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        k += 1
        done = terminated or truncated
        if info["failure"]:
            break
        row = base.last_row
        rec["zone"].append(info["distance"])
        rec["guiding_force"].append(info["guiding_force"])
        rec["sum_y_lead"].append(info["sum_y_lead"])
        rec["y_over_q"].append(float(np.max(O.y_over_q(row))))
        rec["acc"].append(float(np.max(np.abs(row[O.S_ACC_Y]))))
        rec["wear_lead_outer"].append(info["wear_lead_outer"])
    out: dict[str, Any] = {key: np.array(v, dtype=float) for key, v in rec.items()}
    out["zone"] = leading_zones(base.sim.track, out["zone"], a)
    out["termination_reason"] = info["termination_reason"] or info["failure"]
    return out


def evaluate_zones(policies: Sequence[str], *, episodes: int = 1, seed: int = 0,
                   progress: bool = False) -> list[dict[str, Any]]:
    """One row per (policy, load, zone): ``agents.metrics.zone_metrics`` pooled over the
    zone scenarios of that load (both route presets), on the held-out irregularity seeds
    ``HELD_OUT_SEED + seed + i``."""
    rows = []
    bar = tqdm(total=len(policies) * len(LOADS), desc="zones", unit="row",
               disable=not progress)
    for spec in policies:
        for load, case in LOADS.items():
            eps = []
            for preset in ROUTE_PRESETS:
                env = gymnasium.make(ENV_ID, preset=preset, **policy_env_overrides(spec))
                policy = make_policy(spec, control_period=env.unwrapped.control_period)
                eps += [run_zone_episode(env, policy, seed + i,
                                         {"load_case": case,
                                          "track_seed": HELD_OUT_SEED + seed + i})
                        for i in range(episodes)]
                env.close()
            stops = ";".join(e["termination_reason"] or "-" for e in eps)
            for zone in ZONES:
                rows.append({"policy": policy_name(spec), "load": load, "zone": zone,
                             **zone_metrics(eps, zone), "terminations": stops})
            bar.update(1)
    bar.close()
    return rows


def write_zones(rows: Sequence[Mapping[str, Any]], path: str | Path) -> Path:
    """The zone table as CSV (edge units: kN, m/s^2, Nm/m), atomically."""
    scale = {"N": (1e-3, "kN")}
    head = ["policy", "load", "zone"]
    for m, unit in ZONE_METRICS:
        f, u = scale.get(unit, (1.0, unit))
        suffix = "Nm_m" if m == "mean_Tgamma" else u.replace("/", "_")
        head.append(m if unit == "-" else f"{m}_{suffix}")
    head.append("terminations")  # per episode (mainline, small radius): reason or -
    lines = [",".join(head)]
    for r in rows:
        vals = [str(r["policy"]), str(r["load"]), str(r["zone"])]
        for m, unit in ZONE_METRICS:
            f = 1.0 if m == "mean_Tgamma" else scale.get(unit, (1.0, unit))[0]
            vals.append(f"{r[m] * f:.6g}")
        vals.append(str(r["terminations"]))
        lines.append(",".join(vals))
    return atomic_write_text(Path(path), "\n".join(lines) + "\n")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env zones``."""
    parser.add_argument("--policies", nargs="+", default=["passive", "kbps", "lqr", "reference"])
    parser.add_argument("--episodes", type=int, default=1, help="episodes per route preset")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="docs/results", help="folder for zones.csv")
    parser.add_argument("--no-progress", action="store_true")


def run(args: argparse.Namespace) -> int:
    """``wagon-env zones``."""
    if args.episodes < 1:
        raise SystemExit(f"--episodes = {args.episodes}: must be >= 1")
    rows = evaluate_zones(args.policies, episodes=args.episodes, seed=args.seed,
                          progress=not args.no_progress)
    print(f"wrote {write_zones(rows, Path(args.out) / 'zones.csv')}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.zones", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
