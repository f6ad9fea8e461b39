"""Fixtures of the closed-loop tests."""

from __future__ import annotations

import pytest

from brickcraft.reasoning.plan import AssemblyPlan

from execution_helpers import PYRAMID, PYRAMID_ORDER, row


@pytest.fixture
def pyramid_plan() -> AssemblyPlan:
    return AssemblyPlan.from_order(row(PYRAMID, "pyramid"), PYRAMID_ORDER)
