"""Fixtures of the diffusion-policy tests."""

from __future__ import annotations

import pytest
import torch
from diffusion_synth import TAU_A, TAU_B, synthetic_episode

from brickcraft.skills.diffusion import EpisodeDataset


@pytest.fixture
def two_tau_dataset() -> EpisodeDataset:
    """Six episodes, three per tau."""
    return EpisodeDataset([synthetic_episode(TAU_A if i % 2 == 0 else TAU_B, seed=i) for i in range(6)])


@pytest.fixture(autouse=True)
def _few_threads():
    prev = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(prev)
