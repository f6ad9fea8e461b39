"""RunContext: what a stage's ``run`` receives as ``ctx``; and the progress helper."""

from __future__ import annotations

import logging
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping, TypeVar

T = TypeVar("T")


def progress(iterable: Iterable[T], total: int | None = None, desc: str = "",
             log: logging.Logger | None = None, every_s: float = 10.0) -> Iterator[T]:
    """Wrap ``iterable`` with a progress display.

    A tqdm bar (counts, rate, ETA) when stdout is a terminal; otherwise plain, quiet log lines at most every
    ``every_s`` seconds plus one at the end (for CI logs and worker processes).
    """
    if total is None:
        try:
            total = len(iterable)  # type: ignore[arg-type]
        except TypeError:
            total = None
    if _isatty():
        from tqdm import tqdm

        yield from tqdm(iterable, total=total, desc=desc or None, dynamic_ncols=True, leave=False)
        return
    logger = log or logging.getLogger("brickcraft.progress")
    t0 = last = time.perf_counter()
    i = 0
    for i, x in enumerate(iterable, 1):
        yield x
        now = time.perf_counter()
        if now - last >= every_s:
            last = now
            logger.info("%s %s (%.1f/s)", desc or "progress", f"{i}/{total}" if total else str(i), i / (now - t0))
    dt = time.perf_counter() - t0
    if dt >= 1.0:
        logger.info("%s done: %d in %.1f s (%.1f/s)", desc or "progress", i, dt, i / dt if dt else 0.0)


def _isatty() -> bool:
    try:
        return sys.stdout.isatty()
    except (AttributeError, ValueError):
        return False


@dataclass
class Scope:
    """Per-item / per-cycle state shared by the contexts of one (sub-)pipeline.

    Attributes:
        seed: the run seed at top level; inside a map, the item's seed (derived from the enclosing seed and
            the item index).
        run_dir: the folder this scope's nodes write under (the run folder, or ``<map node>/<item index>``
            inside a map).
        index: the map item index (None outside maps).
        cycle: the loop cycle, 0-based (None outside loops).
    """

    seed: int
    run_dir: Path
    index: int | None = None
    cycle: int | None = None
    metrics: dict[str, Any] = field(default_factory=dict)


class RunContext:
    """The ``ctx`` passed to ``Stage.run``.

    Attributes:
        node: the node's path in the pipeline (``plan``, or ``trials/rollout`` inside a map body).
        seed: deterministic seed of this call (see :class:`Scope`).
        run_dir: this node's own folder, ``<scope run_dir>/<node name>``, created on first access. Inside a map
            body that is ``<run folder>/<map node>/<item index, 4 digits>/<node>``; loop cycles share one.
        log: a ``logging.Logger`` named ``brickcraft.<node>``; its records go to ``run.log``.
        index / cycle: map item index and loop cycle (None outside those).
    """

    __slots__ = ("node", "_name", "_scope", "log", "_dir_made", "_capture")

    def __init__(self, node: str, scope: Scope) -> None:
        self.node = node
        self._name = node.rsplit("/", 1)[-1]
        self._scope = scope
        self.log = logging.getLogger(f"brickcraft.{node.replace('/', '.')}")
        self._dir_made: Path | None = None
        self._capture: dict[str, Any] | None = None  # set by the engine while a cached call runs

    @property
    def seed(self) -> int:
        return self._scope.seed

    @property
    def index(self) -> int | None:
        return self._scope.index

    @property
    def cycle(self) -> int | None:
        return self._scope.cycle

    @property
    def folder(self) -> Path:
        """This node's folder (as :attr:`run_dir`) without creating it (the engine's cache uses it)."""
        return self._scope.run_dir / self._name

    @property
    def run_dir(self) -> Path:
        d = self._scope.run_dir / self._name
        if self._dir_made != d:
            d.mkdir(parents=True, exist_ok=True)
            self._dir_made = d
        return d

    def progress(self, iterable: Iterable[T], total: int | None = None, desc: str = "") -> Iterator[T]:
        """Progress bar on a terminal, quiet periodic log lines otherwise."""
        return progress(iterable, total=total, desc=desc or self.node, log=self.log)

    def add_metrics(self, metrics: Mapping[str, Any]) -> None:
        """Add flat headline numbers to the run's ``metrics.json`` (later values of a key replace earlier ones).

        Inside a map body, numeric values are averaged over the items (same key); others keep the last item's.
        """
        self._scope.metrics.update(metrics)
        if self._capture is not None:
            self._capture.update(metrics)


def make_context(node: str, seed: int = 0, run_dir: str | Path = ".") -> RunContext:
    """A standalone context for calling a stage directly (tests, notebooks)."""
    return RunContext(node, Scope(seed=seed, run_dir=Path(run_dir)))

