"""Numba kernels of the full wagon model: right-hand side and fixed-step RK4 integrator.

Equations (thesis ch. 3; see docs/MODEL.md): Newton-Euler equations with small rotations in
the track-following frame, for a flexible carbody (6 rigid DOF + first torsion + first
vertical bending, sec. 3.2), two wheelsets, four leaf springs with lateral and yaw DOF,
and the moving track (5 DOF per wheelset, sec. 3.3). Non-linear wheel-rail contact from
precomputed geometry and creep tables; suspension elements with friction memory (Eq. 9-65).

Friction memories are updated at the first RK stage of every step, from the element
deformations at the accepted state, before the forces of that stage are computed. Element
forces inside a step are pure functions of the deformation given the memory.

:func:`rhs` is a short sequence of subsystem functions, one per element type, each adding
its generalised forces into ``F`` (the velocity block of ``xdot``) and, when recording,
writing its outputs: per wheelset the track lookup and apparent forces, the wheel-rail
contact of both wheels, the moving track, the vertical leaf springs, the horizontal (link)
suspension, the supplementary dampers and the gyroscopic coupling; then the carbody modes,
the accelerations and the carbody outputs. Scratch slots are named in ``sim/scratch.py``,
parameters by ``vehicle/pindex.py``. Adding an element type: one function reading its parameter
block, one call here. The order of the calls is the order in which forces are summed, so it
is part of the numerics (bit-identical results need the same order).
"""

from __future__ import annotations

import math

import numpy as np

from wagon_env.contact.creep import creep_force_nodes, creep_forces_at
from wagon_env.contact.geometry import (
    G_ACOEF,
    G_ANGLE,
    G_BCOEF,
    G_GAP,
    G_KHERTZ,
    G_RADIUS,
    G_YW,
    N_POINTS,
    STATUS_OK,
    contact_cell,
    point_field,
    point_weights,
)
from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout
from wagon_env.sim import outputs as O
from wagon_env.sim import scratch as S
from wagon_env.sim.bundles import Recording, Scratch, Tables
from wagon_env.sim.layout import (
    C_DIST,
    C_STEPS,
    C_TIME,
    CB_BEND,
    CB_PITCH,
    CB_ROLL,
    CB_TWIST,
    CB_X,
    CB_Y,
    CB_YAW,
    CB_Z,
    D0,
    LS0,
    LS_Y,
    LS_YAW,
    N_BOX,
    N_LS_POS,
    N_POS,
    N_STATE,
    N_TR_POS,
    N_WS_POS,
    TR0,
    TR_LY,
    TR_LZ,
    TR_RY,
    TR_RZ,
    TR_SY,
    V0,
    WS0,
    WS_ROLL,
    WS_X,
    WS_Y,
    WS_YAW,
    WS_Z,
)
from wagon_env.suspension.coupling import (
    CM_SIZE,
    coupling_force,
    coupling_init,
    coupling_update,
    elastic_force,
)
from wagon_env.suspension.dampers import (
    DA_FMAX,
    DA_TAU,
    action_to_coefficient,
    active_force,
    active_rate,
    passive_force,
    passive_force_rigid,
    passive_rate,
    semi_active_force,
)
from wagon_env.suspension.horizontal import (
    HE_YAW_L,
    HE_YAW_R,
    HL_FZ0_L,
    HL_FZ0_R,
    HL_FZ_L,
    HM_THETA_L,
    HM_THETA_R,
    HO_F1,
    HO_F2,
    HO_F3,
    HO_F4,
    HO_FX_C,
    HO_FX_L,
    HO_FX_R,
    HO_FX_WS,
    HO_FY_C,
    HO_FY_LS_L,
    HO_FY_LS_R,
    HO_FY_WS,
    HO_MYAW_L,
    HO_MYAW_R,
    HO_MZ_C,
    HO_MZ_LS_L,
    HO_MZ_LS_R,
    HO_MZ_WS,
    HQ_PSIC,
    HQ_PSILS_L,
    HQ_PSILS_R,
    HQ_PSIWS,
    HQ_XC,
    HQ_XWS,
    HQ_YC,
    HQ_YLS_L,
    HQ_YLS_R,
    HQ_YWS,
    N_COUPLINGS,
    horizontal_forces_at,
    horizontal_update_at,
    link_deflections,
)
from wagon_env.track.track import N_OUT as N_TK
from wagon_env.track.track import OUT_DKAPPA as TK_DKAPPA
from wagon_env.track.track import OUT_DPHI as TK_DCANT
from wagon_env.track.track import OUT_KAPPA as TK_CURV
from wagon_env.track.track import OUT_PHI as TK_CANT
from wagon_env.track.track import OUT_YL as TK_YL
from wagon_env.track.track import OUT_YR as TK_YR
from wagon_env.track.track import OUT_ZL as TK_ZL
from wagon_env.track.track import OUT_ZR as TK_ZR
from wagon_env.track.track import track_values_at
from wagon_env.vehicle import pindex as p
from wagon_env.vehicle.pindex import MEM_H, MEM_LEAF, MEM_WS

N_SBUF = S.N_SBUF
KIN0 = S.KIN0
LOADS0 = S.LOADS0
HQ0 = S.HQ0
HO0 = S.HO0

#: the rows of RK4's work array: the four stage derivatives and the stage state
RK_STAGES = NamedLayout([Block("k1", 1, "-"), Block("k2", 1, "-"), Block("k3", 1, "-"),
                         Block("k4", 1, "-"), Block("x_stage", 1, "-")])
RK_K1, RK_K2, RK_K3 = RK_STAGES.index("k1"), RK_STAGES.index("k2"), RK_STAGES.index("k3")
RK_K4, RK_XT = RK_STAGES.index("k4"), RK_STAGES.index("x_stage")
N_RK_STAGES = RK_STAGES.size

# status codes of the integrator
OK, NONFINITE, RUNAWAY = 0, 1, 2
# rad: |contact angle| below this has cos > 0.07 (a point with dv <= 0 is not in contact)
ANGLE_COS_POSITIVE = 1.5


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _freeze_horizontal(sbuf, P, mem, mo):
    """Static solve: friction parts zero at the current deflections (horizontal block of
    ``sbuf``), sliders unloaded; memory of the wheelset at ``mem[mo:]``."""
    hd = S.HD0
    link_deflections(sbuf, P, sbuf, HQ0, p.HP0, hd)
    for k in range(N_COUPLINGS):  # HE_X_L..HE_Y4, memories HM_X_L..HM_Y4
        coupling_init(mem, sbuf[hd + k], 0.0, mo + k * CM_SIZE)
    mem[mo + HM_THETA_L] = sbuf[hd + HE_YAW_L]
    mem[mo + HM_THETA_R] = sbuf[hd + HE_YAW_R]


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _apparent(g, V, kappa, cant, sbuf):
    """Lateral and vertical apparent acceleration in the curving, banked track frame.

    The track frame rolls by -cant (positive cant lifts the right rail of a left curve,
    kappa > 0): lateral = g sin(cant) - V^2 kappa cos(cant) (negative = outward for a left
    curve with cant deficiency), vertical = -g cos(cant) - V^2 kappa sin(cant).
    cos and sin are taken from libm only for a new cant: level track has cos(+-0) = 1 and
    sin(+-0) = +-0 exactly, and the last nonzero cant and its cos, sin are kept in ``sbuf``
    (block ``cant_trig``; constant in a curve, shared by the three lookup points)."""
    ct = S.CT0
    if cant == 0.0:
        c = 1.0
        sn = cant
    elif cant == sbuf[ct + S.CT_CANT]:  # a zeroed buffer holds cant 0: never matched here
        c = sbuf[ct + S.CT_COS]
        sn = sbuf[ct + S.CT_SIN]
    else:
        c = math.cos(cant)
        sn = math.sin(cant)
        sbuf[ct + S.CT_CANT] = cant
        sbuf[ct + S.CT_COS] = c
        sbuf[ct + S.CT_SIN] = sn
    return g * sn - V * V * kappa * c, -g * c - V * V * kappa * sn


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _x_of(w, P):
    """Longitudinal position of wheelset ``w`` from the carbody centre (+a leading)."""
    return P[p.A] if w == 0 else -P[p.A]


# ------------------------------------------------------------------ track and apparent forces
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def track_lookups(track, s, P, tbuf, sbuf):
    """Track at both wheelsets and at the carbody centre into ``tbuf`` (the values the kernel
    reads: design channels everywhere, rail irregularities at the wheelsets), and the
    quantities that depend on them only (block ``track_derived`` of ``sbuf``: apparent
    accelerations, track parts of the carbody kinematics). Skipped when the rows already hold
    distance ``s`` for the same speed, gravity and semi-wheelbase (RK stages 2 and 3, and
    stage 4 = next step's stage 1, share their distance). The key lives in ``sbuf`` (zeroed
    buffers hold no key), so a set of buffers must serve one track only."""
    key = S.TK_KEY0
    V = P[p.SPEED]
    g = P[p.G]
    a = P[p.A]
    if (sbuf[key + S.TK_KEY_VALID] > 0.5 and sbuf[key + S.TK_KEY_S] == s
            and sbuf[key + S.TK_KEY_V] == V and sbuf[key + S.TK_KEY_G] == g
            and sbuf[key + S.TK_KEY_A] == a):
        return
    track_values_at(track, s, tbuf[S.TB_CB], False)
    track_values_at(track, s + a, tbuf[S.TB_WS], True)
    track_values_at(track, s - a, tbuf[S.TB_WS + 1], True)
    for row in range(S.N_TRACK_ROWS):
        ay, az = _apparent(g, V, tbuf[row, TK_CURV], tbuf[row, TK_CANT], sbuf)
        sbuf[S.TD_APP0 + S.N_APP * row + S.APP_Y] = ay
        sbuf[S.TD_APP0 + S.N_APP * row + S.APP_Z] = az
    kap_c = tbuf[S.TB_CB, TK_CURV]
    dk_c = tbuf[S.TB_CB, TK_DKAPPA]
    for w in range(2):
        kt = S.TD_KT0 + S.N_KT * w
        xw_pos = _x_of(w, P)
        kap = tbuf[S.TB_WS + w, TK_CURV]
        dk_w = tbuf[S.TB_WS + w, TK_DKAPPA]
        sbuf[kt + S.KT_PSI] = xw_pos * 0.5 * (kap_c + kap)
        sbuf[kt + S.KT_PSI_RATE] = xw_pos * 0.5 * V * (dk_c + dk_w)
        sbuf[kt + S.KT_VERSINE] = xw_pos * xw_pos * (2.0 * kap_c + kap) / 6.0
        sbuf[kt + S.KT_VERSINE_RATE] = xw_pos * xw_pos * V * (2.0 * dk_c + dk_w) / 6.0
        sbuf[kt + S.KT_ROLL_RATE] = V * (tbuf[S.TB_WS + w, TK_DCANT] - tbuf[S.TB_CB, TK_DCANT])
    sbuf[key + S.TK_KEY_S] = s
    sbuf[key + S.TK_KEY_V] = V
    sbuf[key + S.TK_KEY_G] = g
    sbuf[key + S.TK_KEY_A] = a
    sbuf[key + S.TK_KEY_VALID] = 1.0


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def apparent_forces_wheelset(w, P, sbuf, xdot):
    """Apparent (curving, cant) forces on wheelset ``w``, its leaf springs and its track
    (accelerations from :func:`track_lookups`)."""
    app = S.TD_APP0 + S.N_APP * (S.TB_WS + w)
    ay_app = sbuf[app + S.APP_Y]
    az_app = sbuf[app + S.APP_Z]
    iw = WS0 + N_WS_POS * w
    it = TR0 + N_TR_POS * w
    m_wz = P[p.M_W] + 2.0 * P[p.M_LS]  # wheelset + leaf springs move together vertically
    xdot[V0 + iw + WS_Y] += P[p.M_W] * ay_app
    xdot[V0 + iw + WS_Z] += m_wz * az_app
    if not P[p.TR_RIGID] > 0.5:
        mr = P[p.TR_MR]
        for r_i in (it + TR_LY, it + TR_RY):
            xdot[V0 + r_i] += mr * ay_app
        for r_i in (it + TR_LZ, it + TR_RZ):
            xdot[V0 + r_i] += mr * az_app
        xdot[V0 + it + TR_SY] += P[p.TR_MS] * ay_app


# ------------------------------------------------------------------ wheel-rail contact
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def wheel_rail_contact(w, side, x, P, tbuf, geo, creep, ft, xdot, rec, record):
    """Normal and creep forces of wheel ``2 w + side`` (all its contact points) on the
    wheelset and the rail (thesis sec. 3.4); ``ft`` = ``creep_force_nodes(creep)``. Returns
    RUNAWAY if the wheel left the lateral limit or the geometry table, else OK. The geometry
    is read field by field from the table."""
    V = P[p.SPEED]
    static = P[p.STATIC] > 0.5
    rigid_track = P[p.TR_RIGID] > 0.5
    iw = WS0 + N_WS_POS * w
    it = TR0 + N_TR_POS * w
    kap = tbuf[S.TB_WS + w, TK_CURV]
    yw, zw = x[iw + WS_Y], x[iw + WS_Z]
    phw, psw = x[iw + WS_ROLL], x[iw + WS_YAW]
    vxw, vyw, vzw = x[V0 + iw + WS_X], x[V0 + iw + WS_Y], x[V0 + iw + WS_Z]
    vphw, vpsw = x[V0 + iw + WS_ROLL], x[V0 + iw + WS_YAW]
    omega = V / P[p.R0] + x[V0 + N_POS + w]
    status = OK
    sg = 1.0 if side == 0 else -1.0
    wheel = 2 * w + side
    if side == 0:
        y_r = x[it + TR_LY] + tbuf[S.TB_WS + w, TK_YL]
        z_r = x[it + TR_LZ] + tbuf[S.TB_WS + w, TK_ZL]
        vy_r = x[V0 + it + TR_LY]
        vz_r = x[V0 + it + TR_LZ]
        iry, irz = it + TR_LY, it + TR_LZ
    else:
        y_r = x[it + TR_RY] + tbuf[S.TB_WS + w, TK_YR]
        z_r = x[it + TR_RZ] + tbuf[S.TB_WS + w, TK_ZR]
        vy_r = x[V0 + it + TR_RY]
        vz_r = x[V0 + it + TR_RZ]
        iry, irz = it + TR_RY, it + TR_RZ
    dy = yw - y_r
    if abs(dy) > P[p.MAX_LAT]:
        status = RUNAWAY
    base, wgt, cell_status = contact_cell(geo, sg, dy, phw)
    if cell_status != STATUS_OK:
        status = RUNAWAY
    y_sum = 0.0
    q_sum = 0.0
    e_sum = 0.0
    for k in range(N_POINTS):
        # fields are interpolated as they are needed: a point out of contact costs its gap
        # and angle only (same floats as wheel_contact_geometry)
        wk, valid = point_weights(geo, base, wgt, k)
        if not valid:
            continue
        gam = point_field(geo, base, wk, k, G_ANGLE)
        dv = z_r - zw - point_field(geo, base, wk, k, G_GAP)
        # cos(gam) > 0 here, so dn = dv cos(gam) <= 0: no contact, no sine and cosine
        if dv <= 0.0 and abs(gam) < ANGLE_COS_POSITIVE:
            if record and k == 0:
                rec[O.O_CREEPX + wheel] = 0.0
                rec[O.O_CREEPY + wheel] = 0.0
            continue
        cg = math.cos(gam)
        sgam = math.sin(gam)
        dn = dv * cg
        if dn <= 0.0:
            if record and k == 0:
                rec[O.O_CREEPX + wheel] = 0.0
                rec[O.O_CREEPY + wheel] = 0.0
            continue
        nf = point_field(geo, base, wk, k, G_KHERTZ) * dn * math.sqrt(dn)
        r = point_field(geo, base, wk, k, G_RADIUS)
        yc_w = point_field(geo, base, wk, k, G_YW)
        fx = 0.0
        fy = 0.0
        mz = 0.0
        xi = 0.0
        eta = 0.0
        spin = 0.0
        if not static and V > 0.0:
            vx = V - V * kap * yw + vxw - omega * r - sg * yc_w * (vpsw + V * kap)
            vy = vyw + r * vphw - r * omega * psw - vy_r
            vz = vzw + sg * yc_w * (vphw - omega * psw) - vz_r
            xi = vx / V
            eta = (vy * cg + sg * vz * sgam) / V
            spin = (-sg * omega * sgam + (vpsw + V * kap) * cg) / V
            n13 = nf ** (1.0 / 3.0)
            ca = point_field(geo, base, wk, k, G_ACOEF) * n13
            cb = point_field(geo, base, wk, k, G_BCOEF) * n13
            fx, fy, mz = creep_forces_at(creep, ft, ca, cb, nf, xi, eta, spin, P[p.MU],
                                         P[p.G_SHEAR], P[p.KALKER_RED])
        # force on the wheel in track axes
        fwy = fy * cg - sg * nf * sgam
        fwz = sg * fy * sgam + nf * cg
        xdot[V0 + iw + WS_X] += fx
        xdot[V0 + iw + WS_Y] += fwy
        xdot[V0 + iw + WS_Z] += fwz
        xdot[V0 + iw + WS_ROLL] += sg * yc_w * fwz + r * fwy
        xdot[V0 + iw + WS_YAW] += -sg * yc_w * fx + mz * cg
        xdot[V0 + N_POS + w] += -r * fx
        if not rigid_track:
            xdot[V0 + iry] -= fwy
            xdot[V0 + irz] -= fwz
        y_sum -= fwy
        q_sum += fwz
        e_sum -= fx * xi + fy * eta + mz * spin
        if record:
            if k == 0:
                rec[O.O_CREEPX + wheel] = xi
                rec[O.O_CREEPY + wheel] = eta
            else:
                rec[O.O_FLANGE_N + wheel] = nf
    if record:
        rec[O.O_Y + wheel] = y_sum
        rec[O.O_Q + wheel] = q_sum
        rec[O.O_EDISS + wheel] = e_sum
        rec[O.O_RAIL_DY + wheel] = dy
    return status


# ------------------------------------------------------------------ moving track
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def track_masses(w, x, P, xdot):
    """Rails on their vertical and lateral pads, sleeper on the ballast, under wheelset ``w``
    (thesis sec. 3.3); nothing on rigid track."""
    if P[p.TR_RIGID] > 0.5:
        return
    it = TR0 + N_TR_POS * w
    ysl = x[it + TR_SY]
    vsl = x[V0 + it + TR_SY]
    for r_y in (it + TR_LY, it + TR_RY):
        fr = P[p.TR_KRY] * (x[r_y] - ysl) + P[p.TR_CRY] * (x[V0 + r_y] - vsl)
        xdot[V0 + r_y] -= fr
        xdot[V0 + it + TR_SY] += fr
    for r_z in (it + TR_LZ, it + TR_RZ):
        xdot[V0 + r_z] -= P[p.TR_KRZ] * x[r_z] + P[p.TR_CRZ] * x[V0 + r_z]
    xdot[V0 + it + TR_SY] -= P[p.TR_KSY] * ysl + P[p.TR_CSY] * vsl


# ------------------------------------------------------------------ carbody at a wheelset
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def carbody_at_wheelset(w, x, P, tbuf, sbuf):
    """Carbody seen from the local track at wheelset ``w`` into the ``kin`` block of ``sbuf``.

    In curves the track turns by the heading difference x (kappa_c + kappa_w) / 2 and
    deviates laterally by the versine x^2 (2 kappa_c + kappa_w) / 6 (linear curvature between
    the two points); in transitions it twists by the cant difference; the flexible carbody
    adds its torsion at the end. The track parts come from :func:`track_lookups`."""
    a = P[p.A]
    flex = P[p.FLEXIBLE]
    xw_pos = _x_of(w, P)
    kt = S.TD_KT0 + S.N_KT * w
    sbuf[KIN0 + S.KIN_PSI] = x[CB_YAW] - sbuf[kt + S.KT_PSI]
    sbuf[KIN0 + S.KIN_PSI_RATE] = x[V0 + CB_YAW] - sbuf[kt + S.KT_PSI_RATE]
    sbuf[KIN0 + S.KIN_VERSINE] = sbuf[kt + S.KT_VERSINE]
    sbuf[KIN0 + S.KIN_VERSINE_RATE] = sbuf[kt + S.KT_VERSINE_RATE]
    sbuf[KIN0 + S.KIN_ROLL] = (x[CB_ROLL] + flex * x[CB_TWIST] * xw_pos / (2.0 * a)
                               + tbuf[S.TB_WS + w, TK_CANT] - tbuf[S.TB_CB, TK_CANT])
    sbuf[KIN0 + S.KIN_ROLL_RATE] = (x[V0 + CB_ROLL] + flex * x[V0 + CB_TWIST] * xw_pos / (2.0 * a)
                                    + sbuf[kt + S.KT_ROLL_RATE])


# ------------------------------------------------------------------ vertical leaf springs
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def vertical_leaf_springs(w, x, P, mem, sbuf, xdot, rec, record, update):
    """Both leaf springs of wheelset ``w`` as vertical friction coupling elements (Eq. 25-28):
    compression from the unloaded spring; their forces are the dynamic axlebox loads
    (``loads[HL_FZ_*]``) of the horizontal suspension."""
    static = P[p.STATIC] > 0.5
    a = P[p.A]
    bl = P[p.BL]
    flex = P[p.FLEXIBLE]
    wb = P[p.W_BEND_AXLE]
    z_link = P[p.H_LINK] - P[p.H_CG]
    xw_pos = _x_of(w, P)
    iw = WS0 + N_WS_POS * w
    zw, phw = x[iw + WS_Z], x[iw + WS_ROLL]
    ph_end = sbuf[KIN0 + S.KIN_ROLL]
    for side in range(2):
        sg = 1.0 if side == 0 else -1.0
        py = sg * bl
        zb = zw + py * phw
        zcp = x[CB_Z] + py * ph_end - xw_pos * x[CB_PITCH] + flex * wb * x[CB_BEND]
        comp = P[p.VZ_STATIC] + (zb - zcp)
        mo = MEM_WS * w + MEM_LEAF + side * CM_SIZE
        scale = elastic_force(comp, P, 1.0, p.VP0)
        if scale < 0.0:
            scale = 0.0
        if update:
            if static:
                coupling_init(mem, comp, 0.0, mo)
            else:
                coupling_update(comp, P, mem, scale, p.VP0, mo)
        fz_el = coupling_force(comp, P, mem, scale, p.VP0, mo)
        sbuf[LOADS0 + HL_FZ_L + side] = fz_el
        # +fz_el on the carbody (up, rolled lever), -fz_el on the wheelset
        lever_y = py - z_link * ph_end
        xdot[V0 + CB_Z] += fz_el
        xdot[V0 + CB_ROLL] += lever_y * fz_el
        xdot[V0 + CB_TWIST] += flex * lever_y * fz_el * xw_pos / (2.0 * a)
        xdot[V0 + CB_PITCH] += -(xw_pos + z_link * x[CB_PITCH]) * fz_el
        xdot[V0 + CB_BEND] += flex * wb * fz_el
        xdot[V0 + iw + WS_Z] -= fz_el
        xdot[V0 + iw + WS_ROLL] -= py * fz_el
        if record:
            rec[O.O_SVERT_F + 2 * w + side] = fz_el
            rec[O.O_SVERT_S + 2 * w + side] = zb - zcp


# ------------------------------------------------------------------ horizontal suspension
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def horizontal_suspension(w, x, P, mem, sbuf, xdot, rec, record, update):
    """Links, yaw coupling, stops and bearing play of wheelset ``w`` (Eq. 29-55, 65)."""
    static = P[p.STATIC] > 0.5
    a = P[p.A]
    bl = P[p.BL]
    flex = P[p.FLEXIBLE]
    z_link = P[p.H_LINK] - P[p.H_CG]
    h_box = P[p.H_BOX] - P[p.R0]  # box seat above axle centre
    mo = MEM_WS * w + MEM_H
    hq = HQ0
    ho = HO0
    xw_pos = _x_of(w, P)
    iw = WS0 + N_WS_POS * w
    ils = LS0 + N_LS_POS * 2 * w
    xw, yw = x[iw + WS_X], x[iw + WS_Y]
    phw, psw = x[iw + WS_ROLL], x[iw + WS_YAW]
    psc_w = sbuf[KIN0 + S.KIN_PSI]
    ph_end = sbuf[KIN0 + S.KIN_ROLL]
    sbuf[hq + HQ_XC] = x[CB_X] + z_link * x[CB_PITCH]
    sbuf[hq + HQ_YC] = x[CB_Y] + xw_pos * x[CB_YAW] - z_link * ph_end - sbuf[KIN0 + S.KIN_VERSINE]
    sbuf[hq + HQ_PSIC] = psc_w
    sbuf[hq + HQ_XWS] = xw
    sbuf[hq + HQ_YWS] = yw - h_box * phw
    sbuf[hq + HQ_PSIWS] = psw
    sbuf[hq + HQ_PSILS_L] = x[ils + LS_YAW]
    sbuf[hq + HQ_PSILS_R] = x[ils + N_LS_POS + LS_YAW]
    sbuf[hq + HQ_YLS_L] = x[ils + LS_Y]
    sbuf[hq + HQ_YLS_R] = x[ils + N_LS_POS + LS_Y]
    if update:
        if static:
            _freeze_horizontal(sbuf, P, mem, mo)
        else:
            horizontal_update_at(sbuf, S.H0, P, p.HP0, mem, mo)
    horizontal_forces_at(sbuf, S.H0, P, p.HP0, mem, mo)
    xdot[V0 + iw + WS_X] += sbuf[ho + HO_FX_WS]
    xdot[V0 + iw + WS_Y] += sbuf[ho + HO_FY_WS]
    xdot[V0 + iw + WS_YAW] += sbuf[ho + HO_MZ_WS]
    xdot[V0 + iw + WS_ROLL] += -h_box * sbuf[ho + HO_FY_WS]
    xdot[V0 + ils + LS_Y] += sbuf[ho + HO_FY_LS_L]
    xdot[V0 + ils + LS_YAW] += sbuf[ho + HO_MZ_LS_L]
    xdot[V0 + ils + N_LS_POS + LS_Y] += sbuf[ho + HO_FY_LS_R]
    xdot[V0 + ils + N_LS_POS + LS_YAW] += sbuf[ho + HO_MZ_LS_R]
    xdot[V0 + CB_X] += sbuf[ho + HO_FX_C]
    xdot[V0 + CB_PITCH] += z_link * sbuf[ho + HO_FX_C]
    xdot[V0 + CB_Y] += sbuf[ho + HO_FY_C]
    xdot[V0 + CB_ROLL] += -z_link * sbuf[ho + HO_FY_C]
    xdot[V0 + CB_TWIST] += -flex * z_link * sbuf[ho + HO_FY_C] * xw_pos / (2.0 * a)
    xdot[V0 + CB_YAW] += sbuf[ho + HO_MZ_C] + xw_pos * sbuf[ho + HO_FY_C]
    if record:
        j0 = 2 * w
        rec[O.O_SLAT_F + j0] = sbuf[ho + HO_F1] + sbuf[ho + HO_F2]
        rec[O.O_SLAT_F + j0 + 1] = sbuf[ho + HO_F3] + sbuf[ho + HO_F4]
        rec[O.O_SLAT_S + j0] = sbuf[hq + HQ_YLS_L] - sbuf[hq + HQ_YC]
        rec[O.O_SLAT_S + j0 + 1] = sbuf[hq + HQ_YLS_R] - sbuf[hq + HQ_YC]
        rec[O.O_SLON_F + j0] = sbuf[ho + HO_FX_L]
        rec[O.O_SLON_F + j0 + 1] = sbuf[ho + HO_FX_R]
        rec[O.O_SLON_S + j0] = (xw - bl * psw) - (sbuf[hq + HQ_XC] - bl * psc_w)
        rec[O.O_SLON_S + j0 + 1] = (xw + bl * psw) - (sbuf[hq + HQ_XC] + bl * psc_w)
        rec[O.O_LSA_M + j0] = sbuf[ho + HO_MYAW_L]
        rec[O.O_LSA_M + j0 + 1] = sbuf[ho + HO_MYAW_R]


# ------------------------------------------------------------------ dampers / actuators
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _damper(x, xdot, P, cmd, j, stroke, srate, pp, pa):
    """Force of supplementary damper ``j`` (on carbody +, on wheelset -) and its state rate.

    passive: viscous with series stiffness and blow-off (internal node state); active:
    commanded force (cmd in [-1, 1] x F_max) through a first-order lag (force state),
    optionally with the passive damper in parallel (``D_BASE``); semi-active: commanded
    coefficient in [c_min, c_max] through the same lag (coefficient state), always dissipative.
    ``pp``, ``pa``: offsets of the passive and actuator parameter blocks in ``P``.
    """
    mode = int(P[p.D_MODE])
    if mode == p.DAMPER_NONE:
        return 0.0
    z = x[D0 + j]
    if mode == p.DAMPER_PASSIVE:
        xdot[D0 + j] = passive_rate(stroke, z, P, pp)
        return passive_force(stroke, z, P, pp)
    u = min(max(cmd[j], -1.0), 1.0)
    if mode == p.DAMPER_ACTIVE:
        xdot[D0 + j] = active_rate(z, u * P[pa + DA_FMAX], P, pa)
        f = active_force(z, P, pa)
        if P[p.D_BASE] > 0.5:
            f += passive_force_rigid(srate, P, pp)
        return f
    xdot[D0 + j] = (action_to_coefficient(u, P, pa) - z) / P[pa + DA_TAU]
    return semi_active_force(srate, z, P, pa)


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _record_damper(rec, j, fd, stroke, srate):
    rec[O.O_DAMP_F + j] = fd
    rec[O.O_DAMP_S + j] = stroke
    rec[O.O_DAMP_V + j] = srate
    rec[O.O_DAMP_P + j] = fd * srate


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def supplementary_dampers(w, x, xdot, P, cmd, sbuf, rec, record):
    """Lateral axlebox dampers of the Kbps test (sec. 4.1, axlebox - carbody) and the yaw
    damper (linkage joining the two axleboxes, stroke = lever b_l (psi_ws - psi_c)) of
    wheelset ``w``: passive, active or semi-active (``_damper``). Without dampers only their
    strokes are recorded."""
    if int(P[p.D_MODE]) == p.DAMPER_NONE and not record:
        return
    a = P[p.A]
    flex = P[p.FLEXIBLE]
    z_ld = P[p.H_LDAMP] - P[p.H_CG]
    h_ld_ws = P[p.H_LDAMP] - P[p.R0]
    xw_pos = _x_of(w, P)
    iw = WS0 + N_WS_POS * w
    yw, phw, psw = x[iw + WS_Y], x[iw + WS_ROLL], x[iw + WS_YAW]
    vyw, vphw, vpsw = x[V0 + iw + WS_Y], x[V0 + iw + WS_ROLL], x[V0 + iw + WS_YAW]
    ph_end = sbuf[KIN0 + S.KIN_ROLL]
    vph_end = sbuf[KIN0 + S.KIN_ROLL_RATE]
    for side in range(2):
        j = 2 * w + side
        ycd = x[CB_Y] + xw_pos * x[CB_YAW] - z_ld * ph_end - sbuf[KIN0 + S.KIN_VERSINE]
        vycd = (x[V0 + CB_Y] + xw_pos * x[V0 + CB_YAW] - z_ld * vph_end
                - sbuf[KIN0 + S.KIN_VERSINE_RATE])
        stroke = (yw - h_ld_ws * phw) - ycd
        srate = (vyw - h_ld_ws * vphw) - vycd
        fd = _damper(x, xdot, P, cmd, j, stroke, srate, p.DLP0, p.DLA0)
        xdot[V0 + iw + WS_Y] -= fd
        xdot[V0 + iw + WS_ROLL] += h_ld_ws * fd
        xdot[V0 + CB_Y] += fd
        xdot[V0 + CB_ROLL] += -z_ld * fd
        xdot[V0 + CB_TWIST] += -flex * z_ld * fd * xw_pos / (2.0 * a)
        xdot[V0 + CB_YAW] += xw_pos * fd
        if record:
            _record_damper(rec, j, fd, stroke, srate)
    lev = P[p.YAW_LEVER]
    stroke = lev * (psw - sbuf[KIN0 + S.KIN_PSI])
    srate = lev * (vpsw - sbuf[KIN0 + S.KIN_PSI_RATE])
    fd = _damper(x, xdot, P, cmd, N_BOX + w, stroke, srate, p.DYP0, p.DYA0)
    xdot[V0 + iw + WS_YAW] -= lev * fd
    xdot[V0 + CB_YAW] += lev * fd
    if record:
        _record_damper(rec, N_BOX + w, fd, stroke, srate)


# ------------------------------------------------------------------ wheelset inertia
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def gyroscopic(w, x, P, xdot):
    """Gyroscopic coupling of the spinning wheelset ``w`` (J_y Omega)."""
    iw = WS0 + N_WS_POS * w
    omega = P[p.SPEED] / P[p.R0] + x[V0 + N_POS + w]
    xdot[V0 + iw + WS_ROLL] += P[p.J_WY] * omega * x[V0 + iw + WS_YAW]
    xdot[V0 + iw + WS_YAW] -= P[p.J_WY] * omega * x[V0 + iw + WS_ROLL]


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def carbody_modes(x, P, xdot):
    """Modal stiffness and damping of the first torsion and bending modes (sec. 3.2)."""
    if P[p.FLEXIBLE] > 0.5:
        xdot[V0 + CB_TWIST] -= P[p.K_TWIST] * x[CB_TWIST] + P[p.C_TWIST] * x[V0 + CB_TWIST]
        xdot[V0 + CB_BEND] -= P[p.K_BEND] * x[CB_BEND] + P[p.C_BEND] * x[V0 + CB_BEND]


# ------------------------------------------------------------------ accelerations
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def accelerations(x, P, xdot, ay_c):
    """Generalised forces (velocity block of ``xdot``) divided by the masses, in place; the
    position block set to the velocities (zero for a rigid track)."""
    F = xdot[V0:]
    static = P[p.STATIC] > 0.5
    rigid_track = P[p.TR_RIGID] > 0.5
    bl = P[p.BL]
    m_ls = P[p.M_LS]
    m_wz = P[p.M_W] + 2.0 * m_ls  # wheelset + leaf springs move together vertically/longit.
    mr = P[p.TR_MR]
    xdot[V0 + CB_X] = F[CB_X] / P[p.M_C]
    xdot[V0 + CB_Y] = F[CB_Y] / P[p.M_C]
    xdot[V0 + CB_Z] = F[CB_Z] / P[p.M_C]
    xdot[V0 + CB_ROLL] = F[CB_ROLL] / P[p.J_CX]
    xdot[V0 + CB_PITCH] = F[CB_PITCH] / P[p.J_CY]
    xdot[V0 + CB_YAW] = F[CB_YAW] / P[p.J_CZ]
    if P[p.FLEXIBLE] > 0.5:
        xdot[V0 + CB_TWIST] = F[CB_TWIST] / P[p.J_TWIST]
        xdot[V0 + CB_BEND] = F[CB_BEND] / P[p.M_BEND]
    else:
        xdot[V0 + CB_TWIST] = 0.0
        xdot[V0 + CB_BEND] = 0.0
    j_wx = P[p.J_WX] + 2.0 * m_ls * bl * bl
    j_wz = P[p.J_WZ] + 2.0 * m_ls * bl * bl
    for w in range(2):
        iw = WS0 + N_WS_POS * w
        xdot[V0 + iw + WS_X] = F[iw + WS_X] / m_wz
        xdot[V0 + iw + WS_Y] = F[iw + WS_Y] / P[p.M_W]
        xdot[V0 + iw + WS_Z] = F[iw + WS_Z] / m_wz
        xdot[V0 + iw + WS_ROLL] = F[iw + WS_ROLL] / j_wx
        xdot[V0 + iw + WS_YAW] = F[iw + WS_YAW] / j_wz
        xdot[V0 + N_POS + w] = 0.0 if static else F[N_POS + w] / P[p.J_WY]
        it = TR0 + N_TR_POS * w
        for d in range(N_TR_POS):
            if rigid_track:
                xdot[V0 + it + d] = 0.0
            elif d == TR_SY:
                xdot[V0 + it + d] = F[it + d] / P[p.TR_MS]
            else:
                xdot[V0 + it + d] = F[it + d] / mr
    for j in range(N_BOX):
        ils = LS0 + N_LS_POS * j
        xdot[V0 + ils + LS_Y] = (F[ils + LS_Y] + m_ls * ay_c) / m_ls
        xdot[V0 + ils + LS_YAW] = F[ils + LS_YAW] / P[p.J_LS]
    # position derivatives = velocities
    for i in range(N_POS):
        xdot[i] = x[V0 + i]
        if rigid_track and i >= TR0:
            xdot[i] = 0.0


# ------------------------------------------------------------------ output recording
@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def record_bodies(x, xdot, t, s, P, rec):
    """Clock, wheelset and carbody displacements, and the carbody floor accelerations above
    both wheelsets (lateral includes the gravity component of the roll)."""
    a = P[p.A]
    flex = P[p.FLEXIBLE]
    wb = P[p.W_BEND_AXLE]
    g = P[p.G]
    hf = P[p.H_FLOOR] - P[p.H_CG]
    rec[O.O_TIME] = t
    rec[O.O_DIST] = s
    rec[O.O_CB_Y] = x[CB_Y]
    rec[O.O_CB_YAW] = x[CB_YAW]
    rec[O.O_CB_ROLL] = x[CB_ROLL]
    for w in range(2):
        iw = WS0 + N_WS_POS * w
        rec[O.O_WS_Y + w] = x[iw + WS_Y]
        rec[O.O_WS_YAW + w] = x[iw + WS_YAW]
        rec[O.O_WS_ROLL + w] = x[iw + WS_ROLL]
        xw_pos = a if w == 0 else -a
        roll_end = x[CB_ROLL] + flex * x[CB_TWIST] * xw_pos / (2.0 * a)
        acc_roll = xdot[V0 + CB_ROLL] + flex * xdot[V0 + CB_TWIST] * xw_pos / (2.0 * a)
        rec[O.O_ACC_Y + w] = (xdot[V0 + CB_Y] + xw_pos * xdot[V0 + CB_YAW]
                              - hf * acc_roll + g * roll_end)
        rec[O.O_ACC_Z + w] = (xdot[V0 + CB_Z] - xw_pos * xdot[V0 + CB_PITCH]
                              + flex * wb * xdot[V0 + CB_BEND])


# ------------------------------------------------------------------ right-hand side
@njit(cache=True, error_model="numpy")
def rhs(x, t, s, P, mem, geo, creep, track, cmd, xdot, rec, record, update, scratch):
    """Time derivative ``xdot`` of the state ``x`` at time ``t`` and distance ``s``.

    ``update``: move friction memories to the current deformations first (first RK stage).
    ``record``: write the measured outputs into ``rec`` (length ``outputs.N_OUT``).
    ``scratch``: :func:`rhs_buffers` (a ``bundles.Scratch``). Returns OK, or RUNAWAY if a
    wheel left the contact tables / the runaway limit.
    """
    return rhs_nodes(x, t, s, P, mem, Tables(geo, creep, creep_force_nodes(creep), track), cmd,
                     xdot, rec, record, update, scratch)


# Compile time: the subsystems and their helpers (here, suspension/*.py, contact lookups) are
# compiled once each and inlined by LLVM (``forceinline=True``: alwaysinline), not by numba
# (``inline="always"`` re-runs the callee's front end and retypes the grown caller at every call
# site: 41 of the 44 CPU s of a cold reset). Same machine code structure, bit-identical
# results; ``track.track_at`` stays a call (``forceinline=False``: inlined three times it
# costs instructions). Callers pass run-time record/update flags: a literal True/False
# compiles another specialisation of the whole kernel.
@njit(cache=True, error_model="numpy", _nrt=False)
def rhs_nodes(x, t, s, P, mem, tables, cmd, xdot, rec, record, update, scratch):
    """:func:`rhs` on the ``bundles.Tables`` ``tables``, whose creep-table node forces
    ``ft = creep_force_nodes(creep)`` the caller takes once (the integrator: once per call,
    not per contact point), and the ``bundles.Scratch`` ``scratch``.

    Compiled without reference counting (``_nrt=False``): nothing here allocates, and numba
    would otherwise place atomic reference counts on every array argument of every inlined
    subsystem call (they cost about 40 % of the run time)."""
    geo, creep, ft, track = tables.geo, tables.creep, tables.ft, tables.track
    tbuf, sbuf = scratch.tbuf, scratch.sbuf
    status = OK
    for i in range(N_STATE):
        xdot[i] = 0.0
    # generalised forces: the velocity block of xdot, divided by the masses at the end;
    # the subsystems index the whole arrays (slices cost atomic reference counts)
    sbuf[LOADS0 + HL_FZ0_L] = P[p.FZ0]
    sbuf[LOADS0 + HL_FZ0_R] = P[p.FZ0]
    track_lookups(track, s, P, tbuf, sbuf)
    # carbody apparent accelerations from the curve at the carbody centre
    ay_c = sbuf[S.TD_APP0 + S.N_APP * S.TB_CB + S.APP_Y]
    az_c = sbuf[S.TD_APP0 + S.N_APP * S.TB_CB + S.APP_Z]
    xdot[V0 + CB_Y] += P[p.M_C] * ay_c
    xdot[V0 + CB_Z] += P[p.M_C] * az_c
    for w in range(2):
        apparent_forces_wheelset(w, P, sbuf, xdot)
        for side in range(2):
            if wheel_rail_contact(w, side, x, P, tbuf, geo, creep, ft, xdot, rec,
                                  record) != OK:
                status = RUNAWAY
        track_masses(w, x, P, xdot)
        carbody_at_wheelset(w, x, P, tbuf, sbuf)
        vertical_leaf_springs(w, x, P, mem, sbuf, xdot, rec, record, update)
        horizontal_suspension(w, x, P, mem, sbuf, xdot, rec, record, update)
        supplementary_dampers(w, x, xdot, P, cmd, sbuf, rec, record)
        gyroscopic(w, x, P, xdot)
    carbody_modes(x, P, xdot)
    accelerations(x, P, xdot, ay_c)
    if record:
        record_bodies(x, xdot, t, s, P, rec)
    return status


def rhs_buffers() -> Scratch:
    """Fresh scratch buffers of :func:`rhs` (track lookups, flat scratch; shapes in
    ``scratch.BUFFER_SHAPES``), for callers outside :func:`integrate`."""
    return Scratch(*(np.zeros(S.BUFFER_SHAPES[k]) for k in Scratch._fields))


@njit(cache=True, error_model="numpy")
def integrate(x, clock, n_steps, dt, P, mem, geo, creep, track, cmd, rec, rec_every, rec_count):
    """Advance ``x`` by ``n_steps`` RK4 steps of ``dt``; record every ``rec_every``-th step.

    ``clock`` = [time, distance, global step index] is updated in place, so integrating in
    chunks gives bit-identical results to one long call. Recorded rows are written into
    ``rec[rec_count[0]:]`` (rec_count is advanced). Returns a status code (0 ok, 1 non-finite
    state, 2 runaway/contact-table exit: OK, NONFINITE, RUNAWAY) and stops at the first
    failure. Allocates the work arrays and runs :func:`integrate_steps`.
    """
    n = x.shape[0]
    return integrate_steps(x, clock, n_steps, dt, P, mem,
                           Tables(geo, creep, creep_force_nodes(creep), track), cmd,
                           Recording(rec, rec_every, rec_count), np.empty((N_RK_STAGES, n)),
                           np.zeros(rec.shape[1]),
                           Scratch(np.zeros((S.N_TRACK_ROWS, N_TK)), np.zeros(S.N_SBUF)))


@njit(cache=True, error_model="numpy", _nrt=False)
def integrate_steps(x, clock, n_steps, dt, P, mem, tables, cmd, recording, work, row, scratch):
    """The time loop of :func:`integrate` on caller-provided bundles and arrays: ``tables``
    (``bundles.Tables``, ``ft`` = ``creep_force_nodes(creep)``), ``recording``
    (``bundles.Recording``), ``work`` (N_RK_STAGES, N_STATE) for the RK stages
    (``RK_STAGES``), ``row`` (N_OUT) and ``scratch`` as :func:`rhs_buffers` (fresh buffers per
    track).

    Compiled without reference counting (``_nrt=False``, as :func:`rhs_nodes`): it allocates
    nothing, and the atomic reference counts numba otherwise places on every array argument
    of every call cost about 40 % of the run time.
    """
    rec, rec_every, rec_count = recording.rows, recording.every, recording.count
    n = x.shape[0]
    k1 = work[RK_K1]
    k2 = work[RK_K2]
    k3 = work[RK_K3]
    k4 = work[RK_K4]
    xt = work[RK_XT]
    V = P[p.SPEED]
    # run-time flags (a literal True/False would compile another specialisation of the large
    # rhs_nodes: ~25 s of cold start each); all stages share the one compiled for rhs()
    update = n_steps >= 0
    off = not update
    for _ in range(n_steps):
        t = clock[C_TIME]
        s = clock[C_DIST]
        do_rec = (int(clock[C_STEPS]) % rec_every == 0) and rec_count[0] < rec.shape[0]
        if do_rec:
            for i in range(row.shape[0]):
                row[i] = 0.0
        st = rhs_nodes(x, t, s, P, mem, tables, cmd, k1, row, do_rec, update, scratch)
        if do_rec:
            for i in range(row.shape[0]):
                rec[rec_count[0], i] = row[i]
            rec_count[0] += 1
        if st != 0:
            return st
        h2 = 0.5 * dt
        for i in range(n):
            xt[i] = x[i] + h2 * k1[i]
        rhs_nodes(xt, t + h2, s + V * h2, P, mem, tables, cmd, k2, row, off, off, scratch)
        for i in range(n):
            xt[i] = x[i] + h2 * k2[i]
        rhs_nodes(xt, t + h2, s + V * h2, P, mem, tables, cmd, k3, row, off, off, scratch)
        for i in range(n):
            xt[i] = x[i] + dt * k3[i]
        rhs_nodes(xt, t + dt, s + V * dt, P, mem, tables, cmd, k4, row, off, off, scratch)
        bad = False
        for i in range(n):
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if not math.isfinite(x[i]):
                bad = True
        clock[C_TIME] = t + dt
        clock[C_DIST] = s + V * dt
        clock[C_STEPS] += 1.0
        if bad:
            return NONFINITE
    return OK
