"""Coupling element with exponential friction law (thesis Eq. 9-12).

The total force is ``F = Fe + Ff`` (Eq. 9) with the elastic part ``Fe = F0 + Ke*delta`` (Eq. 10,
optionally two-stage) and the friction part following an exponential law towards the limits
``+FfA`` (loading, Eq. 11) and ``FfB = -FfA`` (unloading, Eq. 12). Right after every reversal of
the loading direction the friction gradient equals ``kf`` (Eq. 11-12: dFf/ddelta = kf at the
reversal point), so small reversals anywhere inside the loop form closed, dissipating loops.

Scaling convention ("normalised by the axlebox load"): every element force is evaluated with a
``scale`` (the vertical load, N; 1.0 for elements given in absolute units). The friction limit is
always ``FfA = scale * params[CP_FFA]``; ``Ke`` and ``kf`` are multiplied by ``scale`` when the
flags ``CP_KE_SCALED`` / ``CP_KF_SCALED`` are 1. The element memory stores the friction force in
*normalised* units ``u = Ff / scale`` so that a changing load scales the whole loop (force and
limit together) and never pushes the friction force outside ``[-FfA, FfA]``.

Numerics contract for a fixed-step integrator (RK4):

* :func:`coupling_force` is a pure function of ``delta`` for given memory; it is used at every
  RK stage. It is continuous and C1 in ``delta``: on the side of the stored reversal point that
  lies in the stored loading direction it follows the current branch; on the other side (only
  reached inside a step whose motion reverses) it follows the opposite branch started at the
  same reversal point, which is what the element would do after a reversal there.
* :func:`coupling_update` is called once after each accepted step with the new ``delta``. A
  reversal is detected when ``delta`` moves against the stored direction; the new reversal point
  is the previous accepted state (the extremum of the sampled motion), so a reversal inside a
  step costs an O(dt) force error. Jitter at rest only produces loops of jitter size with
  gradient kf: the friction force stays bounded and does not drift.
"""

from __future__ import annotations

import math

import numpy as np

from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout

from .libm_exp import exp as libm_exp

#: parameter array layout (float64[CP_SIZE])
COUPLING_PARAMS = NamedLayout([
    Block("f0", 1, "N", description="static preload F0 (never scaled)"),
    Block("ke", 1, "N/m", description="elastic stiffness Ke ([1/m] if ke_scaled)"),
    Block("ke2", 1, "N/m", description="elastic stiffness beyond the knee (two-stage "
          "spring); = ke for single stage"),
    Block("d_knee", 1, "m", description="deflection of the knee (huge for single stage)"),
    Block("kf", 1, "N/m", description="friction gradient after a reversal kf = k1 - k2 "
          "([1/m] if kf_scaled)"),
    Block("ffa", 1, "-", description="friction limit FfA / scale (FfB = -FfA)"),
    Block("ke_scaled", 1, "-", description="1.0: Ke, Ke2 are multiplied by scale"),
    Block("kf_scaled", 1, "-", description="1.0: kf is multiplied by scale"),
])
CP_F0, CP_KE, CP_KE2 = (COUPLING_PARAMS.index("f0"), COUPLING_PARAMS.index("ke"),
                        COUPLING_PARAMS.index("ke2"))
CP_DKNEE, CP_KF, CP_FFA = (COUPLING_PARAMS.index("d_knee"), COUPLING_PARAMS.index("kf"),
                           COUPLING_PARAMS.index("ffa"))
CP_KE_SCALED = COUPLING_PARAMS.index("ke_scaled")
CP_KF_SCALED = COUPLING_PARAMS.index("kf_scaled")
CP_SIZE = COUPLING_PARAMS.size

#: memory layout (float64[CM_SIZE])
COUPLING_MEMORY = NamedLayout([
    Block("d1", 1, "m", description="deformation at the last reversal point delta_1"),
    Block("u1", 1, "-", description="normalised friction force at the reversal point "
          "Ff_1 / scale"),
    Block("dir", 1, "-", description="loading direction of the current branch: +1 (towards "
          "+FfA) or -1"),
    Block("d_prev", 1, "m", description="deformation at the last accepted step"),
])
CM_D1, CM_U1 = COUPLING_MEMORY.index("d1"), COUPLING_MEMORY.index("u1")
CM_DIR, CM_DPREV = COUPLING_MEMORY.index("dir"), COUPLING_MEMORY.index("d_prev")
CM_SIZE = COUPLING_MEMORY.size

NO_KNEE = 1.0e30
MIN_SCALE = 1.0e-9


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def friction_branch(delta: float, d1: float, u1: float, dirn: float, g: float,
                    ua: float) -> float:
    """Normalised friction force on the branch through (d1, u1), Eq. 11-12.

    ``g`` is the normalised gradient kf/scale, ``ua`` the normalised limit FfA/scale. The branch
    runs in direction ``dirn`` for ``(delta - d1) * dirn >= 0`` and in the opposite direction
    otherwise (C1 continuation through the reversal point).
    """
    s = delta - d1
    b = dirn if s * dirn >= 0.0 else -dirn
    target = b * ua
    w1 = target - u1  # FfA - Ff_1 (Eq. 11) or FfB - Ff_2 (Eq. 12)
    if b * w1 <= 0.0:
        return target
    # alpha = kf / (Ff_lim - Ff_1); Ff = Ff_lim + (Ff_1 - Ff_lim) exp(-alpha (delta - delta_1))
    arg = (g * s) / w1
    if arg > 40.0:  # saturated: exp(-40) < 5e-18, skip the (slow, denormal-prone) exp
        return target
    return target - w1 * libm_exp(-arg)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _norm_gradient(params: np.ndarray, scale: float, po: int = 0) -> float:
    if params[po + CP_KF_SCALED] != 0.0:
        return params[po + CP_KF]
    return params[po + CP_KF] / scale


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def elastic_force(delta: float, params: np.ndarray, scale: float, po: int = 0) -> float:
    """Elastic part Fe = F0 + Ke delta (Eq. 10), two-stage beyond the knee [N]."""
    ke = params[po + CP_KE]
    ke2 = params[po + CP_KE2]
    if params[po + CP_KE_SCALED] != 0.0:
        ke *= scale
        ke2 *= scale
    f = params[po + CP_F0] + ke * delta
    e = delta - params[po + CP_DKNEE]
    if e > 0.0:
        f += (ke2 - ke) * e
    return f


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def friction_force(delta: float, params: np.ndarray, mem: np.ndarray, scale: float,
                   po: int = 0, mo: int = 0) -> float:
    """Friction part Ff (Eq. 11-12) for the stored memory [N]; pure in delta."""
    s = max(scale, MIN_SCALE)
    u = friction_branch(delta, mem[mo + CM_D1], mem[mo + CM_U1], mem[mo + CM_DIR],
                        _norm_gradient(params, s, po), params[po + CP_FFA])
    return s * u


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def coupling_force(delta: float, params: np.ndarray, mem: np.ndarray, scale: float,
                   po: int = 0, mo: int = 0) -> float:
    """Total coupling force F = Fe + Ff (Eq. 9) [N]; pure function of delta given mem.

    ``po``, ``mo``: offsets of the element's parameters in ``params`` and of its memory in
    ``mem`` (kernels pass whole arrays: a slice costs reference counting in the time loop)."""
    return (elastic_force(delta, params, scale, po)
            + friction_force(delta, params, mem, scale, po, mo))


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def coupling_update(delta_new: float, params: np.ndarray, mem: np.ndarray,
                    scale: float, po: int = 0, mo: int = 0) -> None:
    """Move the memory after an accepted step (reversal detection, Eq. 11-12 switching)."""
    dprev = mem[mo + CM_DPREV]
    dirn = mem[mo + CM_DIR]
    if (delta_new - dprev) * dirn < 0.0:
        s = max(scale, MIN_SCALE)
        u_r = friction_branch(dprev, mem[mo + CM_D1], mem[mo + CM_U1], dirn,
                              _norm_gradient(params, s, po), params[po + CP_FFA])
        mem[mo + CM_D1] = dprev
        mem[mo + CM_U1] = u_r
        mem[mo + CM_DIR] = -dirn
    mem[mo + CM_DPREV] = delta_new


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def coupling_init(mem: np.ndarray, delta0: float, u0: float, mo: int = 0) -> None:
    """Start at rest at delta0 with normalised friction force u0 (usually 0, 0)."""
    mem[mo + CM_D1] = delta0
    mem[mo + CM_U1] = u0
    mem[mo + CM_DIR] = 1.0
    mem[mo + CM_DPREV] = delta0


@njit(cache=True, error_model="numpy")
def coupling_stiffness(delta: float, params: np.ndarray, mem: np.ndarray, scale: float) -> float:
    """Tangent stiffness dF/ddelta at delta for the stored memory [N/m]."""
    s = max(scale, MIN_SCALE)
    ua = params[CP_FFA]
    g = _norm_gradient(params, s)
    d1 = mem[CM_D1]
    u1 = mem[CM_U1]
    dirn = mem[CM_DIR]
    sd = delta - d1
    b = dirn if sd * dirn >= 0.0 else -dirn
    w1 = b * ua - u1
    kfr = 0.0
    if b * w1 > 0.0:
        kfr = s * g * math.exp(-(g * sd) / w1)
    ke = params[CP_KE]
    ke2 = params[CP_KE2]
    if params[CP_KE_SCALED] != 0.0:
        ke *= s
        ke2 *= s
    return (ke2 if delta > params[CP_DKNEE] else ke) + kfr


@njit(cache=True, error_model="numpy")
def _run_loop(x: np.ndarray, params: np.ndarray, mem: np.ndarray, scale: np.ndarray,
              out: np.ndarray) -> None:
    for i in range(x.shape[0]):
        coupling_update(x[i], params, mem, scale[i])
        out[i] = coupling_force(x[i], params, mem, scale[i])


# --- Python helpers ----------------------------------------------------------------------------
def make_params(ke: float, kf: float, ffa: float, *, f0: float = 0.0, ke2: float | None = None,
                knee: float | None = None, ke_scaled: bool = True,
                kf_scaled: bool = True) -> np.ndarray:
    """Pack one coupling element's parameters into a float64[CP_SIZE] array."""
    p = np.zeros(CP_SIZE)
    p[CP_F0] = f0
    p[CP_KE] = ke
    p[CP_KE2] = ke if ke2 is None else ke2
    p[CP_DKNEE] = NO_KNEE if knee is None else knee
    p[CP_KF] = kf
    p[CP_FFA] = ffa
    p[CP_KE_SCALED] = 1.0 if ke_scaled else 0.0
    p[CP_KF_SCALED] = 1.0 if kf_scaled else 0.0
    return p


def params_from_characteristics(k1: float, k2: float, fd: float) -> np.ndarray:
    """Map Fig. 5b / Table 3 characteristics (normalised by the axlebox load) onto Eq. 9-12.

    ``k1`` initial stiffness [1/m], ``k2`` pendulum stiffness [1/m], ``fd`` break-out force [-]
    give Ke = k2, kf = k1 - k2, FfA = fd (all multiplied by the load at run time).
    """
    if not k1 >= k2 >= 0.0:
        raise ValueError(f"k1 = {k1!r} must be >= k2 = {k2!r} >= 0 (1/m)")
    if not fd >= 0.0:
        raise ValueError(f"fd = {fd!r} must be >= 0")
    return make_params(k2, k1 - k2, fd, ke_scaled=True, kf_scaled=True)


def new_memory(n: int = 1) -> np.ndarray:
    """Memory for ``n`` elements at rest at zero deformation, shape (n, CM_SIZE)."""
    mem = np.zeros((n, CM_SIZE))
    mem[:, CM_DIR] = 1.0
    return mem


def run_element(displacement: np.ndarray, params: np.ndarray,
                scale: float | np.ndarray = 1.0, mem: np.ndarray | None = None) -> np.ndarray:
    """Force history of one element driven by a displacement history (one update per sample)."""
    x = np.ascontiguousarray(displacement, dtype=np.float64)
    sc = np.broadcast_to(np.asarray(scale, dtype=np.float64), x.shape).copy()
    m = new_memory(1)[0] if mem is None else mem
    if mem is None and x.size:
        coupling_init(m, 0.0, 0.0)
    out = np.empty_like(x)
    _run_loop(x, np.ascontiguousarray(params, dtype=np.float64), m, sc, out)
    return out


def hysteresis_loop(displacement: np.ndarray, k1: float, k2: float, fd: float,
                    scale: float | np.ndarray = 1.0) -> np.ndarray:
    """Force [N] (or normalised force for scale = 1) of a Fig. 5b element from rest at zero.

    ``displacement`` [m]; ``k1``, ``k2`` [1/m] and ``fd`` [-] normalised by the vertical
    axlebox load ``scale`` [N].
    """
    return run_element(displacement, params_from_characteristics(k1, k2, fd), scale)
