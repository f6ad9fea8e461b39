"""Executors run a map node's items: serially, on a local process pool, or on a local Ray runtime.

Every executor has the same shape: build one *worker* per process from a payload (``make_worker(payload)``: the
map body compiled once, its stages instantiated once, e.g. one PyBullet world per process), then call it on each
task. Results come back in task order, so the same seeds give the same results on every executor.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
from concurrent.futures import ProcessPoolExecutor as _Pool
from typing import Any, Callable, Iterable, Iterator, Sequence

_WORKER: Any = None
Wrap = Callable[[Iterable[Any], int], Iterator[Any]]


def _plain(it: Iterable[Any], n: int) -> Iterable[Any]:
    return it


class Executor:
    """Runs ``make_worker(payload)(task)`` for each task, returning the results in task order."""

    name = "base"

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers

    def n_workers(self, n_tasks: int) -> int:
        return max(1, min(self.workers or os.cpu_count() or 1, n_tasks))

    def map(self, make_worker: Callable[[Any], Callable[[Any], Any]], payload: Any, tasks: Sequence[Any],
            wrap: Wrap | None = None) -> list[Any]:  # pragma: no cover - abstract
        """Results of every task in order; ``wrap(results_iterator, n)`` may add a progress display."""
        raise NotImplementedError


class SerialExecutor(Executor):
    """One worker in this process."""

    name = "serial"

    def map(self, make_worker, payload, tasks, wrap=None):
        if not tasks:
            return []
        worker = make_worker(payload)
        return list((wrap or _plain)((worker(t) for t in tasks), len(tasks)))


def _init_worker(make_worker: Callable[[Any], Any], payload: Any) -> None:
    global _WORKER
    _WORKER = make_worker(payload)


def _call_worker(task: Any) -> Any:
    return _WORKER(task)


class ProcessExecutor(Executor):
    """A local process pool (``workers`` default: ``os.cpu_count()``), ``spawn`` start method by default.

    ``spawn``/``forkserver`` give each worker a fresh interpreter (safe with PyBullet and torch, which do not
    survive ``fork`` well); the body and its inputs are pickled to each worker once.
    """

    name = "process"

    def __init__(self, workers: int | None = None, start_method: str = "spawn") -> None:
        super().__init__(workers)
        self.start_method = start_method

    def map(self, make_worker, payload, tasks, wrap=None):
        if not tasks:
            return []
        n = self.n_workers(len(tasks))
        chunk = max(1, len(tasks) // (n * 4))
        with _Pool(max_workers=n, mp_context=mp.get_context(self.start_method), initializer=_init_worker,
                   initargs=(make_worker, payload)) as pool:
            return list((wrap or _plain)(pool.map(_call_worker, tasks, chunksize=chunk), len(tasks)))


class _RayActor:
    def __init__(self, make_worker: Callable[[Any], Any], payload: Any) -> None:
        self.worker = make_worker(payload)

    def run(self, task: Any) -> Any:
        return self.worker(task)


class RayExecutor(Executor):
    """Ray actors (one per worker) on a local runtime started with ``ray.init(num_cpus=workers)`` when none is
    running. Needs the optional extra: ``pip install -e .[ray]``."""

    name = "ray"

    def map(self, make_worker, payload, tasks, wrap=None):
        if not tasks:
            return []
        try:
            import ray
            from ray.util import ActorPool
        except ImportError as exc:
            raise RuntimeError("executor 'ray' needs Ray: pip install -e '.[ray]'") from exc
        n = self.n_workers(len(tasks))
        if not ray.is_initialized():
            path = os.pathsep.join(p for p in sys.path if p)
            ray.init(num_cpus=max(n, self.workers or 0), include_dashboard=False, log_to_driver=False,
                     configure_logging=False, runtime_env={"env_vars": {"PYTHONPATH": path}})
        actor_cls = ray.remote(num_cpus=1)(_RayActor)
        actors = [actor_cls.remote(make_worker, payload) for _ in range(n)]
        try:
            pool = ActorPool(actors)
            return list((wrap or _plain)(pool.map(lambda a, t: a.run.remote(t), list(tasks)), len(tasks)))
        finally:
            for a in actors:
                ray.kill(a)


EXECUTORS: dict[str, type[Executor]] = {"serial": SerialExecutor, "process": ProcessExecutor, "ray": RayExecutor}


def get_executor(name: str = "serial", workers: int | None = None) -> Executor:
    """An executor by name: ``serial``, ``process`` or ``ray``."""
    try:
        return EXECUTORS[name](workers)
    except KeyError:
        raise ValueError(f"unknown executor {name!r}; choose one of {', '.join(EXECUTORS)}") from None
