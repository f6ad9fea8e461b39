"""Shared helpers of the simulator tests."""

from __future__ import annotations

import pytest

from brickcraft.bricks.model import Brick, Structure
from brickcraft.reasoning.plan import AssemblyPlan

PYRAMID = [(0, 0, 0), (2, 0, 0), (4, 0, 0), (1, 0, 1), (3, 0, 1), (2, 0, 2)]
PYRAMID_ORDER = [("b0", None), ("b1", "b0"), ("b2", "b1"), ("b3", "b0"), ("b4", "b3"), ("b5", "b3")]


def row(positions, name="s", type_="duplo_2x2") -> Structure:
    return Structure(tuple(Brick.make(f"b{i}", type_, p) for i, p in enumerate(positions)), name=name)


@pytest.fixture
def pyramid_plan() -> AssemblyPlan:
    return AssemblyPlan.from_order(row(PYRAMID, "pyramid"), PYRAMID_ORDER)


@pytest.fixture
def world():
    from brickcraft.sim.world import World

    w = World()
    yield w
    w.close()
