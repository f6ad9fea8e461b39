"""The single-step trial: the base structure built by hand, the target already held above its pose, one run.

The start (:func:`hold_in_hand`) reads the simulator directly (the designed pose, the placement offset, the
structure's height): it is the PRIVILEGED setup of today's learned-skill protocol, not something a skill sees, so it
takes the privileged handle and every single-step trial reports ``privileged: 1`` (issue #15 replaces it).

No perception pipeline runs in a trial's loop, so for a policy that reads the situated manual (``policy.perception``:
option dicts of its perception phases) the trial runs one with those settings, grounding and tracking only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from brickcraft.bricks.tau import skill_name
from brickcraft.execution.step import ExecConfig, run_step
from brickcraft.sim.geometry import brick_pose_m, quat_yaw_rad
from brickcraft.sim.privileged import Privileged, PrivilegeLog
from brickcraft.skills.pick import PickConfig, grasp_yaw


@dataclass
class SkillTrialResult:
    """One single-step trial (``privileged``: 1 when a privileged part ran; the held start always is one)."""

    name: str
    skill: str
    split: str
    seed: int
    success: bool
    failure: str | None
    cycles: int
    privileged: int = 1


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
                    skill: str = "", split: str = "seen", on_cycle: Callable | None = None) -> SkillTrialResult:
    """A single-step trial: ``step.before`` built by hand, the target already held above, one policy run."""
    cfg = cfg or ExecConfig(retries=0)
    log = PrivilegeLog(world)
    for b in step.before:
        if b.id not in world.bodies:
            world.add_brick(b, locked=True)
    hold_in_hand(log.handle("execution.hold_in_hand"), step.tgt)
    world.settle(1)
    pp = trial_perception(policy)
    try:
        r = run_step(world, step, policy, cfg, np.random.default_rng(seed), on_cycle, start_held=True,
                     perception=pp, privilege=log, verify=False)
    finally:
        if pp is not None:
            pp.close()
    return SkillTrialResult(name, skill or (skill_name(step.tau) if step.tau else "first"), split, seed, r.success,
                            r.failure, r.cycles, log.privileged)
