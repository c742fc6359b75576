"""Table cache (key, reuse, progress), memory budget and the bench kernel."""

import numpy as np
import pytest

SMALL = {
    "name": "small_test",
    "wheel": {"left": "S1002", "right": "S1002"},
    "rail": {"left": "60E1", "right": "60E1", "inclination": 40},
    "track": {"gauge": 1.435},
    "grid": {"dy_max": 0.025, "dy_step": 1.0e-4, "roll_max": 0.005, "roll_step": 2.5e-3},
    "creep_table": {"n_xi": 5, "n_phi": 5, "n_ab": 3, "nx": 8, "ny": 8},
}


def test_memory_budget_of_reference_tables(ref_model):
    from wagon_env.contact.model import cache_path

    in_memory = ref_model.geo.nbytes + ref_model.creep.nbytes + ref_model.rigid.nbytes
    assert in_memory < 100e6
    on_disk = (cache_path("geo", ref_model.setup.geo_key()).stat().st_size
               + cache_path("creep", ref_model.setup.creep_key()).stat().st_size)
    assert on_disk < 100e6


def test_tables_are_built_with_progress_then_reused(tmp_path, monkeypatch, capsys):
    from wagon_env.contact import model as mod

    monkeypatch.setenv("WAGON_ENV_CACHE", str(tmp_path))
    m1 = mod.load_contact_model(SMALL, progress=True)
    err = capsys.readouterr().err
    assert "contact geometry small_test" in err and "creep table" in err  # tqdm bars
    files = sorted(p.name for p in (tmp_path / "contact").iterdir()
                   if not p.name.startswith("."))  # hidden: the build locks
    assert len(files) == 2 and all(f.endswith(".npz") for f in files)

    def boom(*_a, **_k):
        raise AssertionError("rebuilt although cached")

    monkeypatch.setattr(mod, "build_geometry", boom)
    monkeypatch.setattr(mod, "build_creep_table", boom)
    m2 = mod.load_contact_model(SMALL, progress=True)
    assert np.array_equal(m1.geo, m2.geo) and np.array_equal(m1.creep, m2.creep)
    # any changed input gives another key
    other = dict(SMALL, track={"gauge": 1.437})
    assert mod.parse_setup(other).geo_key() != mod.parse_setup(SMALL).geo_key()
    fr = dict(SMALL, friction={"kalker_reduction": 0.7})
    assert mod.parse_setup(fr).creep_key() != mod.parse_setup(SMALL).creep_key()


def test_bad_config_values_raise_named_errors():
    from wagon_env.contact.model import parse_setup

    with pytest.raises(ValueError, match=r"track\.gauge = 1\.2"):
        parse_setup(dict(SMALL, track={"gauge": 1.2}))
    with pytest.raises(ValueError, match=r"rail\.inclination"):
        parse_setup(dict(SMALL, rail={"left": "60E1", "inclination": 2}))
    with pytest.raises(ValueError, match="unknown rail"):
        parse_setup(dict(SMALL, rail={"left": "99X9", "inclination": 40}))


def test_bench_kernel_runs_and_is_fast(ref_model):
    from wagon_env.contact.bench import measure

    res = measure(ref_model, n=20000, repeat=2)
    assert all(np.isfinite(v) and v > 0 for v in res.values())
    assert res["both"] < 3000.0  # ns; the target (300 ns) is checked by `wagon-env bench`
