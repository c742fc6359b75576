"""Declarations of the step ``info`` of the damping env: the keys each producer writes.

An :class:`InfoProducer` names its keys (unit, meaning) and, when it writes float figures
from the step's output sample, its njit fill function ``fill(row, x, P, track, out)`` (one
wagon: output row, state, parameters, packed track; ``out`` its entries of the ``info``
row). The registry ``envs/fused.py::INFO_PRODUCERS`` lists them in the order of the
``info`` dict; the float row (``fused.INFO_NAMES``), the compiled fill loop
(``fused.fill_info``), the keys of the single and the vector env and the ``info`` table of
docs/model/env.md (:func:`info_table`, tested) derive from it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

#: ``fill(row, x, P, track, out)``: one wagon's figures into ``out`` (len(keys))
InfoFill = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray], None]


@dataclass(frozen=True)
class InfoKey:
    """One key of ``info``: its unit and meaning."""

    name: str
    unit: str
    description: str


@dataclass(frozen=True)
class InfoProducer:
    """Keys of ``info`` written by one piece of code (``where``); ``fill`` the njit fill
    function of its float figures (None: written by the step or the env itself); ``text``:
    its values are not floats (not in the float row)."""

    name: str
    keys: tuple[InfoKey, ...]
    fill: InfoFill | None
    where: str
    text: bool = False

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(k.name for k in self.keys)


def info_table(producers: Sequence[InfoProducer]) -> str:
    """Markdown table of every ``info`` key of a step (docs/model/env.md holds a copy)."""
    lines = ["| key | unit | meaning | written by |", "|---|---|---|---|"]
    for prod in producers:
        for k in prod.keys:
            lines.append(f"| `{k.name}` | {k.unit} | {k.description} | `{prod.where}` |")
    return "\n".join(lines)
