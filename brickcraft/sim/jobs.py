"""Picklable jobs for process pools: each builds its own world from config, runs, closes it."""

from __future__ import annotations

from dataclasses import dataclass, field

from brickcraft.sim.execute import ExecConfig, SkillTrialResult, execute_plan, run_skill_trial
from brickcraft.sim.trial import TrialConfig, build_world, make_trial
from brickcraft.sim.world import WorldConfig
from brickcraft.skills.scripted import ScriptedConfig, ScriptedExpert


@dataclass
class SkillTrialJob:
    """One single-step trial: a case, a placement/camera seed, and the configs."""

    case: object  # brickcraft.evaluation.skill_cases.SkillCase
    seed: int
    world: WorldConfig = field(default_factory=WorldConfig)
    trial: TrialConfig = field(default_factory=TrialConfig)
    scripted: ScriptedConfig = field(default_factory=ScriptedConfig)
    exec: ExecConfig = field(default_factory=lambda: ExecConfig(retries=0))


def run_skill_trial_job(job: SkillTrialJob) -> SkillTrialResult:
    """Run one job in a fresh world (the scripted expert as policy)."""
    step = job.case.plan_step()
    trial = make_trial(step.after, job.seed, job.trial)
    world = build_world(trial, job.world)
    try:
        return run_skill_trial(world, step, ScriptedExpert(job.scripted, job.seed), job.exec, job.seed,
                               job.case.name, job.case.skill, job.case.split)
    finally:
        world.close()


@dataclass
class EpisodeJob:
    """One long-horizon episode of a plan under a seeded trial."""

    plan: object  # brickcraft.reasoning.plan.AssemblyPlan
    seed: int
    world: WorldConfig = field(default_factory=WorldConfig)
    trial: TrialConfig = field(default_factory=TrialConfig)
    scripted: ScriptedConfig = field(default_factory=ScriptedConfig)
    exec: ExecConfig = field(default_factory=ExecConfig)


def run_episode_job(job: EpisodeJob):
    """Run one episode with the scripted expert in a fresh trial world; returns the EpisodeResult."""
    world = build_world(make_trial(job.plan.structure, job.seed, job.trial), job.world)
    try:
        return execute_plan(world, job.plan, ScriptedExpert(job.scripted, job.seed), job.exec, job.seed)
    finally:
        world.close()
