"""Confidence intervals of the evaluation: the seeded percentile bootstrap of a mean.

numpy only. Each value is one episode's metric (metrics are pooled within an episode, never
over episodes of different lengths, ``agents.metrics.episode_metrics``); the interval is the
percentile bootstrap of the mean over episodes (Efron & Tibshirani 1993, ch. 13). A policy
against the passive wagon: the relative change of the means, bootstrapped over the pairs of
episodes that ran on the same seeds (:func:`paired_ratio_ci`).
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


def paired_ratio_ci(x: Sequence[float], y: Sequence[float], confidence: float = CONFIDENCE,
                    n_resamples: int = N_RESAMPLES, seed: int = BOOTSTRAP_SEED
                    ) -> tuple[float, float, float]:
    """(change, ci_low, ci_high) of the relative change mean(x) / mean(y) - 1 of paired
    values (``x[k]`` and ``y[k]`` from the same irregularity seed, kick and scenario): the
    percentile bootstrap resamples the pairs. Pairs with a non-finite member are left out;
    none left, or mean(y) = 0, gives NaNs."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence}: must be in (0, 1)")
    a, b = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"paired values of different lengths: {a.size} and {b.size}")
    ok = np.isfinite(a) & np.isfinite(b)
    a, b = a[ok], b[ok]
    if a.size == 0 or b.mean() == 0.0:
        return (float("nan"),) * 3
    change = float(a.mean() / b.mean() - 1.0)
    if a.size == 1:
        return change, change, change
    idx = np.random.default_rng(seed).integers(0, a.size, size=(n_resamples, a.size))
    with np.errstate(divide="ignore", invalid="ignore"):
        boot = a[idx].mean(axis=1) / b[idx].mean(axis=1) - 1.0
    tail = 50.0 * (1.0 - confidence)
    low, high = np.nanpercentile(boot, [tail, 100.0 - tail])
    return change, float(low), float(high)
