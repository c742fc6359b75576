"""Hertz normal contact of wheel and rail: semi-axes and normal stiffness (Johnson 1985, ch. 4).

Relative curvatures A (rolling direction x) and B (lateral y), both > 0:
``A = (1/R_wx + 1/R_rx)/2``, ``B = (1/R_wy + 1/R_ry)/2``. With the long semi-axis along the
smaller curvature, eccentricity ``e^2 = 1 - (short/long)^2`` solves

    B'/A' = [E(e)/(1 - e^2) - K(e)] / [K(e) - E(e)]      (A' = min(A, B), B' = max(A, B))

and, with ``E* = E / (2 (1 - nu^2))`` for equal materials,

    long^3 = 3 N (K - E) / (2 pi E* e^2 A'),   approach  delta = 3 N K / (2 pi E* long).

So ``long = c_long N^(1/3)`` and ``N = K_H delta^(3/2)`` with ``K_H = (2 pi E* c_long / 3K)^1.5``.
``a`` is always the semi-axis in the rolling direction: ``a`` = long when ``A <= B``.

K(e), E(e) are evaluated with scipy once, into a table over ``ln(B'/A')``; the evaluation
(:func:`hertz_coefficients`) is numba, for table generation and the time loop alike.
"""

from __future__ import annotations

import numpy as np

from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout

E_STEEL = 210.0e9  # Pa
NU_STEEL = 0.28
Q_MAX = 1.0e3  # largest tabulated curvature ratio B'/A'; beyond it the ratio is clamped
_N_TAB = 2001

#: header of the Hertz table; then f_long, ratio and K, ``n`` nodes each
HERTZ_HEADER = NamedLayout([
    Block("lnq0", 1, "-", description="ln(B'/A') of the first node"),
    Block("dlnq", 1, "-", description="node step in ln(B'/A')"),
    Block("n", 1, "-", description="number of nodes"),
])
HT_LNQ0, HT_DLNQ = HERTZ_HEADER.index("lnq0"), HERTZ_HEADER.index("dlnq")
HT_N = HERTZ_HEADER.index("n")
HT_DATA = HERTZ_HEADER.size  # f_long at HT_DATA, ratio at HT_DATA + n, K at HT_DATA + 2 n


def build_hertz_table(n: int = _N_TAB, q_max: float = Q_MAX) -> np.ndarray:
    """Table ``[lnq0, dlnq, n, f_long(n), ratio(n), K(n)]`` over ln(B'/A') in [0, ln q_max].

    ``f_long = ((K - E)/e^2)^(1/3)``, ``ratio = short/long = sqrt(1 - e^2)``.
    """
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipk

    def q_of_m(m: float) -> float:
        if m < 1e-8:
            return 1.0 + 0.75 * m  # series: q = 1 + 3m/4 + O(m^2)
        k, e = ellipk(m), ellipe(m)
        return (e / (1.0 - m) - k) / (k - e)

    lnq = np.linspace(0.0, np.log(q_max), n)
    f_long = np.empty(n)
    ratio = np.empty(n)
    kk = np.empty(n)
    for i, lq in enumerate(lnq):
        q = np.exp(lq)
        if i == 0:
            m = 0.0
        else:
            m = brentq(lambda mm, q=q: q_of_m(mm) - q, 1e-12, 1.0 - 1e-15, xtol=1e-15,
                       rtol=1e-14)
        k, e = ellipk(m), ellipe(m)
        f_long[i] = (np.pi / 4.0) ** (1.0 / 3.0) if m < 1e-10 else ((k - e) / m) ** (1.0 / 3.0)
        ratio[i] = np.sqrt(1.0 - m)
        kk[i] = k
    head = np.zeros(HT_DATA)
    head[HT_LNQ0] = 0.0
    head[HT_DLNQ] = lnq[1] - lnq[0]
    head[HT_N] = float(n)
    return np.concatenate([head, f_long, ratio, kk])


@njit(cache=True, error_model="numpy")
def hertz_coefficients(tab, A, B, e_star):
    """(a_coef, b_coef, K_H): a = a_coef N^(1/3), b = b_coef N^(1/3), N = K_H delta^1.5.

    ``A``, ``B`` relative curvatures (1/m) in the rolling and lateral direction; both must be
    > 0 (the caller clamps conformal cases). ``e_star`` = E/(2(1-nu^2)) (Pa).
    """
    n = int(tab[HT_N])
    if A <= B:
        small = A
        q = B / A
    else:
        small = B
        q = A / B
    lq = np.log(q)
    u = (lq - tab[HT_LNQ0]) / tab[HT_DLNQ]
    if u < 0.0:
        u = 0.0
    if u > n - 1.000001:
        u = n - 1.000001
    i = int(u)
    t = u - i
    f0 = HT_DATA + i          # f_long of node i
    r0 = HT_DATA + n + i      # ratio of node i
    k0 = HT_DATA + 2 * n + i  # K of node i
    f = tab[f0] * (1.0 - t) + tab[f0 + 1] * t
    rat = tab[r0] * (1.0 - t) + tab[r0 + 1] * t
    kk = tab[k0] * (1.0 - t) + tab[k0 + 1] * t
    c_long = f * (3.0 / (2.0 * np.pi * e_star * small)) ** (1.0 / 3.0)
    c_short = c_long * rat
    kh = (2.0 * np.pi * e_star * c_long / (3.0 * kk)) ** 1.5
    if A <= B:
        return c_long, c_short, kh
    return c_short, c_long, kh


def e_star_of(E: float = E_STEEL, nu: float = NU_STEEL) -> float:
    """Contact modulus of two bodies of the same steel: E / (2 (1 - nu^2))."""
    return E / (2.0 * (1.0 - nu * nu))


def hertz_ellipse(A: float, B: float, normal_force: float, E: float = E_STEEL,
                  nu: float = NU_STEEL, tab: np.ndarray | None = None
                  ) -> tuple[float, float, float]:
    """(a, b, delta) in m for relative curvatures A, B (1/m) and load N (Python helper)."""
    tab = build_hertz_table() if tab is None else tab
    ac, bc, kh = hertz_coefficients(tab, float(A), float(B), e_star_of(E, nu))
    n13 = normal_force ** (1.0 / 3.0)
    return ac * n13, bc * n13, (normal_force / kh) ** (2.0 / 3.0)
