import numpy as np
import pybullet as p

from brickcraft.bricks.model import Brick
from brickcraft.sim.camera import nominal_workspace_camera
from brickcraft.sim.geometry import (PLATE_ORIGIN_M, brick_aabb_m, brick_pose_m, grid_pose_from_world,
                                     quat_yaw_rad)


def test_brick_pose_and_aabb_follow_the_grid():
    b = Brick.make("a", "duplo_2x4", (1, 2, 1), rot=1)
    pos, quat = brick_pose_m(b, offset_studs=(3, 0))
    lo, hi = brick_aabb_m(b, offset_studs=(3, 0))
    assert np.allclose(lo, PLATE_ORIGIN_M + [4 * 0.016, 2 * 0.016, 0.0192])
    assert np.allclose(hi - lo, [2 * 0.016, 4 * 0.016, 0.0192])  # odd rot swaps the footprint
    assert np.allclose(pos, (lo + hi) / 2)
    assert np.isclose(quat_yaw_rad(quat), np.pi / 2)
    cell, rot, err, yaw_err = grid_pose_from_world(pos + [0.001, 0, 0], np.pi / 2 + 0.01, (4, 2))
    assert cell == (4, 2, 1) and rot == 1 and np.isclose(err[0], 0.001) and np.isclose(yaw_err, 0.01)


def test_camera_matrices_match_pybullet_and_project_the_target_to_the_centre():
    cam = nominal_workspace_camera(96, 96)
    assert np.allclose(cam.view_matrix(), p.computeViewMatrix(cam.eye_m, cam.target_m, cam.up), atol=1e-6)
    assert np.allclose(cam.projection_matrix(), p.computeProjectionMatrixFOV(cam.fov_deg, 1.0, cam.near_m, cam.far_m),
                       atol=1e-6)
    assert np.allclose(cam.project(np.array([cam.target_m])), [[48, 48]])
    assert cam.eye_m[1] < cam.target_m[1]  # table side, -y


def test_rendered_brick_is_where_the_camera_projects_it(world):
    b = Brick.make("a", "duplo_2x2", (2, 0, 0), color="red")
    body = world.add_brick(b)
    frame = world.render("workspace")
    assert frame.rgb.shape == (96, 96, 3) and frame.depth_m.dtype == np.float32 and frame.seg.dtype == np.int32
    u, v = world.camera.project(brick_pose_m(b, world.offset)[0][None])[0]
    assert frame.seg[int(v), int(u)] == body
    mask = frame.mask_of([body])
    assert 20 < mask.sum() < 400
    d_true = world.camera.depth_of(brick_pose_m(b, world.offset)[0][None])[0]
    assert abs(frame.depth_m[int(v), int(u)] - d_true) < 0.02


def test_jitter_is_seeded_and_small():
    cam = nominal_workspace_camera()
    a = cam.jittered(np.random.default_rng(1), 5.0, 2.0)
    b = cam.jittered(np.random.default_rng(1), 5.0, 2.0)
    assert a == b and a != cam
    assert np.max(np.abs(np.subtract(a.eye_m, cam.eye_m))) <= 0.005
