import numpy as np
import pytest

from brickcraft.bricks.model import Brick
from brickcraft.execution.trial import hold_in_hand
from brickcraft.sim.privileged import Privileged
from brickcraft.sim.geometry import STUD_HEIGHT_M, brick_pose_m
from brickcraft.sim.trajectory import Waypoint, run_waypoints


def press(world, brick, dx_m):
    """Hold ``brick`` above its grid pose shifted by dx, lower it onto the studs and press."""
    hold_in_hand(Privileged(world), brick)
    centre, _ = brick_pose_m(brick, world.offset)
    ee = world.robot.ee_pose()[0]
    off = ee - world.brick_pose(brick.id)[0]
    tgt = centre + off + np.array([dx_m, 0.0, 0.0])
    yaw = world._last_target[1]
    run_waypoints(world, [Waypoint(tgt + [0, 0, STUD_HEIGHT_M + 0.006], yaw, 1.0, 0.08),
                          Waypoint(tgt - [0, 0, 0.0015], yaw, 1.0, 0.02, hold=3),
                          Waypoint(tgt - [0, 0, 0.0015], yaw, 0.0, 0.02, hold=2),
                          Waypoint(tgt + [0, 0, 0.05], yaw, 0.0, 0.2)])
    world.settle(2)


@pytest.mark.parametrize("pos", [(2, 0, 0), (0, 0, 1)])
def test_aligned_press_engages_at_the_grid_pose(world, pos):
    world.add_brick(Brick.make("base", "duplo_2x2", (0, 0, 0)))
    b = Brick.make("t", "duplo_2x2", pos)
    press(world, b, 0.0)
    assert world.engaged().get("t") == (pos, 0)
    assert np.allclose(world.brick_pose("t")[0], brick_pose_m(b, world.offset)[0], atol=5e-4)
    assert world.engaged()["base"] == ((0, 0, 0), 0)


def test_five_mm_off_rests_on_the_studs_unengaged(world):
    world.add_brick(Brick.make("base", "duplo_2x2", (0, 0, 0)))
    b = Brick.make("t", "duplo_2x2", (0, 0, 1))
    press(world, b, 0.005)
    assert "t" not in world.engaged()
    z_seated = brick_pose_m(b, world.offset)[0][2]
    assert world.brick_pose("t")[0][2] > z_seated + 0.5 * STUD_HEIGHT_M  # sits on the studs


def _pull(world, brick_id, force_n, steps=24):
    for _ in range(steps):
        world.push(brick_id, [0.0, 0.0, force_n])
        world.step_physics(1)


def test_lock_survives_a_pull_below_the_clutch_and_breaks_above(world):
    world.add_brick(Brick.make("base", "duplo_2x4", (0, 0, 0)))  # 8 studs on the plate: twice the top's clutch
    top = world.add_brick(Brick.make("top", "duplo_2x2", (0, 0, 1)))
    clutch = 4 * world.cfg.interlock.clutch_per_stud_n
    assert [c.studs for c in world.interlock.connections if c.child == top] == [4]
    _pull(world, "top", 0.7 * clutch)
    assert world.engaged().get("top") == ((0, 0, 1), 0)
    _pull(world, "top", 1.5 * clutch)
    assert "top" not in world.engaged()
    assert world.engaged().get("base") == ((0, 0, 0), 0)  # the base's own 8-stud connection held
    assert any(e.kind == "break" and e.child == top for e in world.interlock.events)
    world.step_physics(24)  # free again: it falls back onto the studs, unengaged
    assert "top" not in world.engaged()


def test_pressing_an_unsupported_cantilever_breaks_it(world):
    world.add_brick(Brick.make("base", "duplo_2x2", (0, 0, 0)))
    world.add_brick(Brick.make("over", "duplo_2x2", (1, 0, 1)))  # half over nothing, 2 studs held
    corner = world.brick_pose("over")[0] + [0.014, 0.0, 0.0096]  # on top of the overhanging end
    for _ in range(8):
        world.push("over", [0.0, 0.0, -2.0], corner)
        world.step_physics(1)
    assert world.engaged().get("over") == ((1, 0, 1), 0)  # a light touch holds
    for _ in range(8):
        world.push("over", [0.0, 0.0, -20.0], corner)
        world.step_physics(1)
    assert "over" not in world.engaged() and "base" in world.engaged()
