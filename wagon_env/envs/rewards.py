"""Reward terms and derailment criteria of the damping env, for N wagons at once.

Reward = -(w_h hunting + w_a carbody_acc + w_f track_force + w_u effort + w_t termination),
each term dimensionless, sampled at the end of every control period. Each term is declared
once in ``REWARD_TERMS`` (function, normalising reference, default weight, the settings it
reads): the reward, the ``info["reward_<term>"]`` keys, the preset defaults and their
validation (``envs/presets.py``) and the table in docs/model/env.md derive from it.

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

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from wagon_env.envs.observations import force_reference
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.vehicle import pindex as p

REASONS = ("", "y_over_q", "wheel_lift", "flange_climb", "numerical")
NONE, Y_OVER_Q, WHEEL_LIFT, FLANGE_CLIMB, NUMERICAL = range(len(REASONS))
#: running-safety figures of every sample (``RewardModel.diagnostics``), in ``info``
DIAGNOSTICS = ("y_over_q_max", "sum_y_max", "q_min_ratio", "ws_y_max", "cb_acc_y_max")

TermFunction = Callable[[np.ndarray, np.ndarray, Mapping[str, np.ndarray], Mapping[str, Any]],
                        np.ndarray]


@dataclass(frozen=True)
class Setting:
    """A key of the preset's ``reward`` block: default and allowed range (or choices)."""

    key: str
    default: Any
    low: float = 0.0
    high: float = 0.0
    unit: str = "-"
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class RewardTerm:
    """One reward term: ``compute(rows, x, const, reward) -> (N,)`` dimensionless (``None``:
    set by the env, the termination term), its normalising reference in words, its default
    weight and the ``reward`` settings it reads."""

    name: str
    weight: float
    definition: str
    reference: str
    compute: TermFunction | None
    settings: tuple[Setting, ...] = ()


def _row_mean(a: np.ndarray) -> np.ndarray:
    """Mean over the columns, summed left to right (no BLAS: bit for bit the same for one
    wagon and for a batch)."""
    total = a[:, 0]
    for k in range(1, a.shape[1]):
        total = total + a[:, k]
    return total / a.shape[1]


def _hunting(rows: np.ndarray, x: np.ndarray, const: Mapping[str, np.ndarray],
             reward: Mapping[str, Any]) -> np.ndarray:
    return _row_mean(O.wheelset_lateral(rows) ** 2) * (1.0 / reward["hunting_reference"] ** 2)


def _carbody_acc(rows: np.ndarray, x: np.ndarray, const: Mapping[str, np.ndarray],
                 reward: Mapping[str, Any]) -> np.ndarray:
    return _row_mean(rows[:, O.S_ACC_Y] ** 2) * (1.0 / reward["carbody_acc_reference"] ** 2)


def _track_force(rows: np.ndarray, x: np.ndarray, const: Mapping[str, np.ndarray],
                 reward: Mapping[str, Any]) -> np.ndarray:
    return _row_mean((O.sum_y(rows) * const["inv_ylim"][:, None]) ** 2)


def _effort(rows: np.ndarray, x: np.ndarray, const: Mapping[str, np.ndarray],
            reward: Mapping[str, Any]) -> np.ndarray:
    f_act = np.where(const["semi"][:, None], rows[:, O.S_DAMP_F],
                     x[:, L.D0:L.D0 + L.N_DAMPER]) * const["inv_fref"]
    if reward["effort"] == "power":
        e = np.abs(f_act * rows[:, O.S_DAMP_V]) / reward["velocity_reference"]
    else:
        e = f_act * f_act
    return _row_mean(e)


#: the reward terms, in the order of the reward sum and of ``info["reward_<term>"]``
REWARD_TERMS: tuple[RewardTerm, ...] = (
    RewardTerm("hunting", 1.0, "mean over wheelsets of (y_ws / y_ref)^2, y_ws the wheelset "
               "lateral position relative to the irregular track centre line",
               "y_ref = 7 mm, flange clearance of S1002 on 1435 mm", _hunting,
               (Setting("hunting_reference", 0.007, 1e-4, 0.05, "m"),)),
    RewardTerm("carbody_acc", 1.0, "mean over the two floor points of (a_y / a_ref)^2",
               "a_ref = 1.3 m/s^2, EN 14363 rms limit for freight (the episode mean of the "
               "term is (rms / limit)^2)", _carbody_acc,
               (Setting("carbody_acc_reference", 1.3, 0.01, 20.0, "m/s^2"),)),
    RewardTerm("track_force", 1.0, "mean over wheelsets of (sum Y / sum Y_lim)^2",
               "Prud'homme: sum Y_lim = alpha (10 kN + P/3), P = 2 Q0 static axle load, "
               "alpha = 0.85 (EN 14363, freight)", _track_force,
               (Setting("prudhomme_alpha", 0.85, 0.1, 2.0, "-"),)),
    RewardTerm("effort", 0.1, "`force`: mean over dampers of (F_act / F_max)^2; `power`: "
               "mean of abs(F_act v) / (F_max v_ref)",
               "F_max the actuator force limit, v_ref = 0.1 m/s; F_act: actuator force state "
               "(active) or damper force (semi-active)", _effort,
               (Setting("effort", "force", choices=("force", "power")),
                Setting("velocity_reference", 0.1, 1e-3, 10.0, "m/s"))),
    RewardTerm("termination", 1.0, "1 + control steps left, on the step that terminates "
               "(set by the env)", "stopping early never pays", None),
)
#: settings of the reward block that belong to no single term
COMMON_SETTINGS = (Setting("term_clip", 100.0, 1.0, 1.0e6, "-"),)
WEIGHT_RANGE = (0.0, 1.0e6)
TERMS = tuple(t.name for t in REWARD_TERMS)
TERM_INDEX = {name: k for k, name in enumerate(TERMS)}
INFO_TERMS = tuple(f"reward_{t}" for t in TERMS)


def reward_settings() -> tuple[Setting, ...]:
    """Every key of the ``reward`` block except ``weights``, in order."""
    return (*(s for t in REWARD_TERMS for s in t.settings), *COMMON_SETTINGS)


def reward_defaults() -> dict[str, Any]:
    """The preset's default ``reward`` block, from the term declarations."""
    return {"weights": {t.name: t.weight for t in REWARD_TERMS},
            **{s.key: s.default for s in reward_settings()}}


def terms_table() -> str:
    """Markdown table of the reward terms (docs/model/env.md holds a copy, tested)."""
    lines = ["| term | definition | normalising reference | default weight | settings |",
             "|---|---|---|---|---|"]
    for t in REWARD_TERMS:
        sets = ", ".join(f"`{s.key}`" for s in t.settings) or "-"
        lines.append(f"| {t.name} | {t.definition} | {t.reference} | {t.weight:g} | {sets} |")
    return "\n".join(lines)


class RewardModel:
    """Reward terms and termination criteria configured by a preset's ``reward`` and
    ``termination`` blocks."""

    def __init__(self, reward: Mapping[str, Any], termination: Mapping[str, Any]) -> None:
        self.settings = dict(reward)
        self.weights = np.array([float(reward["weights"][k]) for k in TERMS])
        self.alpha = float(reward["prudhomme_alpha"])
        self.clip = float(reward["term_clip"])
        self._computed = [(k, t.compute) for k, t in enumerate(REWARD_TERMS)
                          if t.compute is not None]
        self._clipped = np.array([k for k, _ in self._computed])
        self.yq_limit = float(termination["y_over_q_limit"])
        self.yq_distance = float(termination["y_over_q_distance"])
        self.lift_fraction = float(termination["wheel_lift_fraction"])
        self.lift_distance = float(termination["wheel_lift_distance"])
        self.climb = float(termination["flange_climb_offset"])

    def episode_constants(self, P: np.ndarray) -> dict[str, np.ndarray]:
        """Per-wagon references that depend on the episode's parameters (N rows)."""
        q0 = P[:, p.Q0]
        return {"inv_ylim": 1.0 / (self.alpha * (1.0e4 + 2.0 * q0 / 3.0)),
                "inv_fref": 1.0 / force_reference(P), "q_lift": self.lift_fraction * q0,
                "semi": P[:, p.D_MODE] == p.DAMPER_SEMI}

    def terms(self, rows: np.ndarray, x: np.ndarray, const: Mapping[str, np.ndarray]
              ) -> np.ndarray:
        """(N, len(TERMS)) reward terms (the env sets the termination column), clipped at
        ``term_clip``."""
        t = np.zeros((rows.shape[0], len(TERMS)))
        for k, compute in self._computed:
            t[:, k] = compute(rows, x, const, self.settings)
        t[:, self._clipped] = np.minimum(t[:, self._clipped], self.clip)
        return t

    def reward(self, terms: np.ndarray) -> np.ndarray:
        """(N,) reward = -(w_0 t_0 + ... + w_n t_n), summed left to right (no BLAS, so a
        batch of N gives bit for bit the rewards of N single wagons)."""
        w = self.weights
        total = w[0] * terms[:, 0]
        for k in range(1, len(TERMS)):
            total = total + w[k] * terms[:, k]
        return -total

    def check(self, rows: np.ndarray, ds: np.ndarray, const: Mapping[str, np.ndarray],
              yq_count: np.ndarray, lift_count: np.ndarray) -> np.ndarray:
        """(N,) termination code (``REASONS`` index) of each wagon; ``yq_count`` and
        ``lift_count`` (N, N_WHEEL) count the consecutive samples above the criteria (in
        place).

        A criterion that must hold over a distance D fires once the samples over the limit
        span D of travel: (count - 1) ds >= D, ds the distance run per control step.
        """
        q = rows[:, O.S_Q]
        over = O.y_over_q(rows) > self.yq_limit
        yq_count[:] = np.where(over, yq_count + 1, 0)
        lift = q < const["q_lift"][:, None]
        lift_count[:] = np.where(lift, lift_count + 1, 0)
        span = ds[:, None] * 1.000001
        code = np.zeros(rows.shape[0], dtype=np.int64)
        climb = np.abs(rows[:, O.S_RAIL_DY]).max(axis=1) > self.climb
        code[climb] = FLANGE_CLIMB
        lifted = ((lift_count > 0) & ((lift_count - 1) * span >= self.lift_distance)).any(axis=1)
        code[lifted] = WHEEL_LIFT
        nadal = ((yq_count > 0) & ((yq_count - 1) * span >= self.yq_distance)).any(axis=1)
        code[nadal] = Y_OVER_Q
        return code

    @staticmethod
    def diagnostics(rows: np.ndarray, P: np.ndarray) -> dict[str, np.ndarray]:
        """(N,) running-safety figures of the sample (``DIAGNOSTICS``), for ``info``."""
        return {
            "y_over_q_max": O.y_over_q(rows).max(axis=1),
            "sum_y_max": np.abs(O.sum_y(rows)).max(axis=1),
            "q_min_ratio": rows[:, O.S_Q].min(axis=1) / P[:, p.Q0],
            "ws_y_max": np.abs(O.wheelset_lateral(rows)).max(axis=1),
            "cb_acc_y_max": np.abs(rows[:, O.S_ACC_Y]).max(axis=1),
        }
