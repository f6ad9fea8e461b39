"""The learned-skill plumbing: closed-loop adapter in a real world, the train stage, checkpoint/recipe checks.

The controller rules themselves are tested one by one in test_controller_*.py; here they run inside ``act``."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch
from controller_helpers import proprio as make_proprio

from brickcraft.data.stages import TrainDiffusionStage
from brickcraft.data.store import EpisodeStore
from brickcraft.engine.context import make_context
from brickcraft.execution.context import observe, step_context
from brickcraft.execution.trial import trial_perception
from brickcraft.perception.types import PerceptionError
from brickcraft.sim.world import Action
from brickcraft.skills.diffusion import CheckpointConfigMismatch, DiffusionPolicy, read_checkpoint
from brickcraft.skills.learned import LearnedConfig, LearnedPolicy, expected_policy_config, load_learned_policy
from brickcraft.skills.proprio import PROPRIO_SLICES
from brickcraft.skills.stages import DiffusionPolicyStage, GIDPPolicyStage

IMG = 24
#: Overrides of the ``small`` preset that make a policy train in well under a second per step.
TINY = {"encoder": {"resize": IMG, "crop": IMG, "shift_px": 2, "feature_dim": 16, "channels": [8, 16],
                    "strides": [2, 2], "keypoints": 8},
        "unet": {"down_dims": [16, 32], "kernel_size": 3, "n_groups": 4, "step_embed_dim": 16}}


@pytest.fixture(autouse=True)
def _one_thread():
    prev = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(prev)


def _synthetic_store(root: Path, episodes: int = 2, steps: int = 12) -> EpisodeStore:
    store = EpisodeStore.create(root, (IMG, IMG))
    rng = np.random.default_rng(0)
    for ep in range(episodes):
        img = rng.integers(0, 255, (steps, IMG, IMG, 3), dtype=np.uint8)
        proprio = rng.normal(0, 0.01, (steps, 11)).astype(np.float32)
        proprio[:, PROPRIO_SLICES["ee_quat_xyzw"]] = [1.0, 0.0, 0.0, 0.0]
        action = np.c_[np.linspace(0.3, 0.35, steps)[:, None].repeat(3, 1), np.zeros(steps),
                       np.ones(steps)].astype(np.float32)
        store.write_episode(ep, {"ws_rgb": img, "wrist_rgb": img[:, ::-1].copy(), "proprio": proprio,
                                 "action": action, "tau": np.array([0, 0, 1, 0, 0, 0])},
                            {"skill": "stack", "split": "seen", "success": True, "seed": ep, "case": f"c{ep}"})
        store.write_layer(ep, "manual_dim", {"manual_rgb": img // 2, "grounded": np.array(True),
                                             "goal_rgb": img[-1]}, {"overlay": "dim"})
    return store


def test_train_stage_writes_a_checkpoint_that_policy_diffusion_loads(tmp_path):
    store = _synthetic_store(tmp_path / "store")
    stage = TrainDiffusionStage(TrainDiffusionStage.Config(policy=TINY, steps=3, batch_size=4, warmup_steps=1,
                                                           checkpoint_every=2, plot_every=0))
    ctx = make_context("train", seed=5, run_dir=tmp_path / "run")
    out = stage.run(ctx, store=store)
    ckpt = Path(out["checkpoint"])
    assert ckpt.is_file() and (ckpt.parent / "loss_curve.png").is_file()
    assert (ckpt.parent / "checkpoints" / "latest.pt").is_file()
    m = out["metrics"]
    assert m["train/steps"] == 3 and m["train/episodes"] == 2 and math.isfinite(m["train/final_loss"])
    assert m["train/samples_per_s"] > 0
    extra = read_checkpoint(ckpt)["extra"]
    assert extra["seed"] == 5 and extra["overlay"] == "dim" and extra["step"] == 3 and extra["command"]
    assert extra["store"] == str(store.root)
    assert "optimizer" not in extra and "optimizer" in read_checkpoint(ckpt.parent / "checkpoints" / "latest.pt")["extra"]
    pol = DiffusionPolicyStage(DiffusionPolicyStage.Config(checkpoint=str(ckpt), policy=TINY, preset="small",
                                                           approach="staging")).run(ctx)["policy"]
    assert isinstance(pol, LearnedPolicy) and pol.variant == "brickcraft"
    assert pol.views == ("workspace", "wrist")
    assert pol.policy.config.seed == 5
    # resume: more steps into the same folder continue from latest.pt
    stage2 = TrainDiffusionStage(TrainDiffusionStage.Config(policy=TINY, steps=5, batch_size=4, warmup_steps=1,
                                                            plot_every=0, out=str(ckpt.parent)))
    m2 = stage2.run(ctx, store=store)["metrics"]
    assert m2["train/resumed_from_step"] == 3 and m2["train/steps"] == 5


def test_extra_stores_join_the_training_set_and_the_cache_key(tmp_path):
    store = _synthetic_store(tmp_path / "store")
    more = _synthetic_store(tmp_path / "more", episodes=3)
    cfg = TrainDiffusionStage.Config(policy=TINY, steps=1, batch_size=4, warmup_steps=1, plot_every=0,
                                     extra_stores=[str(more.root)])
    stage = TrainDiffusionStage(cfg)
    salt = stage.cache_salt()
    out = stage.run(make_context("train", seed=0, run_dir=tmp_path / "run"), store=store)
    assert out["metrics"]["train/episodes"] == 5
    assert read_checkpoint(Path(out["checkpoint"]))["extra"]["extra_stores"] == [str(more.root)]
    more.write_episode(7, more.episodes()[0].load(), {"skill": "stack", "split": "seen", "success": True,
                                                      "seed": 7, "case": "c7"})
    assert stage.cache_salt() != salt and TrainDiffusionStage(TrainDiffusionStage.Config()).cache_salt() is None
    from brickcraft.data.store import StoreError

    bad = TrainDiffusionStage(TrainDiffusionStage.Config(policy=TINY, steps=1, extra_stores=[str(tmp_path / "no")]))
    with pytest.raises(StoreError, match="no episode store"):
        bad.run(make_context("train", seed=0, run_dir=tmp_path / "run2"), store=store)


def test_mismatched_checkpoint_or_overlay_is_refused(tmp_path):
    cfg = expected_policy_config("small", TINY)
    pol = DiffusionPolicy(cfg)
    pol.fit_normalizers(np.random.default_rng(0).normal(size=(20, 5)), np.random.default_rng(1).normal(size=(20, 11)))
    path = pol.save_checkpoint(tmp_path / "p.pt", {"overlay": "dim"})
    with pytest.raises(CheckpointConfigMismatch, match="differing keys: .*encoder"):
        DiffusionPolicyStage(DiffusionPolicyStage.Config(checkpoint=str(path), preset="small")).run(None)  # full small
    with pytest.raises(CheckpointConfigMismatch, match="variant"):
        GIDPPolicyStage(GIDPPolicyStage.Config(checkpoint=str(path), policy=TINY, preset="gi_dp")).run(None)
    with pytest.raises(ValueError, match="manual_dim layer but the recipe asks for overlay='bbox'"):
        load_learned_policy(LearnedConfig(checkpoint=str(path), preset="small", overlay="bbox"), TINY)
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        load_learned_policy(LearnedConfig(checkpoint=str(tmp_path / "missing.pt")))
    assert load_learned_policy(LearnedConfig(checkpoint=str(path), preset="", approach="staging")).variant == "brickcraft"


def _trial_world():
    from brickcraft.data.collect import DemoJob, demo_job
    from brickcraft.execution.cases import seen_cases
    from brickcraft.execution.trial import hold_in_hand
    from brickcraft.sim.build import build_world
    from brickcraft.sim.privileged import Privileged
    from brickcraft.sim.trial import make_trial

    case, _ = seen_cases("designs/eval", ["stack"])[0]
    job = demo_job(DemoJob(0, case, 7, ""))  # the demonstrations' world and trial configs
    step = case.plan_step()
    world = build_world(make_trial(step.after, 7, job.trial), job.world)
    for b in step.before:
        world.add_brick(b, locked=True)
    hold_in_hand(Privileged(world), step.tgt)
    world.settle(1)
    return world, step


def test_adapter_runs_closed_loop_until_the_cycle_limit(tmp_path):
    world, step = _trial_world()
    try:
        ee, _ = world.robot.ee_pose()
        rng = np.random.default_rng(0)
        # relative-frame normalizer ranges of +-5 mm; gripper always closed (a constant dim: never releases)
        actions = np.c_[rng.uniform(-0.005, 0.005, (40, 3)), rng.uniform(-0.1, 0.1, 40), np.ones(40)]
        pol = DiffusionPolicy(expected_policy_config("small", TINY))
        pol.fit_normalizers(actions, np.c_[actions[:, :3], np.tile([1, 0, 0, 0], (40, 1)), rng.normal(size=(40, 4))])
        path = pol.save_checkpoint(tmp_path / "untrained.pt", {"overlay": "dim"})
        learned = load_learned_policy(LearnedConfig(checkpoint=str(path), preset="small", approach="staging",
                                                    rules={"termination": {"max_cycles": 10}}), TINY)
        # the loop's one perception pass (as a single-step trial runs it) feeds the policy its manual
        pp = trial_perception(learned)
        assert pp is not None and pp.cfg.stage("segmentation") == "segmentation.color"
        ctx = step_context(world, step)
        obs = observe(world, learned.views)
        obs.manual = pp.before_skill(ctx, obs, check=False).manual
        assert pp.current.grounding.ok
        learned.reset(ctx, obs)
        cycles = 0
        while not learned.done:
            a = learned.act(obs)
            assert learned.manual is obs.manual.rgb or np.array_equal(learned.manual, obs.manual.rgb)
            assert isinstance(a, Action) and a.pos_m.shape == (3,) and np.all(np.isfinite(a.pos_m))
            assert isinstance(a.yaw_rad, float) and a.gripper == pytest.approx(1.0, abs=1e-5)
            # each chunk stays within 5 mm of the pose it was predicted from: 2 chunks in 10 cycles
            assert np.all(np.abs(a.pos_m - ee) < 0.015)
            assert learned.manual.shape == (96, 96, 3) and learned.manual.dtype == np.uint8
            assert learned.phase in ("approach", "press")
            world.step(a)
            cycles += 1
            obs = observe(world, learned.views)
            obs.manual = pp.on_cycle(obs, a)
            assert cycles <= 10
        assert cycles == 10 and learned.chunks == 2  # 8 actions per chunk, then a second chunk
        assert pp.stats["frames"] == 10  # one perception pass per frame, none inside the policy
        with pytest.raises(RuntimeError, match="after done"):
            learned.act(obs)
        pp.close()
    finally:
        world.close()


def test_the_policy_reads_the_loops_manual_and_has_no_perception_of_its_own(tmp_path):
    pol = DiffusionPolicy(expected_policy_config("small", TINY))
    learned = LearnedPolicy(pol, LearnedConfig())
    assert not any(hasattr(learned, a) for a in ("_segment", "_fallback", "_tracker", "grounding"))
    assert learned.perception["overlay"] == {"_stage_": "overlay.dim", "floor": 0.25, "ramp_px": 10.0}
    assert learned.privileged is False and learned.handover == "staging"  # issue 15: not the privileged carry
    learned.history.reset(tau=np.zeros(6, np.int64))
    from controller_helpers import context

    learned.controller.reset(context(), yaw_rad=0.0)
    obs = _FakeObs(0.3)
    obs.manual = None  # a loop without perception
    with pytest.raises(PerceptionError, match="no situated manual"):
        learned.act(obs)
    with pytest.raises(ValueError, match="perception.overlay is 'overlay.bbox' but overlay='dim'"):
        LearnedPolicy(pol, LearnedConfig(perception={"overlay": {"_stage_": "overlay.bbox"}}))
    with pytest.raises(ValueError, match="unknown group"):
        LearnedConfig(perception={"segmenter": {}})


def test_augmentation_makes_manuals_with_the_policys_perception_phases():
    """The training manuals and the single-step trials' manuals come from the same phases and parameters."""
    from brickcraft.data.augment import AugmentSettings

    assert AugmentSettings().phases() == LearnedConfig().manual_perception()
    bbox = AugmentSettings(overlay="bbox", thickness=2).phases()["overlay"]
    assert bbox == LearnedConfig(overlay="bbox", perception={"overlay": {"thickness": 2}}).manual_perception()["overlay"]


class _FakeObs:
    def __init__(self, z: float, fz: float = 0.0, opening: float = 0.01, frames: bool = True):
        rgb = np.zeros((IMG, IMG, 3), np.uint8)
        self.frames = {"workspace": type("F", (), {"rgb": rgb})(), "wrist": type("F", (), {"rgb": rgb})()} \
            if frames else {}
        p = make_proprio(z=z, fz=fz, opening=opening, xy=(0.3, 0.0)).raw
        self.proprio = type("P", (), {"as_array": lambda self_: p})()


class _ScriptedNet:
    """Stands in for DiffusionPolicy: returns a scripted chunk queue (closed, closed, ..., then open)."""

    def __init__(self, chunks):
        from brickcraft.skills.diffusion.config import small_config

        self.config = small_config(variant="gi_dp")
        self.chunks = list(chunks)

    def predict_action(self, obs, seed=None):
        assert obs["ws_rgb"].shape[0] == 2 and "goal_rgb" in obs and "tau" not in obs
        return self.chunks.pop(0)

    def predict_action_samples(self, obs, k, seed=None, noise_scale=1.0):
        return np.stack([self.predict_action(obs, seed)] * k)


def _started(lp: LearnedPolicy) -> LearnedPolicy:
    """``lp`` as after a grounded ``reset`` (GI-DP: only the goal image), without a world."""
    from controller_helpers import context

    lp.history.reset(goal_rgb=np.zeros((IMG, IMG, 3), np.uint8))
    lp.controller.reset(context(), yaw_rad=0.0)
    return lp


def test_act_runs_the_rules_and_ends_after_release_and_retreat():
    closed = np.tile([0.3, 0.0, 0.1, 0.0, 1.0], (8, 1))
    opened = np.tile([0.3, 0.0, 0.1, 0.0, 0.0], (8, 1))
    only_termination = {name: {"enabled": False} for name in ("grasp_loss", "release_latch", "hold_until_contact",
                                                              "press_timeout", "velocity_limit", "slow_zone",
                                                              "contact_press", "force_guard", "guarded_move")}
    lp = _started(LearnedPolicy(_ScriptedNet([closed, opened, opened]), LearnedConfig(
        sampler={"samples": 1, "noise_scale_xy": 1.0},
        rules={**only_termination, "termination": {"retreat_m": 0.02, "retreat_cycles": 50}})))
    assert lp.controller.names == ("termination",)
    for _ in range(8):
        lp.act(_FakeObs(0.10, fz=12.0))
    assert lp.phase == "press" and not lp.done and lp.cycles == 8
    lp.act(_FakeObs(0.10))  # first open command: the release
    assert lp.phase == "release" and not lp.done
    for z in (0.105, 0.11, 0.115):
        lp.act(_FakeObs(z))
        assert lp.phase == "retreat" and not lp.done
    lp.act(_FakeObs(0.121))  # 2 cm above the release height
    assert lp.done
    with pytest.raises(RuntimeError, match="after done"):
        lp.act(_FakeObs(0.13))


def test_act_applies_the_default_rules_to_the_network_command():
    # a chunk that jumps 5 cm down and votes to open in free air: velocity limit, hold-until-contact and the
    # guarded move shape it before the arm sees it
    chunk = np.tile([0.3, 0.0, 0.05, 0.0, 0.2], (8, 1))
    lp = _started(LearnedPolicy(_ScriptedNet([chunk]), LearnedConfig()))
    a = lp.act(_FakeObs(0.3))
    assert np.allclose(a.pos_m, [0.3, 0.0, 0.29]) and a.gripper == 1.0 and a.max_push_n == 12.0
    assert lp.rule_counts["velocity_limit"] == 1 and lp.rule_counts["hold_until_contact"] == 1
    assert lp.phase == "approach" and not lp.done


def test_handover_carries_the_picked_brick_above_the_target_privileged():
    """Long-horizon start: after the pick (above the feeder) the execution layer's privileged handover carries the
    brick to where the demonstrations start; the run's privilege log records it."""
    from brickcraft.bricks.io import load_design
    from brickcraft.execution.handover import run_handover
    from brickcraft.reasoning.planner import plan_assembly
    from brickcraft.sim.build import build_world
    from brickcraft.sim.privileged import PrivilegeLog
    from brickcraft.sim.trial import TrialConfig, make_trial
    from brickcraft.sim.world import WorldConfig
    from brickcraft.skills.pick import PickConfig, pick
    from brickcraft.skills.scripted import ScriptedExpert

    plan = plan_assembly(load_design("designs/pyramid.yaml"))
    world = build_world(make_trial(plan.structure, 3, TrialConfig(distractors=(0, 0))), WorldConfig())
    try:
        world.add_brick(plan.steps[0].tgt, locked=True)
        step = plan.steps[1]
        world.spawn_at_feeder(step.tgt)
        log = PrivilegeLog(world)
        assert pick(log.handle("pick.pose"), step.tgt.id, PickConfig(), np.random.default_rng(0)).ok
        ee0, _ = world.robot.ee_pose()
        ctx = step_context(world, step)
        seen = []
        h = run_handover(log.handle("execution.handover"), ctx, 0.03, on_cycle=lambda *a: seen.append(a[3]))
        assert 0 < h.cycles < 200 and not h.lost and len(seen) == h.cycles
        above = ScriptedExpert().waypoints(step, log.handle("test"), None)[1].pos_m
        ee1, _ = world.robot.ee_pose()
        assert np.linalg.norm(ee1 - above) < 0.02 < np.linalg.norm(ee0 - above)
        assert run_handover(log.handle("execution.handover"), ctx, 0.03).cycles == 0  # already there: no carry
        assert log.privileged == 1 and {"pick.pose", "execution.handover"} <= log.used
    finally:
        world.close()


def test_committed_checkpoint_matches_the_default_stage_config():
    """The shipped policy loads under stages/policy/diffusion.yaml's defaults (preset, overlay) and acts."""
    import yaml

    from brickcraft.paths import REPO_ROOT

    stage = yaml.safe_load((REPO_ROOT / "stages/policy/diffusion.yaml").read_text())
    cfg = LearnedConfig(**{k: v for k, v in stage.items() if k not in ("_stage_", "policy")})  # nested as in YAML
    learned = load_learned_policy(cfg)
    assert learned.controller.names[-1] == "termination" and len(learned.controller.names) == 10
    pc = learned.policy.config
    assert pc.variant == "brickcraft" and pc.action_frame == "absolute_pos" and pc.encoder.name == "small"
    assert pc.target_head.enabled and pc.target_head.frame_z  # the look design: the target head, z in its frame
    assert cfg.approach == "look"
    extra = learned.policy.checkpoint_extra
    assert "recipes/train.yaml" in extra["command"] and extra["overlay"] == "dim" and extra["step"] > 0
    assert extra["preset"] == stage["preset"] and extra["start"] == "look"  # trained on look demonstrations
    collect = yaml.safe_load((REPO_ROOT / "stages/collect/demos.yaml").read_text())
    assert collect["start"] == extra["start"] and collect["zoom_source"] == "look"  # the default chain rebuilds it


def test_grasp_loss_in_act_ends_the_skill_before_the_network_runs():
    lp = _started(LearnedPolicy(_ScriptedNet([]), LearnedConfig()))  # no chunk: any network call would fail
    lp.controller.state.yaw_cmd = 0.7
    assert lp.controller.preempt(make_proprio(opening=0.031)) is None  # the first learned cycle: the held width
    a = lp.act(_FakeObs(0.1, opening=0.0, frames=False))  # closing on nothing: no views, no grounding needed
    assert lp.done and lp.aborted and lp.phase == "lost" and lp.cycles == 0
    assert a.gripper == 0.0 and a.yaw_rad == pytest.approx(0.7) and np.allclose(a.pos_m, [0.3, 0.0, 0.1])
    off = _started(LearnedPolicy(_ScriptedNet([]), LearnedConfig(rules={"grasp_loss": {"enabled": False}})))
    assert "grasp_loss" not in off.controller.names and off.controller.preempt(make_proprio(opening=0.0)) is None


def test_castle_recipe_defaults_to_the_committed_learned_policy():
    from brickcraft.engine.recipe import load_recipe
    from brickcraft.paths import REPO_ROOT, resolve_repo_path

    for name in ("castle", "pyramid"):
        r = load_recipe(REPO_ROOT / "recipes" / f"{name}.yaml")
        policy = r.cfg["policy"]
        assert policy["_stage_"] == "policy.diffusion"
        assert resolve_repo_path(policy["checkpoint"]).is_file()
    scripted = load_recipe(REPO_ROOT / "recipes" / "castle.yaml", ["policy=scripted"])
    assert scripted.cfg["policy"]["_stage_"] == "policy.scripted"


def test_periodic_rollouts_record_closed_loop_trials_of_each_checkpoint(tmp_path):
    """rollouts=N runs N single-step trials after each periodic checkpoint and at the end (jsonl + png)."""
    import json

    store = _synthetic_store(tmp_path / "store")
    stage = TrainDiffusionStage(TrainDiffusionStage.Config(policy=TINY, steps=3, batch_size=4, warmup_steps=1,
                                                           checkpoint_every=2, plot_every=0, rollouts=1,
                                                           rollout_max_cycles=3, out=str(tmp_path / "t")))
    m = stage.run(make_context("train", seed=0, run_dir=tmp_path / "run"), store=store)["metrics"]
    rows = [json.loads(x) for x in (tmp_path / "t" / "rollouts.jsonl").read_text().splitlines()]
    assert [r["step"] for r in rows] == [2, 3] and all(r["trials"] == 1 and r["split"] == "seen" for r in rows)
    # three cycles of an untrained policy cannot place a brick: the trials really ran and failed
    assert all(r["success_rate"] == 0.0 and sum(r["failures"].values()) == 1 for r in rows)
    assert m["train/rollout_success"] == 0.0 and m["train/rollout_wall_s"] > 0
    assert (tmp_path / "t" / "rollouts.png").is_file()


def test_sampling_temperature_reaches_the_sampler_per_action_dimension(monkeypatch):
    pol = DiffusionPolicy(expected_policy_config("small", TINY))
    seen = []

    def fake_samples(obs, k, seed=None, noise_scale=1.0):
        seen.append((k, list(noise_scale)))
        return np.stack([np.full((8, 5), float(i)) for i in range(k)])

    monkeypatch.setattr(pol, "predict_action_samples", fake_samples)
    chunk = LearnedPolicy(pol, LearnedConfig(sampler={"samples": 3, "noise_scale_xy": 0.5}))._predict({})
    assert seen[-1] == (3, [0.5, 0.5, 1.0, 1.0, 1.0]) and np.allclose(chunk, 1.0)  # per-step median of 0, 1, 2
    LearnedPolicy(pol, LearnedConfig(sampler={"samples": 1, "noise_scale": 0.0, "noise_scale_xy": 0.0}))._predict({})
    assert seen[-1] == (1, [0.0] * 5)  # one cold sample still goes through the scaled sampler




def test_denoise_steps_change_the_sampling_schedule_only():
    from brickcraft.skills.learned import SamplerConfig

    pol = DiffusionPolicy(expected_policy_config("small", TINY))
    assert pol.scheduler.num_inference_steps == 10
    LearnedPolicy(pol, LearnedConfig(sampler={"denoise_steps": 4}))
    assert pol.scheduler.num_inference_steps == 4 and len(pol.scheduler.timesteps()) == 4
    pol.set_inference_steps(0)
    assert pol.scheduler.num_inference_steps == 10
    with pytest.raises(ValueError, match="denoise_steps must be >= 0"):
        SamplerConfig(denoise_steps=-1)
    with pytest.raises(ValueError, match="inference steps must be in"):
        pol.set_inference_steps(10_000)


def test_the_sampler_runs_the_frozen_unet_unless_told_otherwise():
    pol = DiffusionPolicy(expected_policy_config("small", TINY))
    LearnedPolicy(pol, LearnedConfig(sampler={"trace": False}))
    assert pol._frozen_unets is None
    LearnedPolicy(pol, LearnedConfig())
    assert pol._frozen_unets == {}
