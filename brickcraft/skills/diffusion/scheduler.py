"""DDPM training noise and DDIM sampling (epsilon prediction), in plain torch.

Notation: ``abar[t]`` is the cumulative product of ``1 - beta`` up to step ``t`` (0-based, ``t < T``).
Forward process: ``x_t = sqrt(abar[t]) x0 + sqrt(1 - abar[t]) eps``.
DDIM (Song et al. 2021, eq. 12) from ``t`` to ``s < t``::

    x0_hat = (x_t - sqrt(1 - abar[t]) eps_hat) / sqrt(abar[t])
    sigma  = eta * sqrt((1 - abar[s]) / (1 - abar[t]) * (1 - abar[t] / abar[s]))
    x_s    = sqrt(abar[s]) x0_hat + sqrt(1 - abar[s] - sigma^2) eps_hat + sigma z

with ``abar[-1] = 1`` for the final step (so the last step returns ``x0_hat``).
"""

from __future__ import annotations

import math
from typing import Callable, Sequence

import torch


def squaredcos_cap_v2_betas(num_steps: int, max_beta: float = 0.999) -> torch.Tensor:
    """Betas of the cosine schedule (Nichol & Dhariwal 2021): ``float64[num_steps]``."""

    def abar(u: float) -> float:
        return math.cos((u + 0.008) / 1.008 * math.pi / 2) ** 2

    betas = [min(1.0 - abar((i + 1) / num_steps) / abar(i / num_steps), max_beta) for i in range(num_steps)]
    return torch.tensor(betas, dtype=torch.float64)


class DDIMScheduler:
    """DDPM noise for training and deterministic (eta=0) DDIM sampling for inference.

    Args:
        num_train_steps: T, the DDPM steps.
        num_inference_steps: DDIM steps at sampling time.
        clip_sample: clip the predicted x0 to [-1, 1].
        eta: DDIM stochasticity.
    """

    def __init__(self, num_train_steps: int = 100, num_inference_steps: int = 10, clip_sample: bool = True,
                 eta: float = 0.0) -> None:
        if not 1 <= num_inference_steps <= num_train_steps:
            raise ValueError(f"num_inference_steps ({num_inference_steps}) must be in [1, {num_train_steps}]")
        self.num_train_steps = num_train_steps
        self.num_inference_steps = num_inference_steps
        self.clip_sample = clip_sample
        self.eta = eta
        self.betas = squaredcos_cap_v2_betas(num_train_steps)
        self.alphas_cumprod = torch.cumprod(1.0 - self.betas, dim=0)  # float64[T]

    def timesteps(self) -> list[int]:
        """DDIM timesteps, descending, evenly spaced from 0 ("leading" spacing): 90, 80, ..., 0 for 100/10."""
        ratio = self.num_train_steps // self.num_inference_steps
        return [i * ratio for i in reversed(range(self.num_inference_steps))]

    def prev_timestep(self, t: int) -> int:
        """The timestep the DDIM step from ``t`` lands on (-1 = the clean sample)."""
        return t - self.num_train_steps // self.num_inference_steps

    def abar(self, t: int) -> float:
        """``abar[t]``, with ``abar[-1] = 1``."""
        return 1.0 if t < 0 else float(self.alphas_cumprod[t])

    def add_noise(self, x0: torch.Tensor, noise: torch.Tensor, t: torch.Tensor) -> torch.Tensor:
        """Forward process at integer steps ``t: long[B]`` for ``x0, noise: float[B, ...]``."""
        ab = self.alphas_cumprod.to(x0.device)[t].to(x0.dtype)
        ab = ab.reshape(-1, *([1] * (x0.dim() - 1)))
        return ab.sqrt() * x0 + (1.0 - ab).sqrt() * noise

    def predict_x0(self, x_t: torch.Tensor, eps: torch.Tensor, t: int) -> torch.Tensor:
        """Clean sample implied by ``eps`` at step ``t`` (not clipped)."""
        ab = self.abar(t)
        return (x_t - math.sqrt(1.0 - ab) * eps) / math.sqrt(ab)

    def step(self, eps: torch.Tensor, t: int, x_t: torch.Tensor,
             generator: torch.Generator | None = None) -> torch.Tensor:
        """One DDIM step from ``t`` to ``prev_timestep(t)``."""
        s = self.prev_timestep(t)
        ab_t, ab_s = self.abar(t), self.abar(s)
        x0 = self.predict_x0(x_t, eps, t)
        if self.clip_sample:
            x0 = x0.clamp(-1.0, 1.0)
        sigma = 0.0
        if self.eta > 0:
            sigma = self.eta * math.sqrt((1 - ab_s) / (1 - ab_t) * (1 - ab_t / ab_s))
        x_s = math.sqrt(ab_s) * x0 + math.sqrt(max(1.0 - ab_s - sigma ** 2, 0.0)) * eps
        if sigma > 0:
            z = torch.randn(x_t.shape, generator=generator, dtype=x_t.dtype, device=x_t.device)
            x_s = x_s + sigma * z
        return x_s

    def sample(self, eps_model: Callable[[torch.Tensor, torch.Tensor], torch.Tensor], shape: tuple[int, ...],
               generator: torch.Generator | None = None, dtype: torch.dtype = torch.float32,
               noise_scale: float | Sequence[float] = 1.0) -> torch.Tensor:
        """Run DDIM from pure noise; ``eps_model(x_t, t: long[B]) -> eps`` of the same shape as ``x_t``.

        ``noise_scale`` < 1 starts from colder noise (a lower-temperature sample; 0 = the deterministic chain from
        the origin when ``eta`` is 0): one number, or one per last-axis dimension (e.g. per action dimension).
        """
        scale = torch.as_tensor(noise_scale, dtype=dtype)
        if scale.ndim > 1 or (scale.ndim == 1 and scale.shape[0] != shape[-1]):
            raise ValueError(f"DDIM sample: noise_scale must be a number or {shape[-1]} numbers, got "
                             f"{list(scale.shape)}")
        x = torch.randn(shape, generator=generator, dtype=dtype) * scale
        for t in self.timesteps():
            t_batch = torch.full((shape[0],), t, dtype=torch.long)
            x = self.step(eps_model(x, t_batch), t, x, generator=generator)
        return x
