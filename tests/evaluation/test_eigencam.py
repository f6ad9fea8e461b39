"""EigenCAM figures of a BrickCraft and a GI-DP checkpoint on the same freshly rendered scripted frames."""

from __future__ import annotations

import numpy as np
import pytest

import brickcraft.stages_builtin  # noqa: F401  (registers the stages)

from evaltest_helpers import EVAL_DIR, tiny_checkpoint


def test_eigencam_stage_writes_side_by_side_grid(tmp_path):
    from brickcraft.engine.context import make_context
    from brickcraft.evaluation.stages import EigenCAMStage

    bc = tiny_checkpoint(tmp_path / "bc.pt", "brickcraft", seed=0)
    gi = tiny_checkpoint(tmp_path / "gi.pt", "gi_dp", seed=1)
    cfg = EigenCAMStage.Config(brickcraft=str(bc), gi_dp=str(gi), frames=3, cases_dir=str(EVAL_DIR),
                               case="stack_seen_00", image_size=64)
    out = EigenCAMStage(cfg).run(make_context("cam", seed=0, run_dir=tmp_path))
    png = tmp_path / "cam" / "eigencam.png"
    assert out["figure"] == str(png) and png.stat().st_size > 5000
    data = np.load(tmp_path / "cam" / "eigencam.npz")
    raw, manual = data["raw"], data["manual"]
    assert raw.shape == manual.shape == (3, 64, 64, 3) and raw.dtype == np.uint8
    assert not np.array_equal(raw, manual)  # BrickCraft sees the situated manual (dimmed background)
    assert manual.mean() < raw.mean()
    for label in ("BrickCraft", "GI-DP"):
        heat = data[f"heat_{label}"]
        assert heat.shape == (3, 64, 64) and heat.dtype == np.float32
        assert heat.min() >= 0.0 and heat.max() == pytest.approx(1.0, abs=1e-5)
    assert not np.allclose(data["heat_BrickCraft"], data["heat_GI-DP"])


def test_eigencam_needs_a_checkpoint(tmp_path):
    from brickcraft.engine.context import make_context
    from brickcraft.evaluation.stages import EigenCAMStage

    with pytest.raises(ValueError, match="no checkpoint given"):
        EigenCAMStage().run(make_context("cam", run_dir=tmp_path))
    with pytest.raises(FileNotFoundError, match="no checkpoint for 'GI-DP'"):
        EigenCAMStage(EigenCAMStage.Config(gi_dp=str(tmp_path / "missing.pt"), cases_dir=str(EVAL_DIR),
                                           frames=1)).run(make_context("cam", run_dir=tmp_path))


def test_store_frames_take_the_manual_layer_of_the_same_steps(tmp_path):
    from brickcraft.data.store import EpisodeStore
    from brickcraft.evaluation.eigencam import store_frames

    rng = np.random.default_rng(0)
    t = 9
    ws = rng.integers(0, 255, (t, 32, 32, 3), dtype=np.uint8)
    store = EpisodeStore.create(tmp_path / "demos", (32, 32))
    store.write_episode(0, {"ws_rgb": ws, "wrist_rgb": ws.copy(), "proprio": np.zeros((t, 11), np.float32),
                            "action": np.zeros((t, 5), np.float32), "tau": np.zeros(6, np.int64)},
                        {"skill": "stack", "split": "seen", "success": True})
    raw_only = store_frames(tmp_path / "demos", 3)
    assert raw_only.manual is None and np.array_equal(raw_only.raw, ws[[0, 4, 8]])
    store.write_layer(0, "manual_dim", {"manual_rgb": ws // 4})
    f = store_frames(tmp_path / "demos", 3, overlay="dim")
    assert np.array_equal(f.raw, ws[[0, 4, 8]]) and np.array_equal(f.manual, ws[[0, 4, 8]] // 4)
    with pytest.raises(ValueError, match="episode 5 is not in"):
        store_frames(tmp_path / "demos", 3, episode=5)
