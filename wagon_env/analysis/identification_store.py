"""The results store of an identification study (``identify.csv``): its columns, and its
rows read back as numbers and flags. Shared by ``wagon-env identify`` (writes, resumes) and
the held-out stage (reads)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any


def columns(decl: Any) -> list[str]:
    """The identify.csv columns of a declaration: inputs, each statement's value, error and
    flag, the verdict and the key."""
    from wagon_env.analysis.identification import LINK_PARAMS

    cols = ["index", *LINK_PARAMS, "gauge", "vlin_empty_kmh", "vlin_mode", "vlin_mode_hz",
            "secant_n_per_m", "secant_38_n_per_m", "secant_62_n_per_m", "yaw_hz"]
    for s in decl.calibration:
        cols += [f"{s.id}_value", f"{s.id}_error", f"{s.id}_ok"]
    return [*cols, "consistent", "objective", "worst_error", "wall_s", "key"]


def parse_row(r: Mapping[str, str]) -> dict[str, Any]:
    """One identify.csv row (column -> text) as numbers and flags."""
    row: dict[str, Any] = {}
    for c, v in r.items():
        if c in ("vlin_mode", "key"):
            row[c] = v
        elif c.endswith("_ok") or c == "consistent":
            row[c] = v == "1"
        elif c == "index":
            row[c] = int(v)
        else:
            row[c] = float(v) if v else math.nan
    return row


def identify_store(path: Path, decl: Any) -> Any:
    """The results store of a study (``identify.csv``, ``wagon_env.store``): keyed by the
    point's inputs and the model sources, keeps every row of earlier runs, locked against
    concurrent writers; a table of other columns is refused, a damaged file moved aside."""
    from wagon_env.store import ResultsStore

    return ResultsStore(path, columns(decl), what="identification results")


def read_rows(store: Any, keys: Mapping[str, int]) -> dict[int, dict[str, Any]]:
    """Finished rows of the store whose key matches a point of this run (resume)."""
    out: dict[int, dict[str, Any]] = {}
    for key, r in store.rows().items():
        i = keys.get(key)
        if i is None:
            continue
        try:
            out[i] = parse_row(r)
        except ValueError:
            continue  # an unreadable row stays in the file; its point is scored again
    return out


def read_all(path: Path, decl: Any) -> list[dict[str, Any]]:
    """Every row of a study's identify.csv (numbers as floats, flags as bools); rows of
    another model version are kept and read too (the study is the committed result)."""
    if not path.exists():
        raise ValueError(f"{path}: no identify.csv; run wagon-env identify --out "
                         f"{path.parent} first")
    by_index = {}
    for r in identify_store(path, decl).rows().values():
        row = parse_row(r)
        by_index[row["index"]] = row  # the store keeps file order: the latest row wins
    return [by_index[i] for i in sorted(by_index)]
