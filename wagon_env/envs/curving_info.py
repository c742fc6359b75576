"""Curving quantities of the env's ``info`` (issue 18): per control step and wagon, from the
output row and the design curvature at the carbody centre and the wheelsets.

The quantities and their conventions are those of ``wagon_env.sim.curving`` (thesis ch. 6:
wear number T*gamma, Eq. 80 per metre run; yaw against the radial position, Eq. 82); the
leading wheelset is wheelset 0 (the env runs at positive speed). SI units:

- ``wear_w0`` .. ``wear_w3`` [N = Nm/m]: T*gamma of each wheel (w = 2 wheelset + side, side 0
  left); ``wear_lead_outer`` [N]: of the leading outer wheel (outer rail at the leading
  wheelset; on tangent the flanging wheel).
- ``guiding_force`` [N]: Y of the leading outer wheel, positive pushing the rail outward.
- ``sum_y_lead``, ``sum_y_trail`` [N]: sum Y of each wheelset, positive towards the outside of
  the curve (towards the left on tangent).
- ``y_over_q_lead_outer`` [-]: Y/Q of the leading outer wheel, Y outward positive.
- ``yaw_lead`` [rad]: the leading wheelset's yaw against the radial position (0 = radial);
  ``radial_yaw_lead`` [rad]: the yaw of a radial wheelset relative to the carbody, a kappa
  (Eq. 82, kappa averaged between carbody centre and wheelset); ``yaw_rel_lead`` [rad]: the
  leading wheelset's yaw relative to the carbody (= ``radial_yaw_lead`` when radial, 0 when
  parallel to the carbody; their ratio is ``sim.curving.radial_ratio``, left to the reader
  because it is undefined on tangent and info values stay finite).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.typed import List

from wagon_env.sim import curving as C
from wagon_env.sim.outputs import FIELDS
from wagon_env.track.track import N_OUT as N_TRACK_OUT
from wagon_env.track.track import OUT_KAPPA, track_at

CURVING_INFO = ("wear_w0", "wear_w1", "wear_w2", "wear_w3", "wear_lead_outer", "guiding_force",
                "sum_y_lead", "sum_y_trail", "y_over_q_lead_outer", "yaw_lead",
                "radial_yaw_lead", "yaw_rel_lead")
_I_DIST = FIELDS["distance"][0]
_I_YAW = FIELDS["ws_yaw"][0]  # leading wheelset
_I_CB_YAW = FIELDS["cb_yaw"][0]


@njit(cache=True)
def _curvatures(tracks: List, slots: np.ndarray, s: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Design curvature at s, s + a, s - a of wagon k on track ``tracks[slots[k]]``: (n, 3)."""
    out = np.empty((s.size, 3))
    buf = np.empty(N_TRACK_OUT)
    for k in range(s.size):
        arr = tracks[slots[k]]
        for j, off in enumerate((0.0, a[k], -a[k])):
            track_at(arr, s[k] + off, buf)
            out[k, j] = buf[OUT_KAPPA]
    return out


def curvatures(tracks: List, slots: np.ndarray, rows: np.ndarray, a: np.ndarray
               ) -> np.ndarray:
    """(n, 3) curvature [1/m] at the carbody centre and wheelsets 0, 1 of each row; ``tracks``
    a numba typed list of packed track arrays, ``slots`` the track of each row, ``a`` [m]
    half the wheelbase of each wagon."""
    return _curvatures(tracks, np.asarray(slots, dtype=np.int64),
                       np.ascontiguousarray(rows[:, _I_DIST]),
                       np.ascontiguousarray(a, dtype=np.float64))


def curving_info(rows: np.ndarray, kappa: np.ndarray, a: np.ndarray) -> dict[str, np.ndarray]:
    """(n,) arrays of ``CURVING_INFO`` for output rows (n, N_OUT) with the curvatures
    ``kappa`` (n, 3) of :func:`curvatures` and half wheelbases ``a`` (n,) [m]."""
    k_lead = kappa[:, 1]
    wear = C.wear_numbers(rows)
    outer = C.outer_sides(k_lead, rows)
    lead_outer = outer[:, None]
    sum_y = C.sum_y(rows, k_lead)
    yq = C.y_over_q(rows)
    radial_yaw = a * 0.5 * (kappa[:, 0] + k_lead)  # x_w kappa_bar of wheelset 0 (x_w = +a)
    out = {f"wear_w{w}": wear[:, w] for w in range(4)}
    out.update(
        wear_lead_outer=np.take_along_axis(wear[:, 0:2], lead_outer, axis=1)[:, 0],
        guiding_force=C.guiding_force(rows, k_lead),
        sum_y_lead=sum_y[:, 0], sum_y_trail=sum_y[:, 1],
        y_over_q_lead_outer=np.take_along_axis(yq[:, 0:2], lead_outer, axis=1)[:, 0],
        yaw_lead=rows[:, _I_YAW], radial_yaw_lead=radial_yaw,
        yaw_rel_lead=rows[:, _I_YAW] - rows[:, _I_CB_YAW] + radial_yaw)
    return {k: np.array(v, dtype=np.float64) for k, v in out.items()}  # copies, not views
