"""``wagon-env bench env``: the measurement runs and reports sane figures (short timings)."""

from __future__ import annotations

import math

from wagon_env.envs import bench


def test_proc_status_reads_this_process_memory() -> None:
    rss, hwm = bench.proc_status_mb("VmRSS"), bench.proc_status_mb("VmHWM")
    assert 10.0 < rss <= hwm < 1.0e5
    assert math.isnan(bench.proc_status_mb("NoSuchKey"))


def test_bench_measures_throughput_and_memory() -> None:
    r = bench.measure(repeat=1, duration=0.3)
    assert r["single_steps_per_s"] > 100 and r["batched_steps_per_s"] > 100
    assert r["batched_1t_steps_per_s"] > 100 and r["batched_1t_steps_per_cpu_s"] > 100
    assert r["single_steps_per_cpu_s"] > 100 and r["batched_steps_per_cpu_s"] > 100
    assert r["batched_load"] >= 0.0  # the load beside each figure
    assert r["num_envs"] == 64 and r["control_period"] == 0.01
    assert 50 < r["single_rss_mb"] < r["batched_rss_mb"] < 4000
