"""Small built-in stages (``util.*``): numbers for demos, tests and ``recipes/hello.yaml``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from brickcraft.engine.codec import register_dataclass
from brickcraft.engine.stage import NoConfig, Stage, register

# The config of stages that take none travels inside other artifacts (a perception phase without options).
register_dataclass("engine.NoConfig", NoConfig)


@register("util.range")
class RangeStage(Stage):
    """``values = [start, start+step, ...]`` (``n`` numbers)."""

    version = "1"
    seeded = False
    outputs = {"values": list[int]}

    @dataclass
    class Config:
        n: int = 5
        start: int = 0
        step: int = 1

    def run(self, ctx: Any) -> dict[str, Any]:
        c = self.config
        return {"values": [c.start + i * c.step for i in range(c.n)]}


@register("util.power")
class PowerStage(Stage):
    """``value = x ** exponent``."""

    version = "1"
    seeded = False
    inputs = {"x": float}
    outputs = {"value": float}

    @dataclass
    class Config:
        exponent: float = 2.0

    def run(self, ctx: Any, x: float) -> dict[str, Any]:
        return {"value": float(x) ** self.config.exponent}


@register("util.noise")
class NoiseStage(Stage):
    """``value = x + scale * N(0, 1)``, drawn from ``ctx.seed`` (same seed, same value, on every executor)."""

    version = "1"
    inputs = {"x": float}
    outputs = {"value": float}

    @dataclass
    class Config:
        scale: float = 1.0

    def run(self, ctx: Any, x: float) -> dict[str, Any]:
        rng = np.random.default_rng(ctx.seed)
        return {"value": float(x) + self.config.scale * float(rng.standard_normal())}


@register("util.sum")
class SumStage(Stage):
    """``total = sum(values)``; with ``metric`` set, also reported as that metric."""

    version = "1"
    seeded = False
    inputs = {"values": list[float]}
    outputs = {"total": float}

    @dataclass
    class Config:
        metric: str = ""

    def run(self, ctx: Any, values: list[float]) -> dict[str, Any]:
        total = float(sum(values))
        if self.config.metric:
            ctx.add_metrics({self.config.metric: total})
        return {"total": total}


@register("util.count_step")
class CountStepStage(Stage):
    """One loop cycle of a counter: ``count += step``; ``done`` once ``count >= target``."""

    version = "1"
    seeded = False
    inputs = {"count": int}
    outputs = {"count": int, "done": bool}

    @dataclass
    class Config:
        step: int = 1
        target: int = 10

    def run(self, ctx: Any, count: int) -> dict[str, Any]:
        c = count + self.config.step
        return {"count": c, "done": c >= self.config.target}


@register("util.identity")
class IdentityStage(Stage):
    """``value = x`` (wiring tests and engine-overhead benchmarks)."""

    version = "1"
    seeded = False
    inputs = {"x": Any}
    outputs = {"value": Any}

    def run(self, ctx: Any, x: Any) -> dict[str, Any]:
        return {"value": x}


@register("util.index")
class IndexStage(Stage):
    """``value = values[index % len(values)]`` (a loop body's view of a fixed sequence, e.g. recorded frames)."""

    version = "1"
    seeded = False
    inputs = {"values": list, "index": int}
    outputs = {"value": Any}

    def run(self, ctx: Any, values: list, index: int) -> dict[str, Any]:
        return {"value": values[index % len(values)]}


@register("bench.engine_loop")
class EngineLoopBenchStage(Stage):
    """Per-cycle engine overhead on real per-cycle stages (:func:`brickcraft.engine.bench.phase_bench`): a loop
    node of ``source`` frames -> ``track`` -> ``overlay`` against the same stages called directly."""

    version = "1"
    cacheable = False
    outputs = {"report": dict}

    @dataclass
    class Config:
        source: str = "bench.track_frames"
        track: str = "tracking.flow"
        overlay: str = "overlay.dim"
        cycles: int = 200
        repeats: int = 5

    def run(self, ctx: Any) -> dict[str, Any]:
        from brickcraft.engine.bench import phase_bench

        c = self.config
        rep = phase_bench(c.source, c.track, c.overlay, c.cycles, c.repeats)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics({f"engine_loop/{k}": v for k, v in rep.items() if isinstance(v, float)})
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("per-cycle engine overhead: %.3f ms (loop %.3f ms vs direct %.3f ms per cycle, median of %d)",
                     rep["overhead_ms_per_cycle"], rep["engine_ms_per_cycle"], rep["direct_ms_per_cycle"], c.repeats)
        return {"report": rep}
