import numpy as np
import pytest

from brickcraft.bricks.model import Brick
from brickcraft.evaluation.skill_cases import SkillCase
from brickcraft.sim.execute import execute_plan
from brickcraft.sim.jobs import SkillTrialJob, run_skill_trial_job
from brickcraft.sim.trial import build_world, make_trial
from brickcraft.skills.scripted import ScriptedExpert

from sim_helpers import row

CASES = {
    "stack": (row([(0, 0, 0), (2, 0, 0)]), "b1", Brick.make("t", "duplo_2x2", (2, 0, 1))),
    "stack_offset": (row([(0, 0, 0), (2, 0, 0)]), "b0", Brick.make("t", "duplo_2x2", (1, 0, 1))),
    "beside": (row([(0, 0, 0), (2, 0, 0)]), "b1", Brick.make("t", "duplo_2x2", (4, 0, 0))),
}


@pytest.mark.parametrize("skill", sorted(CASES))
def test_scripted_expert_succeeds_per_skill_on_several_seeds(skill):
    base, ref, tgt = CASES[skill]
    case = SkillCase(f"test/{skill}", skill, "seen", base, ref, tgt)
    results = [run_skill_trial_job(SkillTrialJob(case, seed)) for seed in (0, 1)]
    assert [r.failure for r in results] == [None, None]
    assert all(r.success and r.skill == skill for r in results)


def test_short_pyramid_execution_completes(pyramid_plan):
    trial = make_trial(pyramid_plan.structure, seed=3)
    world = build_world(trial)
    try:
        ep = execute_plan(world, pyramid_plan, ScriptedExpert(seed=3), seed=3)
        assert ep.completion_rate == 1.0, [(s.target_id, s.failures) for s in ep.steps]
        assert ep.bricks_placed == ep.bricks_total == 6
        assert set(world.engaged()) == set(pyramid_plan.structure.ids)
        assert sum(ep.failures.values()) == 0
    finally:
        world.close()


def test_same_seed_same_trial(pyramid_plan):
    a, b, c = (make_trial(pyramid_plan.structure, s) for s in (7, 7, 8))
    assert a == b and a != c
    wa, wb = build_world(a), build_world(b)
    try:
        for w in (wa, wb):
            w.add_brick(pyramid_plan.steps[0].tgt)
        assert wa.offset == wb.offset
        fa, fb = wa.render("workspace"), wb.render("workspace")
        assert np.array_equal(fa.rgb, fb.rgb) and np.array_equal(fa.seg, fb.seg)
    finally:
        wa.close()
        wb.close()
