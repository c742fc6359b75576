"""Configuration: YAML files under ``configs/``, merged and validated into plain dicts.

Config names are looked up in the folders of ``config_roots()``: the user's own folder named by
the environment variable ``WAGON_ENV_CONFIGS`` (laid out like ``configs/``: ``wagons/``,
``tracks/``, ``env/``, ...), then the configs shipped with the package (``CONFIG_ROOT``); a
path to a YAML file is read as it is.

A config file may name ``base: other_name`` to start from another file and override selected
keys (deep merge). The base is looked up beside the file first, then in the config roots'
folder of the same kind, so a config copied out of ``configs/`` still finds its base in the
package configs. Validation happens once, before any run starts: every numeric field with a
declared range is checked and a ``ValueError`` names the field, the value and the allowed
range.
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml

from wagon_env.resources import packaged_configs

#: environment variable naming a user's own config folder, searched before the package's
CONFIGS_ENV = "WAGON_ENV_CONFIGS"
#: the configs shipped with the package (``configs/`` of a checkout, ``wagon_env/configs`` of
#: a wheel install)
CONFIG_ROOT = packaged_configs()
_SUFFIXES = (".yaml", ".yml")


class ConfigError(ValueError):
    """Invalid configuration value (a ValueError naming field, value and allowed range)."""


def config_roots() -> list[Path]:
    """Folders searched for config names, first match wins: ``$WAGON_ENV_CONFIGS`` (if set;
    it must exist), then the package configs ``CONFIG_ROOT``."""
    roots = []
    user = os.environ.get(CONFIGS_ENV)
    if user:
        folder = Path(user).expanduser()
        if not folder.is_dir():
            raise ConfigError(f"{CONFIGS_ENV} = {user!r}: no such folder (it names your own "
                              "config folder, laid out like configs/: wagons/, tracks/, env/, "
                              "...; unset it to use the package configs)")
        roots.append(folder.resolve())
    if CONFIG_ROOT.resolve() not in roots:
        roots.append(CONFIG_ROOT.resolve())
    return roots


def _looks_like_path(p: Path) -> bool:
    return p.suffix in _SUFFIXES or len(p.parts) > 1


def _candidates(name: str, folders: list[Path]) -> list[Path]:
    return [d / f"{name}{suffix}" for d in folders for suffix in _SUFFIXES]


def _search_folders(folder: str) -> list[Path]:
    """``<root>/<folder>`` then ``<root>`` for each config root."""
    return [d for root in config_roots() for d in (root / folder, root)]


def _available(folder: str) -> list[str]:
    return sorted({f.stem for root in config_roots() for f in (root / folder).glob("*.y*ml")})


def config_path(name_or_path: str | os.PathLike, folder: str = "wagons") -> Path:
    """Resolve a config name (``kbps_laden``, searched in ``config_roots()``) or a path to a
    YAML file (``my/wagon.yaml``, read as it is)."""
    p = Path(name_or_path).expanduser()
    if _looks_like_path(p):
        if p.is_file():
            return p
        raise ConfigError(f"config file {str(name_or_path)!r} not found "
                          f"(resolved to {p.absolute()})")
    folders = _search_folders(folder)
    for cand in _candidates(p.name, folders):
        if cand.is_file():
            return cand
    raise ConfigError(f"config {str(name_or_path)!r} not found; looked in "
                      f"{', '.join(str(d) for d in folders)}; available in {folder}/: "
                      f"{_available(folder)}")


def _base_path(base: Any, path: Path, folder: str) -> Path:
    """The file a ``base:`` of ``path`` names: beside ``path`` first, then in the config
    roots (a file never is its own base, so a user config may extend the package config of
    the same name)."""
    if not isinstance(base, str) or not base.strip():
        raise ConfigError(f"{path}: base = {base!r} must be the name of a config "
                          f"(or a YAML path relative to {path.parent})")
    b = Path(base).expanduser()
    if _looks_like_path(b):
        cand = b if b.is_absolute() else path.parent / b
        if cand.is_file():
            return cand
        raise ConfigError(f"{path}: base = {base!r}: file {cand} not found")
    folders = [path.parent, *(d for d in _search_folders(folder) if d != path.parent)]
    for cand in _candidates(b.name, folders):
        if cand.is_file() and cand.resolve() != path.resolve():
            return cand
    raise ConfigError(f"{path}: base = {base!r} not found; looked in "
                      f"{', '.join(str(d) for d in folders)}; available in {folder}/: "
                      f"{_available(folder)}")


def deep_merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict[str, Any]:
    """Return ``base`` updated recursively with ``override`` (neither is modified)."""
    out = copy.deepcopy(dict(base))
    for key, value in override.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def load_yaml(name_or_path: str | os.PathLike, folder: str = "wagons",
              _chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """Load a YAML config, resolving its ``base:`` chain (see ``_base_path``)."""
    path = config_path(name_or_path, folder)
    if path.resolve() in _chain:
        loop = " -> ".join(str(p) for p in (*_chain, path.resolve()))
        raise ConfigError(f"{path}: base chain loops: {loop}")
    with open(path, encoding="utf-8") as fh:
        try:
            data = yaml.safe_load(fh) or {}
        except yaml.YAMLError as exc:
            raise ConfigError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: top level must be a mapping, got {type(data).__name__}")
    if "base" in data:
        base = _base_path(data.pop("base"), path, folder)
        data = deep_merge(load_yaml(base, folder, (*_chain, path.resolve())), data)
    return data


def get_path(cfg: Mapping[str, Any], dotted: str) -> Any:
    """Value at a dotted path (``carbody.mass_centre_height``); KeyError if absent."""
    node: Any = cfg
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            raise KeyError(dotted)
        node = node[part]
    return node


def set_path(cfg: dict[str, Any], dotted: str, value: Any) -> None:
    """Set a value at a dotted path, creating mappings on the way."""
    parts = dotted.split(".")
    node = cfg
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


def check_range(field: str, value: Any, lo: float | None = None, hi: float | None = None,
                unit: str = "", lo_open: bool = False) -> float:
    """Validate a number against [lo, hi]; raise ConfigError naming field, value and range."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{field} = {value!r} is not a number (allowed: "
                          f"{_range_text(lo, hi, unit, lo_open)})") from None
    bad = not math.isfinite(x) or (lo is not None and (x <= lo if lo_open else x < lo)) or (
        hi is not None and x > hi)
    if bad:
        raise ConfigError(f"{field} = {value!r} is outside the allowed range "
                          f"{_range_text(lo, hi, unit, lo_open)}")
    return x


def check_choice(field: str, value: Any, choices: list[str] | tuple[str, ...]) -> str:
    """Validate a string against a set of allowed values."""
    if value not in choices:
        raise ConfigError(f"{field} = {value!r} is not allowed; choose one of {list(choices)}")
    return value


def _range_text(lo: float | None, hi: float | None, unit: str, lo_open: bool) -> str:
    left = "(" if lo_open else "["
    a = "-inf" if lo is None else f"{lo:g}"
    b = "inf" if hi is None else f"{hi:g}"
    return f"{left}{a}, {b}]" + (f" {unit}" if unit else "")
