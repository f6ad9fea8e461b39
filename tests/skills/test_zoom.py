"""The zoom view: the reference-centred high-resolution crop, its sim view, recording, and the policy path."""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
import torch

sys.path.insert(0, str(Path(__file__).parent / "diffusion"))
from diffusion_synth import IMG, synthetic_episode, tiny_config  # noqa: E402

from brickcraft.skills.diffusion import DiffusionPolicy, EpisodeDataset, ObservationHistory  # noqa: E402
from brickcraft.skills.diffusion.config import DiffusionPolicyConfig, preset_config  # noqa: E402
from brickcraft.skills.zoom import mask_centroid_px, noisy_centre, zoom_crop  # noqa: E402


def test_crop_is_centred_on_the_base_pixel_and_repeats_edges():
    hi = np.zeros((30, 30, 3), np.uint8)
    hi[:, :, 0] = np.arange(30)[None, :]  # column index in red
    hi[:, :, 1] = np.arange(30)[:, None]  # row index in green
    c = zoom_crop(hi, np.array([5.0, 4.0]), factor=3, size=6)  # base (5, 4) -> hi (15, 12)
    assert c.shape == (6, 6, 3)
    assert c[0, 0, 0] == 12 and c[0, -1, 0] == 17 and c[0, 0, 1] == 9 and c[-1, 0, 1] == 14
    edge = zoom_crop(hi, np.array([0.0, 0.0]), factor=3, size=6)
    assert edge[0, 0, 0] == 0 and edge[-1, -1, 0] == 2 and edge[-1, -1, 1] == 2  # rows/cols -3..2 clipped to 0..2
    with pytest.raises(ValueError, match="uint8"):
        zoom_crop(np.zeros((4, 4)), np.zeros(2))


def test_centroid_and_noise():
    m = np.zeros((10, 10), bool)
    m[2:4, 6:8] = True
    assert np.allclose(mask_centroid_px(m), [7.0, 3.0])
    assert mask_centroid_px(np.zeros((3, 3), bool)) is None
    a = noisy_centre(np.array([7.0, 3.0]), np.random.default_rng(0), 1.0)
    assert not np.allclose(a, [7.0, 3.0]) and np.all(np.abs(a - [7, 3]) < 5)


def test_zoom_preset_adds_an_encoder_and_only_for_brickcraft():
    assert preset_config("small_zoom").use_zoom and not preset_config("small").use_zoom
    with pytest.raises(ValueError, match="use_zoom needs variant 'brickcraft'"):
        DiffusionPolicyConfig(variant="gi_dp", use_zoom=True).validate()


def test_a_zoom_policy_trains_and_predicts_from_the_zoom_view():
    torch.manual_seed(0)
    eps = []
    for i, tau in enumerate(([0, 0, 1, 0, 0, 0], [2, 0, 0, 0, 0, 0])):
        ep = synthetic_episode(tau, steps=12, seed=i)
        ep["zoom_rgb"] = np.random.default_rng(i).integers(0, 255, (12, IMG, IMG, 3), dtype=np.uint8)
        eps.append(ep)
    cfg = tiny_config(use_zoom=True)
    pol = DiffusionPolicy(cfg)
    plain = DiffusionPolicy(tiny_config())
    assert pol.nets["obs"].cond_dim == plain.nets["obs"].cond_dim + cfg.encoder.feature_dim * cfg.obs_horizon
    from brickcraft.skills.diffusion import TrainConfig, train_policy

    import tempfile
    with tempfile.TemporaryDirectory() as d:
        train_policy(pol, EpisodeDataset(eps), TrainConfig(steps=2, batch_size=4, warmup_steps=1, plot_every=0,
                                                           checkpoint_every=0), d)
    h = ObservationHistory(cfg.obs_horizon, tau=eps[0]["tau"])
    h.push(eps[0]["ws_rgb"][0], eps[0]["wrist_rgb"][0], eps[0]["proprio"][0], eps[0]["zoom_rgb"][0])
    obs = h.observation()
    assert obs["zoom_rgb"].shape == (2, IMG, IMG, 3)
    assert pol.predict_action(obs, seed=0).shape == (cfg.action_horizon, cfg.action_dim)
    del obs["zoom_rgb"]
    with pytest.raises(KeyError, match="zoom_rgb"):
        pol.predict_action(obs, seed=0)


def test_world_renders_workspace_hi_as_the_same_camera_at_the_factor():
    from brickcraft.execution.cases import seen_cases
    from brickcraft.execution.jobs import SimConfig, open_world, skill_trial_specs

    case, _ = seen_cases("designs/eval", ["stack"])[0]
    world = open_world(skill_trial_specs([case], SimConfig(), 1, 0, start="staging")[0])
    try:
        lo, hi = world.render("workspace"), world.render("workspace_hi")
        assert hi.rgb.shape == (lo.rgb.shape[0] * 3, lo.rgb.shape[1] * 3, 3)
        assert hi.camera.eye_m == lo.camera.eye_m and hi.camera.target_m == lo.camera.target_m
        small = hi.rgb.reshape(lo.rgb.shape[0], 3, lo.rgb.shape[1], 3, 3).mean(axis=(1, 3))
        assert np.abs(small - lo.rgb.astype(float)).mean() < 25  # the same scene, finer
    finally:
        world.close()


def test_learned_policy_with_zoom_asks_for_workspace_hi_and_needs_the_grounding_mask(tmp_path):
    from types import SimpleNamespace

    from brickcraft.perception.types import PerceptionError
    from brickcraft.skills.learned import LearnedConfig, LearnedPolicy, expected_policy_config

    tiny = {"encoder": {"resize": IMG, "crop": IMG, "shift_px": 2, "feature_dim": 16, "channels": [8, 16],
                        "strides": [2, 2], "keypoints": 8},
            "unet": {"down_dims": [16, 32], "kernel_size": 3, "n_groups": 4, "step_embed_dim": 16}}
    pol = DiffusionPolicy(expected_policy_config("small_zoom", tiny))
    learned = LearnedPolicy(pol, LearnedConfig(preset="small_zoom"))
    assert learned.views == ("workspace", "wrist", "workspace_hi")
    assert LearnedPolicy(DiffusionPolicy(expected_policy_config("small", tiny))).views == ("workspace", "wrist")
    from brickcraft.execution.cases import seen_cases

    step = seen_cases("designs/eval", ["stack"])[0][0].plan_step()
    ctx = SimpleNamespace(step=step)
    obs = SimpleNamespace(commanded=(np.zeros(3), 0.0), manual=SimpleNamespace(mask_ref=np.zeros((8, 8), bool)),
                          proprio=None)
    with pytest.raises(PerceptionError, match="no reference mask for step"):
        learned.reset(ctx, obs)
    m = np.zeros((8, 8), bool)
    m[2:4, 2:4] = True
    obs.manual.mask_ref = m
    learned.reset(ctx, obs)
    assert np.allclose(learned._zoom_centre, [3.0, 3.0])


def test_a_checkpoint_written_before_use_zoom_existed_loads_and_resumes(tmp_path):
    """Its stored config lacks the key; it was trained with the default (False), so it matches and resumes."""
    import tempfile

    from brickcraft.skills.diffusion import TrainConfig, load_checkpoint, read_checkpoint, train_policy
    from brickcraft.skills.diffusion.config import config_to_dict, signature

    eps = [synthetic_episode([0, 0, 1, 0, 0, 0], steps=10, seed=0)]
    pol = DiffusionPolicy(tiny_config())
    out = tmp_path / "run"
    train_policy(pol, EpisodeDataset(eps), TrainConfig(steps=2, batch_size=4, warmup_steps=1, plot_every=0,
                                                       checkpoint_every=1), out)
    latest = out / "checkpoints" / "latest.pt"
    payload = read_checkpoint(latest)
    del payload["config"]["use_zoom"]  # as written before the field existed
    payload["config_signature"] = signature(payload["config"])
    torch.save(payload, latest)
    loaded = load_checkpoint(latest, expect_config=config_to_dict(tiny_config()))
    assert loaded.config.use_zoom is False
    again = DiffusionPolicy(tiny_config())
    r = train_policy(again, EpisodeDataset(eps), TrainConfig(steps=3, batch_size=4, warmup_steps=1, plot_every=0,
                                                             checkpoint_every=1), out, resume_from=latest)
    assert r.steps == 3


def test_the_wrist_zoom_is_a_fixed_window_of_the_2x_hand_camera():
    from brickcraft.skills.zoom import WRIST_ZOOM_CENTRE_PX, wrist_zoom

    hi = np.zeros((192, 192, 3), np.uint8)
    hi[:, :, 0] = np.arange(192)[None, :]  # column index in red
    hi[:, :, 1] = np.arange(192)[:, None]  # row index in green
    z = wrist_zoom(hi, 96)
    cu, cv = (2 * np.asarray(WRIST_ZOOM_CENTRE_PX)).astype(int)
    assert z.shape == (96, 96, 3)
    assert z[0, 0, 0] == cu - 48 and z[0, 0, 1] == cv - 48 and z[-1, -1, 0] == cu + 47
    assert np.array_equal(wrist_zoom(hi, 96), z)  # no centring input: the same window every time


def test_the_wrist_zoom_preset_and_its_checks():
    cfg = preset_config("small_wrist_zoom")
    assert cfg.use_zoom and cfg.zoom_source == "wrist" and cfg.variant == "brickcraft"
    g = preset_config("gi_dp_wrist_zoom")
    assert g.use_zoom and g.zoom_source == "wrist" and g.variant == "gi_dp"  # a fixed window needs no grounding
    with pytest.raises(ValueError, match="zoom_source must be"):
        DiffusionPolicyConfig(zoom_source="elbow").validate()


def test_a_wrist_zoom_demonstration_records_the_hand_window():
    from brickcraft.data.collect import plan_demo_jobs, record_demo
    from brickcraft.data.recording import DemoSettings
    from brickcraft.data.store import EpisodeStore
    from brickcraft.execution.cases import seen_cases

    (case, _f), = seen_cases("designs/eval", ["stack"], "seen")[:1]
    s = DemoSettings(start="hover", zoom=2, zoom_source="wrist", max_cycles=80)
    with tempfile.TemporaryDirectory() as d:
        (job,) = plan_demo_jobs([case], 1, 0, d, s)
        e = record_demo(job)
        ep = dict(np.load(Path(d) / "episodes" / "000000.npz"))
        assert EpisodeStore(d).recorded_settings()["zoom_source"] == "wrist"
    assert e["start"] == "hover"
    assert ep["zoom_rgb"].shape == ep["wrist_rgb"].shape == (len(ep["action"]), 96, 96, 3)
    assert not np.array_equal(ep["zoom_rgb"][0], ep["wrist_rgb"][0])


def test_a_wrist_zoom_policy_behind_the_coarse_approach_acts_in_a_trial():
    from brickcraft.execution.jobs import SimConfig, skill_trial_specs, trial_world
    from brickcraft.reasoning.evalset import load_eval_case
    from brickcraft.skills.approach import CoarseApproachPolicy
    from brickcraft.skills.learned import LearnedConfig, LearnedPolicy, expected_policy_config

    tiny = {"encoder": {"resize": IMG, "crop": IMG, "shift_px": 2, "feature_dim": 16, "channels": [8, 16],
                        "strides": [2, 2], "keypoints": 8},
            "unet": {"down_dims": [16, 32], "kernel_size": 3, "n_groups": 4, "step_embed_dim": 16}}
    seen = []

    class Spy(DiffusionPolicy):
        def predict_action_samples(self, obs, n, seed=0, noise_scale=None):
            seen.append(obs["zoom_rgb"].shape)
            return super().predict_action_samples(obs, n, seed=seed, noise_scale=noise_scale)

    net = Spy(expected_policy_config("small_wrist_zoom", tiny))
    net.fit_normalizers(np.random.default_rng(0).normal(0, 0.01, size=(20, 5)),
                        np.random.default_rng(1).normal(size=(20, 11)))
    learned = LearnedPolicy(net, LearnedConfig(preset="small_wrist_zoom", approach="coarse"))
    assert learned.views == ("workspace", "wrist", "wrist_hi")
    pol = CoarseApproachPolicy(learned)
    (spec,) = skill_trial_specs([load_eval_case("designs/eval/stack_seen_00.yaml")], SimConfig(max_cycles=45), 1, 1,
                                start="staging")
    with trial_world(spec) as w:
        r = spec.run_in(w, pol)
    assert r.privileged == 0 and learned.chunks >= 1
    assert seen and seen[0][-3:] == (96, 96, 3)  # the window of the 2x hand camera, without any grounding
