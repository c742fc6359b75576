"""Horizontal suspension of one wheelset (thesis sec. 3.1.5, Eq. 29-55, 65): numba assembly.

Per axlebox (left "12" at y = +b_l, right "34" at y = -b_l): one longitudinal coupling element
between axlebox and carbody (Eq. 52-53, 55), two lateral coupling elements between carbody and
leaf spring at x = +a_al (elements 1, 3) and x = -a_al (elements 2, 4) (Eq. 29-32, 36-51), the
yaw coupling leaf spring - axlebox (rotational spring in series with a friction slider,
Eq. 65), longitudinal and lateral bump stops (sec. 3.1.7) and the lateral bearing play between
leaf spring and axlebox (sec. 3.1.8, 5.9).

Signature (all flat float64 arrays; index constants below)::

    horizontal_wheelset_forces(q, p, mem, loads, out) -> None   # pure: every RK stage
    horizontal_wheelset_update(q, p, mem, loads) -> None         # once per accepted step

The time loop uses the same assembly on whole arrays at offsets (no slices):
``horizontal_forces_at(b, bo, p, po, mem, mo)`` / ``horizontal_update_at(...)`` with q, loads
and out in one scratch block ``b[bo:bo + HX_SIZE]`` (``HX_*`` layout below).

``q`` (HQ_SIZE) displacements in the track frame, small angles:
    HQ_XC, HQ_YC, HQ_PSIC: carbody longitudinal, lateral displacement and yaw AT THE WHEELSET
        (the carbody point above the wheelset centre: y_c + a_ca psi_c for a rigid carbody,
        plus flexible-mode contributions if any);
    HQ_XWS, HQ_YWS, HQ_PSIWS: wheelset;
    HQ_PSILS_L, HQ_PSILS_R: absolute yaw angles of the left / right leaf spring (own DOF; the
        relative yaw psi_ls - psi_ws of Eq. 44-47 drives the yaw coupling);
    HQ_YLS_L, HQ_YLS_R: absolute lateral displacement of the leaf springs (pass y_ws when the
        leaf springs are rigidly constrained to the axleboxes).
``p`` (HP_SIZE) parameters from :func:`wagon_env.suspension.cases.wheelset_params`.
``mem`` (HM_SIZE) element memories: six coupling memories (CM_SIZE each) and the two slider
    angles; initialise with :func:`new_horizontal_memory`.
``loads`` (HL_SIZE): static and dynamic vertical axlebox loads [N]. With HP_VARIABLE = 0 the
    static loads scale all characteristics (Eq. 55 with Fz = Fz0); with HP_VARIABLE = 1 the
    dynamic loads do and the lateral elements follow the link forces F1, F2 (Eq. 56-64,
    sec. 5.8).
``out`` (HO_SIZE) generalised forces, small-angle, moments about the vertical axis:
    HO_FX_WS, HO_FY_WS, HO_MZ_WS: on the wheelset (about its centre);
    HO_FY_LS_L, HO_MZ_LS_L, HO_FY_LS_R, HO_MZ_LS_R: on the leaf springs (about the axlebox);
        when the leaf springs are constrained to the axleboxes add HO_FY_LS_* to the wheelset
        lateral force (the constraint transmits it);
    HO_FX_C, HO_FY_C, HO_MZ_C: on the carbody, moments about the carbody point above the
        wheelset centre (transfer to the carbody centre: Mz += a_ca * Fy);
    diagnostics: element forces HO_FX_L, HO_FX_R, HO_F1..HO_F4 (positive with the deflection
        body - carbody) and yaw-coupling moments HO_MYAW_L, HO_MYAW_R (on the wheelset).
Action and reaction sum to zero exactly (tested).
"""

from __future__ import annotations

import numpy as np

from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout

from .coupling import CM_DIR, CM_SIZE, CP_SIZE, coupling_force, coupling_update
from .elements import (
    bearing_play_force,
    bumpstop_force,
    yaw_breakout_moment,
    yaw_coupling_moment,
    yaw_coupling_update,
)
from .links import LG_SIZE, lateral_scales, longitudinal_scale

#: ``q``: displacements in the track frame (module doc)
HQ = NamedLayout([
    Block("x_c", 1, "m", description="carbody longitudinal displacement at the wheelset"),
    Block("y_c", 1, "m", description="carbody lateral displacement at the wheelset"),
    Block("psi_c", 1, "rad", description="carbody yaw"),
    Block("x_ws", 1, "m"), Block("y_ws", 1, "m"), Block("psi_ws", 1, "rad"),
    Block("psi_ls_l", 1, "rad", description="left leaf-spring yaw (absolute)"),
    Block("psi_ls_r", 1, "rad", description="right leaf-spring yaw (absolute)"),
    Block("y_ls_l", 1, "m", description="left leaf-spring lateral displacement (absolute)"),
    Block("y_ls_r", 1, "m", description="right leaf-spring lateral displacement (absolute)"),
])
HQ_XC, HQ_YC, HQ_PSIC = HQ.index("x_c"), HQ.index("y_c"), HQ.index("psi_c")
HQ_XWS, HQ_YWS, HQ_PSIWS = HQ.index("x_ws"), HQ.index("y_ws"), HQ.index("psi_ws")
HQ_PSILS_L, HQ_PSILS_R = HQ.index("psi_ls_l"), HQ.index("psi_ls_r")
HQ_YLS_L, HQ_YLS_R = HQ.index("y_ls_l"), HQ.index("y_ls_r")
HQ_SIZE = HQ.size

#: ``p``: parameters of one wheelset's horizontal suspension (``cases.wheelset_params``)
HP = NamedLayout([
    Block("a_al", 1, "m", description="longitudinal position of the lateral elements a_al"),
    Block("b_l", 1, "m", description="lateral semi-distance of the axleboxes b_l"),
    Block("variable", 1, "-", description="1: continuously variable characteristics (5.8)"),
    Block("mu_lsa", 1, "-", description="friction coefficient leaf spring - axlebox mu_lsa"),
    Block("r_lsa", 1, "m", description="mean contact radius r of Eq. 65"),
    Block("k_psi", 1, "N m/rad", description="yaw stiffness in series with the slider"),
    Block("stop_x_play", 1, "m", description="longitudinal bump-stop play"),
    Block("stop_x_k", 1, "N/m", description="longitudinal bump-stop stiffness"),
    Block("stop_y_play", 1, "m", description="lateral bump-stop play"),
    Block("stop_y_k", 1, "N/m", description="lateral bump-stop stiffness"),
    Block("stop_onset", 1, "m", description="progressive onset width of the stops"),
    Block("play", 1, "m", description="total lateral bearing play leaf spring - axlebox"),
    Block("play_k", 1, "N/m",
          description="stiffness outside the play (rigid constraint when play = 0)"),
    Block("play_onset", 1, "m", description="onset width of the bearing-play spring"),
    Block("geo", LG_SIZE, "SI", description="link geometry (links.py)"),
    Block("cx", CP_SIZE, "SI", description="longitudinal coupling element (normalised)"),
    Block("cy", CP_SIZE, "SI",
          description="lateral coupling element (per-axlebox normalised)"),
])
HP_A_AL, HP_B_L, HP_VARIABLE = HP.index("a_al"), HP.index("b_l"), HP.index("variable")
HP_MU_LSA, HP_R_LSA, HP_K_PSI = HP.index("mu_lsa"), HP.index("r_lsa"), HP.index("k_psi")
HP_STOP_X_PLAY, HP_STOP_X_K = HP.index("stop_x_play"), HP.index("stop_x_k")
HP_STOP_Y_PLAY, HP_STOP_Y_K = HP.index("stop_y_play"), HP.index("stop_y_k")
HP_STOP_ONSET = HP.index("stop_onset")
HP_PLAY, HP_PLAY_K, HP_PLAY_ONSET = HP.index("play"), HP.index("play_k"), HP.index("play_onset")
HP_GEO, HP_CX, HP_CY = HP.start("geo"), HP.start("cx"), HP.start("cy")
HP_SIZE = HP.size

#: ``mem``: the six coupling memories (CM_SIZE each) and the two slider angles
HM = NamedLayout([
    *(Block(f"coupling_{e}", CM_SIZE, "SI", description=f"coupling element {e}")
      for e in ("x_l", "x_r", "y1", "y2", "y3", "y4")),
    Block("theta_l", 1, "rad", description="left yaw-coupling slider angle"),
    Block("theta_r", 1, "rad", description="right yaw-coupling slider angle"),
])
HM_X_L, HM_X_R = HM.start("coupling_x_l"), HM.start("coupling_x_r")
HM_Y1, HM_Y2 = HM.start("coupling_y1"), HM.start("coupling_y2")
HM_Y3, HM_Y4 = HM.start("coupling_y3"), HM.start("coupling_y4")
HM_THETA_L, HM_THETA_R = HM.index("theta_l"), HM.index("theta_r")
HM_SIZE = HM.size

#: ``loads``: static and dynamic vertical axlebox loads
HL = NamedLayout([Block("fz0_l", 1, "N"), Block("fz0_r", 1, "N"), Block("fz_l", 1, "N"),
                  Block("fz_r", 1, "N")])
HL_FZ0_L, HL_FZ0_R = HL.index("fz0_l"), HL.index("fz0_r")
HL_FZ_L, HL_FZ_R = HL.index("fz_l"), HL.index("fz_r")
HL_SIZE = HL.size

#: ``out``: generalised forces and diagnostics (module doc)
HO = NamedLayout([
    Block("fx_ws", 1, "N"), Block("fy_ws", 1, "N"), Block("mz_ws", 1, "N m"),
    Block("fy_ls_l", 1, "N"), Block("mz_ls_l", 1, "N m"),
    Block("fy_ls_r", 1, "N"), Block("mz_ls_r", 1, "N m"),
    Block("fx_c", 1, "N"), Block("fy_c", 1, "N"), Block("mz_c", 1, "N m"),
    Block("fx_l", 1, "N"), Block("fx_r", 1, "N"),
    Block("f1", 1, "N"), Block("f2", 1, "N"), Block("f3", 1, "N"), Block("f4", 1, "N"),
    Block("myaw_l", 1, "N m"), Block("myaw_r", 1, "N m"),
])
HO_FX_WS, HO_FY_WS, HO_MZ_WS = HO.index("fx_ws"), HO.index("fy_ws"), HO.index("mz_ws")
HO_FY_LS_L, HO_MZ_LS_L = HO.index("fy_ls_l"), HO.index("mz_ls_l")
HO_FY_LS_R, HO_MZ_LS_R = HO.index("fy_ls_r"), HO.index("mz_ls_r")
HO_FX_C, HO_FY_C, HO_MZ_C = HO.index("fx_c"), HO.index("fy_c"), HO.index("mz_c")
HO_FX_L, HO_FX_R = HO.index("fx_l"), HO.index("fx_r")
HO_F1, HO_F2, HO_F3, HO_F4 = HO.index("f1"), HO.index("f2"), HO.index("f3"), HO.index("f4")
HO_MYAW_L, HO_MYAW_R = HO.index("myaw_l"), HO.index("myaw_r")
HO_SIZE = HO.size

#: the elements: index of each element's deflection and load scale in the work array
HE = NamedLayout([
    Block("x_l", 1, "m", description="longitudinal coupling, left"),
    Block("x_r", 1, "m", description="longitudinal coupling, right"),
    Block("y1", 1, "m"), Block("y2", 1, "m"), Block("y3", 1, "m"), Block("y4", 1, "m"),
    Block("yaw_l", 1, "rad", description="leaf spring - wheelset relative yaw, left"),
    Block("yaw_r", 1, "rad", description="leaf spring - wheelset relative yaw, right"),
])
HE_X_L, HE_X_R = HE.index("x_l"), HE.index("x_r")
HE_Y1, HE_Y2, HE_Y3, HE_Y4 = HE.index("y1"), HE.index("y2"), HE.index("y3"), HE.index("y4")
HE_YAW_L, HE_YAW_R = HE.index("yaw_l"), HE.index("yaw_r")
N_COUPLINGS = HE_Y4 + 1                   # HE_X_L..HE_Y4: friction coupling elements
N_ELEMENTS = HE.size
assert (HE_Y3, HE_Y4, HE_YAW_R) == (HE_Y1 + 2, HE_Y2 + 2, HE_YAW_L + 1)  # per-side strides
assert HM.count("coupling_x_l") * N_COUPLINGS == HM_THETA_L  # coupling memories in HE order

#: one scratch block holding q, loads, out and the work array (kernel time loop). The
#: kernels pass whole arrays with offsets: slices (views) of numba arrays cost two atomic
#: reference-count operations each, a large part of the right-hand side when taken per call.
HX = NamedLayout([
    Block("q", HQ_SIZE, "SI", entries=HQ.names),
    Block("loads", HL_SIZE, "N", entries=HL.names),
    Block("out", HO_SIZE, "SI", entries=HO.names),
    Block("d", N_ELEMENTS, "SI", description="element deflections (HE_*)",
          entries=tuple(f"d_{n}" for n in HE.names)),
    Block("sc", N_ELEMENTS, "N", description="element load scales (HE_*)",
          entries=tuple(f"sc_{n}" for n in HE.names)),
    Block("fx", 2, "N", description="the 2 longitudinal element forces the variable scales "
          "were computed from", entries=("fx_l", "fx_r")),
])
HX_Q, HX_LOADS, HX_OUT = HX.start("q"), HX.start("loads"), HX.start("out")
HX_D, HX_SC = HX.start("d"), HX.start("sc")
HX_FX_L, HX_FX_R = HX.start("fx"), HX.start("fx") + 1
HX_SIZE = HX.size

#: one row of :func:`quasi_static_carbody_yaw`'s result: the outputs, then the leaf-spring
#: yaw angles
QS = NamedLayout([
    Block("out", HO_SIZE, "SI", entries=HO.names),
    Block("psi_ls_l", 1, "rad"),
    Block("psi_ls_r", 1, "rad"),
])
QS_PSILS_L, QS_PSILS_R = QS.index("psi_ls_l"), QS.index("psi_ls_r")
QS_SIZE = QS.size


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def link_deflections(q: np.ndarray, p: np.ndarray, d: np.ndarray, qo: int = 0, po: int = 0,
                     do: int = 0) -> None:
    """Element deflections (body minus carbody), Eq. 36-47, into d[do:do + N_ELEMENTS]
    (``HE_*``); q and p at offsets qo, po."""
    a_al = p[po + HP_A_AL]
    b_l = p[po + HP_B_L]
    xc, yc, psic = q[qo + HQ_XC], q[qo + HQ_YC], q[qo + HQ_PSIC]
    xw, psiw = q[qo + HQ_XWS], q[qo + HQ_PSIWS]
    d[do + HE_X_L] = (xw - b_l * psiw) - (xc - b_l * psic)  # longitudinal left, Eq. 42 - Eq. 36
    d[do + HE_X_R] = (xw + b_l * psiw) - (xc + b_l * psic)  # longitudinal right, Eq. 43 - Eq. 37
    yl, yr = q[qo + HQ_YLS_L], q[qo + HQ_YLS_R]
    pl, pr = q[qo + HQ_PSILS_L], q[qo + HQ_PSILS_R]
    d[do + HE_Y1] = (yl + a_al * pl) - (yc + a_al * psic)  # element 1, Eq. 44 - Eq. 38
    d[do + HE_Y2] = (yl - a_al * pl) - (yc - a_al * psic)  # element 2, Eq. 45 - Eq. 39
    d[do + HE_Y3] = (yr + a_al * pr) - (yc + a_al * psic)  # element 3, Eq. 46 - Eq. 40
    d[do + HE_Y4] = (yr - a_al * pr) - (yc - a_al * psic)  # element 4, Eq. 47 - Eq. 41
    d[do + HE_YAW_L] = pl - psiw  # relative yaw leaf spring - wheelset, left
    d[do + HE_YAW_R] = pr - psiw


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _scales(b: np.ndarray, bo: int, p: np.ndarray, po: int, mem: np.ndarray, mo: int) -> None:
    """Load scales of the six coupling elements and the yaw-coupling loads into the HX_SC
    part of the block ``b[bo:]``, from its loads and deflections; with variable
    characteristics also the longitudinal element forces they follow (HX_FX_L, HX_FX_R)."""
    var = p[po + HP_VARIABLE]
    d = bo + HX_D
    sc = bo + HX_SC
    for side in range(2):
        fz0 = b[bo + HX_LOADS + HL_FZ0_L + side]
        fz = b[bo + HX_LOADS + HL_FZ_L + side]
        sx = longitudinal_scale(fz, fz0, var)
        b[sc + HE_X_L + side] = sx
        if var != 0.0:
            fx_el = coupling_force(b[d + HE_X_L + side], p, mem, sx, po + HP_CX,
                                   mo + HM_X_L + side * CM_SIZE)
            b[bo + HX_FX_L + side] = fx_el
            # force on the axlebox is -fx_el; axlebox offset relative to the carbody d[side]
            s1, s2 = lateral_scales(fz, -fx_el, b[d + HE_X_L + side], p, po + HP_GEO)
            fzy = fz
        else:
            s1 = 0.5 * fz0
            s2 = 0.5 * fz0
            fzy = fz0
        b[sc + HE_Y1 + 2 * side] = s1
        b[sc + HE_Y2 + 2 * side] = s2
        b[sc + HE_YAW_L + side] = fzy


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def horizontal_forces_at(b: np.ndarray, bo: int, p: np.ndarray, po: int, mem: np.ndarray,
                         mo: int) -> None:
    """Generalised suspension forces of one wheelset (pure in q for given mem), see module
    doc: the block ``b[bo:bo + HX_SIZE]`` holds q (HX_Q), loads (HX_LOADS) and receives out
    (HX_OUT); parameters at ``p[po:]``, memory at ``mem[mo:]``."""
    q = bo + HX_Q
    d = bo + HX_D
    sc = bo + HX_SC
    out = bo + HX_OUT
    link_deflections(b, p, b, q, po, d)
    _scales(b, bo, p, po, mem, mo)
    cx = po + HP_CX
    cy = po + HP_CY
    a_al = p[po + HP_A_AL]
    b_l = p[po + HP_B_L]
    if p[po + HP_VARIABLE] != 0.0:  # _scales evaluated them, same arguments and memory
        fxl = b[bo + HX_FX_L]
        fxr = b[bo + HX_FX_R]
    else:
        fxl = coupling_force(b[d + HE_X_L], p, mem, b[sc + HE_X_L], cx, mo + HM_X_L)
        fxr = coupling_force(b[d + HE_X_R], p, mem, b[sc + HE_X_R], cx, mo + HM_X_R)
    f1 = coupling_force(b[d + HE_Y1], p, mem, b[sc + HE_Y1], cy, mo + HM_Y1)
    f2 = coupling_force(b[d + HE_Y2], p, mem, b[sc + HE_Y2], cy, mo + HM_Y2)
    f3 = coupling_force(b[d + HE_Y3], p, mem, b[sc + HE_Y3], cy, mo + HM_Y3)
    f4 = coupling_force(b[d + HE_Y4], p, mem, b[sc + HE_Y4], cy, mo + HM_Y4)
    kpsi = p[po + HP_K_PSI]
    ml = yaw_coupling_moment(b[d + HE_YAW_L], mem[mo + HM_THETA_L], kpsi,
                             yaw_breakout_moment(p[po + HP_MU_LSA], p[po + HP_R_LSA],
                                                 b[sc + HE_YAW_L]))
    mr = yaw_coupling_moment(b[d + HE_YAW_R], mem[mo + HM_THETA_R], kpsi,
                             yaw_breakout_moment(p[po + HP_MU_LSA], p[po + HP_R_LSA],
                                                 b[sc + HE_YAW_R]))
    # bump stops per axlebox (wheelset - carbody) and bearing play (leaf spring - axlebox)
    on = p[po + HP_STOP_ONSET]
    sxl = bumpstop_force(b[d + HE_X_L], p[po + HP_STOP_X_PLAY], p[po + HP_STOP_X_K], on)
    sxr = bumpstop_force(b[d + HE_X_R], p[po + HP_STOP_X_PLAY], p[po + HP_STOP_X_K], on)
    dy_box = b[q + HQ_YWS] - b[q + HQ_YC]
    sy = 2.0 * bumpstop_force(dy_box, p[po + HP_STOP_Y_PLAY], p[po + HP_STOP_Y_K], on)
    pon = p[po + HP_PLAY_ONSET]
    fpl = bearing_play_force(b[q + HQ_YLS_L] - b[q + HQ_YWS], p[po + HP_PLAY],
                             p[po + HP_PLAY_K], pon)
    fpr = bearing_play_force(b[q + HQ_YLS_R] - b[q + HQ_YWS], p[po + HP_PLAY],
                             p[po + HP_PLAY_K], pon)

    txl = fxl + sxl
    txr = fxr + sxr
    b[out + HO_FX_WS] = -txl - txr
    b[out + HO_FY_WS] = fpl + fpr - sy
    b[out + HO_MZ_WS] = b_l * txl - b_l * txr + ml + mr
    b[out + HO_FY_LS_L] = -(f1 + f2) - fpl
    b[out + HO_MZ_LS_L] = -a_al * (f1 - f2) - ml  # Eq. 31 (sign: forces on the leaf spring)
    b[out + HO_FY_LS_R] = -(f3 + f4) - fpr
    b[out + HO_MZ_LS_R] = -a_al * (f3 - f4) - mr  # Eq. 32
    b[out + HO_FX_C] = txl + txr
    b[out + HO_FY_C] = f1 + f2 + f3 + f4 + sy
    b[out + HO_MZ_C] = -b_l * txl + b_l * txr + a_al * (f1 - f2 + f3 - f4)
    b[out + HO_FX_L] = fxl
    b[out + HO_FX_R] = fxr
    b[out + HO_F1] = f1
    b[out + HO_F2] = f2
    b[out + HO_F3] = f3
    b[out + HO_F4] = f4
    b[out + HO_MYAW_L] = ml
    b[out + HO_MYAW_R] = mr


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def horizontal_update_at(b: np.ndarray, bo: int, p: np.ndarray, po: int, mem: np.ndarray,
                         mo: int) -> None:
    """Move all element memories after an accepted step (reversals, slider angles); block,
    parameter and memory offsets as :func:`horizontal_forces_at`."""
    d = bo + HX_D
    sc = bo + HX_SC
    link_deflections(b, p, b, bo + HX_Q, po, d)
    _scales(b, bo, p, po, mem, mo)  # scales with the memory valid during the step
    cx = po + HP_CX
    cy = po + HP_CY
    coupling_update(b[d + HE_X_L], p, mem, b[sc + HE_X_L], cx, mo + HM_X_L)
    coupling_update(b[d + HE_X_R], p, mem, b[sc + HE_X_R], cx, mo + HM_X_R)
    for k in range(4):
        coupling_update(b[d + HE_Y1 + k], p, mem, b[sc + HE_Y1 + k], cy,
                        mo + HM_Y1 + k * CM_SIZE)
    kpsi = p[po + HP_K_PSI]
    mem[mo + HM_THETA_L] = yaw_coupling_update(
        b[d + HE_YAW_L], mem[mo + HM_THETA_L], kpsi,
        yaw_breakout_moment(p[po + HP_MU_LSA], p[po + HP_R_LSA], b[sc + HE_YAW_L]))
    mem[mo + HM_THETA_R] = yaw_coupling_update(
        b[d + HE_YAW_R], mem[mo + HM_THETA_R], kpsi,
        yaw_breakout_moment(p[po + HP_MU_LSA], p[po + HP_R_LSA], b[sc + HE_YAW_R]))


@njit(cache=True, error_model="numpy", inline="always")
def _block(q: np.ndarray, loads: np.ndarray) -> np.ndarray:
    b = np.zeros(HX_SIZE)
    b[HX_Q:HX_Q + HQ_SIZE] = q
    b[HX_LOADS:HX_LOADS + HL_SIZE] = loads
    return b


@njit(cache=True, error_model="numpy")
def horizontal_wheelset_forces(q: np.ndarray, p: np.ndarray, mem: np.ndarray,
                               loads: np.ndarray, out: np.ndarray) -> None:
    """Generalised suspension forces of one wheelset (pure in q for given mem), see module doc
    (separate arrays; the time loop uses :func:`horizontal_forces_at`)."""
    b = _block(q, loads)
    horizontal_forces_at(b, 0, p, 0, mem, 0)
    out[:] = b[HX_OUT:HX_OUT + HO_SIZE]


@njit(cache=True, error_model="numpy")
def horizontal_wheelset_update(q: np.ndarray, p: np.ndarray, mem: np.ndarray,
                               loads: np.ndarray) -> None:
    """Move all element memories after an accepted step (reversals, slider angles)."""
    horizontal_update_at(_block(q, loads), 0, p, 0, mem, 0)


def new_horizontal_memory(n: int | None = None) -> np.ndarray:
    """Memory at rest for one wheelset (shape (HM_SIZE,)) or ``n`` wheelsets (n, HM_SIZE)."""
    mem = np.zeros(HM_SIZE if n is None else (n, HM_SIZE))
    for k in range(N_COUPLINGS):
        mem[..., HM_X_L + k * CM_SIZE + CM_DIR] = 1.0
    return mem


@njit(cache=True, error_model="numpy")
def _relax_leaf_spring(q: np.ndarray, p: np.ndarray, mem: np.ndarray, loads: np.ndarray,
                       out: np.ndarray, side: int) -> None:
    """Quasi-static leaf-spring yaw: solve Mz_ls(psi_ls) = 0 by bisection (massless spring)."""
    iq = HQ_PSILS_L + side
    io = HO_MZ_LS_L + 2 * side
    if p[HP_A_AL] == 0.0:  # previous model: no moment on the leaf spring, it follows the axle
        q[iq] = q[HQ_PSIWS]
        return
    lo = q[HQ_PSIWS] - 0.05
    hi = q[HQ_PSIWS] + 0.05
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        q[iq] = mid
        horizontal_wheelset_forces(q, p, mem, loads, out)
        if out[io] > 0.0:  # Mz decreases with psi_ls
            lo = mid
        else:
            hi = mid
    q[iq] = 0.5 * (lo + hi)


@njit(cache=True, error_model="numpy")
def quasi_static_carbody_yaw(psi_c: np.ndarray, a_ca: float, p: np.ndarray,
                             loads: np.ndarray, mem: np.ndarray, res: np.ndarray) -> None:
    """Wheelset fixed, carbody yaw history psi_c imposed (Fig. 28), massless leaf springs.

    ``res`` (n, QS_SIZE): the outputs per sample plus the leaf-spring yaw angles (``QS``).
    """
    q = np.zeros(HQ_SIZE)
    out = np.zeros(HO_SIZE)
    for i in range(psi_c.shape[0]):
        q[HQ_PSIC] = psi_c[i]
        q[HQ_YC] = a_ca * psi_c[i]
        for side in range(2):
            _relax_leaf_spring(q, p, mem, loads, out, side)
        horizontal_wheelset_update(q, p, mem, loads)
        horizontal_wheelset_forces(q, p, mem, loads, out)
        res[i, :HO_SIZE] = out
        res[i, QS_PSILS_L] = q[HQ_PSILS_L]
        res[i, QS_PSILS_R] = q[HQ_PSILS_R]
