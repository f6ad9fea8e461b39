"""Shared fixtures: one simulated world for scene rendering and one reference renderer per test session."""

import numpy as np
import pytest


@pytest.fixture(scope="session")
def scenes():
    from brickcraft.perception.scenes import SceneGenerator

    gen = SceneGenerator()
    yield gen
    gen.close()


@pytest.fixture(scope="session")
def renderer():
    from brickcraft.perception.render import ReferenceRenderer

    r = ReferenceRenderer()
    yield r
    r.close()


@pytest.fixture
def rng():
    return np.random.default_rng(1234)
