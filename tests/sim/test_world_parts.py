"""The World facade over its parts (scene, grasp, control, sensing, truth): the pre-split names reach them."""

import numpy as np

from brickcraft.bricks.model import Brick
from brickcraft.sim.camera import Lighting, nominal_workspace_camera
from brickcraft.sim.world import (PLATE_RGBA, TABLE_RGBA, Action, Observation, Proprio, World, WorldConfig,
                                  color_rgba)


def test_pre_split_names_still_import():
    assert WorldConfig().substeps == 24
    assert len(PLATE_RGBA) == len(TABLE_RGBA) == 4
    assert color_rgba("red")[3] == 1.0
    # the plain data types come from the world-free interface module
    assert {Action.__module__, Proprio.__module__, Observation.__module__} == {"brickcraft.sim.interface"}


def test_facade_state_is_the_parts_state(world):
    world.add_brick(Brick.make("a", "duplo_2x2", (0, 0, 0)))
    world.spawn_at_feeder(Brick.make("f", "duplo_2x2", (0, 0, 0)))
    assert world.bodies is world.scene.bodies and set(world.bodies) == {"a", "f"}
    assert world.engaged() == world.truth.engaged() == {"a": ((0, 0, 0), 0)}
    pos, _ = world.brick_pose("f")
    world.teleport_ee(pos + np.array([0.0, 0.0, 0.15]), 0.0)
    world.step(Action(pos + np.array([0.0, 0.0, 0.15]), 0.0, 0.0))
    assert world.t == world.control.t == world.cfg.substeps
    assert world._last_target is world.control.last_target
    obs = world.observe(("wrist",))
    assert obs.t == world.t and set(obs.frames) == {"wrist"}
    world.remove_brick("f")
    assert "f" not in world.bodies and world.held is None


def test_setting_camera_lighting_and_offset_reaches_the_parts(world):
    world.add_brick(Brick.make("a", "duplo_2x2", (0, 0, 0)))
    before = world.render("workspace").rgb.astype(int)
    world.camera = nominal_workspace_camera(48, 48)
    assert world.sensing.camera is world.camera and world.render("workspace").rgb.shape[:2] == (48, 48)
    world.camera = nominal_workspace_camera(96, 96)
    world.lighting = Lighting(ambient=0.1, diffuse=0.1)
    assert world.sensing.lighting is world.lighting
    assert np.abs(world.render("workspace").rgb.astype(int) - before).sum() > 0
    world.offset = (2, 3)
    assert world.truth.offset == (2, 3)
    world.add_brick(Brick.make("b", "duplo_2x2", (0, 0, 0)))  # placed at the new offset
    assert world.engaged()["b"] == ((0, 0, 0), 0)


def test_grasp_release_are_logged_at_the_control_clock():
    w = World()
    try:
        w.spawn_at_feeder(Brick.make("t", "duplo_2x2", (0, 0, 0)))
        pos, _ = w.brick_pose("t")
        w.teleport_ee(pos, 0.0, gripper=0.0)
        w.attach("t")
        assert w.held == w.bodies["t"] and w.grasp.held == w.held
        w.step_physics(3)
        w.release_grasp()
        assert w.held is None
        assert w.events[-1] == ("release", 3, w.bodies["t"])
    finally:
        w.close()
