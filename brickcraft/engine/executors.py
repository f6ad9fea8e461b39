"""Executors run a map node's items: serially, on a local process pool, or on a local Ray runtime.

Every executor has the same shape: build one *worker* per process from a payload (``make_worker(payload)``: the
map body compiled once, its stages instantiated once, e.g. one PyBullet world per process), then call it on each
task. Results come back in task order, so the same seeds give the same results on every executor.

Workers die with the process that started them (:func:`die_with_parent`): a parent killed outright (SIGKILL, OOM)
leaves no worker recording on, or idling forever on a queue nobody feeds.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import socket
import sys
import threading
from concurrent.futures import ProcessPoolExecutor as _Pool
from typing import Any, Callable, Iterable, Iterator, Mapping, Sequence

from brickcraft.atomic import pid_alive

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


_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


def _set_pdeathsig() -> bool:
    """Linux: have the kernel SIGKILL this process when its parent exits. False where unavailable."""
    if not sys.platform.startswith("linux"):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _watch_parent(parent_pid: int, start_ppid: int | None, sentinel: int | None, interval: float) -> None:
    """Loop of the watcher thread: return (and exit the process) once the parent is gone."""
    from multiprocessing.connection import wait

    while True:
        if sentinel is not None:
            if wait([sentinel], timeout=interval):
                break  # the parent's end of the pipe closed: it exited
        else:
            threading.Event().wait(interval)
        if (start_ppid is not None and os.getppid() != start_ppid) or not pid_alive(parent_pid):
            break
    # No cleanup on purpose: the parent is gone, nobody will read what this worker would still produce, and
    # the stores' and artifacts' writers leave only hidden temporaries that their sweepers remove.
    os._exit(70)


def die_with_parent(parent_pid: int, *, pdeathsig: bool = True, interval: float = 0.5,
                    direct_child: bool = True) -> None:
    """Make this (worker) process exit when ``parent_pid`` exits, however it exits.

    On Linux the kernel does it (``PR_SET_PDEATHSIG``: SIGKILL when the parent dies). Everywhere a daemon thread
    also watches: the multiprocessing parent's pipe closing, the parent pid changing (the orphan was adopted by
    init) or ``parent_pid`` no longer running, polled every ``interval`` seconds.

    Args:
        parent_pid: the process whose death ends this one.
        pdeathsig: use ``PR_SET_PDEATHSIG`` where available (False: the watcher thread alone).
        interval: watcher poll period, seconds.
        direct_child: ``parent_pid`` is this process's parent (False for Ray actors, whose parent is the raylet:
            then only the pid is watched, and no death signal is set).
    """
    start_ppid = os.getppid() if direct_child else None
    if direct_child and pdeathsig:
        _set_pdeathsig()  # tied to the direct parent: the pool's process, or the forkserver (which dies with it)
    if not pid_alive(parent_pid):
        os._exit(70)  # the parent died before the death signal was armed
    parent = mp.parent_process() if direct_child else None
    sentinel = getattr(parent, "sentinel", None)
    t = threading.Thread(target=_watch_parent, args=(parent_pid, start_ppid, sentinel, interval),
                         name="brickcraft-parent-watch", daemon=True)
    t.start()


def _init_worker(make_worker: Callable[[Any], Any], payload: Any, parent_pid: int | None = None) -> None:
    global _WORKER
    if parent_pid is not None:
        die_with_parent(parent_pid)
    _WORKER = make_worker(payload)


def _call_worker(task: Any) -> Any:
    return _WORKER(task)


class ProcessExecutor(Executor):
    """A local process pool (``workers`` default: ``os.cpu_count()``), ``spawn`` start method by default.

    ``spawn``/``forkserver`` give each worker a fresh interpreter (safe with PyBullet and torch, which do not
    survive ``fork`` well); the body and its inputs are pickled to each worker once. Each worker exits when this
    process does (:func:`die_with_parent`).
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
                   initargs=(make_worker, payload, os.getpid())) as pool:
            return list((wrap or _plain)(pool.map(_call_worker, tasks, chunksize=chunk), len(tasks)))


class _RayActor:
    def __init__(self, make_worker: Callable[[Any], Any], payload: Any, driver: tuple[str, int] | None = None
                 ) -> None:
        # Ray already ends an owner's actors when the owner dies; the watch also covers a runtime that outlives
        # the driver. Only on the driver's machine: a pid means nothing on another node of a cluster.
        if driver is not None and driver[0] == socket.gethostname():
            die_with_parent(driver[1], direct_child=False, interval=1.0)
        self.worker = make_worker(payload)

    def run(self, task: Any) -> Any:
        return self.worker(task)


def ray_init_kwargs(n_cpus: int, env: Mapping[str, str] | None = None) -> dict[str, Any]:
    """The ``ray.init`` arguments: with ``RAY_ADDRESS`` set (``auto``, ``host:port``, ``ray://host:10001``),
    connect to that running cluster, whose nodes bring their own CPUs and their own install of the project (Ray
    refuses ``num_cpus`` there, and this machine's ``sys.path`` means nothing on another node); otherwise start
    a local runtime of ``n_cpus`` with this interpreter's path."""
    env = os.environ if env is None else env
    common = {"include_dashboard": False, "log_to_driver": False, "configure_logging": False}
    address = env.get("RAY_ADDRESS", "").strip()
    if address:
        return {"address": address, **common}
    path = os.pathsep.join(p for p in sys.path if p)
    return {"num_cpus": n_cpus, "runtime_env": {"env_vars": {"PYTHONPATH": path}}, **common}


class RayExecutor(Executor):
    """Ray actors (one per worker). Without ``RAY_ADDRESS`` on a local runtime started with
    ``ray.init(num_cpus=workers)`` when none is running; with it, on that running cluster (every node with the
    project installed at the same commit; :func:`ray_init_kwargs`). Needs the optional extra:
    ``pip install -e .[ray]``. Actors on this machine exit when the driver does."""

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
            ray.init(**ray_init_kwargs(max(n, self.workers or 0)))
        actor_cls = ray.remote(num_cpus=1)(_RayActor)
        driver = (socket.gethostname(), os.getpid())
        actors = [actor_cls.remote(make_worker, payload, driver) for _ in range(n)]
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
