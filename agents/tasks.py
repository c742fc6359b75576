"""Units of work of the evaluation for an executor (``wagon_env.executor``): one episode,
one speed ramp or one route episode of one policy, each a frozen, picklable task.

Every study (``agents.evaluate``, ``robustness``, ``zones``, ``tradeoff``,
``passive_sweep``) lists its tasks and :func:`run_tasks` maps them over the executor:
``local`` (a process pool over every core, one numba thread per worker, the default of the
commands), ``ray`` or, without an executor, this process. A task is a pure function of its
fields (the env is made fresh from the preset, seeded, and the policy is rebuilt from its
spec), so any executor gives bit-identical results (``tests/test_eval_executor.py``).
Identical tasks of one call run once (a ramp that two studies need, the selected seed that
is also the reference). A task returns only its episode's metrics, never the per-step
records, so the results that travel back stay small.

Policies are cached per process (:func:`cached_policy`): a trained model or the LQR gain is
built once per worker, not once per episode; every policy keeps its per-episode state in
``predict``'s ``state``, so a cached policy carries nothing from one episode to the next.
"""

from __future__ import annotations

import functools
import json
import os
import pickle
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from tqdm import tqdm

from wagon_env.io import atomic_write, check_regular
from wagon_env.store import LOCK_TIMEOUT, lock_path, move_aside


@functools.lru_cache(maxsize=32)
def cached_policy(spec: str, control_period: float, normalize: bool) -> Any:
    """``agents.policy_specs.make_policy`` once per process and (spec, period, normalize)."""
    from agents.policy_specs import make_policy

    policy = make_policy(spec, control_period=control_period, normalize=normalize)
    if "torch" in sys.modules:  # a trained model: one thread (one-sample MLP inference)
        sys.modules["torch"].set_num_threads(1)
    return policy


def make_env(preset: str, env_kwargs_json: str, record: bool = False) -> Any:
    """The env of a task; ``record``: keep the simulator's 200 Hz outputs (the EN 14363
    band-limited acceleration, ``agents.comfort``; evaluation only)."""
    import gymnasium

    from wagon_env.envs import ENV_ID

    kwargs = json.loads(env_kwargs_json)
    if record:
        kwargs["record"] = True
    return gymnasium.make(ENV_ID, preset=preset, **kwargs)


@dataclass(frozen=True)
class EpisodeTask:
    """One fixed-seed episode (``agents.episodes.run_episode``) of ``policy`` on ``preset``
    with the reset ``options`` (JSON) and the env keyword arguments ``env_kwargs`` (JSON,
    the policy's needs included); returns its ``agents.metrics.episode_metrics`` plus
    ``return``, ``termination_reason`` and ``steps``."""

    policy: str
    preset: str
    options: str
    env_kwargs: str
    env_seed: int
    track_seed: int
    normalize: bool = True

    cost: ClassVar[float] = 1.0  # relative run time, for the submission order

    def run(self) -> dict[str, Any]:
        from agents.episodes import run_episode
        from agents.metrics import episode_metrics

        env = make_env(self.preset, self.env_kwargs, record=True)
        try:
            policy = cached_policy(self.policy, env.unwrapped.control_period, self.normalize)
            ep = run_episode(env, policy, self.env_seed,
                             {**json.loads(self.options), "track_seed": self.track_seed})
        finally:
            env.close()
        return {**episode_metrics(ep), "return": float(ep["rewards"].sum()),
                "termination_reason": ep["termination_reason"] or "",
                "steps": int(len(ep["rewards"]))}


@dataclass(frozen=True)
class RampTask:
    """One speed ramp with the controller in the loop (``wagon_env.analysis.controlled_ramp``)
    from ``v_start_kmh``; returns its ``speed`` [m/s], ``amplitude`` [m], ``stopped`` and
    ``critical_speed`` [m/s]."""

    policy: str
    preset: str
    options: str
    env_kwargs: str
    v_start_kmh: float
    v_stop_kmh: float
    step_kmh: float
    hold: float
    seed: int = 0
    normalize: bool = True

    cost: ClassVar[float] = 6.0

    def run(self) -> dict[str, Any]:
        from agents.model_layout import check_policy_env
        from wagon_env.analysis.controlled_ramp import controlled_ramp

        opts = {k: v for k, v in json.loads(self.options).items()
                if k not in ("track_seed", "speed")}
        period = _control_period(self.preset, self.env_kwargs)
        policy = cached_policy(self.policy, period, self.normalize)
        return controlled_ramp(policy, self.preset, opts, env_kwargs=json.loads(self.env_kwargs),
                              step_kmh=self.step_kmh, hold=self.hold,
                              v_start_kmh=self.v_start_kmh, v_stop_kmh=self.v_stop_kmh,
                              seed=self.seed, check=check_policy_env)


@dataclass(frozen=True)
class ZoneTask:
    """One route episode (``agents.episodes.run_zone_episode``) with the load case fixed;
    returns per zone of ``zones`` the episode's ``agents.metrics.zone_metrics`` plus the
    mean guiding force ``mean_guiding_force`` [N] and the T*gamma spread ``std_Tgamma``, and
    the ``termination_reason``."""

    policy: str
    preset: str
    load_case: str
    env_kwargs: str
    env_seed: int
    track_seed: int
    zones: tuple[str, ...]
    normalize: bool = True

    cost: ClassVar[float] = 8.0

    def run(self) -> dict[str, Any]:
        from agents.episodes import run_zone_episode
        from agents.metrics import zone_metrics

        env = make_env(self.preset, self.env_kwargs)
        try:
            policy = cached_policy(self.policy, env.unwrapped.control_period, self.normalize)
            ep = run_zone_episode(env, policy, self.env_seed,
                                  {"load_case": self.load_case, "track_seed": self.track_seed})
        finally:
            env.close()
        out: dict[str, Any] = {"termination_reason": ep["termination_reason"] or ""}
        for zone in self.zones:
            sel = np.asarray(ep["zone"]) == zone
            extra = ({"mean_guiding_force": float(np.mean(ep["guiding_force"][sel])),
                      "std_Tgamma": float(np.std(ep["wear_lead_outer"][sel]))} if sel.any()
                     else {"mean_guiding_force": float("nan"), "std_Tgamma": float("nan")})
            out[zone] = {**zone_metrics([ep], zone), **extra}
        return out


Task = EpisodeTask | RampTask | ZoneTask


@functools.lru_cache(maxsize=64)
def _control_period(preset: str, env_kwargs_json: str) -> float:
    from wagon_env.envs.presets import load_preset

    return float(load_preset(preset, json.loads(env_kwargs_json))["control_period"])


def run_task(task: Task) -> Any:
    """Module-level entry point an executor ships: ``task.run()``."""
    return task.run()


class TaskStore:
    """Finished task results of a run, appended to ``path`` as each one arrives (a failed or
    stopped run keeps them; ``resume`` reads them back and skips those tasks).

    Keyed by the task (its fields are its inputs) and the digest of its policy's files
    (``agents.policy_specs.policy_digest``: a shipped model replaced under the same name, a
    gate file edited, is a new key, so its stale results are never reused; records of an
    older store without digests are kept but not reused). Nothing is deleted: a run without
    ``resume`` recomputes its tasks but appends after the earlier records; writers take the
    file's lock (``filelock``), so concurrent runs into one store all keep their records; a
    file that is not wholly readable (a record cut short by a kill, a foreign or damaged file)
    is moved aside with a warning (``wagon_env.store.move_aside``) and its readable records
    are written back into a new file.
    """

    def __init__(self, path: str | Path | None, resume: bool = False) -> None:
        self.path = None if path is None else Path(path)
        self.done: dict[tuple[Task, str | None], Any] = {}
        self._digests: dict[str, str] = {}
        if self.path is None:
            return
        check_regular(self.path, field="task store")
        with self._lock():
            records = self._read()
        if resume:
            self.done.update(records)

    def _lock(self) -> Any:
        from filelock import FileLock

        assert self.path is not None
        self.path.parent.mkdir(parents=True, exist_ok=True)
        return FileLock(str(lock_path(self.path)), timeout=LOCK_TIMEOUT)

    def key(self, task: Task) -> tuple[Task, str]:
        """(task, digest of its policy's files), the digest computed once per policy."""
        if task.policy not in self._digests:
            from agents.policy_specs import policy_digest

            self._digests[task.policy] = policy_digest(task.policy)
        return task, self._digests[task.policy]

    def has(self, task: Task) -> bool:
        return self.key(task) in self.done

    def get(self, task: Task) -> Any:
        return self.done[self.key(task)]

    def _read(self) -> dict[tuple[Task, str | None], Any]:
        """Records of the file (call with the lock held); heals a partly readable file."""
        assert self.path is not None
        if not self.path.exists():
            return {}
        records: dict[tuple[Task, str | None], Any] = {}
        why = ""
        with open(self.path, "rb") as f:
            while True:
                try:
                    item = pickle.load(f)
                except EOFError:
                    if f.tell() < self.path.stat().st_size:
                        why = "ends in a record cut short"
                    break
                except Exception as exc:  # noqa: BLE001 - any unpickling failure
                    why = f"is not readable from byte {f.tell()} ({type(exc).__name__})"
                    break
                if not (isinstance(item, tuple) and len(item) in (2, 3)
                        and isinstance(item[0], EpisodeTask | RampTask | ZoneTask)):
                    why = "holds a record that is not a task result: a foreign file"
                    break
                digest = item[2] if len(item) == 3 else None  # None: written without one
                records[item[0], digest] = item[1]
        if why:
            move_aside(self.path, why, "task store",
                       f"its {len(records)} readable records are kept in a new file")
            data = b"".join(pickle.dumps((task, result) if digest is None else
                                         (task, result, digest))
                            for (task, digest), result in records.items())
            atomic_write(self.path, lambda fh: fh.write(data))
        return records

    def add(self, task: Task, result: Any) -> None:
        key = self.key(task)
        self.done[key] = result
        if self.path is not None:
            data = pickle.dumps((task, result, key[1]))
            with self._lock(), open(self.path, "ab") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())


def cpu_seconds() -> float:
    """CPU seconds of this process and its finished children (a local pool's workers count
    once the pool of a ``map`` has closed)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def run_tasks(tasks: Sequence[Task], executor: Any = None, *, desc: str = "tasks",
              progress: bool = False, store: TaskStore | None = None,
              log: Callable[[str], None] | None = None) -> list[Any]:
    """Results of ``tasks`` in their order; each distinct task runs once (on ``executor``,
    or in this process without one), the costliest first; results already in ``store``
    are reused and new ones added to it as they finish."""
    store = store if store is not None else TaskStore(None)
    unique = [t for t in dict.fromkeys(tasks) if not store.has(t)]
    unique.sort(key=lambda t: -t.cost)
    bar = tqdm(total=len(unique), desc=desc, unit="task", disable=not progress)
    t0, cpu0 = time.perf_counter(), cpu_seconds()

    def finished(i: int, result: Any) -> None:
        store.add(unique[i], result)
        bar.update(1)

    if unique:
        if executor is None:
            for i, task in enumerate(unique):
                finished(i, run_task(task))
        else:
            executor.map(run_task, unique, on_result=finished)
    bar.close()
    if log is not None:
        log(f"{desc}: {len(unique)} tasks run ({len(set(tasks)) - len(unique)} reused) in "
            f"{time.perf_counter() - t0:.0f} s wall, {cpu_seconds() - cpu0:.0f} CPU s")
    return [store.get(t) for t in tasks]
