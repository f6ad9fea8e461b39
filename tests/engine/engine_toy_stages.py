"""Toy stages for the engine tests (registered under ``enginetest.*``)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from brickcraft.engine import Stage, register
from brickcraft.engine.codec import register_dataclass


@dataclass
class Blob:
    """A toy artifact: an array and a label."""

    data: np.ndarray
    label: str


register_dataclass("enginetest.Blob", Blob)  # a cacheable artifact names its codec


class Handle:
    """Something without a digest (like a live simulator client)."""


@register("enginetest.make")
class Make(Stage):
    """``blob`` of ``n`` seeded random numbers; counts its calls in ``calls.txt`` (to see cache hits)."""

    version = "1"
    outputs = {"blob": Blob}

    @dataclass
    class Config:
        n: int = 4
        label: str = "a"
        scale: float = 1.0

    def run(self, ctx: Any) -> dict[str, Any]:
        with open(ctx.run_dir.parent / "calls.txt", "a") as f:
            f.write("make\n")
        rng = np.random.default_rng(ctx.seed)
        return {"blob": Blob(rng.standard_normal(self.config.n) * self.config.scale, self.config.label)}


@register("enginetest.total")
class Total(Stage):
    """Sum of a blob; reports it as metric ``total``."""

    version = "1"
    inputs = {"blob": Blob}
    outputs = {"total": float}

    def run(self, ctx: Any, blob: Blob) -> dict[str, Any]:
        t = float(blob.data.sum())
        ctx.add_metrics({"total": t})
        return {"total": t}


@register("enginetest.items")
class Items(Stage):
    """``items = [0, 1, ..., n-1]``."""

    version = "1"
    outputs = {"items": list[int]}

    @dataclass
    class Config:
        n: int = 3

    def run(self, ctx: Any) -> dict[str, Any]:
        return {"items": list(range(self.config.n))}


@register("enginetest.draw")
class Draw(Stage):
    """``value = item * offset + uniform(seed)``; ``pid`` of the process that ran it."""

    version = "1"
    inputs = {"item": int, "offset": float}
    optional_inputs = frozenset({"offset"})
    outputs = {"value": float, "pid": int}
    cacheable = False

    def run(self, ctx: Any, item: int, offset: float | None = None) -> dict[str, Any]:
        rng = np.random.default_rng(ctx.seed)
        ctx.add_metrics({"drawn": 1.0})
        return {"value": item * (offset if offset is not None else 1.0) + float(rng.random()), "pid": os.getpid()}


@register("enginetest.mean")
class Mean(Stage):
    """Mean of a list of floats."""

    version = "1"
    inputs = {"values": Sequence[float]}
    outputs = {"mean": float}

    def run(self, ctx: Any, values: Sequence[float]) -> dict[str, Any]:
        return {"mean": float(np.mean(values))}


@register("enginetest.step")
class Step(Stage):
    """A control cycle: ``x += gain * (goal - x)``; ``done`` when within ``tol``; counts instances made."""

    version = "1"
    inputs = {"x": float, "goal": float}
    outputs = {"x": float, "done": bool, "cycle": int}
    instances = 0

    @dataclass
    class Config:
        gain: float = 0.5
        tol: float = 0.01

    def __init__(self, config: Any = None) -> None:
        super().__init__(config)
        type(self).instances += 1

    def run(self, ctx: Any, x: float, goal: float) -> dict[str, Any]:
        x = x + self.config.gain * (goal - x)
        return {"x": x, "done": abs(goal - x) < self.config.tol, "cycle": ctx.cycle}


@register("enginetest.text")
class Text(Stage):
    """Takes a string (for type-mismatch tests)."""

    version = "1"
    inputs = {"text": str}
    outputs = {"length": int}

    def run(self, ctx: Any, text: str) -> dict[str, Any]:
        return {"length": len(text)}


@register("enginetest.handle")
class MakeHandle(Stage):
    """Outputs an object without a digest."""

    version = "1"
    outputs = {"handle": Handle}
    cacheable = False

    def run(self, ctx: Any) -> dict[str, Any]:
        return {"handle": Handle()}


@register("enginetest.use_handle")
class UseHandle(Stage):
    """Consumes a handle (its input cannot be digested, so it is never cached)."""

    version = "1"
    inputs = {"handle": Handle}
    outputs = {"ok": bool}

    def run(self, ctx: Any, handle: Handle) -> dict[str, Any]:
        return {"ok": isinstance(handle, Handle)}


@register("enginetest.fail")
class Fail(Stage):
    """Always raises."""

    version = "1"
    outputs = {"never": int}

    def run(self, ctx: Any) -> dict[str, Any]:
        raise RuntimeError("boom from the toy stage")
