"""The single-step trial: the base structure built by hand, the target already held above its pose, one run.

The start (:func:`hold_in_hand`) reads the simulator directly (the designed pose, the structure's height): it is
the privileged setup of today's learned-skill protocol, not something a skill sees.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from brickcraft.bricks.tau import skill_name
from brickcraft.execution.step import ExecConfig, run_step
from brickcraft.sim.geometry import brick_pose_m, quat_yaw_rad
from brickcraft.skills.pick import PickConfig, grasp_yaw


@dataclass
class SkillTrialResult:
    """One single-step trial."""

    name: str
    skill: str
    split: str
    seed: int
    success: bool
    failure: str | None
    cycles: int


def hold_in_hand(world, brick, height_m: float = 0.06) -> None:
    """Setup: the arm above the target's designed pose with ``brick`` grasped (single-step trials)."""
    centre, quat = brick_pose_m(brick, world.offset)
    yaw = grasp_yaw(quat_yaw_rad(quat), brick.type.length, brick.type.width)
    top = world.p.getAABB(world.plate, physicsClientId=world.cid)[1][2]
    for b in world.interlock.engaged():
        top = max(top, world.p.getAABB(b, physicsClientId=world.cid)[1][2])
    ee = np.array([centre[0], centre[1], top + height_m + brick.type.height_m / 2])
    world.teleport_ee(ee, yaw, gripper=1.0)
    ee_pos, _ = world.robot.ee_pose()
    grasp_z = PickConfig().grasp_z_offset_m
    world.add_brick(brick, locked=False, pos_m=ee_pos - np.array([0, 0, grasp_z]),
                    quat_xyzw=world.p.getQuaternionFromEuler([0, 0, yaw]))
    world.attach(brick.id)


def run_skill_trial(world, step, policy, cfg: ExecConfig | None = None, seed: int = 0, name: str = "",
                    skill: str = "", split: str = "seen", on_cycle: Callable | None = None) -> SkillTrialResult:
    """A single-step trial: ``step.before`` built by hand, the target already held above, one policy run."""
    cfg = cfg or ExecConfig(retries=0)
    for b in step.before:
        if b.id not in world.bodies:
            world.add_brick(b, locked=True)
    hold_in_hand(world, step.tgt)
    world.settle(1)
    r = run_step(world, step, policy, cfg, np.random.default_rng(seed), on_cycle, start_held=True)
    return SkillTrialResult(name, skill or (skill_name(step.tau) if step.tau else "first"), split, seed, r.success,
                            r.failure, r.cycles)
