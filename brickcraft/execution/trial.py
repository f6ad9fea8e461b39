"""The single-step trial: the base structure built by hand, the target brick grasped at the trial's start, one run.

Two starts (``start``, the ``sim.skill_cases`` key of the same name):

* ``held`` (the default): :func:`hold_in_hand` puts the brick above the target's designed pose. It reads the
  simulator directly (the designed pose, the placement offset, the structure's height): a PRIVILEGED setup, not
  something a skill sees, so it takes the privileged handle and the trial reports ``privileged: 1``.
* ``staging`` (issue #15): :func:`staging_start` puts the brick at a staging pose drawn by
  :func:`~brickcraft.execution.staging.draw_staging_pose` from the trial seed, the plan's symbols (designed layers,
  the target's designed rot) and fixed calibration only, so the start tells nothing about the target's x/y. The
  arm is placed there by a teleport (``world.teleport_ee`` / ``add_brick`` / ``attach``): that is a simulator
  operation of the trial setup done by the execution layer, not information handed to the policy, and it takes no
  privileged handle. No handover carry runs after it (``run_step(handover=False)``), whatever the policy asks.
  The start-to-target x/y distance is recorded in the result (a record for the metrics, never an input); it is
  computed from the designed pose and the placement offset outside the policy's reach.
* ``hover`` (demonstrations of a skill behind the coarse approach, :mod:`brickcraft.skills.approach`):
  :func:`hover_start` puts the brick at the hover pose above the target's designed x/y plus a uniform error of up
  to ``HOVER_NOISE_M`` (x, y; the coarse pixel estimate's spread), the yaw drawn as for the staging start. It
  reads the designed pose and the placement offset: a PRIVILEGED setup (``privileged: 1``), for the demonstrator
  only; an evaluated skill starts at ``staging`` and makes its own hover from pixels.

No perception pipeline runs in a trial's loop, so for a policy that reads the situated manual (``policy.perception``:
option dicts of its perception phases) the trial runs one with those settings, grounding and tracking only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from brickcraft.bricks.tau import skill_name
from brickcraft.execution.context import calibration
from brickcraft.execution.staging import StagingConfig, StagingPose, draw_staging_pose, start_to_target_xy_m
from brickcraft.execution.step import ExecConfig, run_step
from brickcraft.sim.geometry import brick_pose_m, quat_yaw_rad
from brickcraft.sim.privileged import Privileged, PrivilegeLog
from brickcraft.skills.pick import PickConfig, grasp_yaw


@dataclass
class SkillTrialResult:
    """One single-step trial (``privileged``: 1 when a privileged part ran; the held start always is one).

    ``start``: ``held``, ``staging`` or ``hover``; ``start_to_target_xy_m``: the staging or hover start's x/y
    distance to the target's designed pose (m; None for the held start).
    """

    name: str
    skill: str
    split: str
    seed: int
    success: bool
    failure: str | None
    cycles: int
    privileged: int = 1
    start: str = "held"
    start_to_target_xy_m: float | None = None


STARTS = ("held", "staging", "hover")

#: the hover start's x/y error bounds (m): the coarse pixel estimate's errors, measured on 24 staging trials of
#: the seen cases, are 11 / 3 mm median, 20 / 8 mm p90 and 34 / 13 mm at most along world x / y (camera jitter)
HOVER_NOISE_M = (0.035, 0.015)


def hold_in_hand(priv: Privileged, brick, height_m: float = 0.06) -> None:
    """PRIVILEGED setup: the arm above the target's designed pose with ``brick`` grasped (single-step trials)."""
    world = priv.world
    centre, quat = brick_pose_m(brick, priv.offset)
    yaw = grasp_yaw(quat_yaw_rad(quat), brick.type.length, brick.type.width)
    top = priv.structure_top_z()
    ee = np.array([centre[0], centre[1], top + height_m + brick.type.height_m / 2])
    world.teleport_ee(ee, yaw, gripper=1.0)
    ee_pos, _ = priv.ee_pose()
    grasp_z = PickConfig().grasp_z_offset_m
    world.add_brick(brick, locked=False, pos_m=ee_pos - np.array([0, 0, grasp_z]),
                    quat_xyzw=world.p.getQuaternionFromEuler([0, 0, yaw]))
    world.attach(brick.id)


def staging_start(world, step, seed: int, cfg: StagingConfig | None = None) -> StagingPose:
    """Trial setup of the staging start: ``step.tgt`` grasped at the pose drawn from ``seed`` (no privileged handle).

    The pose comes from :func:`draw_staging_pose` (plan symbols and calibration only). Placing the arm and the brick
    there is a simulator operation of the setup (a teleport, like building ``step.before`` by hand), not an
    observation: the policy learns nothing from it but what its own sensors see afterwards.
    """
    pose = draw_staging_pose(step, calibration(world), seed, cfg)
    _grasped_at(world, step.tgt, pose)
    return pose


def _grasped_at(world, brick, pose: StagingPose) -> None:
    """Teleport the arm to ``pose`` with ``brick`` at the pick's nominal grasp below it (a setup operation)."""
    world.teleport_ee(pose.pos_m, pose.yaw_rad, gripper=1.0)
    grasp_z = PickConfig().grasp_z_offset_m
    world.add_brick(brick, locked=False, pos_m=np.asarray(pose.pos_m) - np.array([0, 0, grasp_z]),
                    quat_xyzw=world.p.getQuaternionFromEuler([0, 0, pose.yaw_rad]))
    world.attach(brick.id)


def hover_start(priv: Privileged, step, seed: int, noise_m: tuple[float, float] = HOVER_NOISE_M,
                clearance_m: float | None = None) -> StagingPose:
    """PRIVILEGED setup: ``step.tgt`` grasped at a hover above its designed x/y plus a uniform error (demonstrations
    of the fine phase behind the coarse approach; :func:`brickcraft.skills.approach.hover_pose_m`)."""
    from brickcraft.skills.approach import CoarseApproachConfig, hover_pose_m

    world = priv.world
    calib = calibration(world)
    yaw = draw_staging_pose(step, calib, seed).yaw_rad
    centre, _ = brick_pose_m(step.tgt, priv.offset)
    bound = np.asarray(noise_m, dtype=float)
    err = np.random.default_rng([int(seed), 7]).uniform(-bound, bound)
    clear = CoarseApproachConfig().clearance_m if clearance_m is None else float(clearance_m)
    pose = StagingPose(hover_pose_m(np.asarray(centre[:2]) + err, step, float(calib.plate_origin_m[2]), clear), yaw)
    _grasped_at(world, step.tgt, pose)
    return pose


def trial_perception(policy: Any) -> Any:
    """The grounding-and-tracking pipeline a trial runs for ``policy`` (None when it reads no situated manual)."""
    spec = getattr(policy, "perception", None)
    if not spec:
        return None
    from brickcraft.perception.pipeline import PerceptionPipeline
    from brickcraft.perception.stages import perception_config

    groups = ("segmentation", "alignment", "tracking", "overlay")
    return PerceptionPipeline(perception_config(**{g: spec.get(g) for g in groups}), sheets_dir=None)


def run_skill_trial(world, step, policy, cfg: ExecConfig | None = None, seed: int = 0, name: str = "",
                    skill: str = "", split: str = "seen", on_cycle: Callable | None = None,
                    start: str = "held") -> SkillTrialResult:
    """A single-step trial: ``step.before`` built by hand, the target grasped at the ``start``, one policy run."""
    if start not in STARTS:
        raise ValueError(f"skill trial: start must be one of {STARTS}, got {start!r}")
    cfg = cfg or ExecConfig(retries=0)
    log = PrivilegeLog(world)
    for b in step.before:
        if b.id not in world.bodies:
            world.add_brick(b, locked=True)
    dist = None
    if start == "held":
        hold_in_hand(log.handle("execution.hold_in_hand"), step.tgt)
    elif start == "hover":
        pose = hover_start(log.handle("execution.hover_start"), step, seed)
        dist = start_to_target_xy_m(pose, brick_pose_m(step.tgt, world.offset)[0])
    else:
        pose = staging_start(world, step, seed)
        # the record: the target's designed world pose (placement offset from the world, outside the policy)
        dist = start_to_target_xy_m(pose, brick_pose_m(step.tgt, world.offset)[0])
    world.settle(1)
    pp = trial_perception(policy)
    try:
        r = run_step(world, step, policy, cfg, np.random.default_rng(seed), on_cycle, start_held=True,
                     perception=pp, privilege=log, verify=False, handover=start == "held")
    finally:
        if pp is not None:
            pp.close()
    return SkillTrialResult(name, skill or (skill_name(step.tau) if step.tau else "first"), split, seed, r.success,
                            r.failure, r.cycles, log.privileged, start, dist)
