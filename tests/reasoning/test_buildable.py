"""The gripper model's buildability oracle (brickcraft.reasoning.buildable) and the tier generator's use of it."""

import numpy as np
import pytest

from brickcraft.bricks.model import Brick, Structure
from brickcraft.reasoning.buildable import check_buildable
from brickcraft.reasoning.config import PlannerConfig, brick_boxes_m
from brickcraft.reasoning.criteria import operability_blockers
from brickcraft.reasoning.tiers import design_problems, generate_tier


def _s(*bricks, name: str = "x") -> Structure:
    return Structure(tuple(Brick.make(*b) for b in bricks), (12, 12), name)


# four 2x4s around a 2x2 hole, each end against the next one's side
PINWHEEL = [("b1", "duplo_2x4", (0, 0, 0), 0, "red"), ("b2", "duplo_2x4", (4, 0, 0), 1, "red"),
            ("b3", "duplo_2x4", (2, 4, 0), 0, "red"), ("b4", "duplo_2x4", (0, 2, 0), 1, "red")]


def test_pinwheel_of_four_2x4_is_not_buildable_and_names_the_blocked_bricks():
    r = check_buildable(_s(*PINWHEEL))
    assert not r.buildable and r.order == ()
    # whichever brick comes last has both neighbours in place: blocked along x and along y
    assert set(r.blocked) == {"b1", "b2", "b3", "b4"}
    assert all("along x hit" in w and "along y hit" in w for w in r.blocked.values())
    assert "b1 (" in r.message()


def test_pinwheel_blocking_is_the_planners_geometry():
    # the oracle's verdict rests on the planner's own swept volumes: b1 is blocked by b2 along x, b4 along y
    s = _s(*PINWHEEL)
    boxes, cfg = brick_boxes_m(s), PlannerConfig()
    assert list(operability_blockers(boxes, 0, np.arange(4), cfg, "x")) == [1]
    assert list(operability_blockers(boxes, 0, np.arange(4), cfg, "y")) == [3]


def test_an_open_ring_and_simple_designs_are_buildable():
    # the pinwheel with one 2x4 shortened to a 2x2 (a door): the ring is open, some order exists
    door = PINWHEEL[:2] + [("b3", "duplo_2x2", (4, 4, 0), 0, "red")] + PINWHEEL[3:]
    r = check_buildable(_s(*door))
    assert r.buildable and sorted(r.order) == ["b1", "b2", "b3", "b4"] and len(r.axes) == 4
    stack = check_buildable(_s(("b1", "duplo_2x4", (0, 0, 0), 0, "red"), ("b2", "duplo_2x2", (1, 0, 1), 0, "blue")))
    assert stack.buildable and stack.order == ("b1", "b2")
    assert check_buildable(_s()).buildable


def test_every_placed_brick_is_supported_and_the_order_respects_it():
    # a bridge deck on two piers, a post on the deck: nothing is placed before a brick it stands on
    s = _s(("b1", "duplo_2x2", (0, 0, 0), 0, "red"), ("b2", "duplo_2x2", (4, 0, 0), 0, "red"),
           ("b4", "duplo_2x2", (2, 0, 2), 0, "blue"), ("b3", "duplo_2x4", (1, 0, 1), 0, "blue"))
    r = check_buildable(s)
    assert r.buildable
    assert r.order.index("b3") > min(r.order.index("b1"), r.order.index("b2"))
    assert r.order.index("b4") > r.order.index("b3")


def test_an_unstable_design_is_not_buildable():
    # a staircase of 2x4s, each on one stud column of the one below, 6 layers: the top one tears it off
    # (utilization 1.10 in the stability LP); with one layer fewer it stands (0.71)
    stair = [("b1", "duplo_2x2", (0, 0, 0), 0, "red")] + [
        (f"b{k + 1}", "duplo_2x4", (1 + 3 * (k - 1), 0, k), 0, "red") for k in range(1, 6)]
    big = Structure(tuple(Brick.make(*b) for b in stair), (24, 24), "stair")
    r = check_buildable(big)
    assert not r.buildable and r.blocked == {"b6": "the structure is not stable once it is placed"}
    assert check_buildable(Structure(big.bricks[:5], (24, 24), "stair5")).buildable


def test_too_many_bricks_is_refused():
    bricks = [(f"b{i}", "duplo_2x2", (2 * (i % 6), 2 * (i // 6), 0), 0, "red") for i in range(25)]
    with pytest.raises(ValueError, match="at most"):
        check_buildable(Structure(tuple(Brick.make(*b) for b in bricks), (12, 12), "big"))


def test_design_problems_rejects_the_pinwheel_with_the_bricks_named():
    probs = design_problems(_s(*PINWHEEL, ("b5", "duplo_2x4", (1, 1, 1), 0, "red")))
    assert len(probs) == 1 and probs[0].startswith("not buildable with the gripper in any order")
    assert "b1 (fingers closing along" in probs[0]
    assert design_problems(_s(*PINWHEEL), buildable=False) == []


@pytest.mark.parametrize("tier", [3, 4])
def test_generator_never_emits_an_unbuildable_design(tier):
    for seed in (5, 31):
        for d in generate_tier(tier, seed, 12):
            r = check_buildable(d)
            assert r.buildable, (d.name, r.message())
