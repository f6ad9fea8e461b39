import numpy as np
import pytest

from brickcraft.bricks.model import Brick
from brickcraft.execution.cases import SkillCase
from brickcraft.execution.episode import execute_plan
from brickcraft.execution.jobs import SkillTrialJob, run_job
from brickcraft.sim.build import build_world
from brickcraft.sim.trial import make_trial
from brickcraft.skills.scripted import ScriptedExpert

from execution_helpers import row

CASES = {
    "stack": (row([(0, 0, 0), (2, 0, 0)]), "b1", Brick.make("t", "duplo_2x2", (2, 0, 1))),
    "stack_offset": (row([(0, 0, 0), (2, 0, 0)]), "b0", Brick.make("t", "duplo_2x2", (1, 0, 1))),
    "beside": (row([(0, 0, 0), (2, 0, 0)]), "b1", Brick.make("t", "duplo_2x2", (4, 0, 0))),
}


@pytest.mark.parametrize("skill", sorted(CASES))
def test_scripted_expert_succeeds_per_skill_on_several_seeds(skill):
    base, ref, tgt = CASES[skill]
    case = SkillCase(f"test/{skill}", skill, "seen", base, ref, tgt)
    results = [run_job(SkillTrialJob(case, seed)) for seed in (0, 1)]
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
        # the pose pick and the scripted demonstrator are privileged: the run says so
        assert ep.privileged == 1 and ep.metrics()["privileged"] == 1
        assert set(ep.privileged_parts) == {"pick.pose", "policy.ScriptedExpert"}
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


class _Spy:
    """Passes a policy through, keeping (executed action, label, phase, held-brick bottom height) per cycle."""

    def __init__(self, policy):
        self.policy, self.rows = policy, []
        self.views = getattr(policy, "views", ())

    done = property(lambda self: self.policy.done)
    phase = property(lambda self: self.policy.phase)

    privileged = True  # the scripted expert inside takes the privileged handle

    def reset(self, ctx, obs, privileged):
        self.policy.reset(ctx, obs, privileged)

    def act(self, obs):
        a = self.policy.act(obs)
        lab = self.policy.label
        bottom = float(lab.pos_m[2]) - self.policy._bottom_below_ee
        self.rows.append((a.pos_m.copy(), lab.pos_m.copy(), self.policy.phase, bottom - self.policy._top_z))
        return a


def test_dart_expert_perturbs_the_descent_but_labels_the_plan_and_still_seats():
    from brickcraft.execution.step import ExecConfig
    from brickcraft.execution.trial import run_skill_trial
    from brickcraft.skills.scripted import ScriptedConfig

    base, ref, tgt = CASES["beside"]
    case = SkillCase("test/beside", "beside", "seen", base, ref, tgt)
    step = case.plan_step()
    world = build_world(make_trial(step.after, 5))
    try:
        spy = _Spy(ScriptedExpert(ScriptedConfig(dart_xy_mm=2.0), seed=5))
        r = run_skill_trial(world, step, spy, ExecConfig(retries=0), 5, case.name, case.skill, case.split)
    finally:
        world.close()
    assert r.success, r.failure
    off_mm = np.array([np.linalg.norm(a[:2] - lab[:2]) * 1000 for a, lab, _, _ in spy.rows])
    z_gap = np.array([g for *_, g in spy.rows])
    phases = [ph for _, _, ph, _ in spy.rows]
    assert all(np.array_equal(a[2], lab[2]) for a, lab, _, _ in spy.rows)   # only x/y is perturbed
    assert off_mm.max() > 1.0                                              # the descent really is off the plan
    near = z_gap < 0.004
    assert near.any() and off_mm[near].max() == 0.0                        # never within 4 mm of the top
    assert all(o == 0.0 for o, ph in zip(off_mm, phases) if ph not in ("above", "aligned"))


def test_fixed_trial_config_randomizes_nothing(pyramid_plan):
    """``randomize: false`` (TrialConfig.fixed) gives every seed the nominal placement, camera and light."""
    from brickcraft.execution.jobs import SimConfig, trial_config
    from brickcraft.sim.geometry import NOMINAL_OFFSET_STUDS

    a, b = (make_trial(pyramid_plan.structure, s, trial_config(SimConfig(randomize=False))) for s in (1, 2))
    assert a.offset_studs == b.offset_studs == NOMINAL_OFFSET_STUDS
    assert a.camera == b.camera and a.lighting == b.lighting
    assert a.distractors == b.distractors == [] and a.feeder_dpos_m == (0.0, 0.0) and a.feeder_dyaw_rad == 0.0
    randomized = [make_trial(pyramid_plan.structure, s, trial_config(SimConfig())) for s in (1, 2)]
    assert randomized[0] != randomized[1]
