"""The coarse approach (skills.approach) and the hover start of its demonstrations (execution.trial)."""

from __future__ import annotations

import numpy as np
import pytest

from brickcraft.execution.jobs import SimConfig, skill_trial_specs, trial_world
from brickcraft.reasoning.evalset import load_eval_case
from brickcraft.sim.geometry import brick_pose_m
from brickcraft.sim.interface import Action
from brickcraft.skills.approach import CoarseApproachConfig, CoarseApproachPolicy, hover_pose_m, with_approach
from brickcraft.skills.learned import LearnedConfig
from brickcraft.skills.null_policy import NullConfig, NullPolicy


class _Inner:
    """Notes the pose it is handed over at and the calls it gets; lets go at once."""

    views: tuple[str, ...] = ("wrist",)
    perception = None
    privileged = False
    marker = "inner"

    def __init__(self) -> None:
        self.start_m = None
        self.resets = 0
        self.done = False
        self.phase = ""

    def reset(self, ctx, obs) -> None:
        self.start_m = np.asarray(obs.proprio.ee_pos_m, dtype=float).copy()
        self.resets += 1

    def act(self, obs) -> Action:
        self.done = True
        self.phase = "release"
        return Action(np.asarray(obs.proprio.ee_pos_m, dtype=float), 0.0, 0.0)


def _spec(name="beside_seen_00", start="staging", seed=1):
    (spec,) = skill_trial_specs([load_eval_case(f"designs/eval/{name}.yaml")], SimConfig(), 1, seed, start=start)
    return spec.case, spec


def test_the_inner_policy_takes_over_at_the_hover_above_the_pixel_estimate():
    case, spec = _spec()
    inner = _Inner()
    pol = CoarseApproachPolicy(inner)
    assert pol.views == ("wrist", "workspace") and pol.marker == "inner"  # the servo's view added; attrs delegated
    assert pol.perception is not None  # the servo's grounding runs for M_ref even when the inner reads no manual
    with trial_world(spec) as w:
        true_xy = brick_pose_m(case.plan_step().tgt, w.offset)[0][:2]
        r = spec.run_in(w, pol)
    assert inner.resets == 1 and r.privileged == 0
    # handed over where the estimate put it (held still), a few cm or less from the true target
    assert np.allclose(inner.start_m[:2], pol.hover_m[:2], atol=0.004)
    assert np.hypot(*(pol.hover_m[:2] - true_xy)) < 0.05
    step = case.plan_step()
    want_z = hover_pose_m(pol.hover_m[:2], step, 0.0, CoarseApproachConfig().clearance_m)[2]
    assert abs(pol.hover_m[2] - want_z) < 0.02  # the plate's height is calibration; a loose bound on it


def test_straight_down_from_the_hover_is_the_coarse_estimates_own_result():
    # the control of a coarse learned skill: where the pixel estimate misses by a stud, straight down fails
    case, spec = _spec("stack_seen_00", seed=4)
    pol = with_approach(NullPolicy(), "coarse")
    with trial_world(spec) as w:
        true_xy = brick_pose_m(case.plan_step().tgt, w.offset)[0][:2]
        r = spec.run_in(w, pol)
    err = float(np.max(np.abs(pol.hover_m[:2] - true_xy)))
    assert r.privileged == 0
    assert err > 0.008, "this trial's camera jitter puts the estimate a stud or more off"
    assert not r.success and r.failure in ("misalignment", "deformation", "grasp")


def test_the_hover_start_is_privileged_and_near_the_target():
    case, spec = _spec("stack_offset_seen_01", start="hover", seed=2)
    inner = _Inner()
    with trial_world(spec) as w:
        true_xy = brick_pose_m(case.plan_step().tgt, w.offset)[0][:2]
        r = spec.run_in(w, inner)
    err = inner.start_m[:2] - true_xy
    assert r.start == "hover" and r.privileged == 1
    assert abs(err[0]) <= 0.036 and abs(err[1]) <= 0.016
    assert r.start_to_target_xy_m == pytest.approx(float(np.hypot(*err)), abs=0.004)


def test_approach_settings_are_checked():
    with pytest.raises(ValueError, match="approach must be one of"):
        LearnedConfig(approach="teleport")
    with pytest.raises(ValueError, match="approach must be one of"):
        NullConfig(approach="above")
    with pytest.raises(ValueError, match="clearance_m"):
        CoarseApproachConfig(clearance_m=0.0)
    assert LearnedConfig(approach="coarse", coarse={"clearance_m": 0.04}).coarse.clearance_m == 0.04
    assert isinstance(with_approach(NullPolicy(), "staging"), NullPolicy)


def test_a_checkpoint_not_trained_from_the_hover_is_refused_behind_the_coarse_approach():
    from brickcraft.skills.learned import load_learned_policy

    cfg = LearnedConfig(checkpoint="brickcraft/skills/weights/policy_small_dim.pt", preset="small", approach="coarse")
    with pytest.raises(ValueError, match="pass policy.approach=staging"):
        load_learned_policy(cfg)
    staging = LearnedConfig(checkpoint=cfg.checkpoint, preset="small", approach="staging")
    assert not isinstance(load_learned_policy(staging), CoarseApproachPolicy)
    # under the look design's defaults the staging checkpoint is refused, naming the preset it needs
    with pytest.raises(ValueError, match="pass policy.preset=small"):
        load_learned_policy(LearnedConfig(checkpoint=cfg.checkpoint))


class _PrivilegedInner(_Inner):
    privileged = True

    def reset(self, ctx, obs, privileged=None) -> None:  # the demonstrator's signature
        super().reset(ctx, obs)
        self.handle = privileged


def test_a_privileged_inner_gets_the_loops_handle_only_at_the_hand_over():
    case, spec = _spec("stack_seen_00", seed=3)
    inner = _PrivilegedInner()
    pol = CoarseApproachPolicy(inner)
    assert pol.privileged and not pol.handed_over
    with trial_world(spec) as w:
        r = spec.run_in(w, pol)
    assert inner.resets == 1 and inner.handle is not None and pol.handed_over
    assert r.privileged == 1  # the demonstrator behind the approach is reported as what it is


def test_a_coarse_demonstration_records_the_expert_from_where_the_pixel_estimate_put_it():
    import tempfile
    from pathlib import Path

    from brickcraft.data.collect import plan_demo_jobs, record_demo
    from brickcraft.data.recording import DemoSettings
    from brickcraft.execution.cases import seen_cases

    (case, _f), = seen_cases("designs/eval", ["stack"], "seen")[:1]
    s = DemoSettings(start="coarse", max_cycles=120)
    with tempfile.TemporaryDirectory() as d:
        (job,) = plan_demo_jobs([case], 1, 0, d, s)
        e = record_demo(job)
        ep = dict(np.load(Path(d) / "episodes" / "000000.npz"))
    assert e["start"] == "coarse" and e["success"]
    # the carry's cycles ran but were not recorded: the first recorded cycle is at the hover, not the staging pose
    assert len(ep["action"]) < e["cycles"]
    first, seated = ep["ee_pos_m"][0], ep["ee_pos_m"][np.argmin(ep["ee_pos_m"][:, 2])]
    assert np.hypot(*(first[:2] - seated[:2])) < 0.04 < e["start_to_target_xy_m"] + 0.04
    assert first[2] - seated[2] > 0.03  # it starts above the clearance, so the recording shows the descent
    with pytest.raises(ValueError, match="start must be one of"):
        DemoSettings(start="teleport")


@pytest.mark.parametrize("start", ["hover", "coarse"])
def test_a_checkpoint_from_fine_phase_demonstrations_runs_only_behind_the_coarse_approach(tmp_path, start):
    from brickcraft.skills.diffusion import DiffusionPolicy
    from brickcraft.skills.learned import expected_policy_config, load_learned_policy

    tiny = {"encoder": {"resize": 64, "crop": 64, "shift_px": 2, "feature_dim": 16, "channels": [8, 16],
                        "strides": [2, 2], "keypoints": 8},
            "unet": {"down_dims": [16, 32], "kernel_size": 3, "n_groups": 4, "step_embed_dim": 16}}
    net = DiffusionPolicy(expected_policy_config("small", tiny))
    net.fit_normalizers(np.random.default_rng(0).normal(size=(20, 5)), np.random.default_rng(1).normal(size=(20, 11)))
    path = net.save_checkpoint(tmp_path / "p.pt", {"overlay": "dim", "start": start})
    assert isinstance(load_learned_policy(LearnedConfig(checkpoint=str(path), preset="small", approach="coarse"),
                                          tiny), CoarseApproachPolicy)
    with pytest.raises(ValueError, match=f"starting at '{start}'.*pass policy.approach=coarse"):
        load_learned_policy(LearnedConfig(checkpoint=str(path), preset="small", approach="staging"), tiny)
