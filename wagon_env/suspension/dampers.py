"""Hydraulic dampers of the Kbps test wagon (thesis sec. 4.1, Fig. 20a).

Per axlebox a lateral damper (axlebox - carbody) and per wheelset a yaw damper whose linkage
joins the two axleboxes, so that it acts on the wheelset yaw only. Three damper models, each
as pure numba "force" and "rate" functions so that the integrator carries the internal states
as ordinary ODE states:

* passive: viscous damper ``c`` in series with a stiffness ``k_s`` (oil/rubber-bush
  compliance). Internal state x_d (damper piston displacement): the series spring force
  F = k_s (x - x_d) equals the damper force c(v_d) v_d, i.e. c x_d' = k_s (x - x_d) for the
  linear law; beyond the blow-off force the slope drops to ``c * ratio``.
* active: actuator with force limit and first-order lag: F' = (clip(F_cmd, +-F_max) - F)/tau.
* semi-active: commanded coefficient clipped to [c_min, c_max], F = c v (always dissipative,
  F v >= 0).

Sign convention: ``x`` is the damper stroke, ``v`` its rate; the returned force F is positive
when it resists a growing stroke (F = c v for a plain damper). It acts as -F along the stroke
coordinate on the body whose displacement increases the stroke and +F on the other body (e.g.
lateral damper, stroke y_ws - y_c: -F on the wheelset, +F on the carbody).
"""

from __future__ import annotations

import numpy as np

from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout

#: passive damper parameter layout (float64[DP_SIZE])
DAMPER_PASSIVE = NamedLayout([
    Block("c", 1, "N s/m", description="damping coefficient c"),
    Block("k_s", 1, "N/m", description="series stiffness k_s"),
    Block("f_bo", 1, "N", description="blow-off force (<= 0: no blow-off)"),
    Block("bo_ratio", 1, "-", description="slope ratio beyond blow-off c2/c"),
])
DP_C, DP_KS = DAMPER_PASSIVE.index("c"), DAMPER_PASSIVE.index("k_s")
DP_FBO, DP_BO_RATIO = DAMPER_PASSIVE.index("f_bo"), DAMPER_PASSIVE.index("bo_ratio")
DP_SIZE = DAMPER_PASSIVE.size

#: actuator / semi-active parameter layout (float64[DA_SIZE])
DAMPER_ACTUATOR = NamedLayout([
    Block("f_max", 1, "N", description="actuator force limit"),
    Block("tau", 1, "s", description="actuator first-order lag"),
    Block("c_min", 1, "N s/m", description="semi-active minimum coefficient"),
    Block("c_max", 1, "N s/m", description="semi-active maximum coefficient"),
])
DA_FMAX, DA_TAU = DAMPER_ACTUATOR.index("f_max"), DAMPER_ACTUATOR.index("tau")
DA_CMIN, DA_CMAX = DAMPER_ACTUATOR.index("c_min"), DAMPER_ACTUATOR.index("c_max")
DA_SIZE = DAMPER_ACTUATOR.size


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def passive_force(x: float, x_d: float, p: np.ndarray, o: int = 0) -> float:
    """Force of the passive damper with series stiffness, F = k_s (x - x_d) [N]."""
    return p[o + DP_KS] * (x - x_d)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def damper_velocity(f: float, p: np.ndarray, o: int = 0) -> float:
    """Piston velocity for a damper force f (inverse of the bilinear blow-off law) [m/s]."""
    c = p[o + DP_C]
    fbo = p[o + DP_FBO]
    if fbo <= 0.0 or abs(f) <= fbo:
        return f / c
    c2 = c * p[o + DP_BO_RATIO]
    extra = (abs(f) - fbo) / c2
    v = fbo / c + extra
    return v if f > 0.0 else -v


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def passive_rate(x: float, x_d: float, p: np.ndarray, o: int = 0) -> float:
    """Rate of the internal state x_d: c x_d' = k_s (x - x_d) (with blow-off) [m/s]."""
    return damper_velocity(p[o + DP_KS] * (x - x_d), p, o)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def passive_force_rigid(v: float, p: np.ndarray, o: int = 0) -> float:
    """Force of the passive damper without series stiffness (k_s -> inf), c(v) v [N]."""
    c = p[o + DP_C]
    fbo = p[o + DP_FBO]
    f = c * v
    if fbo <= 0.0 or abs(f) <= fbo:
        return f
    f2 = fbo + c * p[o + DP_BO_RATIO] * (abs(v) - fbo / c)
    return f2 if v > 0.0 else -f2


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def active_rate(f_state: float, f_cmd: float, p: np.ndarray, o: int = 0) -> float:
    """Rate of the actuator force state: (clip(F_cmd, +-F_max) - F)/tau [N/s]."""
    fmax = p[o + DA_FMAX]
    target = min(max(f_cmd, -fmax), fmax)
    return (target - f_state) / p[o + DA_TAU]


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def active_force(f_state: float, p: np.ndarray, o: int = 0) -> float:
    """Actuator force (the lagged state, within the force limit) [N]."""
    fmax = p[o + DA_FMAX]
    return min(max(f_state, -fmax), fmax)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def semi_active_coefficient(c_cmd: float, p: np.ndarray, o: int = 0) -> float:
    """Commanded coefficient clipped to [c_min, c_max] [Ns/m]."""
    return min(max(c_cmd, p[o + DA_CMIN]), p[o + DA_CMAX])


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def semi_active_force(v: float, c_cmd: float, p: np.ndarray, o: int = 0) -> float:
    """Semi-active damper force c v with c in [c_min, c_max]: always dissipative [N]."""
    return semi_active_coefficient(c_cmd, p, o) * v


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def action_to_coefficient(a: float, p: np.ndarray, o: int = 0) -> float:
    """Map an action in [-1, 1] linearly onto [c_min, c_max]."""
    a = min(max(a, -1.0), 1.0)
    return p[o + DA_CMIN] + 0.5 * (a + 1.0) * (p[o + DA_CMAX] - p[o + DA_CMIN])


# --- damper kinematics -------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def yaw_damper_stroke(x_c: float, psi_c: float, x_ws: float, psi_ws: float, b_l: float,
                      lever: float) -> float:
    """Stroke of the yaw-damper linkage joining the two axleboxes of a wheelset [m].

    The linkage measures half the difference of the longitudinal suspension deflections of the
    right and left axlebox (Eq. 36-37, 42-43), times the lever ratio:
    stroke = lever ((x_r,ws - x_r,c) - (x_l,ws - x_l,c))/2 = lever b_l (psi_ws - psi_c).
    Longitudinal and lateral translations give zero stroke.
    """
    dx_left = (x_ws - b_l * psi_ws) - (x_c - b_l * psi_c)
    dx_right = (x_ws + b_l * psi_ws) - (x_c + b_l * psi_c)
    return lever * 0.5 * (dx_right - dx_left)


@njit(cache=True, error_model="numpy")
def yaw_damper_moment(force: float, b_l: float, lever: float) -> float:
    """Yaw moment on the wheelset from the yaw-damper force (virtual work) [Nm].

    The moment on the carbody is the negative of it.
    """
    return -force * lever * b_l


@njit(cache=True, error_model="numpy")
def lateral_damper_stroke(y_c_at_ws: float, y_ws: float) -> float:
    """Stroke of the lateral axlebox damper: axlebox minus carbody lateral displacement [m]."""
    return y_ws - y_c_at_ws


def passive_params(c: float, k_s: float, f_blowoff: float = 0.0,
                   ratio: float = 0.1) -> np.ndarray:
    """Pack the passive damper parameters."""
    p = np.zeros(DP_SIZE)
    p[DP_C], p[DP_KS], p[DP_FBO], p[DP_BO_RATIO] = c, k_s, f_blowoff, ratio
    return p


def actuator_params(f_max: float, tau: float, c_min: float, c_max: float) -> np.ndarray:
    """Pack the active / semi-active damper parameters."""
    p = np.zeros(DA_SIZE)
    p[DA_FMAX], p[DA_TAU], p[DA_CMIN], p[DA_CMAX] = f_max, tau, c_min, c_max
    return p
