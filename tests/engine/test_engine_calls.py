"""Stages called through their ports by another stage (engine.calls): fit checks, config errors, pickling."""

from __future__ import annotations

import pickle
from dataclasses import dataclass
from typing import Any

import pytest

from brickcraft.engine import Pipeline, Stage, register
from brickcraft.engine.calls import fitting, resolve_call
from brickcraft.engine.errors import ConfigKeyError
from brickcraft.engine.ports import fit_problems
from brickcraft.engine.stage import unregister

OFFERS = {"x": float, "hint": str}
NEEDS = {"y": float}


@register("calltest.double")
class Double(Stage):
    inputs = {"x": float, "hint": str}
    optional_inputs = frozenset({"hint"})
    outputs = {"y": float, "extra": int}

    @dataclass
    class Config:
        factor: float = 2.0

    def run(self, ctx: Any, x: float, hint: str | None = None) -> dict[str, Any]:
        return {"y": x * self.config.factor, "extra": 0}


@register("calltest.needs_more")
class NeedsMore(Stage):
    inputs = {"x": float, "secret": dict}
    outputs = {"y": str}

    def run(self, ctx: Any, x: float, secret: dict) -> dict[str, Any]:
        return {"y": str(x)}


def test_fit_problems_name_each_port():
    assert fit_problems(Double.inputs, Double.optional_inputs, Double.outputs, OFFERS, NEEDS) == []
    probs = dict(fit_problems(NeedsMore.inputs, (), NeedsMore.outputs, OFFERS, NEEDS))
    assert "is not offered" in probs["in.secret"] and "gives str, float is needed" in probs["out.y"]
    probs = dict(fit_problems({"x": int}, (), {"y": float}, {"x": str}, {"y": float, "z": int}))
    assert probs["in.x"] == "expects int, but str is offered" and "no output 'z'" in probs["out.z"]


def test_resolve_call_builds_a_picklable_call_that_passes_only_declared_inputs():
    call = resolve_call("calltest", {"_stage_": "double", "factor": 3}, OFFERS, NEEDS)  # a bare option name
    assert call.stage == "calltest.double" and call.config.factor == 3.0
    assert call(x=2.0, hint="h", unrelated=object())["y"] == 6.0  # the undeclared offer is not passed
    again = pickle.loads(pickle.dumps(call))
    assert again(x=1.5)["y"] == 4.5 and again.inputs == {"x", "hint"}
    assert fitting("calltest", OFFERS, NEEDS) == ["calltest.double"]


def test_resolve_call_errors_are_keyed_for_validation():
    with pytest.raises(ConfigKeyError) as e:
        resolve_call("calltest", {"_stage_": "calltest.needs_more"}, OFFERS, NEEDS)
    assert e.value.key == "calltest" and "does not fit the calltest phase" in str(e.value)
    assert "in.secret" in str(e.value) and "calltest.double" in str(e.value)  # the fix: what fits
    with pytest.raises(ConfigKeyError) as e:
        resolve_call("calltest", {"_stage_": "calltest.doubel"}, OFFERS, NEEDS)
    assert e.value.key == "calltest" and "did you mean 'calltest.double'" in str(e.value)
    with pytest.raises(ConfigKeyError) as e:
        resolve_call("calltest", {"_stage_": "calltest.double", "factr": 1}, OFFERS, NEEDS)
    assert e.value.key == "calltest.factr" and "did you mean 'factor'" in str(e.value)
    with pytest.raises(ConfigKeyError) as e:
        resolve_call("calltest", {"_stage_": "calltest.double", "factor": "big"}, OFFERS, NEEDS)
    assert e.value.key == "calltest.factor" and "expects float" in str(e.value)


@register("calltest.user")
class User(Stage):
    """A stage whose config names a phase stage: a wrong one must fail validation naming the key."""

    outputs = {"call": Any}

    @dataclass
    class Config:
        phase: dict

        def __post_init__(self) -> None:
            self.call = resolve_call("calltest", self.phase, OFFERS, NEEDS)

    def run(self, ctx: Any) -> dict[str, Any]:
        return {"call": self.config.call}


def test_config_key_error_is_reported_on_its_key():
    ok = Pipeline({"u": {"stage": "calltest.user", "config": {"phase": {"_stage_": "calltest.double"}}}})
    assert ok.validate() == []
    bad = Pipeline({"u": {"stage": "calltest.user", "config": {"phase": {"_stage_": "calltest.needs_more"}}}})
    [err] = bad.validate()
    assert (err.node, err.where) == ("u", "config.calltest") and "does not fit" in err.message


def teardown_module() -> None:
    for name in ("calltest.double", "calltest.needs_more", "calltest.user"):
        unregister(name)
