"""The speed ramp of thesis ch. 5 with a controller in the loop, on the damping env.

:func:`controlled_ramp` runs any policy with the ``predict`` convention (``agents.policies``:
``predict(obs, state=, episode_start=, deterministic=) -> (action, state)``) on ideal
tangent track with one lateral kick at the start speed, then down in steps, each held from
the last state; the critical speed is the lowest speed at which the leading-wheelset
oscillation survives (amplitude above ``SURVIVAL_AMPLITUDE``). The evaluation
(``agents.tasks.RampTask``) and the policy scan (``analysis/scan.py``) run it with the policy
they are given; this module knows no policy.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import gymnasium
import numpy as np

from wagon_env.config import deep_merge
from wagon_env.envs import ENV_ID
from wagon_env.sim import outputs as O
from wagon_env.units import KMH_PER_M_S

#: oscillation amplitude of the leading wheelset that counts as surviving on a ramp [m]
SURVIVAL_AMPLITUDE = 5.0e-4


def ramp_speeds(v_start_kmh: float = 160.0, v_stop_kmh: float = 50.0,
                step_kmh: float = 10.0) -> np.ndarray:
    """Down-ramp speeds [m/s] from ``v_start`` to ``v_stop`` km/h."""
    if not (0.0 < v_stop_kmh < v_start_kmh and step_kmh > 0.0):
        raise ValueError(f"ramp {v_start_kmh} -> {v_stop_kmh} km/h in {step_kmh} km/h steps: "
                         "need 0 < stop < start and a positive step")
    n = int(math.floor((v_start_kmh - v_stop_kmh) / step_kmh + 1e-9)) + 1
    return (v_start_kmh - step_kmh * np.arange(n)) / KMH_PER_M_S


def controlled_ramp(policy: Any, preset: str, options: Mapping[str, Any] | None = None, *,
                   env_kwargs: Mapping[str, Any] | None = None, step_kmh: float = 10.0,
                   hold: float = 6.0, v_start_kmh: float = 220.0, v_stop_kmh: float = 50.0,
                   kick: float = 0.006, seed: int = 0,
                   check: Callable[[Any, Any], None] | None = None,
                   speeds_kmh: Sequence[float] | None = None,
                   restart: bool = False) -> dict[str, Any]:
    """Speed ramp with the controller in the loop (thesis ch. 5 method, coarse).

    Ideal tangent track with one lateral kick (``kick`` m) at the start, ``v_start`` first,
    then each lower speed for ``hold`` s from the last state. Per speed: amplitude (half peak
    to peak) of the leading wheelset's lateral displacement over the last third of the hold.
    The critical speed is the lowest speed whose oscillation survives
    (``SURVIVAL_AMPLITUDE``); NaN if none survives. A derailment stop counts as surviving
    and the ramp restarts from rest (with the kick) at the next speed. ``check(policy, env)``
    runs once the env is made (the caller's check that a trained policy can read it, e.g.
    ``agents.model_layout.check_policy_env``). ``speeds_kmh`` replaces the ramp's speeds by
    these, in this order; ``restart`` runs every speed from rest with the kick (fixed-speed
    runs, no state carried from the speed before).
    """
    if speeds_kmh is None:
        speeds = ramp_speeds(v_start_kmh, v_stop_kmh, step_kmh)
    else:
        speeds = np.asarray(speeds_kmh, dtype=float) / KMH_PER_M_S
        if speeds.size == 0 or not np.all((speeds > 0.0) & np.isfinite(speeds)):
            raise ValueError(f"speeds_kmh = {list(speeds_kmh)}: need one or more positive "
                             "speeds")
    over = {"randomise": {"track": ["tangent"], "speed": float(speeds[0])},
            "episode": {"duration": 3600.0, "distance": None},
            "disturbance": {"kind": "kick", "amplitude": [kick, kick], "random_sign": False,
                            "position": [15.0, 15.0]}}
    env = gymnasium.make(ENV_ID, preset=preset, **deep_merge(dict(env_kwargs or {}), over))
    if check is not None:
        check(policy, env)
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
        fresh = fresh or restart
    env.close()
    amps_arr = np.array(amps)
    alive = amps_arr > SURVIVAL_AMPLITUDE
    v_crit = float(speeds[alive].min()) if alive.any() else float("nan")
    return {"speed": speeds, "amplitude": amps_arr, "stopped": stopped,
            "critical_speed": v_crit}
