"""Design (nominal) track geometry: tangents, clothoid transitions and canted circular curves.

Conventions (see ``docs/model/track.md``):

* distance ``s`` [m] along the track centre line, x forward, y left, z up;
* curvature ``kappa = 1/R`` [1/m], **positive for a left curve** (centre of the curve on +y);
* cant ``h`` [m] is the height of the outer rail above the inner rail, measured over the
  distance between rail centres ``b = 1.5 m``; it is signed like the curvature it belongs
  to (``h > 0`` raises the right rail, i.e. banks the track into a left curve);
* cant angle ``phi_t = asin(h / b)`` [rad] (same sign as ``h``). The roll of the track
  plane about +x (right-hand rule) is therefore ``-phi_t``;
* transition curves are clothoids: curvature and cant both vary linearly with ``s``
  (straight-line cant ramp), as in the thesis' curving case (sec. 6.1, Fig. 49:
  50 m tangent, 120 m transition, R = 400 m with 150 mm cant).

Source: P.-A. Jönsson, thesis (KTH), sec. 6; standard railway alignment practice.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wagon_env.config import ConfigError, check_choice, check_keys, check_range

#: Distance between rail centres used for cant <-> angle [m] (1500 mm, standard gauge).
TRACK_BASE = 1.5
#: Gravitational acceleration [m/s^2].
GRAVITY = 9.81

SECTION_KINDS = ("tangent", "transition", "curve")
_SECTION_KEYS = {"kind", "length", "radius", "cant"}


@dataclass(frozen=True)
class Section:
    """One validated design section; curvatures and cants are the signed start/end values."""

    kind: str
    length: float
    kappa0: float
    kappa1: float
    cant0: float
    cant1: float


@dataclass(frozen=True)
class DesignGeometry:
    """Design geometry sampled on a uniform grid ``s = s0 + i*ds``.

    ``dkappa`` and ``dphi`` are the analytic right-hand derivatives d/ds at the nodes.
    """

    s: np.ndarray
    kappa: np.ndarray
    cant: np.ndarray
    phi: np.ndarray
    dkappa: np.ndarray
    dphi: np.ndarray
    sections: tuple[Section, ...]

    @property
    def length(self) -> float:
        """Total design length [m] (sum of the section lengths)."""
        return float(sum(sec.length for sec in self.sections))


def cant_angle(cant: float | np.ndarray, track_base: float = TRACK_BASE) -> float | np.ndarray:
    """Cant angle phi_t = asin(h / b) [rad] for cant h [m] over rail-centre distance b [m]."""
    phi = np.arcsin(np.asarray(cant, dtype=float) / track_base)
    return float(phi) if phi.ndim == 0 else phi


def cant_deficiency(speed: float, radius: float, cant: float,
                    track_base: float = TRACK_BASE, g: float = GRAVITY) -> float:
    """Cant deficiency h_d = b V^2 / (g R) - h [m] (the usual linearised definition).

    ``speed`` [m/s], ``radius`` [m] (magnitude used), ``cant`` [m] (>= 0, raises the outer
    rail). Thesis check (sec. 6.1): R 400 m, 150 mm cant, 92 km/h -> about 100 mm.
    """
    return track_base * speed**2 / (g * abs(radius)) - cant


def lateral_acceleration(speed: float | np.ndarray, kappa: float | np.ndarray,
                         phi: float | np.ndarray, g: float = GRAVITY) -> float | np.ndarray:
    """Quasi-static lateral acceleration in the track plane [m/s^2], positive outward.

    a_q = V^2 kappa cos(phi_t) - g sin(phi_t); for a left curve (kappa, phi_t > 0) the
    positive value points to the right (outside of the curve). Linearised:
    a_q ~ g h_d / b.
    """
    return np.asarray(speed) ** 2 * kappa * np.cos(phi) - g * np.sin(phi)


def balancing_speed(radius: float, cant: float, track_base: float = TRACK_BASE,
                    g: float = GRAVITY) -> float:
    """Speed [m/s] with zero cant deficiency (linearised): V = sqrt(g R h / b)."""
    return math.sqrt(g * abs(radius) * cant / track_base)


def _curvature_of(field: str, radius: Any) -> float:
    """Signed curvature from a radius entry (None, 'tangent' or +-inf mean straight)."""
    if radius is None or (isinstance(radius, str) and radius.strip().lower() in (
            "tangent", "inf", "+inf", "-inf", "infinity")):
        return 0.0
    r = check_range(field, radius, None, None, "m") if not (
        isinstance(radius, float) and math.isinf(radius)) else radius
    if math.isinf(r):
        return 0.0
    if abs(r) < 50.0:
        raise ConfigError(f"{field} = {radius!r} is outside the allowed range "
                          f"|R| >= 50 m (or 'tangent'/.inf); sign: + left, - right")
    return 1.0 / r


def parse_sections(raw: Sequence[Mapping[str, Any]], field: str = "design.sections"
                   ) -> tuple[Section, ...]:
    """Validate a list of section mappings and resolve signed start/end curvature and cant.

    Each entry: ``kind`` (tangent | transition | curve), ``length`` [m], ``radius`` [m]
    (end radius; signed, + = left; omit, ``tangent`` or ``.inf`` for straight) and ``cant``
    [m] (at the end, >= 0, raises the outer rail; the sign follows the curve direction).
    Cant must be continuous: tangents carry no cant, curves keep the cant they start with.
    """
    if not isinstance(raw, Sequence) or isinstance(raw, str) or len(raw) == 0:
        raise ConfigError(f"{field} must be a non-empty list of sections, got {raw!r}")
    out: list[Section] = []
    kappa_prev, cant_prev = 0.0, 0.0
    for i, entry in enumerate(raw):
        f = f"{field}[{i}]"
        if not isinstance(entry, Mapping):
            raise ConfigError(f"{f} must be a mapping, got {entry!r}")
        check_keys(f, entry, _SECTION_KEYS)
        kind = check_choice(f"{f}.kind", entry.get("kind"), SECTION_KINDS)
        length = check_range(f"{f}.length", entry.get("length"), 0.0, 1e6, "m", lo_open=True)
        cant_mag = entry.get("cant")
        if cant_mag is not None:
            cant_mag = check_range(f"{f}.cant", cant_mag, 0.0, 0.2, "m")
        if kind == "tangent":
            if entry.get("radius") not in (None, "tangent") and _curvature_of(
                    f"{f}.radius", entry.get("radius")) != 0.0:
                raise ConfigError(f"{f}.radius = {entry.get('radius')!r}: a tangent has no radius")
            if cant_prev != 0.0 or (cant_mag or 0.0) != 0.0:
                raise ConfigError(f"{f}.cant: a tangent cannot carry cant (previous end cant "
                                  f"{cant_prev:g} m); insert a transition to run it out")
            out.append(Section(kind, length, 0.0, 0.0, 0.0, 0.0))
            kappa_prev, cant_prev = 0.0, 0.0
            continue
        if "radius" not in entry and kind == "curve":
            raise ConfigError(f"{f}.radius is required for a circular curve")
        kappa1 = _curvature_of(f"{f}.radius", entry.get("radius"))
        if kind == "curve":
            if kappa1 == 0.0:
                raise ConfigError(f"{f}.radius = {entry.get('radius')!r}: a circular curve "
                                  "needs a finite radius (|R| >= 50 m)")
            cant1 = math.copysign(cant_mag, kappa1) if cant_mag is not None else cant_prev
            if abs(cant1 - cant_prev) > 1e-12:
                raise ConfigError(f"{f}.cant = {cant_mag!r} m differs from the cant at the end of "
                                  f"the previous section ({abs(cant_prev):g} m); cant must be "
                                  "continuous: ramp it in a transition")
            out.append(Section(kind, length, kappa1, kappa1, cant1, cant1))
        else:  # transition
            direction = kappa1 if kappa1 != 0.0 else kappa_prev
            mag = 0.0 if cant_mag is None else cant_mag
            if mag != 0.0 and direction == 0.0:
                raise ConfigError(f"{f}.cant = {cant_mag!r} m: a transition between two "
                                  "tangents cannot end with cant (no curve direction)")
            cant1 = math.copysign(mag, direction) if mag else 0.0
            out.append(Section(kind, length, kappa_prev, kappa1, cant_prev, cant1))
        kappa_prev, cant_prev = out[-1].kappa1, out[-1].cant1
    return tuple(out)


def evaluate_design(sections: Sequence[Section], s: np.ndarray, s0: float = 0.0,
                    track_base: float = TRACK_BASE
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Curvature, cant [m], d kappa/ds and d cant/ds at positions ``s`` (right-hand limits).

    Before ``s0`` the first values are held, after the last section the last values.
    """
    s = np.asarray(s, dtype=float)
    kappa = np.full_like(s, sections[0].kappa0)
    cant = np.full_like(s, sections[0].cant0)
    dk = np.zeros_like(s)
    dh = np.zeros_like(s)
    start = s0
    for sec in sections:
        end = start + sec.length
        mask = (s >= start) & (s < end)
        xi = (s[mask] - start) / sec.length
        kappa[mask] = sec.kappa0 + (sec.kappa1 - sec.kappa0) * xi
        cant[mask] = sec.cant0 + (sec.cant1 - sec.cant0) * xi
        dk[mask] = (sec.kappa1 - sec.kappa0) / sec.length
        dh[mask] = (sec.cant1 - sec.cant0) / sec.length
        start = end
    after = s >= start
    kappa[after] = sections[-1].kappa1
    cant[after] = sections[-1].cant1
    return kappa, cant, dk, dh


def sample_design(sections: Sequence[Section], ds: float, s0: float = 0.0,
                  n: int | None = None, track_base: float = TRACK_BASE) -> DesignGeometry:
    """Sample the design geometry on ``s = s0 + i*ds``, i = 0..n-1.

    ``n`` defaults to the smallest grid that covers the design length. Section ends that
    do not fall on grid nodes are rounded by the linear interpolation in ``track_at``;
    use lengths that are multiples of ``ds`` for exact corners.
    """
    total = float(sum(sec.length for sec in sections))
    if n is None:
        n = int(math.ceil(total / ds - 1e-9)) + 1
    s = s0 + ds * np.arange(n, dtype=float)
    kappa, cant, dk, dh = evaluate_design(sections, s, s0, track_base)
    phi = np.arcsin(cant / track_base)
    dphi = dh / (track_base * np.cos(phi))
    return DesignGeometry(s=s, kappa=kappa, cant=cant, phi=phi, dkappa=dk, dphi=dphi,
                          sections=tuple(sections))
