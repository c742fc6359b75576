"""PNG figures of a run's main time series (what the thesis plots), km/h and mm at the edge."""

from __future__ import annotations

import os

import numpy as np

from wagon_env.io import atomic_savefig
from wagon_env.sim.result import SimulationResult
from wagon_env.units import KMH_PER_M_S


def plot_time_series(res: SimulationResult, path: str | os.PathLike, title: str = "") -> None:
    """Wheelset lateral displacement and yaw, carbody lateral acceleration above each
    wheelset, lateral and vertical wheel-rail forces per wheel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = res.time
    fig, axes = plt.subplots(5, 1, figsize=(10, 12), sharex=True)
    labels_ws = ("leading", "trailing")
    for w in range(2):
        axes[0].plot(t, 1e3 * res["ws_y"][:, w], label=f"{labels_ws[w]} wheelset")
        axes[1].plot(t, 1e3 * res["ws_yaw"][:, w], label=labels_ws[w])
        axes[2].plot(t, res["cb_acc_y"][:, w], label=f"above {labels_ws[w]}")
    wheel_names = ("1 left", "1 right", "2 left", "2 right")
    for k in range(4):
        axes[3].plot(t, 1e-3 * res["Y"][:, k], label=f"wheel {wheel_names[k]}", lw=0.8)
        axes[4].plot(t, 1e-3 * res["Q"][:, k], label=f"wheel {wheel_names[k]}", lw=0.8)
    ylabels = ("wheelset lateral from design line [mm]", "wheelset yaw [mrad]",
               "carbody lateral acc. [m/s²]",
               "Y (wheel→rail, +left) [kN]", "Q vertical [kN]")
    for ax, lab in zip(axes, ylabels):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right", ncol=2)
    axes[-1].set_xlabel("time [s]")
    speed = res.meta.get("speed", float("nan"))
    fig.suptitle(title or f"{res.meta.get('config', '')} at {speed * KMH_PER_M_S:.0f} km/h, "
                 f"track {res.meta.get('track', '')}")
    fig.tight_layout()
    atomic_savefig(fig, path)
    plt.close(fig)


def summary(res: SimulationResult) -> dict[str, float]:
    """A few headline figures of a run (SI)."""
    y, n = res["ws_y"], res.n_samples
    return {
        "max_wheelset_lat_amp": float(np.max(np.abs(y))) if n else float("nan"),
        "rms_carbody_lat_acc": float(np.sqrt(np.mean(res["cb_acc_y"] ** 2))) if n else 0.0,
        "max_Y": float(np.max(np.abs(res["Y"]))) if n else float("nan"),
        "max_Q": float(np.max(res["Q"])) if n else float("nan"),
    }
