"""Low-poly robot meshes: far fewer triangles, the parts' colours kept, and the same camera picture in substance."""

import os

import numpy as np
import pybullet_data

from brickcraft.sim.lowpoly import lowpoly_meshes, triangle_count


def test_decimated_hand_keeps_its_colours_with_far_fewer_triangles():
    src = os.path.join(pybullet_data.getDataPath(), "franka_panda", "meshes", "visual", "link5.obj")
    parts = lowpoly_meshes(src)
    assert len(parts) >= 2  # white shell and dark ring stay separate visuals
    shades = sorted(round(rgba[0], 2) for _, rgba in parts)
    assert shades[0] < 0.5 < shades[-1]
    low = sum(triangle_count(p) for p, _ in parts)
    assert low * 5 < triangle_count(src)
    assert lowpoly_meshes(src) == parts  # cached, same paths


def test_low_detail_world_renders_the_same_scene():
    from dataclasses import replace

    from brickcraft.bricks.model import Brick
    from brickcraft.sim.world import World, WorldConfig

    frames = {}
    for detail in ("full", "low"):
        with World(replace(WorldConfig(), visual_detail=detail)) as w:
            w.add_brick(Brick.make("a", "duplo_2x2", (0, 0, 0)))
            frames[detail] = (w.render("workspace"), w.render("wrist"))
    for full, low in zip(frames["full"], frames["low"]):
        assert np.abs(full.rgb.astype(int) - low.rgb.astype(int)).mean() < 4.0
        assert np.abs(full.depth_m - low.depth_m).mean() < 0.01
