"""Engine adapters of the closed loop: long-horizon plan execution, trial and episode specs, the sim benchmark.

The registered names keep their ``sim.`` prefix (``sim.execute_plan``, ``sim.skill_cases``, ``sim.episode_cases``):
recipes select them through the ``stages/sim/`` option folder.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from brickcraft.engine.stage import Stage, register
from brickcraft.execution.episode import EpisodeResult
from brickcraft.execution.jobs import EpisodeJob, SimConfig, episode_specs, run_job, skill_trial_specs, trial_config, \
    world_config
from brickcraft.execution.step import ExecConfig
from brickcraft.paths import resolve_repo_path
from brickcraft.perception.pipeline import PerceptionConfig
from brickcraft.reasoning.plan import AssemblyPlan
from brickcraft.skills.pick import PickConfig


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
        job = EpisodeJob(plan, seed, world_config(c), trial_config(c),
                         exec=ExecConfig(max_cycles=c.max_cycles, retries=c.retries, pick=pick or PickConfig()))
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
            ep = run_job(job, policy, **hooks)  # policy None: the scripted expert seeded by the run seed
        finally:
            if recorder is not None:
                recorder.close()
            if pp is not None:
                pp.close()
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
    return resolve_repo_path(path)


def _case_files(cases_dir: str) -> list:
    d = resolve_repo_path(cases_dir)  # designs/eval from any working directory
    if not d.is_dir():
        raise FileNotFoundError(f"sim.skill_cases: evaluation set folder {cases_dir!r} does not exist")
    files = sorted(p for p in d.glob("*.yaml") if p.name != "index.yaml")
    if not files:
        raise FileNotFoundError(f"sim.skill_cases: no case files (*.yaml) in {cases_dir!r}")
    return files


class _RepoInputStage(Stage):
    """Shared: file inputs as given when they exist, else relative to the repository root."""

    @classmethod
    def resolve_input(cls, key: str, value: str) -> Path:
        """As given when it exists, else relative to the repository root (as the stage itself looks)."""
        return _design_path(value)


@register("sim.skill_cases")
class SkillCasesStage(_RepoInputStage):
    """Single-step trial specs: every evaluation case (``cases`` input, else the files of ``cases_dir``) x
    ``placements`` seeded placements; each spec carries its world / trial config, so a worker builds its own
    world from it (the map body ``eval.skill_trial``)."""

    version = "1"
    inputs = {"cases": list}
    optional_inputs = frozenset({"cases"})
    outputs = {"specs": list}
    cacheable = False
    input_files = {"cases_dir": "dir"}

    @dataclass
    class Config(SimConfig):
        cases_dir: str = "designs/eval"
        skills: list = dataclasses.field(default_factory=list)  # e.g. [stack, beside]; empty: all
        splits: list = dataclasses.field(default_factory=list)  # [seen] / [unseen]; empty: both
        placements: int = 5

    def run(self, ctx, cases=None):
        c = self.config
        if cases is None:
            from brickcraft.reasoning.evalset import load_eval_case  # only when the cases come from files

            cases = [load_eval_case(p) for p in _case_files(c.cases_dir)]
        specs = skill_trial_specs(cases, c, c.placements, int(getattr(ctx, "seed", 0)), tuple(c.skills or ()),
                                  tuple(c.splits or ()))
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("%d skill trial specs (%d placements each)", len(specs), c.placements)
        return {"specs": specs}


@register("sim.episode_cases")
class EpisodeCasesStage(_RepoInputStage):
    """Long-horizon episode specs: each design planned once (default planner) x ``seeds`` trial seeds."""

    version = "1"
    inputs = {}
    outputs = {"specs": list}
    cacheable = False
    input_files = {"designs": "file"}

    @dataclass
    class Config(SimConfig):
        designs: list = dataclasses.field(default_factory=lambda: ["designs/pyramid.yaml", "designs/stairs.yaml",
                                                                   "designs/house.yaml", "designs/castle.yaml"])
        seeds: int = 6

    def run(self, ctx):
        from brickcraft.bricks.io import load_design
        from brickcraft.reasoning.planner import plan_assembly

        c = self.config
        plans = [plan_assembly(load_design(resolve_repo_path(p))) for p in c.designs]  # designs/... from any cwd
        specs = episode_specs(plans, c, c.seeds, int(getattr(ctx, "seed", 0)))
        return {"specs": specs}


@register("bench.sim")
class BenchSimStage(Stage):
    """Simulator speed benchmark (:mod:`brickcraft.execution.bench`): writes ``bench_sim.md`` / ``bench_sim.json``."""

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

        from brickcraft.atomic import atomic_write_text
        from brickcraft.execution.bench import benchmark, table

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
