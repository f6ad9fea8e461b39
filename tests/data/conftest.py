"""Fixtures of the data tests."""

from __future__ import annotations

import pytest

from brickcraft.data.store import EpisodeStore


@pytest.fixture
def store(tmp_path) -> EpisodeStore:
    return EpisodeStore.create(tmp_path / "ds", (8, 8), creator={"test": True})
