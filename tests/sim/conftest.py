"""Shared fixtures of the simulator tests."""

from __future__ import annotations

import pytest


@pytest.fixture
def world():
    from brickcraft.sim.world import World

    w = World()
    yield w
    w.close()
