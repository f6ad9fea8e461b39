"""Planner: the paper's structures, replayed plans, infeasible explanations, random structures, plan JSON."""

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from replay import replay_problems

from brickcraft.bricks import Brick, Structure
from brickcraft.bricks.io import load_design
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.generate import random_structure
from brickcraft.reasoning.plan import AssemblyPlan
from brickcraft.reasoning.planner import PlanningError, plan_assembly

ROOT = Path(__file__).resolve().parents[2]
PAPER = ["pyramid", "stairs", "house", "castle"]


@pytest.mark.parametrize("name", PAPER)
def test_paper_structures_plan_with_default_skills_and_replay_valid(name):
    s = load_design(ROOT / "designs" / f"{name}.yaml")
    cfg = PlannerConfig()
    plan = plan_assembly(s, cfg)
    assert len(plan) == len(s) and plan.skill_set == "paper"
    assert replay_problems(plan, cfg) == []
    assert plan_assembly(s, cfg) == plan  # deterministic


def test_castle_plan_uses_the_three_paper_primitives():
    plan = plan_assembly(load_design(ROOT / "designs" / "castle.yaml"))
    used = {tuple(st.tau.vector) for st in plan.steps[1:]}
    assert used == {(0, 0, 1, 0), (1, 0, 1, 0), (2, 0, 0, 0)}


def test_infeasible_design_is_explained():
    s = Structure((Brick.make("b1", "duplo_2x2", (0, 0, 0)), Brick.make("b2", "duplo_2x2", (3, 0, 0))), (24, 24), "gap")
    with pytest.raises(PlanningError) as ei:
        plan_assembly(s)
    ex = ei.value.explanation
    assert "connectivity" in ex["b2"] and "nearest tau [3,0,0,0] from b1" in ex["b2"]
    assert set(ex) == {"b2"}  # b1 can be the hand-placed first brick; b2 is the one nothing reaches
    assert "b2: connectivity" in str(ei.value)


def test_unreachable_brick_in_a_large_design_fails_fast():
    from brickcraft.reasoning.generate import random_structure

    cfg = PlannerConfig(skills="general", camera_anchor="baseplate", max_seconds=20)
    s = random_structure(40, 3, cfg)
    lonely = s.with_brick(Brick.make("lonely", "duplo_2x2", (s.baseplate[0] - 2, 20, 0)))
    with pytest.raises(PlanningError) as ei:
        plan_assembly(lonely, cfg)
    assert set(ei.value.explanation) == {"lonely"} and "budget" not in str(ei.value)


def test_each_criterion_can_block_and_be_switched_off():
    # two bricks side by side along y: with the fingers always closing along y neither can be gripped while the
    # other stands; the explanation names the axis and the neighbour
    s = Structure((Brick.make("a", "duplo_2x2", (0, 0, 0)), Brick.make("b", "duplo_2x2", (0, 2, 0))), (24, 24), "pair")
    with pytest.raises(PlanningError) as ei:
        plan_assembly(s, PlannerConfig(skills="general", grasp_choice="fixed"))
    assert ei.value.explanation["a"].startswith("operability: blocked by b") and "every grasp axis" in str(ei.value)
    assert len(plan_assembly(s, PlannerConfig(skills="general", operability=False))) == 2
    # grasp-aware (the default): the second brick is closed along x, and the plan says so
    plan = plan_assembly(s, PlannerConfig(skills="general"))
    assert len(plan) == 2 and plan.steps[1].grasp_axis == "x"
    assert plan.to_paper_json()[1]["grasp_axis"] == "x"
    # an unstable design is rejected up front, with the utilization
    long = Structure(tuple([Brick.make("base", "duplo_2x2", (0, 0, 0))]
                           + [Brick.make(f"c{i}", "duplo_2x4", (2 * i, 0, i + 1)) for i in range(9)]), (48, 24), "c")
    with pytest.raises(PlanningError, match="not stable"):
        plan_assembly(long, PlannerConfig(skills="general"))


def test_offset_roof_order():
    # the roof brick sits half on each base brick; only +x placements exist in paper T
    s = Structure((Brick.make("b1", "duplo_2x2", (0, 0, 0)), Brick.make("b2", "duplo_2x2", (2, 0, 0)),
                   Brick.make("b3", "duplo_2x2", (1, 0, 1))), (24, 24), "tri")
    plan = plan_assembly(s)
    assert plan.order == ("b1", "b2", "b3") and replay_problems(plan, PlannerConfig()) == []


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(3, 9), st.integers(0, 10_000))
def test_random_valid_structures_always_plan_validly(n, seed):
    cfg = PlannerConfig(skills="general", camera_anchor="baseplate")
    s = random_structure(n, seed, cfg)
    plan = plan_assembly(s, cfg)
    assert replay_problems(plan, cfg) == []


def test_paper_json_round_trip():
    s = load_design(ROOT / "designs" / "house.yaml")
    plan = plan_assembly(s)
    rows = json.loads(plan.dumps())
    assert rows[0]["b_ref"] is None and rows[0]["b_tgt"]["brick_id"] == plan.order[0]
    assert all(len(r["task_encoding"]) == 6 for r in rows[1:])
    # the paper's keys, plus the grasp axis chosen by the operability check (issue 17)
    assert set(rows[1]) == {"step_id", "b_ref", "b_tgt", "task_encoding", "grasp_axis"}
    assert rows[0].get("grasp_axis") is None and all(r["grasp_axis"] in ("x", "y") for r in rows[1:])
    assert AssemblyPlan.from_paper_json(rows, s) == plan
    decoded = AssemblyPlan.from_paper_json(rows, first_pos=s[plan.order[0]].pos)
    assert [(b.id, b.pos) for b in decoded.structure] == [(st.tgt.id, st.tgt.pos) for st in plan.steps]
    rows[3]["task_encoding"] = [9, 0, 0, 0, 0, 0]
    with pytest.raises(ValueError, match="disagrees"):
        AssemblyPlan.from_paper_json(rows, s)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(st.lists(st.tuples(st.sampled_from(["duplo_2x2", "duplo_2x4"]), st.integers(0, 6), st.integers(0, 6),
                          st.integers(0, 2), st.integers(0, 3)), min_size=1, max_size=6))
def test_any_plan_found_for_arbitrary_small_designs_replays_valid(rows):
    from brickcraft.bricks import DesignError, build_structure

    raw = [{"id": f"b{i}", "type": t, "pos": [x, y, z], "rot": r} for i, (t, x, y, z, r) in enumerate(rows)]
    try:
        s = build_structure(raw, [10, 10], "fuzz")
    except DesignError:
        return
    cfg = PlannerConfig(skills="general", max_seconds=10)
    try:
        plan = plan_assembly(s, cfg)
    except PlanningError as exc:
        assert exc.explanation and all(isinstance(v, str) and v for v in exc.explanation.values())
        return
    assert replay_problems(plan, cfg) == []
