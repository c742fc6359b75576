"""State layout of the full wagon model: one place with named index constants.

The state vector ``x`` (float64) holds generalised positions first, then velocities, then the
internal states of the supplementary dampers:

    x = [q (N_POS), q_dot (N_VEL), damper states (N_DAMPER)]

Positions are deviations in the track-following frame (x forward, y left, z up), SI units.
Carbody (8): x, y, z, roll, pitch, yaw, twist (relative roll of the two suspension planes,
rad), bending (modal coordinate, m at the carbody centre).
Wheelset w (5 each, w = 0 leading at x = +a, 1 trailing): x, y, z, roll, yaw.
Leaf spring k (2 each, k = 2*w + side, side 0 = left, 1 = right): lateral y, yaw.
Track under wheelset w (5 each): left rail y, z; right rail y, z; sleeper y.
Velocities follow the same order, and each wheelset adds a spin-perturbation rate (rad/s):
the wheelset's angular speed is V / r0 + beta_dot.

Friction-element memories are not ODE states: they live in a separate flat ``memory`` array
updated after every accepted step (see ``sim/kernel.py``).

Declared once as ``wagon_env.named_layout`` layouts (``STATE``, ``POSITIONS`` and the record of
each body's degrees of freedom); the index constants below are bound by name from them.
"""

from __future__ import annotations

from wagon_env.named_layout import Block, NamedLayout, record_block

N_WS = 2
N_BOX = 4
N_WHEEL = 4
N_DAMPER = 6  # supplementary dampers: 4 lateral (one per axlebox), 2 yaw (one per wheelset)

# --- the degrees of freedom of each body (one record each) ---------------------------------
CARBODY_DOFS = NamedLayout([
    Block("x", 1, "m"), Block("y", 1, "m"), Block("z", 1, "m"),
    Block("roll", 1, "rad"), Block("pitch", 1, "rad"), Block("yaw", 1, "rad"),
    Block("twist", 1, "rad", description="relative roll of the two suspension planes"),
    Block("bend", 1, "m", description="bending modal coordinate at the carbody centre"),
])
WHEELSET_DOFS = NamedLayout([Block("x", 1, "m"), Block("y", 1, "m"), Block("z", 1, "m"),
                             Block("roll", 1, "rad"), Block("yaw", 1, "rad")])
LEAF_SPRING_DOFS = NamedLayout([Block("y", 1, "m"), Block("yaw", 1, "rad")])
TRACK_DOFS = NamedLayout([Block("rail_left_y", 1, "m"), Block("rail_left_z", 1, "m"),
                          Block("rail_right_y", 1, "m"), Block("rail_right_z", 1, "m"),
                          Block("sleeper_y", 1, "m")])

#: the generalised positions q
POSITIONS = NamedLayout([
    record_block("carbody", CARBODY_DOFS, unit="m, rad"),
    record_block("wheelset", WHEELSET_DOFS, N_WS, unit="m, rad"),
    record_block("leafspring", LEAF_SPRING_DOFS, N_BOX, unit="m, rad"),
    record_block("track", TRACK_DOFS, N_WS, unit="m"),
])
#: the state vector x
STATE = NamedLayout([
    Block("q", POSITIONS.size, "m, rad", entries=POSITIONS.names),
    Block("q_dot", POSITIONS.size, "m/s, rad/s",
          entries=tuple(n + "_dot" for n in POSITIONS.names)),
    Block("spin_dot", N_WS, "rad/s", description="wheelset spin-perturbation rates",
          entries=tuple(f"wheelset{w}.spin_dot" for w in range(N_WS))),
    Block("damper", N_DAMPER, "m or N", description="damper internal states: piston "
          "displacement (passive) or actuator force (active)",
          entries=tuple(f"damper{j}.state" for j in range(N_DAMPER))),
])

# --- carbody -----------------------------------------------------------------------------
CB_X, CB_Y, CB_Z = CARBODY_DOFS.index("x"), CARBODY_DOFS.index("y"), CARBODY_DOFS.index("z")
CB_ROLL, CB_PITCH = CARBODY_DOFS.index("roll"), CARBODY_DOFS.index("pitch")
CB_YAW, CB_TWIST = CARBODY_DOFS.index("yaw"), CARBODY_DOFS.index("twist")
CB_BEND = CARBODY_DOFS.index("bend")
N_CB = CARBODY_DOFS.size
assert POSITIONS.start("carbody") == 0  # CB_* are position indices
# --- wheelsets ---------------------------------------------------------------------------
WS0 = POSITIONS.start("wheelset")
WS_X, WS_Y, WS_Z = WHEELSET_DOFS.index("x"), WHEELSET_DOFS.index("y"), WHEELSET_DOFS.index("z")
WS_ROLL, WS_YAW = WHEELSET_DOFS.index("roll"), WHEELSET_DOFS.index("yaw")
N_WS_POS = WHEELSET_DOFS.size
# --- leaf springs ------------------------------------------------------------------------
LS0 = POSITIONS.start("leafspring")
LS_Y, LS_YAW = LEAF_SPRING_DOFS.index("y"), LEAF_SPRING_DOFS.index("yaw")
N_LS_POS = LEAF_SPRING_DOFS.size
# --- track -------------------------------------------------------------------------------
TR0 = POSITIONS.start("track")
TR_LY, TR_LZ = TRACK_DOFS.index("rail_left_y"), TRACK_DOFS.index("rail_left_z")
TR_RY, TR_RZ = TRACK_DOFS.index("rail_right_y"), TRACK_DOFS.index("rail_right_z")
TR_SY = TRACK_DOFS.index("sleeper_y")
N_TR_POS = TRACK_DOFS.size
N_POS = POSITIONS.size
# --- velocities: same order, then spin perturbation rates ---------------------------------
V0 = STATE.start("q_dot")  # start of the velocity block in the state vector
SPIN0 = STATE.start("spin_dot") - V0  # index in the velocity block of wheelset spin rate
N_VEL = STATE.count("q_dot") + STATE.count("spin_dot")
# --- supplementary dampers: 4 lateral (one per axlebox), 2 yaw (one per wheelset) ---------
D0 = STATE.start("damper")
N_STATE = STATE.size


#: the integrator's clock of one wagon (advanced by ``kernel.integrate_steps``)
CLOCK = NamedLayout([Block("time", 1, "s"), Block("distance", 1, "m"),
                     Block("steps", 1, "-", description="integration steps taken")])
C_TIME, C_DIST, C_STEPS = CLOCK.index("time"), CLOCK.index("distance"), CLOCK.index("steps")
N_CLOCK = CLOCK.size


def ws(w: int, dof: int) -> int:
    """Position index of wheelset ``w`` degree of freedom ``dof``."""
    return WS0 + N_WS_POS * w + dof


def ls(k: int, dof: int) -> int:
    """Position index of leaf spring ``k`` (= 2*wheelset + side) degree of freedom ``dof``."""
    return LS0 + N_LS_POS * k + dof


def tr(w: int, dof: int) -> int:
    """Position index of the track under wheelset ``w``, degree of freedom ``dof``."""
    return TR0 + N_TR_POS * w + dof


def vel(i: int) -> int:
    """State index of the velocity of position index ``i``."""
    return V0 + i


def spin(w: int) -> int:
    """State index of the spin-perturbation rate of wheelset ``w``."""
    return V0 + SPIN0 + w


def damper(j: int) -> int:
    """State index of supplementary damper ``j`` (0-3 lateral at boxes, 4-5 yaw)."""
    return D0 + j


def state_names() -> list[str]:
    """Human-readable name of every state entry, in order."""
    return list(STATE.names)
