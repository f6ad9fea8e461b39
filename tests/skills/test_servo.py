"""The ``policy=servo`` pixel-geometry baseline: the target from the reference's pixels, depth, calibration and tau."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from brickcraft.bricks.library import get_brick_type
from brickcraft.bricks.tau import Tau
from brickcraft.sim.camera import RENDER_PIXEL_UV, nominal_workspace_camera
from brickcraft.sim.geometry import PLATE_ORIGIN_M
from brickcraft.sim.interface import Calibration
from brickcraft.skills.servo import (backproject_m, box_centre_m, snap_to_grid_xy_m, target_from_pixels,
                                     top_face_centre_m)

CAM = nominal_workspace_camera()
CALIB = Calibration(CAM, tuple(float(v) for v in PLATE_ORIGIN_M), 0.0, 10.0)
D22 = get_brick_type("duplo_2x2")


def test_backprojection_inverts_the_camera_projection():
    rng = np.random.default_rng(0)
    pts = np.asarray(CAM.target_m) + rng.uniform(-0.1, 0.1, (50, 3))
    uv = CAM.project(pts)
    ok = (uv[:, 0] >= 0) & (uv[:, 0] < CAM.width) & (uv[:, 1] >= 0) & (uv[:, 1] < CAM.height)
    pts, uv = pts[ok], uv[ok]
    # back-projection samples pixel (i, j) where the renderer does: (u, v) = (j, i + 1) (RENDER_PIXEL_UV)
    for p, (u, v) in zip(pts, uv):
        i, j = int(v), int(u)
        mask = np.zeros((CAM.height, CAM.width), bool)
        mask[i, j] = True
        depth = np.full(mask.shape, CAM.far_m, np.float32)
        depth[i, j] = CAM.depth_of(p[None])[0]
        back = backproject_m(mask, depth, CALIB)
        assert back.shape == (1, 3)
        # the point and its back-projection lie on one ray through the same pixel at the same depth
        assert np.allclose(CAM.project(back)[0], [j + RENDER_PIXEL_UV[0], i + RENDER_PIXEL_UV[1]], atol=1e-6)
        centre = backproject_m(mask, depth, CALIB, pixel_uv=(0.5, 0.5))  # the old pixel-centre convention
        assert np.allclose(CAM.project(centre)[0], [j + 0.5, i + 0.5], atol=1e-6)
        assert CAM.depth_of(back)[0] == pytest.approx(depth[i, j], abs=1e-6)
    # pixels with nothing hit (far plane) are dropped
    assert backproject_m(np.ones((96, 96), bool), np.full((96, 96), CAM.far_m), CALIB).shape == (0, 3)


def test_centre_estimators_on_synthetic_box_points():
    # a 2x2's visible surfaces from -y: its -y face and its top, centre (0.5, 0.01), top at z = 0.05
    c, top_z, half = np.array([0.5, 0.01]), 0.05, 0.016
    xs = np.linspace(c[0] - half, c[0] + half, 11)
    face = np.array([[x, c[1] - half, z] for x in xs for z in np.linspace(top_z - 0.018, top_z - 0.003, 5)])
    top = np.array([[x, y, top_z] for x in xs for y in np.linspace(c[1] - half, c[1] + half, 5)])
    pts = np.r_[face, top]
    np.testing.assert_allclose(box_centre_m(pts, (0.032, 0.032), top_z), [c[0], c[1], top_z], atol=1e-9)
    t = top_face_centre_m(top + np.array([0, 0, 0.0045]))  # stud-top height: the result is the body top
    np.testing.assert_allclose(t, [c[0], c[1], top_z], atol=1e-9)
    with pytest.raises(ValueError, match="empty"):
        box_centre_m(np.zeros((0, 3)), (0.032, 0.032), top_z)


def test_snap_to_the_stud_grid():
    origin = PLATE_ORIGIN_M
    exact = origin[:2] + np.array([7, 11]) * 0.016 + 0.016  # a 2x2 at cell (7, 11)
    for d in ([0.007, -0.007], [-0.0079, 0.0], [0.0, 0.0]):
        np.testing.assert_allclose(snap_to_grid_xy_m(exact + d, (2, 2), origin, 0.016), exact, atol=1e-12)
    exact4 = origin[:2] + np.array([7 * 0.016 + 0.032, 11 * 0.016 + 0.016])  # a 2x4 at rot 0
    np.testing.assert_allclose(snap_to_grid_xy_m(exact4 + 0.005, (4, 2), origin, 0.016), exact4, atol=1e-12)


def _scene(case, seed: int, jitter: bool):
    from brickcraft.execution.context import calibration
    from brickcraft.sim.build import build_world
    from brickcraft.sim.geometry import brick_pose_m
    from brickcraft.sim.trial import TrialConfig, make_trial

    step = case.plan_step()
    tc = TrialConfig() if jitter else TrialConfig(camera_pos_mm=0.0, camera_ang_deg=0.0)
    world = build_world(make_trial(step.after, seed, tc))
    try:
        for b in step.before:
            world.add_brick(b, locked=True)
        frame = world.render("workspace")
        # TEST ONLY: the segmentation buffer's reference mask stands in for the alignment's M_ref
        mask = frame.mask_of([world.bodies[step.ref.id]])
        true, _ = brick_pose_m(step.tgt, world.offset)
        return step, frame, mask, true, calibration(world)
    finally:
        world.close()


def _errors_mm(skills=("stack", "beside", "stack_offset"), seeds=(100, 101, 102)):
    from brickcraft.execution.cases import seen_cases

    out = {"true_cam": [], "nominal": [], "nominal_snap": [], "top_true_cam": [], "z_pixels": []}
    for skill in skills:
        for case, _ in seen_cases("designs/eval", [skill])[:2]:
            for seed in seeds:
                for jitter in (False, True):
                    step, frame, mask, true, calib = _scene(case, seed, jitter)
                    args = (mask, frame.depth_m)
                    kw = {"tau": step.tau, "ref_brick_type": step.ref.type, "ref_rot": step.ref.rot}
                    p, yaw = target_from_pixels(*args, frame.camera, **kw)
                    assert yaw == pytest.approx(step.tgt.rot * math.pi / 2)
                    out["true_cam"].append(np.linalg.norm(p[:2] - true[:2]) * 1000)
                    out["z_pixels"].append(abs(p[2] - true[2]) * 1000)
                    pt, _ = target_from_pixels(*args, frame.camera, method="top", **kw)
                    out["top_true_cam"].append(np.linalg.norm(pt[:2] - true[:2]) * 1000)
                    if jitter:  # the robot knows only the nominal camera
                        pn, _ = target_from_pixels(*args, calib, **kw)
                        out["nominal"].append(np.linalg.norm(pn[:2] - true[:2]) * 1000)
                        ps, _ = target_from_pixels(*args, calib, snap=True, **kw)
                        out["nominal_snap"].append(np.linalg.norm(ps[:2] - true[:2]) * 1000)
    return {k: np.asarray(v) for k, v in out.items()}


def test_target_from_rendered_pixels_within_a_few_mm():
    e = _errors_mm()
    summary = {k: (round(float(np.median(v)), 2), round(float(v.max()), 2), len(v)) for k, v in e.items()}
    print("servo target error mm (median, max, n):", summary)
    # the camera that took the image: the box-face estimate is within the 3 mm capture
    assert np.median(e["true_cam"]) < 2.5 and e["true_cam"].max() < 4.0
    # the nominal calibration under the trials' camera jitter: a few mm, and exact once snapped to the stud grid
    assert np.median(e["nominal"]) < 6.0 and e["nominal"].max() < 8.0
    assert e["nominal_snap"].max() < 1e-6
    # the plain median of the top-most points is biased along y (grazing top face) and by occluding bricks
    assert np.median(e["top_true_cam"]) > 5.0


def test_tau_offsets_and_types():
    # a reference whose top-face centre is known exactly; tau moves the target in grid units
    c = np.array([0.5, 0.0])
    mask = np.zeros((96, 96), bool)
    depth = np.full((96, 96), CAM.far_m, np.float32)
    top_z = PLATE_ORIGIN_M[2] + 0.0192
    # render-free: put the top face's centre point in its pixel (top method, no face points)
    p = np.array([[c[0], c[1], top_z + 0.0045]])
    (u, v), = CAM.project(p)
    mask[int(v), int(u)] = True
    depth[int(v), int(u)] = CAM.depth_of(p)[0]
    back = backproject_m(mask, depth, CALIB)[0]
    for tau, tgt_rot, dxy in ((Tau(0, 0, 1, 0), 0, (0.0, 0.0)), (Tau(2, 0, 0, 0), 0, (0.032, 0.0)),
                              (Tau(4, 0, 0, 0, "2x4", "2x2"), 0, None), (Tau(0, 0, 1, 1, "2x2", "2x4"), 1, None)):
        ref_t = get_brick_type(f"duplo_{tau.ref_shape}")
        pos, yaw = target_from_pixels(mask, depth, CALIB, tau, ref_t, method="top")
        assert yaw == pytest.approx(tgt_rot * math.pi / 2)
        assert pos[2] == pytest.approx(back[2] - 0.0045 - 0.0192 / 2 + tau.dz * 0.0192, abs=1e-9)
        if dxy is not None:
            np.testing.assert_allclose(pos[:2], back[:2] + np.asarray(dxy), atol=1e-9)
    # a 2x2 beside a 2x4 (tau x = 4): the target's centre is 3 studs right of the 2x4's centre
    pos, _ = target_from_pixels(mask, depth, CALIB, Tau(4, 0, 0, 0, "2x4", "2x2"), get_brick_type("duplo_2x4"),
                                method="top")
    assert pos[0] - back[0] == pytest.approx(3 * 0.016)
    # a 2x4 turned a quarter on a 2x2: its footprint is 2 x 4 along x / y, centred 1 stud further along y
    pos, _ = target_from_pixels(mask, depth, CALIB, Tau(0, 0, 1, 1, "2x2", "2x4"), D22, method="top")
    np.testing.assert_allclose(pos[:2] - back[:2], [0.0, 0.016], atol=1e-9)
    with pytest.raises(ValueError, match="method"):
        target_from_pixels(mask, depth, CALIB, Tau(0, 0, 1, 0), D22, method="nope")
    with pytest.raises(ValueError, match="Calibration"):
        target_from_pixels(mask, depth, CAM, Tau(0, 0, 1, 0), D22, snap=True)


def _staged_world(case, seed: int):
    """A trial world with ``case``'s base built and its target held at the staging pose of ``seed``."""
    from brickcraft.execution.context import step_context
    from brickcraft.execution.staging import draw_staging_pose
    from brickcraft.sim.build import build_world
    from brickcraft.sim.trial import make_trial
    from brickcraft.skills.pick import PickConfig

    step = case.plan_step()
    world = build_world(make_trial(step.after, seed))
    for b in step.before:
        world.add_brick(b, locked=True)
    ctx = step_context(world, step)
    sp = draw_staging_pose(step, ctx.calibration, seed)
    world.teleport_ee(sp.pos_m, sp.yaw_rad, gripper=1.0)
    ee, _ = world.robot.ee_pose()
    world.add_brick(step.tgt, locked=False, pos_m=ee - np.array([0, 0, PickConfig().grasp_z_offset_m]),
                    quat_xyzw=world.p.getQuaternionFromEuler([0, 0, sp.yaw_rad]))
    world.attach(step.tgt.id)
    world.settle(1)
    return world, step, ctx, sp


@pytest.mark.parametrize("skill", ["stack", "beside", "stack_offset"])
def test_servo_policy_places_from_a_staging_pose(skill):
    from brickcraft.execution.cases import seen_cases
    from brickcraft.execution.context import observe
    from brickcraft.execution.staging import start_to_target_xy_m
    from brickcraft.sim.geometry import brick_pose_m
    from brickcraft.skills.servo import ServoPolicy

    case, _ = seen_cases("designs/eval", [skill])[0]
    world, step, ctx, sp = _staged_world(case, 201)
    try:
        pol = ServoPolicy()
        assert pol.handover == "staging" and not pol.privileged and pol.perception["overlay"]["_stage_"] == "overlay.dim"
        obs = observe(world, pol.views, seg=True)
        # TEST ONLY: the segmentation buffer's reference mask as M_ref (the loop hands the alignment's)
        mask = obs.frames["workspace"].mask_of([world.bodies[step.ref.id]])
        obs.frames = {k: type(f)(f.rgb, f.depth_m, None, f.camera) for k, f in obs.frames.items()}  # no seg after
        pol.reset(ctx, obs, mask_ref=mask)
        true, _ = brick_pose_m(step.tgt, world.offset)
        assert start_to_target_xy_m(sp, true) > 0.03  # the start tells nothing: several centimetres off
        assert np.linalg.norm(pol.target_pos_m - true) < 1e-6
        cycles = 0
        while not pol.done and cycles < 300:
            a = pol.act(obs)
            world.step(a)
            cycles += 1
            obs = observe(world, (), seg=False)
        eng = world.engaged().get(step.tgt.id)
        assert eng is not None and tuple(eng[0]) == tuple(step.tgt.pos)
        with pytest.raises(RuntimeError, match="after done"):
            pol.act(obs)
    finally:
        world.close()


def test_servo_without_a_reference_mask_is_a_perception_failure():
    from brickcraft.perception.types import PerceptionError
    from brickcraft.skills.servo import ServoConfig, ServoPolicy
    from brickcraft.skills.stages import ServoPolicyStage

    step = SimpleNamespace(ref=object(), tau=Tau(0, 0, 1, 0), step_id=3)
    ctx = SimpleNamespace(step=step, calibration=CALIB)
    obs = SimpleNamespace(manual=None, frames={})
    with pytest.raises(PerceptionError, match="mask_ref"):
        ServoPolicy().reset(ctx, obs)
    with pytest.raises(ValueError, match="z_from"):
        ServoConfig(z_from="sim")
    with pytest.raises(ValueError, match="waypoints.nope"):
        ServoConfig(waypoints={"nope": 1})
    from brickcraft.engine.context import make_context

    out = ServoPolicyStage(ServoConfig(snap=False)).run(make_context("policy"))
    assert isinstance(out["policy"], ServoPolicy) and out["policy"].cfg.snap is False
