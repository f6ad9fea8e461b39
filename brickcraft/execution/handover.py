"""The handover carry: a PRIVILEGED setup that takes the picked brick above its target before a learned skill.

The learned skill's demonstrations start with the brick held above its target. Right after the pick at the feeder
it is elsewhere, so the execution layer first carries it there with the scripted expert's ``lift`` and ``above``
waypoints (a min-jerk move at 10 Hz). Those waypoints come from ground truth (the target's engaged reference, the
placement offset, the brick's pose in the hand): the carry takes the privileged handle and the run reports
``privileged: 1``.

:func:`run_staging_carry` is issue #15's replacement (``handover: staging``): after the pick the arm rises to the
staging height and carries the brick to a staging pose drawn from a seed by
:func:`~brickcraft.execution.staging.draw_staging_pose` (fixed calibration and the plan's designed layers only;
nothing of the target's world position). It reads only the arm's own last command and is not privileged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from brickcraft.execution.context import observe
from brickcraft.execution.staging import StagingConfig, StagingPose, draw_staging_pose
from brickcraft.sim.interface import Action, StepContext
from brickcraft.sim.privileged import Privileged
from brickcraft.sim.trajectory import Waypoint, sample_min_jerk
from brickcraft.skills.scripted import ScriptedExpert


@dataclass
class HandoverResult:
    """What the carry did: cycles run, the grasp lost on the way, the largest pre-insertion collision force."""

    cycles: int = 0
    lost: bool = False
    collision_n: float = 0.0


def carry_plan(priv: Privileged, ctx: StepContext, commanded: tuple | None, min_dist_m: float) -> list[tuple]:
    """The carry's 10 Hz samples ``(pos, yaw, gripper, phase)``; none when nothing is held or it is close enough."""
    if priv.held_brick() is None:
        return []
    lift, above = ScriptedExpert().waypoints(ctx.step, priv, commanded)[:2]
    cur, _ = priv.ee_pose()
    if float(np.linalg.norm(np.asarray(above.pos_m) - np.asarray(cur))) < min_dist_m:
        return []
    cur_yaw = commanded[1] if commanded is not None else priv.ee_yaw()
    return sample_min_jerk(cur, cur_yaw, [lift, above], ctx.calibration.control_hz)


def run_handover(priv: Privileged, ctx: StepContext, min_dist_m: float,
                 on_cycle: Callable | None = None) -> HandoverResult:
    """Carry the held brick above its target (see the module docstring); ``on_cycle`` as in the skill's cycles."""
    world = priv.world
    world.max_contact_n.clear()
    first = observe(world, ())
    out = _play(world, ctx, carry_plan(priv, ctx, first.commanded, min_dist_m), first, True, on_cycle)
    return out


def _play(world, ctx: StepContext, samples: list[tuple], first, seg: bool,
          on_cycle: Callable | None) -> HandoverResult:
    """Play a carry's 10 Hz samples; the largest pre-insertion contact force and (from the world's grasp) a loss."""
    out = HandoverResult()
    for p, y, g, _name in samples:
        obs = first if out.cycles == 0 else observe(world, (), seg=seg)
        out.collision_n = max([out.collision_n, *world.max_contact_n.values()])  # a carry is pre-insertion
        world.max_contact_n.clear()
        action = Action(np.asarray(p, dtype=float).copy(), float(y), float(g))
        world.step(action)
        out.cycles += 1
        if world.held is None and action.gripper >= 0.5:
            out.lost = True
        if on_cycle is not None:
            on_cycle(world, ctx.step, obs, action)
    return out


def staging_carry_plan(commanded: tuple, pose: StagingPose, rate_hz: float,
                       speed_mps: float = 0.15) -> list[tuple]:
    """The staging carry's 10 Hz samples: straight up to the staging height, then across to ``pose``.

    ``commanded``: the arm's last command ``(pos_m float[3], yaw_rad, ...)`` (its own state, not a sensor of the
    world). No sample when it already is there (within 1 mm).
    """
    cur = np.asarray(commanded[0], dtype=float)
    yaw = float(commanded[1])
    goal = np.asarray(pose.pos_m, dtype=float)
    if float(np.linalg.norm(goal - cur)) < 1e-3:
        return []
    up = np.array([cur[0], cur[1], max(cur[2], goal[2])])
    wps = [Waypoint(up, yaw, 1.0, speed_mps, name="lift"), Waypoint(goal, float(pose.yaw_rad), 1.0, speed_mps,
                                                                   name="staging")]
    return sample_min_jerk(cur, yaw, wps, rate_hz)


def run_staging_carry(world, ctx: StepContext, seed: int, cfg: StagingConfig | None = None,
                      on_cycle: Callable | None = None) -> HandoverResult:
    """Carry the held brick to the staging pose of ``ctx.step`` drawn from ``seed`` (not privileged).

    Nothing is carried when the arm has no command yet (nothing picked). ``on_cycle`` as in the skill's cycles.
    """
    world.max_contact_n.clear()
    first = observe(world, (), seg=False)
    if first.commanded is None:
        return HandoverResult()
    pose = draw_staging_pose(ctx.step, ctx.calibration, int(seed), cfg)
    return _play(world, ctx, staging_carry_plan(first.commanded, pose, ctx.calibration.control_hz), first, False,
                 on_cycle)
