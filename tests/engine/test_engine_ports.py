"""Port type compatibility, progress output, and the stage-facing context."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any, Optional

from brickcraft.engine import make_context
from brickcraft.engine.context import progress
from brickcraft.engine.ports import compatible, element_type, type_name


class A:
    pass


class B(A):
    pass


def test_compatible_classes_and_generics():
    assert compatible(B, A) and not compatible(A, B)
    assert compatible(Any, B) and compatible(B, Any)
    assert compatible(int, float) and not compatible(float, int)
    assert compatible(list[B], list[A]) and not compatible(list[A], list[B])
    assert compatible(list[B], Sequence[A]) and compatible(tuple[B, ...], Sequence[A])
    assert not compatible(list[int], str) and not compatible(dict[str, int], list[int])
    assert compatible(B, Optional[A]) and not compatible(Optional[A], A)
    assert compatible(list, list[A])  # an unparameterized producer is accepted
    assert compatible(dict[str, B], dict[str, A]) and not compatible(dict[str, A], dict[str, B])


def test_element_types():
    assert element_type(list[B]) is B and element_type(Sequence[int]) is int
    assert element_type(tuple[A, ...]) is A and element_type(list) is Any and element_type(Any) is Any
    assert element_type(int) is None and element_type(str) is None and element_type(dict[str, int]) is None
    assert type_name(list[B]) == "list[B]" and type_name(Optional[A]) == "A | NoneType"


def test_progress_is_quiet_and_plain_without_a_terminal(caplog, capsys):
    log = logging.getLogger("brickcraft.test")
    with caplog.at_level(logging.INFO, logger="brickcraft.test"):
        out = list(progress(range(5), desc="things", log=log, every_s=0.0))
    assert out == list(range(5))
    msgs = [r.getMessage() for r in caplog.records]
    assert msgs[0].startswith("things 1/5") and any(m.startswith("things 5/5") for m in msgs)
    assert "\r" not in capsys.readouterr().out


def test_make_context_for_direct_stage_calls(tmp_path):
    ctx = make_context("plan", seed=4, run_dir=tmp_path)
    assert ctx.seed == 4 and ctx.node == "plan" and ctx.index is None and ctx.cycle is None
    assert ctx.run_dir == tmp_path / "plan" and ctx.run_dir.is_dir()
    ctx.add_metrics({"a": 1})
    assert list(ctx.progress([1, 2])) == [1, 2]
