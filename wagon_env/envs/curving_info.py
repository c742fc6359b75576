"""Curving quantities of the env's ``info``: per control step and wagon, from the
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

from wagon_env.envs.info import InfoKey, InfoProducer
from wagon_env.jit import njit
from wagon_env.sim.outputs import FIELDS
from wagon_env.track.track import N_OUT as N_TRACK_OUT
from wagon_env.track.track import OUT_KAPPA, track_at
from wagon_env.vehicle import pindex as p

_I_DIST = FIELDS["distance"][0]
_I_YAW = FIELDS["ws_yaw"][0]  # leading wheelset
_I_CB_YAW = FIELDS["cb_yaw"][0]
_I_Y, _I_Q, _I_EDISS = FIELDS["Y"][0], FIELDS["Q"][0], FIELDS["e_diss"][0]


@njit(cache=True, error_model="numpy")
def wagon_curving_info(row, x, P, track, out):
    """``CURVING_INFO`` of one wagon's output row into ``out`` (len(CURVING_INFO)): its
    packed track array ``track``, ``a = P[A]`` [m] half its wheelbase. The conventions of
    ``sim/curving.py`` (outer side, outward Y, sum Y sign), applied to one sample (an info
    fill function, ``envs/info.py``)."""
    a = P[p.A]
    buf = np.empty(N_TRACK_OUT)
    s = row[_I_DIST]
    track_at(track, s + 0.0, buf)
    k_cb = buf[OUT_KAPPA]
    track_at(track, s + a, buf)
    k_lead = buf[OUT_KAPPA]  # wheelset 0 at s + a
    y_l, y_r = row[_I_Y], row[_I_Y + 1]
    if k_lead > 0.0:  # curving.outer_sides: left curve -> right rail outer
        outer = 1
    elif k_lead < 0.0:
        outer = 0
    else:  # tangent: the wheel with the larger outward Y
        outer = 1 if -y_r > y_l else 0
    sign = -1.0 if k_lead > 0.0 else 1.0  # curving.sum_y: positive towards the outside
    for w in range(4):
        out[w] = row[_I_EDISS + w]
    out[4] = row[_I_EDISS + outer]
    y_out = -y_r if outer == 1 else y_l  # curving.outward_y of the leading outer wheel
    out[5] = y_out
    out[6] = (row[_I_Y] + row[_I_Y + 1]) * sign
    out[7] = (row[_I_Y + 2] + row[_I_Y + 3]) * sign
    out[8] = y_out / max(row[_I_Q + outer], 1.0)
    radial_yaw = a * 0.5 * (k_cb + k_lead)  # x_w kappa_bar of wheelset 0 (x_w = +a)
    out[9] = row[_I_YAW]
    out[10] = radial_yaw
    out[11] = row[_I_YAW] - row[_I_CB_YAW] + radial_yaw


#: the curving figures of ``info`` (the keys of the module doc)
CURVING = InfoProducer("curving", (
    *(InfoKey(f"wear_w{w}", "N", f"T*gamma of wheel {w} (2 wheelset + side, side 0 left), "
              "Eq. 80 per metre run") for w in range(4)),
    InfoKey("wear_lead_outer", "N", "T*gamma of the leading outer wheel"),
    InfoKey("guiding_force", "N", "Y of the leading outer wheel, outward +"),
    InfoKey("sum_y_lead", "N", "sum Y of the leading wheelset, towards the outside of the "
            "curve +"),
    InfoKey("sum_y_trail", "N", "sum Y of the trailing wheelset, towards the outside +"),
    InfoKey("y_over_q_lead_outer", "-", "Y/Q of the leading outer wheel, Y outward +"),
    InfoKey("yaw_lead", "rad", "the leading wheelset's yaw against the radial position"),
    InfoKey("radial_yaw_lead", "rad", "yaw of a radial wheelset relative to the carbody, "
            "a kappa (Eq. 82)"),
    InfoKey("yaw_rel_lead", "rad", "the leading wheelset's yaw relative to the carbody"),
), wagon_curving_info, "envs/curving_info.py")
CURVING_INFO = CURVING.names
