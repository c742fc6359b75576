"""The stability-versus-curving trade-off (issue 18 item 4): critical speed on tangent track
against curving wear, for the passive damper settings and the active policies.

    python -m agents.tradeoff            # (or wagon-env tradeoff) writes
                                         # docs/results/tradeoff.csv and tradeoff.png

Per policy (``policy`` column):

* critical speed [m/s]: the speed ramp with the controller in the loop on ideal tangent
  track (``agents.episodes.critical_speed``: laden Kbps, kick at the start speed, down in
  ``--ramp-step`` km/h steps held ``--ramp-hold`` s);
* curving wear: the mean T*gamma [Nm/m] of the leading outer wheel over the samples whose
  leading wheelset runs in the R400-R600 circular curves (zone ``small_radius``) of the
  ``route_small_radius`` route (R450, 130 mm cant, QN2) at its route speed 80 km/h, laden,
  irregularity seeds ``VALIDATION_SEED + i`` (``--episodes``); also the mean guiding force.

Passive settings: no supplementary dampers (``passive``), the Kbps test dampers
(``kbps``: the passive viscous dampers in parallel, zero action) and the viscous grid of
the passive sweep (``agents.passive_sweep.C_LATERAL`` x ``C_YAW``, realised by the actuators,
``viscous_cl<kN s/m>_cy<kN s/m>``); ``--coarse`` takes the sweep's first, middle and last
coefficients. Active policies: ``lqr`` and ``reference`` (the RL policy, trained on tangent
QN2 track only, not on routes).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from tqdm import tqdm

from agents.controllers import ViscousPolicy
from agents.episodes import critical_speed
from agents.evaluate import make_policy, policy_env_overrides
from agents.metrics import zone_metrics
from agents.passive_sweep import C_LATERAL, C_YAW
from agents.scenarios import VALIDATION_SEED
from agents.zones import run_zone_episode
from wagon_env.cli import run_module
from wagon_env.config import deep_merge
from wagon_env.envs import ENV_ID
from wagon_env.io import atomic_savefig, atomic_write_text

CURVE_PRESET = "route_small_radius"
CURVE_ZONE = "small_radius"  # R400-R600
RAMP_PRESET = "laden_120"
ACTIVE = ("lqr", "reference")
COLUMNS = ("policy", "kind", "c_lateral", "c_yaw", "critical_speed_kmh", "stable_over_ramp",
           "mean_Tgamma_Nm_m",
           "min_episode_Tgamma_Nm_m", "max_episode_Tgamma_Nm_m", "std_Tgamma_Nm_m",
           "mean_guiding_force_kN", "curve_samples", "curve_stops")


def settings(coarse: bool) -> list[tuple[str, str, float, float]]:
    """(policy name, spec, c_lateral, c_yaw): spec a controller name or ``viscous``."""
    def pick(values: Sequence[float]) -> Sequence[float]:
        return (values[0], values[len(values) // 2], values[-1]) if coarse else values

    out = [("passive", "passive", 0.0, 0.0), ("kbps", "kbps", np.nan, np.nan)]
    for cl in pick(C_LATERAL):
        for cy in pick(C_YAW):
            if cl == 0.0 and cy == 0.0:
                continue  # = passive
            out.append((f"viscous_cl{cl / 1e3:g}_cy{cy / 1e3:g}", "viscous", cl, cy))
    return out


def measure(spec: str, cl: float = 0.0, cy: float = 0.0, *, episodes: int = 1,
            ramp: dict[str, float] | None = None, curve_distance: float = 620.0
            ) -> dict[str, Any]:
    """Critical speed and R400-R600 curving wear of one policy (see the module doc)."""
    kw = {} if spec == "viscous" else policy_env_overrides(spec)
    env = gymnasium.make(ENV_ID, preset=CURVE_PRESET, **deep_merge(
        kw, {"episode": {"distance": curve_distance}}))  # to the end of the R450 curve
    policy = (ViscousPolicy(cl, cy) if spec == "viscous" else
              make_policy(spec, control_period=env.unwrapped.control_period))
    res = critical_speed(policy, RAMP_PRESET, env_kwargs=kw, **(ramp or {}))
    eps = [run_zone_episode(env, policy, i, {"load_case": "kbps_laden",
                                             "track_seed": VALIDATION_SEED + i})
           for i in range(episodes)]
    env.close()
    zm = zone_metrics(eps, CURVE_ZONE)
    per_ep = [zone_metrics([e], CURVE_ZONE)["mean_Tgamma"] for e in eps]
    in_curve = [np.asarray(e["zone"]) == CURVE_ZONE for e in eps]
    stops = sum(int(not m.any()) for m in in_curve)
    cat = np.concatenate([np.asarray(e["wear_lead_outer"])[m] for e, m in zip(eps, in_curve)])
    guiding = np.concatenate([np.asarray(e["guiding_force"])[m] for e, m in zip(eps, in_curve)])
    # NaN: no oscillation survived at any ramp speed, the critical speed is above the start
    stable = bool(np.isnan(res["critical_speed"]))
    return {"critical_speed_kmh": res["critical_speed"] * 3.6, "stable_over_ramp": stable,
            "ramp_start_kmh": float(res["speed"][0]) * 3.6,
            "mean_Tgamma_Nm_m": zm["mean_Tgamma"],
            "min_episode_Tgamma_Nm_m": float(np.nanmin(per_ep)),
            "max_episode_Tgamma_Nm_m": float(np.nanmax(per_ep)),
            "std_Tgamma_Nm_m": float(np.std(cat)) if cat.size else float("nan"),
            "mean_guiding_force_kN": float(np.mean(guiding)) * 1e-3 if cat.size
            else float("nan"),
            "curve_samples": int(zm["zone_samples"]), "curve_stops": stops,
            "per_episode_Tgamma": per_ep, "ramp": res}


def tradeoff(coarse: bool = True, active: Sequence[str] = ACTIVE, *, episodes: int = 1,
             ramp: dict[str, float] | None = None, progress: bool = True
             ) -> list[dict[str, Any]]:
    """One row (``COLUMNS``) per passive setting and active policy."""
    todo = [(*s, "passive") for s in settings(coarse)]
    todo += [(name, name, np.nan, np.nan, "active") for name in active]
    rows = []
    for name, spec, cl, cy, kind in tqdm(todo, desc="trade-off", unit="policy",
                                         disable=not progress):
        m = measure(spec, cl, cy, episodes=episodes, ramp=ramp)
        rows.append({"policy": name, "kind": kind, "c_lateral": cl, "c_yaw": cy, **m})
    return rows


def _fmt(v: Any) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def write(rows: Sequence[dict[str, Any]], out: str | Path, note: str) -> list[Path]:
    """``tradeoff.csv`` and ``tradeoff.png`` under ``out`` (atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lines = [f"# {note}", ",".join(COLUMNS)]
    lines += [",".join(_fmt(r[c]) for c in COLUMNS) for r in rows]
    paths = [atomic_write_text(out / "tradeoff.csv", "\n".join(lines) + "\n")]
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    for kind, marker, color in (("passive", "o", "tab:blue"), ("active", "*", "tab:red")):
        sel = [r for r in rows if r["kind"] == kind]
        if not sel:
            continue
        x = np.array([r["mean_Tgamma_Nm_m"] for r in sel])
        # stable over the whole ramp: drawn at the ramp's start speed with an up arrow
        y = np.array([r["ramp_start_kmh"] if r["stable_over_ramp"] else r["critical_speed_kmh"]
                      for r in sel])
        up = np.array([r["stable_over_ramp"] for r in sel])
        if up.any():
            ax.plot(x[up], y[up] + 4.0, "^", color=color, ms=7,
                    label=f"{kind}: stable over the whole ramp (critical speed above)")
        err = np.array([[xi - r["min_episode_Tgamma_Nm_m"], r["max_episode_Tgamma_Nm_m"] - xi]
                        for r, xi in zip(sel, x)]).T
        ax.errorbar(x, y, xerr=err, fmt=marker, color=color, ms=8 if kind == "active" else 5,
                    capsize=2, label=kind)
        for r, xi, yi in zip(sel, x, y):
            ax.annotate(r["policy"].replace("viscous_", "") + (" (>)" if r["stable_over_ramp"]
                                                                else ""), (xi, yi), fontsize=6,
                        xytext=(3, 3), textcoords="offset points")
    # passive front: settings no other passive setting beats on both axes
    pas = [r for r in rows if r["kind"] == "passive" and np.isfinite(r["critical_speed_kmh"])
           and not r["stable_over_ramp"]]
    front = [r for r in pas if not any(
        o["critical_speed_kmh"] >= r["critical_speed_kmh"]
        and o["mean_Tgamma_Nm_m"] <= r["mean_Tgamma_Nm_m"] and o is not r
        and (o["critical_speed_kmh"] > r["critical_speed_kmh"]
             or o["mean_Tgamma_Nm_m"] < r["mean_Tgamma_Nm_m"]) for o in pas)]
    front.sort(key=lambda r: r["mean_Tgamma_Nm_m"])
    if len(front) > 1:
        ax.plot([r["mean_Tgamma_Nm_m"] for r in front],
                [r["critical_speed_kmh"] for r in front], "--", color="tab:blue", lw=0.8,
                label="passive front")
    ax.set_xlabel("mean T*gamma, leading outer wheel, R400-R600 curves [Nm/m]")
    ax.set_ylabel("critical speed, tangent track [km/h]")
    ax.set_title("stability vs curving wear (laden Kbps); better: up and left\n"
                 "x bars: range of the per-episode means (irregularity seeds); y: ramp step",
                 fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.text(0.01, 0.005, note, fontsize=5)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    paths.append(atomic_savefig(fig, out / "tradeoff.png", dpi=110))
    plt.close(fig)
    return paths


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env tradeoff``."""
    parser.add_argument("--full", action="store_true",
                        help="the whole sweep grid (default: --coarse, 3 x 3 coefficients)")
    parser.add_argument("--active", nargs="*", default=list(ACTIVE),
                        help="active policies (controller names, reference or a model zip)")
    parser.add_argument("--episodes", type=int, default=2, help="curving episodes per policy")
    parser.add_argument("--ramp-step", type=float, default=10.0, help="km/h")
    parser.add_argument("--ramp-hold", type=float, default=6.0, help="s per speed")
    parser.add_argument("--ramp-start", type=float, default=160.0, help="km/h")
    parser.add_argument("--ramp-stop", type=float, default=50.0, help="km/h")
    parser.add_argument("--out", default="docs/results")
    parser.add_argument("--no-progress", action="store_true")


def run(args: argparse.Namespace) -> int:
    """``wagon-env tradeoff``."""
    if args.episodes < 1:
        raise SystemExit(f"--episodes = {args.episodes}: must be >= 1")
    ramp = {"step_kmh": args.ramp_step, "hold": args.ramp_hold,
            "v_start_kmh": args.ramp_start, "v_stop_kmh": args.ramp_stop}
    rows = tradeoff(not args.full, args.active, episodes=args.episodes, ramp=ramp,
                    progress=not args.no_progress)
    note = (f"python -m agents.tradeoff {'--full' if args.full else '(coarse grid)'}: ramp "
            f"{args.ramp_start:g}->{args.ramp_stop:g} km/h in {args.ramp_step:g} km/h steps "
            f"held {args.ramp_hold:g} s; curving: {CURVE_PRESET} R450 laden 80 km/h, "
            f"{args.episodes} QN2 seed(s) from {VALIDATION_SEED}")
    for p in write(rows, args.out, note):
        print(f"wrote {p}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.tradeoff", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
