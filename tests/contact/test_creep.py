"""Kalker coefficients, FASTSIM and the normalised creep-force table."""

import itertools
import math

import numpy as np
import pytest

from wagon_env.contact import creep_forces, fastsim, kalker_coefficients
from wagon_env.contact.creep import (
    C_RPHI,
    C_RXI,
    DEFAULT_NX,
    DEFAULT_NY,
    creep_table_normalised,
    fastsim_normalised,
    spin_scale,
)
from wagon_env.contact.kalker import load_kalker_table

G = 8.0e10


def test_kalker_coefficients_table_nodes_nu_parabola_and_asymptotes():
    abs_, tab = load_kalker_table()
    for i in (0, 9, 18):
        for j, nu in enumerate((0.0, 0.25, 0.5)):
            assert kalker_coefficients(abs_[i], nu) == pytest.approx(tuple(tab[i, j]), rel=1e-9)
    c_mid = kalker_coefficients(1.0, 0.28)
    assert 4.12 < c_mid[0] < 5.2 and 3.67 < c_mid[1] < 3.98  # between nu = 0.25 and 0.5
    for nu in (0.0, 0.28):  # continuous at both table ends, asymptotic growth beyond
        assert kalker_coefficients(0.0999, nu) == pytest.approx(
            kalker_coefficients(0.1, nu), rel=2e-3)
        assert kalker_coefficients(10.01, nu) == pytest.approx(
            kalker_coefficients(10.0, nu), rel=2e-3)
        assert kalker_coefficients(20.0, nu)[2] > 2 * kalker_coefficients(10.0, nu)[2]
    with pytest.raises(ValueError, match="nu"):
        kalker_coefficients(1.0, 0.7)


@pytest.mark.parametrize("ab", [0.3, 1.0, 4.0])
def test_fastsim_equals_linear_theory_at_small_creepage(ab):
    b = 5e-3
    a = ab * b
    N, mu = 5e4, 0.4
    c11, c22, c23 = kalker_coefficients(ab, 0.28)
    fx, _, _ = fastsim(a, b, N, 1e-6, 0, 0, mu)
    assert fx == pytest.approx(-G * a * b * c11 * 1e-6, rel=0.02)
    _, fy, _ = fastsim(a, b, N, 0, 1e-6, 0, mu)
    assert fy == pytest.approx(-G * a * b * c22 * 1e-6, rel=0.02)
    _, fy, _ = fastsim(a, b, N, 0, 0, 1e-4, mu)
    assert fy == pytest.approx(-G * (a * b) ** 1.5 * c23 * 1e-4, rel=0.02)
    k = 0.6  # the reduction factor scales the linear force
    fx_k, _, _ = fastsim(a, b, N, 1e-6, 0, 0, mu, kalker_reduction=k)
    assert fx_k == pytest.approx(k * fx, rel=1e-3)


def test_fastsim_saturates_at_mu_n_and_opposes_creepage():
    a, b, N, mu = 6e-3, 4e-3, 5e4, 0.3
    for xi, eta in ((0.05, 0.0), (0.0, -0.05), (0.03, 0.04)):
        fx, fy, _ = fastsim(a, b, N, xi, eta, 0.0, mu)
        assert np.hypot(fx, fy) == pytest.approx(mu * N, rel=5e-3)
        # force on the wheel opposes the creepage (wheel slides forward -> force backward)
        assert fx * xi <= 0 and fy * eta <= 0
        assert fx * xi + fy * eta < 0
    fx, fy, mz = fastsim(a, b, N, 0.0, 0.0, 2.0, mu)  # spin pushes laterally and twists
    assert fy < 0 and mz < 0 and np.hypot(fx, fy) < mu * N


def test_table_matches_fastsim_everywhere(creep_table):
    """Within 1 % of mu N over the whole range (issue acceptance), corners exact: random
    points over the table box and the physical range, and dense spin sweeps across FASTSIM's
    sharp spin-saturation kink (|phi_t| ~ 1 for large a/b), the hardest place for the grid."""
    rng = np.random.default_rng(7)
    R, RP = creep_table[C_RXI], creep_table[C_RPHI]
    out = np.zeros(3)
    pts = [(sx * R, sy * R, sp * RP, ab) for sx, sy, sp in itertools.product((-1, 0, 1), repeat=3)
           for ab in (0.1, 1.0, 10.0)]
    u = rng.uniform(-1, 1, (1500, 4))
    pts += [(x * R, y * R, p * RP, np.exp(np.log(0.1) + (q + 1) * np.log(10)))
            for x, y, p, q in u]
    z = rng.standard_normal((1500, 3)) * (2.0, 2.0, 3.0)
    pts += [(x, y, p, ab) for (x, y, p), ab in zip(z, np.exp(rng.uniform(-2.3, 2.3, 1500)))]
    pts += [(xi, eta, pt, ab) for ab in (0.3, 2.0, 9.0, 10.0)
            for xi, eta in ((0.0, 0.0), (0.037, -0.01), (0.2, 0.1), (-1.0, 0.2))
            for pt in np.linspace(-3.0, 3.0, 301)]
    errs = []
    for xi, eta, pt, ab in pts:
        ph = pt / spin_scale(ab)
        creep_table_normalised(creep_table, ab, xi, eta, ph, out)
        ref = fastsim_normalised(ab, xi, eta, ph, DEFAULT_NX, DEFAULT_NY)
        errs.append(np.max(np.abs(out - np.array(ref))))
    errs = np.array(errs)
    assert errs[:81].max() < 1e-6  # corners are nodes (float32 storage: ~1e-7)
    assert errs.max() < 0.01


def test_table_forces_si_and_saturation_outside(creep_table):
    out = np.zeros(3)
    a, b, N, mu = 6e-3, 4e-3, 6e4, 0.4
    c11, _, _ = kalker_coefficients(a / b, 0.28)
    creep_forces(creep_table, a, b, N, 1e-5, 0.0, 0.0, mu, G, out)
    k = creep_table[11]  # header C_REDUCTION of the session table
    assert out[0] == pytest.approx(-k * G * a * b * c11 * 1e-5, rel=0.01)
    ref = fastsim(a, b, N, 2e-3, -1e-3, 0.3, mu, kalker_reduction=k)
    creep_forces(creep_table, a, b, N, 2e-3, -1e-3, 0.3, mu, G, out)
    assert np.allclose(out[:2], ref[:2], atol=0.012 * mu * N)
    for xi, eta in ((0.5, 0.0), (-0.3, 0.4), (0.0, -1.0)):  # far outside: full sliding
        creep_forces(creep_table, a, b, N, xi, eta, 0.0, mu, G, out)
        assert np.hypot(out[0], out[1]) == pytest.approx(mu * N, rel=0.01)
        assert out[0] * xi <= 1e-9 and out[1] * eta <= 1e-9
    creep_forces(creep_table, a, b, 0.0, 0.01, 0.0, 0.0, mu, G, out)
    assert np.all(out == 0.0)


def _grid_pos_reference(x, c, umax, n, half):
    """Cell and weight on a mapped axis, written out plainly (no precomputed nodes)."""
    u0, du = (0.0, umax / (n - 1)) if half else (-umax, 2.0 * umax / (n - 1))
    v = min(max((x / (c + abs(x)) - u0) / du, 0.0), n - 1.000001)
    i = int(v)
    ua = u0 + i * du
    ub = ua + du
    xa, xb = c * ua / (1.0 - abs(ua)), c * ub / (1.0 - abs(ub))
    return i, min(max((x - xa) / (xb - xa), 0.0), 1.0)


def _lookup_reference(creep, ab, xi_n, eta_n, phi_n):
    """The 4-D multilinear table lookup with its symmetries and saturation, in plain Python
    (the formula the numba lookup must reproduce float for float)."""
    from wagon_env.contact import creep as C

    ft = creep[int(creep[C.C_OFF_F]):].view(np.float32)
    n, nph, nab = int(creep[C.C_NXI]), int(creep[C.C_NPHI]), int(creep[C.C_NAB])
    sx, sy = (-1.0 if xi_n < 0.0 else 1.0), (-1.0 if eta_n < 0.0 else 1.0)
    xi_n, eta_n, phi_n = abs(xi_n), abs(eta_n), (-phi_n if eta_n < 0.0 else phi_n)
    m, w = max(xi_n, eta_n), 1.0
    if m > creep[C_RXI]:
        w = creep[C_RXI] / m
        xi_n, eta_n = xi_n * w, eta_n * w
    i, ti = _grid_pos_reference(xi_n, creep[C.C_CXI], creep[C.C_UXI], n, True)
    j, tj = _grid_pos_reference(eta_n, creep[C.C_CXI], creep[C.C_UXI], n, True)
    phi_t = min(max(phi_n * np.sqrt(1.0 + 1.0 / (ab * ab)), -creep[C_RPHI]), creep[C_RPHI])
    k, tk = _grid_pos_reference(phi_t, creep[C.C_CPHI], creep[C.C_UPHI], nph, False)
    v = min(max((math.log(ab) - creep[C.C_LAB0]) / creep[C.C_DLAB], 0.0), nab - 1.000001)
    la = int(v)
    tl = v - la
    s_ab, f = 3 * nab, [0.0, 0.0, 0.0]
    s_ph = nph * s_ab
    s_eta = n * s_ph
    for di, dj, dk, dl in itertools.product((0, 1), repeat=4):
        wl = (ti if di else 1.0 - ti) * (tj if dj else 1.0 - tj)
        wl = wl * (tk if dk else 1.0 - tk) * (tl if dl else 1.0 - tl)
        o = (i + di) * s_eta + (j + dj) * s_ph + (k + dk) * s_ab + (la + dl) * 3
        for c in range(3):
            f[c] += wl * float(ft[o + c])
    if w < 1.0:
        h = np.sqrt(xi_n * xi_n + eta_n * eta_n)
        f = [w * f[0] - (1.0 - w) * xi_n / h, w * f[1] - (1.0 - w) * eta_n / h, w * f[2]]
    return sx * f[0], sy * f[1], sy * f[2]


@pytest.fixture(scope="module")
def small_grid_table():
    from wagon_env.contact.creep import build_creep_table, table_grid

    return build_creep_table(grid=table_grid(n_xi=6, n_phi=9, n_ab=3), nx=4, ny=4)


@pytest.mark.parametrize("which", ["default grid", "other grid"])
def test_table_lookup_equals_the_plain_formula_bit_for_bit(which, creep_table,
                                                           small_grid_table):
    """The numba lookup (unsigned offsets; node coordinates tabulated for the default grid,
    computed for any other) returns exactly the floats of the plain formula: inside, on node
    lines, saturated, both signs."""
    from wagon_env.contact.creep import table_axes

    tab = creep_table if which == "default grid" else small_grid_table
    axes = table_axes(tab)
    rng = np.random.default_rng(11)
    pts = [(np.exp(rng.uniform(-2.6, 2.6)), *(rng.standard_cauchy(3) * rng.choice(
        [1e-3, 0.1, 1.0, 10.0], 3))) for _ in range(400)]
    pts += [(rng.choice(axes["a_over_b"]), rng.choice(axes["xi_n"]),
             -rng.choice(axes["eta_n"]), rng.choice(axes["phi_n"])) for _ in range(40)]
    out3 = np.zeros(3)
    for ab, xi_n, eta_n, phi_n in pts:
        creep_table_normalised(tab, ab, xi_n, eta_n, phi_n, out3)
        assert tuple(out3) == _lookup_reference(tab, ab, xi_n, eta_n, phi_n)


def test_tabulated_axis_nodes_are_the_computed_ones(creep_table):
    """The compile-time node tables belong to the default grid's header and hold the floats
    the lookup would compute (cell node x_a and width x_b - x_a)."""
    from wagon_env.contact import creep as C

    for n_slot, c_slot, u_slot, half, want in (
            (C.C_NXI, C.C_CXI, C.C_UXI, True, (C.XI_AXIS_N, C.XI_AXIS_C, C.XI_AXIS_UMAX)),
            (C.C_NPHI, C.C_CPHI, C.C_UPHI, False,
             (C.PHI_AXIS_N, C.PHI_AXIS_C, C.PHI_AXIS_UMAX))):
        n, c, umax = int(creep_table[n_slot]), creep_table[c_slot], creep_table[u_slot]
        assert (n, c, umax) == want
        xa, width = C.axis_nodes(n, c, umax, half)
        nodes_a, nodes_d = (C.XI_NODES_A, C.XI_NODES_D) if half else (C.PHI_NODES_A,
                                                                       C.PHI_NODES_D)
        np.testing.assert_array_equal(xa, nodes_a)
        np.testing.assert_array_equal(width, nodes_d)
        u0, du = (0.0, umax / (n - 1)) if half else (-umax, 2.0 * umax / (n - 1))
        for i in range(n - 1):
            ua = u0 + i * du
            ub = ua + du
            x_a = c * ua / (1.0 - abs(ua))
            assert (xa[i], width[i]) == (x_a, c * ub / (1.0 - abs(ub)) - x_a)
