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
parameters by ``sim/pindex.py``. Adding an element type: one function reading its parameter
block, one call here. The order of the calls is the order in which forces are summed, so it
is part of the numerics (bit-identical results need the same order).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from wagon_env.contact.creep import creep_forces_k
from wagon_env.contact.geometry import (
    G_ACOEF,
    G_ANGLE,
    G_BCOEF,
    G_GAP,
    G_KHERTZ,
    G_RADIUS,
    G_VALID,
    G_YW,
    N_FIELDS,
    N_POINTS,
    STATUS_OK,
    wheel_contact_geometry,
)
from wagon_env.sim import outputs as O
from wagon_env.sim import pindex as p
from wagon_env.sim import scratch as S
from wagon_env.sim.layout import (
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
    CP_SIZE,
    coupling_force,
    coupling_init,
    coupling_update,
    elastic_force,
)
from wagon_env.suspension.dampers import (
    DA_FMAX,
    DA_SIZE,
    DA_TAU,
    DP_SIZE,
    action_to_coefficient,
    active_force,
    active_rate,
    passive_force,
    passive_force_rigid,
    passive_rate,
    semi_active_force,
)
from wagon_env.suspension.horizontal import (
    HM_SIZE,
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
    HP_SIZE,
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
    _deflections,
    horizontal_wheelset_forces_work,
    horizontal_wheelset_update_work,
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
from wagon_env.track.track import track_at as track_lookup

# friction memory per wheelset: horizontal suspension, then the two vertical leaf springs
MEM_WS = HM_SIZE + 2 * CM_SIZE
N_MEMORY = 2 * MEM_WS
N_SBUF = S.N_SBUF

# status codes of the integrator
OK, NONFINITE, RUNAWAY = 0, 1, 2


@njit(cache=True, error_model="numpy")
def _freeze_horizontal(hq, hp, mem_h, hd):
    """Static solve: friction parts zero at the current deflections, sliders unloaded."""
    _deflections(hq, hp, hd)
    for k in range(6):
        coupling_init(mem_h[k * CM_SIZE:(k + 1) * CM_SIZE], hd[k], 0.0)
    mem_h[HM_THETA_L] = hd[6]
    mem_h[HM_THETA_R] = hd[7]


@njit(cache=True, error_model="numpy", inline="always")
def _apparent(g, V, kappa, cant):
    """Lateral and vertical apparent acceleration in the curving, banked track frame.

    The track frame rolls by -cant (positive cant lifts the right rail of a left curve,
    kappa > 0): lateral = g sin(cant) - V^2 kappa cos(cant) (negative = outward for a left
    curve with cant deficiency), vertical = -g cos(cant) - V^2 kappa sin(cant).
    """
    c = math.cos(cant)
    sn = math.sin(cant)
    return g * sn - V * V * kappa * c, -g * c - V * V * kappa * sn


@njit(cache=True, error_model="numpy", inline="always")
def _x_of(w, P):
    """Longitudinal position of wheelset ``w`` from the carbody centre (+a leading)."""
    return P[p.A] if w == 0 else -P[p.A]


# ------------------------------------------------------------------ track and apparent forces
@njit(cache=True, error_model="numpy")
def track_lookups(track, s, P, tbuf, sbuf):
    """Track at both wheelsets and at the carbody centre into ``tbuf``; skipped when the rows
    already hold distance ``s`` (RK stages 2 and 3, and stage 4 = next step's stage 1, share
    their distance). The key lives in ``sbuf`` (zeroed buffers hold no key), so a set of
    buffers must serve one track only."""
    key = sbuf[S.SB_TRACK_KEY[0]:S.SB_TRACK_KEY[1]]
    if key[S.TK_KEY_VALID] > 0.5 and key[S.TK_KEY_S] == s:
        return
    a = P[p.A]
    track_lookup(track, s, tbuf[S.TB_CB])
    track_lookup(track, s + a, tbuf[S.TB_WS])
    track_lookup(track, s - a, tbuf[S.TB_WS + 1])
    key[S.TK_KEY_S] = s
    key[S.TK_KEY_VALID] = 1.0


@njit(cache=True, error_model="numpy")
def apparent_forces_wheelset(w, P, tk, F):
    """Apparent (curving, cant) forces on wheelset ``w``, its leaf springs and its track."""
    ay_app, az_app = _apparent(P[p.G], P[p.SPEED], tk[TK_CURV], tk[TK_CANT])
    iw = WS0 + N_WS_POS * w
    it = TR0 + N_TR_POS * w
    m_wz = P[p.M_W] + 2.0 * P[p.M_LS]  # wheelset + leaf springs move together vertically
    F[iw + WS_Y] += P[p.M_W] * ay_app
    F[iw + WS_Z] += m_wz * az_app
    if not P[p.TR_RIGID] > 0.5:
        mr = P[p.TR_MR]
        for r_i in (it + TR_LY, it + TR_RY):
            F[r_i] += mr * ay_app
        for r_i in (it + TR_LZ, it + TR_RZ):
            F[r_i] += mr * az_app
        F[it + TR_SY] += P[p.TR_MS] * ay_app


# ------------------------------------------------------------------ wheel-rail contact
@njit(cache=True, error_model="numpy")
def wheel_rail_contact(w, side, q, v, P, tk, geo, creep, F, gbuf, fbuf, rec, record):
    """Normal and creep forces of wheel ``2 w + side`` (all its contact points) on the
    wheelset and the rail (thesis sec. 3.4). Returns RUNAWAY if the wheel left the lateral
    limit or the geometry table, else OK."""
    V = P[p.SPEED]
    static = P[p.STATIC] > 0.5
    rigid_track = P[p.TR_RIGID] > 0.5
    iw = WS0 + N_WS_POS * w
    it = TR0 + N_TR_POS * w
    kap = tk[TK_CURV]
    yw, zw = q[iw + WS_Y], q[iw + WS_Z]
    phw, psw = q[iw + WS_ROLL], q[iw + WS_YAW]
    vxw, vyw, vzw = v[iw + WS_X], v[iw + WS_Y], v[iw + WS_Z]
    vphw, vpsw = v[iw + WS_ROLL], v[iw + WS_YAW]
    omega = V / P[p.R0] + v[N_POS + w]
    status = OK
    sg = 1.0 if side == 0 else -1.0
    wheel = 2 * w + side
    if side == 0:
        y_r = q[it + TR_LY] + tk[TK_YL]
        z_r = q[it + TR_LZ] + tk[TK_ZL]
        vy_r = v[it + TR_LY]
        vz_r = v[it + TR_LZ]
        iry, irz = it + TR_LY, it + TR_LZ
    else:
        y_r = q[it + TR_RY] + tk[TK_YR]
        z_r = q[it + TR_RZ] + tk[TK_ZR]
        vy_r = v[it + TR_RY]
        vz_r = v[it + TR_RZ]
        iry, irz = it + TR_RY, it + TR_RZ
    dy = yw - y_r
    if abs(dy) > P[p.MAX_LAT]:
        status = RUNAWAY
    if wheel_contact_geometry(geo, sg, dy, phw, gbuf) != STATUS_OK:
        status = RUNAWAY
    y_sum = 0.0
    q_sum = 0.0
    e_sum = 0.0
    for k in range(N_POINTS):
        if gbuf[k, G_VALID] < 0.5:
            continue
        gam = gbuf[k, G_ANGLE]
        cg = math.cos(gam)
        sgam = math.sin(gam)
        dv = z_r - zw - gbuf[k, G_GAP]
        dn = dv * cg
        if dn <= 0.0:
            if record and k == 0:
                rec[O.O_CREEPX + wheel] = 0.0
                rec[O.O_CREEPY + wheel] = 0.0
            continue
        nf = gbuf[k, G_KHERTZ] * dn * math.sqrt(dn)
        r = gbuf[k, G_RADIUS]
        yc_w = gbuf[k, G_YW]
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
            ca = gbuf[k, G_ACOEF] * n13
            cb = gbuf[k, G_BCOEF] * n13
            creep_forces_k(creep, ca, cb, nf, xi, eta, spin, P[p.MU], P[p.G_SHEAR],
                           P[p.KALKER_RED], fbuf)
            fx = fbuf[0]
            fy = fbuf[1]
            mz = fbuf[2]
        # force on the wheel in track axes
        fwy = fy * cg - sg * nf * sgam
        fwz = sg * fy * sgam + nf * cg
        F[iw + WS_X] += fx
        F[iw + WS_Y] += fwy
        F[iw + WS_Z] += fwz
        F[iw + WS_ROLL] += sg * yc_w * fwz + r * fwy
        F[iw + WS_YAW] += -sg * yc_w * fx + mz * cg
        F[N_POS + w] += -r * fx
        if not rigid_track:
            F[iry] -= fwy
            F[irz] -= fwz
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
@njit(cache=True, error_model="numpy")
def track_masses(w, q, v, P, F):
    """Rails on their vertical and lateral pads, sleeper on the ballast, under wheelset ``w``
    (thesis sec. 3.3); nothing on rigid track."""
    if P[p.TR_RIGID] > 0.5:
        return
    it = TR0 + N_TR_POS * w
    ysl = q[it + TR_SY]
    vsl = v[it + TR_SY]
    for r_y in (it + TR_LY, it + TR_RY):
        fr = P[p.TR_KRY] * (q[r_y] - ysl) + P[p.TR_CRY] * (v[r_y] - vsl)
        F[r_y] -= fr
        F[it + TR_SY] += fr
    for r_z in (it + TR_LZ, it + TR_RZ):
        F[r_z] -= P[p.TR_KRZ] * q[r_z] + P[p.TR_CRZ] * v[r_z]
    F[it + TR_SY] -= P[p.TR_KSY] * ysl + P[p.TR_CSY] * vsl


# ------------------------------------------------------------------ carbody at a wheelset
@njit(cache=True, error_model="numpy")
def carbody_at_wheelset(w, q, v, P, tk, tc, kin):
    """Carbody seen from the local track at wheelset ``w`` into ``kin`` (KIN_* of scratch).

    In curves the track turns by the heading difference x (kappa_c + kappa_w) / 2 and
    deviates laterally by the versine x^2 (2 kappa_c + kappa_w) / 6 (linear curvature between
    the two points); in transitions it twists by the cant difference; the flexible carbody
    adds its torsion at the end."""
    V = P[p.SPEED]
    a = P[p.A]
    flex = P[p.FLEXIBLE]
    xw_pos = _x_of(w, P)
    kap = tk[TK_CURV]
    kap_c = tc[TK_CURV]
    dk_c = tc[TK_DKAPPA]
    dk_w = tk[TK_DKAPPA]
    kin[S.KIN_PSI] = q[CB_YAW] - xw_pos * 0.5 * (kap_c + kap)
    kin[S.KIN_PSI_RATE] = v[CB_YAW] - xw_pos * 0.5 * V * (dk_c + dk_w)
    kin[S.KIN_VERSINE] = xw_pos * xw_pos * (2.0 * kap_c + kap) / 6.0
    kin[S.KIN_VERSINE_RATE] = xw_pos * xw_pos * V * (2.0 * dk_c + dk_w) / 6.0
    kin[S.KIN_ROLL] = (q[CB_ROLL] + flex * q[CB_TWIST] * xw_pos / (2.0 * a) + tk[TK_CANT]
                       - tc[TK_CANT])
    kin[S.KIN_ROLL_RATE] = (v[CB_ROLL] + flex * v[CB_TWIST] * xw_pos / (2.0 * a)
                            + V * (tk[TK_DCANT] - tc[TK_DCANT]))


# ------------------------------------------------------------------ vertical leaf springs
@njit(cache=True, error_model="numpy")
def vertical_leaf_springs(w, q, P, mem_w, kin, loads, F, rec, record, update):
    """Both leaf springs of wheelset ``w`` as vertical friction coupling elements (Eq. 25-28):
    compression from the unloaded spring; their forces are the dynamic axlebox loads
    (``loads[HL_FZ_*]``) of the horizontal suspension."""
    static = P[p.STATIC] > 0.5
    a = P[p.A]
    bl = P[p.BL]
    flex = P[p.FLEXIBLE]
    wb = P[p.W_BEND_AXLE]
    z_link = P[p.H_LINK] - P[p.H_CG]
    vp = P[p.VP0:p.VP0 + CP_SIZE]
    xw_pos = _x_of(w, P)
    iw = WS0 + N_WS_POS * w
    zw, phw = q[iw + WS_Z], q[iw + WS_ROLL]
    ph_end = kin[S.KIN_ROLL]
    for side in range(2):
        sg = 1.0 if side == 0 else -1.0
        py = sg * bl
        zb = zw + py * phw
        zcp = q[CB_Z] + py * ph_end - xw_pos * q[CB_PITCH] + flex * wb * q[CB_BEND]
        comp = P[p.VZ_STATIC] + (zb - zcp)
        mv = mem_w[HM_SIZE + side * CM_SIZE:HM_SIZE + (side + 1) * CM_SIZE]
        scale = elastic_force(comp, vp, 1.0)
        if scale < 0.0:
            scale = 0.0
        if update:
            if static:
                coupling_init(mv, comp, 0.0)
            else:
                coupling_update(comp, vp, mv, scale)
        fz_el = coupling_force(comp, vp, mv, scale)
        loads[2 + side] = fz_el
        # +fz_el on the carbody (up, rolled lever), -fz_el on the wheelset
        lever_y = py - z_link * ph_end
        F[CB_Z] += fz_el
        F[CB_ROLL] += lever_y * fz_el
        F[CB_TWIST] += flex * lever_y * fz_el * xw_pos / (2.0 * a)
        F[CB_PITCH] += -(xw_pos + z_link * q[CB_PITCH]) * fz_el
        F[CB_BEND] += flex * wb * fz_el
        F[iw + WS_Z] -= fz_el
        F[iw + WS_ROLL] -= py * fz_el
        if record:
            rec[O.O_SVERT_F + 2 * w + side] = fz_el
            rec[O.O_SVERT_S + 2 * w + side] = zb - zcp


# ------------------------------------------------------------------ horizontal suspension
@njit(cache=True, error_model="numpy")
def horizontal_suspension(w, q, P, mem_w, kin, sbuf, F, rec, record, update):
    """Links, yaw coupling, stops and bearing play of wheelset ``w`` (Eq. 29-55, 65)."""
    static = P[p.STATIC] > 0.5
    a = P[p.A]
    bl = P[p.BL]
    flex = P[p.FLEXIBLE]
    z_link = P[p.H_LINK] - P[p.H_CG]
    h_box = P[p.H_BOX] - P[p.R0]  # box seat above axle centre
    hp = P[p.HP0:p.HP0 + HP_SIZE]
    hq = sbuf[S.SB_HQ[0]:S.SB_HQ[1]]
    ho = sbuf[S.SB_HO[0]:S.SB_HO[1]]
    hd = sbuf[S.SB_HD[0]:S.SB_HD[1]]
    loads = sbuf[S.SB_LOADS[0]:S.SB_LOADS[1]]
    hw = sbuf[S.SB_HW[0]:S.SB_HW[1]]
    mem_h = mem_w[:HM_SIZE]
    xw_pos = _x_of(w, P)
    iw = WS0 + N_WS_POS * w
    ils = LS0 + N_LS_POS * 2 * w
    xw, yw = q[iw + WS_X], q[iw + WS_Y]
    phw, psw = q[iw + WS_ROLL], q[iw + WS_YAW]
    psc_w = kin[S.KIN_PSI]
    ph_end = kin[S.KIN_ROLL]
    hq[HQ_XC] = q[CB_X] + z_link * q[CB_PITCH]
    hq[HQ_YC] = q[CB_Y] + xw_pos * q[CB_YAW] - z_link * ph_end - kin[S.KIN_VERSINE]
    hq[HQ_PSIC] = psc_w
    hq[HQ_XWS] = xw
    hq[HQ_YWS] = yw - h_box * phw
    hq[HQ_PSIWS] = psw
    hq[HQ_PSILS_L] = q[ils + LS_YAW]
    hq[HQ_PSILS_R] = q[ils + N_LS_POS + LS_YAW]
    hq[HQ_YLS_L] = q[ils + LS_Y]
    hq[HQ_YLS_R] = q[ils + N_LS_POS + LS_Y]
    if update:
        if static:
            _freeze_horizontal(hq, hp, mem_h, hd)
        else:
            horizontal_wheelset_update_work(hq, hp, mem_h, loads, hw)
    horizontal_wheelset_forces_work(hq, hp, mem_h, loads, ho, hw)
    F[iw + WS_X] += ho[HO_FX_WS]
    F[iw + WS_Y] += ho[HO_FY_WS]
    F[iw + WS_YAW] += ho[HO_MZ_WS]
    F[iw + WS_ROLL] += -h_box * ho[HO_FY_WS]
    F[ils + LS_Y] += ho[HO_FY_LS_L]
    F[ils + LS_YAW] += ho[HO_MZ_LS_L]
    F[ils + N_LS_POS + LS_Y] += ho[HO_FY_LS_R]
    F[ils + N_LS_POS + LS_YAW] += ho[HO_MZ_LS_R]
    F[CB_X] += ho[HO_FX_C]
    F[CB_PITCH] += z_link * ho[HO_FX_C]
    F[CB_Y] += ho[HO_FY_C]
    F[CB_ROLL] += -z_link * ho[HO_FY_C]
    F[CB_TWIST] += -flex * z_link * ho[HO_FY_C] * xw_pos / (2.0 * a)
    F[CB_YAW] += ho[HO_MZ_C] + xw_pos * ho[HO_FY_C]
    if record:
        j0 = 2 * w
        rec[O.O_SLAT_F + j0] = ho[HO_F1] + ho[HO_F2]
        rec[O.O_SLAT_F + j0 + 1] = ho[HO_F3] + ho[HO_F4]
        rec[O.O_SLAT_S + j0] = hq[HQ_YLS_L] - hq[HQ_YC]
        rec[O.O_SLAT_S + j0 + 1] = hq[HQ_YLS_R] - hq[HQ_YC]
        rec[O.O_SLON_F + j0] = ho[HO_FX_L]
        rec[O.O_SLON_F + j0 + 1] = ho[HO_FX_R]
        rec[O.O_SLON_S + j0] = (xw - bl * psw) - (hq[HQ_XC] - bl * psc_w)
        rec[O.O_SLON_S + j0 + 1] = (xw + bl * psw) - (hq[HQ_XC] + bl * psc_w)
        rec[O.O_LSA_M + j0] = ho[HO_MYAW_L]
        rec[O.O_LSA_M + j0 + 1] = ho[HO_MYAW_R]


# ------------------------------------------------------------------ dampers / actuators
@njit(cache=True, error_model="numpy", inline="always")
def _damper(x, xdot, P, cmd, j, stroke, srate, pp, pa):
    """Force of supplementary damper ``j`` (on carbody +, on wheelset -) and its state rate.

    passive: viscous with series stiffness and blow-off (internal node state); active:
    commanded force (cmd in [-1, 1] x F_max) through a first-order lag (force state),
    optionally with the passive damper in parallel (``D_BASE``); semi-active: commanded
    coefficient in [c_min, c_max] through the same lag (coefficient state), always dissipative.
    """
    mode = int(P[p.D_MODE])
    if mode == p.DAMPER_NONE:
        return 0.0
    z = x[D0 + j]
    if mode == p.DAMPER_PASSIVE:
        xdot[D0 + j] = passive_rate(stroke, z, pp)
        return passive_force(stroke, z, pp)
    u = min(max(cmd[j], -1.0), 1.0)
    if mode == p.DAMPER_ACTIVE:
        xdot[D0 + j] = active_rate(z, u * pa[DA_FMAX], pa)
        f = active_force(z, pa)
        if P[p.D_BASE] > 0.5:
            f += passive_force_rigid(srate, pp)
        return f
    xdot[D0 + j] = (action_to_coefficient(u, pa) - z) / pa[DA_TAU]
    return semi_active_force(srate, z, pa)


@njit(cache=True, error_model="numpy", inline="always")
def _record_damper(rec, j, fd, stroke, srate):
    rec[O.O_DAMP_F + j] = fd
    rec[O.O_DAMP_S + j] = stroke
    rec[O.O_DAMP_V + j] = srate
    rec[O.O_DAMP_P + j] = fd * srate


@njit(cache=True, error_model="numpy")
def supplementary_dampers(w, x, xdot, P, cmd, kin, F, rec, record):
    """Lateral axlebox dampers of the Kbps test (sec. 4.1, axlebox - carbody) and the yaw
    damper (linkage joining the two axleboxes, stroke = lever b_l (psi_ws - psi_c)) of
    wheelset ``w``: passive, active or semi-active (``_damper``)."""
    a = P[p.A]
    flex = P[p.FLEXIBLE]
    z_ld = P[p.H_LDAMP] - P[p.H_CG]
    h_ld_ws = P[p.H_LDAMP] - P[p.R0]
    dlp = P[p.DLP0:p.DLP0 + DP_SIZE]
    dla = P[p.DLA0:p.DLA0 + DA_SIZE]
    dyp = P[p.DYP0:p.DYP0 + DP_SIZE]
    dya = P[p.DYA0:p.DYA0 + DA_SIZE]
    q = x[:N_POS]
    v = x[V0:]
    xw_pos = _x_of(w, P)
    iw = WS0 + N_WS_POS * w
    yw, phw, psw = q[iw + WS_Y], q[iw + WS_ROLL], q[iw + WS_YAW]
    vyw, vphw, vpsw = v[iw + WS_Y], v[iw + WS_ROLL], v[iw + WS_YAW]
    ph_end = kin[S.KIN_ROLL]
    vph_end = kin[S.KIN_ROLL_RATE]
    for side in range(2):
        j = 2 * w + side
        ycd = q[CB_Y] + xw_pos * q[CB_YAW] - z_ld * ph_end - kin[S.KIN_VERSINE]
        vycd = v[CB_Y] + xw_pos * v[CB_YAW] - z_ld * vph_end - kin[S.KIN_VERSINE_RATE]
        stroke = (yw - h_ld_ws * phw) - ycd
        srate = (vyw - h_ld_ws * vphw) - vycd
        fd = _damper(x, xdot, P, cmd, j, stroke, srate, dlp, dla)
        F[iw + WS_Y] -= fd
        F[iw + WS_ROLL] += h_ld_ws * fd
        F[CB_Y] += fd
        F[CB_ROLL] += -z_ld * fd
        F[CB_TWIST] += -flex * z_ld * fd * xw_pos / (2.0 * a)
        F[CB_YAW] += xw_pos * fd
        if record:
            _record_damper(rec, j, fd, stroke, srate)
    lev = P[p.YAW_LEVER]
    stroke = lev * (psw - kin[S.KIN_PSI])
    srate = lev * (vpsw - kin[S.KIN_PSI_RATE])
    fd = _damper(x, xdot, P, cmd, 4 + w, stroke, srate, dyp, dya)
    F[iw + WS_YAW] -= lev * fd
    F[CB_YAW] += lev * fd
    if record:
        _record_damper(rec, 4 + w, fd, stroke, srate)


# ------------------------------------------------------------------ wheelset inertia
@njit(cache=True, error_model="numpy")
def gyroscopic(w, v, P, F):
    """Gyroscopic coupling of the spinning wheelset ``w`` (J_y Omega)."""
    iw = WS0 + N_WS_POS * w
    omega = P[p.SPEED] / P[p.R0] + v[N_POS + w]
    F[iw + WS_ROLL] += P[p.J_WY] * omega * v[iw + WS_YAW]
    F[iw + WS_YAW] -= P[p.J_WY] * omega * v[iw + WS_ROLL]


@njit(cache=True, error_model="numpy")
def carbody_modes(q, v, P, F):
    """Modal stiffness and damping of the first torsion and bending modes (sec. 3.2)."""
    if P[p.FLEXIBLE] > 0.5:
        F[CB_TWIST] -= P[p.K_TWIST] * q[CB_TWIST] + P[p.C_TWIST] * v[CB_TWIST]
        F[CB_BEND] -= P[p.K_BEND] * q[CB_BEND] + P[p.C_BEND] * v[CB_BEND]


# ------------------------------------------------------------------ accelerations
@njit(cache=True, error_model="numpy")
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
    for j in range(4):
        ils = LS0 + N_LS_POS * j
        xdot[V0 + ils + LS_Y] = (F[ils + LS_Y] + m_ls * ay_c) / m_ls
        xdot[V0 + ils + LS_YAW] = F[ils + LS_YAW] / P[p.J_LS]
    # position derivatives = velocities
    for i in range(N_POS):
        xdot[i] = x[V0 + i]
        if rigid_track and i >= TR0:
            xdot[i] = 0.0


# ------------------------------------------------------------------ output recording
@njit(cache=True, error_model="numpy")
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
def rhs(x, t, s, P, mem, geo, creep, track, cmd, xdot, rec, record, update, gbuf, tbuf, fbuf,
        sbuf):
    """Time derivative ``xdot`` of the state ``x`` at time ``t`` and distance ``s``.

    ``update``: move friction memories to the current deformations first (first RK stage).
    ``record``: write the measured outputs into ``rec`` (length ``outputs.N_OUT``).
    Scratch buffers: ``rhs_buffers()`` (layout in ``sim/scratch.py``). Returns OK, or RUNAWAY
    if a wheel left the contact tables / the runaway limit.
    """
    status = OK
    for i in range(N_STATE):
        xdot[i] = 0.0
    # generalised forces (velocity block of xdot filled with forces, divided by mass at end)
    F = xdot[V0:]
    q = x[:N_POS]
    v = x[V0:]
    loads = sbuf[S.SB_LOADS[0]:S.SB_LOADS[1]]
    kin = sbuf[S.SB_KIN[0]:S.SB_KIN[1]]
    loads[0] = P[p.FZ0]
    loads[1] = P[p.FZ0]
    track_lookups(track, s, P, tbuf, sbuf)
    tc = tbuf[S.TB_CB]
    # carbody apparent accelerations from the curve at the carbody centre
    ay_c, az_c = _apparent(P[p.G], P[p.SPEED], tc[TK_CURV], tc[TK_CANT])
    F[CB_Y] += P[p.M_C] * ay_c
    F[CB_Z] += P[p.M_C] * az_c
    for w in range(2):
        tk = tbuf[S.TB_WS + w]
        mem_w = mem[MEM_WS * w:MEM_WS * (w + 1)]
        apparent_forces_wheelset(w, P, tk, F)
        for side in range(2):
            if wheel_rail_contact(w, side, q, v, P, tk, geo, creep, F, gbuf, fbuf, rec,
                                  record) != OK:
                status = RUNAWAY
        track_masses(w, q, v, P, F)
        carbody_at_wheelset(w, q, v, P, tk, tc, kin)
        vertical_leaf_springs(w, q, P, mem_w, kin, loads, F, rec, record, update)
        horizontal_suspension(w, q, P, mem_w, kin, sbuf, F, rec, record, update)
        supplementary_dampers(w, x, xdot, P, cmd, kin, F, rec, record)
        gyroscopic(w, v, P, F)
    carbody_modes(q, v, P, F)
    accelerations(x, P, xdot, ay_c)
    if record:
        record_bodies(x, xdot, t, s, P, rec)
    return status


def rhs_buffers() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Scratch arrays of :func:`rhs` (contact points, track lookups, creep forces, suspension;
    shapes in ``scratch.BUFFER_SHAPES``), for callers outside :func:`integrate`."""
    return tuple(np.zeros(S.BUFFER_SHAPES[k]) for k in ("gbuf", "tbuf", "fbuf", "sbuf"))


@njit(cache=True, error_model="numpy")
def integrate(x, clock, n_steps, dt, P, mem, geo, creep, track, cmd, rec, rec_every, rec_count):
    """Advance ``x`` by ``n_steps`` RK4 steps of ``dt``; record every ``rec_every``-th step.

    ``clock`` = [time, distance, global step index] is updated in place, so integrating in
    chunks gives bit-identical results to one long call. Recorded rows are written into
    ``rec[rec_count[0]:]`` (rec_count is advanced). Returns a status code (0 ok, 1 non-finite
    state, 2 runaway/contact-table exit: OK, NONFINITE, RUNAWAY) and stops at the first
    failure.
    """
    n = x.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    row = np.zeros(rec.shape[1])
    gbuf = np.zeros((N_POINTS, N_FIELDS))
    tbuf = np.zeros((S.N_TRACK_ROWS, N_TK))
    fbuf = np.zeros(S.N_CREEP)
    sbuf = np.zeros(S.N_SBUF)
    V = P[p.SPEED]
    for _ in range(n_steps):
        t = clock[0]
        s = clock[1]
        do_rec = (int(clock[2]) % rec_every == 0) and rec_count[0] < rec.shape[0]
        if do_rec:
            row[:] = 0.0
        st = rhs(x, t, s, P, mem, geo, creep, track, cmd, k1, row, do_rec, True, gbuf, tbuf, fbuf,
                 sbuf)
        if do_rec:
            rec[rec_count[0], :] = row
            rec_count[0] += 1
        if st != 0:
            return st
        h2 = 0.5 * dt
        for i in range(n):
            xt[i] = x[i] + h2 * k1[i]
        rhs(xt, t + h2, s + V * h2, P, mem, geo, creep, track, cmd, k2, row, False, False,
            gbuf, tbuf, fbuf, sbuf)
        for i in range(n):
            xt[i] = x[i] + h2 * k2[i]
        rhs(xt, t + h2, s + V * h2, P, mem, geo, creep, track, cmd, k3, row, False, False,
            gbuf, tbuf, fbuf, sbuf)
        for i in range(n):
            xt[i] = x[i] + dt * k3[i]
        rhs(xt, t + dt, s + V * dt, P, mem, geo, creep, track, cmd, k4, row, False, False,
            gbuf, tbuf, fbuf, sbuf)
        bad = False
        for i in range(n):
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if not math.isfinite(x[i]):
                bad = True
        clock[0] = t + dt
        clock[1] = s + V * dt
        clock[2] += 1.0
        if bad:
            return NONFINITE
    return OK
