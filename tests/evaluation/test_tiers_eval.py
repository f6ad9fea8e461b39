"""The tier evaluation (issue 17): planning records, per-tier metrics with unplanned designs counted, the report."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest

from brickcraft.evaluation.tiers_eval import (PlannedDesign, design_paths, plan_designs, plot_tiers, tier_metrics,
                                              tier_of, tier_report_markdown)
from brickcraft.reasoning.config import PlannerConfig

ROOT = Path(__file__).resolve().parents[2]


def test_tiers_come_from_the_folder_or_the_file_name():
    assert tier_of(Path("designs/tiers/tier3/x.yaml")) == "tier3"
    assert tier_of(Path("elsewhere/t4_s1_000.yaml")) == "tier4"
    assert tier_of(Path("designs/castle.yaml")) == "design"


def test_planning_records_keep_the_reason_of_a_design_without_a_plan(tmp_path):
    (tmp_path / "tier3").mkdir()
    (tmp_path / "tier3" / "gap.yaml").write_text("name: gap\nbricks:\n  - {id: b1, type: duplo_2x2, pos: [0, 0, 0]}\n"
                                                 "  - {id: b2, type: duplo_2x2, pos: [3, 0, 0]}\n")
    paths = design_paths([str(tmp_path / "tier3"), str(ROOT / "designs" / "pyramid.yaml")])
    recs = plan_designs(paths, PlannerConfig(skills="general"))
    gap, pyr = recs
    assert not gap.planned and gap.tier == "tier3" and "connectivity" in gap.reason
    assert pyr.planned and pyr.bricks == 6
    with pytest.raises(ValueError, match="no such design"):
        design_paths([str(tmp_path / "missing")])


def test_metrics_count_an_unplanned_design_as_built_nothing(tmp_path):
    designs = [PlannedDesign("a", "a", "tier1", 2, True), PlannedDesign("b", "b", "tier1", 2, True),
               PlannedDesign("c", "c", "tier1", 3, None, "operability: ...")]
    eps = [SimpleNamespace(design="a", bricks_placed=2, bricks_total=2, completion_rate=1.0, failures={}),
           SimpleNamespace(design="b", bricks_placed=1, bricks_total=2, completion_rate=0.5,
                           failures={"misalignment": 1, "grasp": 0})]
    m = tier_metrics(designs, eps)
    assert m["planned/tier1"] == pytest.approx(2 / 3)
    assert m["full_build/tier1"] == pytest.approx(1 / 3)
    assert m["completion/tier1"] == pytest.approx(0.5)
    assert m["failures/tier1/planning"] == 1 and m["failures/tier1/misalignment"] == 1
    assert "failures/tier1/grasp" not in m
    md = tier_report_markdown(m, designs, "scripted")
    assert "| tier1 | 3 | 67% | 33% | 50.0% |" in md and "c (tier1): operability" in md
    plot_tiers(m, tmp_path / "t.png")
    assert (tmp_path / "t.png").stat().st_size > 1000


def test_a_design_built_under_several_seeds_counts_the_mean_of_its_episodes():
    designs = [PlannedDesign("a", "a", "tier2", 2, True)]
    step = SimpleNamespace(checks=[(True, True), (True, False)])
    eps = [SimpleNamespace(design="a", bricks_placed=2, bricks_total=2, completion_rate=1.0, failures={},
                           steps=[step]),
           SimpleNamespace(design="a", bricks_placed=1, bricks_total=2, completion_rate=0.5,
                           failures={"perception": 2}, steps=[SimpleNamespace(checks=[(False, True)])])]
    m = tier_metrics(designs, eps)
    assert m["episodes/tier2"] == 2
    assert m["full_build/tier2"] == pytest.approx(0.5) and m["completion/tier2"] == pytest.approx(0.75)
    assert m["failures/tier2/perception"] == 2
    # the visual check against ground truth: 1 of 2 correct placements rejected, the 1 failed attempt accepted
    assert m["visual/tier2/false_reject_rate"] == pytest.approx(0.5)
    assert m["visual/tier2/false_accept_rate"] == pytest.approx(1.0)
    assert m["visual/false_reject_rate"] == pytest.approx(0.5)
    assert "| 100.0% / 50.0% |" in tier_report_markdown(m, designs)
    assert m["privileged"] == 0 and "nothing privileged ran" in tier_report_markdown(m, designs)
    eps[1].privileged = 1  # e.g. the scripted expert
    assert tier_metrics(designs, eps)["privileged"] == 1
