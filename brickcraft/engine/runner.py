"""Running a validated pipeline: the compiled schedule, caching, map and loop execution.

A pipeline is compiled once into steps (topological order, input fetchers pre-resolved, stage instances
created); a loop body is compiled once per loop and then only re-run each cycle (no caching, no copies), so the
per-cycle overhead is a dict lookup per input and two clock reads per stage.
"""

from __future__ import annotations

import dataclasses
import logging
import numbers
import os
import tempfile
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from brickcraft.atomic import sweep_stale
from brickcraft.engine.cache import Cache, cache_key, changed_files, snapshot
from brickcraft.engine.codec import CodecError
from brickcraft.engine.context import RunContext, Scope, progress
from brickcraft.engine.digest import UndigestableError
from brickcraft.engine.errors import RecipeInvalid, StageFailed, is_bad_input
from brickcraft.engine.executors import get_executor
from brickcraft.engine.graph import Graph, LoopNode, MapNode, Name, Ref, StageNode
from brickcraft.engine.validate import topo_order

log = logging.getLogger("brickcraft.engine")
_UNENCODABLE_LOGGED: set[str] = set()


def derive_seed(seed: int, index: int) -> int:
    """Seed of map item ``index`` under ``seed`` (numpy SeedSequence; identical on every executor)."""
    return int(np.random.SeedSequence([seed % (1 << 64), index]).generate_state(1, dtype=np.uint32)[0])


@dataclass
class Options:
    """Run-wide settings handed to every (sub-)pipeline, also inside workers."""

    cache_dir: Path | None = None
    cache: bool = True  # False: recompute every cacheable node (results are still stored)
    executor: str = "serial"
    workers: int | None = None
    log_file: Path | None = None


class Stats:
    """Per-node wall times and cache counters."""

    def __init__(self) -> None:
        self.timings: dict[str, list[Any]] = {}
        self.hits = 0
        self.misses = 0
        self.uncacheable = 0

    def slot(self, path: str) -> list[Any]:
        return self.timings.setdefault(path, [0.0, 0, ""])

    def take(self) -> dict[str, Any]:
        """Snapshot and reset in place (slots stay shared with the steps)."""
        snap = {"timings": {k: list(v) for k, v in self.timings.items() if v[1]}, "hits": self.hits,
                "misses": self.misses, "uncacheable": self.uncacheable}
        for v in self.timings.values():
            v[0], v[1], v[2] = 0.0, 0, ""
        self.hits = self.misses = self.uncacheable = 0
        return snap

    def merge(self, snap: Mapping[str, Any]) -> None:
        for k, (wall, calls, status) in snap["timings"].items():
            s = self.slot(k)
            s[0] += wall
            s[1] += calls
            s[2] = _merge_status(s[2], status)
        self.hits += snap["hits"]
        self.misses += snap["misses"]
        self.uncacheable += snap["uncacheable"]


def _merge_status(a: str, b: str) -> str:
    if not a or a == b:
        return b
    return "mixed" if b else a


@dataclass
class RunResult:
    """What a run returns.

    Attributes:
        outputs: node name -> {port: value} for the top-level nodes.
        metrics: flat headline numbers (stages' ``ctx.add_metrics`` plus ``cache/hits``, ``cache/misses``).
        timings: node path -> {"wall_s", "calls", "cache"} (body nodes as ``<map or loop>/<node>``).
        run_dir: the run folder.
    """

    outputs: dict[str, dict[str, Any]]
    metrics: dict[str, Any]
    timings: dict[str, dict[str, Any]]
    run_dir: Path
    wall_s: float = 0.0
    cache_hits: int = 0
    cache_misses: int = 0

    def __getitem__(self, ref: str) -> Any:
        """``result["node.port"]``."""
        node, _, port = ref.partition(".")
        return self.outputs[node][port] if port else self.outputs[node]


# ---------------------------------------------------------------- compiled steps
def _fetch_spec(inputs: Mapping[str, Any]) -> tuple[tuple[str, int, Any, Any], ...]:
    spec = []
    for port, b in inputs.items():
        if isinstance(b, Ref):
            spec.append((port, 0, b.node, b.port))
        elif isinstance(b, Name):
            spec.append((port, 1, b.name, None))
        else:
            spec.append((port, 2, b.value, None))
    return tuple(spec)


def _output_ok(v: Any, t: Any) -> bool:
    """Runtime check of an output against a plain-class port type (numpy scalars count as numbers)."""
    # typing.Any is a class on Python 3.11+, but isinstance() refuses it.
    if t is Any or not isinstance(t, type) or t is object or isinstance(v, t):
        return True
    if t is bool:
        return isinstance(v, np.bool_)
    if t is int:
        return isinstance(v, numbers.Integral) and not isinstance(v, bool)
    if t is float:
        return isinstance(v, numbers.Real) and not isinstance(v, bool)
    return False


class _StageStep:
    __slots__ = ("name", "path", "stage", "cls", "ctx", "fetch", "out_ports", "slot", "use_cache", "cache",
                 "force", "stats", "check_types")

    def __init__(self, name: str, node: StageNode, path: str, scope: Scope, opts: Options, stats: Stats,
                 in_loop: bool) -> None:
        self.name, self.path, self.stats = name, path, stats
        self.cls = node._cls  # type: ignore[attr-defined]
        self.stage = self.cls(node._config)  # type: ignore[attr-defined]
        self.ctx = RunContext(path, scope)
        self.fetch = _fetch_spec(node.inputs)
        self.out_ports = frozenset(self.cls.outputs)
        self.slot = stats.slot(path)
        enabled = node.cache is not False and self.cls.cacheable and opts.cache_dir is not None
        self.use_cache = enabled and not in_loop
        self.cache = Cache(opts.cache_dir) if self.use_cache else None
        self.force = not opts.cache
        self.check_types = not in_loop

    def execute(self, kw: dict[str, Any]) -> dict[str, Any]:
        if self.use_cache:
            return self._cached(kw)
        return self._run(kw)

    def _run(self, kw: dict[str, Any]) -> dict[str, Any]:
        try:
            out = self.stage.run(self.ctx, **kw)
        except StageFailed:
            raise
        except Exception as exc:
            raise StageFailed(self.path, f"{type(exc).__name__}: {exc}", traceback.format_exc(),
                              bad_input=is_bad_input(exc)) from exc
        if type(out) is not dict or not out.keys() >= self.out_ports:
            got = sorted(out) if isinstance(out, dict) else type(out).__name__
            raise StageFailed(self.path, f"stage '{self.cls.name}' must return a dict with outputs "
                              f"{sorted(self.out_ports)}, got {got}")
        if self.check_types:
            for port, t in self.cls.outputs.items():
                if not _output_ok(out[port], t):
                    raise StageFailed(self.path, f"stage '{self.cls.name}' output '{port}' should be "
                                      f"{t.__name__}, got {type(out[port]).__name__}")
        return out

    def _label(self) -> str:
        i = self.ctx.index
        return self.path if i is None else f"{self.path} [item {i}]"

    def _count(self, status: str) -> None:
        if status == "hit":
            self.stats.hits += 1
        elif status == "miss":
            self.stats.misses += 1
        else:
            self.stats.uncacheable += 1
        self.slot[2] = _merge_status(self.slot[2], status)

    def _cached(self, kw: dict[str, Any]) -> dict[str, Any]:
        cfg = self.stage.config
        try:
            salt = self.stage.cache_salt() if hasattr(self.stage, "cache_salt") else None
            key = cache_key(self.cls.name or self.cls.__qualname__, self.cls.version, cfg, kw,
                            seed=self.ctx.seed if self.cls.seeded else None, salt=salt)
        except UndigestableError as exc:
            log.info("not cacheable: %s (%s)", self._label(), exc)
            self._count("uncacheable")
            return self._run(kw)
        assert self.cache is not None
        folder = self.ctx.folder
        if not self.force:
            entry = self.cache.load(key)
            value = entry.value if entry is not None else None
            if isinstance(value, dict) and isinstance(value.get("outputs"), dict) \
                    and value["outputs"].keys() >= self.out_ports:
                try:
                    self.cache.materialize(entry, folder)  # type: ignore[arg-type]
                except OSError as exc:
                    log.warning("cache hit for %s but its files could not be placed in %s (%s); recomputing",
                                self._label(), folder, exc)
                else:
                    log.info("cache hit: %s", self._label())
                    self._count("hit")
                    if value.get("metrics"):
                        self.ctx.add_metrics(value["metrics"])
                    return value["outputs"]
        log.info("cache miss: %s%s", self._label(), " (cache=false)" if self.force else "")
        before = snapshot(folder)
        self.ctx._capture = captured = {}
        try:
            out = self._run(kw)
        finally:
            self.ctx._capture = None
        self._count(self._store(key, out, captured, folder, before))
        return out

    def _store(self, key: str, out: dict[str, Any], metrics: dict[str, Any], folder: Path,
               before: Mapping[str, Any]) -> str:
        """Write the cache entry of a finished call; returns its status (``miss`` or ``uncacheable``).

        A failed write (disk full, read-only folder) only warns: the run's result does not depend on it.
        """
        assert self.cache is not None
        try:
            self.cache.put(key, {"outputs": out, "metrics": metrics}, folder, changed_files(folder, before),
                           had_folder=folder.is_dir())
        except CodecError as exc:
            what = f"{self.cls.name}: {exc}"
            if what not in _UNENCODABLE_LOGGED:  # once per stage and reason, not once per map item
                _UNENCODABLE_LOGGED.add(what)
                log.info("not cacheable: %s (outputs: %s)", self._label(), exc)
            return "uncacheable"
        except Exception as exc:
            log.warning("cache write failed for %s (%s: %s); the run goes on without this entry",
                        self._label(), type(exc).__name__, exc)
        return "miss"


class Compiled:
    """A pipeline compiled for repeated execution in one scope."""

    def __init__(self, p: Graph, scope: Scope, path: str, opts: Options, stats: Stats, in_loop: bool) -> None:
        self.scope = scope
        self.steps: list[Any] = []
        for name in topo_order(p):
            node = p.nodes[name]
            npath = f"{path}/{name}" if path else name
            if isinstance(node, StageNode):
                step: Any = _StageStep(name, node, npath, scope, opts, stats, in_loop)
            elif isinstance(node, MapNode):
                step = _MapStep(name, node, npath, scope, opts, stats, in_loop)
            else:
                step = _LoopStep(name, node, npath, scope, opts, stats, in_loop)
            self.steps.append(step)
        self.values: dict[str, dict[str, Any]] = {}

    def run(self, scope_vals: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
        values = self.values
        clock = time.perf_counter
        for st in self.steps:
            kw = {}
            for port, kind, a, b in st.fetch:
                kw[port] = values[a][b] if kind == 0 else (scope_vals[a] if kind == 1 else a)
            t0 = clock()
            values[st.name] = st.execute(kw)
            slot = st.slot
            slot[0] += clock() - t0
            slot[1] += 1
        return values


# ---------------------------------------------------------------- map
@dataclass
class MapPayload:
    """What a map worker needs (pickled to process / Ray workers)."""

    body: Graph
    outer: dict[str, Any]
    item: str
    out: dict[str, Ref]
    path: str
    opts: Options
    in_loop: bool = False
    origin_pid: int = dataclasses.field(default_factory=os.getpid)


class BodyWorker:
    """Compiles a map body once and runs it per item: ``worker((index, item, seed, run_dir))``."""

    def __init__(self, payload: MapPayload) -> None:
        if payload.opts.log_file is not None and os.getpid() != payload.origin_pid:  # a worker process
            _attach_file_log(payload.opts.log_file)
        self.p = payload
        self.stats = Stats()
        self.scope = Scope(seed=0, run_dir=Path("."))
        self.compiled = Compiled(payload.body, self.scope, payload.path, payload.opts, self.stats, payload.in_loop)

    def __call__(self, task: tuple[int, Any, int, Path, int | None]) -> tuple:
        index, item, seed, run_dir, cycle = task
        sc = self.scope
        sc.seed, sc.index, sc.cycle, sc.run_dir, sc.metrics = seed, index, cycle, Path(run_dir), {}
        scope_vals = dict(self.p.outer)
        scope_vals[self.p.item] = item
        try:
            values = self.compiled.run(scope_vals)
        except StageFailed as exc:
            return ("error", exc.node, exc.reason, exc.details or traceback.format_exc(), exc.bad_input)
        except Exception as exc:  # engine bug or a broken pickle: report with the item index
            return ("error", self.p.path, f"{type(exc).__name__}: {exc}", traceback.format_exc(),
                    is_bad_input(exc))
        outs = {k: values[r.node][r.port] for k, r in self.p.out.items()}
        return ("ok", outs, sc.metrics, self.stats.take())


def _attach_file_log(path: Path) -> None:
    logger = logging.getLogger("brickcraft")
    for h in logger.handlers:
        if isinstance(h, logging.FileHandler) and Path(h.baseFilename) == Path(path).resolve():
            return
    h = logging.FileHandler(path, mode="a", encoding="utf-8")
    h.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s [pid %(process)d]: %(message)s"))
    logger.addHandler(h)
    logger.setLevel(logging.INFO)


def _aggregate_metrics(per_item: list[dict[str, Any]]) -> dict[str, Any]:
    sums: dict[str, list[float]] = {}
    last: dict[str, Any] = {}
    for m in per_item:
        for k, v in m.items():
            if isinstance(v, (bool, int, float, np.integer, np.floating)):
                sums.setdefault(k, []).append(float(v))
            else:
                last[k] = v
    out = dict(last)
    out.update({k: sum(v) / len(v) for k, v in sums.items()})
    return out


def shows_progress(in_loop: bool, outer_index: int | None, executor: str) -> bool:
    """Whether a map reports its items' progress: a top-level map always, and a map nested in another map's item
    when it dispatches to workers itself (e.g. the 240 trials of each policy of ``eval_controls``: minutes per
    item); a map inside a loop body, or a serial one inside an item, stays quiet (one line per cycle or item)."""
    if in_loop:
        return False
    return outer_index is None or executor != "serial"


class _MapStep:
    def __init__(self, name: str, node: MapNode, path: str, scope: Scope, opts: Options, stats: Stats,
                 in_loop: bool) -> None:
        self.name, self.node, self.path, self.scope, self.opts, self.stats = name, node, path, scope, opts, stats
        self.in_loop = in_loop
        self.fetch = _fetch_spec({"__over__": node.over, **node.inputs})
        self.slot = stats.slot(path)
        self.slot[2] = "-"
        self.executor = node.executor
        self.workers = node.workers or opts.workers

    def execute(self, kw: dict[str, Any]) -> dict[str, Any]:
        items = list(kw.pop("__over__"))
        sc = self.scope
        base = sc.run_dir / self.name
        tasks = [(i, it, derive_seed(sc.seed, i), base / f"{i:04d}", sc.cycle) for i, it in enumerate(items)]
        payload = MapPayload(self.node.body, kw, self.node.item, dict(self.node.out), self.path, self.opts,
                             self.in_loop)
        # a map nested in another map's body runs serially inside that item's worker unless it names an executor
        ex = get_executor(self.executor or (self.opts.executor if sc.index is None else "serial"), self.workers)
        log.info("map %s: %d items on executor %s", self.path, len(tasks), ex.name)
        desc = f"map {self.path}" + ("" if sc.index is None else f" (item {sc.index})")
        shown = shows_progress(self.in_loop, sc.index, ex.name)
        wrap = (lambda it, n: progress(it, total=n, desc=desc, log=log)) if shown else None
        results = ex.map(BodyWorker, payload, tasks, wrap)
        outs: dict[str, list[Any]] = {k: [] for k in self.node.out}
        metrics = []
        for i, r in enumerate(results):
            if r[0] == "error":
                raise StageFailed(r[1], f"{r[2]} (map '{self.path}' item {i})", r[3], bad_input=r[4])
            _, o, m, snap = r
            for k in outs:
                outs[k].append(o[k])
            metrics.append(m)
            self.stats.merge(snap)
        sc.metrics.update(_aggregate_metrics(metrics))
        return outs


# ---------------------------------------------------------------- loop
class _LoopStep:
    def __init__(self, name: str, node: LoopNode, path: str, scope: Scope, opts: Options, stats: Stats,
                 in_loop: bool) -> None:
        self.name, self.path, self.parent = name, path, scope
        self.fetch = _fetch_spec(node.inputs)
        self.slot = stats.slot(path)
        self.slot[2] = "-"
        self.max_cycles = node.max_cycles
        self.body_scope = Scope(seed=scope.seed, run_dir=scope.run_dir / name, metrics=scope.metrics)
        self.body = Compiled(node.body, self.body_scope, path, opts, stats, in_loop=True)
        u = node.until
        self.until = (u.node, u.port)
        self.carry = tuple((k, b.node, b.port) for k, b in node.carry.items())
        self.out = tuple((k, 0, b.node, b.port) if isinstance(b, Ref) else (k, 1, b.name, None)
                         for k, b in node.out.items())

    def execute(self, kw: dict[str, Any]) -> dict[str, Any]:
        ps, bs = self.parent, self.body_scope
        bs.seed, bs.index, bs.run_dir, bs.metrics = ps.seed, ps.index, ps.run_dir / self.name, ps.metrics
        scope_vals = dict(kw)
        run, carry, (un, up) = self.body.run, self.carry, self.until
        stopped, cycles, values = "max_cycles", 0, self.body.values
        for cycle in range(self.max_cycles):
            bs.cycle = cycle
            values = run(scope_vals)
            cycles = cycle + 1
            for k, a, b in carry:
                scope_vals[k] = values[a][b]
            if values[un][up]:
                stopped = "until"
                break
        out = {k: (values[a][b] if kind == 0 else scope_vals[a]) for k, kind, a, b in self.out}
        out["cycles"] = cycles
        out["stopped_by"] = stopped
        bs.cycle = None
        return out


# ---------------------------------------------------------------- entry point
def run_pipeline(p: Graph, seed: int = 0, run_dir: str | Path | None = None,
                 inputs: Mapping[str, Any] | None = None, *, cache: bool = True,
                 cache_dir: str | Path | None = None, executor: str = "serial", workers: int | None = None,
                 log_file: str | Path | None = None, source: str = "") -> RunResult:
    """Validate ``p`` (raising :class:`RecipeInvalid` with every error), then run it.

    Args:
        seed: the run seed (``ctx.seed`` of top-level nodes; map items derive theirs from it).
        run_dir: the run folder (default: a new temporary folder).
        inputs: bare names visible to top-level nodes.
        cache: False recomputes every node (results are still stored).
        cache_dir: where cached outputs live; None disables caching. Any folder is safe, also one shipped with
            a recipe: entries are decoded without pickle, through registered codecs only (see
            :mod:`brickcraft.engine.cache`).
        executor / workers: defaults for map nodes that do not set their own.
        log_file: also given to map workers so their log records reach the run log.
    """
    inputs = dict(inputs or {})
    errors = p.validate({k: type(v) for k, v in inputs.items()})
    if errors:
        raise RecipeInvalid(errors, source)
    rd = Path(run_dir) if run_dir is not None else Path(tempfile.mkdtemp(prefix="brickcraft-run-"))
    rd.mkdir(parents=True, exist_ok=True)
    # a run folder used again (hydra.run.dir) may hold hidden temporaries of a killed earlier run
    for stale in sweep_stale(rd, recursive=True):
        log.info("removed a temporary file of a stopped run: %s", stale)
    opts = Options(cache_dir=Path(cache_dir) if cache_dir is not None else None, cache=cache, executor=executor,
                   workers=workers, log_file=Path(log_file) if log_file else None)
    stats = Stats()
    scope = Scope(seed=int(seed), run_dir=rd)
    t0 = time.perf_counter()
    compiled = Compiled(p, scope, "", opts, stats, in_loop=False)
    try:
        values = compiled.run(inputs)
    finally:
        # a worker process killed during the run (or a stage's own child) may have left hidden temporaries
        sweep_stale(rd, recursive=True)
    wall = time.perf_counter() - t0
    metrics = dict(scope.metrics)
    metrics["cache/hits"] = stats.hits
    metrics["cache/misses"] = stats.misses
    timings = {k: {"wall_s": round(v[0], 6), "calls": v[1], "cache": v[2] or "off"} for k, v in stats.timings.items()}
    return RunResult(outputs={k: dict(v) for k, v in values.items() if k in p.nodes}, metrics=metrics,
                     timings=timings, run_dir=rd, wall_s=wall, cache_hits=stats.hits, cache_misses=stats.misses)

