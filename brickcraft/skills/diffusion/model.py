"""1D conditional U-Net over action sequences, FiLM-conditioned on a global vector and the diffusion step."""

from __future__ import annotations

import math

import torch
from torch import nn


class SinusoidalStepEmbedding(nn.Module):
    """Integer diffusion step ``t: long[B]`` -> ``float[B, dim]`` (half sines, half cosines, geometric freqs)."""

    def __init__(self, dim: int) -> None:
        super().__init__()
        if dim % 2:
            raise ValueError(f"step embedding dim must be even, got {dim}")
        half = dim // 2
        freqs = torch.exp(-math.log(10000.0) * torch.arange(half, dtype=torch.float32) / max(half - 1, 1))
        self.register_buffer("freqs", freqs, persistent=False)

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        angles = t.float()[:, None] * self.freqs[None, :]
        return torch.cat([angles.sin(), angles.cos()], dim=-1)


class ConvBlock(nn.Module):
    """Conv1d -> GroupNorm -> Mish."""

    def __init__(self, c_in: int, c_out: int, kernel_size: int, n_groups: int) -> None:
        super().__init__()
        self.conv = nn.Conv1d(c_in, c_out, kernel_size, padding=kernel_size // 2)
        self.norm = nn.GroupNorm(n_groups, c_out)
        self.act = nn.Mish()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.act(self.norm(self.conv(x)))


class FiLMResBlock(nn.Module):
    """Two conv blocks; the condition gives a per-channel scale and bias applied after the first (FiLM)."""

    def __init__(self, c_in: int, c_out: int, cond_dim: int, kernel_size: int, n_groups: int) -> None:
        super().__init__()
        self.block1 = ConvBlock(c_in, c_out, kernel_size, n_groups)
        self.block2 = ConvBlock(c_out, c_out, kernel_size, n_groups)
        self.film = nn.Sequential(nn.Mish(), nn.Linear(cond_dim, 2 * c_out))
        self.skip = nn.Conv1d(c_in, c_out, 1) if c_in != c_out else nn.Identity()
        self.c_out = c_out

    def forward(self, x: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        """``x: float[B, c_in, L]``, ``cond: float[B, cond_dim]`` -> ``float[B, c_out, L]``."""
        h = self.block1(x)
        scale, bias = self.film(cond).unsqueeze(-1).chunk(2, dim=1)
        h = self.block2(h * (1.0 + scale) + bias)
        return h + self.skip(x)


class ConditionalUnet1D(nn.Module):
    """Noise predictor ``eps(x_t, t, global_cond)`` for action sequences ``x_t: float[B, L, action_dim]``.

    Each level has two FiLM residual blocks; all but the last halve the length (stride-2 conv). The decoder
    doubles the length back (transposed conv), concatenates the encoder features of the same length (skip)
    and applies two FiLM residual blocks per level.

    Args:
        action_dim: features per action step.
        global_cond_dim: size of the observation condition.
        down_dims: channel widths per level.
        kernel_size: conv kernel size.
        n_groups: GroupNorm groups.
        step_embed_dim: sinusoidal step embedding size.
    """

    def __init__(self, action_dim: int, global_cond_dim: int, down_dims: list[int] | tuple[int, ...] = (32, 64, 128),
                 kernel_size: int = 5, n_groups: int = 8, step_embed_dim: int = 64) -> None:
        super().__init__()
        self.step_embed = nn.Sequential(
            SinusoidalStepEmbedding(step_embed_dim),
            nn.Linear(step_embed_dim, 4 * step_embed_dim), nn.Mish(),
            nn.Linear(4 * step_embed_dim, step_embed_dim))
        cond_dim = step_embed_dim + global_cond_dim
        dims = [action_dim, *down_dims]
        levels = list(zip(dims[:-1], dims[1:]))

        def res(c_in: int, c_out: int) -> FiLMResBlock:
            return FiLMResBlock(c_in, c_out, cond_dim, kernel_size, n_groups)

        self.down = nn.ModuleList()
        for i, (c_in, c_out) in enumerate(levels):
            last = i == len(levels) - 1
            self.down.append(nn.ModuleList([
                res(c_in, c_out), res(c_out, c_out),
                nn.Identity() if last else nn.Conv1d(c_out, c_out, 3, stride=2, padding=1)]))
        top = down_dims[-1]
        self.mid = nn.ModuleList([res(top, top), res(top, top)])
        self.up = nn.ModuleList()
        for i in reversed(range(len(down_dims) - 1)):
            c_low, c_skip = down_dims[i + 1], down_dims[i]
            self.up.append(nn.ModuleList([
                nn.ConvTranspose1d(c_low, c_low, 4, stride=2, padding=1),
                res(c_low + c_skip, c_skip), res(c_skip, c_skip)]))
        self.head = nn.Sequential(ConvBlock(down_dims[0], down_dims[0], kernel_size, n_groups),
                                  nn.Conv1d(down_dims[0], action_dim, 1))

    def forward(self, x: torch.Tensor, t: torch.Tensor, global_cond: torch.Tensor) -> torch.Tensor:
        """``x: float[B, L, A]``, ``t: long[B]``, ``global_cond: float[B, G]`` -> eps ``float[B, L, A]``."""
        cond = torch.cat([self.step_embed(t), global_cond], dim=-1)
        h = x.transpose(1, 2)
        skips = []
        for block1, block2, downsample in self.down:
            h = block2(block1(h, cond), cond)
            if not isinstance(downsample, nn.Identity):
                skips.append(h)
                h = downsample(h)
        for block in self.mid:
            h = block(h, cond)
        for upsample, block1, block2 in self.up:
            h = torch.cat([upsample(h), skips.pop()], dim=1)
            h = block2(block1(h, cond), cond)
        return self.head(h).transpose(1, 2)
