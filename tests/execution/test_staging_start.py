"""The single-step trial's ``start`` option (issue #15): ``held`` (default, unchanged) or ``staging``."""

from __future__ import annotations

import numpy as np
import pytest

from brickcraft.evaluation.completion import skill_trial_metrics
from brickcraft.execution.cases import as_skill_case
from brickcraft.execution.context import calibration
from brickcraft.execution.jobs import SimConfig, run_job, skill_trial_specs, trial_world
from brickcraft.execution.staging import draw_staging_pose
from brickcraft.execution.trial import SkillTrialResult
from brickcraft.paths import resolve_repo_path
from brickcraft.reasoning.evalset import load_eval_case
from brickcraft.sim.interface import Action


def _cases(*names):
    return [as_skill_case(load_eval_case(resolve_repo_path(f"designs/eval/{n}.yaml"))) for n in names]


class _Spy:
    """A non-privileged policy that asks for the handover carry, notes where it starts, and lets go at once."""

    views: tuple[str, ...] = ()
    privileged = False
    handover = "above"
    handover_min_m = 0.0

    def __init__(self) -> None:
        self.start_m = None
        self.done = False
        self.phase = ""

    def reset(self, ctx, obs) -> None:
        self.start_m = np.asarray(obs.proprio.ee_pos_m, dtype=float).copy()
        self.done = False

    def act(self, obs) -> Action:
        self.done = True
        return Action(np.asarray(obs.proprio.ee_pos_m, dtype=float), 0.0, 1.0)


def _staging_job(case, seed):
    job = skill_trial_specs([case], SimConfig(), 1, 0, start="staging")[0]
    job.seed = seed
    return job


def test_staging_start_is_drawn_independently_of_the_target():
    a_case, b_case = _cases("beside_seen_00", "stack_unseen_03")
    assert a_case.plan_step().tgt.pos != b_case.plan_step().tgt.pos
    starts, dists = [], []
    for case in (a_case, b_case):
        spy = _Spy()
        r = run_job(_staging_job(case, 1234), spy)
        assert r.start == "staging" and r.privileged == 0  # neither the start nor the (refused) carry is privileged
        starts.append(spy.start_m)
        dists.append(r.start_to_target_xy_m)
        with trial_world(_staging_job(case, 1234)) as world:  # the arm starts at the drawn pose: no carry ran
            want = draw_staging_pose(case.plan_step(), calibration(world), 1234)
        np.testing.assert_allclose(spy.start_m[:2], want.pos_m[:2], atol=2e-3)
    np.testing.assert_allclose(starts[0][:2], starts[1][:2], atol=2e-3)  # same seed, other target: same x/y
    assert dists[0] != pytest.approx(dists[1])


def test_held_start_with_handover_policy_is_unchanged_by_the_option():
    case = _cases("beside_seen_00")[0]
    default = skill_trial_specs([case], SimConfig(), 1, 1)[0]
    assert default.start == "held"
    r = run_job(default, _Spy())
    assert r.start == "held" and r.privileged == 1 and r.start_to_target_xy_m is None


# pinned from the tree before the option existed (commit c84c09b): scripted expert, seed 1, one placement
HELD_BEFORE = {"beside_seen_00": (1000, True, None, 55), "stack_unseen_03": (1017, True, None, 42),
               "stack_offset_seen_05": (1034, True, None, 42)}


@pytest.mark.parametrize("name", sorted(HELD_BEFORE))
def test_held_default_scripted_trial_identical_to_before(name):
    job = skill_trial_specs(_cases(name), SimConfig(), 1, 1)[0]
    offset = {"beside_seen_00": 0, "stack_unseen_03": 17, "stack_offset_seen_05": 34}[name]
    job.seed = 1000 + offset  # the seed the case had among the pinned three
    r = run_job(job)
    assert (job.seed, r.success, r.failure, r.cycles) == HELD_BEFORE[name]
    assert r.privileged == 1 and r.start == "held" and r.start_to_target_xy_m is None


def test_servo_gets_m_ref_from_the_loop_grounding():
    from brickcraft.skills.servo import ServoPolicy

    r = run_job(_staging_job(_cases("beside_seen_00")[0], 1000), ServoPolicy())
    assert r.failure != "perception" and r.success  # it found the target from the grounding's mask_ref
    assert r.privileged == 0


def test_unknown_start_is_refused():
    with pytest.raises(ValueError, match="start"):
        skill_trial_specs(_cases("beside_seen_00"), SimConfig(), 1, 1, start="above")


def test_metrics_report_the_start_to_target_distance_for_staging_runs():
    def res(d, start="staging"):
        return SkillTrialResult("c", "stack", "seen", 0, True, None, 10, 0, start, d)

    m = skill_trial_metrics([res(0.02), res(0.06), res(0.04)])
    assert m["start_to_target_xy_m/median"] == pytest.approx(0.04)
    assert m["start_to_target_xy_m/max"] == pytest.approx(0.06)
    assert m["privileged"] == 0
    held = skill_trial_metrics([res(None, "held")])
    assert not any(k.startswith("start_to_target_xy_m") for k in held)
