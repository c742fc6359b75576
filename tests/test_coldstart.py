"""``wagon-env bench cold``: the child runs on temporary caches, never the user's (no timing)."""

import os
from pathlib import Path

import pytest

from wagon_env import coldstart
from wagon_env.io import cache_root

# a stand-in child: reports its cache folders and whether they existed from the start
PROBE = ("import json, os; c, n = os.environ['WAGON_ENV_CACHE'], os.environ['NUMBA_CACHE_DIR'];"
         "had = os.path.isdir(c); os.makedirs(c, exist_ok=True);"
         "print(json.dumps({'import': [1.0, 0.5], 'contact tables': [2.0, 1.5], 'paths': [c, n],"
         "'had': [float(had), 0.0], 'threads': [os.environ.get('NUMBA_NUM_THREADS'), 0]}))")


def test_cold_then_warm_child_on_one_temporary_cache_removed_afterwards():
    res = coldstart.measure(threads=1, code=PROBE)
    (c_cold, n_cold), (c_warm, n_warm) = res["cold"]["paths"], res["warm"]["paths"]
    assert (c_cold, n_cold) == (c_warm, n_warm)
    tmp = Path(c_cold).parent
    assert Path(n_cold).parent == tmp and tmp.name.startswith("wagon_env-cold-")
    assert res["cold"]["had"][0] == 0.0 and res["warm"]["had"][0] == 1.0  # warm reuses it
    assert not tmp.exists()
    assert Path(c_cold) != cache_root() and os.environ.get("NUMBA_CACHE_DIR") != n_cold
    assert res["cold"]["threads"][0] == "1"


def test_table_rows_and_totals():
    res = {"cold": {"import": [1.0, 0.5], "contact tables": [20.0, 15.0]},
           "warm": {"import": [0.5, 0.25], "contact tables": [0.25, 0.125]}}
    rows = coldstart.table(res)
    assert rows[1].split()[:2] == ["import", "1.00s"]
    assert rows[-1].split() == ["total", "21.00s", "15.50s", "0.75s", "0.38s"]


def test_failing_child_raises_with_its_error(tmp_path):
    with pytest.raises(RuntimeError, match="ZeroDivisionError"):
        coldstart.run_child(tmp_path, code="1 / 0")
    with pytest.raises(RuntimeError, match="exit 0"):  # no JSON line
        coldstart.run_child(tmp_path, code="print('no figures')")
