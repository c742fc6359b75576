"""The evaluation statistics: bootstrap interval of the mean, metrics per episode."""

from __future__ import annotations

import numpy as np
import pytest

from agents.metrics import SETTLE_TIME, episode_metrics, summarise
from agents.stats import mean_ci


def test_bootstrap_interval_covers_the_mean_and_narrows_with_more_episodes() -> None:
    rng = np.random.default_rng(0)
    few = rng.normal(1.0, 0.2, 10)
    many = rng.normal(1.0, 0.2, 400)
    m, lo, hi = mean_ci(few)
    assert lo < m < hi and m == pytest.approx(few.mean())
    _, lo2, hi2 = mean_ci(many)
    assert hi2 - lo2 < 0.5 * (hi - lo)  # ~ 1 / sqrt(n)
    assert (hi2 - lo2) == pytest.approx(2 * 1.96 * 0.2 / np.sqrt(400), rel=0.2)
    assert mean_ci(few) == mean_ci(few)  # seeded
    assert mean_ci([2.0]) == (2.0, 2.0, 2.0)
    assert all(np.isnan(mean_ci([np.nan])))
    with pytest.raises(ValueError, match="confidence"):
        mean_ci(few, confidence=1.5)


def _episode(n: int, amp: float, dt: float = 0.01) -> dict:
    t = dt * np.arange(1, n + 1)[:, None]
    ws = np.where(t < SETTLE_TIME, 0.006, amp) * np.ones((n, 2))  # kick transient, then amp
    one = np.ones((n, 2))
    return {"t": t, "acc": one, "ws_y": ws, "Y": one, "sumY": one, "yq": 0.1 * one,
            "q_ratio": one, "F": np.zeros((n, 6)), "P": np.zeros((n, 6)), "sumY_limit": 2.0}


def test_metrics_are_pooled_per_episode_and_settled_amplitudes_skip_the_kick() -> None:
    short, long = _episode(600, 0.001), _episode(6000, 0.003)
    m = episode_metrics(short)
    assert m["max_wheelset_lat_amp"] == pytest.approx(0.006)
    assert m["max_wheelset_lat_amp_settled"] == pytest.approx(0.001)
    assert m["p99_sumY_over_limit"] == pytest.approx(0.5)
    s = summarise([short, long])
    # the mean over episodes, not over samples (the long episode would weigh 10 x)
    assert s["max_wheelset_lat_amp_settled"] == pytest.approx(0.002)
    assert s["max_wheelset_lat_amp_settled_ci_low"] <= 0.002 <= s[
        "max_wheelset_lat_amp_settled_ci_high"]
    assert np.isnan(episode_metrics(_episode(100, 0.001))["max_wheelset_lat_amp_settled"])
