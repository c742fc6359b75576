"""Figure pieces shared by the training studies: a mean line over runs with its min-max band,
and the common finish of a chart (legend, layout, atomic PNG)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.io import atomic_savefig


def runs_band(ax: Any, x: Any, runs: np.ndarray, color: str, label: str) -> None:
    """Mean of ``runs`` (one row per run) against ``x`` with the min-max band."""
    y = np.asarray(runs, dtype=float)
    ax.plot(x, y.mean(axis=0), "o-", ms=3, color=color, label=label)
    ax.fill_between(x, y.min(axis=0), y.max(axis=0), color=color, alpha=0.2)


def finish(fig: Any, ax: Any, png: str | Path) -> Path:
    """Legend, tight layout, written atomically at 90 dpi, closed; returns the path."""
    import matplotlib.pyplot as plt

    ax.legend(fontsize=7)
    fig.tight_layout()
    out = atomic_savefig(fig, Path(png), dpi=90)
    plt.close(fig)
    return out
