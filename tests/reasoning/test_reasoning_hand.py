"""Operability with the hand: the palm box sweeps up with the brick and must miss taller neighbours."""

from brickcraft.bricks import Brick, Structure
from brickcraft.reasoning.config import PlannerConfig, brick_boxes_m
from brickcraft.reasoning.criteria import operable_in, swept_boxes
from brickcraft.reasoning.evalset import make_eval_set


def tower_beside(layers: int) -> Structure:
    """A 2x2 target on the plate at x = 4 with a ``layers``-high 2x2 tower at x = 2 (beside along x)."""
    bricks = [Brick.make(f"t{k}", "duplo_2x2", (2, 0, k)) for k in range(layers)]
    return Structure(tuple(bricks) + (Brick.make("tgt", "duplo_2x2", (4, 0, 0)),), (24, 24), "beside")


def test_palm_blocks_a_placement_beside_a_tall_tower():
    tall = tower_beside(5)  # top 96 mm: above the palm, which starts ~75 mm above the grasp point
    assert operable_in(tall, "tgt") == ["t4"]
    assert operable_in(tall, "tgt", PlannerConfig(hand=False)) == []  # fingers alone miss it (along x)
    low = tower_beside(3)  # top 57.6 mm: under the palm
    assert operable_in(low, "tgt") == []


def test_palm_box_follows_the_config():
    box = brick_boxes_m(tower_beside(1))[1]
    sw = swept_boxes(box, PlannerConfig())
    assert sw.shape == (4, 2, 3)
    palm = sw[3]
    assert abs((palm[1, 1] - palm[0, 1]) / 2 - 0.106) < 1e-9  # long side along the grasp axis (y)
    assert abs((palm[1, 0] - palm[0, 0]) / 2 - 0.036) < 1e-9
    assert abs(palm[0, 2] - (box[1, 2] - 0.0056 + 0.075)) < 1e-9
    assert swept_boxes(box, PlannerConfig(hand=False)).shape == (3, 2, 3)
    x_grasp = swept_boxes(box, PlannerConfig(grasp_axis="x"))[3]
    assert abs((x_grasp[1, 0] - x_grasp[0, 0]) / 2 - 0.106) < 1e-9


def test_eval_set_next_steps_are_operable_with_the_hand():
    cases = make_eval_set(0, per_split=2)
    assert len(cases) == 12
    for c in cases:
        after = c.structure.with_brick(c.target)
        assert operable_in(after, c.target.id) == [], c.name
