"""``wagon-env identify``: identify the link suspension on the declared calibration set.

    wagon-env identify --out runs/identify [--declaration configs/identification/calibration.yaml]
        [--points N] [--chunk 32] [--executor local|ray] [--workers 2] [--fresh]

Samples the declared parameter space (scrambled Sobol, seed fixed in the declaration),
scores every point on the calibration statements (``analysis.identification``) and writes,
in ``--out``:

* ``identify.csv``: one row per point (parameters, each statement's value, normalised error
  and in-band flag, consistency, the rule's objective, a key of the inputs and the model
  sources), a results store (``wagon_env.store``: locked, written atomically after every
  finished chunk, every row kept), so an interrupted study resumes;
* ``identify.json``: the consistent set, the chosen point and the rule that chose it;
* ``identify_vlin.png`` (v_lin over the k1 plane per gauge), ``identify_pairs.png`` (pair
  plot of the sampled parameters, consistent points marked), ``identify_errors.png``
  (normalised error of each statement against its deciding parameter).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from wagon_env.analysis.identification_store import columns as _columns
from wagon_env.analysis.identification_store import identify_store, read_all, read_rows
from wagon_env.executor import add_executor_arguments, executor_from_args


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--declaration", default=None,
                        help="the committed calibration declaration (default: configs/"
                             "identification/calibration.yaml)")
    parser.add_argument("--out", default="runs/identify", help="output folder")
    parser.add_argument("--points", type=int, default=None,
                        help="score only the first N points of the declared sample")
    parser.add_argument("--chunk", type=int, default=32,
                        help="points per task (one linearised model per task)")
    parser.add_argument("--fresh", action="store_true",
                        help="ignore finished rows in --out/identify.csv")
    parser.add_argument("--heldout", action="store_true",
                        help="held-out stage: read the finished identify.csv (no scoring) and "
                             "run the thesis' ramps at the chosen point, a spread sample of "
                             "the consistent set and today's default")
    parser.add_argument("--spread", type=int, default=None,
                        help="points of the consistent set with ramps (--heldout; the "
                             "chosen point is one of them; default: the refinement "
                             "declaration's heldout_points, else 5)")
    parser.add_argument("--refine", action="store_true",
                        help="refinement stage: keep the finished first sample of --out/"
                             "identify.csv as it is and score the second Sobol sample of "
                             "--refinement (a box around the near-consistent points); the "
                             "declared rule then runs over both samples")
    parser.add_argument("--refinement", default=None,
                        help="the committed refinement declaration (default: configs/"
                             "identification/refinement.yaml)")
    parser.add_argument("--no-progress", action="store_true")
    add_executor_arguments(parser)


def _cell(v: Any) -> str:
    if isinstance(v, bool):
        return str(int(v))
    if isinstance(v, float):
        return "inf" if v == math.inf else ("" if not math.isfinite(v) else f"{v:.8g}")
    return str(v)


def run(args: argparse.Namespace) -> int:
    if args.heldout:
        from wagon_env.analysis.identification_heldout import run_heldout

        return run_heldout(args)
    from tqdm import tqdm

    from wagon_env.analysis import identification as ident
    from wagon_env.analysis.identification_plots import plot_all
    from wagon_env.analysis.limit_cycle import model_fingerprint
    from wagon_env.contact.model import load_contact_model
    from wagon_env.io import atomic_write_text

    decl = ident.load_declaration(args.declaration)
    if args.chunk < 1:
        raise ValueError(f"--chunk = {args.chunk}: must be >= 1")
    points = ident.sample_points(decl)
    if args.points is not None:
        if not 1 <= args.points <= len(points):
            raise ValueError(f"--points = {args.points}: must be 1..{len(points)}")
        points = points[:args.points]
    out = Path(args.out)
    base: dict[int, dict[str, Any]] = {}
    refinement: dict[str, Any] = {}
    if args.refine:
        base, points, refinement = _refinement(args, decl, out, points)
    amplitude = decl.statement("secant_stiffness").amplitude or 0.0045
    for g in sorted({p["gauge"] for p in points}):  # tables built (or found) before the pool
        load_contact_model(ident.contact_for_gauge(g), progress=False)
    fp = model_fingerprint()
    keys = {ident.point_key(p, fp): i for i, p in enumerate(points)}
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "identify.csv"
    columns = _columns(decl)
    store = identify_store(csv_path, decl)
    rows = {} if args.fresh else read_rows(store, keys)
    rows.update(base)  # the first sample, as committed (--refine)
    todo: dict[float, list[tuple[int, dict[str, float]]]] = {}
    for i, p in enumerate(points):
        if i not in rows:
            todo.setdefault(p["gauge"], []).append((i, p))
    tasks = [ident.ScoreTask(g, tuple(items[k:k + args.chunk]), amplitude)
             for g, items in sorted(todo.items()) for k in range(0, len(items), args.chunk)]
    bar = tqdm(total=len(points), initial=len(rows), unit="point", desc="identify",
               disable=args.no_progress)
    t0 = time.perf_counter()

    def finished(_: int, result: list[dict[str, Any]]) -> None:
        new = []
        for r in result:
            s = ident.scored(r, decl)
            s["key"] = ident.point_key(points[r["index"]], fp)
            rows[r["index"]] = s
            new.append({c: _cell(s.get(c, "")) for c in columns})
        store.add(new)
        bar.set_postfix_str(f"consistent {sum(r['consistent'] for r in rows.values())}")
        bar.update(len(result))

    with executor_from_args(args) as executor:
        try:
            executor.map(ident.score_task, tasks, on_result=finished)
        finally:
            bar.close()
    wall = time.perf_counter() - t0
    done = [rows[i] for i in sorted(rows)]
    choice = ident.choose(done, decl)
    summary = {
        "declaration": str(decl.path), "points": len(done), "rule": decl.rule,
        "consistent": list(choice.consistent), "chosen": choice.chosen,
        "chosen_point": _point(rows[choice.chosen]) if choice.chosen is not None else None,
        "closest_miss": choice.closest, "closest_point": _point(rows[choice.closest]),
        "spread_sample": ident.spread_sample([rows[i] for i in choice.consistent]),
        "wall_s_this_run": round(wall, 1), "executor": args.executor,
        "workers": args.workers, **refinement,
    }
    atomic_write_text(out / "identify.json", json.dumps(summary, indent=2, default=float))
    figs = plot_all(done, decl, choice, out)
    print(f"{len(done)} points scored ({wall:.0f} s this run, executor {args.executor}); "
          f"consistent: {len(choice.consistent)}; chosen: {choice.chosen}; wrote {csv_path}, "
          f"{out / 'identify.json'}, " + ", ".join(str(f) for f in figs))
    return 0


def _refinement(args: argparse.Namespace, decl: Any, out: Path, points: list[dict[str, float]]
                ) -> tuple[dict[int, dict[str, Any]], list[dict[str, float]], dict[str, Any]]:
    """(rows of the finished first sample, first + refinement points, summary entries)."""
    from wagon_env.analysis import identification as ident

    ref = ident.load_refinement(args.refinement)
    if args.points is not None:
        raise ValueError("--points and --refine: the refinement needs the whole first sample")
    first = read_all(out / "identify.csv", decl)
    base = {int(r["index"]): r for r in first if int(r["index"]) < decl.points}
    missing = decl.points - len(base)
    if missing:
        raise ValueError(f"{out / 'identify.csv'}: {missing} of the {decl.points} points of "
                         f"the first sample are not scored; run wagon-env identify --out "
                         f"{out} first")
    ranges, gauges, near = ident.refinement_box(list(base.values()), decl, ref)
    extra = ident.sobol_points(ranges, gauges, ref.points, ref.seed)
    summary = {"refinement": str(ref.path), "first_sample": decl.points,
               "refinement_points": ref.points, "near_consistent": near,
               "refinement_box": {r.name: [r.low, r.high] for r in ranges},
               "refinement_gauges": list(gauges)}
    return base, [*points, *extra], summary


def _point(row: Mapping[str, Any]) -> dict[str, Any]:
    from wagon_env.analysis.identification import LINK_PARAMS

    keep = [*LINK_PARAMS, "gauge", "vlin_empty_kmh", "vlin_mode", "secant_n_per_m", "yaw_hz",
            "objective", "worst_error"]
    return {k: row[k] for k in keep}
