"""Numba kernels of the full wagon model: right-hand side and fixed-step RK4 integrator.

Equations (thesis ch. 3; see docs/MODEL.md): Newton-Euler equations with small rotations in
the track-following frame, for a flexible carbody (6 rigid DOF + first torsion + first
vertical bending, sec. 3.2), two wheelsets, four leaf springs with lateral and yaw DOF,
and the moving track (5 DOF per wheelset, sec. 3.3). Non-linear wheel-rail contact from
precomputed geometry and creep tables; suspension elements with friction memory (Eq. 9-65).

Friction memories are updated at the first RK stage of every step, from the element
deformations at the accepted state, before the forces of that stage are computed. Element
forces inside a step are pure functions of the deformation given the memory.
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
    HO_SIZE,
    HP_SIZE,
    HQ_PSIC,
    HQ_PSILS_L,
    HQ_PSILS_R,
    HQ_PSIWS,
    HQ_SIZE,
    HQ_XC,
    HQ_XWS,
    HQ_YC,
    HQ_YLS_L,
    HQ_YLS_R,
    HQ_YWS,
    HW_SIZE,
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
from wagon_env.vehicle import pindex as p
from wagon_env.vehicle.pindex import MEM_WS

N_SBUF = HQ_SIZE + HO_SIZE + 12 + HW_SIZE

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


@njit(cache=True, error_model="numpy")
def rhs(x, t, s, P, mem, geo, creep, track, cmd, xdot, rec, record, update, gbuf, tbuf, fbuf,
        sbuf):
    """Time derivative ``xdot`` of the state ``x`` at time ``t`` and distance ``s``.

    ``update``: move friction memories to the current deformations first (first RK stage).
    ``record``: write the measured outputs into ``rec`` (length ``outputs.N_OUT``).
    Returns 0, or 2 if a wheel left the contact tables / the runaway limit.
    """
    g = P[p.G]
    V = P[p.SPEED]
    static = P[p.STATIC] > 0.5
    a = P[p.A]
    bl = P[p.BL]
    hcg = P[p.H_CG]
    flex = P[p.FLEXIBLE]
    status = 0
    for i in range(N_STATE):
        xdot[i] = 0.0
    # generalised forces (velocity block of xdot filled with forces, divided by mass at end)
    F = xdot[V0:]
    q = x[:N_POS]
    v = x[V0:]

    # carbody kinematics
    xc, yc, zc = q[CB_X], q[CB_Y], q[CB_Z]
    phc, thc, psc, qt, qb = q[CB_ROLL], q[CB_PITCH], q[CB_YAW], q[CB_TWIST], q[CB_BEND]
    vyc = v[CB_Y]
    vphc, vpsc, vqt, vqb = v[CB_ROLL], v[CB_YAW], v[CB_TWIST], v[CB_BEND]
    wb = P[p.W_BEND_AXLE]
    z_link = P[p.H_LINK] - hcg
    z_ld = P[p.H_LDAMP] - hcg
    h_box = P[p.H_BOX] - P[p.R0]  # box seat above axle centre
    h_ld_ws = P[p.H_LDAMP] - P[p.R0]
    m_ls = P[p.M_LS]
    m_wz = P[p.M_W] + 2.0 * m_ls  # wheelset + leaf springs move together vertically/longit.
    mr = P[p.TR_MR]
    rigid_track = P[p.TR_RIGID] > 0.5
    hp = P[p.HP0:p.HP0 + HP_SIZE]
    vp = P[p.VP0:p.VP0 + CP_SIZE]
    dlp = P[p.DLP0:p.DLP0 + DP_SIZE]
    dla = P[p.DLA0:p.DLA0 + DA_SIZE]
    dyp = P[p.DYP0:p.DYP0 + DP_SIZE]
    dya = P[p.DYA0:p.DYA0 + DA_SIZE]
    hq = sbuf[0:HQ_SIZE]
    ho = sbuf[HQ_SIZE:HQ_SIZE + HO_SIZE]
    hd = sbuf[HQ_SIZE + HO_SIZE:HQ_SIZE + HO_SIZE + 8]
    loads = sbuf[HQ_SIZE + HO_SIZE + 8:HQ_SIZE + HO_SIZE + 12]
    hw = sbuf[HQ_SIZE + HO_SIZE + 12:HQ_SIZE + HO_SIZE + 12 + HW_SIZE]
    loads[0] = P[p.FZ0]
    loads[1] = P[p.FZ0]

    # carbody apparent accelerations from the curve at the carbody centre
    track_lookup(track, s, tbuf[2])
    ay_c, az_c = _apparent(g, V, tbuf[2, TK_CURV], tbuf[2, TK_CANT])
    F[CB_Y] += P[p.M_C] * ay_c
    F[CB_Z] += P[p.M_C] * az_c

    for w in range(2):
        xw_pos = a if w == 0 else -a
        iw = WS0 + N_WS_POS * w
        it = TR0 + N_TR_POS * w
        s_w = s + xw_pos
        tk = tbuf[w]
        track_lookup(track, s_w, tk)
        kap = tk[TK_CURV]
        ay_app, az_app = _apparent(g, V, kap, tk[TK_CANT])
        xw, yw, zw = q[iw + WS_X], q[iw + WS_Y], q[iw + WS_Z]
        phw, psw = q[iw + WS_ROLL], q[iw + WS_YAW]
        vxw, vyw, vzw = v[iw + WS_X], v[iw + WS_Y], v[iw + WS_Z]
        vphw, vpsw = v[iw + WS_ROLL], v[iw + WS_YAW]
        omega = V / P[p.R0] + v[N_POS + w]
        # wheelset + leaf springs: apparent forces
        F[iw + WS_Y] += P[p.M_W] * ay_app
        F[iw + WS_Z] += m_wz * az_app
        if not rigid_track:
            for r_i in (it + TR_LY, it + TR_RY):
                F[r_i] += mr * ay_app
            for r_i in (it + TR_LZ, it + TR_RZ):
                F[r_i] += mr * az_app
            F[it + TR_SY] += P[p.TR_MS] * ay_app

        # ---------------- wheel-rail contact ----------------
        for side in range(2):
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
                status = 2
            if wheel_contact_geometry(geo, sg, dy, phw, gbuf) != STATUS_OK:
                status = 2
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

        # ---------------- track masses ----------------
        if not rigid_track:
            ysl = q[it + TR_SY]
            vsl = v[it + TR_SY]
            for r_y in (it + TR_LY, it + TR_RY):
                fr = P[p.TR_KRY] * (q[r_y] - ysl) + P[p.TR_CRY] * (v[r_y] - vsl)
                F[r_y] -= fr
                F[it + TR_SY] += fr
            for r_z in (it + TR_LZ, it + TR_RZ):
                F[r_z] -= P[p.TR_KRZ] * q[r_z] + P[p.TR_CRZ] * v[r_z]
            F[it + TR_SY] -= P[p.TR_KSY] * ysl + P[p.TR_CSY] * vsl

        # ---------------- suspension of this wheelset (thesis sec. 3.1) ----------------
        mh = MEM_WS * w
        mem_h = mem[mh:mh + HM_SIZE]
        # carbody seen from the local track at this wheelset: in curves the track turns by
        # the heading difference x (kappa_c + kappa_w) / 2 and deviates laterally by the
        # versine x^2 (2 kappa_c + kappa_w) / 6 (linear curvature between the two points);
        # in transitions it twists by the cant difference
        kap_c = tbuf[2, TK_CURV]
        dk_c = tbuf[2, TK_DKAPPA]
        dk_w = tk[TK_DKAPPA]
        psc_w = psc - xw_pos * 0.5 * (kap_c + kap)
        vpsc_w = vpsc - xw_pos * 0.5 * V * (dk_c + dk_w)
        y_vers = xw_pos * xw_pos * (2.0 * kap_c + kap) / 6.0
        vy_vers = xw_pos * xw_pos * V * (2.0 * dk_c + dk_w) / 6.0
        ph_end = phc + flex * qt * xw_pos / (2.0 * a) + tk[TK_CANT] - tbuf[2, TK_CANT]
        vph_end = vphc + flex * vqt * xw_pos / (2.0 * a) + V * (tk[TK_DCANT] - tbuf[2, TK_DCANT])
        # vertical leaf springs (Eq. 25-28): compression from the unloaded spring
        for side in range(2):
            sg = 1.0 if side == 0 else -1.0
            py = sg * bl
            zb = zw + py * phw
            zcp = zc + py * ph_end - xw_pos * thc + flex * wb * qb
            comp = P[p.VZ_STATIC] + (zb - zcp)
            mv = mem[mh + HM_SIZE + side * CM_SIZE:mh + HM_SIZE + (side + 1) * CM_SIZE]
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
            F[CB_PITCH] += -(xw_pos + z_link * thc) * fz_el
            F[CB_BEND] += flex * wb * fz_el
            F[iw + WS_Z] -= fz_el
            F[iw + WS_ROLL] -= py * fz_el
            if record:
                rec[O.O_SVERT_F + 2 * w + side] = fz_el
                rec[O.O_SVERT_S + 2 * w + side] = zb - zcp
        # horizontal suspension: links, yaw coupling, stops, bearing play (Eq. 29-55, 65)
        hq[HQ_XC] = xc + z_link * thc
        hq[HQ_YC] = yc + xw_pos * psc - z_link * ph_end - y_vers
        hq[HQ_PSIC] = psc_w
        hq[HQ_XWS] = xw
        hq[HQ_YWS] = yw - h_box * phw
        hq[HQ_PSIWS] = psw
        ils = LS0 + N_LS_POS * 2 * w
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
        # lateral axlebox dampers of the Kbps test (sec. 4.1): axlebox - carbody
        for side in range(2):
            j = 2 * w + side
            ycd = yc + xw_pos * psc - z_ld * ph_end - y_vers
            vycd = vyc + xw_pos * vpsc - z_ld * vph_end - vy_vers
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
                rec[O.O_DAMP_F + j] = fd
                rec[O.O_DAMP_S + j] = stroke
                rec[O.O_DAMP_V + j] = srate
                rec[O.O_DAMP_P + j] = fd * srate
        # yaw damper: linkage joining the two axleboxes, stroke = lever b_l (psi_ws - psi_c)
        lev = P[p.YAW_LEVER]
        stroke = lev * (psw - psc_w)
        srate = lev * (vpsw - vpsc_w)
        fd = _damper(x, xdot, P, cmd, 4 + w, stroke, srate, dyp, dya)
        F[iw + WS_YAW] -= lev * fd
        F[CB_YAW] += lev * fd
        if record:
            rec[O.O_DAMP_F + 4 + w] = fd
            rec[O.O_DAMP_S + 4 + w] = stroke
            rec[O.O_DAMP_V + 4 + w] = srate
            rec[O.O_DAMP_P + 4 + w] = fd * srate
            rec[O.O_WS_Y + w] = yw
            rec[O.O_WS_YAW + w] = psw
            rec[O.O_WS_ROLL + w] = phw
        # gyroscopic coupling of the spinning wheelset (J_y Omega)
        F[iw + WS_ROLL] += P[p.J_WY] * omega * vpsw
        F[iw + WS_YAW] -= P[p.J_WY] * omega * vphw

    # carbody structural modes
    if flex > 0.5:
        F[CB_TWIST] -= P[p.K_TWIST] * qt + P[p.C_TWIST] * vqt
        F[CB_BEND] -= P[p.K_BEND] * qb + P[p.C_BEND] * vqb

    # ---------------- accelerations ----------------
    xdot[V0 + CB_X] = F[CB_X] / P[p.M_C]
    xdot[V0 + CB_Y] = F[CB_Y] / P[p.M_C]
    xdot[V0 + CB_Z] = F[CB_Z] / P[p.M_C]
    xdot[V0 + CB_ROLL] = F[CB_ROLL] / P[p.J_CX]
    xdot[V0 + CB_PITCH] = F[CB_PITCH] / P[p.J_CY]
    xdot[V0 + CB_YAW] = F[CB_YAW] / P[p.J_CZ]
    if flex > 0.5:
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
    if record:
        rec[O.O_TIME] = t
        rec[O.O_DIST] = s
        rec[O.O_CB_Y] = yc
        rec[O.O_CB_YAW] = psc
        rec[O.O_CB_ROLL] = phc
        hf = P[p.H_FLOOR] - hcg
        for w in range(2):
            xw_pos = a if w == 0 else -a
            roll_end = phc + flex * qt * xw_pos / (2.0 * a)
            acc_roll = xdot[V0 + CB_ROLL] + flex * xdot[V0 + CB_TWIST] * xw_pos / (2.0 * a)
            rec[O.O_ACC_Y + w] = (xdot[V0 + CB_Y] + xw_pos * xdot[V0 + CB_YAW]
                                  - hf * acc_roll + g * roll_end)
            rec[O.O_ACC_Z + w] = (xdot[V0 + CB_Z] - xw_pos * xdot[V0 + CB_PITCH]
                                  + flex * wb * xdot[V0 + CB_BEND])
    return status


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


def rhs_buffers() -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Scratch arrays of :func:`rhs` (contact points, track lookups, creep forces, suspension),
    for callers outside :func:`integrate`."""
    return (np.zeros((N_POINTS, N_FIELDS)), np.zeros((3, N_TK)), np.zeros(3), np.zeros(N_SBUF))


@njit(cache=True, error_model="numpy")
def integrate(x, clock, n_steps, dt, P, mem, geo, creep, track, cmd, rec, rec_every, rec_count):
    """Advance ``x`` by ``n_steps`` RK4 steps of ``dt``; record every ``rec_every``-th step.

    ``clock`` = [time, distance, global step index] is updated in place, so integrating in
    chunks gives bit-identical results to one long call. Recorded rows are written into
    ``rec[rec_count[0]:]`` (rec_count is advanced). Returns a status code (0 ok, 1 non-finite
    state, 2 runaway/contact-table exit) and stops at the first failure.
    """
    n = x.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xt = np.empty(n)
    row = np.zeros(rec.shape[1])
    gbuf = np.zeros((N_POINTS, N_FIELDS))
    tbuf = np.zeros((3, N_TK))
    fbuf = np.zeros(3)
    sbuf = np.zeros(N_SBUF)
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
