"""Index layouts of the flat arrays the vehicle packs for the numba kernels.

The parameter vector ``P``: ``wagon_env.vehicle.params.pack_parameters`` fills it from a
validated config; kernels read it by these names only. Units SI. After the scalars come
parameter blocks in the layouts of the suspension module: the horizontal suspension of a
wheelset (``HP_*`` of ``wagon_env.suspension.horizontal``), the vertical leaf spring
(``CP_*``), and the passive and actuator parameters of the lateral and yaw dampers (``DP_*``,
``DA_*``). Then the size of the friction-memory array (``N_MEMORY``). Each is a
``wagon_env.named_layout.NamedLayout`` (``PARAMS``, ``MEMORY_WS``), its index constants bound
by name.
"""

from __future__ import annotations

from wagon_env.named_layout import Block, NamedLayout
from wagon_env.suspension.coupling import CM_SIZE, CP_SIZE
from wagon_env.suspension.dampers import DA_SIZE, DP_SIZE
from wagon_env.suspension.horizontal import HM, HP

#: the scalar parameters, in order (block name = the index constant's name)
_SCALARS = (
    Block("G", 1, "m/s^2", description="gravity"),
    Block("SPEED", 1, "m/s", description="running speed"),
    Block("STATIC", 1, "-", description="1: static-equilibrium solve (no running terms)"),
    Block("A", 1, "m", description="semi-wheelbase a"),
    Block("BL", 1, "m", description="lateral semi-distance of the axleboxes b_l"),
    Block("R0", 1, "m", description="nominal wheel rolling radius"),
    Block("H_CG", 1, "m", description="carbody mass-centre height"),
    Block("H_LINK", 1, "m", description="link height"),
    Block("H_BOX", 1, "m", description="axlebox height"),
    Block("H_FLOOR", 1, "m", description="floor height (acceleration outputs)"),
    Block("H_LDAMP", 1, "m", description="lateral damper height"),
    Block("YAW_LEVER", 1, "m", description="lateral lever of the yaw dampers"),
    Block("M_C", 1, "kg", description="carbody mass"),
    Block("J_CX", 1, "kg m^2"), Block("J_CY", 1, "kg m^2"), Block("J_CZ", 1, "kg m^2"),
    Block("J_TWIST", 1, "kg m^2", description="carbody torsion mode inertia"),
    Block("M_BEND", 1, "kg", description="carbody bending modal mass"),
    Block("K_TWIST", 1, "N m/rad", description="carbody torsional stiffness (Eq. 77)"),
    Block("K_BEND", 1, "N/m", description="carbody bending modal stiffness"),
    Block("C_TWIST", 1, "N m s/rad"), Block("C_BEND", 1, "N s/m"),
    Block("W_BEND_AXLE", 1, "-", description="bending mode shape at the axles"),
    Block("FLEXIBLE", 1, "-", description="1: flexible carbody"),
    Block("M_W", 1, "kg", description="wheelset mass"),
    Block("J_WX", 1, "kg m^2"), Block("J_WY", 1, "kg m^2"), Block("J_WZ", 1, "kg m^2"),
    Block("M_LS", 1, "kg", description="leaf-spring mass"),
    Block("J_LS", 1, "kg m^2", description="leaf-spring yaw inertia"),
    Block("FZ0", 1, "N", description="static axlebox load"),
    Block("Q0", 1, "N", description="static wheel load"),
    Block("VZ_STATIC", 1, "m", description="static deflection of the vertical leaf spring"),
    Block("TR_RIGID", 1, "-", description="1: rigid track"),
    Block("TR_MR", 1, "kg", description="rail mass"),
    Block("TR_MS", 1, "kg", description="sleeper mass"),
    Block("TR_KRY", 1, "N/m"), Block("TR_CRY", 1, "N s/m"),
    Block("TR_KRZ", 1, "N/m"), Block("TR_CRZ", 1, "N s/m"),
    Block("TR_KSY", 1, "N/m"), Block("TR_CSY", 1, "N s/m"),
    Block("MU", 1, "-", description="wheel-rail friction coefficient"),
    Block("G_SHEAR", 1, "Pa", description="combined shear modulus of wheel and rail"),
    Block("KALKER_RED", 1, "-", description="reduction factor of Kalker's coefficients"),
    Block("D_MODE", 1, "-", description="damper mode (DAMPER_*)"),
    Block("D_BASE", 1, "-", description="1: the passive damper stays with the actuator"),
    Block("MAX_LAT", 1, "m", description="largest admissible lateral displacement"),
)

#: the parameter vector: the scalars, then the element parameter blocks
PARAMS = NamedLayout([
    *_SCALARS,
    Block("horizontal", HP.size, "SI",
          description="horizontal suspension of one wheelset (same for both), HP_*"),
    Block("vertical_leaf_spring", CP_SIZE, "SI", description="vertical coupling element"),
    Block("lateral_damper_passive", DP_SIZE, "SI", description="DP_*"),
    Block("lateral_damper_actuator", DA_SIZE, "SI", description="DA_*"),
    Block("yaw_damper_passive", DP_SIZE, "SI", description="DP_*"),
    Block("yaw_damper_actuator", DA_SIZE, "SI", description="DA_*"),
])
G, SPEED, STATIC = PARAMS.index("G"), PARAMS.index("SPEED"), PARAMS.index("STATIC")
A, BL, R0 = PARAMS.index("A"), PARAMS.index("BL"), PARAMS.index("R0")
H_CG, H_LINK, H_BOX = PARAMS.index("H_CG"), PARAMS.index("H_LINK"), PARAMS.index("H_BOX")
H_FLOOR, H_LDAMP = PARAMS.index("H_FLOOR"), PARAMS.index("H_LDAMP")
YAW_LEVER = PARAMS.index("YAW_LEVER")
M_C, J_CX, J_CY, J_CZ = (PARAMS.index("M_C"), PARAMS.index("J_CX"), PARAMS.index("J_CY"),
                         PARAMS.index("J_CZ"))
J_TWIST, M_BEND = PARAMS.index("J_TWIST"), PARAMS.index("M_BEND")
K_TWIST, K_BEND = PARAMS.index("K_TWIST"), PARAMS.index("K_BEND")
C_TWIST, C_BEND = PARAMS.index("C_TWIST"), PARAMS.index("C_BEND")
W_BEND_AXLE, FLEXIBLE = PARAMS.index("W_BEND_AXLE"), PARAMS.index("FLEXIBLE")
M_W, J_WX, J_WY, J_WZ = (PARAMS.index("M_W"), PARAMS.index("J_WX"), PARAMS.index("J_WY"),
                         PARAMS.index("J_WZ"))
M_LS, J_LS = PARAMS.index("M_LS"), PARAMS.index("J_LS")
FZ0, Q0, VZ_STATIC = PARAMS.index("FZ0"), PARAMS.index("Q0"), PARAMS.index("VZ_STATIC")
TR_RIGID, TR_MR, TR_MS = PARAMS.index("TR_RIGID"), PARAMS.index("TR_MR"), PARAMS.index("TR_MS")
TR_KRY, TR_CRY = PARAMS.index("TR_KRY"), PARAMS.index("TR_CRY")
TR_KRZ, TR_CRZ = PARAMS.index("TR_KRZ"), PARAMS.index("TR_CRZ")
TR_KSY, TR_CSY = PARAMS.index("TR_KSY"), PARAMS.index("TR_CSY")
MU, G_SHEAR, KALKER_RED = PARAMS.index("MU"), PARAMS.index("G_SHEAR"), PARAMS.index("KALKER_RED")
D_MODE, D_BASE = PARAMS.index("D_MODE"), PARAMS.index("D_BASE")
MAX_LAT = PARAMS.index("MAX_LAT")

# parameter blocks
HP0 = PARAMS.start("horizontal")               # horizontal suspension of one wheelset
VP0 = PARAMS.start("vertical_leaf_spring")     # vertical leaf spring coupling element
DLP0 = PARAMS.start("lateral_damper_passive")  # lateral damper, passive parameters
DLA0 = PARAMS.start("lateral_damper_actuator")  # lateral damper, actuator / semi-active
DYP0 = PARAMS.start("yaw_damper_passive")      # yaw damper, passive parameters
DYA0 = PARAMS.start("yaw_damper_actuator")     # yaw damper, actuator / semi-active
N_PARAMS = PARAMS.size

#: scalar parameter name -> index
INDEX: dict[str, int] = {b.name: PARAMS.index(b.name) for b in _SCALARS}

#: friction memory of one wheelset (not an ODE state; updated after every accepted step by
#: the kernel): the horizontal suspension, then its two vertical leaf springs (left, right)
MEMORY_WS = NamedLayout([
    Block("horizontal", HM.size, "SI", description="HM_* of suspension.horizontal"),
    Block("leaf_spring", 2 * CM_SIZE, "SI",
          description="vertical coupling memories, left then right (CM_SIZE each)"),
])
MEM_WS = MEMORY_WS.size
MEM_H = MEMORY_WS.start("horizontal")      # the horizontal block in one wheelset's memory
MEM_LEAF = MEMORY_WS.start("leaf_spring")  # left leaf spring; right at + CM_SIZE
N_MEMORY = 2 * MEM_WS

# damper modes
DAMPER_NONE, DAMPER_PASSIVE, DAMPER_ACTIVE, DAMPER_SEMI = 0, 1, 2, 3
