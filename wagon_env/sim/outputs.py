"""Index constants of the recorded outputs (one row per output sample).

Per wheel w in 0..3: wheel = 2 * wheelset + side (side 0 left, 1 right).
Per box j in 0..3: same numbering. Dampers 0-3 lateral (per box), 4-5 yaw (per wheelset).
Sign conventions: Y is the lateral force of the wheel on the rail in track axes (left
positive); Q the vertical force of the wheel on the rail (downward positive).
"""

from __future__ import annotations

import numpy as np

from wagon_env.named_layout import Block, NamedLayout
from wagon_env.sim.layout import N_BOX, N_DAMPER, N_WHEEL, N_WS

#: the output row, one block per field
OUTPUTS = NamedLayout([
    Block("time", 1, "s"),
    Block("distance", 1, "m"),
    Block("ws_y", N_WS, "m", description="wheelset lateral displacement from the design track "
          "centre line (rails moved by alignment irregularities and kicks not subtracted)"),
    Block("ws_yaw", N_WS, "rad"),
    Block("ws_roll", N_WS, "rad"),
    Block("cb_acc_y", N_WS, "m/s^2",
          description="carbody lateral acceleration at the floor above each wheelset"),
    Block("cb_acc_z", N_WS, "m/s^2",
          description="carbody vertical acceleration at the floor above each wheelset"),
    Block("cb_y", 1, "m"),
    Block("cb_yaw", 1, "rad"),
    Block("cb_roll", 1, "rad"),
    Block("Y", N_WHEEL, "N", description="lateral wheel -> rail force, track axes"),
    Block("Q", N_WHEEL, "N", description="vertical wheel -> rail force"),
    Block("e_diss", N_WHEEL, "N",
          description="contact energy dissipation per distance, Eq. 80 [Nm/m]"),
    Block("creep_x", N_WHEEL, "-", description="longitudinal creepage of the main contact point"),
    Block("creep_y", N_WHEEL, "-", description="lateral creepage of the main contact point"),
    Block("flange_normal", N_WHEEL, "N",
          description="normal force of the second (flange) contact point"),
    Block("rail_dy", N_WHEEL, "m", description="wheelset minus rail lateral position, per wheel"),
    Block("susp_lat_force", N_BOX, "N",
          description="lateral link force (both elements) carbody <- leaf spring"),
    Block("susp_lat_stroke", N_BOX, "m",
          description="leaf spring minus carbody lateral displacement at the box"),
    Block("susp_lon_force", N_BOX, "N"),
    Block("susp_lon_stroke", N_BOX, "m"),
    Block("susp_vert_force", N_BOX, "N"),
    Block("susp_vert_stroke", N_BOX, "m",
          description="compression (axlebox up relative to carbody)"),
    Block("lsa_moment", N_BOX, "N m", description="yaw moment leaf spring -> wheelset"),
    Block("damper_force", N_DAMPER, "N"),
    Block("damper_stroke", N_DAMPER, "m"),
    Block("damper_rate", N_DAMPER, "m/s"),
    Block("damper_power", N_DAMPER, "W",
          description="power absorbed by the damper (>= 0 for a dissipative one)"),
])

#: name -> (offset, count, unit) of every output field
FIELDS: dict[str, tuple[int, int, str]] = {b.name: (OUTPUTS.start(b.name), b.count, b.unit)
                                           for b in OUTPUTS.blocks}
N_OUT = OUTPUTS.size
#: name -> slice of every output field, e.g. ``row[SLICES["rail_dy"]]``
SLICES: dict[str, slice] = {b.name: OUTPUTS.slice(b.name) for b in OUTPUTS.blocks}

# offsets (O_*) and slices (S_*) of the fields, by name
O_TIME, S_TIME = OUTPUTS.start("time"), OUTPUTS.slice("time")
O_DIST, S_DIST = OUTPUTS.start("distance"), OUTPUTS.slice("distance")
O_WS_Y, S_WS_Y = OUTPUTS.start("ws_y"), OUTPUTS.slice("ws_y")
O_WS_YAW, S_WS_YAW = OUTPUTS.start("ws_yaw"), OUTPUTS.slice("ws_yaw")
O_WS_ROLL, S_WS_ROLL = OUTPUTS.start("ws_roll"), OUTPUTS.slice("ws_roll")
O_ACC_Y, S_ACC_Y = OUTPUTS.start("cb_acc_y"), OUTPUTS.slice("cb_acc_y")
O_ACC_Z, S_ACC_Z = OUTPUTS.start("cb_acc_z"), OUTPUTS.slice("cb_acc_z")
O_CB_Y, S_CB_Y = OUTPUTS.start("cb_y"), OUTPUTS.slice("cb_y")
O_CB_YAW, S_CB_YAW = OUTPUTS.start("cb_yaw"), OUTPUTS.slice("cb_yaw")
O_CB_ROLL, S_CB_ROLL = OUTPUTS.start("cb_roll"), OUTPUTS.slice("cb_roll")
O_Y, S_Y = OUTPUTS.start("Y"), OUTPUTS.slice("Y")
O_Q, S_Q = OUTPUTS.start("Q"), OUTPUTS.slice("Q")
O_EDISS, S_EDISS = OUTPUTS.start("e_diss"), OUTPUTS.slice("e_diss")
O_CREEPX, S_CREEPX = OUTPUTS.start("creep_x"), OUTPUTS.slice("creep_x")
O_CREEPY, S_CREEPY = OUTPUTS.start("creep_y"), OUTPUTS.slice("creep_y")
O_FLANGE_N, S_FLANGE_N = OUTPUTS.start("flange_normal"), OUTPUTS.slice("flange_normal")
O_RAIL_DY, S_RAIL_DY = OUTPUTS.start("rail_dy"), OUTPUTS.slice("rail_dy")
O_SLAT_F, S_SLAT_F = OUTPUTS.start("susp_lat_force"), OUTPUTS.slice("susp_lat_force")
O_SLAT_S, S_SLAT_S = OUTPUTS.start("susp_lat_stroke"), OUTPUTS.slice("susp_lat_stroke")
O_SLON_F, S_SLON_F = OUTPUTS.start("susp_lon_force"), OUTPUTS.slice("susp_lon_force")
O_SLON_S, S_SLON_S = OUTPUTS.start("susp_lon_stroke"), OUTPUTS.slice("susp_lon_stroke")
O_SVERT_F, S_SVERT_F = OUTPUTS.start("susp_vert_force"), OUTPUTS.slice("susp_vert_force")
O_SVERT_S, S_SVERT_S = OUTPUTS.start("susp_vert_stroke"), OUTPUTS.slice("susp_vert_stroke")
O_LSA_M, S_LSA_M = OUTPUTS.start("lsa_moment"), OUTPUTS.slice("lsa_moment")
O_DAMP_F, S_DAMP_F = OUTPUTS.start("damper_force"), OUTPUTS.slice("damper_force")
O_DAMP_S, S_DAMP_S = OUTPUTS.start("damper_stroke"), OUTPUTS.slice("damper_stroke")
O_DAMP_V, S_DAMP_V = OUTPUTS.start("damper_rate"), OUTPUTS.slice("damper_rate")
O_DAMP_P, S_DAMP_P = OUTPUTS.start("damper_power"), OUTPUTS.slice("damper_power")


#: sign that makes Y positive outward (towards the field side) per wheel: left +y, right -y
OUTWARD = np.tile([1.0, -1.0], FIELDS["Y"][1] // 2)


# --- signals derived from the outputs, shared by rewards, diagnostics, evaluation, analysis:
# each works on one row (n_out,) or on rows (..., n_out)
def wheelset_lateral(rows: np.ndarray) -> np.ndarray:
    """(..., 2) wheelset lateral displacement relative to the (moved) rails: the mean of the
    two wheels' ``rail_dy`` [m]."""
    rdy = rows[..., S_RAIL_DY]
    return 0.5 * (rdy[..., 0::2] + rdy[..., 1::2])


def y_over_q(rows: np.ndarray) -> np.ndarray:
    """(..., 4) Y/Q per wheel, Y outward positive, Q floored at 1 N [-]."""
    return rows[..., S_Y] * OUTWARD / np.maximum(rows[..., S_Q], 1.0)


def sum_y(rows: np.ndarray) -> np.ndarray:
    """(..., 2) sum of the two wheels' lateral forces per wheelset (track shift force) [N]."""
    y = rows[..., S_Y]
    return y[..., 0::2] + y[..., 1::2]
