"""Engine adapters of the closed loop: long-horizon plan execution, trial and episode specs, the sim benchmark.

The registered names keep their ``sim.`` prefix (``sim.execute_plan``, ``sim.skill_cases``, ``sim.episode_cases``):
recipes select them through the ``stages/sim/`` option folder.
"""

from __future__ import annotations

import atexit
import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from brickcraft.engine.stage import Stage, register
from brickcraft.execution.episode import EpisodeResult, EpisodeRun, begin_step, end_step, episode_result, \
    start_episode
from brickcraft.execution.jobs import EpisodeJob, SimConfig, episode_specs, job_policy, open_world, \
    pick_area_config, run_job, skill_trial_specs, trial_config, world_config
from brickcraft.execution.step import ExecConfig, StepRun, begin_attempt, begin_skill, end_attempt, policy_act, \
    track, world_act
from brickcraft.paths import resolve_repo_path
from brickcraft.perception.pipeline import PerceptionConfig
from brickcraft.reasoning.plan import AssemblyPlan
from brickcraft.skills.pick import PickConfig


@dataclass
class EpisodeConfig(SimConfig):
    """An episode's world / trial / runner fields plus what it writes to the run folder."""

    record: bool = True  # run.rrd (both cameras every image_every cycles, bricks, actions, wrist force)
    image_every: int = 5
    step_pictures: bool = True  # steps/step_XX.png


@dataclass
class EpisodeOutputs:
    """What an episode writes besides its metrics: the rerun recording, the step pictures, the perception pipeline
    (its sheets and counts), and the hooks that feed them (``on_cycle``, ``on_step``, ``perception``)."""

    recorder: Any = None
    perception: Any = None
    hooks: dict = dataclasses.field(default_factory=dict)

    def close(self) -> None:
        """Close the recording and the perception pipeline's renderer (idempotent)."""
        if self.recorder is not None:
            self.recorder.close()
            self.recorder = None
        if self.perception is not None:
            self.perception.close()


def episode_job(c: EpisodeConfig, plan: AssemblyPlan, seed: int, pick: PickConfig | None) -> EpisodeJob:
    """The episode job of the stage config (a fresh seeded trial world)."""
    return EpisodeJob(plan, seed, world_config(c), trial_config(c),
                      exec=ExecConfig(max_cycles=c.max_cycles, retries=c.retries, pick=pick or PickConfig(),
                                      pick_area=pick_area_config(c)))


def open_outputs(c: EpisodeConfig, plan: AssemblyPlan, seed: int, run_dir: Path | None,
                 perception: PerceptionConfig | None) -> EpisodeOutputs:
    """The episode's recording and perception pipeline under ``run_dir`` (None: perception only, no files)."""
    out = EpisodeOutputs()
    if perception is not None:  # execution by pixels (brickcraft.perception.pipeline)
        from brickcraft.perception.pipeline import PerceptionPipeline

        out.perception = PerceptionPipeline(perception, run_dir / "sheets" if run_dir is not None else None)
    try:
        if run_dir is not None and (c.record or c.step_pictures):
            from brickcraft.sim.record import EpisodeRecorder

            if c.record:
                from brickcraft.viz.recording import Recorder

                out.recorder = Recorder(run_dir / "run.rrd", recording_id=f"{plan.structure.name}-{seed}")
            er = EpisodeRecorder(out.recorder, c.image_every, run_dir / "steps" if c.step_pictures else None,
                                 perception=out.perception)
            out.hooks = {"on_cycle": er.on_cycle if c.record else None, "on_step": er.on_step}
    except BaseException:
        out.close()
        raise
    if out.perception is not None:
        out.hooks["perception"] = out.perception
    return out


def report_episode(ctx: Any, ep: EpisodeResult, out: EpisodeOutputs) -> None:
    """The episode's metrics (and the perception's counts) into the run, one log line per step."""
    if hasattr(ctx, "add_metrics"):
        ctx.add_metrics(ep.metrics())
        if out.perception is not None:
            ctx.add_metrics(out.perception.metrics())
    log = getattr(ctx, "log", None)
    if log is not None:
        for s in ep.steps:
            log.info("step %d %s: %s (retries %d)", s.step_id, s.target_id, "ok" if s.success else s.failure,
                     s.retries)


_EPISODE_INPUTS = {"plan": AssemblyPlan, "policy": Any, "pick": PickConfig, "perception": PerceptionConfig}


@register("sim.execute_plan")
class ExecutePlanStage(Stage):
    """Execute a plan in a fresh seeded trial world: hand-placed first brick, then pick -> skill -> check.

    The whole closed loop in one node; ``recipes/castle.yaml`` composes the same loop from the ``execution.*``
    nodes below (same functions, same results).
    """

    version = "1"
    inputs = _EPISODE_INPUTS
    optional_inputs = frozenset({"policy", "pick", "perception"})
    outputs = {"episode": EpisodeResult}
    cacheable = False
    Config = EpisodeConfig

    def run(self, ctx, plan, policy=None, pick=None, perception=None):
        c = self.config
        seed = int(getattr(ctx, "seed", 0))
        out = open_outputs(c, plan, seed, getattr(ctx, "run_dir", None), perception)
        try:
            ep = run_job(episode_job(c, plan, seed, pick), policy, **out.hooks)  # policy None: the scripted expert
        finally:
            out.close()
        report_episode(ctx, ep, out)
        return {"episode": ep}


# -- the closed loop as nodes (recipes/castle.yaml): thin adapters over execution.episode / execution.step ---------
@dataclass
class LiveEpisode:
    """The live episode a node recipe carries from node to node: the world, the episode's state (privilege log,
    results so far) and its outputs. A handle, not a value: the stages taking it are uncacheable."""

    world: Any
    run: EpisodeRun
    outputs: EpisodeOutputs

    def close(self) -> None:
        """Close the outputs and the world (idempotent)."""
        self.outputs.close()
        if self.world is not None:
            self.world.close()
            self.world = None


class _LoopStage(Stage):
    """A node of the closed loop: uncacheable (it acts on the live world), no config."""

    version = "1"
    cacheable = False


@register("execution.episode")
class EpisodeStartStage(_LoopStage):
    """Open the episode: a fresh seeded trial world, the first brick placed by hand, the recording and the
    perception pipeline (config as ``sim.execute_plan``); ``done`` when the plan has no second step."""

    inputs = _EPISODE_INPUTS
    optional_inputs = frozenset({"policy", "pick", "perception"})
    outputs = {"episode": LiveEpisode, "done": bool}
    Config = EpisodeConfig

    def run(self, ctx, plan, policy=None, pick=None, perception=None):
        c = self.config
        seed = int(getattr(ctx, "seed", 0))
        job = episode_job(c, plan, seed, pick)
        out = open_outputs(c, plan, seed, getattr(ctx, "run_dir", None), perception)
        world = None
        try:
            world = open_world(job)
            h = out.hooks
            ep = start_episode(world, plan, job_policy(job, policy), job.exec, seed, h.get("on_cycle"),
                               h.get("on_step"), h.get("perception"))
        except BaseException:
            out.close()
            if world is not None:
                world.close()
            raise
        live = LiveEpisode(world, ep, out)
        # A later node that raises ends the run without reaching ``execution.report``: close the recording (a
        # complete run.rrd of what happened, no temporary left) and the world when the process exits.
        atexit.register(live.close)
        return {"episode": live, "done": ep.done}


@register("execution.step")
class StepStartStage(_LoopStage):
    """The episode's next plan step, before its first attempt."""

    inputs = {"episode": LiveEpisode}
    outputs = {"step": StepRun}

    def run(self, ctx, episode):
        return {"step": begin_step(episode.run)}


@register("execution.pick")
class PickStage(_LoopStage):
    """Start an attempt: a fresh brick at the feeder when gone, then the pick (the pose pick: privileged)."""

    inputs = {"step": StepRun}
    outputs = {"step": StepRun, "held": bool}

    def run(self, ctx, step):
        return {"step": step, "held": begin_attempt(step)}


@register("execution.ground")
class GroundStage(_LoopStage):
    """Ground the attempt: the carry the policy asks for (to a staging pose; or the privileged one above the
    target), the first observation, the perception's ``before_skill`` (render the expected state, segment, align,
    pre-condition), the policy's reset. Nothing when the attempt's pick failed."""

    inputs = {"step": StepRun, "held": bool}
    outputs = {"step": StepRun}

    def run(self, ctx, step, held):
        if held:
            begin_skill(step)
        return {"step": step}


@register("execution.policy")
class PolicyActStage(_LoopStage):
    """One control cycle's policy inference on the observation and its situated manual; ``acted`` is False when
    the skill no longer runs (done, ``max_cycles``, a failed pick or perception): the cycle then does nothing."""

    inputs = {"step": StepRun}
    outputs = {"step": StepRun, "acted": bool}

    def run(self, ctx, step):
        return {"step": step, "acted": step.cycling and policy_act(step) is not None}


@register("execution.act")
class WorldActStage(_LoopStage):
    """Step the world with the cycle's action and render the next observation."""

    inputs = {"step": StepRun, "acted": bool}
    outputs = {"step": StepRun}

    def run(self, ctx, step, acted):
        if acted:
            world_act(step)
        return {"step": step}


@register("execution.track")
class TrackStage(_LoopStage):
    """Track and overlay the new frame (the perception's ``on_cycle``: the next cycle's situated manual), then the
    cycle hook; ``done`` when the skill is done, its perception failed or ``max_cycles`` cycles ran."""

    inputs = {"step": StepRun, "acted": bool}
    outputs = {"step": StepRun, "done": bool}

    def run(self, ctx, step, acted):
        if acted:
            track(step)
        return {"step": step, "done": not step.cycling}


@register("execution.verify")
class VerifyStage(_LoopStage):
    """After the skill: settle, ground truth, the visual post-condition; ``done`` when the step is over (success,
    a failure not retried, or the attempts used up)."""

    inputs = {"step": StepRun}
    outputs = {"step": StepRun, "done": bool}

    def run(self, ctx, step):
        return {"step": step, "done": end_attempt(step)}


@register("execution.next")
class StepEndStage(_LoopStage):
    """Record the finished step; ``done`` when the episode is over (every step ran, or a failure stops it)."""

    inputs = {"episode": LiveEpisode, "step": StepRun}
    outputs = {"episode": LiveEpisode, "done": bool}

    def run(self, ctx, episode, step):
        if step.result is None:
            raise RuntimeError(f"execution.next: step {step.step.step_id} has no result (its attempts loop stopped "
                               "before the step was over: raise the loop's max_cycles)")
        return {"episode": episode, "done": end_step(episode.run, step.result)}


@register("execution.report")
class EpisodeReportStage(_LoopStage):
    """Close the episode (world, recording, perception) and report its result and metrics."""

    inputs = {"episode": LiveEpisode}
    outputs = {"episode": EpisodeResult}

    def run(self, ctx, episode):
        try:
            if not episode.run.done:
                raise RuntimeError("execution.report: the episode is not over (its steps loop stopped early: "
                                   "raise the loop's max_cycles)")
            ep = episode_result(episode.run)
        finally:
            episode.close()
        report_episode(ctx, ep, episode.outputs)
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
        start: str = "held"  # held: above the target (privileged); staging: issue #15's staging pose

    def run(self, ctx, cases=None):
        c = self.config
        if cases is None:
            from brickcraft.reasoning.evalset import load_eval_case  # only when the cases come from files

            cases = [load_eval_case(p) for p in _case_files(c.cases_dir)]
        specs = skill_trial_specs(cases, c, c.placements, int(getattr(ctx, "seed", 0)), tuple(c.skills or ()),
                                  tuple(c.splits or ()), str(c.start))
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("%d skill trial specs (%d placements each)", len(specs), c.placements)
        return {"specs": specs}


@register("sim.episode_cases")
class EpisodeCasesStage(_RepoInputStage):
    """Long-horizon episode specs: each design planned once (default planner) x ``seeds`` trial seeds."""

    version = "2"  # 2: optional pick input (issue #16: the pick area's pixels or oracle pick)
    inputs = {"pick": PickConfig}
    optional_inputs = frozenset({"pick"})
    outputs = {"specs": list}
    cacheable = False
    input_files = {"designs": "file"}

    @dataclass
    class Config(SimConfig):
        designs: list = dataclasses.field(default_factory=lambda: ["designs/pyramid.yaml", "designs/stairs.yaml",
                                                                   "designs/house.yaml", "designs/castle.yaml"])
        seeds: int = 6

    def run(self, ctx, pick=None):
        from brickcraft.bricks.io import load_design
        from brickcraft.reasoning.planner import plan_assembly

        c = self.config
        plans = [plan_assembly(load_design(resolve_repo_path(p))) for p in c.designs]  # designs/... from any cwd
        specs = episode_specs(plans, c, c.seeds, int(getattr(ctx, "seed", 0)), pick)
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
