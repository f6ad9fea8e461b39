"""A tiny training run on synthetic data: loss falls, tau is learned, checkpoints round-trip, resume is exact."""

import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from diffusion_synth import TAU_A, TAU_B, obs_from_episode, synthetic_episode, tiny_config

from brickcraft.skills.diffusion import (CheckpointConfigMismatch, DiffusionPolicy, EpisodeDataset, SequenceSampler,
                                         TrainConfig, load_checkpoint, policy_eigencam, read_checkpoint,
                                         train_policy)
from brickcraft.skills.diffusion.train import lr_factor


def synthetic_dataset(tau_only: bool = False) -> EpisodeDataset:
    return EpisodeDataset([synthetic_episode(TAU_A if i % 2 == 0 else TAU_B, seed=i, tau_only=tau_only)
                           for i in range(6)])


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """One short training run shared by the tests below, on data where only tau tells the action."""
    torch.set_num_threads(1)
    out = tmp_path_factory.mktemp("train")
    policy = DiffusionPolicy(tiny_config(seed=1))
    calls = []
    cfg = TrainConfig(steps=120, batch_size=32, lr=3e-3, warmup_steps=10, checkpoint_every=50, plot_every=0, seed=3)
    result = train_policy(policy, synthetic_dataset(tau_only=True), cfg, out,
                          progress=lambda step, total, loss: calls.append((step, total, loss)))
    return policy, result, out, calls


def test_training_lowers_the_loss_and_reports_progress(trained):
    policy, result, out, calls = trained
    first, last = np.mean(result.losses[:10]), np.mean(result.losses[-10:])
    assert last < 0.5 * first, (first, last)
    assert [c[0] for c in calls] == list(range(1, 121)) and all(c[1] == 120 for c in calls)
    assert result.steps == 120 and result.samples_per_s > 0
    assert result.loss_curve_png.is_file() and result.loss_curve_png.read_bytes()[:4] == b"\x89PNG"
    assert (out / "checkpoints" / "latest.pt").is_file() and result.checkpoint == out / "policy.pt"


def test_trained_policy_relies_on_tau(trained):
    """On tau-only data, giving each sample the other tau must raise the denoising loss (same noise, same t)."""
    policy = trained[0]
    sampler = SequenceSampler(synthetic_dataset(tau_only=True), 2, 16)
    batch = sampler.batch(range(len(sampler)))
    is_a = (batch["tau"] == TAU_A).all(axis=1, keepdims=True)
    swapped = {**batch, "tau": np.where(is_a, TAU_B, TAU_A)}
    policy.eval()
    with torch.no_grad():
        for seed in range(2):
            right = policy.compute_loss(batch, generator=torch.Generator().manual_seed(seed)).item()
            wrong = policy.compute_loss(swapped, generator=torch.Generator().manual_seed(seed)).item()
            assert right < 0.7 * wrong, (right, wrong)


def test_checkpoint_round_trip_gives_identical_actions(trained, tmp_path):
    policy, result, _, _ = trained
    obs = obs_from_episode(synthetic_episode(TAU_B, seed=5), 7)
    path = policy.save_checkpoint(tmp_path / "p.pt", extra={"note": "test"})
    loaded = load_checkpoint(path, expect_config=policy.config)
    assert np.array_equal(loaded.predict_action(obs, seed=11), policy.predict_action(obs, seed=11))
    assert loaded.data_signature == policy.data_signature == synthetic_dataset(tau_only=True).signature()
    assert loaded.checkpoint_extra == {"note": "test"}
    assert not list(tmp_path.glob(".*.tmp"))  # atomic write left no temp file
    final = DiffusionPolicy.load_checkpoint(result.checkpoint)
    assert np.array_equal(final.predict_action(obs, seed=2), policy.predict_action(obs, seed=2))
    payload = read_checkpoint(path)
    assert payload["config"]["unet"]["down_dims"] == [32, 64]
    assert any(k.startswith("ema.averaged.") for k in payload["state_dict"])
    assert "action_normalizer.lo" in payload["state_dict"]


def test_inference_export_is_smaller_and_acts_the_same(trained, tmp_path):
    from brickcraft.skills.diffusion.checkpoint import export_inference_checkpoint

    policy, result, _, _ = trained
    obs = obs_from_episode(synthetic_episode(TAU_B, seed=5), 7)
    full = policy.save_checkpoint(tmp_path / "full.pt", extra={"note": "t", "optimizer": {"lr": 1.0}})
    f32 = export_inference_checkpoint(full, tmp_path / "f32.pt", half=False)
    f16 = export_inference_checkpoint(full, tmp_path / "f16.pt")
    assert f16.stat().st_size < 0.35 * full.stat().st_size and f32.stat().st_size < 0.6 * full.stat().st_size
    want = policy.predict_action(obs, seed=3)
    assert np.array_equal(load_checkpoint(f32, expect_config=policy.config).predict_action(obs, seed=3), want)
    half = load_checkpoint(f16, expect_config=policy.config)
    assert half.checkpoint_extra == {"note": "t"} and half.data_signature == policy.data_signature
    span = policy.action_normalizer.unnormalize(torch.ones(5)) - policy.action_normalizer.unnormalize(-torch.ones(5))
    assert np.all(np.abs(half.predict_action(obs, seed=3) - want) <= 0.02 * span.numpy() + 1e-6)
    with pytest.raises(ValueError, match="already"):
        export_inference_checkpoint(f16, tmp_path / "again.pt")


def test_mismatched_config_is_refused(trained):
    _, result, _, _ = trained
    other = tiny_config(seed=1)
    other.unet.down_dims = [16, 32]
    other.pred_horizon = 8
    other.action_horizon = 4
    with pytest.raises(CheckpointConfigMismatch) as err:
        load_checkpoint(result.checkpoint, expect_config=other)
    msg = str(err.value)
    assert "unet.down_dims" in msg and "pred_horizon" in msg and "action_horizon" in msg
    assert "seed" not in err.value.diff and set(err.value.diff) == {"unet.down_dims", "pred_horizon", "action_horizon"}
    with pytest.raises(FileNotFoundError):
        load_checkpoint(Path(result.checkpoint).with_name("missing.pt"))


def test_resume_continues_exactly(tmp_path):
    """Kill-and-resume: resuming from the step-3 checkpoint of a 6-step run reproduces the uninterrupted run."""
    ds = synthetic_dataset()
    cfg = TrainConfig(steps=6, batch_size=8, lr=1e-3, warmup_steps=2, checkpoint_every=3, plot_every=0, seed=0)
    straight = DiffusionPolicy(tiny_config())
    saved = []
    train_policy(straight, ds, cfg, tmp_path / "a",
                 on_checkpoint=lambda step, pol, path: saved.append(shutil.copy(path, tmp_path / f"step{step}.pt")))
    assert [Path(p).name for p in saved] == ["step3.pt"]
    resumed = DiffusionPolicy(tiny_config())
    res = train_policy(resumed, ds, cfg, tmp_path / "b", resume_from=tmp_path / "step3.pt")
    assert res.steps == 6 and len(res.losses) == 6
    for (name, a), (_, b) in zip(straight.state_dict().items(), resumed.state_dict().items()):
        assert torch.allclose(a.float(), b.float(), atol=1e-6), name
    other = EpisodeDataset([synthetic_episode(TAU_A, seed=50)])
    with pytest.raises(ValueError, match="other data"):
        train_policy(DiffusionPolicy(tiny_config()), other, cfg, tmp_path / "c", resume_from=tmp_path / "step3.pt")
    with pytest.raises(CheckpointConfigMismatch, match="unet.kernel_size"):
        changed = tiny_config()
        changed.unet.kernel_size = 5
        train_policy(DiffusionPolicy(changed), ds, cfg, tmp_path / "d", resume_from=tmp_path / "step3.pt")


def test_sequence_sampler_pads_episode_edges():
    ep = synthetic_episode(TAU_A, steps=10)
    sampler = SequenceSampler(EpisodeDataset([ep]), obs_horizon=2, pred_horizon=16)
    assert len(sampler) == 10
    s0 = sampler.sample(0)
    assert s0["ws_rgb"].shape == (2, 24, 24, 3) and s0["action"].shape == (16, 5)
    assert np.array_equal(s0["ws_rgb"][0], s0["ws_rgb"][1])  # step -1 repeats step 0
    assert np.allclose(s0["action"][0], ep["action"][0]) and np.allclose(s0["action"][1:11], ep["action"])
    assert np.allclose(s0["action"][11:], ep["action"][-1])  # past the end repeats the last action
    s9 = sampler.sample(9)
    assert np.array_equal(s9["proprio"], ep["proprio"][[8, 9]].astype(np.float32))
    batch = sampler.batch([0, 3, 9])
    assert batch["action"].shape == (3, 16, 5) and batch["tau"].shape == (3, 6)


def test_dataset_validation_names_the_problem():
    ep = synthetic_episode(TAU_A)
    with pytest.raises(ValueError, match="missing keys \\['tau'\\]"):
        EpisodeDataset([{k: v for k, v in ep.items() if k != "tau"}])
    with pytest.raises(ValueError, match="wrist_rgb must be uint8"):
        EpisodeDataset([{**ep, "wrist_rgb": ep["wrist_rgb"].astype(np.float32)}])


def test_lr_schedule():
    assert lr_factor(0, 10, 100) == pytest.approx(0.1)
    assert lr_factor(10, 10, 100) == pytest.approx(1.0)
    assert lr_factor(55, 10, 100) == pytest.approx(0.5)
    assert lr_factor(100, 10, 100) == pytest.approx(0.0)


def test_eigencam_heatmap(trained):
    policy = trained[0]
    img = synthetic_episode(TAU_A)["ws_rgb"][0]
    heat = policy_eigencam(policy, img, view="ws")
    assert heat.shape == img.shape[:2] and heat.dtype == np.float32
    assert np.isfinite(heat).all() and heat.min() >= 0 and heat.max() == pytest.approx(1.0)
    with pytest.raises(ValueError, match="no 'goal' encoder"):
        policy_eigencam(policy, img, view="goal")


def test_gi_dp_trains_from_differently_sized_images_and_reloads(tmp_path):
    eps = [synthetic_episode(TAU_A if i % 2 == 0 else TAU_B, seed=i, goal=True) for i in range(2)]
    for ep in eps:  # camera frames larger than the encoder input: resized once by the trainer
        ep["ws_rgb"] = np.repeat(np.repeat(ep["ws_rgb"], 2, axis=1), 3, axis=2)
        ep["goal_rgb"] = np.repeat(np.repeat(ep["goal_rgb"], 2, axis=0), 3, axis=1)
    cfg = tiny_config(variant="gi_dp")
    policy = DiffusionPolicy(cfg)
    res = train_policy(policy, EpisodeDataset(eps), TrainConfig(steps=3, batch_size=4, checkpoint_every=0,
                                                                plot_every=0), tmp_path)
    assert len(res.losses) == 3 and all(np.isfinite(res.losses))
    obs = obs_from_episode(eps[0], 4)  # large frames at inference: resized by the encoder
    loaded = load_checkpoint(res.checkpoint, expect_config=cfg)
    assert np.array_equal(loaded.predict_action(obs, seed=1), policy.predict_action(obs, seed=1))
    with pytest.raises(ValueError, match="goal_rgb"):
        train_policy(DiffusionPolicy(cfg), synthetic_dataset(), TrainConfig(steps=1), tmp_path / "no_goal")
