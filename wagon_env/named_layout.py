"""Named layouts of flat arrays: one declaration per block, every index taken from it by name.

Every flat array of the model (parameters ``P``, friction memory, state ``x``, output rows,
kernel scratch, per-wagon work rows, the horizontal suspension's blocks, the env's
observations and actions) is declared as a :class:`NamedLayout`: a sequence of
:class:`Block` s laid out one after another. A block has a name, a count, a unit, optionally
a reference magnitude and the names of its entries (default ``<block>_<k>`` for a block of
several entries, ``<block>`` otherwise). Sizes, offsets and entry names come from the
declaration: ``layout.start("name")``, ``layout.slice("name")``, ``layout.index("name")``,
``layout.size``, ``layout.names``.

The numba kernels take their integer offsets from module-level ints bound by name, e.g.
``X_FOO = STATE.start("foo")``: numba freezes module-level ints as compile-time constants, so
a named offset costs nothing. A layout nested in another (one wheelset's degrees of freedom
inside the state) is declared once and placed with :func:`record_block`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

Span = tuple[int, int]


@dataclass(frozen=True)
class Block:
    """``count`` consecutive entries of one signal."""

    name: str
    count: int = 1
    unit: str = "-"
    #: reference magnitude(s) [unit]: one value, one per entry, or None (none fixed)
    scale: float | tuple[float, ...] | None = None
    description: str = ""
    entries: tuple[str, ...] = ()  # explicit entry names (default: name_k)

    def entry_names(self) -> tuple[str, ...]:
        if self.entries:
            return self.entries
        return (self.name,) if self.count == 1 else tuple(f"{self.name}_{k}"
                                                          for k in range(self.count))


class NamedLayout:
    """Blocks laid out one after another; ``slice(name)``, ``index(name)`` by block name."""

    def __init__(self, blocks: Sequence[Block]) -> None:
        self.blocks = tuple(blocks)
        self._slices: dict[str, slice] = {}
        i = 0
        for b in self.blocks:
            if b.name in self._slices:
                raise ValueError(f"layout block {b.name!r} declared twice")
            if b.count <= 0:
                raise ValueError(f"layout block {b.name!r}: count {b.count} must be > 0")
            if b.entries and len(b.entries) != b.count:
                raise ValueError(f"layout block {b.name!r}: {len(b.entries)} names for "
                                 f"{b.count} entries")
            self._slices[b.name] = slice(i, i + b.count)
            i += b.count
        self.size = i
        self.names: tuple[str, ...] = tuple(n for b in self.blocks for n in b.entry_names())

    def __len__(self) -> int:
        return self.size

    def slice(self, name: str) -> slice:
        """Slice of block ``name``."""
        try:
            return self._slices[name]
        except KeyError:
            raise KeyError(f"no block {name!r}; blocks: {list(self._slices)}") from None

    def start(self, name: str) -> int:
        """First index of block ``name``."""
        return self.slice(name).start

    def count(self, name: str) -> int:
        """Number of entries of block ``name``."""
        s = self.slice(name)
        return s.stop - s.start

    def index(self, name: str) -> int:
        """Index of the single-entry block ``name``."""
        s = self.slice(name)
        if s.stop - s.start != 1:
            raise KeyError(f"block {name!r} has {s.stop - s.start} entries: use slice()")
        return s.start

    def spans(self) -> dict[str, Span]:
        """Block name -> ``(start, stop)``, in order (plain ints, for numba-side tuples)."""
        return {n: (s.start, s.stop) for n, s in self._slices.items()}

    def structure(self) -> dict[str, int]:
        """Block name -> number of entries, in order (Gymnasium's ``observation_structure``)."""
        return {b.name: b.count for b in self.blocks}

    def units(self) -> tuple[str, ...]:
        """Unit of every entry."""
        return tuple(b.unit for b in self.blocks for _ in range(b.count))

    def scales(self, blocks: Sequence[str]) -> np.ndarray:
        """Reference magnitudes of the entries of ``blocks`` (fixed scales only), in order."""
        out = []
        for name in blocks:
            b = self.blocks[list(self._slices).index(name)]
            if b.scale is None:
                raise ValueError(f"block {name!r} has no fixed scale")
            out += list(b.scale) if isinstance(b.scale, tuple) else [b.scale] * b.count
        return np.array(out, dtype=np.float64)


def record_block(name: str, record: NamedLayout, n: int | None = None, unit: str = "SI",
                 description: str = "") -> Block:
    """A block holding ``record`` once (``n`` None: entries ``<name>.<entry>``) or ``n``
    times one after another (entries ``<name><k>.<entry>``)."""
    if n is None:
        entries = tuple(f"{name}.{e}" for e in record.names)
    else:
        entries = tuple(f"{name}{k}.{e}" for k in range(n) for e in record.names)
    return Block(name, len(entries), unit, description=description, entries=entries)
