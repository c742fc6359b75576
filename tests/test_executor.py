"""Executor basics: context manager, warm-up before a local pool, the shared collection loop."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from wagon_env.executor import Executor, LocalExecutor, _collect, make_executor


def _square(n: int) -> int:
    return n * n


def _worker_saw_marker(path: str) -> bool:
    return Path(path).exists()


class _Marker:
    """A warm-up that leaves a file (a worker can see it) and counts its calls."""

    def __init__(self, path: Path) -> None:
        self.path, self.calls = path, 0

    def __call__(self) -> None:
        self.calls += 1
        self.path.write_text(str(os.getpid()))


def test_local_pool_warms_once_in_this_process_before_the_workers(tmp_path):
    warm = _Marker(tmp_path / "warm")
    ex = make_executor("local", workers=2, warm=warm)
    assert ex.map(_worker_saw_marker, [str(warm.path)] * 3) == [True, True, True]
    assert warm.calls == 1 and warm.path.read_text() == str(os.getpid())
    assert ex.map(_square, [1, 2]) == [1, 4] and warm.calls == 1  # once per executor


def test_in_process_runs_skip_the_warm_up(tmp_path):
    warm = _Marker(tmp_path / "warm")
    assert LocalExecutor(1, warm=warm).map(_square, [3, 4]) == [9, 16]
    assert LocalExecutor(4, warm=warm).map(_square, [5]) == [25]
    assert warm.calls == 0


class _Recorder(Executor):
    name = "recorder"

    def __init__(self) -> None:
        self.stopped = 0

    def shutdown(self) -> None:
        self.stopped += 1


def test_with_block_shuts_the_executor_down_also_on_errors():
    with _Recorder() as ex:
        assert ex.stopped == 0
    assert ex.stopped == 1
    rec = _Recorder()
    with pytest.raises(KeyError), rec:
        raise KeyError("task failed")
    assert rec.stopped == 1
    with LocalExecutor(2) as local:  # the real ones are context managers too
        assert local.map(_square, [2, 3]) == [4, 9]


def test_collect_stores_by_index_in_order_and_drains_after_every_wait():
    batches = [{"c", "a"}, {"b"}]  # tasks finish out of item order
    index = {"a": 0, "b": 1, "c": 2}
    events: list[object] = []

    def wait_some(pending):
        done = batches.pop(0)
        return done, pending - done

    out: list[object] = [None] * 3
    _collect({"a", "b", "c"}, index, wait_some, str.upper, lambda: events.append("drain"),
             out, lambda i, r: events.append((i, r)))
    assert out == ["A", "B", "C"]
    assert events == ["drain", (0, "A"), (2, "C"), "drain", (1, "B"), "drain"]


def test_evaluate_warms_the_presets_of_its_scenarios(monkeypatch):
    import wagon_env.warm
    from agents.evaluate import warm_scenarios

    seen: list[object] = []
    monkeypatch.setattr(wagon_env.warm, "warm_cache", lambda presets: seen.append(presets))
    warm_scenarios(("laden_160_kx3ky3_low", "empty_100_kx3ky3_high", "laden_80_kx1ky5_low"))
    assert seen == [["empty_100", "laden_120"]]
