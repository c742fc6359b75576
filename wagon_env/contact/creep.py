"""Tangential contact: FASTSIM (Kalker's simplified theory) and a normalised creep-force table.

Conventions. Contact frame: x rolling direction, y lateral (in the tangent plane), z normal.
Creepages ``xi = (v_wheel,x - v_rail,x)/V``, ``eta = (v_wheel,y - v_rail,y)/V`` (rigid slip of
the wheel over the rail, divided by the rolling speed V), spin ``phi = (omega_wheel,z -
omega_rail,z)/V`` [1/m]. Forces are those ON THE WHEEL and oppose the creepage: in the linear
range ``Fx = -G a b C11 xi``, ``Fy = -G a b (C22 eta + sqrt(ab) C23 phi)`` (Kalker 1990).

FASTSIM (Kalker 1982) with three flexibilities ``L1 = 8a/(3 C11 G)``, ``L2 = 8a/(3 C22 G)``,
``L3 = pi a sqrt(a/b)/(4 C23 G)`` and the parabolic traction bound
``mu p(x, y) = mu 2N/(pi a b) (1 - x^2/a^2 - y^2/b^2)``. In the coordinates ``x/a``, ``y/b``
and with tractions in units of ``mu N/(a b)`` the problem depends only on

    xi_n = G a b C11 xi / (mu N),  eta_n = G a b C22 eta / (mu N),
    phi_n = G (ab)^1.5 C23 phi / (mu N),  and a/b,

and the outputs are ``Fx/(mu N)``, ``Fy/(mu N)``, ``Mz/(mu N sqrt(ab))``: the table over
(xi_n, eta_n, phi_n, a/b) is load-, friction- and modulus-independent. The Kalker reduction
factor ``k`` (``C_ii -> k C_ii``; stored in the table header, overridable per call) enters only
the normalisation. Outside the table: for ``max(|xi_n|, |eta_n|) > R`` the force is blended
from the table edge (same direction in the normalised creepage plane) to full sliding
``-mu N (xi_n, eta_n)/|(xi_n, eta_n)|`` (the full-slip direction of FASTSIM), weight R/max;
the spin axis of the table is ``phi_t = phi_n sqrt(1 + (b/a)^2)`` and ``|phi_t|`` beyond its
range is clamped (the spin contribution saturates); a/b is clamped
to the table (the Kalker coefficients are not: they follow the asymptotes).
"""

from __future__ import annotations

import numpy as np
from numba import get_num_threads, prange

from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout

from .kalker import kalker_coefficients

#: creep table header (padded: the table data start at C_SIZE)
CREEP_HEADER = NamedLayout([
    Block("version", 1, "-"),
    Block("n_xi", 1, "-", description="same grid for xi_n and eta_n"),
    Block("c_xi", 1, "-", description="mapping u = x / (c + |x|)"),
    Block("u_xi", 1, "-", description="u_max"),
    Block("n_phi", 1, "-"), Block("c_phi", 1, "-"), Block("u_phi", 1, "-"),
    Block("n_ab", 1, "-"),
    Block("lab0", 1, "-", description="ln(a/b) of the first node"),
    Block("dlab", 1, "-"),
    Block("nu", 1, "-", description="Poisson's ratio"),
    Block("reduction", 1, "-"),
    Block("n_kc", 1, "-", description="Kalker-coefficient grid over ln(a/b)"),
    Block("lkc0", 1, "-"), Block("dlkc", 1, "-"),
    Block("off_kc", 1, "-"), Block("off_f", 1, "-"),
    Block("r_xi", 1, "-", description="range R of xi_n, eta_n"),
    Block("r_phi", 1, "-"),
    Block("reserved", 5, "-"),
])
C_VERSION = CREEP_HEADER.index("version")
C_NXI, C_CXI, C_UXI = (CREEP_HEADER.index("n_xi"), CREEP_HEADER.index("c_xi"),
                       CREEP_HEADER.index("u_xi"))
C_NPHI, C_CPHI, C_UPHI = (CREEP_HEADER.index("n_phi"), CREEP_HEADER.index("c_phi"),
                          CREEP_HEADER.index("u_phi"))
C_NAB, C_LAB0, C_DLAB = (CREEP_HEADER.index("n_ab"), CREEP_HEADER.index("lab0"),
                         CREEP_HEADER.index("dlab"))
C_NU, C_REDUCTION = CREEP_HEADER.index("nu"), CREEP_HEADER.index("reduction")
C_NKC, C_LKC0, C_DLKC = (CREEP_HEADER.index("n_kc"), CREEP_HEADER.index("lkc0"),
                         CREEP_HEADER.index("dlkc"))
C_OFF_KC, C_OFF_F = CREEP_HEADER.index("off_kc"), CREEP_HEADER.index("off_f")
C_RXI, C_RPHI = CREEP_HEADER.index("r_xi"), CREEP_HEADER.index("r_phi")
C_SIZE = CREEP_HEADER.size

#: the ``out3`` of :func:`creep_forces` / :func:`creep_table_normalised`: the creep forces
#: on the wheel (normalised by mu N, and mu N sqrt(ab) for the moment, in the latter)
CREEP_FORCES = NamedLayout([Block("fx", 1, "N"), Block("fy", 1, "N"), Block("mz", 1, "N m")])
CF_X, CF_Y, CF_MZ = CREEP_FORCES.index("fx"), CREEP_FORCES.index("fy"), CREEP_FORCES.index("mz")
CREEP_VERSION = 2.0  # 2: forces stored as float32 pairs packed in the float64 array

# unsigned offsets: numba indexes an array with an unsigned integer without the code that
# wraps negative indices around (about a tenth of the table lookup); all offsets are >= 0
_U1, _U2, _U3, _U4, _U5 = (np.uint64(k) for k in range(1, 6))

DEFAULT_NX = 20  # FASTSIM elements per strip
DEFAULT_NY = 20  # FASTSIM strips


@njit(cache=True, error_model="numpy")
def fastsim_normalised(ab, xi_n, eta_n, phi_n, nx, ny):
    """FASTSIM in normalised form: (Fx/(mu N), Fy/(mu N), Mz/(mu N sqrt(ab)))."""
    kx = 0.375 * xi_n
    ky = 0.375 * eta_n
    ks = 4.0 / np.pi * phi_n
    boa = 1.0 / ab
    sa = np.sqrt(ab)
    fx = 0.0
    fy = 0.0
    mz = 0.0
    dyh = 2.0 / ny
    for j in range(ny):
        yh = -1.0 + (j + 0.5) * dyh
        ah = np.sqrt(1.0 - yh * yh)
        dxh = 2.0 * ah / nx
        px = 0.0
        py = 0.0
        x0 = ah  # tractions live at the element midpoints; the first step is half an element
        h = 0.5 * dxh
        for _ in range(nx):
            x1 = x0 - h
            xm = 0.5 * (x0 + x1)
            qx = px - (kx - ks * boa * yh) * h
            qy = py - (ky + ks * xm) * h
            g = (2.0 / np.pi) * (ah * ah - x1 * x1)
            q = np.sqrt(qx * qx + qy * qy)
            if q > g:
                sc = g / q
                qx *= sc
                qy *= sc
            fx += qx * dxh * dyh
            fy += qy * dxh * dyh
            mz += (x1 * qy * sa - yh * qx / sa) * dxh * dyh
            px = qx
            py = qy
            x0 = x1
            h = dxh
    return fx, fy, mz


@njit(cache=True, error_model="numpy")
def _fastsim_si(a, b, normal_force, xi, eta, phi, mu, G, c11, c22, c23, nx, ny):
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0 or mu <= 0.0:
        return 0.0, 0.0, 0.0
    mun = mu * normal_force
    gab = G * a * b
    fx, fy, mz = fastsim_normalised(a / b, gab * c11 * xi / mun, gab * c22 * eta / mun,
                                    G * (a * b) ** 1.5 * c23 * phi / mun, nx, ny)
    return fx * mun, fy * mun, mz * mun * np.sqrt(a * b)


def fastsim(a: float, b: float, normal_force: float, xi: float, eta: float, phi: float,
            mu: float, G: float = 8.0e10, nu: float = 0.28, kalker_reduction: float = 1.0,
            nx: int = DEFAULT_NX, ny: int = DEFAULT_NY) -> tuple[float, float, float]:
    """FASTSIM creep forces (Fx, Fy, Mz) ON THE WHEEL in N, N, Nm (SI; phi in 1/m).

    ``a`` rolling-direction semi-axis, ``b`` lateral [m]; Kalker coefficients from a/b and nu,
    multiplied by ``kalker_reduction``. The numba kernel is :func:`fastsim_kernel`.
    """
    c11, c22, c23 = kalker_coefficients(a / b, nu)
    k = kalker_reduction
    return _fastsim_si(a, b, normal_force, xi, eta, phi, mu, G, k * c11, k * c22, k * c23,
                       nx, ny)


fastsim_kernel = _fastsim_si  # numba: (a, b, N, xi, eta, phi, mu, G, C11, C22, C23, nx, ny)


# --- table -----------------------------------------------------------------------------------
def table_grid(n_xi: int = 35, r_xi: float = 10.0, c_xi: float = 3.0, n_phi: int = 241,
               r_phi: float = 20.0, c_phi: float = 2.0, n_ab: int = 23, ab_min: float = 0.1,
               ab_max: float = 10.0) -> dict:
    """Grid description (all that defines a table besides nu and the FASTSIM resolution).

    ``n_xi`` nodes on the half axis 0..r_xi (xi_n and eta_n), ``n_phi`` on -r_phi..r_phi, both
    uniform in ``u = x/(c + |x|)`` (dense near zero); ``n_ab`` nodes uniform in ln(a/b).
    """
    return {"n_xi": n_xi, "r_xi": r_xi, "c_xi": c_xi, "n_phi": n_phi, "r_phi": r_phi,
            "c_phi": c_phi, "n_ab": n_ab, "ab_min": ab_min, "ab_max": ab_max}


def _axis(n, r, c, half=False):
    umax = r / (c + r)
    u = np.linspace(0.0 if half else -umax, umax, n)
    return u, c * u / (1.0 - np.abs(u)), umax


def build_creep_table(nu: float = 0.28, kalker_reduction: float = 1.0, grid: dict | None = None,
                      nx: int = DEFAULT_NX, ny: int = DEFAULT_NY, progress=None) -> np.ndarray:
    """Flat creep table: header (C_*), Kalker coefficients over ln(a/b), normalised forces."""
    g = table_grid() if grid is None else table_grid(**grid)
    u_xi, xs, umax_xi = _axis(g["n_xi"], g["r_xi"], g["c_xi"], half=True)
    u_ph, ps, umax_ph = _axis(g["n_phi"], g["r_phi"], g["c_phi"])
    lab = np.linspace(np.log(g["ab_min"]), np.log(g["ab_max"]), g["n_ab"])
    # Kalker coefficients on a fine ln(a/b) grid 0.01..100 (asymptotes outside 0.1..10)
    lkc = np.linspace(np.log(0.01), np.log(100.0), 801)
    kc = np.array([kalker_coefficients(np.exp(v), nu) for v in lkc])
    forces = np.zeros((xs.size, xs.size, ps.size, lab.size, 3))
    # rows per parallel call: a multiple of the thread count (3 rows on 2 threads idle one
    # a third of the time), about 10 calls for the progress bar
    threads = get_num_threads()
    chunk = threads * max(1, xs.size // (10 * threads))
    for i0 in range(0, xs.size, chunk):
        sl = slice(i0, min(i0 + chunk, xs.size))
        sub = np.zeros((sl.stop - sl.start, xs.size, ps.size, lab.size, 3))
        _fill_table_rows(xs[sl], xs, ps, np.exp(lab), nx, ny, sub)
        forces[sl] = sub
        if progress is not None:
            progress.update(sl.stop - sl.start)
    head = np.zeros(C_SIZE)
    head[C_VERSION] = CREEP_VERSION
    head[C_NXI] = xs.size
    head[C_CXI] = g["c_xi"]
    head[C_UXI] = umax_xi
    head[C_NPHI] = ps.size
    head[C_CPHI] = g["c_phi"]
    head[C_UPHI] = umax_ph
    head[C_NAB] = lab.size
    head[C_LAB0] = lab[0]
    head[C_DLAB] = lab[1] - lab[0]
    head[C_NU] = nu
    head[C_REDUCTION] = kalker_reduction
    head[C_NKC] = lkc.size
    head[C_LKC0] = lkc[0]
    head[C_DLKC] = lkc[1] - lkc[0]
    head[C_OFF_KC] = C_SIZE
    head[C_OFF_F] = C_SIZE + kc.size
    head[C_RXI] = g["r_xi"]
    head[C_RPHI] = g["r_phi"]
    # the normalised forces (|f| <= ~1.5) are stored in float32 (relative rounding 6e-8, far
    # below the 1 % interpolation target), packed two per float64 slot: half the memory,
    # twice the nodes on the spin axis within the 100 MB budget
    packed = forces.astype(np.float32).ravel()
    if packed.size % 2:
        packed = np.concatenate([packed, np.zeros(1, dtype=np.float32)])
    return np.concatenate([head, kc.ravel(), packed.view(np.float64)])


@njit(cache=True, error_model="numpy")
def _fastsim_lanes(ab, xi_n, eta_n, phi_n, nx, ny, out):
    """:func:`fastsim_normalised` of ``n = phi_n.size`` problems with the same a/b at once.

    Each problem's arithmetic and summation order is exactly that of
    :func:`fastsim_normalised` (bit-identical results); interleaving the independent
    traction chains (px -> qx -> sqrt -> g/q -> px) of the problems hides their latency and
    lets LLVM vectorise across them, and the strip geometry is computed once for all.
    ``out`` (n, 3) receives (Fx/(mu N), Fy/(mu N), Mz/(mu N sqrt(ab))).
    """
    n = phi_n.shape[0]
    kx = np.empty(n)
    ky = np.empty(n)
    ks = np.empty(n)
    px = np.empty(n)
    py = np.empty(n)
    fx = np.zeros(n)
    fy = np.zeros(n)
    mz = np.zeros(n)
    for lane in range(n):
        kx[lane] = 0.375 * xi_n[lane]
        ky[lane] = 0.375 * eta_n[lane]
        ks[lane] = 4.0 / np.pi * phi_n[lane]
    boa = 1.0 / ab
    sa = np.sqrt(ab)
    dyh = 2.0 / ny
    for j in range(ny):
        yh = -1.0 + (j + 0.5) * dyh
        ah = np.sqrt(1.0 - yh * yh)
        dxh = 2.0 * ah / nx
        for lane in range(n):
            px[lane] = 0.0
            py[lane] = 0.0
        x0 = ah
        h = 0.5 * dxh
        for _ in range(nx):
            x1 = x0 - h
            xm = 0.5 * (x0 + x1)
            g = (2.0 / np.pi) * (ah * ah - x1 * x1)
            for lane in range(n):
                qx = px[lane] - (kx[lane] - ks[lane] * boa * yh) * h
                qy = py[lane] - (ky[lane] + ks[lane] * xm) * h
                q = np.sqrt(qx * qx + qy * qy)
                if q > g:
                    sc = g / q
                    qx *= sc
                    qy *= sc
                fx[lane] += qx * dxh * dyh
                fy[lane] += qy * dxh * dyh
                mz[lane] += (x1 * qy * sa - yh * qx / sa) * dxh * dyh
                px[lane] = qx
                py[lane] = qy
            x0 = x1
            h = dxh
    for lane in range(n):
        out[lane, 0] = fx[lane]
        out[lane, 1] = fy[lane]
        out[lane, 2] = mz[lane]


@njit(cache=True, parallel=True, error_model="numpy")
def _fill_table_rows(xrows, xs, ps, abs_, nx, ny, out):
    """Table rows ``out[i] = FASTSIM(xrows[i], xs[j], ps[k], abs_[m])``: the whole spin axis
    of one (xi_n, eta_n, a/b) in one :func:`_fastsim_lanes` call (LLVM vectorises across it
    from 16 problems on)."""
    nph = ps.shape[0]
    for i in prange(xrows.shape[0]):
        xi_l = np.empty(nph)
        eta_l = np.empty(nph)
        phi_l = np.empty(nph)
        res = np.empty((nph, 3))
        for j in range(xs.shape[0]):
            for m in range(abs_.shape[0]):
                scale = spin_scale(abs_[m])
                for k in range(nph):
                    xi_l[k] = xrows[i]
                    eta_l[k] = xs[j]
                    phi_l[k] = ps[k] / scale
                _fastsim_lanes(abs_[m], xi_l, eta_l, phi_l, nx, ny, res)
                for k in range(nph):
                    out[i, j, k, m, 0] = res[k, 0]
                    out[i, j, k, m, 1] = res[k, 1]
                    out[i, j, k, m, 2] = res[k, 2]


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def spin_scale(ab):
    """Table spin axis is phi_t = phi_n sqrt(1 + (b/a)^2): for slender a/b << 1 the spin term
    of the longitudinal traction grows like (b/a) phi_n; this keeps the axis O(1)-scaled."""
    return np.sqrt(1.0 + 1.0 / (ab * ab))


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def kalker_from_log(creep, lab):
    """(C11, C22, C23) at ln(a/b) = ``lab`` from the table's Kalker grid."""
    n = int(creep[C_NKC])
    u = (lab - creep[C_LKC0]) / creep[C_DLKC]
    if u < 0.0:
        u = 0.0
    if u > n - 1.000001:
        u = n - 1.000001
    i = int(u)
    t = u - i
    o = np.uint64(int(creep[C_OFF_KC]) + 3 * i)  # unsigned: no negative-index wraparound
    return ((1.0 - t) * creep[o] + t * creep[o + _U3],
            (1.0 - t) * creep[o + _U1] + t * creep[o + _U4],
            (1.0 - t) * creep[o + _U2] + t * creep[o + _U5])


def axis_nodes(n: int, c: float, umax: float, half: bool) -> tuple[np.ndarray, np.ndarray]:
    """Lower node ``x_a`` and width ``x_b - x_a`` of every cell of a mapped table axis, with
    the floats :func:`_grid_pos` computes them from (``u_a = u0 + i du``, ``u_b = u_a + du``)."""
    u0, du = (0.0, umax / (n - 1)) if half else (-umax, 2.0 * umax / (n - 1))
    ua = u0 + np.arange(n - 1) * du
    ub = ua + du
    xa = c * ua / (1.0 - np.abs(ua))
    return xa, c * ub / (1.0 - np.abs(ub)) - xa


def _default_axes() -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(n, c, u_max) of the xi_n/eta_n and the spin axis of the default grid."""
    g = table_grid()
    xi = (g["n_xi"], g["c_xi"], _axis(g["n_xi"], g["r_xi"], g["c_xi"], half=True)[2])
    phi = (g["n_phi"], g["c_phi"], _axis(g["n_phi"], g["r_phi"], g["c_phi"])[2])
    return xi, phi


# node coordinates of the default grid (every shipped contact model uses it) as compile-time
# constants: two divisions less per axis and lookup; a table with another grid computes them
(XI_AXIS_N, XI_AXIS_C, XI_AXIS_UMAX), (PHI_AXIS_N, PHI_AXIS_C, PHI_AXIS_UMAX) = _default_axes()
XI_NODES_A, XI_NODES_D = axis_nodes(XI_AXIS_N, XI_AXIS_C, XI_AXIS_UMAX, True)
PHI_NODES_A, PHI_NODES_D = axis_nodes(PHI_AXIS_N, PHI_AXIS_C, PHI_AXIS_UMAX, False)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _grid_pos(x, c, umax, n, half, nodes_a, nodes_d, tabulated):
    """Cell index from the mapped coordinate u = x/(c+|x|); weight linear in x itself.
    ``tabulated``: the cell's node and width from ``nodes_a``, ``nodes_d`` (:func:`axis_nodes`
    of this axis), else computed (same floats)."""
    u = x / (c + abs(x))
    if half:
        u0 = 0.0
        du = umax / (n - 1)
    else:
        u0 = -umax
        du = 2.0 * umax / (n - 1)
    v = (u - u0) / du
    if v < 0.0:
        v = 0.0
    if v > n - 1.000001:
        v = n - 1.000001
    i = int(v)
    if tabulated:
        xa = nodes_a[np.uint64(i)]
        width = nodes_d[np.uint64(i)]
    else:
        ua = u0 + i * du
        ub = ua + du
        xa = c * ua / (1.0 - abs(ua))
        width = c * ub / (1.0 - abs(ub)) - xa
    t = (x - xa) / width
    if t < 0.0:
        t = 0.0
    if t > 1.0:
        t = 1.0
    return i, t


@njit(cache=True, error_model="numpy", inline="always")
def creep_force_nodes(creep):
    """The float32 node forces of the table (a view; see :func:`build_creep_table`). Kernels
    take it once per call and pass it on: a view made per contact point costs reference
    counting in the time loop."""
    return creep[int(creep[C_OFF_F]):].view(np.float32)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _table_interp(creep, ft, ab, lab, xi_n, eta_n, phi_n):
    """4-D multilinear interpolation of the table at xi_n, eta_n in [0, R] (see
    :func:`creep_table_lookup`)."""
    n = int(creep[C_NXI])
    nph = int(creep[C_NPHI])
    nab = int(creep[C_NAB])
    cx = creep[C_CXI]
    ux = creep[C_UXI]
    tab = n == XI_AXIS_N and cx == XI_AXIS_C and ux == XI_AXIS_UMAX
    i, ti = _grid_pos(xi_n, cx, ux, n, True, XI_NODES_A, XI_NODES_D, tab)
    j, tj = _grid_pos(eta_n, cx, ux, n, True, XI_NODES_A, XI_NODES_D, tab)
    phi_t = phi_n * spin_scale(ab)
    rp = creep[C_RPHI]
    if phi_t > rp:
        phi_t = rp
    elif phi_t < -rp:
        phi_t = -rp
    cp = creep[C_CPHI]
    up = creep[C_UPHI]
    tab = nph == PHI_AXIS_N and cp == PHI_AXIS_C and up == PHI_AXIS_UMAX
    k, tk = _grid_pos(phi_t, cp, up, nph, False, PHI_NODES_A, PHI_NODES_D, tab)
    v = (lab - creep[C_LAB0]) / creep[C_DLAB]
    if v < 0.0:
        v = 0.0
    if v > nab - 1.000001:
        v = nab - 1.000001
    la = int(v)
    tl = v - la
    s3 = 3
    s_ab = nab * s3
    s_ph = nph * s_ab
    s_eta = n * s_ph
    base = i * s_eta + j * s_ph + k * s_ab + la * s3
    f0 = 0.0
    f1 = 0.0
    f2 = 0.0
    for di in range(2):
        wi = ti if di else 1.0 - ti
        for dj in range(2):
            wj = wi * (tj if dj else 1.0 - tj)
            for dk in range(2):
                wk = wj * (tk if dk else 1.0 - tk)
                for dl in range(2):
                    wl = wk * (tl if dl else 1.0 - tl)
                    o = np.uint64(base + di * s_eta + dj * s_ph + dk * s_ab + dl * s3)
                    f0 += wl * ft[o]
                    f1 += wl * ft[o + _U1]
                    f2 += wl * ft[o + _U2]
    return f0, f1, f2


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def creep_table_lookup(creep, ft, ab, lab, xi_n, eta_n, phi_n):
    """Normalised (Fx/muN, Fy/muN, Mz/(muN sqrt(ab))) from the table, 4-D multilinear;
    ``ft`` = :func:`creep_force_nodes`, ``lab`` = ln(a/b)."""
    # symmetries of FASTSIM (exact, also discretised): (-xi, eta, phi) -> (-Fx, Fy, Mz) and
    # (xi, -eta, -phi) -> (Fx, -Fy, -Mz); the table holds xi_n >= 0, eta_n >= 0 only
    sx = 1.0
    if xi_n < 0.0:
        sx = -1.0
        xi_n = -xi_n
    sy = 1.0
    if eta_n < 0.0:
        sy = -1.0
        eta_n = -eta_n
        phi_n = -phi_n
    r = creep[C_RXI]
    m = max(xi_n, eta_n)
    if m > r:  # its own path: the division r/m stays off the common one
        w = r / m
        xi_n *= w
        eta_n *= w
        f0, f1, f2 = _table_interp(creep, ft, ab, lab, xi_n, eta_n, phi_n)
        if w < 1.0:
            h = np.sqrt(xi_n * xi_n + eta_n * eta_n)  # scaled creepage, direction unchanged
            f0 = w * f0 - (1.0 - w) * xi_n / h
            f1 = w * f1 - (1.0 - w) * eta_n / h
            f2 = w * f2
    else:
        f0, f1, f2 = _table_interp(creep, ft, ab, lab, xi_n, eta_n, phi_n)
    return sx * f0, sy * f1, sy * f2


@njit(cache=True, error_model="numpy")
def creep_table_normalised(creep, ab, xi_n, eta_n, phi_n, out3):
    """Normalised (Fx/muN, Fy/muN, Mz/(muN sqrt(ab))) from the table, 4-D multilinear."""
    out3[CF_X], out3[CF_Y], out3[CF_MZ] = creep_table_lookup(
        creep, creep_force_nodes(creep), ab, np.log(ab), xi_n, eta_n, phi_n)


@njit(cache=True, error_model="numpy")
def creep_forces(creep, a, b, normal_force, xi, eta, phi, mu, G, out3):
    """Creep forces ON THE WHEEL (Fx, Fy, Mz) [N, N, Nm] into ``out3``, from the table.

    Kalker coefficients from a/b (table grid), times the reduction factor of the table header
    ``creep[C_REDUCTION]`` (use :func:`creep_forces_k` to pass another factor).
    """
    creep_forces_k(creep, a, b, normal_force, xi, eta, phi, mu, G, creep[C_REDUCTION], out3)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def creep_forces_at(creep, ft, a, b, normal_force, xi, eta, phi, mu, G, reduction):
    """Creep forces ON THE WHEEL (Fx, Fy, Mz) [N, N, Nm] from the table with the Kalker
    reduction factor ``reduction``; ``ft`` = :func:`creep_force_nodes` (the time-loop form
    of :func:`creep_forces_k`)."""
    if normal_force <= 0.0 or a <= 0.0 or b <= 0.0 or mu <= 0.0:
        return 0.0, 0.0, 0.0
    ab = a / b
    lab = np.log(ab)
    c11, c22, c23 = kalker_from_log(creep, lab)
    mun = mu * normal_force
    gab = G * a * b * reduction
    sab = np.sqrt(a * b)
    xi_n = gab * c11 * xi / mun
    eta_n = gab * c22 * eta / mun
    phi_n = gab * sab * c23 * phi / mun
    f0, f1, f2 = creep_table_lookup(creep, ft, ab, lab, xi_n, eta_n, phi_n)
    return f0 * mun, f1 * mun, f2 * (mun * sab)


@njit(cache=True, error_model="numpy")
def creep_forces_k(creep, a, b, normal_force, xi, eta, phi, mu, G, reduction, out3):
    """As :func:`creep_forces` with an explicit Kalker reduction factor."""
    out3[CF_X], out3[CF_Y], out3[CF_MZ] = creep_forces_at(
        creep, creep_force_nodes(creep), a, b, normal_force, xi, eta, phi, mu, G, reduction)


def table_axes(creep: np.ndarray) -> dict:
    """Node coordinates of a creep table (normalised creepages, a/b) for tests and plots."""
    n = int(creep[C_NXI])
    u = np.linspace(0.0, creep[C_UXI], n)
    xs = creep[C_CXI] * u / (1.0 - np.abs(u))
    nph = int(creep[C_NPHI])
    up = np.linspace(-creep[C_UPHI], creep[C_UPHI], nph)
    ps = creep[C_CPHI] * up / (1.0 - np.abs(up))
    lab = creep[C_LAB0] + creep[C_DLAB] * np.arange(int(creep[C_NAB]))
    return {"xi_n": xs, "eta_n": xs, "phi_n": ps, "a_over_b": np.exp(lab)}
