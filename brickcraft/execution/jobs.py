"""The one job runner: a picklable job (a single-step trial or a whole-plan episode) run in its own trial world.

Every caller that runs trials or episodes goes through :func:`run_job`: the execution stages, the evaluation map
bodies (``eval.skill_trial`` / ``eval.episode``), demonstration collection, the learned-policy trials and the
training rollouts, the measurement CLI and the benchmark. A job carries everything but the policy (case or plan,
trial seed, world / trial / runner configs), so any process rebuilds the same world from it.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Sequence

from brickcraft.bricks.model import Structure
from brickcraft.execution.cases import SkillCase, as_skill_case
from brickcraft.execution.episode import EpisodeResult, execute_plan
from brickcraft.execution.step import ExecConfig
from brickcraft.execution.trial import SkillTrialResult, run_skill_trial, trial_perception
from brickcraft.reasoning.plan import AssemblyPlan
from brickcraft.sim.build import build_world  # the one place execution builds a live world
from brickcraft.sim.config import WorldConfig
from brickcraft.sim.interlock import InterlockConfig
from brickcraft.sim.pick_area import PickAreaConfig, read_layout
from brickcraft.sim.trial import TrialConfig, make_trial
from brickcraft.skills.pick import PickConfig
from brickcraft.skills.scripted import ScriptedConfig, ScriptedExpert


@dataclass
class SimConfig:
    """World + trial + runner fields shared by the execution stages (flat, as in ``stages/sim/*.yaml``)."""

    robot: str = "panda_long"
    image_size: int = 96
    renderer: str = "tiny"
    visual_detail: str = "low"
    randomize: bool = True
    retries: int = 2
    max_cycles: int = 200
    engage_force_n: float = 6.0
    clutch_per_stud_n: float = 3.0
    capture_xy_mm: float = 3.0
    capture_yaw_deg: float = 5.0
    grasp_force_n: float = 40.0
    #: issue #16: ``none`` (the plan's bricks come from the feeder), ``scatter`` (laid out in the pick area from the
    #: trial seed) or the path of a layout file (docs/pick.md)
    pick_area: str = "none"
    pick_spares: int = 3


def pick_area_config(c: SimConfig) -> PickAreaConfig | None:
    """The pick area of the flat fields (None for ``none``); a layout file is read and checked here, so a bad one
    fails before any world is built."""
    if c.pick_area == "none":
        return None
    if c.pick_area == "scatter":
        return PickAreaConfig(spares=int(c.pick_spares))
    from brickcraft.paths import resolve_repo_path

    path = str(resolve_repo_path(c.pick_area))
    cfg = PickAreaConfig(layout=path, spares=int(c.pick_spares))
    read_layout(path, cfg)  # raises LayoutError naming the file and the bad item
    return cfg


def world_config(c: SimConfig) -> WorldConfig:
    """The :class:`WorldConfig` of the flat fields (both cameras ``image_size`` square)."""
    il = InterlockConfig(capture_xy_m=c.capture_xy_mm / 1000.0, capture_yaw_deg=c.capture_yaw_deg,
                         engage_force_n=c.engage_force_n, clutch_per_stud_n=c.clutch_per_stud_n)
    return WorldConfig(robot=c.robot, workspace_size=c.image_size, wrist_size=c.image_size, renderer=c.renderer,
                       visual_detail=c.visual_detail, grasp_force_n=c.grasp_force_n, interlock=il)


def trial_config(c: SimConfig) -> TrialConfig:
    """The randomization ranges: the defaults, or none at all when ``randomize`` is off."""
    return TrialConfig() if c.randomize else TrialConfig.fixed()


@dataclass
class SkillTrialJob:
    """One single-step trial: a case, a placement/camera seed, and the configs."""

    case: SkillCase
    seed: int
    world: WorldConfig = field(default_factory=WorldConfig)
    trial: TrialConfig = field(default_factory=TrialConfig)
    scripted: ScriptedConfig = field(default_factory=ScriptedConfig)
    exec: ExecConfig = field(default_factory=lambda: ExecConfig(retries=0))
    start: str = "held"  # held: above the target (privileged); staging: drawn from the seed (issue #15)

    def scene(self) -> Structure:
        """The structure the trial world is randomized around (the case's state after the step)."""
        return self.case.plan_step().after

    def run_in(self, world, policy: Any, on_cycle: Callable | None = None) -> SkillTrialResult:
        """Run the trial in ``world`` (already built from :meth:`scene`) with ``policy``."""
        return run_skill_trial(world, self.case.plan_step(), policy, self.exec, self.seed, self.case.name,
                               self.case.skill, self.case.split, on_cycle=on_cycle, start=self.start)


@dataclass
class EpisodeJob:
    """One long-horizon episode of a plan under a seeded trial."""

    plan: AssemblyPlan
    seed: int
    world: WorldConfig = field(default_factory=WorldConfig)
    trial: TrialConfig = field(default_factory=TrialConfig)
    scripted: ScriptedConfig = field(default_factory=ScriptedConfig)
    exec: ExecConfig = field(default_factory=ExecConfig)

    def scene(self) -> Structure:
        """The structure the trial world is randomized around (the whole design)."""
        return self.plan.structure

    def run_in(self, world, policy: Any, on_cycle: Callable | None = None,
               on_step: Callable | None = None, perception: Any = None) -> EpisodeResult:
        """Run the episode in ``world`` (already built from :meth:`scene`) with ``policy`` and the hooks.

        Without a ``perception`` pipeline, a policy that reads the situated manual gets the grounding-and-tracking
        pipeline of its own settings (as a single-step trial does); ground truth then decides the retries.
        """
        if perception is not None:
            return execute_plan(world, self.plan, policy, self.exec, self.seed, on_cycle=on_cycle, on_step=on_step,
                                perception=perception)
        pp = trial_perception(policy)
        try:
            return execute_plan(world, self.plan, policy, self.exec, self.seed, on_cycle=on_cycle, on_step=on_step,
                                perception=pp, verify=False)
        finally:
            if pp is not None:
                pp.close()


Job = SkillTrialJob | EpisodeJob


def open_world(job: Job) -> Any:
    """A fresh world of the job's seeded trial (the caller closes it; :func:`trial_world` does)."""
    return build_world(make_trial(job.scene(), job.seed, job.trial), job.world)


def job_policy(job: Job, policy: Any = None) -> Any:
    """``policy``, or the scripted expert with the job's config and seed when None."""
    return ScriptedExpert(job.scripted, job.seed) if policy is None else policy


@contextmanager
def trial_world(job: Job) -> Iterator[Any]:
    """A fresh world of the job's seeded trial, closed on exit."""
    world = open_world(job)
    try:
        yield world
    finally:
        world.close()


def run_job(job: Job, policy: Any = None, **hooks: Any) -> Any:
    """Run ``job`` in its own fresh trial world and close it; returns a SkillTrialResult or an EpisodeResult.

    Args:
        job: a :class:`SkillTrialJob` or an :class:`EpisodeJob`.
        policy: the assembly policy; None = the scripted expert with the job's config and seed.
        hooks: passed to the job's ``run_in`` (``on_cycle``; episodes also ``on_step`` and ``perception``).
    """
    with trial_world(job) as world:
        return job.run_in(world, job_policy(job, policy), **hooks)


def skill_trial_specs(cases: Sequence[Any], c: SimConfig, placements: int, seed: int, skills: Sequence[str] = (),
                      splits: Sequence[str] = (), start: str = "held") -> list[SkillTrialJob]:
    """Trial jobs for ``cases`` x ``placements``, each starting at ``start`` (``held`` | ``staging``).

    Case i, placement k gets the trial seed ``seed * 1000 + i * 17 + k`` (i counts the cases kept by the
    ``skills`` / ``splits`` filters), so the jobs and hence the results do not depend on the executor.
    """
    from brickcraft.execution.trial import STARTS

    if start not in STARTS:
        raise ValueError(f"skill trial start must be one of {STARTS}, got {start!r}")
    cases = [as_skill_case(x) for x in cases]
    known = {x.skill for x in cases}
    bad = [k for k in skills if k not in known]
    if bad:
        raise ValueError(f"skills filter {bad} matches no case; skills present: {sorted(known)}")
    cases = [x for x in cases if (not skills or x.skill in skills) and (not splits or x.split in splits)]
    return [SkillTrialJob(case, seed * 1000 + i * 17 + k, world_config(c), trial_config(c), ScriptedConfig(),
                          ExecConfig(retries=0, max_cycles=c.max_cycles), start)
            for i, case in enumerate(cases) for k in range(placements)]


def episode_specs(plans: Sequence[AssemblyPlan], c: SimConfig, seeds: int, seed: int,
                  pick: PickConfig | None = None) -> list[EpisodeJob]:
    """Episode jobs: every plan x ``seeds`` trial seeds ``seed + k`` (``pick``: the pick's config; the pose pick's
    defaults when None)."""
    ex = ExecConfig(max_cycles=c.max_cycles, retries=c.retries, pick=pick or PickConfig(),
                    pick_area=pick_area_config(c))
    return [EpisodeJob(plan, seed + k, world_config(c), trial_config(c), ScriptedConfig(), ex)
            for plan in plans for k in range(seeds)]
