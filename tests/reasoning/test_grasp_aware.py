"""Grasp-aware operability and the reach skill set (issue 17)."""

from __future__ import annotations

import pytest

from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.tau import get_skill_set
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.planner import PlanningError, plan_assembly


def test_the_axes_tried_put_a_2x4s_width_first_and_drop_what_the_gripper_cannot_span():
    cfg = PlannerConfig()
    assert cfg.grasp_axes((0.032, 0.032)) == ("y", "x")  # square: the preferred axis first
    assert cfg.grasp_axes((0.064, 0.032)) == ("y", "x")  # a 2x4 at rot 0: across its width (y), then its length
    assert cfg.grasp_axes((0.032, 0.064)) == ("x", "y")  # turned: its width lies along x
    assert PlannerConfig(max_opening_m=0.06).grasp_axes((0.064, 0.032)) == ("y",)  # too long to close along x
    assert PlannerConfig(grasp_choice="fixed").grasp_axes((0.032, 0.064)) == ("y",)
    with pytest.raises(ValueError, match="grasp_choice"):
        PlannerConfig(grasp_choice="sometimes")


def test_a_2x4_between_neighbours_along_its_width_is_placed_closed_along_its_length():
    s = Structure((Brick.make("a", "duplo_2x2", (0, 0, 0)), Brick.make("t", "duplo_2x4", (0, 2, 0)),
                   Brick.make("c", "duplo_2x2", (0, 4, 0))), (24, 24), "sandwich")
    plan = plan_assembly(s, PlannerConfig(skills="general"))
    # the last brick has a neighbour along y on at least one side: its fingers close along x (the free axis)
    assert plan.steps[-1].grasp_axis == "x"
    with pytest.raises(PlanningError):  # fingers fixed along y: the row along y deadlocks
        plan_assembly(s, PlannerConfig(skills="general", grasp_choice="fixed"))


def test_the_reach_set_places_a_bridge_pier_relative_to_the_other():
    pier = lambda i, x: Brick.make(i, "duplo_2x2", (x, 0, 0))  # noqa: E731
    # two piers 2 studs apart and a deck resting on both: the second pier touches nothing when it is placed
    s = Structure((pier("p1", 0), pier("p2", 4), Brick.make("deck", "duplo_2x4", (1, 0, 1))), (24, 24), "bridge")
    with pytest.raises(PlanningError, match="connectivity"):
        plan_assembly(s, PlannerConfig(skills="general"))
    plan = plan_assembly(s, PlannerConfig(skills="reach"))
    assert plan.order[-1] == "deck" and plan.steps[1].ref.id in ("p1", "p2")
    assert get_skill_set("reach").reach > 0 and not get_skill_set("general").reach
