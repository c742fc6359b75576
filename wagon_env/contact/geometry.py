"""Wheel-rail contact geometry: per-wheel tables over (dy, droll) and rigid-pair functions.

Frames (see ``docs/model/contact.md``). Track frame: x forward, y lateral LEFT positive, z up,
z = 0 at the top of rail, origin on the track centre line. Each wheel is computed in its own
*side frame*: the left wheel in track axes, the right wheel in the mirror image (y -> -y), so
that in both frames "outward" is +y and the same code and the same lookup serve both sides
(right wheel: ``dy -> -dy``, ``droll -> -droll``).

For a wheelset with lateral displacement ``dy`` relative to the rail and roll ``droll`` about
its centre (at the nominal height ``H0``), a wheel profile point (local ``y_w``, ``z_w``) lies at
``Y = dy + (b_w + y_w) cos(phi) - (z_w - r_nom) sin(phi)``,
``Z = H0 + (b_w + y_w) sin(phi) + (z_w - r_nom) cos(phi)`` with ``b_w`` the lateral position of
the taping line (``back_to_back/2 - flange_back``). The vertical gap ``Z - Z_rail(Y)`` is
minimised over the wheel (exact for zero yaw: the lowest point of every wheel circle lies in
the axle's vertical plane) separately over the tread region (point 0) and the flange region
(point 1) of the wheel, split in the flange root where no rigid contact occurs
(:func:`flange_split`): each region minimum has a gap continuous in (dy, droll), and both
points in contact at once are a two-point contact. The rail is the upper envelope of the
inclined head, so steep gauge faces (1:20 flank on a 1:20 inclination is vertical) are handled.

Table fields per point: the ``G_*`` constants below. The numba lookup
:func:`wheel_contact_geometry` interpolates bilinearly, matching points of the four nodes by
their position on the wheel so that tread and flange values are never blended, and returns
``0`` inside the table, ``1`` when (dy, droll) was clamped to the table edge (the simulator
should stop: the wheel has left the tabulated range).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout

from .hertz import hertz_coefficients
from .profiles import Profile

#: per-point fields of the table and of the lookup output
POINT_FIELDS = NamedLayout([
    Block("gap", 1, "m", description="vertical gap at nominal centre height"),
    Block("angle", 1, "rad",
          description="contact angle gamma, >0 = normal tilted towards the track centre"),
    Block("radius", 1, "m", description="rolling radius"),
    Block("y_w", 1, "m", description="contact position on the wheel from the wheelset "
          "centre, outward"),
    Block("y_r", 1, "m", description="contact position on the rail head (rail profile "
          "frame), outward"),
    Block("a_coef", 1, "m/N^(1/3)", description="a = a_coef N^(1/3), rolling direction"),
    Block("b_coef", 1, "m/N^(1/3)", description="b = b_coef N^(1/3), lateral"),
    Block("k_hertz", 1, "N/m^1.5", description="N = K_H delta_n^1.5"),
    Block("valid", 1, "-", description="1.0 if the point exists"),
])
G_GAP, G_ANGLE, G_RADIUS = (POINT_FIELDS.index("gap"), POINT_FIELDS.index("angle"),
                            POINT_FIELDS.index("radius"))
G_YW, G_YR = POINT_FIELDS.index("y_w"), POINT_FIELDS.index("y_r")
G_ACOEF, G_BCOEF = POINT_FIELDS.index("a_coef"), POINT_FIELDS.index("b_coef")
G_KHERTZ, G_VALID = POINT_FIELDS.index("k_hertz"), POINT_FIELDS.index("valid")
N_FIELDS = POINT_FIELDS.size
N_POINTS = 2

#: header of the flat geo array (padded: the table data start at H_SIZE)
GEO_HEADER = NamedLayout([
    Block("version", 1, "-"),
    Block("n_dy", 1, "-"), Block("dy0", 1, "m"), Block("ddy", 1, "m"),
    Block("n_roll", 1, "-"), Block("roll0", 1, "rad"), Block("droll", 1, "rad"),
    Block("off_left", 1, "-", description="start of the left side's table"),
    Block("off_right", 1, "-", description="start of the right side's table"),
    Block("n_fields", 1, "-"),
    Block("reserved", 6, "-"),
])
H_VERSION = GEO_HEADER.index("version")
H_NDY, H_DY0, H_DDY = GEO_HEADER.index("n_dy"), GEO_HEADER.index("dy0"), GEO_HEADER.index("ddy")
H_NROLL, H_ROLL0 = GEO_HEADER.index("n_roll"), GEO_HEADER.index("roll0")
H_DROLL = GEO_HEADER.index("droll")
H_OFF_LEFT, H_OFF_RIGHT = GEO_HEADER.index("off_left"), GEO_HEADER.index("off_right")
H_NFIELDS = GEO_HEADER.index("n_fields")
H_SIZE = GEO_HEADER.size
GEO_VERSION = 2.0  # 2: tread / flange region minima

SEPARATION = 2.0e-3  # m, least lateral distance on the wheel of tread and flange points
CONFORMAL_Q = 100.0  # B is clamped to at least A/CONFORMAL_Q (and A to B/CONFORMAL_Q)

STATUS_OK = 0
STATUS_CLAMPED = 1


@njit(cache=True, error_model="numpy")
def _interp_uniform(x0, dx, vals, x):
    n = vals.shape[0]
    u = (x - x0) / dx
    if u <= 0.0:
        return vals[0]
    if u >= n - 1:
        return vals[n - 1]
    i = int(u)
    t = u - i
    return vals[i] * (1.0 - t) + vals[i + 1] * t


# --- the table builder's named bundles (numba named tuples) ---------------------------------
class WheelGrid(NamedTuple):
    """A wheel profile on its uniform lateral grid (wheel-local, outward +y)."""

    y0: float            # first grid point [m]
    dy: float            # grid step [m]
    y: np.ndarray        # grid points [m]
    z: np.ndarray        # profile height [m]
    ang: np.ndarray      # profile slope angle [rad]
    curv: np.ndarray     # profile curvature [1/m]


class RailGrid(NamedTuple):
    """The placed rail head's upper envelope on a uniform grid of the side frame's Y."""

    y0: float            # first grid point [m]
    dy: float            # grid step [m]
    z: np.ndarray        # height below the top of rail [m]
    ang: np.ndarray      # slope angle, inclination included [rad]
    curv: np.ndarray     # curvature [1/m]
    ylocal: np.ndarray   # lateral coordinate in the rail profile's own frame [m]


class SideArrays(NamedTuple):
    """One wheel/rail pair in its side frame, for the numba kernels (:class:`SideSetup`)."""

    wheel: WheelGrid
    rail: RailGrid
    r_nom: float         # nominal rolling radius [m]
    b_w: float           # lateral position of the taping line [m]


class HertzInputs(NamedTuple):
    """What the Hertz coefficients of a point need: the table of ``hertz`` and E*."""

    table: np.ndarray    # ``hertz.build_hertz_table()``
    e_star: float        # combined elastic modulus [Pa]


class GapWork(NamedTuple):
    """Work arrays of a gap profile, one entry per wheel grid point."""

    gaps: np.ndarray     # vertical gap [m] (+inf where no rail lies below)
    ys: np.ndarray       # lateral position of the wheel point in the side frame [m]


def gap_work(side: SideArrays) -> GapWork:
    """Fresh work arrays for the gap profiles of ``side``."""
    n = side.wheel.y.shape[0]
    return GapWork(np.empty(n), np.empty(n))


@njit(cache=True, error_model="numpy")
def _gap_profile(dy, phi, side, h0, work):
    """Vertical gap at every wheel point into ``work``; +inf where no rail lies below."""
    wy, wz = side.wheel.y, side.wheel.z
    r_nom, b_w = side.r_nom, side.b_w
    ry0, rdy, rz = side.rail.y0, side.rail.dy, side.rail.z
    gaps, ys = work.gaps, work.ys
    c = np.cos(phi)
    s = np.sin(phi)
    n_r = rz.shape[0]
    y_hi = ry0 + (n_r - 1) * rdy
    for k in range(wy.shape[0]):
        yy = b_w + wy[k]
        zz = wz[k] - r_nom
        Y = dy + yy * c - zz * s
        Z = h0 + yy * s + zz * c
        ys[k] = Y
        if Y < ry0 or Y > y_hi:
            gaps[k] = np.inf
        else:
            gaps[k] = Z - _interp_uniform(ry0, rdy, rz, Y)


@njit(cache=True, error_model="numpy")
def _refine(gaps, k):
    """Sub-grid offset (in grid steps) and gap of the parabola through k-1, k, k+1."""
    n = gaps.shape[0]
    if k <= 0 or k >= n - 1:
        return 0.0, gaps[k]
    g0, g1, g2 = gaps[k - 1], gaps[k], gaps[k + 1]
    if not (np.isfinite(g0) and np.isfinite(g2)):
        return 0.0, g1
    den = g0 - 2.0 * g1 + g2
    if den <= 0.0:
        return 0.0, g1
    t = 0.5 * (g0 - g2) / den
    if t > 0.5:
        t = 0.5
    if t < -0.5:
        t = -0.5
    return t, g1 - 0.25 * (g0 - g2) * t


@njit(cache=True, error_model="numpy")
def _fill_point(row, work, k, phi, side, hertz):
    """The fields of the contact point at wheel grid point ``k`` (refined) into ``row``."""
    wheel = side.wheel
    wy0, dwy, wy, wz, wang, wcurv = wheel.y0, wheel.dy, wheel.y, wheel.z, wheel.ang, wheel.curv
    r_nom, b_w = side.r_nom, side.b_w
    ry0, rdy, rcurv, ryl = side.rail.y0, side.rail.dy, side.rail.curv, side.rail.ylocal
    gaps, ys = work.gaps, work.ys
    t, g = _refine(gaps, k)
    yl = wy[k] + t * dwy
    kk = k + t
    z_w = _interp_uniform(wy0, dwy, wz, yl)
    ang_w = _interp_uniform(wy0, dwy, wang, yl)
    cw = _interp_uniform(wy0, dwy, wcurv, yl)
    i0 = int(kk)
    if i0 >= ys.shape[0] - 1:
        i0 = ys.shape[0] - 2
    tt = kk - i0
    Y = ys[i0] * (1.0 - tt) + ys[i0 + 1] * tt
    cr = _interp_uniform(ry0, rdy, rcurv, Y)
    r = r_nom - z_w
    row[G_GAP] = g
    row[G_ANGLE] = ang_w + phi
    row[G_RADIUS] = r
    row[G_YW] = b_w + yl
    row[G_YR] = _interp_uniform(ry0, rdy, ryl, Y)
    # relative curvatures (convex positive): wheel z'' > 0 is convex, rail z'' < 0 convex
    A = 0.5 * np.cos(ang_w) / r
    B = 0.5 * (cw - cr)
    if B < A / CONFORMAL_Q:
        B = A / CONFORMAL_Q
    ac, bc, kh = hertz_coefficients(hertz.table, A, B, hertz.e_star)
    row[G_ACOEF] = ac
    row[G_BCOEF] = bc
    row[G_KHERTZ] = kh
    row[G_VALID] = 1.0


@njit(cache=True, error_model="numpy")
def _contact_points(dy, phi, side, h0, hertz, k_split, work, out):
    """Fill ``out`` (N_POINTS, N_FIELDS) for one (dy, phi); returns the number of points.

    Point 0 is the minimum of the gap over the tread region of the wheel (wheel points
    ``k >= k_split``), point 1 the minimum over the flange region (``k < k_split``). Each is a
    minimum over a fixed set, so its gap is a continuous function of (dy, phi): a contact
    point may jump inside its region (geometry jumps) but its gap - and the elastic normal
    force computed from it - never does. The split lies in the flange root where no rigid
    contact occurs (``flange_split``), so one physical contact is never counted twice.
    """
    _gap_profile(dy, phi, side, h0, work)
    gaps = work.gaps
    n = gaps.shape[0]
    for f in range(N_FIELDS):
        out[0, f] = 0.0
        out[1, f] = 0.0
    count = 0
    for region in range(2):
        lo = k_split if region == 0 else 0
        hi = n if region == 0 else k_split
        if hi <= lo:
            continue
        k0 = lo
        for k in range(lo, hi):
            if gaps[k] < gaps[k0]:
                k0 = k
        if not np.isfinite(gaps[k0]):
            continue
        _fill_point(out[region], work, k0, phi, side, hertz)
        count += 1
    return count


# serial: compiling the parallel (parfor) version costs ~3 s more on a cold start than the
# 1-2 s this loop runs once per contact combination
@njit(cache=True, error_model="numpy")
def _side_table(dys, rolls, side, h0, hertz, k_split, table):
    n = side.wheel.y.shape[0]
    for i in range(dys.shape[0]):
        work = GapWork(np.empty(n), np.empty(n))
        out = np.zeros((N_POINTS, N_FIELDS))
        for j in range(rolls.shape[0]):
            _contact_points(dys[i], rolls[j], side, h0, hertz, k_split, work, out)
            table[i, j] = out


@njit(cache=True, error_model="numpy")
def _min_gap(dy, phi, side, h0, work):
    _gap_profile(dy, phi, side, h0, work)
    gaps = work.gaps
    k0 = 0
    for k in range(gaps.shape[0]):
        if gaps[k] < gaps[k0]:
            k0 = k
    return _refine(gaps, k0)[1]


@njit(cache=True, error_model="numpy")
def _pair_gap_diff(y, phi, left, right, h0, work_l, work_r):
    return (_min_gap(y, phi, left, h0, work_l)
            - _min_gap(-y, -phi, right, h0, work_r))


@njit(cache=True, error_model="numpy")
def _rigid_roll(ys_grid, left, right, h0, phi_max):
    """Roll phi0(y) at which both wheels touch: root of gL(y, phi) - gR(-y, -phi) (Illinois)."""
    nl = left.wheel.y.shape[0]
    nr = right.wheel.y.shape[0]
    work_l = GapWork(np.empty(nl), np.empty(nl))
    work_r = GapWork(np.empty(nr), np.empty(nr))
    phis = np.empty(ys_grid.shape[0])
    for i in range(ys_grid.shape[0]):
        y = ys_grid[i]
        a = -phi_max
        b = phi_max
        fa = _pair_gap_diff(y, a, left, right, h0, work_l, work_r)
        fb = _pair_gap_diff(y, b, left, right, h0, work_l, work_r)
        if fa * fb > 0.0:
            phis[i] = np.nan
            continue
        for _ in range(100):
            c = b - fb * (b - a) / (fb - fa)
            fc = _pair_gap_diff(y, c, left, right, h0, work_l, work_r)
            if fc * fb < 0.0:
                a, fa = b, fb
            else:
                fa *= 0.5
            b, fb = c, fc
            if abs(fc) < 1e-13 or abs(b - a) < 1e-12:
                break
        phis[i] = b
    return phis


# --- run-time lookup -------------------------------------------------------------------------
N_CORNERS = 4  # bilinear cell: (i, j), (i, j+1), (i+1, j), (i+1, j+1)
VALID_WEIGHT = 0.999999  # a point is valid where its valid corners carry (almost) all weight


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def contact_cell(geo, side, dy, droll):
    """Table cell of one wheel at (dy, droll): (corner offsets, corner weights, status).

    ``side`` = +1 left, -1 right (mirrored lookup). Offsets are those of point 0 (point ``k``
    adds ``k N_FIELDS``); status STATUS_OK, or STATUS_CLAMPED outside the table (the cell is
    then the clamped edge). Tuples: no heap allocation in the time loop.
    """
    if side < 0:
        dy = -dy
        droll = -droll
        off = int(geo[H_OFF_RIGHT])
    else:
        off = int(geo[H_OFF_LEFT])
    ndy = int(geo[H_NDY])
    nro = int(geo[H_NROLL])
    status = STATUS_OK
    u = (dy - geo[H_DY0]) / geo[H_DDY]
    if u < 0.0:
        u = 0.0
        status = STATUS_CLAMPED
    elif u > ndy - 1:
        u = ndy - 1.0
        status = STATUS_CLAMPED
    v = (droll - geo[H_ROLL0]) / geo[H_DROLL]
    if v < 0.0:
        v = 0.0
        status = STATUS_CLAMPED
    elif v > nro - 1:
        v = nro - 1.0
        status = STATUS_CLAMPED
    i = int(u)
    if i > ndy - 2:
        i = ndy - 2
    j = int(v)
    if j > nro - 2:
        j = nro - 2
    tu = u - i
    tv = v - j
    w = ((1.0 - tu) * (1.0 - tv), (1.0 - tu) * tv, tu * (1.0 - tv), tu * tv)
    stride_i = nro * N_POINTS * N_FIELDS
    stride_j = N_POINTS * N_FIELDS
    b00 = off + i * stride_i + j * stride_j
    return (b00, b00 + stride_j, b00 + stride_i, b00 + stride_i + stride_j), w, status


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def point_weights(geo, base, w, k):
    """Corner weights of point ``k`` of a :func:`contact_cell` (0 where a node lacks the
    point) and whether the point is valid (its region faces the rail at every corner that
    carries weight)."""
    o = k * N_FIELDS + G_VALID
    w0 = w[0] if w[0] != 0.0 and not geo[np.uint64(base[0] + o)] < 0.5 else 0.0
    w1 = w[1] if w[1] != 0.0 and not geo[np.uint64(base[1] + o)] < 0.5 else 0.0
    w2 = w[2] if w[2] != 0.0 and not geo[np.uint64(base[2] + o)] < 0.5 else 0.0
    w3 = w[3] if w[3] != 0.0 and not geo[np.uint64(base[3] + o)] < 0.5 else 0.0
    wk = (w0, w1, w2, w3)
    wsum = 0.0
    for n in range(N_CORNERS):
        if wk[n] != 0.0:
            wsum += wk[n]
    return wk, wsum > VALID_WEIGHT


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def point_field(geo, base, wk, k, f):
    """Field ``f`` (G_*) of point ``k``, bilinear with the weights of :func:`point_weights`."""
    o = k * N_FIELDS + f
    acc = 0.0
    for n in range(N_CORNERS):
        if wk[n] != 0.0:  # unsigned offset: no negative-index wraparound code
            acc += wk[n] * geo[np.uint64(base[n] + o)]
    return acc


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def wheel_contact_geometry(geo, side, dy, droll, out):
    """Contact geometry of one wheel, bilinear in (dy, droll); fills ``out[N_POINTS, N_FIELDS]``.

    ``dy = y_wheelset - y_rail(side)`` [m], ``droll = phi_wheelset - phi_rail`` [rad],
    ``side`` = +1 left, -1 right (mirrored lookup). Returns STATUS_OK (0) or STATUS_CLAMPED (1)
    when (dy, droll) lies outside the table (values then belong to the clamped edge). A point
    whose region does not face the rail at every weighted corner is all zeros (no contact).
    The kernel reads single fields with :func:`point_field` instead (same floats).
    """
    base, w, status = contact_cell(geo, side, dy, droll)
    for k in range(N_POINTS):
        wk, valid = point_weights(geo, base, w, k)
        for f in range(N_FIELDS):
            out[k, f] = 0.0
        if not valid:
            continue
        for n in range(N_CORNERS):  # corner by corner: the sums of point_field, same order
            if wk[n] != 0.0:
                b = base[n] + k * N_FIELDS
                for f in range(N_FIELDS):
                    out[k, f] += wk[n] * geo[np.uint64(b + f)]
        out[k, G_VALID] = 1.0
    return status


# --- Python side: building the tables --------------------------------------------------------
FLANGE_ANGLE = 0.35  # rad (20 deg): contact angles above this count as flange contact
JUMP_THRESHOLD = 1.0e-3  # m: contact point moving more than this between grid nodes = jump


@dataclass
class SideSetup:
    """One wheel/rail pair in its side frame (outward +y), arrays for the numba kernels."""

    wheel: Profile
    rail: Profile
    r_nom: float
    b_w: float
    rail_y0: float
    rail_dy: float
    rail_z: np.ndarray
    rail_ang: np.ndarray
    rail_curv: np.ndarray
    rail_ylocal: np.ndarray
    gauge_point: tuple[float, float]

    def arrays(self) -> SideArrays:
        """This side as the numba kernels take it."""
        w = self.wheel
        wheel = WheelGrid(float(w.y[0]), float(w.y[1] - w.y[0]), w.y, w.z, w.ang, w.curv)
        rail = RailGrid(float(self.rail_y0), float(self.rail_dy), self.rail_z, self.rail_ang,
                        self.rail_curv, self.rail_ylocal)
        return SideArrays(wheel, rail, float(self.r_nom), float(self.b_w))


def place_rail(rail: Profile, inclination: float, gauge: float,
               gauge_point: tuple[float, float] | None = None, step: float = 1.0e-5,
               gauge_depth: float = 0.014) -> tuple:
    """Incline a rail (rad, head tilted towards the track centre), put its top at z = 0 and its
    gauge point (``gauge_depth`` below the top, on the gauge side, or the given local point)
    at y = gauge/2; resample the upper envelope on a uniform grid. Returns arrays + gauge point.
    """
    c, s = np.cos(inclination), np.sin(inclination)
    Y = rail.y * c - rail.z * s
    Z = rail.y * s + rail.z * c
    ang = rail.ang + inclination
    ztop = Z.max()
    Z = Z - ztop
    if gauge_point is None:
        itop = int(np.argmax(Z))
        zg = -gauge_depth
        idx = np.nonzero(Z[: itop + 1] >= zg)[0]
        if idx.size == 0 or idx[0] == 0:
            raise ValueError(f"rail {rail.name}: the gauge side does not reach {gauge_depth} m "
                             "below the top; cannot place the gauge point")
        k = idx[0]
        t = (zg - Z[k - 1]) / (Z[k] - Z[k - 1])
        yg = Y[k - 1] + t * (Y[k] - Y[k - 1])
    else:
        gy, gz = gauge_point
        yg = gy * c - gz * s
        zg = gy * s + gz * c - ztop
    Y = Y + (0.5 * gauge - yg)
    # upper envelope as a function of Y (drop points that do not advance in Y)
    keep = np.ones(Y.size, dtype=bool)
    ymax = -np.inf
    for i in range(Y.size):
        if Y[i] <= ymax + 1e-12:
            keep[i] = False
        else:
            ymax = Y[i]
    Yk, Zk = Y[keep], Z[keep]
    grid = np.arange(Yk[0], Yk[-1], step)
    return (float(grid[0]), float(step), np.interp(grid, Yk, Zk),
            np.interp(grid, Yk, ang[keep]), np.interp(grid, Yk, rail.curv[keep]),
            np.interp(grid, Yk, rail.y[keep]), (0.5 * gauge, float(zg)))


def side_setup(wheel: Profile, rail: Profile, r_nom: float, back_to_back: float,
               inclination: float, gauge: float, gauge_point=None) -> SideSetup:
    """Assemble one side; the taping line sits at ``back_to_back/2 - flange_back``."""
    flange_back = float(wheel.meta.get("flange_back", wheel.y[0]))
    b_w = 0.5 * back_to_back - flange_back
    y0, dy, z, ang, curv, yl, gp = place_rail(rail, inclination, gauge, gauge_point)
    return SideSetup(wheel, rail, r_nom, b_w, y0, dy, z, ang, curv, yl, gp)


def nominal_height(left: SideSetup, right: SideSetup) -> float:
    """Centre height H0: mean of the heights at which each wheel touches at dy = droll = 0."""
    hs = []
    for sd in (left, right):
        arrays = sd.arrays()
        hs.append(-_min_gap(0.0, 0.0, arrays, 0.0, gap_work(arrays)))
    return 0.5 * (hs[0] + hs[1])


def contact_points(side: SideSetup, h0: float, dy: float, droll: float, htab: np.ndarray,
                   e_star: float, k_split: int | None = None) -> np.ndarray:
    """Exact (untabulated) contact points of one wheel: array (N_POINTS, N_FIELDS).

    ``k_split``: tread/flange split index from :func:`split_index` (computed when omitted;
    pass it when calling in a loop, its search costs thousands of gap profiles).
    """
    arrays = side.arrays()
    out = np.zeros((N_POINTS, N_FIELDS))
    _contact_points(float(dy), float(droll), arrays, h0, HertzInputs(htab, e_star),
                    split_index(side, h0) if k_split is None else k_split, gap_work(arrays),
                    out)
    return out


def flange_split(side: SideSetup, h0: float, dy_max: float = 0.025,
                 rolls: tuple[float, ...] = (-0.006, -0.003, 0.0, 0.003, 0.006)) -> float:
    """Wheel-local lateral coordinate [m] separating the tread and flange regions.

    The middle of the widest band of wheel points between S = -40 and -8 mm that is never a
    rigid (global minimum gap) contact point for any lateral displacement within +-dy_max and
    the given rolls: the contact jumps across it, so tread and flange minima stay apart.
    Falls back to S = -22 mm (flange root of S1002) when no band of at least 1 mm exists.
    """
    arrays = side.arrays()
    wy = arrays.wheel.y
    work = gap_work(arrays)
    gaps = work.gaps
    visited = np.zeros(wy.size, dtype=bool)
    for phi in rolls:
        for dy in np.arange(-dy_max, dy_max + 1e-12, 5e-5):
            _gap_profile(float(dy), float(phi), arrays, h0, work)
            if np.isfinite(gaps).any():
                visited[int(np.argmin(gaps))] = True
    window = (wy >= -0.040) & (wy <= -0.008)
    best, best_len, start = -0.022, 0.0, None
    for k in range(wy.size):
        free = bool(window[k] and not visited[k])
        if free and start is None:
            start = k
        if (not free or k == wy.size - 1) and start is not None:
            end = k - 1 if not free else k
            length = float(wy[end] - wy[start])
            if length > best_len:
                best, best_len = 0.5 * float(wy[start] + wy[end]), length
            start = None
    return best if best_len >= 1.0e-3 else -0.022


def split_index(side: SideSetup, h0: float) -> int:
    """Index of the first tread-region point on the wheel grid (see :func:`flange_split`)."""
    return int(np.searchsorted(side.wheel.y, flange_split(side, h0)))


def side_table(side: SideSetup, h0: float, dys: np.ndarray, rolls: np.ndarray,
               htab: np.ndarray, e_star: float, progress=None,
               k_split: int | None = None) -> np.ndarray:
    """Table (n_dy, n_roll, N_POINTS, N_FIELDS) for one side (chunked for a progress bar);
    ``k_split`` as :func:`split_index` (computed when omitted)."""
    arrays = side.arrays()
    hertz = HertzInputs(htab, e_star)
    if k_split is None:
        k_split = split_index(side, h0)
    table = np.zeros((dys.size, rolls.size, N_POINTS, N_FIELDS))
    chunk = max(1, dys.size // 20)
    for i0 in range(0, dys.size, chunk):
        sl = slice(i0, min(i0 + chunk, dys.size))
        sub = np.zeros((sl.stop - sl.start, rolls.size, N_POINTS, N_FIELDS))
        _side_table(dys[sl], rolls, arrays, h0, hertz, k_split, sub)
        table[sl] = sub
        if progress is not None:
            progress.update(sl.stop - sl.start)
    return table


#: rigid-pair columns
RIGID_PAIR = NamedLayout([
    Block("y", 1, "m", description="wheelset lateral displacement"),
    Block("roll", 1, "rad"), Block("lift", 1, "m"),
    Block("r_l", 1, "m"), Block("r_r", 1, "m"),
    Block("gamma_l", 1, "rad"), Block("gamma_r", 1, "rad"),
    Block("y_w_l", 1, "m"), Block("y_w_r", 1, "m"),
    Block("y_r_l", 1, "m"), Block("y_r_r", 1, "m"),
    Block("a_coef_l", 1, "m/N^(1/3)"), Block("b_coef_l", 1, "m/N^(1/3)"),
    Block("k_hertz_l", 1, "N/m^1.5"),
    Block("a_coef_r", 1, "m/N^(1/3)"), Block("b_coef_r", 1, "m/N^(1/3)"),
    Block("k_hertz_r", 1, "N/m^1.5"),
    Block("gap1_l", 1, "m", description="gap of a second contact point (inf if none)"),
    Block("gap1_r", 1, "m"),
])
R_Y, R_ROLL, R_LIFT = RIGID_PAIR.index("y"), RIGID_PAIR.index("roll"), RIGID_PAIR.index("lift")
R_RL, R_RR = RIGID_PAIR.index("r_l"), RIGID_PAIR.index("r_r")
R_GL, R_GR = RIGID_PAIR.index("gamma_l"), RIGID_PAIR.index("gamma_r")
R_YWL, R_YWR = RIGID_PAIR.index("y_w_l"), RIGID_PAIR.index("y_w_r")
R_YRL, R_YRR = RIGID_PAIR.index("y_r_l"), RIGID_PAIR.index("y_r_r")
R_AL, R_BL, R_KL = (RIGID_PAIR.index("a_coef_l"), RIGID_PAIR.index("b_coef_l"),
                    RIGID_PAIR.index("k_hertz_l"))
R_AR, R_BR, R_KR = (RIGID_PAIR.index("a_coef_r"), RIGID_PAIR.index("b_coef_r"),
                    RIGID_PAIR.index("k_hertz_r"))
R_GAP1L, R_GAP1R = RIGID_PAIR.index("gap1_l"), RIGID_PAIR.index("gap1_r")
N_RIGID = RIGID_PAIR.size


def _global_first(points: np.ndarray) -> np.ndarray:
    """Region points (tread, flange) reordered so that row 0 is the global minimum gap."""
    if points[1, G_VALID] > 0.5 and (points[0, G_VALID] < 0.5
                                     or points[1, G_GAP] < points[0, G_GAP]):
        return points[::-1].copy()
    return points


def rigid_pair(left: SideSetup, right: SideSetup, h0: float, ys: np.ndarray,
               htab: np.ndarray, e_star: float, phi_max: float = 0.05,
               k_left: int | None = None, k_right: int | None = None) -> np.ndarray:
    """Rigid wheelset on fixed rails: roll phi0(y), lift z0(y) and both contacts, (n, N_RIGID).

    Point 0 (global minimum) of each wheel at the roll where both wheels touch. Lift z0 is the
    height of the wheelset centre above H0. ``k_left``, ``k_right``: the sides'
    :func:`split_index` (computed when omitted).
    """
    phis = _rigid_roll(ys, left.arrays(), right.arrays(), h0, phi_max)
    res = np.full((ys.size, N_RIGID), np.nan)
    res[:, R_Y] = ys
    res[:, R_ROLL] = phis
    if k_left is None:
        k_left = split_index(left, h0)
    if k_right is None:
        k_right = split_index(right, h0)
    for i, (y, phi) in enumerate(zip(ys, phis)):
        if not np.isfinite(phi):
            continue
        pl = _global_first(contact_points(left, h0, y, phi, htab, e_star, k_left))
        pr = _global_first(contact_points(right, h0, -y, -phi, htab, e_star, k_right))
        res[i, R_LIFT] = -pl[0, G_GAP]
        res[i, R_RL], res[i, R_RR] = pl[0, G_RADIUS], pr[0, G_RADIUS]
        res[i, R_GL], res[i, R_GR] = pl[0, G_ANGLE], pr[0, G_ANGLE]
        res[i, R_YWL], res[i, R_YWR] = pl[0, G_YW], pr[0, G_YW]
        res[i, R_YRL], res[i, R_YRR] = pl[0, G_YR], pr[0, G_YR]
        res[i, R_AL], res[i, R_BL], res[i, R_KL] = pl[0, G_ACOEF], pl[0, G_BCOEF], pl[0, G_KHERTZ]
        res[i, R_AR], res[i, R_BR], res[i, R_KR] = pr[0, G_ACOEF], pr[0, G_BCOEF], pr[0, G_KHERTZ]
        res[i, R_GAP1L] = pl[1, G_GAP] - pl[0, G_GAP] if pl[1, G_VALID] > 0.5 else np.inf
        res[i, R_GAP1R] = pr[1, G_GAP] - pr[0, G_GAP] if pr[1, G_VALID] > 0.5 else np.inf
    return res


def find_jumps(ys: np.ndarray, yw: np.ndarray, threshold: float = JUMP_THRESHOLD) -> list[dict]:
    """Contact-point jumps along a rigid-pair curve: where y_w moves > threshold per node."""
    d = np.diff(yw)
    idx = np.nonzero(np.abs(d) > threshold)[0]
    return [{"y": float(0.5 * (ys[i] + ys[i + 1])), "y_w_from": float(yw[i]),
             "y_w_to": float(yw[i + 1])} for i in idx]
