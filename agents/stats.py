"""Confidence intervals of the evaluation: the seeded percentile bootstrap of a mean.

numpy only. Each value is one episode's metric (metrics are pooled within an episode, never
over episodes of different lengths, ``agents.metrics.episode_metrics``); the interval is the
percentile bootstrap of the mean over episodes (Efron & Tibshirani 1993, ch. 13).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

#: two-sided confidence level of every interval in docs/results
CONFIDENCE = 0.95
#: bootstrap resamples (the CI's Monte-Carlo error is ~1 % of its width at 2000)
N_RESAMPLES = 2000
#: seed of the resampling, so that a regenerated table is bit-identical
BOOTSTRAP_SEED = 20_240_117


def mean_ci(values: Sequence[float], confidence: float = CONFIDENCE,
            n_resamples: int = N_RESAMPLES, seed: int = BOOTSTRAP_SEED
            ) -> tuple[float, float, float]:
    """(mean, ci_low, ci_high) of the finite ``values`` (one per episode): the percentile
    bootstrap of the mean. One value gives a zero-width interval; none gives NaNs."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence}: must be in (0, 1)")
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return (float("nan"),) * 3
    mean = float(v.mean())
    if v.size == 1:
        return mean, mean, mean
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, v.size, size=(n_resamples, v.size))].mean(axis=1)
    tail = 50.0 * (1.0 - confidence)
    low, high = np.percentile(means, [tail, 100.0 - tail])
    return mean, float(low), float(high)
