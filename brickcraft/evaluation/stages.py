"""Engine adapters of the evaluation: skill-trial and long-horizon aggregation with reports and charts."""

from __future__ import annotations

from dataclasses import dataclass

from brickcraft.bricks.io import atomic_write_text
from brickcraft.engine.stage import Stage, register
from brickcraft.evaluation.completion import skill_trial_metrics
from brickcraft.evaluation.report import (completion_by_design, completion_report_markdown, plot_completion_bars,
                                          plot_skill_bars, skill_report_markdown)


@register("eval.skill_metrics")
class SkillMetricsStage(Stage):
    """Aggregate SkillTrialResults: ``success_rate``, ``success_rate/<skill>[/<seen|unseen>]``, ``trials``,
    ``failures/<class>``; writes ``skill_report.md`` and ``skill_success.png`` (per skill, seen vs unseen)."""

    version = "1"
    inputs = {"results": list}
    outputs = {"metrics": dict}
    cacheable = False

    @dataclass
    class Config:
        chart: bool = True

    def run(self, ctx, results):
        if not results:
            raise ValueError("eval.skill_metrics: no trial results to aggregate")
        m = skill_trial_metrics(results)
        run_dir = getattr(ctx, "run_dir", None)
        if run_dir is not None:
            atomic_write_text(run_dir / "skill_report.md", skill_report_markdown(m, results))
            if self.config.chart:
                plot_skill_bars(m, run_dir / "skill_success.png")
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        return {"metrics": m}


@register("eval.completion_metrics")
class CompletionMetricsStage(Stage):
    """Aggregate EpisodeResults per design (mean +- std completion, failures by class); writes
    ``completion_report.md`` and ``completion.png``."""

    version = "1"
    inputs = {"episodes": list}
    outputs = {"metrics": dict}
    cacheable = False

    @dataclass
    class Config:
        chart: bool = True

    def run(self, ctx, episodes):
        if not episodes:
            raise ValueError("eval.completion_metrics: no episodes to aggregate")
        m = completion_by_design(episodes)
        run_dir = getattr(ctx, "run_dir", None)
        if run_dir is not None:
            atomic_write_text(run_dir / "completion_report.md", completion_report_markdown(m, episodes))
            if self.config.chart:
                plot_completion_bars(m, run_dir / "completion.png")
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        return {"metrics": m}
