"""The handover carry: a PRIVILEGED setup that takes the picked brick above its target before a learned skill.

The learned skill's demonstrations start with the brick held above its target. Right after the pick at the feeder
it is elsewhere, so the execution layer first carries it there with the scripted expert's ``lift`` and ``above``
waypoints (a min-jerk move at 10 Hz). Those waypoints come from ground truth (the target's engaged reference, the
placement offset, the brick's pose in the hand): the carry takes the privileged handle and the run reports
``privileged: 1``. Issue #15 replaces it with a staging pose drawn independently of the target.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from brickcraft.execution.context import observe
from brickcraft.sim.interface import Action, StepContext
from brickcraft.sim.privileged import Privileged
from brickcraft.sim.trajectory import sample_min_jerk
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
    out = HandoverResult()
    world.max_contact_n.clear()
    first = observe(world, ())
    for p, y, g, name in carry_plan(priv, ctx, first.commanded, min_dist_m):
        obs = first if out.cycles == 0 else observe(world, ())
        out.collision_n = max([out.collision_n, *world.max_contact_n.values()])  # "lift" / "above": pre-insertion
        world.max_contact_n.clear()
        action = Action(np.asarray(p, dtype=float).copy(), float(y), float(g))
        world.step(action)
        out.cycles += 1
        if world.held is None and action.gripper >= 0.5:
            out.lost = True
        if on_cycle is not None:
            on_cycle(world, ctx.step, obs, action)
    return out
