"""The fast table builds give bit for bit the tables of the plain formulations."""

import numpy as np
import pytest

from wagon_env.contact import geometry as geo_mod
from wagon_env.contact.creep import (
    C_OFF_F,
    _axis,
    _fastsim_lanes,
    build_creep_table,
    fastsim_normalised,
    spin_scale,
    table_grid,
)
from wagon_env.contact.hertz import build_hertz_table, e_star_of
from wagon_env.contact.model import _grids, _sides, build_geometry, parse_setup


@pytest.mark.parametrize("n", [1, 5, 16, 37])  # below and above the vectorised width
def test_fastsim_lanes_equals_fastsim_bit_for_bit(n):
    rng = np.random.default_rng(n)
    ab = float(np.exp(rng.uniform(-2.3, 2.3)))
    xi, eta = rng.uniform(0.0, 4.0, n), rng.uniform(0.0, 4.0, n)
    phi = rng.uniform(-6.0, 6.0, n)
    phi[0] = 0.0
    out = np.full((n, 3), np.nan)
    _fastsim_lanes(ab, xi, eta, phi, 20, 12, out)
    ref = np.array([fastsim_normalised(ab, xi[k], eta[k], phi[k], 20, 12) for k in range(n)])
    assert out.view(np.uint64).tolist() == ref.view(np.uint64).tolist()
    assert np.any(np.abs(ref[:, 0]) > 0.1)  # not a trivially zero case


def test_creep_table_build_equals_scalar_fastsim_bit_for_bit():
    grid = table_grid(n_xi=4, n_phi=19, n_ab=3)
    tab = build_creep_table(0.28, 0.67, grid, 10, 8)
    _, xs, _ = _axis(grid["n_xi"], grid["r_xi"], grid["c_xi"], half=True)
    _, ps, _ = _axis(grid["n_phi"], grid["r_phi"], grid["c_phi"])
    abs_ = np.exp(np.linspace(np.log(grid["ab_min"]), np.log(grid["ab_max"]), grid["n_ab"]))
    ref = np.array([[[[fastsim_normalised(ab, xi, eta, ph / spin_scale(ab), 10, 8)
                       for ab in abs_] for ph in ps] for eta in xs] for xi in xs])
    stored = tab[int(tab[C_OFF_F]):].view(np.float32)[:ref.size]
    assert stored.view(np.uint32).tolist() == ref.astype(np.float32).ravel().view(
        np.uint32).tolist()


def test_geometry_build_with_shared_split_index_equals_separate_builds():
    setup = parse_setup({"name": "coarse", "wheel": {}, "rail": {},
                         "grid": {"dy_max": 0.025, "dy_step": 1.0e-4, "roll_max": 0.005,
                                  "roll_step": 5.0e-3}})
    tables = build_geometry(setup, progress=False)
    left, right = _sides(setup)
    h0 = geo_mod.nominal_height(left, right)
    htab, es = build_hertz_table(), e_star_of(setup.E, setup.nu)
    dys, rolls = _grids(setup.grid)
    side = geo_mod.side_table(left, h0, dys, rolls, htab, es)  # its own split index
    rigid = geo_mod.rigid_pair(left, right, h0, dys, htab, es)
    n = side.size
    assert tables["geo"][geo_mod.H_SIZE:geo_mod.H_SIZE + n].tobytes() == side.ravel().tobytes()
    assert tables["rigid"].tobytes() == rigid.tobytes()
    assert np.isfinite(rigid[:, geo_mod.R_RL]).any()
