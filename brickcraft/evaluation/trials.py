"""Run one single-step trial / one long-horizon episode job with any policy object, in a fresh world.

The jobs are the simulator's picklable specs (:class:`~brickcraft.sim.jobs.SkillTrialJob`,
:class:`~brickcraft.sim.jobs.EpisodeJob`: case or plan, trial seed, world / trial / runner configs); the policy
comes from the evaluation's :class:`~brickcraft.evaluation.policies.PolicySpec` (see ``eval.skill_trial``).
"""

from __future__ import annotations

from typing import Any


def run_skill_trial_with(job: Any, policy: Any):
    """One single-step trial of ``job`` (target already held above) with ``policy``; returns a SkillTrialResult."""
    from brickcraft.sim.execute import run_skill_trial
    from brickcraft.sim.trial import build_world, make_trial

    step = job.case.plan_step()
    world = build_world(make_trial(step.after, job.seed, job.trial), job.world)
    try:
        return run_skill_trial(world, step, policy, job.exec, job.seed, job.case.name, job.case.skill,
                               job.case.split)
    finally:
        world.close()


def run_episode_with(job: Any, policy: Any):
    """One long-horizon episode of ``job.plan`` with ``policy`` (pick is the pose-based skill); EpisodeResult."""
    from brickcraft.sim.execute import execute_plan
    from brickcraft.sim.trial import build_world, make_trial

    world = build_world(make_trial(job.plan.structure, job.seed, job.trial), job.world)
    try:
        return execute_plan(world, job.plan, policy, job.exec, job.seed)
    finally:
        world.close()
