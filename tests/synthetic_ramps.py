"""Synthetic ramp results for the validation-target tests (no simulation)."""

from __future__ import annotations

import numpy as np

from wagon_env.analysis.limit_cycle import KMH, RampResult


def ramp(name: str, speeds_kmh, amp_mm, freq, direction: str = "down",
         overrides: dict | None = None, acc=None) -> RampResult:
    """A ramp with amplitude [mm] and frequency per speed [km/h] (scalars broadcast); ``acc``
    defaults to 1 where the amplitude exceeds 0.5 mm."""
    v = np.asarray(speeds_kmh, dtype=float) * KMH
    amp = np.broadcast_to(np.asarray(amp_mm, dtype=float) * 1e-3, v.shape).copy()
    f = np.broadcast_to(np.asarray(freq, dtype=float), v.shape).copy()
    acc_a = np.where(amp > 0.5e-3, 1.0, 0.0) if acc is None else np.asarray(acc, dtype=float)
    n = v.size
    return RampResult(name=name, direction=direction, config="x", overrides=overrides or {},
                      speed=v, ws_amp=amp, ws_amp_trailing=amp, acc_amp=acc_a,
                      acc_amp_trailing=acc_a, y11r=np.full(n, 10e3), freq=f, ws_freq=f,
                      flange_share=np.zeros(n), t_sim=np.full(n, 6.0), status=["constant"] * n)


def by_key(targets):
    """Evaluated targets by key."""
    return {t.key: t for t in targets}
