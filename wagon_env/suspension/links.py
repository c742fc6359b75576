"""UIC double-link force geometry (thesis Eq. 56-64) and the load scaling of Eq. 55.

Two links per leaf spring, at the carbody brackets x = +A/2 (link 1) and x = -A/2 (link 2) from
the axlebox. With the vertical axlebox load ``fz``, the longitudinal suspension force ``fx``
(acting on the axlebox, +x forward) and the longitudinal offset ``x`` of the axlebox:

* Eq. 59-60: Fx1 = Fx0 - Fx/2, Fx2 = Fx0 + Fx/2 with Fx0 = (Fz/2) tan(alpha0), the longitudinal
  link force component at Fx = 0;
* Eq. 61-62: Fz1 = (Fz (A/2 + x) + Fx h) / A, Fz2 = Fz - Fz1 with the lever arm
  h = H_box + H_spring - l_g cos(alpha0) (Eq. 58; the operator signs are lost in the source text,
  the printed order of terms is kept);
* Eq. 63-64: F1 = sqrt(Fx1^2 + Fz1^2), F2 = sqrt(Fx2^2 + Fz2^2).

The lateral elements at +-a_al take their characteristics proportional to F1, F2; they are
normalised with ``cos(alpha0)`` so that with Fx = 0, x = 0 each carries Fz/2 and both together
the per-axlebox characteristic k*Fz of Table 3 (:func:`lateral_scales`).
"""

from __future__ import annotations

import math

import numpy as np

from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout

#: link-geometry parameter layout (float64[LG_SIZE])
LINK_GEOMETRY = NamedLayout([
    Block("a", 1, "m", description="distance between the carbody link brackets A (Eq. 18: "
          "L cos(phi) + 2 l_g sin a0)"),
    Block("h", 1, "m", description="lever arm of Fx, H_box + H_spring - l_g cos(alpha0) "
          "(Eq. 58)"),
    Block("tan_a0", 1, "-", description="tan(alpha0)"),
    Block("cos_a0", 1, "-", description="cos(alpha0)"),
])
LG_A, LG_H = LINK_GEOMETRY.index("a"), LINK_GEOMETRY.index("h")
LG_TAN_A0, LG_COS_A0 = LINK_GEOMETRY.index("tan_a0"), LINK_GEOMETRY.index("cos_a0")
LG_SIZE = LINK_GEOMETRY.size


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def link_forces(fz: float, fx: float, x: float, geo: np.ndarray,
                go: int = 0) -> tuple[float, float]:
    """Forces F1, F2 along the front/rear double links, Eq. 56-64 [N] (fz clipped at 0);
    the link geometry at offset ``go`` of ``geo``."""
    a = geo[go + LG_A]
    if fz <= 0.0:
        return 0.0, 0.0
    fx0 = 0.5 * fz * geo[go + LG_TAN_A0]
    fx1 = fx0 - 0.5 * fx
    fx2 = fx0 + 0.5 * fx
    fz1 = (fz * (0.5 * a + x) + fx * geo[go + LG_H]) / a
    fz2 = fz - fz1
    return math.sqrt(fx1 * fx1 + fz1 * fz1), math.sqrt(fx2 * fx2 + fz2 * fz2)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def lateral_scales(fz: float, fx: float, x: float, geo: np.ndarray,
                   go: int = 0) -> tuple[float, float]:
    """Load scales of the front/rear lateral elements: F_i cos(alpha0); sum = Fz at Fx = 0."""
    f1, f2 = link_forces(fz, fx, x, geo, go)
    c = geo[go + LG_COS_A0]
    return f1 * c, f2 * c


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def longitudinal_scale(fz: float, fz0: float, variable: float) -> float:
    """Load scale of the longitudinal element, Eq. 55: Fx = Fz Fx0(delta)/Fz0.

    The element is parametrised normalised (Fx0/Fz0), so the scale is the dynamic load ``fz``
    for the continuously variable option (sec. 5.8) and the static load ``fz0`` otherwise.
    """
    return max(fz, 0.0) if variable != 0.0 else fz0


def link_geometry(spring_length: float = 1.2, link_length: float = 0.288,
                  alpha0: float | None = None, h_box: float = 0.19,
                  h_spring: float = 0.30) -> np.ndarray:
    """Pack the link geometry: A = L + 2 l_g sin(alpha0) (Eq. 18 at phi = 0, equal angles).

    Defaults: 1200 mm ORE B12 spring, 288 mm links, alpha0 = asin(150/288) = 31.4 deg; the
    heights are estimates (axle centre to spring seat 190 mm, spring seat to spring eye 300 mm).
    """
    a0 = math.asin(0.150 / 0.288) if alpha0 is None else alpha0
    g = np.zeros(LG_SIZE)
    g[LG_A] = spring_length + 2.0 * link_length * math.sin(a0)
    g[LG_H] = h_box + h_spring - link_length * math.cos(a0)
    g[LG_TAN_A0] = math.tan(a0)
    g[LG_COS_A0] = math.cos(a0)
    return g
