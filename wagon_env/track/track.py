"""Combined track description: design geometry + irregularities + kicks, packed for numba.

Flat array layout (float64), version ``LAYOUT_VERSION``::

    arr[HDR_VERSION]  layout version            arr[HDR_S0]   s0 [m] (first node)
    arr[HDR_DS]       grid spacing ds [m]       arr[HDR_N]    number of nodes n (>= 2)
    arr[HDR_NCH]      channels per node (10)    arr[HDR_SEND] s0 + (n-1) ds [m]
    arr[HDR_BASE]     rail-centre distance b    arr[7]        reserved (0)
    arr[HEADER_LEN + i*N_CH + CH_*]             node i, point-major (all channels of a node
                                                are contiguous)

Node channels ``CH_*``: y_L, y_R, z_L, z_R [m] (rail irregularities incl. kicks), their
d/ds [-], curvature kappa [1/m] and cant angle phi_t [rad].

``track_at(arr, s, out)`` writes ``N_OUT`` values in the ``OUT_*`` order: y_L, y_R, z_L,
z_R, dy_L/ds, dy_R/ds, dz_L/ds, dz_R/ds, kappa, phi_t, dphi_t/ds, dkappa/ds.
Irregularities: cubic Hermite between nodes (values and stored slopes; the returned slope
is the exact derivative of the returned value, continuous). Design geometry: linear
interpolation; its derivatives are the slope of the cell (exact for clothoids whose ends
lie on nodes). Outside [s0, s_end]: design values held at the first/last node, their
derivatives 0, irregularities and their slopes 0.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from wagon_env.config import ConfigError, check_choice, check_keys, check_range, load_yaml
from wagon_env.jit import njit
from wagon_env.named_layout import Block, NamedLayout
from wagon_env.track.design import TRACK_BASE, DesignGeometry, parse_sections, sample_design
from wagon_env.track.irregularities import (
    KICK_SHAPES,
    QUALITIES,
    SPEED_BANDS,
    IrregularityComponents,
    components_to_rails,
    generate_irregularities,
    lateral_kick,
    taper_window,
    target_sigmas,
)
from wagon_env.track.routes import RouteSpec, expand_generator, parse_route

LAYOUT_VERSION = 1.0
#: header of the packed track array
TRACK_HEADER = NamedLayout([
    Block("version", 1, "-"), Block("s0", 1, "m"), Block("ds", 1, "m"),
    Block("n", 1, "-", description="samples per channel"),
    Block("n_channels", 1, "-"), Block("s_end", 1, "m"),
    Block("base", 1, "m", description="rail-centre distance b"),
    Block("reserved", 1, "-"),
])
HDR_VERSION, HDR_S0, HDR_DS = (TRACK_HEADER.index("version"), TRACK_HEADER.index("s0"),
                               TRACK_HEADER.index("ds"))
HDR_N, HDR_NCH = TRACK_HEADER.index("n"), TRACK_HEADER.index("n_channels")
HDR_SEND, HDR_BASE = TRACK_HEADER.index("s_end"), TRACK_HEADER.index("base")
HEADER_LEN = TRACK_HEADER.size

#: the sampled channels: rail irregularities and their slopes, curvature, cant
CHANNELS = NamedLayout([
    Block("y_L", 1, "m"), Block("y_R", 1, "m"), Block("z_L", 1, "m"), Block("z_R", 1, "m"),
    Block("dy_L", 1, "-"), Block("dy_R", 1, "-"), Block("dz_L", 1, "-"), Block("dz_R", 1, "-"),
    Block("kappa", 1, "1/m"), Block("phi", 1, "rad"),
])
CH_YL, CH_YR, CH_ZL, CH_ZR = (CHANNELS.index("y_L"), CHANNELS.index("y_R"),
                              CHANNELS.index("z_L"), CHANNELS.index("z_R"))
CH_DYL, CH_DYR, CH_DZL, CH_DZR = (CHANNELS.index("dy_L"), CHANNELS.index("dy_R"),
                                  CHANNELS.index("dz_L"), CHANNELS.index("dz_R"))
CH_KAPPA, CH_PHI = CHANNELS.index("kappa"), CHANNELS.index("phi")
N_CH = CHANNELS.size

#: what ``track_values_at`` returns: the channels, then the rates of cant and curvature
TRACK_VALUES = NamedLayout([*CHANNELS.blocks, Block("dphi", 1, "rad/m"),
                            Block("dkappa", 1, "1/m^2")])
OUT_YL, OUT_YR, OUT_ZL, OUT_ZR = (TRACK_VALUES.index("y_L"), TRACK_VALUES.index("y_R"),
                                  TRACK_VALUES.index("z_L"), TRACK_VALUES.index("z_R"))
OUT_DYL, OUT_DYR = TRACK_VALUES.index("dy_L"), TRACK_VALUES.index("dy_R")
OUT_DZL, OUT_DZR = TRACK_VALUES.index("dz_L"), TRACK_VALUES.index("dz_R")
OUT_KAPPA, OUT_PHI = TRACK_VALUES.index("kappa"), TRACK_VALUES.index("phi")
OUT_DPHI, OUT_DKAPPA = TRACK_VALUES.index("dphi"), TRACK_VALUES.index("dkappa")
N_OUT = TRACK_VALUES.size
OUT_NAMES = TRACK_VALUES.names


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _cell(arr: np.ndarray, s: float) -> tuple[int, float]:
    """Node-major offset of the cell holding ``s`` and the position ``t`` in it (0..1); for
    ``s`` outside [s0, s_end] the offset of the nearest end node and ``t = -1``."""
    n = int(arr[HDR_N])
    nch = int(arr[HDR_NCH])
    x = (s - arr[HDR_S0]) / arr[HDR_DS]
    if x < 0.0 or x > n - 1.0:
        j = 0 if x < 0.0 else n - 1
        return HEADER_LEN + j * nch, -1.0
    i = int(math.floor(x))
    if i > n - 2:
        i = n - 2
    return HEADER_LEN + i * nch, x - i


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _design_at(arr: np.ndarray, b0: int, t: float, out: np.ndarray) -> None:
    """Design channels (kappa, phi and their cell slopes) into ``out`` (``OUT_*`` order)."""
    if t < 0.0:  # outside the grid: held end values, no slope
        out[OUT_KAPPA] = arr[b0 + CH_KAPPA]
        out[OUT_PHI] = arr[b0 + CH_PHI]
        out[OUT_DPHI] = 0.0
        out[OUT_DKAPPA] = 0.0
        return
    ds = arr[HDR_DS]
    b1 = b0 + int(arr[HDR_NCH])
    k0 = arr[b0 + CH_KAPPA]
    k1 = arr[b1 + CH_KAPPA]
    f0 = arr[b0 + CH_PHI]
    f1 = arr[b1 + CH_PHI]
    out[OUT_KAPPA] = k0 + t * (k1 - k0)
    out[OUT_PHI] = f0 + t * (f1 - f0)
    out[OUT_DPHI] = (f1 - f0) / ds
    out[OUT_DKAPPA] = (k1 - k0) / ds


@njit(cache=True, error_model="numpy", _nrt=False, forceinline=True)
def _rails_at(arr: np.ndarray, b0: int, t: float, out: np.ndarray, slopes: bool) -> None:
    """Rail irregularities (cubic Hermite) into ``out[OUT_YL..OUT_ZR]`` and, if ``slopes``,
    their exact derivatives into ``out[OUT_DYL..OUT_DZR]``."""
    if t < 0.0:  # outside the grid: no irregularities
        for k in range(OUT_DZR + 1 if slopes else OUT_ZR + 1):
            out[k] = 0.0
        return
    ds = arr[HDR_DS]
    b1 = b0 + int(arr[HDR_NCH])
    t2 = t * t
    t3 = t2 * t
    h00 = 2.0 * t3 - 3.0 * t2 + 1.0
    h10 = t3 - 2.0 * t2 + t
    h01 = -2.0 * t3 + 3.0 * t2
    h11 = t3 - t2
    for k in range(4):
        p0 = arr[b0 + CH_YL + k]
        p1 = arr[b1 + CH_YL + k]
        m0 = arr[b0 + CH_DYL + k]
        m1 = arr[b1 + CH_DYL + k]
        out[OUT_YL + k] = h00 * p0 + h10 * ds * m0 + h01 * p1 + h11 * ds * m1
    if not slopes:
        return
    g00 = (6.0 * t2 - 6.0 * t) / ds
    g10 = 3.0 * t2 - 4.0 * t + 1.0
    g01 = (-6.0 * t2 + 6.0 * t) / ds
    g11 = 3.0 * t2 - 2.0 * t
    for k in range(4):
        p0 = arr[b0 + CH_YL + k]
        p1 = arr[b1 + CH_YL + k]
        m0 = arr[b0 + CH_DYL + k]
        m1 = arr[b1 + CH_DYL + k]
        out[OUT_DYL + k] = g00 * p0 + g10 * m0 + g01 * p1 + g11 * m1


# forceinline=False: not inherited from the forceinline kernel subsystems that call it
@njit(cache=True, error_model="numpy", forceinline=False)
def track_at(arr: np.ndarray, s: float, out: np.ndarray) -> None:
    """Interpolate the packed track at distance ``s`` [m]; write N_OUT values into ``out``."""
    b0, t = _cell(arr, s)
    _rails_at(arr, b0, t, out, True)
    _design_at(arr, b0, t, out)


@njit(cache=True, error_model="numpy", forceinline=False)  # a call, as track_at
def track_values_at(arr: np.ndarray, s: float, out: np.ndarray, rails: bool) -> None:
    """The values of :func:`track_at` that the kernel reads, bit for bit: the design channels
    (kappa, phi, dphi/ds, dkappa/ds) and, if ``rails``, the rail irregularities y/z (not their
    slopes). The other entries of ``out`` are left as they are."""
    b0, t = _cell(arr, s)
    if rails:
        _rails_at(arr, b0, t, out, False)
    _design_at(arr, b0, t, out)


def pack_track(s0: float, ds: float, rails: np.ndarray, kappa: np.ndarray, phi: np.ndarray,
               track_base: float = TRACK_BASE) -> np.ndarray:
    """Pack (8, n) rail channels (CH_YL..CH_DZR order), kappa and phi into the flat array."""
    rails = np.asarray(rails, dtype=np.float64)
    n = kappa.size
    if rails.shape != (8, n) or phi.size != n or n < 2:
        raise ValueError(f"pack_track: need rails (8, n), kappa (n,), phi (n,), n >= 2; got "
                         f"{rails.shape}, {kappa.shape}, {phi.shape}")
    arr = np.zeros(HEADER_LEN + N_CH * n, dtype=np.float64)
    arr[HDR_VERSION] = LAYOUT_VERSION
    arr[HDR_S0] = s0
    arr[HDR_DS] = ds
    arr[HDR_N] = n
    arr[HDR_NCH] = N_CH
    arr[HDR_SEND] = s0 + (n - 1) * ds
    arr[HDR_BASE] = track_base
    body = arr[HEADER_LEN:].reshape(n, N_CH)
    body[:, :8] = rails.T
    body[:, CH_KAPPA] = kappa
    body[:, CH_PHI] = phi
    return arr


# --------------------------------------------------------------------------- config
_TOP_KEYS = {"name", "description", "ds", "s0", "design", "irregularities", "kicks", "route",
             "generator"}
_IRR_KEYS = {"quality", "speed_band", "seed", "wavelength_min", "wavelength_max",
             "taper_length", "start", "end", "sigma", "cross_level_ratio", "gauge_ratio"}
_SIGMA_KEYS = {"alignment", "level", "cross_level", "gauge"}
_KICK_KEYS = {"position", "length", "amplitude", "shape"}


def _check_keys(field: str, mapping: Any, allowed: set[str]) -> Mapping[str, Any]:
    return check_keys("" if field == "track" else field, mapping, allowed)


def _check_track_file(data: Mapping[str, Any], path: Any) -> None:
    """Unknown keys of one track YAML file (before its ``base`` is merged)."""
    check_keys("", data, _TOP_KEYS | {"base"}, path)
    for key, allowed in (("design", {"sections"}), ("irregularities", _IRR_KEYS)):
        if isinstance(data.get(key), Mapping):
            check_keys(key, data[key], allowed, path)


def validate_track_config(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Check every field of a track config; return a normalised copy (SI floats, defaults).

    Raises ``ConfigError`` (a ValueError) naming the field, the value and the allowed range.
    """
    _check_keys("track", cfg, _TOP_KEYS)
    if "generator" in cfg:  # a random route: draw its sections (routes.py)
        cfg = expand_generator(cfg)
    out: dict[str, Any] = {"name": str(cfg.get("name", "track")),
                           "description": str(cfg.get("description", ""))}
    out["ds"] = check_range("ds", cfg.get("ds", 0.25), 0.01, 1.0, "m")
    out["s0"] = check_range("s0", cfg.get("s0", 0.0), -1e6, 1e6, "m")
    design = _check_keys("design", cfg.get("design"), {"sections"})
    sections = parse_sections(design.get("sections"), "design.sections")
    out["sections"] = sections
    length = float(sum(sec.length for sec in sections))
    if length < 2 * out["ds"]:
        raise ConfigError(f"design length = {length:g} m is shorter than 2 ds")
    s0, s_end = out["s0"], out["s0"] + length
    out["length"] = length
    out["route"] = parse_route(cfg.get("route"), sections, s0)

    irr = cfg.get("irregularities")
    if irr is not None:
        f = "irregularities"
        _check_keys(f, irr, _IRR_KEYS)
        quality = check_choice(f"{f}.quality", irr.get("quality"), QUALITIES)
        band = irr.get("speed_band")
        if quality in ("QN1", "QN2"):
            band = check_choice(f"{f}.speed_band", str(band) if band is not None else None,
                                SPEED_BANDS)
        seed = irr.get("seed", 0)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"{f}.seed = {seed!r} must be a non-negative integer")
        lam_lo = check_range(f"{f}.wavelength_min", irr.get("wavelength_min", 3.0),
                             4 * out["ds"], 3.0, "m")
        lam_hi = check_range(f"{f}.wavelength_max", irr.get("wavelength_max", 150.0),
                             25.0, 1000.0, "m")
        start = check_range(f"{f}.start", irr.get("start", s0), s0, s_end, "m")
        end = check_range(f"{f}.end", irr.get("end", s_end), start, s_end, "m")
        span = end - start
        if span < 100.0:
            raise ConfigError(f"{f}: span end - start = {span:g} m is outside the allowed "
                              "range [100, inf] m (needed to resolve the 3-25 m band)")
        taper = check_range(f"{f}.taper_length", irr.get("taper_length", 20.0),
                            0.0, 0.25 * span, "m")
        clr = check_range(f"{f}.cross_level_ratio", irr.get("cross_level_ratio", 1.0),
                          0.0, 3.0)
        gr = check_range(f"{f}.gauge_ratio", irr.get("gauge_ratio", 0.5), 0.0, 3.0)
        sigma = target_sigmas(quality, band, clr, gr)
        over = irr.get("sigma") or {}
        _check_keys(f"{f}.sigma", over, _SIGMA_KEYS)
        for key, val in over.items():
            sigma[key] = check_range(f"{f}.sigma.{key}", val, 0.0, 0.02, "m")
        out["irregularities"] = {"quality": quality, "speed_band": band, "seed": seed,
                                 "wavelength_band": (lam_lo, lam_hi), "start": start,
                                 "end": end, "taper_length": taper, "sigma": sigma}
    else:
        out["irregularities"] = None

    kicks = cfg.get("kicks") or []
    if not isinstance(kicks, list):
        raise ConfigError(f"kicks must be a list, got {kicks!r}")
    out["kicks"] = []
    for i, k in enumerate(kicks):
        f = f"kicks[{i}]"
        _check_keys(f, k, _KICK_KEYS)
        klen = check_range(f"{f}.length", k.get("length"), 1.0, 500.0, "m")
        pos = check_range(f"{f}.position", k.get("position"), s0, s_end - klen, "m")
        amp = check_range(f"{f}.amplitude", k.get("amplitude"), -0.05, 0.05, "m")
        shape = check_choice(f"{f}.shape", k.get("shape", "bump"), KICK_SHAPES)
        out["kicks"].append({"position": pos, "length": klen, "amplitude": amp, "shape": shape})
    return out


# --------------------------------------------------------------------------- Track
@dataclass
class Track:
    """A built track: sampled design, rail irregularities and the packed numba array."""

    name: str
    spec: dict[str, Any]
    design: DesignGeometry
    rails: np.ndarray  # (8, n): y_L, y_R, z_L, z_R, dy_L, dy_R, dz_L, dz_R
    array: np.ndarray
    irregularities: IrregularityComponents | None = None
    #: the config :func:`build_track` was given (seed applied); a pickle carries only this
    source: dict[str, Any] | None = None

    @property
    def s(self) -> np.ndarray:
        """Grid positions [m]."""
        return self.design.s

    @property
    def ds(self) -> float:
        """Grid spacing [m]."""
        return float(self.array[HDR_DS])

    @property
    def seed(self) -> int | None:
        """Irregularity seed used (None without irregularities)."""
        irr = self.spec["irregularities"]
        return None if irr is None else int(irr["seed"])

    def __reduce_ex__(self, protocol: Any) -> Any:
        """Pickle as the config it was built from (seed included): unpickling builds the same
        track (a pure function of it); a track of unknown source pickles whole."""
        if self.source is None:
            return super().__reduce_ex__(protocol)
        return (build_track, (self.source,))

    @property
    def route(self) -> RouteSpec:
        """Speed limits of the track (routes.py): limits, route speed, per-section windows."""
        return self.spec["route"]

    def at(self, s: float) -> np.ndarray:
        """``track_at`` at one position; returns the N_OUT values (see ``OUT_NAMES``)."""
        out = np.empty(N_OUT)
        track_at(self.array, float(s), out)
        return out


def build_track(cfg: Mapping[str, Any] | str | os.PathLike, seed: int | None = None) -> Track:
    """Build a Track from a config mapping or a config name/path in ``configs/tracks``.

    ``seed`` overrides ``irregularities.seed`` (e.g. per episode). All values are validated
    before anything is generated.
    """
    raw = (load_yaml(cfg, folder="tracks", check=_check_track_file)
           if isinstance(cfg, str | os.PathLike) else dict(cfg))
    if isinstance(raw.get("generator"), Mapping):  # random route: the seed draws it too
        raw = expand_generator(raw, seed)
    if seed is not None and raw.get("irregularities") is not None:
        raw = {**raw, "irregularities": {**raw["irregularities"], "seed": seed}}
    spec = validate_track_config(raw)
    ds, s0 = spec["ds"], spec["s0"]
    design = sample_design(spec["sections"], ds, s0)
    n = design.s.size
    rails = np.zeros((8, n))
    comps = None
    irr = spec["irregularities"]
    if irr is not None:
        i0 = int(math.ceil((irr["start"] - s0) / ds - 1e-9))
        i1 = min(int(math.floor((irr["end"] - s0) / ds + 1e-9)), n - 1)
        m = i1 - i0 + 1
        comps = generate_irregularities(m, ds, irr["seed"], irr["sigma"], s0=s0 + i0 * ds,
                                        wavelength_band=irr["wavelength_band"])
        w, dw = taper_window(comps.s, irr["start"], irr["end"], irr["taper_length"])
        vals = {k: w * v for k, v in comps.values.items()}
        slopes = {k: w * comps.slopes[k] + dw * comps.values[k] for k in comps.values}
        rails[:, i0:i1 + 1] = np.vstack(components_to_rails(vals, slopes))
    for k in spec["kicks"]:
        y, dy = lateral_kick(design.s, k["position"], k["length"], k["amplitude"], k["shape"])
        rails[0] += y
        rails[1] += y
        rails[4] += dy
        rails[5] += dy
    arr = pack_track(s0, ds, rails, design.kappa, design.phi)
    return Track(name=spec["name"], spec=spec, design=design, rails=rails, array=arr,
                 irregularities=comps, source=raw)
