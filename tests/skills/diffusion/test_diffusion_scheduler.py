"""DDPM/DDIM maths on known cases, the normalizer round trip and the EMA schedule."""

import math

import numpy as np
import pytest
import torch
from torch import nn

from brickcraft.skills.diffusion.ema import EMA, ema_decay
from brickcraft.skills.diffusion.normalizer import MinMaxNormalizer
from brickcraft.skills.diffusion.scheduler import DDIMScheduler, squaredcos_cap_v2_betas


def cos_abar(u: float) -> float:
    return math.cos((u + 0.008) / 1.008 * math.pi / 2) ** 2


def test_cosine_schedule_matches_closed_form():
    sched = DDIMScheduler(100, 10, clip_sample=False)
    betas = squaredcos_cap_v2_betas(100)
    assert betas.shape == (100,)
    assert float(betas[0]) == pytest.approx(1 - cos_abar(0.01) / cos_abar(0.0), rel=1e-12)
    assert float(betas[-1]) == pytest.approx(0.999)  # the cap
    # Below the cap the cumulative product telescopes: abar[t] = f((t + 1) / T) / f(0).
    for t in (0, 10, 50, 90):
        assert sched.abar(t) == pytest.approx(cos_abar((t + 1) / 100) / cos_abar(0.0), rel=1e-9)
    assert sched.abar(-1) == 1.0
    assert sched.timesteps() == [90, 80, 70, 60, 50, 40, 30, 20, 10, 0]


def test_x0_and_eps_reconstruction():
    sched = DDIMScheduler(100, 10, clip_sample=False)
    g = torch.Generator().manual_seed(0)
    x0 = torch.rand(4, 16, 5, generator=g, dtype=torch.float64) * 2 - 1
    eps = torch.randn(4, 16, 5, generator=g, dtype=torch.float64)
    t = torch.tensor([0, 33, 66, 99])
    x_t = sched.add_noise(x0, eps, t)
    for i, ti in enumerate(t.tolist()):
        ab = sched.abar(ti)
        assert torch.allclose(x_t[i], math.sqrt(ab) * x0[i] + math.sqrt(1 - ab) * eps[i])
        assert torch.allclose(sched.predict_x0(x_t[i], eps[i], ti), x0[i], atol=1e-9)


def test_single_ddim_step_by_hand():
    sched = DDIMScheduler(100, 10, clip_sample=False)
    x_t, eps = torch.tensor([0.3], dtype=torch.float64), torch.tensor([0.5], dtype=torch.float64)
    a50 = cos_abar(51 / 100) / cos_abar(0)
    a40 = cos_abar(41 / 100) / cos_abar(0)
    x0 = (0.3 - math.sqrt(1 - a50) * 0.5) / math.sqrt(a50)
    expected = math.sqrt(a40) * x0 + math.sqrt(1 - a40) * 0.5
    assert sched.prev_timestep(50) == 40
    assert float(sched.step(eps, 50, x_t)) == pytest.approx(expected, rel=1e-9)
    # The last step (t = 0 -> clean) returns the predicted x0 itself.
    a0 = cos_abar(0.01) / cos_abar(0)
    assert float(sched.step(eps, 0, x_t)) == pytest.approx((0.3 - math.sqrt(1 - a0) * 0.5) / math.sqrt(a0))


def test_ddim_with_oracle_eps_recovers_x0():
    sched = DDIMScheduler(100, 10, clip_sample=True)
    x0 = torch.linspace(-0.9, 0.9, 2 * 16 * 5).reshape(2, 16, 5)

    def oracle(x_t, t):
        ab = sched.alphas_cumprod[t].float().reshape(-1, 1, 1)
        return (x_t - ab.sqrt() * x0) / (1 - ab).sqrt()

    out = sched.sample(oracle, (2, 16, 5), generator=torch.Generator().manual_seed(3))
    assert torch.allclose(out, x0, atol=1e-4)


def test_noise_scale_zero_is_deterministic_and_scales_the_start():
    sched = DDIMScheduler(100, 10, clip_sample=False)
    starts = []

    def eps(x, t):  # records the chain's start, then predicts a fixed noise: the output depends on x_T
        if not starts:
            starts.append(x.clone())
        return 0.1 * x + 0.05

    def run(seed, scale):
        starts.clear()
        out = sched.sample(eps, (2, 4, 3), generator=torch.Generator().manual_seed(seed), noise_scale=scale)
        return out, starts[0]

    a, sa = run(0, 0.0)
    b, _ = run(1, 0.0)
    assert torch.equal(sa, torch.zeros_like(sa)) and torch.equal(a, b) and a.abs().sum() > 0  # eta = 0 and no start noise: seed-free
    c, sc = run(0, 1.0)
    d, sd = run(0, 0.5)
    assert torch.allclose(sd, 0.5 * sc) and not torch.allclose(c, d)


def test_clip_sample_bounds_result():
    sched = DDIMScheduler(100, 10, clip_sample=True)
    out = sched.sample(lambda x, t: -5 * torch.ones_like(x), (1, 4, 2), generator=torch.Generator().manual_seed(0))
    assert out.abs().max() <= 1.0 + 1e-6


def test_normalizer_round_trip_with_constant_dimension():
    rng = np.random.default_rng(0)
    data = rng.normal(size=(200, 4)) * [1.0, 10.0, 0.01, 1.0]
    data[:, 3] = 0.37  # constant
    norm = MinMaxNormalizer(4).fit(data)
    x = torch.tensor(data, dtype=torch.float32)
    y = norm.normalize(x)
    assert torch.isfinite(y).all()
    assert torch.allclose(y[:, :3].min(0).values, torch.full((3,), -1.0), atol=1e-6)
    assert torch.allclose(y[:, :3].max(0).values, torch.ones(3), atol=1e-6)
    assert torch.all(y[:, 3] == 0)
    back = norm.unnormalize(y)
    assert torch.equal(back[:, 3], x[:, 3])  # exact for the constant dimension
    assert torch.equal(norm.unnormalize(y + 0.3)[:, 3], x[:, 3])  # a predicted constant stays the training value
    assert torch.allclose(back, x, rtol=1e-5, atol=1e-6)
    assert norm.constant_dims() == [3]
    clone = MinMaxNormalizer(4)
    clone.load_state_dict(norm.state_dict())
    assert torch.equal(clone.normalize(x), y)


def test_normalizer_refuses_unfitted_and_wrong_width():
    norm = MinMaxNormalizer(3)
    with pytest.raises(RuntimeError, match="before fit"):
        norm.normalize(torch.zeros(2, 3))
    norm.fit(np.eye(3))
    with pytest.raises(ValueError, match="last dim 3"):
        norm.normalize(torch.zeros(2, 4))


def test_ema_power_schedule_and_update():
    decays = [ema_decay(s, power=0.75) for s in range(1, 2000)]
    assert decays[0] == 0.0
    assert all(b >= a for a, b in zip(decays, decays[1:]))
    assert decays[-1] == pytest.approx(1 - (1 + 1998) ** -0.75)
    assert ema_decay(10**9, max_decay=0.9999) == 0.9999
    net = nn.Linear(2, 1)
    ema = EMA(net, power=0.75)
    ema.update(net)  # step 1: decay 0, copies
    w1 = net.weight.detach().clone()
    with torch.no_grad():
        net.weight.add_(1.0)
    d = ema.update(net)  # step 2
    assert d == pytest.approx(ema_decay(2))
    assert torch.allclose(ema.averaged.weight, d * w1 + (1 - d) * (w1 + 1.0))


def test_companded_normalizer_round_trips_and_resolves_the_centre_finer():
    rng = np.random.default_rng(0)
    data = np.c_[rng.uniform(-0.06, 0.06, 500), rng.uniform(-0.006, 0.08, 500)]
    lin = MinMaxNormalizer(2).fit(data)
    soft = MinMaxNormalizer(2, soft=[0.005, 0.005], centre=[0.0, -0.0045]).fit(data)
    x = torch.tensor(data, dtype=torch.float32)
    y = soft.normalize(x)
    assert torch.allclose(y.min(0).values, -torch.ones(2), atol=1e-6) and torch.allclose(y.max(0).values, torch.ones(2), atol=1e-6)
    assert torch.allclose(soft.unnormalize(y), x, rtol=1e-4, atol=1e-6)
    # a millimetre at the centre spans more of [-1, 1] than with the whole travel linear
    mm = torch.tensor([[0.0, -0.0045], [0.001, -0.0035]])
    gain = (soft.normalize(mm)[1] - soft.normalize(mm)[0]) / (lin.normalize(mm)[1] - lin.normalize(mm)[0])
    assert float(gain.min()) > 3.0
    # the companding comes from the config, not the state dict: old checkpoints keep loading
    assert set(soft.state_dict()) == set(lin.state_dict())
    with pytest.raises(ValueError, match="2 entries"):
        MinMaxNormalizer(2, soft=[0.005])


def test_soft_preset_builds_and_old_configs_stay_linear():
    from brickcraft.skills.diffusion.config import DiffusionPolicyConfig, preset_config

    cfg = preset_config("small_look_target_soft")
    assert cfg.action_soft_m == [0.005, 0.005, 0.005, 0.0, 0.0] and cfg.action_frame == "absolute_pos"
    assert preset_config("small_look_target_abs").action_soft_m == []
    with pytest.raises(ValueError, match="action_soft_m needs 5 entries"):
        DiffusionPolicyConfig(action_soft_m=[0.1]).validate()
