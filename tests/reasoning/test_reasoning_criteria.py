"""Each removal criterion on hand-built cases."""

from brickcraft.bricks import Brick, Structure, get_skill_set
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.criteria import observable_in, operable_in, references_in
from brickcraft.reasoning.planner import plan_assembly


def S(*bricks, baseplate=(24, 24)):
    return Structure(tuple(bricks), baseplate, "t")


def test_brick_under_another_is_not_removable():
    s = S(Brick.make("low", "duplo_2x2", (4, 4, 0)), Brick.make("top", "duplo_2x2", (4, 4, 1)))
    assert operable_in(s, "low") == ["top"]           # its way up is blocked
    assert operable_in(s, "top") == []
    assert references_in(s, "low", get_skill_set("paper")) == []  # nothing it could be placed relative to
    plan = plan_assembly(s, PlannerConfig(skills="general"))
    assert plan.order == ("low", "top")


def test_brick_flanked_along_grasp_axis_is_not_operable():
    t = Brick.make("t", "duplo_2x2", (4, 4, 0))
    along_y = S(t, Brick.make("n", "duplo_2x2", (4, 2, 0)), Brick.make("s", "duplo_2x2", (4, 6, 0)))
    along_x = S(t, Brick.make("w", "duplo_2x2", (2, 4, 0)), Brick.make("e", "duplo_2x2", (6, 4, 0)))
    assert sorted(operable_in(along_y, "t")) == ["n", "s"]
    assert operable_in(along_x, "t") == []
    x_grasp = PlannerConfig(grasp_axis="x")
    assert sorted(operable_in(along_x, "t", x_grasp)) == ["e", "w"]
    assert operable_in(along_y, "t", x_grasp) == []
    # a brick two layers above, not touching, still blocks the vertical swept volume
    above = S(t, Brick.make("p", "duplo_2x4", (6, 4, 0), 1), Brick.make("q", "duplo_2x4", (6, 4, 1), 1),
              Brick.make("r", "duplo_2x4", (3, 4, 2)))
    assert operable_in(above, "t") == ["r"]


def test_occluded_brick_is_not_observable():
    t = Brick.make("t", "duplo_2x2", (3, 4, 0))
    low_wall = [Brick.make("w1", "duplo_2x4", (2, 1, 0))]  # one stud of gap in front of t (fingers fit)
    high_wall = low_wall + [Brick.make("w2", "duplo_2x4", (2, 1, 1)), Brick.make("w3", "duplo_2x4", (2, 1, 2))]
    cfg = PlannerConfig()
    hidden = observable_in(S(t, *high_wall), "t", cfg)
    seen = observable_in(S(t, *low_wall), "t", cfg)
    alone = observable_in(S(t), "t", cfg)
    assert hidden < cfg.visible_fraction <= seen < alone == 1.0
    assert operable_in(S(t, *high_wall), "t") == []  # only the line of sight is blocked


def test_camera_behind_sees_the_other_side():
    t = Brick.make("t", "duplo_2x2", (3, 4, 0))
    wall = [Brick.make(f"w{z}", "duplo_2x4", (2, 1, z)) for z in range(3)]
    back = PlannerConfig(camera_eye_m=(0.0, 0.45, 0.25))
    assert observable_in(S(t, *wall), "t", back) == 1.0
