"""Engine adapters of the simulator: long-horizon plan execution and single-step skill trials."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from brickcraft.engine.stage import Stage, register
from brickcraft.evaluation.completion import skill_trial_metrics
from brickcraft.perception.pipeline import PerceptionConfig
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
    visual_detail: str = "low"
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
                       visual_detail=c.visual_detail, grasp_force_n=c.grasp_force_n, interlock=il)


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
    inputs = {"plan": AssemblyPlan, "policy": Any, "pick": PickConfig, "perception": PerceptionConfig}
    optional_inputs = frozenset({"policy", "pick", "perception"})
    outputs = {"episode": EpisodeResult}
    cacheable = False

    @dataclass
    class Config(SimConfig):
        record: bool = True
        image_every: int = 5
        step_pictures: bool = True

    def run(self, ctx, plan, policy=None, pick=None, perception=None):
        c = self.config
        seed = int(getattr(ctx, "seed", 0))
        world = build_world(make_trial(plan.structure, seed, _trial_cfg(c)), _world_cfg(c))
        policy = policy if policy is not None else ScriptedExpert(ScriptedConfig(), seed)
        recorder = None
        hooks: dict = {}
        run_dir = getattr(ctx, "run_dir", None)
        pp = None
        if perception is not None:  # execution by pixels (brickcraft.perception.pipeline)
            from brickcraft.perception.pipeline import PerceptionPipeline

            pp = PerceptionPipeline(perception, run_dir / "sheets" if run_dir is not None else None)
        try:
            if run_dir is not None and (c.record or c.step_pictures):
                from brickcraft.sim.record import EpisodeRecorder

                if c.record:
                    from brickcraft.viz.recording import Recorder

                    recorder = Recorder(run_dir / "run.rrd", recording_id=f"{plan.structure.name}-{seed}")
                er = EpisodeRecorder(recorder, c.image_every, run_dir / "steps" if c.step_pictures else None,
                                     perception=pp)
                hooks = {"on_cycle": er.on_cycle if c.record else None, "on_step": er.on_step}
            if pp is not None:
                hooks["perception"] = pp
            ex = ExecConfig(max_cycles=c.max_cycles, retries=c.retries, pick=pick or PickConfig())
            ep = execute_plan(world, plan, policy, ex, seed, **hooks)
        finally:
            if recorder is not None:
                recorder.close()
            if pp is not None:
                pp.close()
            world.close()
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(ep.metrics())
            if pp is not None:
                ctx.add_metrics(pp.metrics())
        log = getattr(ctx, "log", None)
        if log is not None:
            for s in ep.steps:
                log.info("step %d %s: %s (retries %d)", s.step_id, s.target_id, "ok" if s.success else s.failure,
                         s.retries)
        return {"episode": ep}


def _design_path(path: str) -> Path:
    from brickcraft.bricks.stages import resolve_design_path

    return resolve_design_path(path)


def _case_files(cases_dir: str) -> list:
    from brickcraft.bricks.stages import resolve_design_path

    d = resolve_design_path(cases_dir)  # designs/eval from any working directory
    if not d.is_dir():
        raise FileNotFoundError(f"sim.skill_cases: evaluation set folder {cases_dir!r} does not exist")
    files = sorted(p for p in d.glob("*.yaml") if p.name != "index.yaml")
    if not files:
        raise FileNotFoundError(f"sim.skill_cases: no case files (*.yaml) in {cases_dir!r}")
    return files


def skill_trial_specs(cases, c: SimConfig, placements: int, seed: int, skills=(), splits=()) -> list:
    """Trial specs (picklable :class:`~brickcraft.sim.jobs.SkillTrialJob`) for ``cases`` x ``placements``.

    Case i, placement k gets the trial seed ``seed * 1000 + i * 17 + k`` (i counts the cases kept by the
    ``skills`` / ``splits`` filters), so the specs and hence the results do not depend on the executor.
    """
    from brickcraft.evaluation.skill_cases import as_skill_case
    from brickcraft.sim.jobs import SkillTrialJob

    cases = [as_skill_case(x) for x in cases]
    known = {x.skill for x in cases}
    bad = [k for k in skills if k not in known]
    if bad:
        raise ValueError(f"skills filter {bad} matches no case; skills present: {sorted(known)}")
    cases = [x for x in cases if (not skills or x.skill in skills) and (not splits or x.split in splits)]
    return [SkillTrialJob(case, seed * 1000 + i * 17 + k, _world_cfg(c), _trial_cfg(c), ScriptedConfig(),
                          ExecConfig(retries=0, max_cycles=c.max_cycles))
            for i, case in enumerate(cases) for k in range(placements)]


@register("sim.skill_cases")
class SkillCasesStage(Stage):
    """Single-step trial specs: every evaluation case (``cases`` input, else the files of ``cases_dir``) x
    ``placements`` seeded placements; each spec carries its world / trial config, so a worker builds its own
    world from it (``sim.skill_trial``)."""

    version = "1"
    inputs = {"cases": list}
    optional_inputs = frozenset({"cases"})
    outputs = {"specs": list}
    cacheable = False
    input_files = {"cases_dir": "dir"}

    @classmethod
    def resolve_input(cls, key: str, value: str) -> Path:
        """As given when it exists, else relative to the repository root (as the stage itself looks)."""
        return _design_path(value)

    @dataclass
    class Config(SimConfig):
        cases_dir: str = "designs/eval"
        skills: list = dataclasses.field(default_factory=list)  # e.g. [stack, beside]; empty: all
        splits: list = dataclasses.field(default_factory=list)  # [seen] / [unseen]; empty: both
        placements: int = 5

    def run(self, ctx, cases=None):
        c = self.config
        if cases is None:
            from brickcraft.reasoning.evalset import load_eval_case

            cases = [load_eval_case(p) for p in _case_files(c.cases_dir)]
        specs = skill_trial_specs(cases, c, c.placements, int(getattr(ctx, "seed", 0)), tuple(c.skills or ()),
                                  tuple(c.splits or ()))
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("%d skill trial specs (%d placements each)", len(specs), c.placements)
        return {"specs": specs}


@register("sim.skill_trial")
class SkillTrialStage(Stage):
    """One single-step trial (target already held, scripted expert) in its own fresh world: spec -> result."""

    version = "1"
    inputs = {"spec": Any}
    outputs = {"result": Any}
    cacheable = False

    @dataclass
    class Config:
        pass

    def run(self, ctx, spec):
        from brickcraft.sim.jobs import run_skill_trial_job

        return {"result": run_skill_trial_job(spec)}


@register("sim.episode_cases")
class EpisodeCasesStage(Stage):
    """Long-horizon episode specs: each design planned once (default planner) x ``seeds`` trial seeds."""

    version = "1"
    inputs = {}
    outputs = {"specs": list}
    cacheable = False
    input_files = {"designs": "file"}

    @classmethod
    def resolve_input(cls, key: str, value: str) -> Path:
        """As given when it exists, else relative to the repository root (as the stage itself looks)."""
        return _design_path(value)

    @dataclass
    class Config(SimConfig):
        designs: list = dataclasses.field(default_factory=lambda: ["designs/pyramid.yaml", "designs/stairs.yaml",
                                                                   "designs/house.yaml", "designs/castle.yaml"])
        seeds: int = 6

    def run(self, ctx):
        from brickcraft.bricks.io import load_design
        from brickcraft.bricks.stages import resolve_design_path
        from brickcraft.reasoning.planner import plan_assembly
        from brickcraft.sim.jobs import EpisodeJob

        c = self.config
        base = int(getattr(ctx, "seed", 0))
        ex = ExecConfig(max_cycles=c.max_cycles, retries=c.retries)
        specs = []
        for path in c.designs:
            plan = plan_assembly(load_design(resolve_design_path(path)))  # designs/... from any cwd
            specs += [EpisodeJob(plan, base + k, _world_cfg(c), _trial_cfg(c), ScriptedConfig(), ex)
                      for k in range(c.seeds)]
        return {"specs": specs}


@register("sim.episode")
class EpisodeStage(Stage):
    """One long-horizon episode (scripted expert) in its own fresh trial world: spec -> EpisodeResult."""

    version = "1"
    inputs = {"spec": Any}
    outputs = {"episode": EpisodeResult}
    cacheable = False

    @dataclass
    class Config:
        pass

    def run(self, ctx, spec):
        from brickcraft.sim.jobs import run_episode_job

        return {"episode": run_episode_job(spec)}


@register("sim.skill_trials")
class SkillTrialsStage(Stage):
    """All single-step trials in this process (a small convenience; for parallel trials map ``sim.skill_trial``
    over ``sim.skill_cases`` with the engine's process executor, see docs/sim.md)."""

    version = "2"
    inputs = {"cases": list}
    outputs = {"trials": list, "metrics": dict}
    cacheable = False

    @dataclass
    class Config(SimConfig):
        placements: int = 5

    def run(self, ctx, cases):
        from brickcraft.sim.jobs import run_skill_trial_job

        c = self.config
        jobs = skill_trial_specs(cases, c, c.placements, int(getattr(ctx, "seed", 0)))
        prog = getattr(ctx, "progress", lambda it, total=None, desc="": it)
        results = [run_skill_trial_job(j) for j in prog(jobs, total=len(jobs), desc="skill trials")]
        m = skill_trial_metrics(results)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        return {"trials": results, "metrics": m}


@register("bench.sim")
class BenchSimStage(Stage):
    """Simulator speed benchmark (:mod:`brickcraft.sim.bench`): writes ``bench_sim.md`` / ``bench_sim.json``."""

    version = "1"
    inputs = {}
    outputs = {"results": dict}
    cacheable = False
    input_files = {"design": "file"}  # read as given (relative to the working directory)

    @dataclass
    class Config:
        design: str = "designs/pyramid.yaml"
        size: int = 96
        repeats: int = 3
        workers: list = dataclasses.field(default_factory=lambda: [1, 2])

    def run(self, ctx):
        import json

        from brickcraft.bricks.io import atomic_write_text
        from brickcraft.sim.bench import benchmark, table

        c = self.config
        res = benchmark(c.design, c.size, int(getattr(ctx, "seed", 0)), c.repeats, tuple(c.workers))
        run_dir = getattr(ctx, "run_dir", None)
        if run_dir is not None:
            atomic_write_text(run_dir / "bench_sim.md", table(res) + "\n")
            atomic_write_text(run_dir / "bench_sim.json", json.dumps(res, indent=2))
        flat = {}
        for v in ("full", "low"):
            if v in res:
                b = res[v]["both_cameras"]
                flat.update({f"bench/{v}/realtime_x": b["realtime_x"], f"bench/{v}/realtime_x_cpu": b["realtime_x_cpu"],
                             f"bench/{v}/frame_ms": b["frame_ms"], f"bench/{v}/frame_cpu_ms": b["frame_cpu_ms"],
                             f"bench/{v}/physics_realtime_x": res[v]["physics_only"]["realtime_x"]})
        for k, v in res.items():
            if k.startswith("pool_"):
                flat[f"bench/{k}/realtime_x"] = v["realtime_x"]
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(flat)
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("\n%s", table(res))
        return {"results": res}


def sim_config_fields() -> list[str]:
    """Names of the shared simulator config fields (documentation helper)."""
    return [f.name for f in dataclasses.fields(SimConfig)]
