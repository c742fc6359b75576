"""Reward terms and derailment criteria of the damping env, for N wagons at once.

Reward = -(w_h hunting + w_a carbody_acc + w_f track_force + w_u effort + w_t termination),
each term dimensionless, sampled at the end of every control period:

- hunting: mean over the two wheelsets of (y / y_ref)^2, y the wheelset lateral position
  relative to the (irregular) track centre line, y_ref the flange clearance (7 mm, S1002 on
  1435 mm gauge): 1 = a wheelset sitting at flange contact.
- carbody_acc: mean over the floor points above the wheelsets of (a_y / a_ref)^2, a_ref the
  EN 14363 rms limit of the carbody lateral acceleration of freight wagons (1.3 m/s^2): the
  episode mean of the term is (rms / limit)^2.
- track_force: mean over the wheelsets of (sum Y / sum Y_lim)^2 with the Prud'homme limit
  sum Y_lim = alpha (10 kN + P / 3), P = 2 Q0 the static axle load (alpha = 0.85 for freight).
- effort: mean over the six dampers of (F_act / F_max)^2 ("force"), or of
  |F_act v| / (F_max v_ref) ("power"); F_act the actuator force (the lagged force state in
  active mode, the damper force in semi-active mode), F_max the actuator force limit.
- termination: the number of control steps left to the end of the episode on the step that
  terminates it (derailment criterion or numerical failure), else 0: stopping early never
  saves cost.
Each term except termination is clipped at ``term_clip`` so the reward stays bounded.

Derailment criteria (checked on the same samples): Y/Q of any wheel (Y outward positive)
above the limit (0.8, EN 14363) continuously over at least ``y_over_q_distance`` (2 m); a
wheel load Q below ``wheel_lift_fraction`` x Q0 over ``wheel_lift_distance``; a wheel lateral
offset from its rail beyond ``flange_climb_offset`` (flange climbing).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.vehicle import pindex as p

TERMS = ("hunting", "carbody_acc", "track_force", "effort", "termination")
REASONS = ("", "y_over_q", "wheel_lift", "flange_climb", "numerical")
NONE, Y_OVER_Q, WHEEL_LIFT, FLANGE_CLIMB, NUMERICAL = range(5)
OUTWARD = np.array([1.0, -1.0, 1.0, -1.0])  # Y outward positive: left wheels +y, right -y


class RewardModel:
    """Reward terms and termination criteria configured by a preset's ``reward`` and
    ``termination`` blocks."""

    def __init__(self, reward: Mapping[str, Any], termination: Mapping[str, Any]) -> None:
        self.weights = np.array([float(reward["weights"][k]) for k in TERMS])
        self.inv_h2 = 1.0 / float(reward["hunting_reference"]) ** 2
        self.inv_a2 = 1.0 / float(reward["carbody_acc_reference"]) ** 2
        self.alpha = float(reward["prudhomme_alpha"])
        self.power = reward["effort"] == "power"
        self.v_ref = float(reward["velocity_reference"])
        self.clip = float(reward["term_clip"])
        self.yq_limit = float(termination["y_over_q_limit"])
        self.yq_distance = float(termination["y_over_q_distance"])
        self.lift_fraction = float(termination["wheel_lift_fraction"])
        self.lift_distance = float(termination["wheel_lift_distance"])
        self.climb = float(termination["flange_climb_offset"])

    def episode_constants(self, P: np.ndarray) -> dict[str, np.ndarray]:
        """Per-wagon references that depend on the episode's parameters (N rows)."""
        from wagon_env.envs.observations import force_reference

        q0 = P[:, p.Q0]
        return {"inv_ylim": 1.0 / (self.alpha * (1.0e4 + 2.0 * q0 / 3.0)),
                "inv_fref": 1.0 / force_reference(P), "q_lift": self.lift_fraction * q0,
                "semi": P[:, p.D_MODE] == p.DAMPER_SEMI}

    def terms(self, rows: np.ndarray, x: np.ndarray, const: Mapping[str, np.ndarray]
              ) -> np.ndarray:
        """(N, 5) reward terms (termination column left 0), clipped at ``term_clip``."""
        n = rows.shape[0]
        t = np.zeros((n, 5))
        rdy = rows[:, O.O_RAIL_DY:O.O_RAIL_DY + 4]
        y_ws = 0.5 * (rdy[:, 0::2] + rdy[:, 1::2])
        t[:, 0] = 0.5 * (y_ws[:, 0] ** 2 + y_ws[:, 1] ** 2) * self.inv_h2
        acc = rows[:, O.O_ACC_Y:O.O_ACC_Y + 2]
        t[:, 1] = 0.5 * (acc[:, 0] ** 2 + acc[:, 1] ** 2) * self.inv_a2
        y = rows[:, O.O_Y:O.O_Y + 4]
        sy = (y[:, 0::2] + y[:, 1::2]) * const["inv_ylim"][:, None]
        t[:, 2] = 0.5 * (sy[:, 0] ** 2 + sy[:, 1] ** 2)
        f_act = np.where(const["semi"][:, None], rows[:, O.O_DAMP_F:O.O_DAMP_F + 6],
                         x[:, L.D0:L.D0 + 6]) * const["inv_fref"]
        if self.power:
            e = np.abs(f_act * rows[:, O.O_DAMP_V:O.O_DAMP_V + 6]) / self.v_ref
        else:
            e = f_act * f_act
        t[:, 3] = (e[:, 0] + e[:, 1] + e[:, 2] + e[:, 3] + e[:, 4] + e[:, 5]) / 6.0
        np.minimum(t[:, :4], self.clip, out=t[:, :4])
        return t

    def reward(self, terms: np.ndarray) -> np.ndarray:
        """(N,) reward = -(w_0 t_0 + ... + w_4 t_4), summed left to right (no BLAS, so a
        batch of N gives bit for bit the rewards of N single wagons)."""
        w = self.weights
        total = w[0] * terms[:, 0]
        for k in range(1, len(TERMS)):
            total = total + w[k] * terms[:, k]
        return -total

    def check(self, rows: np.ndarray, ds: np.ndarray, const: Mapping[str, np.ndarray],
              yq_count: np.ndarray, lift_count: np.ndarray) -> np.ndarray:
        """(N,) termination code (``REASONS`` index) of each wagon; ``yq_count`` and
        ``lift_count`` (N, 4) count the consecutive samples above the criteria (in place).

        A criterion that must hold over a distance D fires once the samples over the limit
        span D of travel: (count - 1) ds >= D, ds the distance run per control step.
        """
        q = rows[:, O.O_Q:O.O_Q + 4]
        yq = rows[:, O.O_Y:O.O_Y + 4] * OUTWARD / np.maximum(q, 1.0)
        over = yq > self.yq_limit
        yq_count[:] = np.where(over, yq_count + 1, 0)
        lift = q < const["q_lift"][:, None]
        lift_count[:] = np.where(lift, lift_count + 1, 0)
        span = ds[:, None] * 1.000001
        code = np.zeros(rows.shape[0], dtype=np.int64)
        climb = np.abs(rows[:, O.O_RAIL_DY:O.O_RAIL_DY + 4]).max(axis=1) > self.climb
        code[climb] = FLANGE_CLIMB
        lifted = ((lift_count > 0) & ((lift_count - 1) * span >= self.lift_distance)).any(axis=1)
        code[lifted] = WHEEL_LIFT
        nadal = ((yq_count > 0) & ((yq_count - 1) * span >= self.yq_distance)).any(axis=1)
        code[nadal] = Y_OVER_Q
        return code

    @staticmethod
    def diagnostics(rows: np.ndarray, P: np.ndarray) -> dict[str, np.ndarray]:
        """(N,) running-safety figures of the sample, for ``info``."""
        q = rows[:, O.O_Q:O.O_Q + 4]
        y = rows[:, O.O_Y:O.O_Y + 4]
        rdy = rows[:, O.O_RAIL_DY:O.O_RAIL_DY + 4]
        return {
            "y_over_q_max": (y * OUTWARD / np.maximum(q, 1.0)).max(axis=1),
            "sum_y_max": np.abs(y[:, 0::2] + y[:, 1::2]).max(axis=1),
            "q_min_ratio": q.min(axis=1) / P[:, p.Q0],
            "ws_y_max": np.abs(0.5 * (rdy[:, 0::2] + rdy[:, 1::2])).max(axis=1),
            "cb_acc_y_max": np.abs(rows[:, O.O_ACC_Y:O.O_ACC_Y + 2]).max(axis=1),
        }
