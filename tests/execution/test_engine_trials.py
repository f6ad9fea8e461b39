"""Engine-mapped skill trials and the evaluation stages (metrics, reports, charts)."""

from __future__ import annotations

import pytest

from brickcraft.bricks.model import Brick

from execution_helpers import row


def _cases():
    from brickcraft.execution.cases import SkillCase

    return [SkillCase("t/stack", "stack", "seen", row([(0, 0, 0)]), "b0", Brick.make("t", "duplo_2x2", (0, 0, 1))),
            SkillCase("t/beside", "beside", "unseen", row([(0, 0, 0)]), "b0", Brick.make("u", "duplo_2x2", (2, 0, 0)))]


def _pipeline():
    from brickcraft.engine import Pipeline

    return Pipeline({
        "cases": {"stage": "sim.skill_cases", "in": {"cases": "cases"}, "config": {"placements": 1}},
        "trials": {"map": {"over": "cases.specs", "item": "spec"},
                   "body": {"trial": {"stage": "eval.skill_trial", "in": {"spec": "spec"}}},
                   "out": {"results": "trial.result"}},
        "metrics": {"stage": "eval.skill_metrics", "in": {"results": "trials.results"}},
    })


def test_skill_cases_specs_and_filters():
    """Seeds depend only on (run seed, case index, placement); the skills filter rejects unknown names."""
    from brickcraft.engine.context import make_context
    from brickcraft.execution.stages import SkillCasesStage

    ctx = make_context("cases", seed=3)
    specs = SkillCasesStage(SkillCasesStage.Config(placements=2)).run(ctx, cases=_cases())["specs"]
    assert [s.seed for s in specs] == [3000, 3001, 3017, 3018]
    only = SkillCasesStage(SkillCasesStage.Config(placements=1, skills=["beside"])).run(ctx, cases=_cases())
    assert [s.case.skill for s in only["specs"]] == ["beside"]
    with pytest.raises(ValueError, match="matches no case"):
        SkillCasesStage(SkillCasesStage.Config(skills=["stack_twice"])).run(ctx, cases=_cases())


def test_mapped_skill_trials_match_on_serial_and_process(tmp_path):
    import brickcraft.stages_builtin  # noqa: F401  (registers the stages)
    from brickcraft.engine.runner import run_pipeline

    runs = {}
    for ex in ("serial", "process"):
        r = run_pipeline(_pipeline(), seed=1, run_dir=tmp_path / ex, inputs={"cases": _cases()}, cache_dir=None,
                         executor=ex, workers=2)
        runs[ex] = r
    key = lambda r: (r.name, r.skill, r.split, r.seed, r.success, r.failure, r.cycles)  # noqa: E731
    serial, proc = ([key(t) for t in runs[ex]["trials.results"]] for ex in ("serial", "process"))
    assert len(serial) == 2 and serial == proc
    m = runs["serial"]["metrics.metrics"]
    assert m["trials"] == 2 and m["success_rate"] == 1.0
    assert m["success_rate/stack/seen"] == 1.0 and m["success_rate/beside/unseen"] == 1.0
    assert runs["serial"].metrics["success_rate"] == 1.0
    report = list((tmp_path / "serial").rglob("skill_report.md"))
    chart = list((tmp_path / "serial").rglob("skill_success.png"))
    assert report and chart and "| stack | 100.0 % |" in report[0].read_text()


def test_completion_metrics_per_design(tmp_path):
    from brickcraft.engine.context import make_context
    from brickcraft.evaluation.stages import CompletionMetricsStage
    from brickcraft.execution.episode import EpisodeResult

    def ep(design, rate, fails=None):
        return EpisodeResult(rate, int(rate * 4), 4, 0, fails or {}, [], 10, 1.0, design, 0)

    eps = [ep("pyramid", 1.0), ep("pyramid", 0.5, {"misalignment": 1}), ep("castle", 0.75, {"collision": 2})]
    ctx = make_context("completion", seed=0, run_dir=tmp_path)
    m = CompletionMetricsStage(CompletionMetricsStage.Config()).run(ctx, episodes=eps)["metrics"]
    assert m["completion_rate/pyramid"] == 0.75 and abs(m["completion_rate_std/pyramid"] - 0.25) < 1e-12
    assert m["completion_rate/castle"] == 0.75 and m["episodes/castle"] == 1
    assert m["failures/misalignment"] == 1 and m["failures/collision"] == 2 and m["episodes"] == 3
    (png,), (md,) = tmp_path.rglob("completion.png"), tmp_path.rglob("completion_report.md")
    assert png.stat().st_size > 1000
    assert "pyramid | 75.0 +- 25.0 %" in md.read_text()
