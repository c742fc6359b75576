"""Entry checks of the env API: actions and ``reset(options=...)``, before anything runs.

Errors are ``ValueError`` (``TypeError`` where the container itself has the wrong type)
naming the entry, the value and what is allowed. The ranges of the option values that
depend on the preset (load cases, tracks, the track with its disturbance) are checked by
``EpisodeFactory``; the types and the preset-free ranges here.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from wagon_env.config import ConfigError, check_int, check_range, did_you_mean, is_number
from wagon_env.envs.episode import PARAM_KEYS
from wagon_env.envs.layouts import N_ACTIONS, N_LATERAL_DAMPERS, N_YAW_DAMPERS
from wagon_env.envs.presets import DISTURBANCES, MIN_TRACK_FEATURE_START
from wagon_env.vehicle.params import check_speed

# option -> (lo, hi, unit) for numbers; names are strings (None: the wagon config's case)
_NUMBERS = {"mu": (0.05, 0.8, "-"),
            "disturbance_amplitude": (-0.03, 0.03, "m"),
            "disturbance_position": (MIN_TRACK_FEATURE_START, 1.0e4, "m"),
            "disturbance_length": (1.0, 500.0, "m")}
_NAMES = ("load_case", "suspension_longitudinal", "suspension_lateral", "contact_combination",
          "track")


def check_options(options: Any, extra: tuple[str, ...] = ()) -> dict[str, Any]:
    """Validate a ``reset(options=...)`` mapping; return a plain dict copy."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise TypeError(f"reset options must be a mapping (dict) or None, got "
                        f"{type(options).__name__} {options!r}")
    allowed = (*PARAM_KEYS, *extra)
    unknown = [key for key in options if key not in allowed]
    if unknown:
        raise ConfigError(f"reset options: unknown keys {unknown}"
                          f"{did_you_mean(unknown[0], allowed)}; allowed: {list(allowed)}")
    out = dict(options)
    for key, value in options.items():
        field = f"options.{key}"
        if key == "speed":
            out[key] = check_speed(value, field)
        elif key in _NUMBERS:
            lo, hi, unit = _NUMBERS[key]
            out[key] = check_range(field, value, lo, hi, unit)
        elif key in _NAMES:
            nullable = key not in ("load_case", "track")  # None keeps the wagon config's case
            if not ((isinstance(value, str) and value) or (value is None and nullable)):
                raise ValueError(f"{field} = {value!r} must be a config name (a string)"
                                 + (" or None" if nullable else ""))
        elif key == "track_seed":
            out[key] = None if value is None else check_int(field, value, 0)
        elif key == "disturbance_kind" and value not in DISTURBANCES:
            raise ValueError(f"{field} = {value!r} is not allowed; choose one of "
                             f"{list(DISTURBANCES)}")
    return out


def check_actions(action: Any, shape: tuple[int, ...], bounds: str, what: str = "action"
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Validate commands in [-1, 1] of ``shape``: numbers (no bool, string or object
    arrays), finite; outside [-1, 1] rejected with ``bounds == "raise"``, else left for the
    caller to clip. Returns a new float64 array and the per-row out-of-bounds flags."""
    raw = np.asarray(action) if not isinstance(action, str) else np.asarray(action, dtype=object)
    if raw.dtype.kind not in "iuf" or (raw.dtype == object and not all(
            is_number(v) for v in raw.ravel())):
        raise ValueError(f"{what} must be {int(np.prod(shape))} numbers in [-1, 1] (a float "
                         f"array of shape {shape}), got {action!r} (dtype {raw.dtype})")
    a = np.array(raw, dtype=np.float64)
    if a.shape != shape:
        raise ValueError(f"{what} must have shape {shape} ({N_ACTIONS} = {N_LATERAL_DAMPERS} "
                         f"lateral + {N_YAW_DAMPERS} yaw dampers per wagon), got shape "
                         f"{a.shape}: {action!r}")
    bad = ~np.isfinite(a)
    if bad.any():
        idx = tuple(int(i) for i in np.argwhere(bad)[0])
        raise ValueError(f"{what}{list(idx)} = {a[idx]} is not finite (NaN or inf); "
                         f"allowed: finite numbers in [-1, 1]")
    outside = (a < -1.0) | (a > 1.0)
    if outside.any() and bounds == "raise":
        idx = tuple(int(i) for i in np.argwhere(outside)[0])
        raise ValueError(f"{what}{list(idx)} = {a[idx]} is outside the action space [-1, 1] "
                         "(action_bounds: raise; 'clip' clips it)")
    return a, outside.any(axis=-1)
