"""Linear estimates of thesis sec. 5.1 and 5.4 from the model parameters (SI).

* Klingel frequencies of a free / stiffly guided wheelset, Eq. 71-72, and Q_Klingel, Eq. 73;
* carbody yaw eigenfrequency, Eq. 74-75 (k_yaw = 4 a^2 k_y);
* lower sway (coupled lateral/roll) eigenfrequencies of the 2-DOF model of Eq. 76;
* carbody torsional flexibility: c_t* (Eq. 77), the equivalent lateral stiffness
  k_ycar = c_t* / (a h^2) (Eq. 78) in series with the secant suspension stiffness (Eq. 79);
* the secant stiffness K_s of a friction coupling element (Eq. 9-12, Fig. 5 / Fig. 33) at a
  given amplitude, for k_y in Eq. 74-79.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np


def klingel_free(speed: float, conicity: float, b0: float = 0.75, r0: float = 0.46) -> float:
    """Eq. 71: f = v / (2 pi) sqrt(lambda_e / (b0 r0)) [Hz] of a free wheelset."""
    _positive(speed=speed, conicity=conicity, b0=b0, r0=r0)
    return speed / (2.0 * math.pi) * math.sqrt(conicity / (b0 * r0))


def klingel_stiff(speed: float, conicity: float, a: float, b0: float = 0.75,
                  r0: float = 0.46) -> float:
    """Eq. 72: f = v / (2 pi) sqrt(lambda_e / (b0 r0 (1 + (a / b0)^2))) [Hz], two wheelsets
    rigidly held at semi-distance ``a``."""
    _positive(speed=speed, conicity=conicity, a=a, b0=b0, r0=r0)
    return klingel_free(speed, conicity, b0, r0) / math.sqrt(1.0 + (a / b0) ** 2)


def q_klingel(f_sim: float, f_free: float, f_stiff: float) -> float:
    """Eq. 73: Q = (f_sim - f_stiff) / (f_free - f_stiff); 1 free, 0 stiff wheelset."""
    if f_free == f_stiff:
        raise ValueError("f_free and f_stiff must differ")
    return (f_sim - f_stiff) / (f_free - f_stiff)


def yaw_stiffness(k_y: float, a: float) -> float:
    """Eq. 75: carbody yaw stiffness k_yaw = 4 a^2 k_y [N m/rad] (k_y per axlebox)."""
    return 4.0 * a * a * k_y


def carbody_yaw_frequency(k_y: float, a: float, j_zz: float) -> float:
    """Eq. 74: f_yaw = sqrt(k_yaw / J_yaw) / (2 pi) [Hz]."""
    _positive(k_y=k_y, a=a, j_zz=j_zz)
    return math.sqrt(yaw_stiffness(k_y, a) / j_zz) / (2.0 * math.pi)


@dataclass(frozen=True)
class SwayModes:
    """Eigenfrequencies [Hz] and mode shapes (columns: lateral [m], roll [rad]) of Eq. 76."""

    f_low: float
    f_high: float
    shapes: np.ndarray


def lateral_roll_modes(mass: float, j_roll: float, k_y: float, k_z: float, h: float,
                       b: float) -> SwayModes:
    """Eq. 76: [m 0; 0 J] q'' + [4k_y, 4k_y h; 4k_y h, 4(k_y h^2 + k_z b^2)] q = 0.

    ``k_y``, ``k_z``: lateral and vertical stiffness per axlebox; ``h``: height of the carbody
    mass centre above the lateral suspension connection; ``b``: lateral semi-distance of
    the springs. The lower mode is the lower sway (lateral + roll in phase).
    """
    from scipy.linalg import eigh

    _positive(mass=mass, j_roll=j_roll, k_y=k_y, k_z=k_z, b=b)
    K = np.array([[4.0 * k_y, 4.0 * k_y * h], [4.0 * k_y * h, 4.0 * (k_y * h * h + k_z * b * b)]])
    M = np.diag([mass, j_roll])
    w2, vec = eigh(K, M)
    f = np.sqrt(np.maximum(w2, 0.0)) / (2.0 * math.pi)
    return SwayModes(float(f[0]), float(f[1]), vec)


def torsional_stiffness(delta_f: float, twist: float, a: float, b: float) -> float:
    """Eq. 77: c_t* = 2a 2b dF / phi [N m^2/rad] from a twist test (force dF at the wheels
    of one corner, twist angle phi)."""
    _positive(twist=twist, a=a, b=b)
    return 2.0 * a * 2.0 * b * delta_f / twist


def carbody_lateral_stiffness(c_t: float, a: float, h: float) -> float:
    """Eq. 78: k_ycar = c_t* / (a h^2) [N/m], the lateral stiffness between the mass centre
    and the primary-suspension connection that the torsional flexibility adds."""
    _positive(c_t=c_t, a=a, h=h)
    return c_t / (a * h * h)


def series_stiffness(k_ycar: float, k_s: float) -> float:
    """Eq. 79: 1 / k_y = 1 / k_ycar + 1 / K_s."""
    _positive(k_ycar=k_ycar, k_s=k_s)
    return 1.0 / (1.0 / k_ycar + 1.0 / k_s)


def friction_loop_tip(k_f: float, f_d: float, amplitude: float) -> float:
    """Friction force [N] at the tip of a symmetric loop +-``amplitude`` of the exponential
    friction law (Eq. 11-12, same gradient ``k_f`` after every reversal, break-out ``f_d``):
    F = f_d - (f_d + F) exp(-2 k_f A / (f_d + F)), solved for F."""
    from scipy.optimize import brentq

    if amplitude <= 0 or f_d <= 0 or k_f <= 0:
        return 0.0

    def h(f: float) -> float:
        span = f_d + f
        return f_d - span * math.exp(-2.0 * k_f * amplitude / span) - f

    return float(brentq(h, 0.0, f_d, xtol=1e-12 * f_d))


def secant_stiffness(k1: float, k2: float, f_d: float, amplitude: float) -> float:
    """Secant stiffness K_s [N/m] (Fig. 5b, Fig. 33) of the coupling element F = Fe + Ff
    (Eq. 9-12: elastic k2, friction with initial stiffness k1 - k2, break-out f_d) in a
    symmetric loop of ``amplitude``. Tends to k1 for small and to k2 for large amplitudes."""
    _positive(k1=k1, amplitude=amplitude)
    if k2 < 0 or k2 > k1:
        raise ValueError(f"need 0 <= k2 <= k1, got k1 = {k1}, k2 = {k2}")
    return k2 + friction_loop_tip(k1 - k2, f_d, amplitude) / amplitude


@dataclass(frozen=True)
class CarbodyModes:
    """Linear carbody estimates for one secant stiffness (Eq. 74-79)."""

    k_s: float         # N/m, secant lateral stiffness per axlebox
    k_y: float         # N/m, effective (with flexibility when asked)
    f_yaw: float       # Hz, Eq. 74
    f_sway_low: float  # Hz, Eq. 76 lower sway
    f_sway_high: float


def carbody_modes(cfg: Mapping[str, Any], k_s: float, k_z: float, flexible: bool = True
                  ) -> CarbodyModes:
    """Carbody yaw and lower-sway eigenfrequencies of a wagon config (Eq. 74-79).

    Mass and inertias from Eq. 66-70 (``carbody_properties``), h = mass-centre height minus
    link height, b = axlebox semi-distance b_l (suspension geometry), c_t* from
    ``carbody.torsional_stiffness``.
    ``flexible`` adds k_ycar (Eq. 78, with |h|; none at h = 0) in series (Eq. 79).
    """
    from wagon_env.vehicle import pindex as p
    from wagon_env.vehicle.params import carbody_properties, pack_parameters

    cb = carbody_properties(cfg)
    a = float(cfg["geometry"]["semi_wheelbase"])
    b = float(pack_parameters(cfg)[p.BL])
    h = float(cfg["carbody"]["mass_centre_height"]) - float(cfg["geometry"]["link_height"])
    k_y = k_s
    if flexible and abs(h) > 1e-6:  # at h = 0 the twist adds no lateral flexibility
        k_y = series_stiffness(carbody_lateral_stiffness(
            float(cfg["carbody"]["torsional_stiffness"]), a, abs(h)), k_s)
    sway = lateral_roll_modes(cb["mass"], cb["J_xx"], k_y, k_z, h, b)
    return CarbodyModes(k_s, k_y, carbody_yaw_frequency(k_y, a, cb["J_zz"]), sway.f_low,
                        sway.f_high)


def _positive(**values: float) -> None:
    for name, val in values.items():
        if not (val > 0 and math.isfinite(val)):
            raise ValueError(f"{name} = {val!r} must be a positive finite number")
