"""Where independent tasks run: a local process pool or a Ray cluster, same results on either.

An executor maps a module-level function over picklable items and returns the results in
the order of the items; ``on_result(index, result)`` is called as each one finishes (for
progress bars and incremental writes). With ``on_progress(index, value)`` the function is
called as ``fn(item, report)`` and every ``report(value)`` inside a task reaches the driver
(for progress within long tasks, e.g. the speeds of a ramp). Every worker runs numba single-threaded
(``NUMBA_NUM_THREADS=1``), so a pool of N workers uses N cores and a task's floating-point
result does not depend on where it ran.

>>> ex = make_executor("local", workers=4)          # or make_executor("ray", address="auto")
>>> squares = ex.map(pow2, [1, 2, 3])                # doctest: +SKIP
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import os
import signal
from collections.abc import Callable, Sequence
from typing import Any, Self

#: environment every worker runs with (set before numba is imported there)
#: a worker is one core: one numba thread, one OpenMP thread (torch's intra-op threads for a
#: policy's forward pass: two workers with torch's default of one thread per core each
#: oversubscribe the cores; a scoring run here went 3x slower beside another)
WORKER_ENV = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
EXECUTORS = ("local", "ray")
RAY_INSTALL = ("--executor ray needs the optional Ray extra: pip install -e \".[ray]\" "
               "(or pip install 'ray[default]')")

OnResult = Callable[[int, Any], None]
OnProgress = Callable[[int, Any], None]


class Executor:
    """Maps ``fn`` over ``items``; results in item order. A context manager:
    ``with executor_from_args(args) as executor:`` shuts it down on leaving the block."""

    name: str

    def map(self, fn: Callable[..., Any], items: Sequence[Any],
            on_result: OnResult | None = None,
            on_progress: OnProgress | None = None) -> list[Any]:
        raise NotImplementedError

    def shutdown(self) -> None:
        """Release what the executor holds (nothing by default)."""

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.shutdown()


def _collect(pending: Any, index: dict[Any, int], wait_some: Callable[[Any], tuple[Any, Any]],
             get: Callable[[Any], Any], drain: Callable[[], None], out: list[Any],
             on_result: OnResult | None) -> None:
    """Store each finished task's result at its item index (ascending within a batch of
    finished ones) and call ``on_result``; ``wait_some(pending)`` -> (done, still pending)
    blocks until at least one is done (or a progress poll times out), ``drain`` passes the
    progress reports on after every wait and at the end."""
    while pending:
        done, pending = wait_some(pending)
        drain()
        for ref in sorted(done, key=index.__getitem__):
            i = index[ref]
            out[i] = get(ref)
            if on_result is not None:
                on_result(i, out[i])
    drain()


def _init_worker() -> None:
    os.environ.update(WORKER_ENV)
    # Ctrl-C goes to the whole process group: the parent stops the pool (one line, no
    # traceback per worker); a worker would otherwise print its own KeyboardInterrupt
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop_pool(pool: Any) -> None:
    """End a process pool now (its running tasks are lost, its finished ones kept)."""
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(OSError, ValueError):
            proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)


class LocalExecutor(Executor):
    """A spawn-context process pool of ``workers`` processes (default: every core); with one
    worker or one item the tasks run in this process. ``warm`` (e.g.
    :func:`wagon_env.warm.warm_cache` for the job) runs once in this process before the first
    pool starts, so that the workers load the tables and kernels from the caches instead of
    each building and compiling them at once (what the Ray executor does once per node)."""

    name = "local"

    def __init__(self, workers: int | None = None,
                 warm: Callable[[], Any] | None = None) -> None:
        n = (os.cpu_count() or 1) if workers is None else int(workers)
        if n < 1:
            raise ValueError(f"workers = {workers}: must be >= 1")
        self.workers = n
        self.warm = warm
        self._warmed = False

    def warm_up(self) -> bool:
        """Run ``warm`` here (once per executor); True if it ran now."""
        if self.warm is None or self._warmed:
            return False
        self._warmed = True
        self.warm()
        return True

    def map(self, fn: Callable[..., Any], items: Sequence[Any],
            on_result: OnResult | None = None,
            on_progress: OnProgress | None = None) -> list[Any]:
        items = list(items)
        out: list[Any] = [None] * len(items)
        if self.workers <= 1 or len(items) <= 1:
            for i, item in enumerate(items):
                if on_progress is None:
                    out[i] = fn(item)
                else:
                    out[i] = fn(item, functools.partial(on_progress, i))
                if on_result is not None:
                    on_result(i, out[i])
            return out
        import multiprocessing as mp
        import queue
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        ctx = mp.get_context("spawn")
        manager = ctx.Manager() if on_progress is not None else None
        q = manager.Queue() if manager is not None else None

        def drain() -> None:
            while q is not None:
                try:
                    i, value = q.get_nowait()
                except queue.Empty:
                    return
                on_progress(i, value)

        self.warm_up()
        try:
            pool = ProcessPoolExecutor(max_workers=min(self.workers, len(items)),
                                       mp_context=ctx, initializer=_init_worker)
            try:
                futures = {(pool.submit(fn, item) if q is None else
                            pool.submit(_with_report, fn, item, _QueueReport(q, i))): i
                           for i, item in enumerate(items)}
                timeout = 0.25 if q is not None else None
                _collect(set(futures), futures,
                         lambda p: wait(p, timeout=timeout, return_when=FIRST_COMPLETED),
                         lambda f: f.result(), drain, out, on_result)
            except BaseException:  # Ctrl-C or a failed task: do not wait for the others
                _stop_pool(pool)
                raise
            pool.shutdown()
        finally:
            if manager is not None:
                manager.shutdown()
        return out

    def shutdown(self) -> None:
        """Nothing to stop: the pool of each :meth:`map` is closed when it returns."""


def import_ray() -> Any:
    """The ``ray`` module, or a ModuleNotFoundError saying how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise ModuleNotFoundError(RAY_INSTALL) from exc
    return ray


class RayExecutor(Executor):
    """Ray core tasks (one CPU each). ``address``: None starts a private local instance on the
    loopback (``num_cpus`` CPUs, no dashboard); ``"auto"`` or ``"host:port"`` / ``"ray://..."``
    joins a running cluster. ``warm`` (a module-level function) runs once on every node before
    the tasks, e.g. :func:`wagon_env.warm.warm_cache` for the job's tables and kernels."""

    name = "ray"

    def __init__(self, address: str | None = None, num_cpus: int | None = None,
                 warm: Callable[[], Any] | None = None) -> None:
        self.ray = import_ray()
        self.address = address
        self.num_cpus = num_cpus
        self.warm = warm
        self._started = False
        self._warmed = False

    def start(self) -> None:
        """Start the private instance or join the cluster (once; :meth:`map` calls it)."""
        ray = self.ray
        if ray.is_initialized():
            return
        runtime_env = {"env_vars": {**WORKER_ENV, **_forwarded_env()}}
        if self.address is None:
            ray.init(num_cpus=self.num_cpus, include_dashboard=False,
                     _node_ip_address="127.0.0.1", runtime_env=runtime_env,
                     log_to_driver=False, configure_logging=False)
            self._started = True
        else:
            ray.init(address=self.address, runtime_env=runtime_env, log_to_driver=False)

    def warm_nodes(self) -> int:
        """Run ``warm`` once on every alive node (hard node affinity; once per executor:
        later maps skip it); returns the count of nodes warmed now."""
        if self.warm is None or self._warmed:
            return 0
        self._warmed = True
        ray = self.ray
        from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

        task = ray.remote(num_cpus=1)(_call)
        nodes = [n["NodeID"] for n in ray.nodes() if n.get("Alive")]
        ray.get([task.options(scheduling_strategy=NodeAffinitySchedulingStrategy(n, soft=False)
                              ).remote(self.warm) for n in nodes])
        return len(nodes)

    def map(self, fn: Callable[..., Any], items: Sequence[Any],
            on_result: OnResult | None = None,
            on_progress: OnProgress | None = None) -> list[Any]:
        items = list(items)
        self.start()
        self.warm_nodes()
        ray = self.ray
        q = None
        if on_progress is not None:
            from ray.util.queue import Queue

            q = Queue(actor_options={"num_cpus": 0})
        task = ray.remote(num_cpus=1)(_apply if q is None else _with_report)
        refs = [task.remote(fn, item) if q is None else
                task.remote(fn, item, _QueueReport(q, i)) for i, item in enumerate(items)]
        index = {r: i for i, r in enumerate(refs)}
        out: list[Any] = [None] * len(items)

        def drain() -> None:
            if q is not None:
                for i, value in q.get_nowait_batch(q.qsize()):
                    on_progress(i, value)

        timeout = None if q is None else 0.25
        try:
            _collect(list(refs), index,
                     lambda p: ray.wait(p, num_returns=1, timeout=timeout), ray.get, drain,
                     out, on_result)
        finally:
            if q is not None:
                q.shutdown()
        return out

    def shutdown(self) -> None:
        """Stop the private local instance (a joined cluster keeps running)."""
        if self._started and self.ray.is_initialized():
            self.ray.shutdown()
            self._started = False


def _call(fn: Callable[[], Any]) -> Any:
    return fn()


def _apply(fn: Callable[[Any], Any], item: Any) -> Any:
    return fn(item)


class _QueueReport:
    """``report(value)`` of task ``index``: puts ``(index, value)`` on a process or Ray
    queue that the driver drains into ``on_progress``."""

    def __init__(self, q: Any, index: int) -> None:
        self.q, self.index = q, index

    def __call__(self, value: Any) -> None:
        self.q.put((self.index, value))


def _with_report(fn: Callable[[Any, Callable[[Any], None]], Any], item: Any,
                 report: _QueueReport) -> Any:
    return fn(item, report)


def _forwarded_env() -> dict[str, str]:
    """Driver settings the workers of a local instance need (cache folder, import path)."""
    return {k: os.environ[k] for k in ("WAGON_ENV_CACHE", "PYTHONPATH", "NUMBA_CACHE_DIR")
            if k in os.environ}


def make_executor(kind: str = "local", *, workers: int | None = None,
                  address: str | None = None, warm: Callable[[], Any] | None = None
                  ) -> LocalExecutor | RayExecutor:
    """Executor by name (``--executor``): ``local`` (``workers`` processes, default every
    core) or ``ray`` (``address`` None: a private local instance of ``workers`` CPUs);
    ``warm`` runs before the tasks: once here (local pool) or once per node (Ray)."""
    if kind == "local":
        return LocalExecutor(workers, warm=warm)
    if kind == "ray":
        return RayExecutor(address, num_cpus=workers, warm=warm)
    raise ValueError(f"--executor = {kind!r}: choose one of {list(EXECUTORS)}")


def add_executor_arguments(parser: argparse.ArgumentParser, workers: bool = True) -> None:
    """``--executor``, ``--ray-address`` and (``workers``) ``--workers`` of a command."""
    parser.add_argument("--executor", choices=EXECUTORS, default="local",
                        help="where the tasks run: a local process pool (default) or Ray")
    parser.add_argument("--ray-address", default=None, metavar="auto|ADDRESS",
                        help="Ray cluster to join ('auto': the one on this node); default: "
                             "start a private local instance")
    if not workers:  # the command has its own --workers
        return
    parser.add_argument("--workers", type=int, default=None,
                        help="local processes / CPUs of a private Ray instance "
                             "(default: every core)")


def executor_from_args(args: argparse.Namespace, warm: Callable[[], Any] | None = None
                       ) -> LocalExecutor | RayExecutor:
    """The executor a command line asks for (clear errors before any work)."""
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers = {args.workers}: must be >= 1")
    if args.ray_address is not None and args.executor != "ray":
        raise ValueError("--ray-address needs --executor ray")
    try:
        return make_executor(args.executor, workers=args.workers, address=args.ray_address,
                             warm=warm)
    except ModuleNotFoundError as exc:
        raise ValueError(str(exc)) from None
