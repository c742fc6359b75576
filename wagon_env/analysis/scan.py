"""Critical-speed maps: the thesis' ramp method (ch. 5) at every point of a parameter grid.

A grid is one or two config fields with a list of values each (``suspension_cases.longitudinal
= kx1..kx5``); every point runs the down-ramp of :mod:`wagon_env.analysis.limit_cycle` (for
an empty wagon also its 140 km/h twin, as the validation does,
:func:`wagon_env.analysis.validation.helpers.branch_twin`) and gives one row: critical speed, the
attractor kinds found, the amplitude and frequency ranges of the surviving oscillation and
the wall time. With a policy (:class:`PolicyRamp`: a spec naming it and a picklable callable
that builds it) the controlled ramp of the evaluation
(:func:`wagon_env.analysis.controlled_ramp.controlled_ramp`) is run instead, so passive and
active maps are made the same way; this module receives the policy and resolves no spec.
Rows are pure functions of their point: any executor gives the same numbers.
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import json
import math
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.analysis.limit_cycle import (
    KMH,
    ConvergenceCriterion,
    RampCase,
    RampResult,
    case_key,
    ramp_settings,
    run_ramp,
)
from wagon_env.analysis.validation.helpers import TWIN_VMAX_KMH, branch_twin
from wagon_env.store import ResultsStore
from wagon_env.units import KMH_PER_M_S

#: CSV columns after the grid fields
COLUMNS = ("critical_speed_kmh", "stable_to_top", "attractors", "ws_amp_min_mm",
           "ws_amp_max_mm", "freq_min_Hz", "freq_max_Hz", "ramps", "wall_time_s", "key")


@dataclass(frozen=True)
class Grid:
    """Scanned config fields and their values, in command-line order."""

    fields: tuple[str, ...]
    values: tuple[tuple[Any, ...], ...]

    def points(self) -> list[dict[str, Any]]:
        """Every combination (the last field varies fastest) as field -> value."""
        return [dict(zip(self.fields, combo)) for combo in itertools.product(*self.values)]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)


def parse_grid(items: Sequence[str]) -> Grid:
    """``["field=v1,v2", ...]`` -> :class:`Grid`; values read as YAML scalars."""
    from wagon_env.config import yaml_value

    if not items:
        raise ValueError("--grid: give at least one FIELD=V1,V2,... (e.g. "
                         "suspension_cases.lateral=ky1,ky3,ky5)")
    if len(items) > 2:
        raise ValueError(f"--grid given {len(items)} times: a map has one or two axes")
    fields, values = [], []
    for item in items:
        name, sep, rest = item.partition("=")
        name = name.strip()
        vals = [s.strip() for s in rest.split(",") if s.strip()]
        if not sep or not name or not vals:
            raise ValueError(f"--grid {item!r}: expected FIELD=V1,V2,...")
        if name in fields:
            raise ValueError(f"--grid field {name!r} given twice")
        parsed = tuple(yaml_value(v) for v in vals)
        if len(set(map(repr, parsed))) != len(parsed):
            raise ValueError(f"--grid {name}: repeated values in {vals}")
        fields.append(name)
        values.append(parsed)
    return Grid(tuple(fields), tuple(values))


@dataclass(frozen=True)
class PolicyRamp:
    """The controlled ramp (``controlled_ramp``) of one policy: ``policy`` the spec that
    names it (part of the row key), ``make`` a picklable callable that builds the policy
    (``predict`` convention) where the point runs."""

    policy: str
    make: Callable[[], Any]
    step_kmh: float = 10.0
    hold: float = 6.0  # s per speed
    #: ``check(policy, env)`` before the ramp runs (``controlled_ramp``'s ``check``)
    check: Callable[[Any, Any], None] | None = None


@dataclass(frozen=True)
class ScanTask:
    """One grid point: the ramps to run (passive) or the controlled ramp (``policy``)."""

    index: int
    point: Mapping[str, Any]
    config: str
    cases: tuple[RampCase, ...]
    policy: PolicyRamp | None = None
    vmax_kmh: float = 160.0
    vmin_kmh: float = 50.0
    overrides: Mapping[str, Any] = field(default_factory=dict)

    def key(self) -> str:
        """Hash of everything the row depends on (ramp keys include the model sources)."""
        parts = [case_key(c) for c in self.cases]
        if self.policy is not None:
            parts.append(json.dumps([self.policy.policy, self.policy.step_kmh, self.policy.hold,
                                     self.config, dict(self.overrides), self.vmax_kmh,
                                     self.vmin_kmh], sort_keys=True, default=str))
        return hashlib.sha256("|".join(parts).encode()).hexdigest()[:16]


def point_label(point: Mapping[str, Any]) -> str:
    """File-safe name of a grid point (``longitudinal-kx1_lateral-ky3``)."""
    return "_".join(f"{k.split('.')[-1]}-{v}" for k, v in point.items())


def wants_twin(config: str) -> bool:
    """The validation twins every empty down-ramp (carbody branch from 140 km/h)."""
    return "empty" in Path(str(config)).stem


def scan_tasks(config: str, grid: Grid, *, overrides: Mapping[str, Any] | None = None,
               vmax_kmh: float = 160.0, vmin_kmh: float = 50.0, step_kmh: float = 2.0,
               convergence: ConvergenceCriterion | None = None, track: str = "tangent_kick",
               twin: bool | None = None, policy: PolicyRamp | None = None) -> list[ScanTask]:
    """The tasks of a scan, one per grid point (``twin`` None: as the validation does)."""
    crit = convergence or ConvergenceCriterion()
    twin = wants_twin(config) if twin is None else twin
    tasks = []
    for i, point in enumerate(grid.points()):
        over = {**dict(overrides or {}), **point}
        label = point_label(point)
        cases: list[RampCase] = []
        if policy is None:
            s = ramp_settings("down", vmin_kmh, vmax_kmh, step_kmh, convergence=crit)
            name = f"{label}_down"
            cases.append(RampCase(name, config, over, "down", track, s))
            if twin and vmax_kmh > TWIN_VMAX_KMH > vmin_kmh:
                s2 = ramp_settings("down", vmin_kmh, TWIN_VMAX_KMH, step_kmh, convergence=crit)
                cases.append(RampCase(branch_twin(name), config, over, "down", track, s2))
        tasks.append(ScanTask(i, dict(point), config, tuple(cases), policy, vmax_kmh,
                              vmin_kmh, over))
    return tasks


def _span(values: Any) -> tuple[float, float]:
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    return (float(x.min()), float(x.max())) if x.size else (math.nan, math.nan)


def summarise(results: Sequence[RampResult]) -> dict[str, Any]:
    """Row values of a passive point: the lowest critical speed over the ramp and its twin,
    the attractor kinds found and the ranges over the surviving points."""
    vcs = [r.critical_speed for r in results if math.isfinite(r.critical_speed)]
    alive = [(r, np.array([a not in ("none", "failed") for a in r.attractor], dtype=bool))
             for r in results]
    kinds = sorted({a for r in results for a in r.attractor} - {"none"})
    amp = np.concatenate([r.ws_amp[m] for r, m in alive]) if alive else np.zeros(0)
    freq = np.concatenate([r.freq[m] for r, m in alive]) if alive else np.zeros(0)
    failures = [f"{r.name}: {r.failure}" for r in results if r.failure]
    return {"critical_speed": min(vcs) if vcs else math.nan, "attractors": kinds,
            "ws_amp": _span(amp), "freq": _span(freq), "failure": "; ".join(failures)}


def run_point(task: ScanTask) -> dict[str, Any]:
    """Run one grid point (a module-level function, so any executor can ship it)."""
    t0 = time.perf_counter()
    if task.policy is None:
        summary = summarise([run_ramp(c) for c in task.cases])
        n_ramps = len(task.cases)
    else:
        summary = _policy_point(task)
        n_ramps = 1
    return {"index": task.index, "point": dict(task.point), **summary, "ramps": n_ramps,
            "wall_time": time.perf_counter() - t0, "key": task.key(),
            "vmax_kmh": task.vmax_kmh}


#: config fields that the env sets through reset options (not wagon overrides)
_RESET_OPTIONS = {"suspension_cases.longitudinal": "suspension_longitudinal",
                  "suspension_cases.lateral": "suspension_lateral",
                  "contact.combination": "contact_combination"}


def _policy_point(task: ScanTask) -> dict[str, Any]:
    """Controlled ramp of the evaluation at this point, with the task's policy."""
    from wagon_env.analysis.controlled_ramp import SURVIVAL_AMPLITUDE, controlled_ramp
    from wagon_env.envs.presets import LOAD_PRESETS

    p = task.policy
    assert p is not None
    load = "empty" if wants_twin(task.config) else "laden"
    options = {_RESET_OPTIONS[k]: v for k, v in task.overrides.items() if k in _RESET_OPTIONS}
    wagon = {k: v for k, v in task.overrides.items() if k not in _RESET_OPTIONS}
    env_kwargs = {"wagon_overrides": wagon} if wagon else {}
    res = controlled_ramp(p.make(), LOAD_PRESETS[load], options,
                         env_kwargs=env_kwargs, step_kmh=p.step_kmh, hold=p.hold,
                         v_start_kmh=task.vmax_kmh, v_stop_kmh=task.vmin_kmh, check=p.check)
    amp = np.asarray(res["amplitude"], dtype=float)
    alive = amp > SURVIVAL_AMPLITUDE
    stopped = sorted({s for s in res["stopped"] if s})
    return {"critical_speed": float(res["critical_speed"]),
            "attractors": ["survives"] if alive.any() else [],
            "ws_amp": _span(amp[alive & np.isfinite(amp)]), "freq": (math.nan, math.nan),
            "failure": "; ".join(stopped)}


# --------------------------------------------------------------------------- CSV
def _fmt(x: float, scale: float = 1.0) -> str:
    return "" if not math.isfinite(x) else f"{x * scale:.6g}"


def csv_columns(grid: Grid) -> tuple[str, ...]:
    """Columns of scan.csv: the grid fields, :data:`COLUMNS` and ``failure``."""
    return (*grid.fields, *COLUMNS, "failure")


def row_cells(grid: Grid, r: Mapping[str, Any]) -> list[Any]:
    """One scan.csv line of a finished point (km/h, mm, Hz, s)."""
    vc = float(r["critical_speed"])
    return [*(r["point"][f] for f in grid.fields), _fmt(vc, KMH_PER_M_S),
            int(not math.isfinite(vc)), "+".join(r["attractors"]) or "none",
            _fmt(r["ws_amp"][0], 1e3), _fmt(r["ws_amp"][1], 1e3), _fmt(r["freq"][0]),
            _fmt(r["freq"][1]), r["ramps"], f"{r['wall_time']:.2f}", r["key"],
            r.get("failure", "")]


def csv_text(grid: Grid, rows: Mapping[int, Mapping[str, Any]]) -> str:
    """scan.csv of these rows only: one line per finished point in grid order."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(csv_columns(grid))
    w.writerows(row_cells(grid, rows[i]) for i in sorted(rows))
    return buf.getvalue()


def _num(text: str, scale: float = 1.0) -> float:
    return float(text) / scale if text else math.nan


def scan_store(path: str | os.PathLike, grid: Grid) -> ResultsStore:
    """The results store of a scan (``scan.csv``): keyed by the point's inputs, keeps the
    rows of every earlier run (other values of the same fields included); a scan.csv over
    other fields is refused, a damaged one moved aside (:mod:`wagon_env.store`)."""
    return ResultsStore(path, csv_columns(grid), what="scan results")


def read_csv(path: Path, grid: Grid, tasks: Sequence[ScanTask]) -> dict[int, dict[str, Any]]:
    """Finished rows of the store at ``path`` whose key matches a task (resume); the other
    rows stay in the file."""
    by_key = {t.key(): t for t in tasks}
    out: dict[int, dict[str, Any]] = {}
    for key, r in scan_store(path, grid).rows().items():
        t = by_key.get(key)
        if t is None:
            continue
        try:
            out[t.index] = {
                "index": t.index, "point": dict(t.point),
                "critical_speed": _num(r["critical_speed_kmh"], KMH_PER_M_S),
                "attractors": [a for a in r["attractors"].split("+") if a != "none"],
                "ws_amp": (_num(r["ws_amp_min_mm"], 1e3), _num(r["ws_amp_max_mm"], 1e3)),
                "freq": (_num(r["freq_min_Hz"]), _num(r["freq_max_Hz"])),
                "ramps": int(r["ramps"]), "wall_time": float(r["wall_time_s"]),
                "key": key, "failure": r.get("failure", ""), "vmax_kmh": t.vmax_kmh}
        except ValueError:
            continue  # an unreadable row is kept in the file and its point run again
    return out


def write_csv(path: Path, grid: Grid, rows: Mapping[int, Mapping[str, Any]]) -> Path:
    """Add ``rows`` to the store at ``path`` (earlier rows kept, same keys replaced)."""
    store = scan_store(path, grid)
    return store.add(dict(zip(store.columns, row_cells(grid, rows[i]))) for i in sorted(rows))


# --------------------------------------------------------------------------- plots
def plot_scan(grid: Grid, rows: Mapping[int, Mapping[str, Any]], path: str | os.PathLike,
              title: str = "", vmax_kmh: float = 160.0) -> None:
    """Heat map (2-D grid) or line plot (1-D) of the critical speed [km/h]; points with no
    surviving oscillation down from the top of the ramp are marked (stable to vmax)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from wagon_env.io import atomic_savefig

    vc = np.full(grid.shape, np.nan)
    done = np.zeros(grid.shape, dtype=bool)
    for i, r in rows.items():
        idx = np.unravel_index(i, grid.shape)
        vc[idx] = float(r["critical_speed"]) * KMH_PER_M_S
        done[idx] = True
    stable = done & ~np.isfinite(vc)
    labels = [[str(v) for v in vals] for vals in grid.values]
    if len(grid.fields) == 1:
        fig, ax = plt.subplots(figsize=(7, 4))
        x = np.arange(grid.shape[0])
        ax.plot(x, vc, "o-", label="critical speed")
        if stable.any():
            ax.plot(x[stable], np.full(stable.sum(), vmax_kmh), "^", color="tab:green",
                    markersize=10, label=f"stable up to {vmax_kmh:g} km/h (ramp top)")
        ax.set_xticks(x, labels[0])
        ax.set_xlabel(grid.fields[0])
        ax.set_ylabel("non-linear critical speed [km/h]")
        ax.grid(alpha=0.3)
        ax.legend()
    else:
        fig, ax = plt.subplots(figsize=(7, 5.5))
        # stable or not run: light grey, hatched below
        cmap = plt.get_cmap("viridis").with_extremes(bad="0.92")
        im = ax.imshow(np.ma.masked_invalid(vc.T), origin="lower", cmap=cmap, aspect="auto")
        fig.colorbar(im, ax=ax, label="non-linear critical speed [km/h]")
        for (a, b), v in np.ndenumerate(vc):
            if stable[a, b]:
                text = f"stable\nto {vmax_kmh:g}"
            elif not done[a, b]:
                text = "not run"
            else:
                text = f"{v:.0f}"
            dark = math.isfinite(v) and v < np.nanmean(vc)  # viridis: low values are dark
            ax.text(a, b, text, ha="center", va="center", fontsize=8,
                    color="w" if dark else "k")
            if stable[a, b] or not done[a, b]:
                ax.add_patch(plt.Rectangle((a - 0.5, b - 0.5), 1, 1, fill=False,
                                           hatch="//" if stable[a, b] else "..",
                                           edgecolor="0.5", linewidth=0))
        ax.set_xticks(range(grid.shape[0]), labels[0])
        ax.set_yticks(range(grid.shape[1]), labels[1])
        if stable.any():
            fig.text(0.01, 0.01, f"hatched: no oscillation survives anywhere on the ramp "
                     f"(stable up to its top, {vmax_kmh:g} km/h)", fontsize=8)
        ax.set_xlabel(grid.fields[0])
        ax.set_ylabel(grid.fields[1])
    ax.set_title(title or "critical-speed map (speed ramp, thesis ch. 5)", fontsize=10)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=120)
    plt.close(fig)


def contact_jobs(tasks: Sequence[Any]) -> list[tuple[str, dict[str, Any]]]:
    """Distinct (config, overrides) pairs whose tables and kernels a scan needs (of scan
    tasks or ramp cases: anything with ``config`` and ``overrides``)."""
    seen: dict[str, tuple[str, dict[str, Any]]] = {}
    for t in tasks:
        k = json.dumps([t.config, dict(t.overrides)], sort_keys=True, default=str)
        seen.setdefault(k, (t.config, dict(t.overrides)))
    return list(seen.values())


__all__ = ["Grid", "KMH", "PolicyRamp", "ScanTask", "contact_jobs", "csv_columns", "csv_text",
           "parse_grid", "plot_scan", "read_csv", "row_cells", "run_point", "scan_store",
           "scan_tasks", "summarise", "write_csv"]
