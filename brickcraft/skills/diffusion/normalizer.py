"""Per-dimension min-max normalization to [-1, 1], kept as module buffers (so it lives in the state_dict)."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn


class MinMaxNormalizer(nn.Module):
    """Maps each of ``dim`` features from [lo, hi] to [-1, 1].

    A constant dimension (``hi - lo <= eps``) is only shifted by ``normalize``: ``y = x - lo`` (0 on the training
    value, no division by zero), and ``unnormalize`` returns its training value ``lo`` whatever ``y`` is: the
    policy never saw it vary, so a predicted action keeps it exactly (the round trip is exact).

    Args:
        dim: number of features (last axis).
        eps: ranges at or below this count as constant.
    """

    def __init__(self, dim: int, eps: float = 1e-6) -> None:
        super().__init__()
        self.dim = dim
        self.eps = eps
        self.register_buffer("lo", torch.zeros(dim, dtype=torch.float32))
        self.register_buffer("scale", torch.ones(dim, dtype=torch.float32))
        self.register_buffer("shift", torch.zeros(dim, dtype=torch.float32))
        self.register_buffer("fitted", torch.zeros((), dtype=torch.bool))

    def fit(self, data: np.ndarray | torch.Tensor) -> "MinMaxNormalizer":
        """Set the ranges from ``data: float[N, dim]`` (any leading shape); returns self."""
        x = torch.as_tensor(np.asarray(data), dtype=torch.float32).reshape(-1, self.dim)
        if x.shape[0] == 0:
            raise ValueError("cannot fit a normalizer on zero samples")
        if not torch.isfinite(x).all():
            raise ValueError("normalizer data contains NaN or inf")
        lo, hi = x.min(dim=0).values, x.max(dim=0).values
        const = (hi - lo) <= self.eps
        self.lo.copy_(lo)
        self.scale.copy_(torch.where(const, torch.ones_like(lo), 2.0 / (hi - lo).clamp_min(self.eps)))
        self.shift.copy_(torch.where(const, torch.zeros_like(lo), -torch.ones_like(lo)))
        self.fitted.fill_(True)
        return self

    def _check(self, x: torch.Tensor) -> None:
        if not bool(self.fitted):
            raise RuntimeError("normalizer used before fit() (or loaded from an unfitted checkpoint)")
        if x.shape[-1] != self.dim:
            raise ValueError(f"normalizer expects last dim {self.dim}, got shape {tuple(x.shape)}")

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        """Raw -> [-1, 1] (constant dims -> ``x - lo``)."""
        self._check(x)
        return (x - self.lo) * self.scale + self.shift

    def unnormalize(self, y: torch.Tensor) -> torch.Tensor:
        """[-1, 1] -> raw (inverse of :meth:`normalize`; constant dimensions -> their training value)."""
        self._check(y)
        x = (y - self.shift) / self.scale + self.lo
        const = self.shift == 0
        return torch.where(const, self.lo.expand_as(x), x) if bool(const.any()) else x

    def constant_dims(self) -> list[int]:
        """Indices of the dimensions that were constant in the fitted data."""
        return [i for i, s in enumerate(self.shift.tolist()) if s == 0.0]
