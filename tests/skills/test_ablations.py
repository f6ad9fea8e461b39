"""The learned skill's input ablations (issue #15's controls): what each replaces, and only that."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from brickcraft.bricks.library import get_brick_type
from brickcraft.bricks.tau import Tau, skill_name
from brickcraft.skills.ablations import BLANK_LEVEL, Ablations, blank_manual, check_ablations, wrong_tau
from brickcraft.skills.learned import LearnedConfig


def _step(dx, dy, dz, ref_type="duplo_2x4", rot=0):
    ref = SimpleNamespace(type=get_brick_type(ref_type), rot=rot)
    shape = ref_type.split("_")[1]
    return SimpleNamespace(tau=Tau(dx, dy, dz, 0, shape, "2x2"), ref=ref)


@pytest.mark.parametrize("vec", [(0, 0, 1), (1, 0, 1), (0, -1, 1), (2, 0, 0), (0, 2, 0), (-4, 0, 0)])
def test_wrong_tau_is_always_another_skill_with_the_shape_flags_kept(vec):
    step = _step(*vec)
    out = wrong_tau(step)
    assert out[4:] == step.tau.paper()[4:]
    assert skill_name(Tau(*out[:4], "2x4", "2x2")) != skill_name(step.tau)


def test_wrong_tau_beside_uses_the_references_extent_along_x():
    assert wrong_tau(_step(1, 0, 1, "duplo_2x4", rot=0))[:4] == [4, 0, 0, 0]
    assert wrong_tau(_step(1, 0, 1, "duplo_2x4", rot=1))[:4] == [2, 0, 0, 0]


def test_blank_manual_is_uniform_and_keeps_the_shape():
    img = np.random.default_rng(0).integers(0, 255, (24, 32, 3), dtype=np.uint8)
    out = blank_manual(img)
    assert out.shape == img.shape and out.dtype == np.uint8 and np.all(out == BLANK_LEVEL)


def test_ablations_apply_only_to_their_own_input():
    step = _step(0, 0, 1)
    img = np.full((8, 8, 3), 7, np.uint8)
    none = Ablations([])
    assert not none and none.tau(step).tolist() == step.tau.paper() and none.manual(img) is img
    tau_only = Ablations(["wrong_tau"])
    assert tau_only.tau(step).tolist() != step.tau.paper() and tau_only.manual(img) is img
    blank_only = Ablations(["blank_manual"])
    assert blank_only.tau(step).tolist() == step.tau.paper() and np.all(blank_only.manual(img) == BLANK_LEVEL)
    assert blank_only.look(img) is img
    look_only = Ablations(["blank_look"])
    assert look_only.manual(img) is img and np.all(look_only.look(img) == BLANK_LEVEL)


def test_unknown_ablation_is_refused_by_name():
    with pytest.raises(ValueError, match="unknown ablation.*wrong_taw.*known"):
        check_ablations(["wrong_taw"])
    with pytest.raises(ValueError, match="blank"):
        LearnedConfig(ablations=["blank"])
    assert LearnedConfig(ablations="wrong_tau").ablations == ["wrong_tau"]
