"""A tiny real collection (one scripted demonstration) through the recipes, then resume and augmentation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from brickcraft.data.collect import DemoSettings, plan_demo_jobs, record_demo, split_count
from brickcraft.execution.cases import seen_cases
from brickcraft.data.store import EpisodeStore, StoreError
from brickcraft.engine import run_recipe

RECIPES = Path(__file__).resolve().parents[2] / "recipes"
EVAL = Path(__file__).resolve().parents[2] / "designs" / "eval"


# the staging design's settings (the recipe's default is the look design, whose start runs the look approach first)
STAGING = ["collect.start=staging", "collect.zoom=3", "collect.zoom_source=workspace"]


def _collect(tmp: Path, run: str):
    return run_recipe(RECIPES / "collect_demos.yaml",
                      ["episodes_per_skill=1", "collect.skills=[stack_offset]", f"collect.eval_dir={EVAL}",
                       f"out={tmp / 'ds'}", "executor=serial", f"hydra.run.dir={tmp / run}", *STAGING])[0]


@pytest.fixture(scope="module")
def collected(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("collect")
    return tmp, _collect(tmp, "run1")


def test_split_count_and_plan_are_stable():
    assert split_count(230, 8) == [29] * 6 + [28] * 2 and sum(split_count(7, 3)) == 7
    cases = [c for c, _ in seen_cases(EVAL, ["beside"])]
    a = plan_demo_jobs(cases, 3, seed=4, store="x")
    b = plan_demo_jobs(cases, 5, seed=4, store="x")
    # more repetitions per case do not renumber or reseed the first ones
    assert {(j.episode, j.seed) for j in a} <= {(j.episode, j.seed) for j in b}
    assert len({j.seed for j in b}) == len(b)


def test_recorded_episode_fields(collected):
    tmp, result = collected
    store = EpisodeStore(tmp / "ds")
    refs = store.episodes()
    assert len(refs) == 1 and result.metrics["demos/new"] == 1
    e = refs[0].info
    assert e["skill"] == "stack_offset" and e["split"] == "seen" and e["tau"][:4] == [1, 0, 1, 0]
    a = refs[0].load()
    t = a["action"].shape[0]
    assert t == e["steps"] > 10
    assert a["ws_rgb"].shape == (t, 96, 96, 3) and a["wrist_rgb"].shape == (t, 96, 96, 3)
    assert np.array_equal(a["ee_pos_m"], a["proprio"][:, :3]) and a["wrist_force_n"].shape == (t, 3)
    for k in ("mask_ref", "mask_str", "mask_grip", "mask_tgt"):
        assert a[k].dtype == bool and a[k].shape == (t, 96, 96) and a[k][0].any(), k
    assert not (a["mask_ref"] & ~a["mask_str"]).any()
    assert not (a["mask_tgt"] & a["mask_str"]).any()
    # the commanded gripper closes then opens (release at the end); the arm moves
    assert a["action"][0, 4] == 1.0 and a["action"][-1, 4] == 0.0
    assert np.ptp(a["ee_pos_m"][:, 2]) > 0.01
    # the staging design (issue 15): a staging start, its distance recorded, and the zoom view
    assert e["start"] == "staging" and e["start_to_target_xy_m"] > 0.0
    assert result.metrics["start_to_target_xy_m/median"] == pytest.approx(e["start_to_target_xy_m"])
    z = a["zoom_rgb"]
    assert z.shape == (t, 96, 96, 3) and z.dtype == np.uint8
    # centred on the reference: its colour fills the crop's centre far more than the 96-px frame's
    ref_rgb = a["ws_rgb"][0][a["mask_ref"][0]].astype(float).mean(axis=0)
    centre = z[0, 40:56, 40:56].reshape(-1, 3).astype(float)
    frame = a["ws_rgb"][0].reshape(-1, 3).astype(float)
    near = lambda px: float(np.mean(np.linalg.norm(px - ref_rgb, axis=1) < 40))  # noqa: E731
    assert near(centre) > 0.5 and near(centre) > 5 * near(frame)


def test_resume_skips_done_and_same_seed_same_data(collected, tmp_path):
    tmp, _ = collected
    store = EpisodeStore(tmp / "ds")
    before = store.digest()
    again = _collect(tmp, "run2")
    assert again.metrics["demos/new"] == 0 and again.metrics["collect/already_done"] == 1
    assert EpisodeStore(tmp / "ds").digest() == before
    # recording the same job into a fresh store gives the same arrays
    job = plan_demo_jobs([seen_cases(EVAL, ["stack_offset"])[0][0]], 1, 0, tmp_path / "other",
                         DemoSettings(start="staging", zoom=3))[0]  # STAGING's settings
    e2 = record_demo(job)
    a1 = store.episodes()[0].load(["action", "ws_rgb"])
    a2 = EpisodeStore(tmp_path / "other").episodes()[0].load(["action", "ws_rgb"])
    assert e2["seed"] == store.episodes()[0].info["seed"]
    assert np.array_equal(a1["action"], a2["action"]) and np.array_equal(a1["ws_rgb"], a2["ws_rgb"])


def test_augment_recipe_writes_manual_layer(collected):
    tmp, _ = collected
    r = run_recipe(RECIPES / "augment.yaml", [f"store={tmp / 'ds'}", "executor=serial", "segmenter=color",
                                              f"hydra.run.dir={tmp / 'aug'}"])[0]
    assert r.metrics["augment/episodes"] == 1
    store = EpisodeStore(tmp / "ds")
    assert store.layers() == ["manual_dim"]
    a = store.episodes()[0].load(layers=["manual_dim"])
    assert a["manual_rgb"].shape == a["ws_rgb"].shape and a["goal_rgb"].shape == (96, 96, 3)
    # dimming never brightens and darkens much of the frame
    assert (a["manual_rgb"].astype(int) <= a["ws_rgb"].astype(int) + 1).all()
    assert a["manual_rgb"].mean() < 0.8 * a["ws_rgb"].mean()
    ds = store.as_training_dataset(workspace="manual_dim", goal=True)
    assert len(ds) == 1 and np.array_equal(ds.episodes[0]["ws_rgb"], a["manual_rgb"])
    # oracle masks: the estimated reference equals the recorded one
    r2 = run_recipe(RECIPES / "augment.yaml", [f"store={tmp / 'ds'}", "executor=serial", "segmenter=oracle",
                                               "overlay=bbox", f"hydra.run.dir={tmp / 'aug2'}"])[0]
    assert r2.metrics["augment/ref_iou_mean"] == 1.0 and store.layers() == ["manual_bbox", "manual_dim"]


def test_recording_policy_stores_the_label_of_a_dart_expert_not_the_executed_action():
    from types import SimpleNamespace

    from brickcraft.data.recorder import EpisodeRecorder, RecordingPolicy
    from brickcraft.sim.world import Action

    class Perturbed:
        views, done, phase = (), False, "aligned"

        def act(self, obs):
            self.label = Action(np.array([0.1, 0.2, 0.3]), 0.0, 1.0)
            return Action(np.array([0.102, 0.199, 0.3]), 0.0, 1.0)

    rec = EpisodeRecorder()
    pol = RecordingPolicy(Perturbed(), rec, masks=False)
    img = np.zeros((4, 4, 3), np.uint8)
    obs = SimpleNamespace(frames={"workspace": img, "wrist": img}, proprio=np.zeros(11, np.float32))
    executed = pol.act(obs)
    assert np.allclose(executed.pos_m, [0.102, 0.199, 0.3])          # the world gets the perturbed command
    assert np.allclose(rec._steps["action"][0][:3], [0.1, 0.2, 0.3])   # the data gets the plan


def test_resume_with_other_recording_settings_is_refused_before_recording(tmp_path, monkeypatch):
    """Resuming into a store recorded with masks, asking for none: refused with the keys named, nothing recorded."""
    import brickcraft.data.stages as data_stages
    from brickcraft.data.collect import collect_demos, recording_settings
    from brickcraft.engine.errors import StageFailed

    from data_helpers import info, synthetic_episode

    def must_not_record(*a, **k):
        raise AssertionError("a demonstration was recorded")

    monkeypatch.setattr(data_stages, "record_demo", must_not_record)
    monkeypatch.setattr("brickcraft.data.collect.record_demo", must_not_record)
    root = tmp_path / "ds"
    store = EpisodeStore.create(root, (96, 96), recording=recording_settings(DemoSettings()))
    store.write_episode(0, synthetic_episode(3, 96), info("stack_offset"))
    before = (root / "index.jsonl").read_bytes()
    with pytest.raises(StageFailed) as err:
        run_recipe(RECIPES / "collect_demos.yaml",
                   ["episodes_per_skill=2", "collect.skills=[stack_offset]", f"collect.eval_dir={EVAL}",
                    f"out={root}", "executor=serial", "collect.masks=false", "collect.noise_xy_mm=3.0",
                    f"hydra.run.dir={tmp_path / 'run'}"])
    msg = str(err.value)
    assert err.value.node == "plan"
    assert "masks: stored True, asked False" in msg and "noise_xy_mm: stored 2.0, asked 3.0" in msg
    assert "image_size" not in msg and "dart_xy_mm" not in msg
    assert (root / "index.jsonl").read_bytes() == before and len(list((root / "episodes").iterdir())) == 1
    # the library entry point refuses the same way
    cases = [c for c, _ in seen_cases(EVAL, ["stack_offset"])][:1]
    with pytest.raises(StoreError, match="dart_xy_mm: stored 0.0, asked 1.5"):
        collect_demos(root, cases, 1, settings=DemoSettings(dart_xy_mm=1.5))
    with pytest.raises(StoreError, match="image_size: stored 96, asked 64"):
        record_demo(plan_demo_jobs(cases, 1, 0, root, DemoSettings(image_size=64))[0])


def test_a_demonstration_whose_approach_fails_is_counted_not_fatal(tmp_path, monkeypatch):
    import brickcraft.data.collect as collect
    from brickcraft.data import stages as data_stages

    class NoCycle:
        success, failure, cycles, start_to_target_xy_m = False, "perception", 0, 0.05

    monkeypatch.setattr(collect, "run_job", lambda *a, **k: NoCycle())
    (case, design), = seen_cases(EVAL, ["stack"])[:1]
    (job,) = plan_demo_jobs([case], 1, 0, tmp_path / "ds", DemoSettings(start="look", zoom=2, zoom_source="look"),
                            case_files=[design])
    e = record_demo(job)
    assert e["recorded"] is False and e["failure"] == "perception" and not e["success"] and e["steps"] == 0
    assert EpisodeStore(tmp_path / "ds").episodes(success=None) == []  # nothing half-written
    out = data_stages.CollectSummaryStage().run(None, [e], str(tmp_path / "ds"))
    assert out["metrics"]["demos/unrecorded"] == 1 and out["metrics"]["demos/success_rate"] == 0.0
