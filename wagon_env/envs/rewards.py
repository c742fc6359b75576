"""Reward terms and derailment criteria of the damping env: njit functions of one wagon's
output sample (the fused control step, ``envs/fused.py``, calls them per wagon).

Reward = -(w_h hunting + w_a carbody_acc + w_f track_force + w_u effort + w_w wear
+ w_t termination),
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
- wear: sum over the four wheels of T*gamma / T*gamma_ref, T*gamma the wear number (contact
  energy dissipated per metre run, Eq. 80 over the speed) and T*gamma_ref =
  ``sim.curving.WEAR_REFERENCE`` (103.1 Nm/m, the leading outer wheel in the thesis' R400
  quasi-static case): linear, since wear grows with the dissipated energy. Weight 0 by
  default (tangent presets), on in the route presets.
- termination: the number of control steps left to the end of the episode on the step that
  terminates it (derailment criterion or numerical failure), else 0: stopping early never
  saves cost.
Each term except termination is clipped at ``term_clip`` so the reward stays bounded.

Derailment criteria (checked on the same samples), each declared once in ``TERMINATIONS``
(reason, criterion, the ``termination`` settings it reads, its njit check): Y/Q of any wheel
(Y outward positive) above the limit (0.8, EN 14363) continuously over at least
``y_over_q_distance`` (2 m); a wheel load Q below ``wheel_lift_fraction`` x Q0 over
``wheel_lift_distance``; a wheel lateral offset from its rail beyond ``flange_climb_offset``
(flange climbing); a numerical failure (set by the step). The ``REASONS`` codes, the preset
defaults and validation of the ``termination`` block and the termination table of
docs/model/env.md derive from the declarations; the running-safety figures of ``info``
are the info producer ``DIAGNOSTIC_INFO``.
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import literal_unroll
from numba.core.errors import NumbaExperimentalFeatureWarning

from wagon_env.envs.info import InfoKey, InfoProducer
from wagon_env.envs.observations import force_reference
from wagon_env.jit import njit
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.sim.curving import WEAR_REFERENCE
from wagon_env.vehicle import pindex as p

#: one wagon's term: ``compute(row, x, const, settings) -> float``, an njit function of its
#: output row, its state, its ``C_*`` constants and the model's ``S_*`` settings vector
TermFunction = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], float]

# --- per-wagon episode constants (``RewardModel.episode_constants``), one row per wagon -----
C_INV_YLIM = 0                       # 1 / Prud'homme limit alpha (10 kN + 2 Q0 / 3) [1/N]
C_INV_FREF = 1                       # 1 / actuator force limit of damper j [1/N], 6 entries
C_Q_LIFT = C_INV_FREF + L.N_DAMPER   # wheel-lift threshold, wheel_lift_fraction Q0 [N]
C_SEMI = C_Q_LIFT + 1                # 1.0 when the dampers are semi-active, else 0.0
N_CONST = C_SEMI + 1
# --- the model's settings vector (``RewardModel.vector``) ----------------------------------
S_INV_HUNT2 = 0       # 1 / hunting_reference^2 [1/m^2]
S_INV_ACC2 = 1        # 1 / carbody_acc_reference^2 [s^4/m^2]
S_INV_WEAR = 2        # 1 / wear_reference [1/N]
S_POWER = 3           # 1.0: effort in the power form, 0.0: the force form
S_VREF = 4            # velocity_reference [m/s]
S_CLIP = 5            # term_clip [-]
S_TERMINATION0 = 6    # then the ``termination`` settings, in declaration order (S_TERMINATION)
_N_WS, _N_WHEEL, _N_DAMPER, _D0 = L.N_WS, L.N_WHEEL, L.N_DAMPER, L.D0
(_RAIL_DY, _ACC_Y, _Y, _Q, _EDISS, _DAMP_F, _DAMP_V) = (
    O.O_RAIL_DY, O.O_ACC_Y, O.O_Y, O.O_Q, O.O_EDISS, O.O_DAMP_F, O.O_DAMP_V)


@dataclass(frozen=True)
class Setting:
    """A key of the preset's ``reward`` or ``termination`` block: default and allowed range
    (or choices)."""

    key: str
    default: Any
    low: float = 0.0
    high: float = 0.0
    unit: str = "-"
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class RewardTerm:
    """One reward term: ``compute`` (a :data:`TermFunction`, dimensionless, one wagon;
    ``None``: set by the env, the termination term), its normalising reference in words,
    its default weight and the ``reward`` settings it reads."""

    name: str
    weight: float
    definition: str
    reference: str
    compute: TermFunction | None
    settings: tuple[Setting, ...] = ()


# Means and sums run left to right over the wheelsets / wheels / dampers.
@njit(cache=True, error_model="numpy")
def _hunting(row, x, c, s):
    total = 0.0
    for w in range(_N_WS):
        y = 0.5 * (row[_RAIL_DY + 2 * w] + row[_RAIL_DY + 2 * w + 1])  # outputs.wheelset_lateral
        total = y * y if w == 0 else total + y * y
    return total / _N_WS * s[S_INV_HUNT2]


@njit(cache=True, error_model="numpy")
def _carbody_acc(row, x, c, s):
    total = 0.0
    for w in range(_N_WS):
        a = row[_ACC_Y + w]
        total = a * a if w == 0 else total + a * a
    return total / _N_WS * s[S_INV_ACC2]


@njit(cache=True, error_model="numpy")
def _track_force(row, x, c, s):
    total = 0.0
    for w in range(_N_WS):
        f = (row[_Y + 2 * w] + row[_Y + 2 * w + 1]) * c[C_INV_YLIM]  # outputs.sum_y / limit
        total = f * f if w == 0 else total + f * f
    return total / _N_WS


@njit(cache=True, error_model="numpy")
def _wear(row, x, c, s):
    total = row[_EDISS]
    for k in range(1, _N_WHEEL):
        total = total + row[_EDISS + k]
    return total * s[S_INV_WEAR]


@njit(cache=True, error_model="numpy")
def _effort(row, x, c, s):
    total = 0.0
    for j in range(_N_DAMPER):
        f = (row[_DAMP_F + j] if c[C_SEMI] != 0.0 else x[_D0 + j]) * c[C_INV_FREF + j]
        e = abs(f * row[_DAMP_V + j]) / s[S_VREF] if s[S_POWER] != 0.0 else f * f
        total = e if j == 0 else total + e
    return total / _N_DAMPER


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
    RewardTerm("wear", 0.0, "sum over the four wheels of T*gamma / T*gamma_ref, T*gamma the "
               "wear number (Eq. 80 per metre run, all contact points of the wheel)",
               f"T*gamma_ref = {WEAR_REFERENCE:g} Nm/m, the leading outer wheel in the thesis' "
               "R400 quasi-static case (laden, 92 km/h, 150 mm cant, mu 0.4; "
               "sim/curving.py WEAR_REFERENCE); 0 by default, on in the route presets",
               _wear, (Setting("wear_reference", WEAR_REFERENCE, 1.0, 1.0e5, "N"),)),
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


@contextlib.contextmanager
def compiling_terms() -> Iterator[None]:
    """A block that may compile :func:`wagon_terms` (or a kernel calling it): the term
    functions share one signature, so numba types their tuple as first-class functions and
    warns that the feature is experimental; the warning is silenced inside the block only."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "First-class function type feature is experimental",
                                NumbaExperimentalFeatureWarning)
        yield


#: the njit term functions of the computed terms, and their columns in ``TERMS``
TERM_FUNCTIONS = tuple(t.compute for t in REWARD_TERMS if t.compute is not None)
COMPUTED = tuple(k for k, t in enumerate(REWARD_TERMS) if t.compute is not None)
_N_TERMS = len(TERMS)


@njit(cache=True, error_model="numpy", _nrt=False)  # no allocation: no refcounts
def wagon_terms(row, x, c, s, out):
    """Every term of one wagon into ``out`` (len(TERMS)): the computed ones clipped at
    ``term_clip``, the env's (termination) 0."""
    for k in range(out.size):
        out[k] = 0.0
    j = 0
    for compute in literal_unroll(TERM_FUNCTIONS):
        v = compute(row, x, c, s)
        out[COMPUTED[j]] = s[S_CLIP] if v > s[S_CLIP] else v  # NaN stays NaN (np.minimum)
        j += 1


@njit(cache=True, error_model="numpy")
def wagon_reward(weights, terms):
    """-(w_0 t_0 + ... + w_n t_n), summed left to right."""
    total = weights[0] * terms[0]
    for k in range(1, _N_TERMS):
        total = total + weights[k] * terms[k]
    return -total


#: one criterion: ``check(row, ds, const, settings, yq_count, lift_count) -> bool`` of one
#: wagon's sample, ``ds`` the distance per control step; the counters (N_WHEEL,) count
#: consecutive samples over a limit, in place
CheckFunction = Callable[[np.ndarray, float, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
                         bool]


@dataclass(frozen=True)
class Termination:
    """A termination reason (``info["termination_reason"]``): the criterion in words, the
    ``termination`` settings it reads and its check (None: set by the step, ``numerical``).
    Declared in priority order: the first criterion that fires names the termination."""

    name: str
    criterion: str
    settings: tuple[Setting, ...]
    check: CheckFunction | None


# A criterion that must hold over a distance D fires once the samples over the limit span D
# of travel: (count - 1) ds >= D, ds the distance run per control step.
@njit(cache=True, error_model="numpy", _nrt=False)
def _y_over_q(row, ds, c, s, yq_count, lift_count):
    span = ds * 1.000001
    fired = False
    for w in range(_N_WHEEL):
        y = row[_Y + w] * (1.0 if w % 2 == 0 else -1.0)  # outputs.OUTWARD
        yq_count[w] = yq_count[w] + 1 if y / max(row[_Q + w], 1.0) > s[_S_YQ_LIMIT] else 0
        if yq_count[w] > 0 and (yq_count[w] - 1) * span >= s[_S_YQ_DISTANCE]:
            fired = True
    return fired


@njit(cache=True, error_model="numpy", _nrt=False)
def _wheel_lift(row, ds, c, s, yq_count, lift_count):
    span = ds * 1.000001
    fired = False
    for w in range(_N_WHEEL):
        lift_count[w] = lift_count[w] + 1 if row[_Q + w] < c[C_Q_LIFT] else 0
        if lift_count[w] > 0 and (lift_count[w] - 1) * span >= s[_S_LIFT_DISTANCE]:
            fired = True
    return fired


@njit(cache=True, error_model="numpy", _nrt=False)
def _flange_climb(row, ds, c, s, yq_count, lift_count):
    fired = False
    for w in range(_N_WHEEL):
        if abs(row[_RAIL_DY + w]) > s[_S_CLIMB]:
            fired = True
    return fired


#: the termination reasons, in priority order (``numerical`` last: set by the step)
TERMINATIONS: tuple[Termination, ...] = (
    Termination("y_over_q", "Y/Q of a wheel (Y outward positive) above the limit over a "
                "distance >= D: (samples over the limit - 1) x V T >= D (EN 14363: 0.8 over "
                "2 m)", (Setting("y_over_q_limit", 0.8, 0.05, 5.0, "-"),
                         Setting("y_over_q_distance", 2.0, 0.0, 100.0, "m")), _y_over_q),
    Termination("wheel_lift", "Q < fraction x Q0 over a distance (0: one sample)",
                (Setting("wheel_lift_fraction", 0.1, 0.0, 0.99, "-"),
                 Setting("wheel_lift_distance", 0.0, 0.0, 100.0, "m")), _wheel_lift),
    Termination("flange_climb", "a wheel more than the offset off its rail centre",
                (Setting("flange_climb_offset", 0.015, 0.001, 0.1, "m"),), _flange_climb),
    Termination("numerical", "`SimulationError` (non-finite state, wheel beyond the contact "
                "range); the last finite observation is returned, `info[\"failure\"]` has the "
                "message", (), None),
)
#: ``info["termination_reason"]`` by code: "" (none), then the declared reasons
REASONS = ("", *(t.name for t in TERMINATIONS))
NONE = 0
Y_OVER_Q, WHEEL_LIFT, FLANGE_CLIMB, NUMERICAL = (
    REASONS.index(k) for k in ("y_over_q", "wheel_lift", "flange_climb", "numerical"))


def termination_settings() -> tuple[Setting, ...]:
    """Every key of the preset's ``termination`` block, in declaration order."""
    return tuple(st for t in TERMINATIONS for st in t.settings)


def termination_defaults() -> dict[str, Any]:
    """The preset's default ``termination`` block, from the declarations."""
    return {st.key: st.default for st in termination_settings()}


def _unit(v: Any, unit: str) -> str:
    return f"{v:g}" if unit == "-" else f"{v:g} {unit}"


def termination_table() -> str:
    """Markdown table of the termination reasons (docs/model/env.md holds a copy, tested)."""
    lines = ["| reason | criterion (on the end-of-period samples) | settings (default) |",
             "|---|---|---|"]
    for t in TERMINATIONS:
        sets = ", ".join(f"`{st.key}` {_unit(st.default, st.unit)}" for st in t.settings)
        lines.append(f"| `{t.name}` | {t.criterion} | {sets or '-'} |")
    return "\n".join(lines)


#: settings-vector index of every ``termination`` setting (what the checks read)
S_TERMINATION = {st.key: S_TERMINATION0 + k for k, st in enumerate(termination_settings())}
N_SETTINGS = S_TERMINATION0 + len(S_TERMINATION)
_S_YQ_LIMIT, _S_YQ_DISTANCE = S_TERMINATION["y_over_q_limit"], S_TERMINATION["y_over_q_distance"]
_S_LIFT_DISTANCE, _S_CLIMB = (S_TERMINATION["wheel_lift_distance"],
                              S_TERMINATION["flange_climb_offset"])


def check_table(terminations: tuple[Termination, ...]) -> tuple[tuple, np.ndarray]:
    """The dispatch table of :func:`wagon_check`: the check functions and their codes."""
    pairs = [(k + 1, t.check) for k, t in enumerate(terminations) if t.check is not None]
    return tuple(c for _, c in pairs), np.array([k for k, _ in pairs], dtype=np.int64)


#: the registry as :func:`wagon_check` compiles it (numba freezes these globals)
CHECKS, CHECK_CODES = check_table(TERMINATIONS)


@njit(cache=True, error_model="numpy", _nrt=False)  # no allocation: no refcounts
def wagon_check(row, ds, c, s, yq_count, lift_count):
    """Termination code (``REASONS`` index) of one wagon's sample: every check runs (their
    counters advance), the first that fires names the termination."""
    code = NONE
    j = 0
    for check in literal_unroll(CHECKS):
        if check(row, ds, c, s, yq_count, lift_count) and code == NONE:
            code = CHECK_CODES[j]
        j += 1
    return code


@njit(cache=True, error_model="numpy")
def wagon_diagnostics(row, x, P, track, out):
    """``DIAGNOSTICS`` of one wagon's sample into ``out`` (len(DIAGNOSTICS)); Q0 = P[Q0] [N]
    its static wheel load (an info fill function, ``envs/info.py``)."""
    yq_max = sy_max = wsy_max = acc_max = -np.inf
    q_min = np.inf
    for w in range(_N_WHEEL):
        q = row[_Q + w]
        yq_max = max(yq_max, row[_Y + w] * (1.0 if w % 2 == 0 else -1.0) / max(q, 1.0))
        q_min = min(q_min, q)
    for w in range(_N_WS):
        sy_max = max(sy_max, abs(row[_Y + 2 * w] + row[_Y + 2 * w + 1]))
        wsy_max = max(wsy_max, abs(0.5 * (row[_RAIL_DY + 2 * w] + row[_RAIL_DY + 2 * w + 1])))
        acc_max = max(acc_max, abs(row[_ACC_Y + w]))
    out[0], out[1], out[2], out[3], out[4] = yq_max, sy_max, q_min / P[p.Q0], wsy_max, acc_max


#: running-safety figures of every sample, in ``info``
DIAGNOSTIC_INFO = InfoProducer("diagnostics", (
    InfoKey("y_over_q_max", "-", "largest Y/Q of the four wheels (Y outward positive)"),
    InfoKey("sum_y_max", "N", "largest abs(sum Y) of the two wheelsets"),
    InfoKey("q_min_ratio", "-", "smallest wheel load over the static wheel load, Q_min / Q0"),
    InfoKey("ws_y_max", "m", "largest abs wheelset lateral position relative to the track"),
    InfoKey("cb_acc_y_max", "m/s^2", "largest abs carbody floor lateral acceleration"),
), wagon_diagnostics, "envs/rewards.py")
DIAGNOSTICS = DIAGNOSTIC_INFO.names


class RewardModel:
    """Reward terms and termination criteria configured by a preset's ``reward`` and
    ``termination`` blocks; the per-wagon work is in the njit functions above, these
    methods apply them to (n, ...) arrays."""

    def __init__(self, reward: Mapping[str, Any], termination: Mapping[str, Any]) -> None:
        self.settings = dict(reward)
        self.weights = np.array([float(reward["weights"][k]) for k in TERMS])
        self.alpha = float(reward["prudhomme_alpha"])
        self.clip = float(reward["term_clip"])
        self.lift_fraction = float(termination["wheel_lift_fraction"])
        v = np.zeros(N_SETTINGS)
        v[S_INV_HUNT2] = 1.0 / reward["hunting_reference"] ** 2
        v[S_INV_ACC2] = 1.0 / reward["carbody_acc_reference"] ** 2
        v[S_INV_WEAR] = 1.0 / reward["wear_reference"]
        v[S_POWER] = 1.0 if reward["effort"] == "power" else 0.0
        v[S_VREF] = reward["velocity_reference"]
        v[S_CLIP] = self.clip
        for key, k in S_TERMINATION.items():
            v[k] = termination[key]
        #: the settings vector the njit functions read (``S_*``)
        self.vector = v

    def episode_constants(self, P: np.ndarray) -> np.ndarray:
        """(n, N_CONST) per-wagon references that depend on the episode's parameters."""
        q0 = P[:, p.Q0]
        c = np.empty((P.shape[0], N_CONST))
        c[:, C_INV_YLIM] = 1.0 / (self.alpha * (1.0e4 + 2.0 * q0 / 3.0))
        c[:, C_INV_FREF:C_INV_FREF + L.N_DAMPER] = 1.0 / force_reference(P)
        c[:, C_Q_LIFT] = self.lift_fraction * q0
        c[:, C_SEMI] = P[:, p.D_MODE] == p.DAMPER_SEMI
        return c

    def terms(self, rows: np.ndarray, x: np.ndarray, const: np.ndarray) -> np.ndarray:
        """(n, len(TERMS)) reward terms (the env sets the termination column)."""
        t = np.zeros((rows.shape[0], _N_TERMS))
        with compiling_terms():
            for i in range(rows.shape[0]):
                wagon_terms(rows[i], x[i], const[i], self.vector, t[i])
        return t

    def check(self, rows: np.ndarray, ds: np.ndarray, const: np.ndarray,
              yq_count: np.ndarray, lift_count: np.ndarray) -> np.ndarray:
        """(n,) termination codes (:func:`wagon_check` per row; the counts in place)."""
        with compiling_terms():
            return np.array([wagon_check(rows[i], float(ds[i]), const[i], self.vector,
                                         yq_count[i], lift_count[i])
                             for i in range(rows.shape[0])], dtype=np.int64)

