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
    assert shapes == [S.BUFFER_SHAPES[k] for k in ("gbuf", "tbuf", "fbuf", "sbuf")]


def test_consecutive_blocks_rejects_duplicates_and_empty_blocks() -> None:
    assert S.consecutive_blocks(("a", 2), ("b", 3)) == {"a": (0, 2), "b": (2, 5)}
    with pytest.raises(ValueError, match="'a'"):
        S.consecutive_blocks(("a", 2), ("a", 1))
    with pytest.raises(ValueError, match="'b'"):
        S.consecutive_blocks(("a", 2), ("b", 0))


def test_status_codes_are_distinct_and_named() -> None:
    assert len({K.OK, K.NONFINITE, K.RUNAWAY}) == 3 and K.OK == 0


def _rhs(sim, x, s, bufs):
    xdot = np.zeros(x.size)
    row = np.zeros(O.N_OUT)
    st = K.rhs(x, 0.0, s, sim.P, sim.mem.copy(), sim.contact.geo, sim.contact.creep,
               sim.track.array, np.zeros(6), xdot, row, True, False, *bufs)
    return st, xdot, row


def test_track_lookup_cache_gives_the_fresh_result() -> None:
    from wagon_env.sim.simulator import Simulator

    sim = Simulator("kbps_laden", speed=100 / 3.6, track="r400_curve")
    sim.reset()
    sim.step(200)
    x = sim.state
    bufs = K.rhs_buffers()
    for s in (40.0, 40.0, 55.5, 40.0):  # hit, miss, miss back: each equals a fresh buffer set
        _, xd_reused, row_reused = _rhs(sim, x, s, bufs)
        _, xd_fresh, row_fresh = _rhs(sim, x, s, K.rhs_buffers())
        np.testing.assert_array_equal(xd_reused, xd_fresh)
        np.testing.assert_array_equal(row_reused, row_fresh)
    # the curve is felt: the lookups at 40 m and 55.5 m differ
    assert not np.array_equal(_rhs(sim, x, 40.0, bufs)[1], _rhs(sim, x, 55.5, bufs)[1])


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


def test_golden_trajectories_are_reproduced_bit_for_bit() -> None:
    """Refactors of the kernel keep every float (tests/test_golden.py allows 1e-6; this does
    not): a change here must be a deliberate numerical change with regenerated goldens."""
    sys.path.insert(0, str(REPO / "tests"))
    from golden import CASES, CHANNELS, path_of, run_case

    for name in sorted(CASES):
        ref = np.load(path_of(name))
        new = run_case(name)
        for ch in ("time", *CHANNELS):
            np.testing.assert_array_equal(new[ch], ref[ch], err_msg=f"{name}: {ch}")
