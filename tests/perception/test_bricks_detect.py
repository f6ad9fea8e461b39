"""Brick detection from one RGB-D view (issue #16): pose, type, colour, fallen bricks, the pixel convention."""

from __future__ import annotations

import math

import numpy as np
import pytest

from brickcraft.bricks.model import Brick
from brickcraft.bricks.library import get_brick_type
from brickcraft.perception.bricks_detect import backproject_image, classify_color, detect_bricks, palette
from brickcraft.sim.geometry import quat_yaw_rad
from brickcraft.sim.pick_area import PickAreaConfig, draw_layout, setup_pick_area


@pytest.fixture
def world():
    from brickcraft.sim.world import World

    w = World()
    yield w
    w.close()


def _nearest(dets, pos):
    return min(dets, key=lambda d: float(np.hypot(*(d.pos_m[:2] - pos[:2]))))


def test_every_brick_of_an_exactly_calibrated_view_is_found_with_its_pose_type_and_colour(world):
    needed = [("duplo_2x2", c) for c in ("red", "blue", "light_grey", "dark_grey", "white")] + \
        [("duplo_2x4", c) for c in ("yellow", "green", "orange")]
    cfg = PickAreaConfig(spares=0, camera_pos_mm=0.0, camera_ang_deg=0.0)
    items = draw_layout(needed, 4, cfg)
    area = setup_pick_area(world, items, cfg, seed=4)
    f = world.render("pick")
    det = detect_bricks(f.rgb, f.depth_m, area.nominal_camera, 0.0, cfg.bounds_m())
    assert len(det.bricks) == len(items)
    assert det.seconds < 1.0
    for bid, it in zip(area.ids, items):
        pos, q = world.brick_pose(bid)
        d = _nearest(det.bricks, pos)
        assert (d.type, d.color, d.upright) == (it.type, it.color, True)
        assert np.hypot(*(d.pos_m[:2] - pos[:2])) < 0.002  # 3.4 mm pixels, top-down
        period = math.pi / 2 if it.type == "duplo_2x2" else math.pi
        assert abs((d.yaw_rad - quat_yaw_rad(q) + period / 2) % period - period / 2) < math.radians(4)


def test_a_brick_on_its_side_is_seen_as_fallen_over(world):
    cfg = PickAreaConfig(spares=0, camera_pos_mm=0.0, camera_ang_deg=0.0)
    area = setup_pick_area(world, [], cfg, seed=0)
    bt = get_brick_type("duplo_2x2")
    world.add_brick(Brick("side", bt, (0, 0, 0), 0, "red"), locked=False, pos_m=[0.45, -0.32, bt.pitch_m + 0.001],
                    quat_xyzw=world.p.getQuaternionFromEuler([math.pi / 2, 0, 0.3]))
    world.step_physics(60)
    f = world.render("pick")
    (d,) = detect_bricks(f.rgb, f.depth_m, area.nominal_camera, 0.0, cfg.bounds_m()).bricks
    assert not d.upright and d.type is None and d.color == "red"
    assert "fallen over" in d.describe()


def test_backprojection_uses_the_renderers_pixel_sampling(world):
    # a point rendered at pixel (i, j) back-projects onto itself: the measured (j, i + 1) convention
    cfg = PickAreaConfig(spares=0, camera_pos_mm=0.0, camera_ang_deg=0.0)
    area = setup_pick_area(world, [], cfg, seed=0)
    f = world.render("pick")
    pts = backproject_image(f.depth_m, area.nominal_camera)
    centre = pts[54:74, 54:74].reshape(-1, 3)
    assert np.allclose(centre[:, 2], 0.0, atol=2e-4)  # the table is the plane z = 0
    uv = area.nominal_camera.project(pts[64:65, 64:65].reshape(-1, 3))[0]
    assert np.allclose(uv, (64.0, 65.0), atol=1e-3)


def test_a_saturated_white_brick_stays_white():
    pal = palette(["white", "light_grey", "yellow"])
    shade = np.full(3, 1.3)  # bright light: the camera clips white at 1
    observed = np.clip(np.asarray(pal["white"]) * shade, 0, 1)
    assert classify_color(observed, shade, pal) == "white"
    assert classify_color(np.asarray(pal["light_grey"]) * 0.8, np.full(3, 0.8), pal) == "light_grey"
