"""Aggregate statistics over training seeds as rliable computes them (Agarwal et al. 2021,
"Deep RL at the edge of the statistical precipice"), in numpy.

rliable 1.2.0 itself does not run here: it pins ``arch<8``, whose releases before 8 do not
import under pandas 3, and ``arch>=8`` rejects the ``random_state=None`` rliable passes to
its bootstrap. The three statistics the benchmark needs are short, so they are written out:

* :func:`iqm`: interquartile mean, the 25 % trimmed mean over all (run, task) scores
  (``rliable.metrics.aggregate_iqm`` = ``scipy.stats.trim_mean(x, 0.25, axis=None)``);
* :func:`stratified_bootstrap_ci`: percentile interval of a statistic over resamples that
  draw, per task (column) independently, as many runs (rows) with replacement as it has
  (rliable's ``StratifiedBootstrap`` with ``task_bootstrap=False``);
* :func:`performance_profile`: the fraction of (run, task) scores above each threshold tau
  (the score distribution, ``rliable.library.create_performance_profile``), with the same
  bootstrap interval per tau.

Scores are arrays of shape (runs, tasks): one row per training seed, one column per
evaluation scenario.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

CONFIDENCE = 0.95
#: bootstrap resamples (rliable's default for interval estimates is 50 000; 5 000 keeps the
#: Monte-Carlo error of a 95 % percentile bound below ~1 % of the interval here)
REPS = 5000


def _scores(scores: np.ndarray) -> np.ndarray:
    x = np.asarray(scores, dtype=float)
    if x.ndim != 2 or x.size == 0:
        raise ValueError(f"scores: expected a non-empty (runs, tasks) array, got shape {x.shape}")
    return x


def iqm(scores: np.ndarray) -> Any:
    """Interquartile mean over the last two axes (runs, tasks): the 25 % trimmed mean, the
    middle 50 % of the sorted values (scipy's trimming: ``int(0.25 n)`` cut at each end).
    A float for one (runs, tasks) array, an array for a stack of them."""
    from scipy.stats import trim_mean

    x = np.asarray(scores, dtype=float)
    out = trim_mean(x.reshape(*x.shape[:-2], -1), 0.25, axis=-1)
    return float(out) if np.ndim(out) == 0 else out


def mean(scores: np.ndarray) -> Any:
    """Mean over the last two axes (runs, tasks), as :func:`iqm` reduces."""
    out = np.asarray(scores, dtype=float).mean(axis=(-2, -1))
    return float(out) if np.ndim(out) == 0 else out


def stratified_resamples(scores: np.ndarray, reps: int = REPS, seed: int = 0) -> np.ndarray:
    """(reps, runs, tasks): each column resampled independently with replacement (its runs
    drawn ``runs`` times)."""
    x = _scores(scores)
    n, m = x.shape
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(reps, n, m))
    return np.take_along_axis(np.broadcast_to(x, (reps, n, m)), idx, axis=1)


def stratified_bootstrap_ci(scores: np.ndarray, statistic: Callable[[np.ndarray], Any] = iqm,
                            reps: int = REPS, confidence: float = CONFIDENCE, seed: int = 0
                            ) -> tuple[float, float, float]:
    """(statistic of ``scores``, percentile interval low, high) over stratified resamples;
    ``statistic`` reduces the last two axes (runs, tasks) of a stack (:func:`iqm`,
    :func:`mean`)."""
    x = _scores(scores)
    boot = np.asarray(statistic(stratified_resamples(x, reps, seed)))
    a = (1.0 - confidence) / 2.0
    low, high = np.percentile(boot, [100 * a, 100 * (1 - a)])
    return float(statistic(x)), float(low), float(high)


def performance_profile(scores: np.ndarray, taus: Sequence[float], reps: int = REPS,
                        confidence: float = CONFIDENCE, seed: int = 0
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(fraction of scores > tau per tau, its interval low, high per tau)."""
    x = _scores(scores)
    taus = np.asarray(taus, dtype=float)
    frac = (x[None, :, :] > taus[:, None, None]).mean(axis=(1, 2))
    boot = stratified_resamples(x, reps, seed)
    bfrac = (boot[:, None, :, :] > taus[None, :, None, None]).mean(axis=(2, 3))
    a = (1.0 - confidence) / 2.0
    low, high = np.percentile(bfrac, [100 * a, 100 * (1 - a)], axis=0)
    return frac, low, high
