"""The offline measure of a target head (evaluation.target_head) on look demonstrations."""

from __future__ import annotations

import json

import numpy as np
import pytest

from brickcraft.skills.diffusion import DiffusionPolicy, preset_config


@pytest.fixture(scope="module")
def look_store(tmp_path_factory):
    from brickcraft.data.collect import plan_demo_jobs, record_demo
    from brickcraft.data.recording import DemoSettings
    from brickcraft.execution.cases import seen_cases

    root = tmp_path_factory.mktemp("look_store")
    (case, design), = seen_cases("designs/eval", ["stack_offset"], "unseen")[:1]
    s = DemoSettings(start="look", zoom=2, zoom_source="look", max_cycles=120)
    (job,) = plan_demo_jobs([case], 1, 0, root, s, case_files=[design])
    assert record_demo(job)["success"]
    return root


def test_the_head_is_measured_against_the_release_less_tau(look_store, tmp_path):
    from brickcraft.data.store import EpisodeStore, episode_reference_label, episode_top_view, release_xy_m
    from brickcraft.evaluation.target_head import main, target_head_errors

    pol = DiffusionPolicy(preset_config("small_look_target"))
    ckpt = pol.save_checkpoint(tmp_path / "head.pt")
    res = target_head_errors(ckpt, look_store)
    (row,) = res["episodes"]
    ref = EpisodeStore(look_store).episodes()[0]
    a = ref.load(("zoom_rgb", "proprio", "action"))
    view, centre = episode_top_view(ref.info, a["zoom_rgb"][0], a["proprio"][0])
    label, cond = episode_reference_label(ref.info, release_xy_m(a["action"]) - centre)
    pred = pol.predict_reference_xy_m(view, cond)
    assert np.allclose(row["label_m"], label) and np.allclose(row["pred_m"], pred, atol=1e-6)
    assert row["error_m"] == pytest.approx(float(np.linalg.norm(pred - label)), abs=1e-6)
    assert res["all"]["n"] == 1 and res["stack_offset"]["median_mm"] == pytest.approx(row["error_m"] * 1000)
    out = tmp_path / "probe.json"
    assert main(["--checkpoint", str(ckpt), "--store", str(look_store), "--out", str(out)]) == 0
    assert json.loads(out.read_text())["all"]["n"] == 1


def test_a_checkpoint_without_a_head_is_refused_with_a_message(look_store, tmp_path, capsys):
    from brickcraft.evaluation.target_head import main

    ckpt = DiffusionPolicy(preset_config("small_look_top")).save_checkpoint(tmp_path / "top.pt")
    assert main(["--checkpoint", str(ckpt), "--store", str(look_store)]) == 2
    assert "has no target head" in capsys.readouterr().err


def test_the_colour_map_moves_a_view_and_its_condition_alike():
    from brickcraft.data.head_train import colour_jitter
    from brickcraft.skills.diffusion.target_head import reference_cond

    colours = [(0.98, 0.79, 0.0), (0.0, 0.33, 0.75), (1.0, 1.0, 1.0)]
    views = np.stack([np.full((8, 8, 3), np.round(np.array(c) * 255), np.uint8) for c in colours])
    cond = np.stack([reference_cond(c, False) for c in colours])
    out, new = colour_jitter(views, cond, 0.5, np.random.default_rng(1))
    seen = out[:, 0, 0].astype(float) / 255.0
    assert np.allclose(seen, (new[:, :3] + 1.0) / 2.0, atol=1.5 / 255)  # the pixel is the colour the condition names
    assert not np.allclose(new, cond) and np.array_equal(new[:, 3], cond[:, 3])
    same, kept = colour_jitter(views, cond, 0.0, np.random.default_rng(1))
    assert same is views and kept is cond


def test_only_the_head_is_retrained_and_the_command_is_recorded(look_store, tmp_path, capsys):
    import torch

    from brickcraft.data.head_train import main

    src = DiffusionPolicy(preset_config("small_look_target")).save_checkpoint(tmp_path / "src.pt")
    dst = tmp_path / "dst.pt"
    assert main([str(src), str(look_store), str(dst), "--steps", "3", "--batch", "4", "--colour", "0.3"]) == 0
    a, b = DiffusionPolicy.load_checkpoint(src), DiffusionPolicy.load_checkpoint(dst)
    for name in ("obs", "unet"):
        for (k, x), y in zip(a.nets[name].state_dict().items(), b.nets[name].state_dict().values()):
            assert torch.equal(x, y), k
    head_a, head_b = a.nets["target"].state_dict(), b.nets["target"].state_dict()
    assert any(not torch.equal(head_a[k], head_b[k]) for k in head_a)
    assert all(torch.equal(v, b.ema.averaged["target"].state_dict()[k]) for k, v in head_b.items())
    info = b.checkpoint_extra["head_retrain"]
    assert info["steps"] == 3 and info["colour"] == 0.3 and info["looks"] == 1
    assert info["command"].startswith("python -m brickcraft.data.head_train /")  # the program name unquoted
    two = tmp_path / "two.pt"
    assert main([str(src), str(look_store), str(two), "--steps", "2", "--batch", "4",
                 "--extra-store", str(look_store)]) == 0
    info2 = DiffusionPolicy.load_checkpoint(two).checkpoint_extra["head_retrain"]
    assert info2["looks"] == 2 and info2["extra_stores"] == [str(look_store)]  # the extra store's looks joined
    assert main([str(src), str(look_store), str(tmp_path / "y.pt"), "--extra-store", str(tmp_path / "none")]) == 2
    assert not (tmp_path / "y.pt").exists()
    top = DiffusionPolicy(preset_config("small_look_top")).save_checkpoint(tmp_path / "top.pt")
    capsys.readouterr()
    assert main([str(top), str(look_store), str(tmp_path / "x.pt")]) == 2
    assert "has no target head" in capsys.readouterr().err and not (tmp_path / "x.pt").exists()


def test_the_target_xyz_frame_puts_every_release_at_one_point(look_store):
    from brickcraft.data.store import EpisodeStore, episode_target_top_z_m, release_xy_m
    from brickcraft.reasoning.evalset import load_eval_case
    from brickcraft.sim.geometry import PLATE_ORIGIN_M

    store = EpisodeStore(look_store)
    (ref,) = store.episodes()
    raw = ref.load(("action",))["action"]
    top = episode_target_top_z_m(ref.info)
    tgt = load_eval_case(ref.info["case_file"]).target  # the target's own designed layer, not reference + dz
    assert top == pytest.approx(float(PLATE_ORIGIN_M[2]) + (tgt.pos[2] + 1) * tgt.type.height_m, abs=1e-9)
    assert tgt.pos[2] > 1  # a layer well above the plate: z really moves
    (ep,) = store.as_training_dataset(workspace="raw", zoom=True, look_frame="target_xyz").episodes
    opened = int(np.nonzero(raw[:, 4] < 0.5)[0][0])
    assert np.allclose(ep["action"][opened, :2], 0.0, atol=1e-6)  # x/y at the release
    assert ep["action"][opened, 2] == pytest.approx(raw[opened, 2] - top, abs=1e-6)  # z from the designed top
    assert np.allclose(ep["action"][:, 3:], raw[:, 3:])  # yaw and gripper untouched
    assert np.allclose(release_xy_m(raw), raw[opened, :2])
    with pytest.raises(Exception, match="'target_xyz'"):
        store.as_training_dataset(workspace="raw", zoom=True, look_frame="xyz")
