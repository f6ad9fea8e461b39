"""Stage adapters of the reasoning package: ``reasoning.dfs`` and ``bench.planner``."""

from __future__ import annotations

import dataclasses
import os
import time
from dataclasses import dataclass, field
from typing import Any

import brickcraft.bricks.stages  # noqa: F401  (registers the codecs of bricks and structures)
from brickcraft.atomic import FILE_MODE, atomic_write_text
from brickcraft.bricks.io import export_ldraw
from brickcraft.bricks.model import Structure
from brickcraft.engine.codec import register_dataclasses
from brickcraft.engine.stage import Stage, register
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.plan import AssemblyPlan, PlanStep
from brickcraft.reasoning.planner import plan_assembly

# Cache codecs of the plan (its bricks and structures: brickcraft.bricks.stages, imported above).
register_dataclasses("reasoning", AssemblyPlan, PlanStep)


@dataclass(frozen=True)
class DfsConfig(PlannerConfig):
    """reasoning.dfs config: every :class:`PlannerConfig` field (brickcraft/reasoning/config.py) plus outputs.

    Attributes:
        write_files: write plan.json and manual.ldr into the node's run folder.
        pictures: also the step pictures (``brickcraft plan`` draws the same ones).
    """

    write_files: bool = True
    pictures: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        self.skill_set()  # validate early: an unknown skill set name fails the recipe before the run

    def planner(self) -> PlannerConfig:
        """The PlannerConfig these values describe (without the output switches)."""
        return PlannerConfig(**{f.name: getattr(self, f.name) for f in dataclasses.fields(PlannerConfig)})


@register("reasoning.dfs")
class DfsPlanner(Stage):
    """Assembly by disassembly with the four criteria; writes plan.json and manual.ldr (and pictures)."""

    version = "1"
    seeded = False
    inputs = {"structure": Structure}
    outputs = {"plan": AssemblyPlan}
    Config = DfsConfig

    def run(self, ctx: Any, structure: Structure) -> dict[str, Any]:
        cfg = self.config.planner()
        t0 = time.perf_counter()
        plan = plan_assembly(structure, cfg)
        dt = time.perf_counter() - t0
        run_dir = getattr(ctx, "run_dir", None)
        if self.config.write_files and run_dir is not None:
            atomic_write_text(run_dir / "plan.json", plan.dumps() + "\n")
            export_ldraw(plan, run_dir / "manual.ldr")
            os.chmod(run_dir / "manual.ldr", FILE_MODE)  # export_ldraw's writer may keep mkstemp's 0600
            if self.config.pictures:
                from brickcraft.reasoning.plan_cli import write_outputs

                write_outputs(plan, run_dir, cfg, pictures=True)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics({"plan_steps": len(plan), "plan_time_s": round(dt, 4)})
        if getattr(ctx, "log", None) is not None:
            ctx.log.info("planned %s: %d steps in %.3f s (skill set %s)", structure.name, len(plan), dt, cfg.skills)
        return {"plan": plan}


@register("bench.planner")
class PlannerBench(Stage):
    """Planner / stability benchmark; writes bench_planner.md and reports the medians as metrics."""

    version = "1"
    seeded = False
    cacheable = False  # a timing measurement
    outputs = {"report": str}

    @dataclass
    class Config:
        sizes: list = field(default_factory=lambda: [25, 50, 100, 200])
        stability_sizes: list = field(default_factory=lambda: [10, 20, 50, 100, 200])
        repeats: int = 3
        seed: int = 0
        plan_cli_repeats: int = 7  # rounds of the `brickcraft plan` command timing (0: skip it)

    def run(self, ctx: Any) -> dict[str, Any]:
        from brickcraft.reasoning.bench import plan_cli_benchmark, run_benchmark

        c = self.config
        prog = getattr(ctx, "progress", None)
        wrap = (lambda it, desc="": prog(it, desc=desc)) if prog else None
        md, metrics = run_benchmark([int(v) for v in c.sizes], [int(v) for v in c.stability_sizes],
                                    int(c.repeats), int(c.seed), progress=wrap)
        if int(c.plan_cli_repeats) > 0:
            md_cli, m_cli = plan_cli_benchmark(int(c.plan_cli_repeats), progress=wrap)
            md += "\n" + md_cli
            metrics.update(m_cli)
        run_dir = getattr(ctx, "run_dir", None)
        if run_dir is not None:
            atomic_write_text(run_dir / "bench_planner.md", md)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics({k: round(v, 5) for k, v in metrics.items()})
        return {"report": md}
