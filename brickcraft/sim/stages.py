"""Engine adapters of the simulator: long-horizon plan execution and single-step skill trials."""

from __future__ import annotations

import dataclasses
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

from brickcraft.engine.stage import Stage, register
from brickcraft.evaluation.completion import skill_trial_metrics
from brickcraft.reasoning.plan import AssemblyPlan
from brickcraft.sim.execute import EpisodeResult, ExecConfig, execute_plan
from brickcraft.sim.interlock import InterlockConfig
from brickcraft.sim.trial import TrialConfig, build_world, make_trial
from brickcraft.sim.world import WorldConfig
from brickcraft.skills.pick import PickConfig
from brickcraft.skills.scripted import ScriptedConfig, ScriptedExpert


@dataclass
class SimConfig:
    """World + trial + runner fields shared by the simulator stages (flat for YAML)."""

    robot: str = "panda_long"
    image_size: int = 96
    renderer: str = "tiny"
    randomize: bool = True
    retries: int = 2
    max_cycles: int = 200
    engage_force_n: float = 6.0
    clutch_per_stud_n: float = 3.0
    capture_xy_mm: float = 3.0
    capture_yaw_deg: float = 5.0
    grasp_force_n: float = 40.0


def _world_cfg(c: SimConfig) -> WorldConfig:
    il = InterlockConfig(capture_xy_m=c.capture_xy_mm / 1000.0, capture_yaw_deg=c.capture_yaw_deg,
                         engage_force_n=c.engage_force_n, clutch_per_stud_n=c.clutch_per_stud_n)
    return WorldConfig(robot=c.robot, workspace_size=c.image_size, wrist_size=c.image_size, renderer=c.renderer,
                       grasp_force_n=c.grasp_force_n, interlock=il)


def _trial_cfg(c: SimConfig) -> TrialConfig:
    if c.randomize:
        return TrialConfig()
    return TrialConfig(offset_range_studs=(0, 0), camera_pos_mm=0.0, camera_ang_deg=0.0, light_dir_jitter=0.0,
                       ambient_range=(0.6, 0.6), diffuse_range=(0.5, 0.5), distractors=(0, 0), feeder_xy_mm=0.0,
                       feeder_yaw_deg=0.0)


@register("sim.execute_plan")
class ExecutePlanStage(Stage):
    """Execute a plan in a fresh seeded trial world: hand-placed first brick, then pick -> skill -> check."""

    version = "1"
    inputs = {"plan": AssemblyPlan, "policy": Any, "pick": PickConfig}
    optional_inputs = frozenset({"policy", "pick"})
    outputs = {"episode": EpisodeResult}
    cacheable = False

    @dataclass
    class Config(SimConfig):
        record: bool = True
        image_every: int = 5
        step_pictures: bool = True

    def run(self, ctx, plan, policy=None, pick=None):
        c = self.config
        seed = int(getattr(ctx, "seed", 0))
        world = build_world(make_trial(plan.structure, seed, _trial_cfg(c)), _world_cfg(c))
        policy = policy if policy is not None else ScriptedExpert(ScriptedConfig(), seed)
        recorder = None
        hooks: dict = {}
        run_dir = getattr(ctx, "run_dir", None)
        try:
            if run_dir is not None and (c.record or c.step_pictures):
                from brickcraft.sim.record import EpisodeRecorder

                if c.record:
                    from brickcraft.viz.recording import Recorder

                    recorder = Recorder(run_dir / "run.rrd", recording_id=f"{plan.structure.name}-{seed}")
                er = EpisodeRecorder(recorder, c.image_every, run_dir / "steps" if c.step_pictures else None)
                hooks = {"on_cycle": er.on_cycle if c.record else None, "on_step": er.on_step}
            ex = ExecConfig(max_cycles=c.max_cycles, retries=c.retries, pick=pick or PickConfig())
            ep = execute_plan(world, plan, policy, ex, seed, **hooks)
        finally:
            if recorder is not None:
                recorder.close()
            world.close()
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(ep.metrics())
        log = getattr(ctx, "log", None)
        if log is not None:
            for s in ep.steps:
                log.info("step %d %s: %s (retries %d)", s.step_id, s.target_id, "ok" if s.success else s.failure,
                         s.retries)
        return {"episode": ep}


@register("sim.skill_trials")
class SkillTrialsStage(Stage):
    """Single-step trials with the scripted expert: every case x ``placements`` seeded placements."""

    version = "1"
    inputs = {"cases": list}
    outputs = {"trials": list, "metrics": dict}
    cacheable = False

    @dataclass
    class Config(SimConfig):
        placements: int = 5
        workers: int = 1

    def run(self, ctx, cases):
        from brickcraft.evaluation.skill_cases import as_skill_case
        from brickcraft.sim.jobs import SkillTrialJob, run_skill_trial_job

        cases = [as_skill_case(x) for x in cases]
        c = self.config
        base = int(getattr(ctx, "seed", 0))
        jobs = [SkillTrialJob(case, base * 1000 + i * 17 + k, _world_cfg(c), _trial_cfg(c), ScriptedConfig(),
                              ExecConfig(retries=0, max_cycles=c.max_cycles))
                for i, case in enumerate(cases) for k in range(c.placements)]
        prog = getattr(ctx, "progress", lambda it, total=None, desc="": it)
        if c.workers > 1:
            with ProcessPoolExecutor(c.workers) as pool:
                results = list(prog(pool.map(run_skill_trial_job, jobs), total=len(jobs), desc="skill trials"))
        else:
            results = [run_skill_trial_job(j) for j in prog(jobs, total=len(jobs), desc="skill trials")]
        m = skill_trial_metrics(results)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        return {"trials": results, "metrics": m}


def sim_config_fields() -> list[str]:
    """Names of the shared simulator config fields (documentation helper)."""
    return [f.name for f in dataclasses.fields(SimConfig)]
