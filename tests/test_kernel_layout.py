"""The split right-hand side: scratch layout, status codes, track-lookup cache, and
determinism across numba thread counts."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wagon_env.sim import kernel as K
from wagon_env.sim import outputs as O
from wagon_env.sim import scratch as S
from wagon_env.sim.bundles import Recording, Tables

REPO = Path(__file__).resolve().parents[1]


def test_scratch_blocks_are_disjoint_and_cover_the_buffer() -> None:
    spans = sorted(S.SBUF.values())
    assert spans[0][0] == 0 and spans[-1][1] == S.N_SBUF
    for (_, stop), (start, _) in zip(spans, spans[1:]):
        assert stop == start, f"scratch blocks overlap or leave a gap: {spans}"
    assert S.SBUF["kin"][1] - S.SBUF["kin"][0] == S.N_KIN
    assert len({S.KIN_PSI, S.KIN_PSI_RATE, S.KIN_VERSINE, S.KIN_VERSINE_RATE, S.KIN_ROLL,
                S.KIN_ROLL_RATE}) == S.N_KIN
    assert S.TB_CB >= S.TB_WS + 2 and S.N_TRACK_ROWS == S.TB_CB + 1
    shapes = [b.shape for b in K.rhs_buffers()]
    assert shapes == [S.BUFFER_SHAPES[k] for k in ("tbuf", "sbuf")]


def test_named_layout_rejects_duplicates_and_empty_blocks() -> None:
    from wagon_env.named_layout import Block, NamedLayout

    assert NamedLayout([Block("a", 2), Block("b", 3)]).spans() == {"a": (0, 2), "b": (2, 5)}
    with pytest.raises(ValueError, match="'a'"):
        NamedLayout([Block("a", 2), Block("a", 1)])
    with pytest.raises(ValueError, match="'b'"):
        NamedLayout([Block("a", 2), Block("b", 0)])


def test_status_codes_are_distinct_and_named() -> None:
    assert len({K.OK, K.NONFINITE, K.RUNAWAY}) == 3 and K.OK == 0


def _rhs(sim, x, s, bufs):
    xdot = np.zeros(x.size)
    row = np.zeros(O.N_OUT)
    st = K.rhs(x, 0.0, s, sim.P, sim.mem.copy(), sim.contact.geo, sim.contact.creep,
               sim.track.array, np.zeros(6), xdot, row, True, False, bufs)
    return st, xdot, row


def test_track_lookup_cache_gives_the_fresh_result() -> None:
    from wagon_env.sim.simulator import Simulator

    sim = Simulator("kbps_laden", speed=100 / 3.6, track="r400_curve")
    sim.reset()
    sim.step(200)
    x = sim.state
    bufs = K.rhs_buffers()
    # hit, miss, miss back, then the canted curve (the cached cos/sin of the last cant: new,
    # reused, and a different cant): each equals a fresh buffer set
    for s in (40.0, 40.0, 55.5, 40.0, 250.0, 251.0, 120.0, 250.0):
        _, xd_reused, row_reused = _rhs(sim, x, s, bufs)
        _, xd_fresh, row_fresh = _rhs(sim, x, s, K.rhs_buffers())
        np.testing.assert_array_equal(xd_reused, xd_fresh)
        np.testing.assert_array_equal(row_reused, row_fresh)
    # the curve is felt: the lookups at 40 m and 55.5 m differ
    assert not np.array_equal(_rhs(sim, x, 40.0, bufs)[1], _rhs(sim, x, 55.5, bufs)[1])


def test_track_cache_is_keyed_on_the_parameters_it_uses() -> None:
    """The cached track-derived terms (apparent accelerations, kinematics rates) depend on
    the speed: a speed change at the same distance recomputes them."""
    from wagon_env.sim.simulator import Simulator
    from wagon_env.vehicle import pindex as p

    sim = Simulator("kbps_laden", speed=100 / 3.6, track="r400_curve")
    sim.reset()
    sim.step(200)
    x = sim.state
    bufs = K.rhs_buffers()
    s = 120.0  # in the curve
    before = _rhs(sim, x, s, bufs)[1]
    sim.P[p.SPEED] = 80 / 3.6
    reused = _rhs(sim, x, s, bufs)[1]
    fresh = _rhs(sim, x, s, K.rhs_buffers())[1]
    np.testing.assert_array_equal(reused, fresh)
    assert not np.array_equal(reused, before)


_BATCH_SCRIPT = """
import json, numpy as np
from wagon_env.envs.vector import WagonDampingVectorEnv
import numba
venv = WagonDampingVectorEnv(4, "laden_120")
obs, _ = venv.reset(seed=7)
rng = np.random.default_rng(1)
acc = [obs.tolist()]
for _ in range(6):
    obs, rew, *_ = venv.step(rng.uniform(-1, 1, (4, 6)))
    acc.append(obs.tolist())
    acc.append(rew.tolist())
print(json.dumps({"threads": numba.get_num_threads(), "data": acc}))
"""


def _batch_run(threads: int) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), PYTHONPATH=str(REPO))
    out = subprocess.run([sys.executable, "-c", _BATCH_SCRIPT], capture_output=True, text=True,
                         env=env, cwd=REPO, check=False, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_batched_steps_are_identical_for_one_and_two_threads() -> None:
    one = _batch_run(1)
    two = _batch_run(2)
    assert one["threads"] == 1 and two["threads"] == min(2, os.cpu_count() or 1)
    assert one["data"] == two["data"]  # exact: same floats, any thread count


# --- whole arrays at offsets (the time-loop forms) equal the per-element forms -----------------
def test_horizontal_block_layout_is_disjoint() -> None:
    from wagon_env.suspension import horizontal as H

    spans = sorted([(H.HX_Q, H.HQ_SIZE), (H.HX_LOADS, H.HL_SIZE), (H.HX_OUT, H.HO_SIZE),
                    (H.HX_D, H.N_ELEMENTS), (H.HX_SC, H.N_ELEMENTS), (H.HX_FX_L, 2)])
    for (a, na), (b, _) in zip(spans, spans[1:]):
        assert a + na == b, spans
    assert spans[-1][0] + spans[-1][1] == H.HX_SIZE
    assert S.N_SBUF == max(stop for _, stop in S.SBUF.values()) and S.H0 + H.HX_SIZE <= S.KIN0


def test_offset_forms_equal_the_array_forms_bit_for_bit() -> None:
    """Coupling elements, the horizontal assembly and the creep lookup, evaluated on a larger
    array at an offset, give exactly the floats of their per-element (slice) forms."""
    from wagon_env.contact.creep import (
        build_creep_table,
        creep_force_nodes,
        creep_forces_at,
        creep_forces_k,
        table_grid,
    )
    from wagon_env.suspension import axlebox_load, load_suspension_cases, wheelset_params
    from wagon_env.suspension import coupling as C
    from wagon_env.suspension import horizontal as H

    rng = np.random.default_rng(3)
    cp = C.params_from_characteristics(2.0e3, 1.0e2, 0.15)
    P = np.concatenate([rng.normal(size=5), cp, rng.normal(size=3)])
    mem = np.concatenate([rng.normal(size=7), [1e-4, 0.05, -1.0, 2e-4], rng.normal(size=2)])
    m_el = mem[7:11].copy()
    for delta in (-3e-3, 1e-4, 2.5e-4, 4e-3):
        assert C.coupling_force(delta, P, mem, 4e4, 5, 7) == C.coupling_force(delta, cp, m_el,
                                                                               4e4)
    m1, m2 = mem.copy(), m_el.copy()
    C.coupling_update(-1e-3, P, m1, 4e4, 5, 7)
    C.coupling_update(-1e-3, cp, m2, 4e4)
    np.testing.assert_array_equal(m1[7:11], m2)

    cfg = load_suspension_cases()
    for variable in (False, True):
        hp = wheelset_params(cfg, "kx3", "ky3", variable=variable)
        q = rng.normal(scale=2e-3, size=H.HQ_SIZE)
        loads = np.full(H.HL_SIZE, axlebox_load(22.5)) * (1.0 + 0.1 * rng.normal(size=4))
        hm = H.new_horizontal_memory()
        out = np.zeros(H.HO_SIZE)
        H.horizontal_wheelset_forces(q, hp, hm, loads, out)
        big_p = np.concatenate([np.zeros(3), hp])
        big_m = np.concatenate([np.zeros(2), hm])
        b = np.zeros(4 + H.HX_SIZE)
        b[4 + H.HX_Q:4 + H.HX_Q + H.HQ_SIZE] = q
        b[4 + H.HX_LOADS:4 + H.HX_LOADS + H.HL_SIZE] = loads
        H.horizontal_forces_at(b, 4, big_p, 3, big_m, 2)
        np.testing.assert_array_equal(b[4 + H.HX_OUT:4 + H.HX_OUT + H.HO_SIZE], out)

    creep = build_creep_table(grid=table_grid(n_xi=5, n_phi=7, n_ab=3), nx=4, ny=4)
    ft = creep_force_nodes(creep)
    out3 = np.zeros(3)
    for xi, eta, phi in ((1e-3, -2e-3, 0.1), (-0.02, 0.01, -1.0), (0.5, 0.4, 3.0)):
        creep_forces_k(creep, 6e-3, 4e-3, 8e4, xi, eta, phi, 0.35, 8e10, 0.8, out3)
        assert creep_forces_at(creep, ft, 6e-3, 4e-3, 8e4, xi, eta, phi, 0.35, 8e10,
                               0.8) == tuple(out3)


def test_integrate_steps_on_caller_arrays_equals_integrate() -> None:
    from wagon_env.contact.creep import creep_force_nodes
    from wagon_env.sim.simulator import Simulator

    sim = Simulator("kbps_laden", speed=100 / 3.6, track="qn2", track_seed=4)
    sim.reset()
    sim.step(40)
    args = (sim.P, sim.contact.geo, sim.contact.creep, sim.track.array, np.zeros(6))
    x1, c1, m1 = sim.x.copy(), sim.clock.copy(), sim.mem.copy()
    rec1, n1 = np.zeros((4, O.N_OUT)), np.zeros(1, dtype=np.int64)
    st1 = K.integrate(x1, c1, 60, sim.dt, args[0], m1, *args[1:], rec1, 20, n1)
    x2, c2, m2 = sim.x.copy(), sim.clock.copy(), sim.mem.copy()
    rec2, n2 = np.zeros((4, O.N_OUT)), np.zeros(1, dtype=np.int64)
    scratch = K.rhs_buffers()
    tables = Tables(args[1], args[2], creep_force_nodes(args[2]), args[3])
    work, row = np.empty((5, x2.size)), np.zeros(O.N_OUT)
    for _ in range(3):  # in chunks, reusing the buffers
        st2 = K.integrate_steps(x2, c2, 20, sim.dt, args[0], m2, tables, args[4],
                                Recording(rec2, 20, n2), work, row, scratch)
    assert st1 == st2 == K.OK and n1[0] == n2[0] == 3
    for a, b in ((x1, x2), (c1, c2), (m1, m2), (rec1, rec2)):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(x1, sim.x)  # it moved


def test_no_hand_numbered_index_families_below_the_env_layer() -> None:
    """Every index family of the flat arrays of layers 0-4 is bound by name from a
    ``named_layout.NamedLayout`` declaration: no module there assigns three or more
    upper-case names of one prefix from integer literals (``X_A, X_B, X_C = 0, 1, 2``).
    Allowed: the multiplicities of sim/layout.py and the damper mode codes (not offsets)."""
    import ast
    from collections import defaultdict

    allowed = {("wagon_env/sim/layout.py", "N"), ("wagon_env/vehicle/pindex.py", "DAMPER")}
    found = []
    for path in sorted((REPO / "wagon_env").rglob("*.py")):
        rel = path.relative_to(REPO).as_posix()
        if rel.startswith(("wagon_env/envs/", "wagon_env/analysis/")):
            continue
        families: dict[str, list[str]] = defaultdict(list)
        for node in ast.parse(path.read_text()).body:
            if not isinstance(node, ast.Assign):
                continue
            for target in node.targets:
                single = isinstance(target, ast.Name)
                names = [target] if single else getattr(target, "elts", [])
                values = [node.value] if single else getattr(node.value, "elts", None)
                numbered = (isinstance(node.value, ast.Call)
                            and getattr(node.value.func, "id", "") == "range")
                for i, name in enumerate(names):
                    if not (isinstance(name, ast.Name) and name.id.lstrip("_").isupper()):
                        continue
                    value = values[i] if values is not None and i < len(values) else None
                    if numbered or (isinstance(value, ast.Constant)
                                    and type(value.value) is int):
                        families[name.id.lstrip("_").split("_")[0]].append(name.id)
        found += [(rel, prefix, names) for prefix, names in families.items()
                  if len(names) >= 3 and (rel, prefix) not in allowed]
    assert found == [], f"hand-numbered index families (declare a NamedLayout): {found}"
