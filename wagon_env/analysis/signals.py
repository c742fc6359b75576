"""Measures of a recorded window used by the limit-cycle method (thesis ch. 5, Fig. 25).

All inputs and outputs in SI. Definitions (also in docs/model/analysis.md):

* amplitude = half the peak-to-peak value, (max - min) / 2, over the window; insensitive to
  the small offsets the friction elements leave behind after an oscillation has died;
* dominating frequency = peak of the Hann-windowed, zero-padded amplitude spectrum inside a
  band (default 0.3-10 Hz), refined by parabolic interpolation of the log magnitude;
* track-force percentile = the plain sample percentile (default 99.85 %, the EN 14363
  percentile for estimated maximum values) of the force taken positive outward.
"""

from __future__ import annotations

import math

import numpy as np

PERCENTILE = 99.85  # % (EN 14363 "estimated maximum value" percentile)
F_BAND = (0.3, 10.0)  # Hz, search band of the dominating frequency (test data low-passed 10 Hz)


def half_peak_to_peak(x: np.ndarray) -> float:
    """Amplitude (max - min) / 2 of a signal; 0 for an empty signal."""
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return 0.0
    return 0.5 * float(np.max(x) - np.min(x))


def window_amplitudes(x: np.ndarray, n_per_window: int) -> np.ndarray:
    """Half peak-to-peak amplitude of each complete window of ``n_per_window`` samples."""
    if n_per_window < 1:
        raise ValueError(f"n_per_window = {n_per_window} must be >= 1")
    x = np.asarray(x, dtype=float)
    n = x.size // n_per_window
    if n == 0:
        return np.zeros(0)
    blocks = x[:n * n_per_window].reshape(n, n_per_window)
    return 0.5 * (blocks.max(axis=1) - blocks.min(axis=1))


def dominant_frequency(x: np.ndarray, fs: float, band: tuple[float, float] = F_BAND,
                       pad: int = 8) -> float:
    """Frequency [Hz] of the largest spectral peak of ``x`` (sampled at ``fs`` Hz) in ``band``.

    Mean removed, Hann window, zero padding to ``pad`` times the length (next power of two),
    then a parabola through the log magnitudes of the peak bin and its neighbours. Returns
    NaN for a signal without variation or without a bin inside the band.
    """
    x = np.asarray(x, dtype=float)
    if x.size < 8 or not np.all(np.isfinite(x)):
        return math.nan
    x = x - x.mean()
    if np.max(np.abs(x)) <= 0.0:
        return math.nan
    nfft = 1 << int(math.ceil(math.log2(pad * x.size)))
    mag = np.abs(np.fft.rfft(x * np.hanning(x.size), nfft))
    freqs = np.fft.rfftfreq(nfft, 1.0 / fs)
    inside = np.flatnonzero((freqs >= band[0]) & (freqs <= band[1]))
    if inside.size == 0:
        return math.nan
    k = int(inside[np.argmax(mag[inside])])
    if mag[k] <= 0.0:
        return math.nan
    if 0 < k < mag.size - 1:
        a, b, c = (math.log(max(m, 1e-300)) for m in mag[k - 1:k + 2])
        den = a - 2.0 * b + c
        delta = 0.5 * (a - c) / den if den < 0.0 else 0.0
        delta = max(-0.5, min(0.5, delta))
    else:
        delta = 0.0
    return float((k + delta) * fs / nfft)


def outward_percentile(force_outward: np.ndarray, q: float = PERCENTILE) -> float:
    """``q`` % sample percentile of a force taken positive outward [N]; NaN when empty."""
    f = np.asarray(force_outward, dtype=float)
    if f.size == 0:
        return math.nan
    return float(np.percentile(f, q))


def welch_dominant_frequency(x: np.ndarray, fs: float, band: tuple[float, float] = F_BAND,
                             segment: float = 20.0) -> float:
    """Dominating frequency [Hz] of a random response: peak of the Welch PSD (Hann segments
    of ``segment`` s, 50 % overlap) in ``band``, refined by parabolic interpolation of the
    log PSD. Used for runs on irregular track, where a single periodogram is too noisy."""
    from scipy.signal import welch

    x = np.asarray(x, dtype=float)
    if x.size < 16 or not np.all(np.isfinite(x)) or np.ptp(x) <= 0.0:
        return math.nan
    nper = min(x.size, int(segment * fs))
    f, p = welch(x - x.mean(), fs=fs, nperseg=nper, nfft=8 * nper)
    inside = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    if inside.size == 0:
        return math.nan
    k = int(inside[np.argmax(p[inside])])
    delta = 0.0
    if 0 < k < p.size - 1 and p[k] > 0:
        a, b, c = (math.log(max(m, 1e-300)) for m in p[k - 1:k + 2])
        den = a - 2.0 * b + c
        if den < 0.0:
            delta = max(-0.5, min(0.5, 0.5 * (a - c) / den))
    return float(f[k] + delta * (f[1] - f[0]))


def harmonic(x: np.ndarray, fs: float, freq: float) -> complex:
    """Complex amplitude A e^{i phi} of the ``freq`` Hz component of ``x`` (sampled at ``fs``
    Hz): least-squares fit of ``c + a cos(wt) + b sin(wt)``, so that x ~ Re(A e^{iwt}) with
    A = a - i b. Used for the phase between signals of one limit cycle (the window need not
    hold whole periods). NaN for a non-finite frequency or signal, or fewer than 8 samples."""
    x = np.asarray(x, dtype=float)
    if not (math.isfinite(freq) and freq > 0.0) or x.size < 8 or not np.all(np.isfinite(x)):
        return complex(math.nan, math.nan)
    w = 2.0 * math.pi * freq * np.arange(x.size) / fs
    basis = np.column_stack([np.ones_like(w), np.cos(w), np.sin(w)])
    (_, a, b), *_ = np.linalg.lstsq(basis, x, rcond=None)
    return complex(a, -b)
