"""Index layouts of the flat arrays the vehicle packs for the numba kernels.

The parameter vector ``P``: ``wagon_env.vehicle.params.pack_parameters`` fills it from a
validated config; kernels read it by these names only. Units SI. After the scalars come
parameter blocks in the layouts of the suspension module: the horizontal suspension of a
wheelset (``HP_*`` of ``wagon_env.suspension.horizontal``), the vertical leaf spring
(``CP_*``), and the passive and actuator parameters of the lateral and yaw dampers (``DP_*``,
``DA_*``). Then the size of the friction-memory array (``N_MEMORY``).
"""

from __future__ import annotations

from wagon_env.suspension.coupling import CM_SIZE, CP_SIZE
from wagon_env.suspension.dampers import DA_SIZE, DP_SIZE
from wagon_env.suspension.horizontal import HM_SIZE, HP_SIZE

_SCALARS = """
G SPEED STATIC
A BL R0 H_CG H_LINK H_BOX H_FLOOR H_LDAMP YAW_LEVER
M_C J_CX J_CY J_CZ J_TWIST M_BEND K_TWIST K_BEND C_TWIST C_BEND W_BEND_AXLE FLEXIBLE
M_W J_WX J_WY J_WZ M_LS J_LS
FZ0 Q0 VZ_STATIC
TR_RIGID TR_MR TR_MS TR_KRY TR_CRY TR_KRZ TR_CRZ TR_KSY TR_CSY
MU G_SHEAR KALKER_RED
D_MODE D_BASE
MAX_LAT
""".split()

(G, SPEED, STATIC,
 A, BL, R0, H_CG, H_LINK, H_BOX, H_FLOOR, H_LDAMP, YAW_LEVER,
 M_C, J_CX, J_CY, J_CZ, J_TWIST, M_BEND, K_TWIST, K_BEND, C_TWIST, C_BEND, W_BEND_AXLE, FLEXIBLE,
 M_W, J_WX, J_WY, J_WZ, M_LS, J_LS,
 FZ0, Q0, VZ_STATIC,
 TR_RIGID, TR_MR, TR_MS, TR_KRY, TR_CRY, TR_KRZ, TR_CRZ, TR_KSY, TR_CSY,
 MU, G_SHEAR, KALKER_RED,
 D_MODE, D_BASE,
 MAX_LAT) = range(len(_SCALARS))

# parameter blocks
HP0 = len(_SCALARS)          # horizontal suspension of one wheelset (same for both)
VP0 = HP0 + HP_SIZE          # vertical leaf spring coupling element
DLP0 = VP0 + CP_SIZE         # lateral damper, passive parameters
DLA0 = DLP0 + DP_SIZE        # lateral damper, actuator / semi-active parameters
DYP0 = DLA0 + DA_SIZE        # yaw damper, passive parameters
DYA0 = DYP0 + DP_SIZE        # yaw damper, actuator / semi-active parameters
N_PARAMS = DYA0 + DA_SIZE

INDEX: dict[str, int] = {name: i for i, name in enumerate(_SCALARS)}

# friction memory (not an ODE state; updated after every accepted step by the kernel): per
# wheelset the horizontal suspension, then its two vertical leaf springs (left, right)
MEM_WS = HM_SIZE + 2 * CM_SIZE
N_MEMORY = 2 * MEM_WS

# damper modes
DAMPER_NONE, DAMPER_PASSIVE, DAMPER_ACTIVE, DAMPER_SEMI = 0, 1, 2, 3


def _check() -> None:
    g = globals()
    for name, i in INDEX.items():
        assert g[name] == i, (name, g[name], i)


_check()
