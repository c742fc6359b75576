"""Atomic file output (temp file in the same folder, then rename) and the cache folder."""

from __future__ import annotations

import os
import tempfile
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import IO


def atomic_write(path: str | os.PathLike, writer: Callable[[IO[bytes]], None]) -> Path:
    """Call ``writer(fileobj)`` on a temp file beside ``path`` and rename it into place.

    A crash mid-write leaves any previous file at ``path`` untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, file_mode())  # mkstemp creates 0600; results and tables are shared
        with os.fdopen(fd, "wb") as fh:
            writer(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def atomic_write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write(path, lambda fh: fh.write(text.encode("utf-8")))


def atomic_savefig(fig, path: str | os.PathLike, **kwargs) -> Path:
    """Save a matplotlib figure atomically as PNG."""
    kwargs.setdefault("dpi", 120)
    return atomic_write(path, lambda fh: fig.savefig(fh, format="png", **kwargs))


def check_output(path: str | os.PathLike, folder: bool, field: str = "output") -> Path:
    """Fail at once (ValueError) if ``path`` cannot become an output file (``folder``
    False) or folder: a regular file on the way, a folder where a file belongs (or the
    reverse), or an existing folder that cannot be written. Creates nothing."""
    path = Path(path)
    if str(path) == "":
        raise ValueError(f"{field} is empty: give a file or folder")
    if path.exists():
        if folder and not path.is_dir():
            raise ValueError(f"{field} {path} is an existing file; give a folder")
        if not folder and path.is_dir():
            raise ValueError(f"{field} {path} is an existing folder; give a file name")
    probe = path if folder else path.parent
    for parent in (probe, *probe.parents):
        if parent.exists():
            if not parent.is_dir():
                raise ValueError(f"{field} {path}: {parent} is a regular file, not a folder")
            try:
                tempfile.TemporaryFile(dir=parent).close()
            except OSError as exc:
                raise ValueError(f"{field} {path}: cannot write in {parent} "
                                 f"({exc.strerror or exc})") from None
            break
    return path


def temp_pattern(path: str | os.PathLike) -> str:
    """Glob pattern of the temp files :func:`atomic_write` creates for ``path``."""
    return f".{Path(path).name}.*.tmp"


def file_mode() -> int:
    """Mode of a newly created file under the process umask (0644 with umask 022)."""
    try:  # Linux: read without changing it (os.umask would, briefly, for every thread)
        with open("/proc/self/status", encoding="ascii") as fh:
            mask = next(int(line.split()[1], 8) for line in fh if line.startswith("Umask:"))
    except (OSError, StopIteration, ValueError, IndexError):
        mask = os.umask(0o022)
        os.umask(mask)
    return 0o666 & ~mask


class CacheWarning(UserWarning):
    """A cache file or folder could not be used as it is (damaged, unwritable): healed."""


def cache_root() -> Path:
    """Configured cache folder: ``WAGON_ENV_CACHE`` or ``~/.cache/wagon_env`` (not created)."""
    root = os.environ.get("WAGON_ENV_CACHE")
    return Path(root) if root else Path.home() / ".cache" / "wagon_env"


_UNUSABLE: dict[str, str] = {}   # folder -> reason, each warned about once per process
_CHECKED: set[str] = set()      # folders found usable
_WARNED: set[str] = set()


def unusable_reason(folder: str | os.PathLike) -> str | None:
    """Why ``folder`` cannot hold cache files (cannot be created or written), else None.

    Probed by creating the folder and a temp file in it (permission bits alone do not tell,
    e.g. for root or on a read-only mount); remembered per process.
    """
    key = str(folder)
    if key in _UNUSABLE:
        return _UNUSABLE[key]
    if key in _CHECKED:
        return None
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError as exc:
        _UNUSABLE[key] = f"{type(exc).__name__}: {exc.strerror or exc}"
        return _UNUSABLE[key]
    _CHECKED.add(key)
    return None


def warn_unusable_cache(root: str | os.PathLike, numba_dir: str | None = None) -> None:
    """The one warning about an unusable cache folder (tables in memory, numba elsewhere)."""
    key = str(root)
    if key in _WARNED:
        return
    _WARNED.add(key)
    where = f"; numba compiles into {numba_dir}" if numba_dir else ""
    warnings.warn(f"cache folder {root} is not usable ({_UNUSABLE.get(key, 'not writable')}): "
                  f"contact tables are built in memory on every run (tens of seconds each)"
                  f"{where}. Set WAGON_ENV_CACHE to a writable folder to keep them.",
                  CacheWarning, stacklevel=3)


def cache_dir() -> Path | None:
    """Folder for generated tables, created if needed; None (after one warning) when it
    cannot be created or written (tables are then kept in memory only)."""
    root = cache_root()
    if unusable_reason(root) is not None:
        warn_unusable_cache(root)
        return None
    return root
