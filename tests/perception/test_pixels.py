"""Execution by pixels: the perception pipeline in the plan executor (grounding, tracking, visual checks)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from brickcraft.bricks.io import load_design
from brickcraft.execution.episode import execute_plan
from brickcraft.execution.step import ExecConfig, run_step
from brickcraft.perception.pipeline import PerceptionPipeline
from brickcraft.perception.stages import oracle_config, perception_config
from brickcraft.reasoning.planner import plan_assembly
from brickcraft.sim.record import EpisodeRecorder
from brickcraft.sim.build import build_world
from brickcraft.sim.trial import make_trial
from brickcraft.sim.world import WorldConfig
from brickcraft.skills.scripted import ScriptedConfig, ScriptedExpert

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def pyramid_plan():
    return plan_assembly(load_design(ROOT / "designs" / "pyramid.yaml"))


def _world(plan, seed: int):
    return build_world(make_trial(plan.structure, seed), WorldConfig(robot="panda_long", visual_detail="low"))


class FakeRecorder:
    """Collects the image entities logged per frame (stands in for ``viz.recording.Recorder``)."""

    enabled = True

    def __init__(self) -> None:
        self.frame = 0
        self.images: dict[int, set[str]] = {}

    def set_frame(self, frame: int, sim_time_s: float | None = None) -> None:
        self.frame = frame

    def image(self, entity: str, rgb) -> None:
        assert np.asarray(rgb).ndim == 3
        self.images.setdefault(self.frame, set()).add(entity)

    def scalars(self, *a) -> None:
        pass

    def bricks(self, *a) -> None:
        pass

    def text(self, *a) -> None:
        pass


class WrongFirstAttempt:
    """The scripted expert, but its first run puts the brick ``shift`` studs further along x than planned."""

    def __init__(self, seed: int, shift: int = 2) -> None:
        self.inner = ScriptedExpert(ScriptedConfig(), seed)
        self.shift = shift
        self.runs = 0
        self.views = ()
        self.privileged = True  # wraps the scripted expert: it takes the privileged handle

    def reset(self, ctx, obs, privileged) -> None:
        if self.runs == 0:
            step = ctx.step
            step = dataclasses.replace(step, tau=dataclasses.replace(step.tau, dx=step.tau.dx + self.shift))
            ctx = dataclasses.replace(ctx, step=step)
        self.runs += 1
        self.inner.reset(ctx, obs, privileged)

    def act(self, obs):
        return self.inner.act(obs)

    @property
    def done(self) -> bool:
        return self.inner.done

    @property
    def phase(self) -> str:
        return self.inner.phase


def test_config_from_option_dicts_checks_names_and_keys():
    cfg = perception_config({"_stage_": "segmentation.color", "min_area_px": 4}, {"_stage_": "alignment.ecc"},
                            {"_stage_": "tracking.flow", "reseed_every": 3}, {"_stage_": "overlay.bbox"},
                            {"_stage_": "verification.visual", "post_iou": 0.8})
    assert [cfg.stage(g) for g in ("segmentation", "tracking", "overlay")] == \
        ["segmentation.color", "tracking.flow", "overlay.bbox"]
    ph = cfg.phases
    assert ph["segmentation"].config.min_area_px == 4 and ph["tracking"].config.reseed_every == 3
    assert ph["verification"].config.post_iou == 0.8 and not cfg.privileged and oracle_config().privileged
    with pytest.raises(ValueError, match="'post_io' of verification.visual: unknown config key.*post_iou"):
        perception_config(verification={"_stage_": "verification.visual", "post_io": 0.8})
    with pytest.raises(ValueError, match="unknown stage 'tracking.sam3'.*tracking.flow"):
        perception_config(tracking={"_stage_": "tracking.sam3"})
    with pytest.raises(ValueError, match="post_rank_score must be one of corr, iou"):
        perception_config(verification={"_stage_": "verification.visual", "post_rank_score": "l2"})


def test_recipe_validation_catches_unknown_perception_keys():
    from brickcraft.engine.recipe import load_recipe

    load_recipe(ROOT / "recipes" / "castle.yaml", ["segmentation=oracle", "tracking=oracle"])  # valid
    with pytest.raises(Exception, match="perception: config.overlay.ramp: .*unknown config key.*ramp_px"):
        load_recipe(ROOT / "recipes" / "castle.yaml", ["+overlay.ramp=3"])


def test_pixel_pyramid_run_writes_sheets_and_rrd(tmp_path):
    """A whole pyramid with the recipe's default pixel pipeline (unet, ecc, reseg, dim, visual), scripted skill."""
    from brickcraft.engine.recipe import load_recipe, run_loaded

    recipe = load_recipe(ROOT / "recipes" / "pyramid.yaml", ["seed=1", "policy=scripted"])
    run_loaded(recipe, tmp_path)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["completion_rate"] == 1.0
    assert metrics["perception/groundings"] >= 5 and metrics["perception/grounded_rate"] >= 0.8
    assert metrics["perception/frames"] > 100
    sheets = sorted((tmp_path / "execute" / "sheets").glob("step_*.png"))
    assert [p.name for p in sheets] == [f"step_{i:02d}.png" for i in range(1, 6)]
    img = cv2.imread(str(sheets[0]))
    assert img.shape[1] > 3.5 * img.shape[0]  # four panels side by side
    rrd = (tmp_path / "execute" / "run.rrd").read_bytes()
    for entity in (b"camera/workspace", b"perception/manual", b"perception/masks", b"perception/reference"):
        assert entity in rrd, entity


def test_wrong_placement_rejected_by_visual_postcondition_and_retried(pyramid_plan, tmp_path):
    step = pyramid_plan.steps[1]  # b2 beside b1; the first run puts it 2 studs too far
    world = _world(pyramid_plan, 3)
    try:
        world.add_brick(pyramid_plan.steps[0].tgt, locked=True)
        with PerceptionPipeline(perception_config(), sheets_dir=tmp_path / "sheets") as pp:
            rec = FakeRecorder()
            er = EpisodeRecorder(rec, image_every=4, perception=pp)
            r = run_step(world, step, WrongFirstAttempt(3), ExecConfig(), np.random.default_rng(3),
                         on_cycle=er.on_cycle, perception=pp)
            shown = [f for f, names in rec.images.items() if "camera/workspace" in names]
            assert len(shown) > 10  # every recorded frame carries the masks and the situated manual
            assert all({"perception/manual", "perception/masks"} <= rec.images[f] for f in shown)
            assert pp.stats["post_truth_fail"] == 1 and pp.stats["post_false_accept"] == 0  # seen as wrong
            assert pp.stats["post_checks"] == 2 and pp.stats["post_false_reject"] == 0
        assert r.failures[0] == "misalignment" and r.retries == 1 and r.success
        assert (tmp_path / "sheets" / "step_01.png").exists()
    finally:
        world.close()


def test_grounding_failure_is_a_perception_failure_not_a_crash(pyramid_plan):
    step = pyramid_plan.steps[1]
    world = _world(pyramid_plan, 0)  # the reference brick b1 was never placed: nothing to ground on
    try:
        with PerceptionPipeline(perception_config()) as pp:
            r = run_step(world, step, ScriptedExpert(ScriptedConfig(), 0), ExecConfig(retries=1),
                         np.random.default_rng(0), perception=pp)
            assert pp.stats["groundings"] == 2 and pp.stats["grounded"] == 0
        assert not r.success and r.failures == ["perception", "perception"]
        assert "perception" in r.detail
    finally:
        world.close()


def test_oracle_pipeline_gives_the_simulator_state_run(pyramid_plan):
    def run(perception):
        world = _world(pyramid_plan, 2)
        try:
            return execute_plan(world, pyramid_plan, ScriptedExpert(ScriptedConfig(), 2), ExecConfig(), 2,
                                perception=perception)
        finally:
            world.close()

    plain = run(None)
    with PerceptionPipeline(oracle_config()) as pp:
        seen = run(pp)
        assert pp.stats["post_checks"] == len(pyramid_plan.steps) - 1 and pp.stats["post_reject"] == 0
    assert seen.completion_rate == plain.completion_rate == 1.0
    assert [(s.success, s.retries, s.failures, s.cycles) for s in seen.steps] == \
        [(s.success, s.retries, s.failures, s.cycles) for s in plain.steps]
