"""Kalker's linear creepage coefficients C11, C22, C23 (Kalker 1990, Table E.3).

Tabulated for a/b in 0.1..10 and nu in {0, 0.25, 0.5} (``kalker_linear_coefficients.csv``);
``a`` is the semi-axis in the rolling direction. Between tabulated nu the coefficient is
interpolated on 1/C by the parabola through the three nu values; between tabulated a/b
linearly in ln(a/b). Outside 0.1..10 the slender-ellipse asymptotes are used, scaled so that
they join the table continuously at its end:

* a/b -> 0 (g = a/b): C11 -> pi^2 / (4 (1 - nu)), C22 -> pi^2 / 4,
  C23 -> pi sqrt(g) / (3 (1 - nu)) (1 + nu (Lambda/2 + ln 4 - 5)), Lambda = ln(16 / g^2);
* a/b -> inf (g = b/a): C11 = 2 pi / (g (Lambda - 2 nu)) (1 + (3 - ln 4) / (Lambda - 2 nu)),
  C22 = 2 pi / (g ((1 - nu) Lambda + 2 nu)) (1 + (1 - nu)(3 - ln 4) / ((1 - nu) Lambda + 2 nu)),
  C23 = 2 pi / (3 g^1.5 ((1 - nu) Lambda - 2 + 4 nu)).

(The large-a/b forms reproduce the table at a/b = 10 within 4 %, the C23 one within 0.5 %.)
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

_NU_TAB = np.array([0.0, 0.25, 0.5])


@lru_cache(maxsize=4)
def load_kalker_table(path: str | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(a_over_b[n], C[n, 3 nu, 3 coefficient]) from the CSV (default: the packaged
    ``wagon_env/data/kalker_linear_coefficients.csv``); ValueError names file/line."""
    from wagon_env.resources import data_dir

    p = Path(path) if path else data_dir() / "kalker_linear_coefficients.csv"
    if not p.exists():
        raise ValueError(f"Kalker table {p} not found")
    rows: dict[float, dict[float, tuple[float, float, float]]] = {}
    with open(p, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
        if header[:5] != ["a_over_b", "nu", "C11", "C22", "C23"]:
            raise ValueError(f"{p}:1: unexpected header {header}")
        for lineno, line in enumerate(fh, start=2):
            if not line.strip():
                continue
            parts = line.strip().split(",")
            try:
                ab, nu, c11, c22, c23 = (float(v) for v in parts[:5])
            except ValueError:
                raise ValueError(f"{p}:{lineno}: expected 5 numbers, got {line.strip()!r}"
                                 ) from None
            rows.setdefault(ab, {})[nu] = (c11, c22, c23)
    abs_ = np.array(sorted(rows))
    table = np.empty((abs_.size, 3, 3))
    for i, ab in enumerate(abs_):
        for j, nu in enumerate(_NU_TAB):
            if nu not in rows[ab]:
                raise ValueError(f"{p}: a/b = {ab} lacks nu = {nu}")
            table[i, j] = rows[ab][nu]
    return abs_, table


def _nu_interp(c3: np.ndarray, nu: float) -> np.ndarray:
    """Parabola through (nu_k, 1/C_k), k = 0..2, evaluated at nu; returns C. c3: (3, m)."""
    inv = 1.0 / c3
    x = _NU_TAB
    out = np.zeros(c3.shape[1:])
    for k in range(3):
        lk = 1.0
        for m in range(3):
            if m != k:
                lk *= (nu - x[m]) / (x[k] - x[m])
        out += lk * inv[k]
    return 1.0 / out


def _asym_small(g: float, nu: float) -> np.ndarray:
    lam = np.log(16.0 / g**2)
    c23 = np.pi * np.sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (0.5 * lam + np.log(4.0) - 5.0))
    return np.array([np.pi**2 / (4.0 * (1.0 - nu)), np.pi**2 / 4.0, c23])


def _asym_large(g: float, nu: float) -> np.ndarray:
    lam = np.log(16.0 / g**2)
    d1 = lam - 2.0 * nu
    d2 = (1.0 - nu) * lam + 2.0 * nu
    c11 = 2.0 * np.pi / (g * d1) * (1.0 + (3.0 - np.log(4.0)) / d1)
    c22 = 2.0 * np.pi / (g * d2) * (1.0 + (1.0 - nu) * (3.0 - np.log(4.0)) / d2)
    c23 = 2.0 * np.pi / (3.0 * g**1.5 * ((1.0 - nu) * lam - 2.0 + 4.0 * nu))
    return np.array([c11, c22, c23])


def kalker_coefficients(a_over_b: float, nu: float) -> tuple[float, float, float]:
    """(C11, C22, C23) for the ellipse ratio a/b (a in the rolling direction) and nu."""
    ab = float(a_over_b)
    if not (ab > 0.0 and np.isfinite(ab)):
        raise ValueError(f"a_over_b = {a_over_b!r} must be a positive number")
    if not 0.0 <= nu < 0.5 + 1e-12:
        raise ValueError(f"nu = {nu!r} is outside the allowed range [0, 0.5]")
    abs_, table = load_kalker_table()
    per_ab = np.stack([_nu_interp(table[i].reshape(3, 3), nu) for i in range(abs_.size)])
    lo, hi = abs_[0], abs_[-1]
    if ab < lo:
        c = per_ab[0] * _asym_small(ab, nu) / _asym_small(lo, nu)
    elif ab > hi:
        c = per_ab[-1] * _asym_large(1.0 / ab, nu) / _asym_large(1.0 / hi, nu)
    else:
        la = np.log(abs_)
        c = np.array([np.interp(np.log(ab), la, per_ab[:, k]) for k in range(3)])
    return float(c[0]), float(c[1]), float(c[2])
