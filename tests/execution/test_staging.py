"""The staging-pose distribution of issue #15: seeded, independent of the target's x/y, bounded, yaw window."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from brickcraft.bricks.model import Brick, Structure
from brickcraft.execution.context import TABLE_HEIGHT_M
from brickcraft.execution.staging import (StagingConfig, designed_top_z_m, distance_summary, draw_staging_pose,
                                          seating_yaw_rad, start_to_target_xy_m, workspace_centre_xy_m)
from brickcraft.sim.camera import nominal_workspace_camera
from brickcraft.sim.geometry import NOMINAL_OFFSET_STUDS, PLATE_ORIGIN_M, STUD_HEIGHT_M, brick_pose_m
from brickcraft.sim.interface import Calibration

CALIB = Calibration(nominal_workspace_camera(), tuple(float(v) for v in PLATE_ORIGIN_M), TABLE_HEIGHT_M, 10.0)


def _step(tgt_pos=(2, 0, 0), tgt_rot=0, tgt_type="duplo_2x2", layers=1):
    before = Structure(tuple(Brick.make(f"b{z}", "duplo_2x2", (0, 0, z)) for z in range(layers)))
    return SimpleNamespace(before=before, tgt=Brick.make("t", tgt_type, tgt_pos, tgt_rot))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_same_seed_same_pose_and_other_seed_other_pose():
    a = draw_staging_pose(_step(), CALIB, seed=7)
    b = draw_staging_pose(_step(), CALIB, seed=7)
    c = draw_staging_pose(_step(), CALIB, seed=8)
    np.testing.assert_array_equal(a.pos_m, b.pos_m)
    assert a.yaw_rad == b.yaw_rad
    assert not np.allclose(a.pos_m[:2], c.pos_m[:2])


def test_xy_independent_of_the_target():
    # two targets far apart (other cells, other layer, other type and rot): the same x/y draw at the same seed
    for seed in range(5):
        near = draw_staging_pose(_step((2, 0, 0)), CALIB, seed)
        far = draw_staging_pose(_step((6, 4, 1), tgt_rot=1, tgt_type="duplo_2x4"), CALIB, seed)
        np.testing.assert_array_equal(near.pos_m[:2], far.pos_m[:2])


def test_bounds_and_height_from_the_designed_top():
    cfg = StagingConfig()
    centre = workspace_centre_xy_m(CALIB)
    np.testing.assert_allclose(centre, [0.30 + 12 * 0.016, -0.192 + 12 * 0.016])  # the 24x24 plate's centre
    xs = []
    for seed in range(300):
        step = _step(layers=3)
        p = draw_staging_pose(step, CALIB, seed, cfg)
        assert np.all(np.abs(p.pos_m[:2] - centre) <= cfg.square_m / 2 + 1e-12)
        top = PLATE_ORIGIN_M[2] + 3 * 0.0192 + STUD_HEIGHT_M
        bottom = p.pos_m[2] - cfg.grasp_z_offset_m - step.tgt.type.height_m / 2
        assert bottom == pytest.approx(top + cfg.clearance_m)
        xs.append(p.pos_m[:2])
    xs = np.asarray(xs)
    assert np.ptp(xs, axis=0).min() > 0.9 * cfg.square_m  # the square is covered, not a corner of it
    cam = workspace_centre_xy_m(CALIB, "camera")
    np.testing.assert_allclose(cam, CALIB.workspace_camera.target_m[:2])


def test_designed_top_of_an_empty_plate_is_its_studs():
    assert designed_top_z_m([], CALIB) == pytest.approx(PLATE_ORIGIN_M[2] + STUD_HEIGHT_M)


def test_yaw_within_the_window_of_the_nearest_seating_yaw():
    cfg = StagingConfig(yaw_window_deg=20.0)
    for tgt_type, rot, period in (("duplo_2x2", 0, math.pi / 2), ("duplo_2x4", 0, math.pi),
                                  ("duplo_2x4", 1, math.pi)):
        step = _step(tgt_rot=rot, tgt_type=tgt_type)
        seat = seating_yaw_rad(step.tgt)
        offs = []
        for seed in range(200):
            y = draw_staging_pose(step, CALIB, seed, cfg).yaw_rad
            # distance to the nearest seating yaw (seat + k * period)
            d = (y - seat + period / 2) % period - period / 2
            assert abs(d) <= math.radians(20.0) + 1e-9
            offs.append(_wrap(y - seat))
        assert max(offs) > math.radians(15) and min(offs) < -math.radians(15)
    # a 2x4 turned a quarter: fingers close across its width, i.e. along world x (tool yaw +-90 deg)
    assert abs(abs(seating_yaw_rad(_step(tgt_rot=1, tgt_type="duplo_2x4").tgt)) - math.pi / 2) < 1e-9
    # nearest to a given yaw: a 2x2 seats every quarter turn
    assert seating_yaw_rad(_step().tgt, near_rad=1.5) == pytest.approx(math.pi / 2)


def test_distance_record_and_summary():
    step = _step((2, 0, 0))
    p = draw_staging_pose(step, CALIB, seed=3)
    centre, _ = brick_pose_m(step.tgt, NOMINAL_OFFSET_STUDS)
    d = start_to_target_xy_m(p, centre)
    assert d == pytest.approx(float(np.linalg.norm(centre[:2] - p.pos_m[:2])))
    s = distance_summary([0.01, 0.05, 0.03])
    assert s == {"start_to_target_xy_m/median": pytest.approx(0.03), "start_to_target_xy_m/max": pytest.approx(0.05)}
    assert distance_summary([]) == {}
    ds = [start_to_target_xy_m(draw_staging_pose(step, CALIB, k), centre) for k in range(50)]
    assert np.median(ds) > 0.02  # several centimetres, as the issue expects


def test_config_checks():
    with pytest.raises(ValueError):
        StagingConfig(centre="structure")
    with pytest.raises(ValueError):
        StagingConfig(square_m=0.0)


def test_designed_top_matches_the_built_structure():
    # the plan's designed top equals the simulator's (privileged) top of the same structure built by hand
    from brickcraft.sim.privileged import Privileged
    from brickcraft.sim.world import World

    world = World()
    try:
        bricks = [Brick.make("a", "duplo_2x4", (0, 0, 0)), Brick.make("b", "duplo_2x2", (1, 0, 1)),
                  Brick.make("c", "duplo_2x2", (1, 0, 2))]
        for b in bricks:
            world.add_brick(b, locked=True)
        assert designed_top_z_m(bricks, CALIB) == pytest.approx(Privileged(world).structure_top_z(), abs=2e-4)
    finally:
        world.close()


def test_staging_carry_rises_first_then_ends_at_the_staging_pose():
    from brickcraft.execution.handover import staging_carry_plan
    from brickcraft.execution.staging import StagingPose

    pose = StagingPose(np.array([0.45, 0.02, 0.25]), 0.3)
    samples = staging_carry_plan((np.array([0.30, -0.20, 0.12]), 0.0), pose, 10.0)
    pos = np.array([s[0] for s in samples])
    assert np.allclose(pos[-1], pose.pos_m, atol=1e-6) and abs(samples[-1][1] - 0.3) < 1e-6
    lifting = [i for i, s in enumerate(samples) if s[3] == "lift"]
    assert lifting and np.allclose(pos[lifting, :2], [0.30, -0.20], atol=1e-6)  # straight up, no x/y move
    assert all(s[2] == 1.0 for s in samples)  # the gripper stays closed
    assert staging_carry_plan((pose.pos_m.copy(), 0.3), pose, 10.0) == []
