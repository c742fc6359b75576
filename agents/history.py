"""Observation history of a policy: the last ``k`` (normalised) observations side by side,
oldest first, as SB3's ``VecFrameStack`` builds them in training (rl-zoo3's ``frame_stack``):
at an episode's first step the older frames are zeros. A policy that reads a history keeps
it as its ``predict`` state, so every evaluator that passes ``state`` and ``episode_start``
(``agents.episodes``) feeds it exactly as training did."""

from __future__ import annotations

from typing import Any

import numpy as np


def stacked_shape(shape: tuple[int, ...], frames: int) -> tuple[int, ...]:
    """The shape of ``frames`` observations of ``shape`` side by side (the last axis)."""
    return (*shape[:-1], shape[-1] * frames) if shape else shape


def stack_frames(previous: np.ndarray | None, obs: np.ndarray, episode_start: Any,
                 frames: int) -> np.ndarray:
    """The new ``(n, frames * n_obs)`` history after ``obs`` (``(n_obs,)`` or ``(n,
    n_obs)``): ``previous`` shifted one frame left, ``obs`` in the last slot; the members
    whose ``episode_start`` is true (all of them when ``previous`` is None or of another
    shape) start from zeros. The same operations, in the same order, as
    ``StackedObservations.update`` of SB3."""
    batch = np.asarray(obs).reshape(1, -1) if np.ndim(obs) == 1 else np.asarray(obs)
    n, size = batch.shape
    shape = (n, frames * size)
    if previous is None or np.shape(previous) != shape:
        stacked = np.zeros(shape, dtype=batch.dtype)
    else:
        stacked = np.roll(previous, -size, axis=-1)
        if episode_start is not None:
            stacked[np.asarray(episode_start, dtype=bool).reshape(n)] = 0
    stacked[:, -size:] = batch
    return stacked
