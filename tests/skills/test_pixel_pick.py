"""The pick from pixels (issue #16): grasp choice near neighbours, the whole skill, and its refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from brickcraft.bricks.library import get_brick_type
from brickcraft.bricks.model import Brick
from brickcraft.execution.context import calibration
from brickcraft.execution.picking import WorldArm
from brickcraft.perception.bricks_detect import BrickDetection
from brickcraft.sim.pick_area import LayoutItem, PickAreaConfig, setup_pick_area
from brickcraft.skills.pixel_pick import PixelPick, PixelPickConfig, choose_grasp


def _det(btype: str, x: float, y: float, yaw: float) -> BrickDetection:
    bt = get_brick_type(btype)
    return BrickDetection(btype, "red", np.array([x, y, bt.height_m / 2]), yaw,
                          (bt.length * bt.pitch_m, bt.width * bt.pitch_m), 0.0237, True, 100,
                          np.zeros((1, 1), bool), np.zeros((0, 2)))


def _footprint_points(x: float, y: float, sx: float, sy: float) -> np.ndarray:
    g = np.stack(np.meshgrid(np.linspace(x - sx / 2, x + sx / 2, 9), np.linspace(y - sy / 2, y + sy / 2, 9)), -1)
    return g.reshape(-1, 2)


def test_a_free_brick_is_grasped_across_its_width():
    g, why = choose_grasp(_det("duplo_2x4", 0.45, -0.3, 0.2), np.zeros((0, 2)), PixelPickConfig())
    assert g is not None and why == ""
    assert math.isclose(g.yaw_rad, 0.2, abs_tol=1e-9)
    assert math.isclose(g.opening_m, 0.032 + 2 * 0.008)


def test_a_neighbour_in_the_fingers_way_turns_the_grasp_of_a_square_brick():
    target = _det("duplo_2x2", 0.45, -0.3, 0.0)
    # a neighbour 9 mm beside it along y: the fingers closing along y (yaw 0) would land on it
    blocked_y = _footprint_points(0.45, -0.3 + 0.016 + 0.009 + 0.016, 0.032, 0.032)
    g, _ = choose_grasp(target, blocked_y, PixelPickConfig())
    assert g is not None and math.isclose(abs(g.yaw_rad), math.pi / 2, abs_tol=1e-9)
    # neighbours on both axes: no grasp, and the reason says so
    both = np.concatenate([blocked_y, _footprint_points(0.45 + 0.041, -0.3, 0.032, 0.032)])
    g, why = choose_grasp(target, both, PixelPickConfig())
    assert g is None and "no collision-free grasp" in why


def test_a_2x4_blocked_along_its_width_has_no_grasp():
    target = _det("duplo_2x4", 0.45, -0.3, 0.0)
    g, why = choose_grasp(target, _footprint_points(0.45, -0.3 - 0.041, 0.064, 0.032), PixelPickConfig())
    assert g is None and "neighbour" in why


@pytest.fixture
def world():
    from brickcraft.sim.world import World

    w = World()
    yield w
    w.close()


LAYOUT = [LayoutItem("duplo_2x2", "red", 0.42, -0.30, 0.4), LayoutItem("duplo_2x2", "blue", 0.42 + 0.045, -0.30, 0.0),
          LayoutItem("duplo_2x4", "yellow", 0.52, -0.36, 1.0), LayoutItem("duplo_2x2", "red", 0.56, -0.27, -0.3)]


def _pick(world, btype, color, **cfg):
    setup_pick_area(world, LAYOUT, PickAreaConfig(spares=0), seed=3)
    return PixelPick(PixelPickConfig(**cfg), calibration(world)).run(WorldArm(world), btype, color)


def test_the_pixel_pick_grasps_the_asked_brick_and_parks_it(world):
    out = _pick(world, "duplo_2x4", "yellow")
    assert out.ok, out.reason
    held = world.brick_of[world.held]
    assert (held.type.name, held.color) == ("duplo_2x4", "yellow")
    assert out.estimate is not None and out.grasps == 1 and len(out.localize_s) == 2
    pos, _ = world.brick_pose(held.id)
    assert np.hypot(pos[0] - 0.42, pos[1] - 0.22) < 0.02 and pos[2] > 0.15  # parked out of the workspace view


def test_any_colour_when_none_is_asked(world):
    out = _pick(world, "duplo_2x2", None)
    assert out.ok, out.reason
    assert world.brick_of[world.held].type.name == "duplo_2x2"


def test_an_absent_brick_is_a_perception_refusal(world):
    out = _pick(world, "duplo_2x4", "green")
    assert not out.ok and out.failure == "perception"
    assert "no green duplo_2x4 visible" in out.reason and "yellow duplo_2x4" in out.reason
    assert world.held is None and out.grasps == 0


def test_a_brick_out_of_reach_is_a_grasp_refusal(world):
    out = _pick(world, "duplo_2x4", "yellow", reach_max_m=0.55)  # the yellow one lies 0.63 m from the base
    assert not out.ok and out.failure == "grasp" and "out of the arm's reach" in out.reason


def test_a_fallen_brick_is_a_grasp_refusal(world):
    setup_pick_area(world, LAYOUT[:2], PickAreaConfig(spares=0), seed=3)
    bt = get_brick_type("duplo_2x2")
    world.add_brick(Brick("side", bt, (0, 0, 0), 0, "green"), locked=False, pos_m=[0.55, -0.33, bt.pitch_m + 0.001],
                    quat_xyzw=world.p.getQuaternionFromEuler([math.pi / 2, 0, 0.0]))
    world.step_physics(60)
    out = PixelPick(PixelPickConfig(), calibration(world)).run(WorldArm(world), "duplo_2x2", "green")
    assert not out.ok and out.failure == "grasp" and "fallen over" in out.reason


def test_the_pick_needs_a_pick_area(world):
    with pytest.raises(ValueError, match="needs a pick area"):
        PixelPick(PixelPickConfig(), calibration(world))


def test_a_fallen_match_is_skipped_and_reported_when_another_stands(world):
    setup_pick_area(world, LAYOUT, PickAreaConfig(spares=0), seed=3)
    bt = get_brick_type("duplo_2x2")
    world.add_brick(Brick("side", bt, (0, 0, 0), 0, "red"), locked=False, pos_m=[0.36, -0.38, bt.pitch_m + 0.001],
                    quat_xyzw=world.p.getQuaternionFromEuler([math.pi / 2, 0, 0.0]))
    world.step_physics(60)
    out = PixelPick(PixelPickConfig(), calibration(world)).run(WorldArm(world), "duplo_2x2", "red")
    assert out.ok, out.reason
    assert any("fallen over" in n for n in out.skipped) and "skipped" in out.reason
    assert world.brick_of[world.held].id != "side"


def test_a_2x4_the_plan_closes_along_its_length_is_grasped_that_way():
    g, _ = choose_grasp(_det("duplo_2x4", 0.45, -0.3, 0.2), np.zeros((0, 2)), PixelPickConfig(), across="length",
                        max_opening_m=0.071)
    assert g is not None  # the fingers close along the brick's length: tool yaw a quarter turn from its yaw
    assert math.isclose((g.yaw_rad - 0.2 - math.pi / 2) % math.pi, 0.0, abs_tol=1e-9)
    assert 0.064 < g.opening_m <= 0.071
    g, why = choose_grasp(_det("duplo_2x4", 0.45, -0.3, 0.2), np.zeros((0, 2)), PixelPickConfig(), across="length",
                          max_opening_m=0.060)
    assert g is None and "too long" in why
