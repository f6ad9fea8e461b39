"""Shared helpers of the simulator tests."""

from __future__ import annotations

import pytest

from brickcraft.reasoning.plan import AssemblyPlan

from sim_helpers import PYRAMID, PYRAMID_ORDER, row  # noqa: E402,F401  (re-exported)


@pytest.fixture
def pyramid_plan() -> AssemblyPlan:
    return AssemblyPlan.from_order(row(PYRAMID, "pyramid"), PYRAMID_ORDER)


@pytest.fixture
def world():
    from brickcraft.sim.world import World

    w = World()
    yield w
    w.close()
