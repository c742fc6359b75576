"""Numerical admissibility: the fixed RK4 step ``simulation.dt`` against each stiff element.

Classical RK4 applied to y' = lambda y multiplies y by R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24,
z = lambda dt, per step; the step is stable while |R(z)| <= 1, i.e. |z| <= 2.785 on the
negative real axis (a relaxation with time constant tau = 1/|lambda|: dt <= 2.785 tau) and
|z| <= 2 sqrt(2) = 2.828 on the imaginary axis (an undamped mass-spring of angular frequency
omega: omega dt <= 2.828). Each element below is linearised on its own (the bodies it joins,
the rest of the model held), its eigenvalues computed from its equation and the largest
stable step found along each eigenvalue's ray. A config whose dt exceeds an element's limit
is rejected before the run with the element, its parameters, the limit and the reason; dt is
never lowered silently (the env's control period must stay a whole multiple of it). See
docs/MODEL.md "Numerics".
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from wagon_env.config import ConfigError

RK4_REAL_LIMIT = 2.785293563405282  # |z| on the negative real axis
RK4_IMAG_LIMIT = 2.0 * math.sqrt(2.0)  # |z| on the imaginary axis


def rk4_amplification(z: np.ndarray | complex) -> np.ndarray:
    """|R(z)| of classical RK4 for z = lambda dt."""
    z = np.asarray(z, dtype=complex)
    return np.abs(1.0 + z + z * z / 2.0 + z**3 / 6.0 + z**4 / 24.0)


@functools.lru_cache(maxsize=4096)
def _ray_limit(re: float, im: float) -> float:
    """Smallest t > 0 with |R(t unit)| = 1, unit = re + i im: a root of the real degree-8
    polynomial |R(t unit)|^2 - 1 (the stability region of RK4 is bounded, so one exists)."""
    unit = complex(re, im)
    a = np.array([unit**k / math.factorial(k) for k in range(5)])
    c = np.zeros(9)
    for j in range(5):
        for k in range(5):
            c[j + k] += (a[j] * np.conj(a[k])).real
    c[0] -= 1.0  # = 0: t = 0 is a root; divide it out
    c[np.abs(c) < 1e-12] = 0.0  # roundoff (e.g. c1..c5 vanish on the imaginary axis)
    roots = np.roots(c[:0:-1])  # highest power first, degree 7
    real = roots[(np.abs(roots.imag) < 1e-7 * np.maximum(1.0, np.abs(roots))) & (roots.real
                                                                                  > 1e-6)]
    return float(real.real.min()) if real.size else math.inf


def rk4_step_limit(eigenvalues: Any) -> float:
    """Largest dt with |R(lambda dt)| <= 1 for every eigenvalue (inf if all are zero)."""
    lams = np.atleast_1d(np.asarray(eigenvalues, dtype=complex))
    mag = np.abs(lams)
    scale = float(mag.max()) if lams.size else 0.0
    limit = math.inf
    for lam, m in zip(lams, mag, strict=True):
        # zero (rigid-body) and growing eigenvalues are no matter of the step size
        if m <= 1e-9 * scale or lam.real > 1e-6 * m:
            continue
        unit = lam / m
        limit = min(limit, _ray_limit(round(unit.real, 12), round(abs(unit.imag), 12)) / m)
    return limit


def chain_eigenvalues(m: np.ndarray, k: np.ndarray, c: np.ndarray | None = None) -> np.ndarray:
    """Eigenvalues of M x'' + C x' + K x = 0 (first-order form)."""
    m, k = np.atleast_2d(m).astype(float), np.atleast_2d(k).astype(float)
    c = np.zeros_like(k) if c is None else np.atleast_2d(c).astype(float)
    n = m.shape[0]
    mi = np.linalg.inv(m)
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-mi @ k, -mi @ c]])
    return np.linalg.eigvals(a)


def _element(name: str, detail: str, eigs: Any) -> tuple[str, str, np.ndarray]:
    return name, detail, np.atleast_1d(np.asarray(eigs, dtype=complex))


def elements(cfg: Mapping[str, Any], susp: Mapping[str, Any], carbody: Mapping[str, float],
             hertz_stiffness: float | None = None) -> list[tuple[str, str, np.ndarray]]:
    """(element, its parameters and equation, eigenvalues) of every stiff element in use."""
    m_ws = float(cfg["wheelset"]["mass"])
    j_wz = float(cfg["wheelset"]["yaw_inertia"])
    j_wx = float(cfg["wheelset"]["roll_inertia"])
    m_ls = float(cfg["leaf_spring"]["mass"])
    j_ls = float(cfg["leaf_spring"]["yaw_inertia"])
    m_c, j_cz = carbody["mass"], carbody["J_zz"]
    b_l = susp["geometry"]["b_l"]
    out = []
    # relative lateral motion wheelset - carbody: 2 elements per wheelset, 4 on the carbody
    inv_lat = 2.0 / m_ws + 4.0 / m_c
    mode = cfg["dampers"]["mode"]
    for which in ("lateral", "yaw"):
        d = susp["dampers"][which]
        pre = f"dampers.{which}"
        inv = inv_lat if which == "lateral" else (
            (d["lever"] * b_l) ** 2 * (1.0 / j_wz + 2.0 / j_cz))
        if mode == "passive":
            ratio = min(1.0, d["blowoff_ratio"]) if d["f_blowoff"] > 0.0 else 1.0
            c_eff = d["c"] * ratio
            # c x_d' = k_s (x - x_d), m_eff x'' = -k_s (x - x_d): states (x, v, x_d)
            a = np.array([[0.0, 1.0, 0.0], [-d["k_s"] * inv, 0.0, d["k_s"] * inv],
                          [d["k_s"] / c_eff, 0.0, -d["k_s"] / c_eff]])
            out.append(_element(
                f"{pre} (passive, damper in series with a spring)",
                f"k_s = {d['k_s']:g} N/m, c = {d['c']:g} N s/m (slope {c_eff:g} N s/m beyond "
                f"the blow-off force): tau = c/k_s = {c_eff / d['k_s']:.3g} s at that slope",
                np.linalg.eigvals(a)))
        if mode in ("active", "semi-active"):
            out.append(_element(f"{pre} (actuator lag)", f"tau = {d['tau']:g} s: "
                                f"F' = (F_cmd - F)/tau", [-1.0 / d["tau"]]))
        c_rigid = {"semi-active": d["c_max"],
                   "active": d["c"] if cfg["dampers"].get("passive_base") else 0.0}.get(mode, 0.0)
        if c_rigid > 0.0:
            what = "c_max" if mode == "semi-active" else "c (passive base)"
            out.append(_element(f"{pre} ({mode}, viscous on the bodies)",
                                f"{what} = {c_rigid:g} N s/m: time constant m_eff/c = "
                                f"{1.0 / (c_rigid * inv):.3g} s", [-c_rigid * inv]))
    yc, bp, st = susp["yaw_coupling"], susp["bearing_play"], susp["stops"]
    out.append(_element("yaw_coupling (leaf spring - axlebox, Eq. 65)",
                        f"k_psi = {yc['k_psi']:g} Nm/rad on J_ls = {j_ls:g} kg m^2",
                        chain_eigenvalues(1.0, yc["k_psi"] * (1.0 / j_ls + 1.0 / j_wz))))
    out.append(_element("bearing_play (leaf spring - axlebox)",
                        f"k = {bp['k']:g} N/m on m_ls = {m_ls:g} kg",
                        chain_eigenvalues(1.0, bp["k"] * (1.0 / m_ls + 1.0 / m_ws))))
    for d in ("longitudinal", "lateral"):
        k = st[d]["k"]
        omega2 = k * max(inv_lat, 2.0 * b_l**2 * (1.0 / j_wz + 2.0 / j_cz))
        out.append(_element(f"stops.{d} (bump stop on the wheelset)",
                            f"k = {k:g} N/m on m_ws = {m_ws:g} kg", chain_eigenvalues(1.0, omega2)))
    if cfg["carbody"]["flexible"]:
        for mode_name, jm, km, cm in (("torsion", "J_twist", "k_twist", "c_twist"),
                                      ("bending", "m_bend", "k_bend", "c_bend")):
            f = math.sqrt(carbody[km] / carbody[jm]) / (2 * math.pi)
            out.append(_element(f"carbody first {mode_name} mode",
                                f"f = {f:.3g} Hz (carbody.torsional_stiffness, "
                                f"bending_stiffness, box size)",
                                chain_eigenvalues(carbody[jm], carbody[km], carbody[cm])))
    tr = cfg["track"]
    kh = 0.0 if hertz_stiffness is None else hertz_stiffness
    m_wz = m_ws + 2.0 * m_ls
    if not tr["rigid"]:
        m_r, m_s = float(tr["rail_mass"]), float(tr["sleeper_mass"])
        kry, cry = float(tr["rail_lateral_stiffness"]), float(tr["rail_lateral_damping"])
        ksy, csy = float(tr["sleeper_lateral_stiffness"]), float(tr["sleeper_lateral_damping"])
        krz, crz = float(tr["rail_vertical_stiffness"]), float(tr["rail_vertical_damping"])
        # lateral: two rails on one sleeper, the sleeper on the ground (per wheelset)
        kl = np.array([[kry, 0, -kry], [0, kry, -kry], [-kry, -kry, 2 * kry + ksy]])
        cl = np.array([[cry, 0, -cry], [0, cry, -cry], [-cry, -cry, 2 * cry + csy]])
        out.append(_element("track lateral (rails - sleeper - ground)",
                            f"rail_mass = {m_r:g} kg, sleeper_mass = {m_s:g} kg, "
                            f"k = {kry:g}/{ksy:g} N/m, c = {cry:g}/{csy:g} N s/m",
                            chain_eigenvalues(np.diag([m_r, m_r, m_s]), kl, cl)))
        # vertical: wheelset on two Hertz contacts, each rail on the ground
        kv = np.array([[2 * kh, -kh, -kh], [-kh, kh + krz, 0], [-kh, 0, kh + krz]])
        cv = np.diag([0.0, crz, crz])
        out.append(_element("wheel-on-rail vertical (Hertz contact, rail on the ground)",
                            f"rail_mass = {m_r:g} kg, rail_vertical_stiffness = {krz:g} N/m, "
                            f"rail_vertical_damping = {crz:g} N s/m, linearised Hertz "
                            f"stiffness {kh:.3g} N/m", chain_eigenvalues(
                                np.diag([m_wz, m_r, m_r]), kv, cv)))
    elif kh > 0.0:
        b0 = 0.75  # m, half the contact-point distance (Hertz springs at +-b0 for the roll)
        out.append(_element("wheelset on rigid rails (Hertz contact)",
                            f"linearised Hertz stiffness {kh:.3g} N/m on m = {m_wz:g} kg, "
                            f"J_wx = {j_wx:g} kg m^2", np.concatenate([
                                chain_eigenvalues(m_wz, 2 * kh),
                                chain_eigenvalues(j_wx, 2 * kh * b0**2)])))
    return out


def hertz_stiffness(hertz_constant: float, wheel_load: float, contact_angle: float = 0.0
                    ) -> float:
    """Normal stiffness of F = C delta^(3/2) at the static wheel load: 1.5 C^(2/3) F^(1/3)."""
    fn = wheel_load / max(math.cos(contact_angle), 1e-6)
    return 1.5 * hertz_constant ** (2.0 / 3.0) * fn ** (1.0 / 3.0)


def check_step_size(cfg: Mapping[str, Any], susp: Mapping[str, Any],
                    carbody: Mapping[str, float], hertz: float | None = None) -> float:
    """Raise ConfigError if ``simulation.dt`` exceeds the RK4 limit of an element; return the
    smallest limit (s)."""
    key = json.dumps([cfg, {k: susp[k] for k in _SUSPENSION_PARTS}, carbody, hertz],
                     sort_keys=True, default=str)
    if key not in _CHECKED:
        if len(_CHECKED) > 1024:
            _CHECKED.clear()
        try:
            _CHECKED[key] = (_check_step_size(cfg, susp, carbody, hertz), "")
        except ConfigError as exc:
            _CHECKED[key] = (0.0, str(exc))
    limit, error = _CHECKED[key]
    if error:
        raise ConfigError(error)
    return limit


_SUSPENSION_PARTS = ("geometry", "dampers", "yaw_coupling", "bearing_play", "stops")
_CHECKED: dict[str, tuple[float, str]] = {}  # the same config is validated many times


def _check_step_size(cfg: Mapping[str, Any], susp: Mapping[str, Any],
                     carbody: Mapping[str, float], hertz: float | None) -> float:
    dt = float(cfg["simulation"]["dt"])
    smallest = math.inf
    for name, detail, eigs in elements(cfg, susp, carbody, hertz):
        limit = rk4_step_limit(eigs)
        smallest = min(smallest, limit)
        if dt > limit:
            lam = eigs[np.argmax(np.abs(eigs))]
            axis = ("|lambda dt| <= 2.785 on the real axis: dt <= 2.785 tau"
                    if abs(lam.imag) < 1e-9 * abs(lam) else
                    "omega dt <= 2.83 on the imaginary axis" if abs(lam.real) < 0.05 * abs(lam)
                    else "|R(lambda dt)| <= 1 for this damped mode")
            raise ConfigError(
                f"simulation.dt = {dt:g} s is beyond the RK4 stability limit {limit:.3g} s of "
                f"{name}: {detail}; |lambda| = {abs(lam):.4g} 1/s, |lambda dt| = "
                f"{abs(lam) * dt:.3g} (RK4 needs {axis}). Lower simulation.dt "
                f"below {limit:.3g} s or soften the element")
    return smallest
