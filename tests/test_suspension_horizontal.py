"""Horizontal suspension of one wheelset: Eq. 29-54, previous model, Fig. 28."""

import numpy as np
import pytest

from wagon_env.suspension import axlebox_load, load_suspension_cases, wheelset_params
from wagon_env.suspension import horizontal as H
from wagon_env.suspension.report import fig28_data

CFG = load_suspension_cases()
FZ = axlebox_load(22.5)
LOADS = np.full(H.HL_SIZE, FZ)
# generalised coordinates of the Eq. 54 test: carbody (x, y, psi) then wheelset (x, y, psi)
Q_IDX = (H.HQ_XC, H.HQ_YC, H.HQ_PSIC, H.HQ_XWS, H.HQ_YWS, H.HQ_PSIWS)


def _forces(q, p, mem, loads=LOADS):
    out = np.zeros(H.HO_SIZE)
    H.horizontal_wheelset_forces(q, p, mem, loads, out)
    return out


def _locked_q(v):
    """Leaf springs locked to the wheelset in yaw and lateral (Eq. 54 assumption)."""
    q = np.zeros(H.HQ_SIZE)
    for i, k in enumerate(Q_IDX):
        q[k] = v[i]
    q[H.HQ_PSILS_L] = q[H.HQ_PSILS_R] = q[H.HQ_PSIWS]
    q[H.HQ_YLS_L] = q[H.HQ_YLS_R] = q[H.HQ_YWS]
    return q


def _locked_generalised(out):
    """(carbody Fx, Fy, Mz, locked wheelset+leaf springs Fx, Fy, Mz)."""
    return np.array([out[H.HO_FX_C], out[H.HO_FY_C], out[H.HO_MZ_C], out[H.HO_FX_WS],
                     out[H.HO_FY_WS] + out[H.HO_FY_LS_L] + out[H.HO_FY_LS_R],
                     out[H.HO_MZ_WS] + out[H.HO_MZ_LS_L] + out[H.HO_MZ_LS_R]])


def _jacobian(fun, n, h=1e-8):
    cols = []
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        cols.append((fun(e) - fun(-e)) / (2 * h))
    return -np.array(cols).T  # stiffness K = -dF/dq


def eq54_matrix(kx, ky_el, b_l, a_al, fz):
    """Eq. 54: F_ws = -Fz Kd (q_ws - q_c), Kd = diag(2kx, 4ky, 2(2 ky a_al^2 + kx b_l^2))."""
    kd = fz * np.diag([2 * kx, 4 * ky_el, 2 * (2 * ky_el * a_al ** 2 + kx * b_l ** 2)])
    return np.block([[kd, -kd], [-kd, kd]])  # rows: carbody, wheelset; cols: carbody, wheelset


@pytest.mark.parametrize("cases", [("kx3", "ky3"), ("kx4", "ky1"), ("kx1", "ky5")])
def test_linearised_stiffness_equals_eq54(cases):
    kx, ky = cases
    p = wheelset_params(CFG, kx, ky)
    mem = H.new_horizontal_memory()
    k = _jacobian(lambda v: _locked_generalised(_forces(_locked_q(v), p, mem)), 6)
    # linearised stiffness of the elements at rest = initial stiffness k1 (Fig. 5b); the
    # per-axlebox lateral value is shared by the two elements (ky_el = k1/2)
    kx1 = CFG["link_cases"][kx]["k1"]
    ky1 = CFG["link_cases"][ky]["k1"] / 2
    a_al, b_l = CFG["geometry"]["a_al"], CFG["geometry"]["b_l"]
    ref = eq54_matrix(kx1, ky1, b_l, a_al, FZ)
    np.testing.assert_allclose(k, ref, rtol=1e-4, atol=1e-6 * np.abs(ref).max())
    # the stabilising 4 ky a_al^2 term is present
    prev = eq54_matrix(kx1, ky1, b_l, 0.0, FZ)
    assert k[5, 5] - prev[5, 5] == pytest.approx(4 * ky1 * a_al ** 2 * FZ, rel=1e-4)


def test_previous_model_has_no_lateral_yaw_term():
    p = wheelset_params(CFG, "kx3", "ky3", previous_model=True)
    assert p[H.HP_A_AL] == 0.0 and p[H.HP_MU_LSA] == 0.0
    mem = H.new_horizontal_memory()
    k = _jacobian(lambda v: _locked_generalised(_forces(_locked_q(v), p, mem)), 6)
    kx1 = CFG["link_cases"]["kx3"]["k1"]
    ky1 = CFG["link_cases"]["ky3"]["k1"] / 2
    ref = eq54_matrix(kx1, ky1, CFG["geometry"]["b_l"], 0.0, FZ)
    np.testing.assert_allclose(k, ref, rtol=1e-4, atol=1e-6 * np.abs(ref).max())


def test_free_leaf_spring_with_mu_zero_reduces_to_previous_model():
    """mu_lsa = 0: the leaf-spring yaw (condensed out) carries no moment -> previous model."""
    p_new = wheelset_params(CFG, "kx3", "ky3", mu_lsa=0.0)
    p_old = wheelset_params(CFG, "kx3", "ky3", previous_model=True)
    mem = H.new_horizontal_memory()
    idx = Q_IDX + (H.HQ_PSILS_L, H.HQ_PSILS_R)

    def gen(v, p):
        q = np.zeros(H.HQ_SIZE)
        for i, kq in enumerate(idx):
            q[kq] = v[i]
        q[H.HQ_YLS_L] = q[H.HQ_YLS_R] = q[H.HQ_YWS]
        o = _forces(q, p, mem)
        return np.array([o[H.HO_FX_C], o[H.HO_FY_C], o[H.HO_MZ_C], o[H.HO_FX_WS],
                         o[H.HO_FY_WS] + o[H.HO_FY_LS_L] + o[H.HO_FY_LS_R], o[H.HO_MZ_WS],
                         o[H.HO_MZ_LS_L], o[H.HO_MZ_LS_R]])

    def condensed(p):
        k = _jacobian(lambda v: gen(v, p), 8)
        kaa, kab, kba, kbb = k[:6, :6], k[:6, 6:], k[6:, :6], k[6:, 6:]
        if np.abs(kbb).max() == 0.0:
            return kaa
        return kaa - kab @ np.linalg.solve(kbb, kba)

    k_new = condensed(p_new)
    k_old = condensed(p_old)
    np.testing.assert_allclose(k_new, k_old, rtol=1e-4, atol=1e-6 * np.abs(k_old).max())
    # with friction the yaw stiffness is higher (series k_psi with the lateral elements)
    k_mu = condensed(wheelset_params(CFG, "kx3", "ky3", mu_lsa=0.4))
    assert k_mu[5, 5] > 1.2 * k_old[5, 5]


def test_action_equals_reaction_and_rigid_motion_is_force_free():
    rng = np.random.default_rng(11)
    p = wheelset_params(CFG, "kx3", "ky3", bearing_play=0.4e-3)
    mem = H.new_horizontal_memory()
    for _ in range(20):
        q = rng.normal(0.0, 1.0, H.HQ_SIZE) * np.array([5e-3, 5e-3, 2e-3, 5e-3, 5e-3, 2e-3,
                                                        2e-3, 2e-3, 5e-3, 5e-3])
        q[[H.HQ_XC, H.HQ_XWS]] *= 5  # reach the longitudinal stops too
        H.horizontal_wheelset_update(q, p, mem, LOADS)
        o = _forces(q, p, mem)
        fx = o[H.HO_FX_WS] + o[H.HO_FX_C]
        fy = o[H.HO_FY_WS] + o[H.HO_FY_LS_L] + o[H.HO_FY_LS_R] + o[H.HO_FY_C]
        mz = o[H.HO_MZ_WS] + o[H.HO_MZ_LS_L] + o[H.HO_MZ_LS_R] + o[H.HO_MZ_C]
        scale = np.abs(o[:H.HO_MZ_C + 1]).max()
        assert abs(fx) < 1e-9 * scale and abs(fy) < 1e-9 * scale and abs(mz) < 1e-9 * scale
    # rigid translation of everything from rest: no force
    mem = H.new_horizontal_memory()
    q = np.zeros(H.HQ_SIZE)
    q[[H.HQ_XC, H.HQ_XWS]] = 0.03
    q[[H.HQ_YC, H.HQ_YWS, H.HQ_YLS_L, H.HQ_YLS_R]] = -0.02
    np.testing.assert_allclose(_forces(q, p, mem)[:H.HO_MZ_C + 1], 0.0, atol=1e-9)


def test_stops_engage_beyond_the_play():
    p = wheelset_params(CFG, "kx3", "ky3")
    mem = H.new_horizontal_memory()
    fy = []
    for y in (0.019, 0.021, 0.03):
        q = np.zeros(H.HQ_SIZE)
        q[[H.HQ_YWS, H.HQ_YLS_L, H.HQ_YLS_R]] = y
        m = mem.copy()
        H.horizontal_wheelset_update(q, p, m, LOADS)
        o = _forces(q, p, m)
        fy.append(o[H.HO_FY_WS])  # stop force only (lateral elements act on the leaf springs)
    assert fy[0] == 0.0 and fy[1] < 0.0
    k = CFG["stops"]["lateral"]["k"]
    w = CFG["stops"]["onset"]
    assert fy[2] == pytest.approx(-2 * k * (0.01 - w / 2))


def test_continuously_variable_characteristics_follow_the_load():
    p_c = wheelset_params(CFG, "kx3", "ky3", variable=False)
    p_v = wheelset_params(CFG, "kx3", "ky3", variable=True)
    q = _locked_q([0, 0, 0, 0, 2e-3, 0])
    base = _forces(q, p_c, H.new_horizontal_memory())
    same = _forces(q, p_v, H.new_horizontal_memory())
    np.testing.assert_allclose(same, base, rtol=1e-12, atol=1e-9)  # Fz = Fz0, Fx = 0
    loads = LOADS.copy()
    loads[H.HL_FZ_L] *= 1.5
    dyn = _forces(q, p_v, H.new_horizontal_memory(), loads)
    fixed = _forces(q, p_c, H.new_horizontal_memory(), loads)
    assert dyn[H.HO_FY_LS_L] == pytest.approx(1.5 * base[H.HO_FY_LS_L], rel=1e-9)
    assert dyn[H.HO_FY_LS_R] == pytest.approx(base[H.HO_FY_LS_R], rel=1e-9)
    np.testing.assert_allclose(fixed, base, rtol=1e-12, atol=1e-9)
    # a longitudinal force shifts load between the front and rear link: F1 != F2
    q2 = _locked_q([0, 0, 0, 5e-3, 2e-3, 0])
    o = _forces(q2, p_v, H.new_horizontal_memory())
    assert o[H.HO_F1] != pytest.approx(o[H.HO_F2], rel=1e-3)


def test_update_moves_memory_only_on_reversal():
    p = wheelset_params(CFG, "kx3", "ky3")
    mem = H.new_horizontal_memory()
    q = _locked_q([0, 0, 0, 1e-3, 1e-3, 0])
    H.horizontal_wheelset_update(q, p, mem, LOADS)
    m1 = mem.copy()
    q = _locked_q([0, 0, 0, 2e-3, 2e-3, 0])
    H.horizontal_wheelset_update(q, p, mem, LOADS)
    changed = np.nonzero(mem != m1)[0]
    # only the stored previous deflections (CM_DPREV) moved
    assert set(changed % 4) <= {3}
    f_before = _forces(q, p, mem)
    h = 1e-7
    q = _locked_q([0, 0, 0, 2e-3 - h, 2e-3 - h, 0])
    H.horizontal_wheelset_update(q, p, mem, LOADS)
    f_after = _forces(q, p, mem)
    # after the reversal the longitudinal force decreases with the initial gradient k1 Fz
    dfx = f_before[H.HO_FX_L] - f_after[H.HO_FX_L]
    assert dfx == pytest.approx(CFG["link_cases"]["kx3"]["k1"] * FZ * h, rel=1e-3)


def test_fig28_friction_between_leaf_spring_and_axlebox_adds_yaw_stiffness_and_damping():
    data = fig28_data(CFG, FZ, cycles=3, n=400)
    res = {}
    for label, d in data.items():
        n = (d["psi_c"].size - 1) // 3
        s = slice(2 * n, 3 * n + 1)
        m, psi = d["mz_ws"][s], d["psi_c"][s]
        res[label] = (m.max(), float(np.sum(0.5 * (m[1:] + m[:-1]) * np.diff(psi))))
    prev, mu01, mu04 = (res[k] for k in ("previous model", "new, mu_lsa = 0.1",
                                         "new, mu_lsa = 0.4"))
    # restoring (negative yaw stiffness convention) moment: moment follows carbody yaw
    assert prev[0] > 0 and mu04[0] > 1.05 * prev[0] and mu01[0] > 1.05 * prev[0]
    # more energy dissipated per cycle (area of the moment loop) with leaf-spring friction
    assert abs(mu01[1]) > 1.15 * abs(prev[1]) and abs(mu04[1]) > 1.15 * abs(prev[1])
    # inner and outer lateral elements differ only with mu_lsa > 0
    d = data["new, mu_lsa = 0.4"]
    assert np.abs(d["f_outer"] - d["f_inner"]).max() > 0.05 * np.abs(d["f_outer"]).max()
    dp = data["previous model"]
    np.testing.assert_allclose(dp["f_outer"], dp["f_inner"], rtol=1e-9, atol=1e-6)
    # the yaw-coupling moment never exceeds the break-out moment mu r Fz (Eq. 65)
    r = CFG["yaw_coupling"]["r"]
    p = wheelset_params(CFG, "kx3", "ky3", mu_lsa=0.1)
    mem = H.new_horizontal_memory()
    psi = 1e-3 * np.sin(2 * np.pi * np.arange(801) / 400)
    out = np.zeros((psi.size, H.QS_SIZE))
    H.quasi_static_carbody_yaw(psi, 4.5, p, LOADS, mem, out)
    assert np.abs(out[:, H.HO_MYAW_L]).max() <= 0.1 * r * FZ * (1 + 1e-12)
    assert np.abs(out[:, H.HO_MYAW_L]).max() > 0.9 * 0.1 * r * FZ  # it slips


def test_variable_characteristics_longitudinal_forces_are_the_elements_own():
    """With variable characteristics the assembly reuses the longitudinal element forces
    that the load scales were computed from: they equal the element evaluated afresh at its
    deflection, scale and memory, along a history with reversals, on one reused block."""
    from wagon_env.suspension.coupling import CM_SIZE, coupling_force

    p_v = wheelset_params(CFG, "kx3", "ky3", variable=True)
    mem = H.new_horizontal_memory()
    loads = LOADS.copy()
    loads[H.HL_FZ_L] *= 1.3
    b = np.zeros(H.HX_SIZE)
    b[H.HX_LOADS:H.HX_LOADS + H.HL_SIZE] = loads
    for xw in (1e-3, 2e-3, 0.5e-3, -1e-3, 0.2e-3):
        b[H.HX_Q:H.HX_Q + H.HQ_SIZE] = _locked_q([0, 0, 0, xw, 0.5 * xw, 2e-4])
        H.horizontal_update_at(b, 0, p_v, 0, mem, 0)
        H.horizontal_forces_at(b, 0, p_v, 0, mem, 0)
        for side, key in ((0, H.HO_FX_L), (1, H.HO_FX_R)):
            fresh = coupling_force(b[H.HX_D + side], p_v, mem, b[H.HX_SC + side], H.HP_CX,
                                   H.HM_X_L + side * CM_SIZE)
            assert b[H.HX_OUT + key] == fresh and fresh != 0.0
