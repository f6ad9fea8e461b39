"""Small built-in stages (``util.*``): numbers for demos, tests and ``recipes/hello.yaml``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from brickcraft.engine.stage import Stage, register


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
