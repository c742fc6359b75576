"""Named slices of the kernel's scratch buffers: one owner per slot, no overlaps (tested).

The right-hand side (``sim/kernel.py``) works in two preallocated arrays (the
``bundles.Scratch`` it takes) so that the time loop allocates nothing:

- ``tbuf`` (N_TRACK_ROWS, N_TK): track lookups, row ``TB_WS + w`` at wheelset ``w`` and row
  ``TB_CB`` at the carbody centre;
- ``sbuf`` (N_SBUF): flat scratch, laid out in the named blocks of :data:`SCRATCH` below.

Every block and every record inside one is a ``wagon_env.named_layout.NamedLayout``; the
kernels index the whole buffers at ``start + name`` (``H0``, ``KIN0``, ...), module-level ints
bound by name, and never slice them: a numba slice costs two atomic reference-count
operations.
"""

from __future__ import annotations

from wagon_env.named_layout import Block, NamedLayout, Span
from wagon_env.sim.layout import N_WS
from wagon_env.suspension.horizontal import HX, HX_D, HX_LOADS, HX_OUT, HX_Q
from wagon_env.track.track import N_OUT as N_TK

#: kinematics of the carbody seen from the local track at one wheelset (block "kin")
KIN = NamedLayout([
    Block("psi", 1, "rad", description="carbody yaw relative to the local track"),
    Block("psi_rate", 1, "rad/s"),
    Block("versine", 1, "m", description="lateral versine of the curve at the wheelset"),
    Block("versine_rate", 1, "m/s"),
    Block("roll", 1, "rad",
          description="carbody roll at the end (twist, cant difference included)"),
    Block("roll_rate", 1, "rad/s"),
])
KIN_PSI, KIN_PSI_RATE = KIN.index("psi"), KIN.index("psi_rate")
KIN_VERSINE, KIN_VERSINE_RATE = KIN.index("versine"), KIN.index("versine_rate")
KIN_ROLL, KIN_ROLL_RATE = KIN.index("roll"), KIN.index("roll_rate")
N_KIN = KIN.size

#: track-lookup cache (block "track_key"): what the rows of tbuf and block "track_derived"
#: were computed from: the distance and the parameters they use
TRACK_KEY = NamedLayout([
    Block("s", 1, "m", description="distance"),
    Block("v", 1, "m/s", description="speed"),
    Block("g", 1, "m/s^2", description="gravity"),
    Block("a", 1, "m", description="semi-wheelbase"),
    Block("valid", 1, "-", description="1: the cached rows are valid"),
])
TK_KEY_S, TK_KEY_V, TK_KEY_G = TRACK_KEY.index("s"), TRACK_KEY.index("v"), TRACK_KEY.index("g")
TK_KEY_A, TK_KEY_VALID = TRACK_KEY.index("a"), TRACK_KEY.index("valid")
N_TK_KEY = TRACK_KEY.size

#: quantities that depend on the track lookups only (block "track_derived"), computed with
#: them once per distinct distance: the apparent accelerations of each tbuf row (APP_*,
#: N_APP per row, row r at TD_APP0 + N_APP * r) and per wheelset w the track parts of the
#: carbody kinematics (KT_*, N_KT per wheelset at TD_KT0 + N_KT * w)
APPARENT = NamedLayout([
    Block("y", 1, "m/s^2", description="lateral apparent acceleration"),
    Block("z", 1, "m/s^2", description="vertical apparent acceleration"),
])
APP_Y, APP_Z = APPARENT.index("y"), APPARENT.index("z")
N_APP = APPARENT.size
KIN_TRACK = NamedLayout([
    Block("psi", 1, "rad", description="heading difference carbody centre - wheelset"),
    Block("psi_rate", 1, "rad/s"),
    Block("versine", 1, "m", description="lateral versine"),
    Block("versine_rate", 1, "m/s"),
    Block("roll_rate", 1, "rad/s", description="cant-difference rate"),
])
KT_PSI, KT_PSI_RATE = KIN_TRACK.index("psi"), KIN_TRACK.index("psi_rate")
KT_VERSINE, KT_VERSINE_RATE = KIN_TRACK.index("versine"), KIN_TRACK.index("versine_rate")
KT_ROLL_RATE = KIN_TRACK.index("roll_rate")
N_KT = KIN_TRACK.size

#: the last nonzero cant angle and its cos, sin (block "cant_trig", kernel._apparent)
CANT_TRIG = NamedLayout([Block("cant", 1, "rad"), Block("cos", 1, "-"), Block("sin", 1, "-")])
CT_CANT, CT_COS, CT_SIN = CANT_TRIG.index("cant"), CANT_TRIG.index("cos"), CANT_TRIG.index("sin")
N_CT = CANT_TRIG.size

#: rows of tbuf: the track under wheelset 0 (x = +a) and 1 (x = -a), then the carbody centre
TRACK_ROWS = NamedLayout([Block("ws", N_WS, "-", description="at wheelset w"),
                          Block("cb", 1, "-", description="at the carbody centre")])
TB_WS = TRACK_ROWS.start("ws")
TB_CB = TRACK_ROWS.index("cb")
N_TRACK_ROWS = TRACK_ROWS.size

#: the flat scratch sbuf
SCRATCH = NamedLayout([
    Block("horizontal", HX.size, "SI", description="horizontal suspension block: q, loads, "
          "out, deflections, scales (HX_* of suspension.horizontal)"),
    Block("kin", N_KIN, "SI", description="carbody kinematics at the wheelset (KIN_*)"),
    Block("track_key", N_TK_KEY, "SI", description="track-lookup cache key (TK_KEY_*)"),
    Block("track_derived", N_TRACK_ROWS * N_APP + N_WS * N_KT, "SI",
          description="APP_* per tbuf row, then KT_* per wheelset"),
    Block("cant_trig", N_CT, "SI", description="last nonzero cant and its cos, sin (CT_*)"),
])
#: block name -> (start, stop) in sbuf
SBUF: dict[str, Span] = SCRATCH.spans()
N_SBUF = SCRATCH.size
# start indices in sbuf (the kernels index the whole buffer: no slices in the time loop)
H0 = SCRATCH.start("horizontal")  # the horizontal block (HX_* of suspension.horizontal)
HQ0 = H0 + HX_Q              # its displacements (HQ_*)
LOADS0 = H0 + HX_LOADS       # axlebox loads, static then dynamic (HL_*)
HO0 = H0 + HX_OUT            # its generalised forces (HO_*)
HD0 = H0 + HX_D              # element deflections (the static freeze reads them)
KIN0 = SCRATCH.start("kin")
TK_KEY0 = SCRATCH.start("track_key")
TD_APP0 = SCRATCH.start("track_derived")      # APP_* of tbuf row r at TD_APP0 + N_APP * r
TD_KT0 = TD_APP0 + N_TRACK_ROWS * N_APP       # KT_* of wheelset w at TD_KT0 + N_KT * w
CT0 = SCRATCH.start("cant_trig")

#: shape of each buffer of ``bundles.Scratch``
BUFFER_SHAPES: dict[str, tuple[int, ...]] = {"tbuf": (N_TRACK_ROWS, N_TK), "sbuf": (N_SBUF,)}
