"""Results stores keep every row, refuse other tables, heal damaged files, take a lock
(issue 24 item 3)."""

from __future__ import annotations

import multiprocessing
import pickle
import warnings
from pathlib import Path

import pytest

from wagon_env.store import ResultsStore, StoreMismatch, StoreWarning

COLS = ("stiffness", "damping", "error", "key")


def _row(k: int) -> dict[str, str]:
    return {"stiffness": f"{1e5 * k:g}", "damping": "3200", "error": f"{0.1 * k:.3f}",
            "key": f"k{k:04d}"}


def _aside(path: Path) -> list[Path]:
    return sorted(path.parent.glob(f"{path.name}.damaged-*"))


def test_rows_of_other_inputs_are_kept_and_same_keys_replaced(tmp_path):
    path = tmp_path / "ident" / "rows.csv"
    store = ResultsStore(path, COLS)
    store.add([_row(1), _row(2)])
    store.add([_row(3), {**_row(1), "error": "0.099"}])  # a later run: other and same inputs
    rows = ResultsStore(path, COLS).rows()
    assert list(rows) == ["k0001", "k0002", "k0003"]
    assert rows["k0001"]["error"] == "0.099"


def test_a_table_of_other_columns_is_refused_and_left_as_it_is(tmp_path):
    path = tmp_path / "rows.csv"
    path.write_text("speed_kmh,amplitude_mm,key\n120,3.2,abc\n")
    before = path.read_bytes()
    with pytest.raises(StoreMismatch, match=r"holds rows with columns \['speed_kmh'"):
        ResultsStore(path, COLS).add([_row(1)])
    assert path.read_bytes() == before and not _aside(path)


@pytest.mark.parametrize("content", [
    b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR",            # a binary file
    "stiffness,damping\n1,2\n".encode("utf-16"),        # UTF-16 text
    b"stiffness,damping,error,key\n1e5,3200\n",         # ragged row
    b"just a note without columns\n",                   # no key column
])
def test_a_damaged_or_foreign_file_is_moved_aside_with_one_warning(tmp_path, content):
    path = tmp_path / "rows.csv"
    path.write_bytes(content)
    with pytest.warns(StoreWarning, match="moved aside"):
        ResultsStore(path, COLS).add([_row(7)])
    (moved,) = _aside(path)
    assert moved.read_bytes() == content                # nothing discarded
    assert list(ResultsStore(path, COLS).rows()) == ["k0007"]


def test_a_store_that_is_a_folder_or_a_device_is_refused(tmp_path):
    (tmp_path / "rows.csv").mkdir()
    with pytest.raises(ValueError, match="is a folder, not a regular file"):
        ResultsStore(tmp_path / "rows.csv", COLS)
    with pytest.raises(ValueError, match="character device"):
        ResultsStore("/dev/null", COLS)


def _writer(args: tuple[str, int]) -> None:
    path, first = args
    store = ResultsStore(path, COLS)
    for k in range(first, first + 15):
        store.add([_row(k)])


def test_concurrent_writers_all_keep_their_rows(tmp_path):
    path = str(tmp_path / "rows.csv")
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(3) as pool:
        pool.map(_writer, [(path, 0), (path, 100), (path, 200)])
    keys = set(ResultsStore(path, COLS).rows())
    assert keys == {f"k{k:04d}" for f in (0, 100, 200) for k in range(f, f + 15)}


# --------------------------------------------------------------------- scan.csv
def _scan_rows(tasks, speeds_kmh):
    return {t.index: {"index": t.index, "point": t.point, "critical_speed": v / 3.6,
                      "attractors": ["wheelset"], "ws_amp": (2e-3, 5e-3), "freq": (2.0, 2.1),
                      "ramps": 1, "wall_time": 1.0, "key": t.key()}
            for t, v in zip(tasks, speeds_kmh)}


def test_scan_with_another_grid_adds_rows_and_other_fields_are_refused(tmp_path):
    from wagon_env.analysis.scan import parse_grid, read_csv, scan_tasks, write_csv

    path = tmp_path / "scan.csv"
    g1 = parse_grid(["suspension_cases.lateral=ky2,ky4"])
    t1 = scan_tasks("kbps_laden", g1, vmax_kmh=120.0, step_kmh=35.0)
    write_csv(path, g1, _scan_rows(t1, [101.0, 87.0]))
    g2 = parse_grid(["suspension_cases.lateral=ky3"])
    t2 = scan_tasks("kbps_laden", g2, vmax_kmh=120.0, step_kmh=35.0)
    write_csv(path, g2, _scan_rows(t2, [93.0]))
    assert len(path.read_text().splitlines()) == 4                 # header + 3 rows
    back = read_csv(path, g1, t1)
    assert [round(back[i]["critical_speed"] * 3.6) for i in (0, 1)] == [101, 87]
    g3 = parse_grid(["suspension_cases.longitudinal=kx1,kx2"])
    t3 = scan_tasks("kbps_laden", g3, vmax_kmh=120.0, step_kmh=35.0)
    with pytest.raises(StoreMismatch, match="suspension_cases.lateral"):
        write_csv(path, g3, _scan_rows(t3, [90.0, 95.0]))
    assert len(path.read_text().splitlines()) == 4


def test_a_damaged_scan_csv_is_moved_aside_not_lost(tmp_path):
    from wagon_env.analysis.scan import parse_grid, read_csv, scan_tasks

    path = tmp_path / "scan.csv"
    path.write_bytes(b"\x00\x01garbage" * 50)
    g = parse_grid(["suspension_cases.lateral=ky1"])
    with pytest.warns(StoreWarning):
        assert read_csv(path, g, scan_tasks("kbps_laden", g)) == {}
    assert _aside(path) and not path.exists()


# --------------------------------------------------------------------- task store
def _tasks():
    from agents.tasks import EpisodeTask

    return [EpisodeTask("passive", "test_100", "{}", "{}", s, s) for s in range(4)]


def test_task_store_without_resume_keeps_the_earlier_records(tmp_path):
    from agents.tasks import TaskStore

    path = tmp_path / "tasks.pkl"
    tasks = _tasks()
    first = TaskStore(path)
    for t in tasks[:2]:
        first.add(t, {"return": -1.0})
    fresh = TaskStore(path)                         # a run that recomputes everything ...
    assert fresh.done == {}
    fresh.add(tasks[2], {"return": -2.0})
    again = TaskStore(path, resume=True)           # ... loses nothing of the first
    assert {t for t, _ in again.done} == set(tasks[:3])


@pytest.mark.parametrize("damage", ["middle", "foreign", "text"])
def test_task_store_heals_a_damaged_file_and_keeps_the_copy(tmp_path, damage):
    from agents.tasks import TaskStore

    path = tmp_path / "tasks.pkl"
    tasks = _tasks()
    good = b"".join(pickle.dumps((t, {"return": float(i)})) for i, t in enumerate(tasks[:2]))
    content = {"middle": good + b"\x80\x05garbage\x00" + pickle.dumps((tasks[3], {})),
               "foreign": pickle.dumps({"weights": [1, 2, 3]}),
               "text": b"time,x\n0,1\n"}[damage]
    path.write_bytes(content)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        store = TaskStore(path, resume=True)
    assert sum(issubclass(w.category, StoreWarning) for w in caught) == 1
    assert {t for t, _ in store.done} == (set(tasks[:2]) if damage == "middle" else set())
    (moved,) = _aside(path)
    assert moved.read_bytes() == content
    assert set(TaskStore(path, resume=True).done) == set(store.done)   # healed: no warning


def test_task_store_reuses_a_result_only_for_the_same_policy_files(tmp_path, bare_model):
    """A model replaced under the same name (or spec) is a new key: its stale results are
    not reused; a record of an older store without a digest is kept but not reused."""
    import shutil

    from agents.policy_specs import REFERENCE_MODEL
    from agents.tasks import EpisodeTask, TaskStore

    shutil.copy(REFERENCE_MODEL.with_name("vecnormalize.pkl"),
                bare_model.with_name("vecnormalize.pkl"))
    task = EpisodeTask(str(bare_model), "test_100", "{}", "{}", 0, 0)
    old = EpisodeTask("passive", "test_100", "{}", "{}", 9, 9)
    path = tmp_path / "tasks.pkl"
    path.write_bytes(pickle.dumps((old, {"return": -3.0})))    # an older store's record
    store = TaskStore(path, resume=True)
    assert not store.has(old) and len(store.done) == 1
    store.add(task, {"return": -1.0})
    assert TaskStore(path, resume=True).has(task)
    bare_model.write_bytes(bare_model.read_bytes() + b"\0")   # retrained, same path
    again = TaskStore(path, resume=True)
    assert not again.has(task) and len(again.done) == 2       # both records kept
