import numpy as np
from dataclasses import replace

from brickcraft.bricks.model import Brick
from brickcraft.sim.world import World, WorldConfig
from brickcraft.sim.privileged import Privileged
from brickcraft.skills.pick import PickConfig, pick


def test_pick_from_the_feeder_holds_the_brick_at_its_width(world):
    world.spawn_at_feeder(Brick.make("t", "duplo_2x4", (0, 0, 0)))
    res = pick(Privileged(world), "t", PickConfig(), np.random.default_rng(0))
    assert res.ok, res.reason
    assert not res.discard
    assert world.held == world.bodies["t"]
    assert abs(res.opening_m - 0.032) < 0.004
    z0 = world.brick_pose("t")[0][2]
    world.step(__import__("brickcraft.sim.world", fromlist=["Action"]).Action(
        world.robot.ee_pose()[0] + [0, 0, 0.03], world._last_target[1], 1.0))
    assert world.brick_pose("t")[0][2] > z0 + 0.02  # moves with the gripper


def test_pick_postcondition_catches_a_dropped_brick():
    # a grip too weak for the brick's weight: it slips out while lifting
    w = World(replace(WorldConfig(), grasp_force_n=0.02))
    try:
        w.spawn_at_feeder(Brick.make("t", "duplo_2x2", (0, 0, 0)))
        res = pick(Privileged(w), "t", PickConfig(), np.random.default_rng(0))
        assert not res.ok
        assert "not held" in res.reason or "lift" in res.reason
        assert w.held is None
        assert not res.discard  # it fell back onto the feeder, upright and reachable: try again
    finally:
        w.close()


def test_pick_precondition_rejects_an_unreachable_brick(world):
    world.add_brick(Brick.make("far", "duplo_2x2", (0, 0, 0)), locked=False, pos_m=[1.2, 0.0, 0.01])
    res = pick(Privileged(world), "far")
    assert not res.ok and "reach" in res.reason
    assert res.discard  # beyond reach_max_m: the runner takes it away, the feeder supplies a fresh one


def test_lifting_a_locked_brick_pulls_it_off_against_the_clutch(world):
    # grasp force (40 N) exceeds the 2x2's clutch (16 N): a pick of a clicked-in brick frees it
    world.add_brick(Brick.make("base", "duplo_2x4", (0, 0, 0)))
    world.add_brick(Brick.make("top", "duplo_2x2", (0, 0, 1)))
    res = pick(Privileged(world), "top", PickConfig(), np.random.default_rng(0))
    assert res.ok, res.reason
    assert "top" not in world.engaged() and world.engaged().get("base") == ((0, 0, 0), 0)
    assert any(e.kind == "break" for e in world.interlock.events)


def test_pick_refuses_a_brick_that_is_not_upright(world):
    # a brick that fell over (here: upside down): a top grasp would hold it skewed, so the pre-condition says no
    side = world.p.getQuaternionFromEuler([np.pi, 0.0, 0.0])
    world.add_brick(Brick.make("t", "duplo_2x2", (0, 0, 0)), locked=False, pos_m=[0.5, 0.2, 0.03], quat_xyzw=side)
    world.settle(5)
    res = pick(Privileged(world), "t", PickConfig(), np.random.default_rng(0))
    assert not res.ok and "not upright" in res.reason and res.cycles == 0  # refused before any motion
    assert world.held is None
    assert res.discard  # a fallen brick is discarded, not grasped skewed
