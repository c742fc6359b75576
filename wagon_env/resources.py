"""Files installed with the packages, found with ``importlib.resources``.

* ``data_dir()``: the reference data read at run time (``wagon_env/data``: Kalker table,
  UIC 519 profiles, EN 15302 Annex E; sources in its README).
* ``packaged_configs()``: the configs shipped with the package. The top-level ``configs/`` of
  the repository is mapped into the wheel as ``wagon_env/configs`` (pyproject.toml
  ``package-dir``); a source checkout or an editable install has it beside the package.
* ``package_dir(name)``: the installed folder of a package (``agents`` holds the reference
  policy in ``agents/reference``).

Nothing here looks at the current directory or at folders beside a clone.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path


def package_dir(package: str) -> Path:
    """The folder an installed package lives in (resolved); it must be a real folder on disk."""
    root = files(package)
    path = Path(str(root)).resolve()
    if not path.is_dir():
        raise RuntimeError(f"package {package!r} is not installed as a folder on disk ({root}); "
                           "install it from a wheel or a source checkout, not a zip")
    return path


def data_dir() -> Path:
    """``wagon_env/data``: the reference data shipped with the package."""
    return package_dir("wagon_env") / "data"


def packaged_configs() -> Path:
    """The package's own configs: ``wagon_env/configs`` in a wheel install, else the
    ``configs/`` folder beside the package (source checkout, editable install)."""
    pkg = package_dir("wagon_env")
    inside = pkg / "configs"
    return inside if inside.is_dir() else pkg.parent / "configs"
