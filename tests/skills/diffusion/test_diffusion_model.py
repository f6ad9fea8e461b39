"""Shapes and conditioning of the policy: tau must matter (brickcraft), the goal image must matter (gi_dp)."""

import numpy as np
import pytest
import torch

from brickcraft.skills.diffusion import DiffusionPolicy, EncoderConfig, resnet18_config
from brickcraft.skills.diffusion.conditioning import TauEncoder, proprio_features
from brickcraft.skills.diffusion.config import TauConfig
from brickcraft.skills.diffusion.encoders import ImageEncoder, ImagePreprocess
from brickcraft.skills.diffusion.model import ConditionalUnet1D
from diffusion_synth import TAU_A, TAU_B, obs_from_episode, synthetic_episode, tiny_config, yaw_quat


def fitted_policy(cfg, eps):
    policy = DiffusionPolicy(cfg)
    policy.fit_normalizers(np.concatenate([e["action"] for e in eps]), np.concatenate([e["proprio"] for e in eps]))
    return policy


@pytest.mark.parametrize("dims,horizon", [([32, 64], 16), ([16, 32, 64], 16), ([16, 32, 64], 8)])
def test_unet_shapes(dims, horizon):
    net = ConditionalUnet1D(5, 40, dims, kernel_size=3, n_groups=4, step_embed_dim=16)
    x = torch.randn(3, horizon, 5)
    out = net(x, torch.tensor([0, 50, 99]), torch.randn(3, 40))
    assert out.shape == x.shape


def test_predict_action_shapes_and_determinism():
    ep = synthetic_episode(TAU_A)
    policy = fitted_policy(tiny_config(), [ep])
    obs = obs_from_episode(ep, 5)
    a = policy.predict_action(obs, seed=7)
    assert a.shape == (8, 5) and a.dtype == np.float32 and np.isfinite(a).all()
    assert np.array_equal(a, policy.predict_action(obs, seed=7))
    assert not np.array_equal(a, policy.predict_action(obs, seed=8))
    batched = {k: np.stack([v, v]) for k, v in obs.items()}
    assert policy.predict_action(batched, seed=7).shape == (2, 8, 5)
    assert policy.predict_action_sequence(batched, seed=7).shape == (2, 16, 5)


def test_swapping_tau_changes_actions():
    ep = synthetic_episode(TAU_A)
    policy = fitted_policy(tiny_config(), [ep, synthetic_episode(TAU_B)])
    obs = obs_from_episode(ep, 5)
    a = policy.predict_action(obs, seed=0)
    b = policy.predict_action({**obs, "tau": np.array(TAU_B)}, seed=0)
    assert np.abs(a - b).max() > 1e-4
    # The loss depends on tau through the embedding tables (fails if tau were disconnected).
    batch = {k: np.stack([v]) for k, v in obs.items()}
    batch["action"] = ep["action"][None, :16]
    policy.train()
    policy.compute_loss(batch, generator=torch.Generator().manual_seed(0)).backward()
    grads = [t.weight.grad for t in policy.nets["obs"].tau_encoder.tables]
    assert all(g is not None and g.abs().sum() > 0 for g in grads)


def test_tau_encoder_validates_and_separates_values():
    enc = TauEncoder(TauConfig(max_offset=4))
    out = enc(torch.tensor([TAU_A, TAU_B, [4, -4, 0, 3, 1, 1]]))
    assert out.shape == (3, 32)
    assert not torch.allclose(out[0], out[1])
    with pytest.raises(ValueError, match="max_offset"):
        enc(torch.tensor([[5, 0, 0, 0, 0, 0]]))
    with pytest.raises(ValueError, match="0 or 1"):
        enc(torch.tensor([[0, 0, 0, 0, 2, 0]]))
    with pytest.raises(ValueError, match="int\\[B, 6\\]"):
        enc(torch.tensor([[0, 0, 0, 0]]))


def test_gi_dp_variant_shapes_and_goal_conditioning():
    ep_a, ep_b = synthetic_episode(TAU_A, goal=True), synthetic_episode(TAU_B, goal=True)
    cfg = tiny_config(variant="gi_dp")
    policy = fitted_policy(cfg, [ep_a, ep_b])
    obs_net = policy.nets["obs"]
    assert obs_net.tau_encoder is None and obs_net.goal_encoder is not None
    assert obs_net.cond_dim == 2 * (16 + 16 + 9) + 16
    obs = obs_from_episode(ep_a, 3)
    a = policy.predict_action(obs, seed=0)
    assert a.shape == (8, 5)
    assert np.array_equal(a, policy.predict_action({**obs, "tau": np.array(TAU_B)}, seed=0))  # tau unused
    assert not np.array_equal(a, policy.predict_action({**obs, "goal_rgb": ep_b["goal_rgb"]}, seed=0))
    with pytest.raises(KeyError, match="goal_rgb"):
        policy.predict_action({k: v for k, v in obs.items() if k != "goal_rgb"}, seed=0)
    # Without the workspace view at all: wrist + proprio + goal.
    no_ws = fitted_policy(tiny_config(variant="gi_dp", use_workspace=False), [ep_a])
    assert no_ws.nets["obs"].ws_encoder is None
    assert no_ws.predict_action(obs, seed=0).shape == (8, 5)


def test_brickcraft_needs_workspace_view():
    with pytest.raises(ValueError, match="use_workspace"):
        tiny_config(use_workspace=False)


def test_preprocess_crop_and_shift():
    imgs = torch.randint(0, 255, (4, 40, 30, 3), dtype=torch.uint8)
    crop = ImagePreprocess(resize=32, crop=28)
    crop.train()
    g = torch.Generator().manual_seed(0)
    out = crop(imgs, group=2, generator=g)
    assert out.shape == (4, 3, 28, 28) and out.min() >= -1 and out.max() <= 1
    crop.eval()
    full = crop.to_float(imgs)
    assert torch.equal(crop(imgs), full[:, :, 2:30, 2:30])  # center crop
    shift = ImagePreprocess(resize=32, crop=32, shift_px=3)
    same = torch.stack([imgs[0], imgs[0]])  # one sample with two identical obs steps
    shift.train()
    s = shift(same, group=2, generator=torch.Generator().manual_seed(1))
    assert s.shape == (2, 3, 32, 32) and torch.equal(s[0], s[1])  # same window within a sample
    shift.eval()
    assert torch.equal(shift(same), shift.to_float(same))


def test_encoder_configs_share_one_code_path():
    small = ImageEncoder(EncoderConfig())
    x = torch.randint(0, 255, (2, 120, 160, 3), dtype=torch.uint8)
    assert small(x).shape == (2, 64)
    assert small.feature_map(x).shape[:2] == (2, 64)
    big = ImageEncoder(resnet18_config().encoder)
    big.eval()
    assert big(x).shape == (2, 512)
    assert big.feature_map(x).shape == (2, 512, 7, 7)
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in big.modules())


def test_proprio_features_yaw():
    yaw = np.array([0.0, 0.5, -2.0])
    raw = np.concatenate([np.zeros((3, 3)), yaw_quat(yaw), np.ones((3, 1)), np.zeros((3, 3))], axis=1)
    f = proprio_features(raw, "yaw")
    assert f.shape == (3, 9)
    assert np.allclose(f[:, 3], np.sin(yaw), atol=1e-6) and np.allclose(f[:, 4], np.cos(yaw), atol=1e-6)
    assert proprio_features(raw, "quat").shape == (3, 11)
    with pytest.raises(ValueError, match="11 values"):
        proprio_features(np.zeros((3, 9)))


def test_observation_history_pads_then_rolls():
    from brickcraft.skills.diffusion import ObservationHistory

    ep = synthetic_episode(TAU_A)
    hist = ObservationHistory(2, tau=TAU_A)
    with pytest.raises(RuntimeError, match="before any push"):
        hist.observation()
    hist.push(ep["ws_rgb"][0], ep["wrist_rgb"][0], ep["proprio"][0])
    first = hist.observation()
    assert all(np.array_equal(first[k], obs_from_episode(ep, 0)[k]) for k in ("ws_rgb", "wrist_rgb", "proprio", "tau"))
    for t in (1, 2, 3):
        hist.push(ep["ws_rgb"][t], ep["wrist_rgb"][t], ep["proprio"][t])
    assert np.array_equal(hist.observation()["proprio"], obs_from_episode(ep, 3)["proprio"])


def test_presets_and_config_dict_round_trip():
    from brickcraft.skills.diffusion import DiffusionPolicyConfig, config_from_dict, config_to_dict, preset_config

    gi = preset_config("gi_dp_resnet18")
    assert gi.variant == "gi_dp" and gi.encoder.name == "resnet18" and gi.encoder.crop == 224
    assert preset_config("small").variant == "brickcraft"
    d = config_to_dict(gi)
    assert config_from_dict(DiffusionPolicyConfig, d) == gi
    with pytest.raises(ValueError, match="encoder.bogus"):
        config_from_dict(DiffusionPolicyConfig, {**d, "encoder": {**d["encoder"], "bogus": 1}})
    with pytest.raises(ValueError, match="unknown policy preset"):
        preset_config("big")


class _StubEncoder:
    """Feature map = v[c] * bump(y, x) + small noise: its first principal component is the bump."""

    def __init__(self, resize: int, crop: int, peak: tuple[int, int]) -> None:
        self.preprocess = ImagePreprocess(resize, crop)
        self.peak = peak

    def feature_map(self, images):
        g = torch.Generator().manual_seed(0)
        h = w = 8
        ys, xs = torch.meshgrid(torch.arange(h), torch.arange(w), indexing="ij")
        bump = torch.exp(-((ys - self.peak[0]) ** 2 + (xs - self.peak[1]) ** 2) / 2.0)
        v = torch.rand(16, generator=g) + 0.5
        fmap = v[:, None, None] * bump + 0.01 * torch.rand(16, h, w, generator=g)
        return fmap[None].expand(len(images), -1, -1, -1)


def test_eigencam_finds_the_principal_component_and_maps_it_back():
    from brickcraft.skills.diffusion import eigencam_map

    img = np.zeros((64, 128, 3), dtype=np.uint8)
    heat = eigencam_map(_StubEncoder(resize=32, crop=32, peak=(2, 6)), img)
    assert heat.shape == (64, 128) and heat.max() == pytest.approx(1.0)
    r, c = np.unravel_index(np.argmax(heat), heat.shape)
    assert abs(r - (2.5 / 8) * 64) <= 6 and abs(c - (6.5 / 8) * 128) <= 10  # the bump's cell, in image pixels
    # With a center crop (resize 40, crop 32), the heat lies inside the crop window only.
    cropped = eigencam_map(_StubEncoder(resize=40, crop=32, peak=(4, 4)), np.zeros((40, 40, 3), np.uint8))
    assert cropped[:3].max() == 0 and cropped[:, :3].max() == 0 and cropped[4:36, 4:36].max() > 0.9


def test_relative_action_frame_round_trip_and_yaw_wrap():
    policy = DiffusionPolicy(tiny_config())
    assert policy.config.action_frame == "relative"
    now = np.c_[[[0.4, 0.1, 0.2], [0.5, -0.1, 0.1]], [yaw_quat(3.1), yaw_quat(-0.3)], np.ones((2, 1)),
                np.zeros((2, 3))]
    world = np.zeros((2, 16, 5), dtype=np.float32)
    world[:, :, :3] = now[:, None, :3] + np.linspace(0, -0.05, 16)[None, :, None]
    world[0, :, 3], world[1, :, 3] = -3.1, -0.3  # first: 3.1 -> -3.1 is a +0.083 rad turn through pi
    world[:, :, 4] = 1.0
    framed = policy.to_policy_frame(world, now)
    assert np.allclose(framed[:, :, :3], np.linspace(0, -0.05, 16)[None, :, None], atol=1e-6)
    assert np.allclose(framed[0, :, 3], 2 * np.pi - 6.2, atol=1e-5) and np.allclose(framed[1, :, 3], 0, atol=1e-5)
    back = policy.from_policy_frame(framed, now)
    assert np.allclose(back[:, :, :3], world[:, :, :3], atol=1e-6) and np.allclose(back[..., 4], 1.0)
    assert np.allclose(np.angle(np.exp(1j * (back[..., 3] - world[..., 3]))), 0, atol=1e-5)


def test_relative_policy_acts_around_the_current_pose():
    """Fitted on chunks within 1 cm of the pose they start from, predictions stay near whatever pose it is at."""
    ep = synthetic_episode(TAU_A)
    policy = DiffusionPolicy(tiny_config())
    offsets = np.random.default_rng(0).uniform(-0.01, 0.01, (64, 5))
    offsets[:, 4] = 1.0
    policy.fit_normalizers(offsets, ep["proprio"])
    obs = obs_from_episode(ep, 5)
    for shift in (0.0, 0.3):
        moved = dict(obs, proprio=obs["proprio"] + np.r_[shift, 0, 0, np.zeros(8)])
        a = policy.predict_action(moved, seed=1)
        assert np.all(np.abs(a[:, :3] - moved["proprio"][-1, :3]) <= 0.0101)


def test_absolute_action_frame_is_unchanged():
    policy = DiffusionPolicy(tiny_config(action_frame="absolute"))
    world = np.random.default_rng(0).normal(size=(2, 16, 5)).astype(np.float32)
    now = np.c_[np.ones((2, 3)), [yaw_quat(1.0)] * 2, np.zeros((2, 4))]
    assert np.array_equal(policy.to_policy_frame(world, now), world)
    with pytest.raises(ValueError, match="action_frame"):
        tiny_config(action_frame="delta")


def test_predict_action_samples_shapes_seeds_and_spread():
    ep = synthetic_episode(TAU_A)
    policy = fitted_policy(tiny_config(), [ep])
    obs = obs_from_episode(ep, 5)
    s = policy.predict_action_samples(obs, 4, seed=3)
    assert s.shape == (4, 8, 5) and s.dtype == np.float32 and np.isfinite(s).all()
    assert np.array_equal(s, policy.predict_action_samples(obs, 4, seed=3))
    assert not np.allclose(s[0], s[1])  # independent noise per chain
    with pytest.raises(ValueError, match="num_samples"):
        policy.predict_action_samples(obs, 0)


def test_frozen_unet_gives_the_eager_chunks_and_is_dropped_by_training():
    ep = synthetic_episode(TAU_A)
    policy = fitted_policy(tiny_config(), [ep])
    obs = obs_from_episode(ep, 5)
    eager4, eager1 = policy.predict_action_samples(obs, 4, seed=3), policy.predict_action(obs, seed=7)
    policy.freeze_for_inference()
    frozen4, frozen1 = policy.predict_action_samples(obs, 4, seed=3), policy.predict_action(obs, seed=7)
    assert np.allclose(frozen4, eager4, atol=1e-4) and np.allclose(frozen1, eager1, atol=1e-4)
    traces = dict(policy._frozen_unets)
    assert sorted(traces) == [1, 4]  # one trace per batch size, reused
    policy.freeze_for_inference()  # idempotent: the traces made so far stay
    policy.predict_action_samples(obs, 4, seed=3)
    assert policy._frozen_unets[4] is traces[4]
    # a trace holds the weights of its first use: a training step drops them, so changed weights are sampled
    batch = {k: np.stack([v, v]) for k, v in obs.items()}
    batch["action"] = np.stack([ep["action"][:16]] * 2)
    policy.compute_loss(batch)
    assert policy._frozen_unets == {}
    with torch.no_grad():
        for p in policy.inference_nets()["unet"].parameters():
            p.mul_(0.5)
    changed = policy.predict_action_samples(obs, 4, seed=3)
    policy.freeze_for_inference(False)
    assert policy._frozen_unets is None
    assert np.allclose(changed, policy.predict_action_samples(obs, 4, seed=3), atol=1e-4)
    assert not np.allclose(changed, eager4, atol=1e-3)
