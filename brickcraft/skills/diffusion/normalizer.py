"""Per-dimension min-max normalization to [-1, 1], kept as module buffers (so it lives in the state_dict).

Optionally companded first: a dimension with a soft scale ``s > 0`` and centre ``c`` is mapped through
``s * asinh((x - c) / s)`` before the min-max range is taken, so it stays linear within a few ``s`` of ``c`` and
grows logarithmically beyond. Millimetres near the centre then take several times the normalized range they get
when the whole travel is linear (a seated brick's last millimetres against a carry of centimetres).
"""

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
        soft: per-dimension companding scale (0 = linear; empty = all linear); from the policy config, not a buffer.
        centre: per-dimension companding centre (empty = all 0).
    """

    def __init__(self, dim: int, eps: float = 1e-6, soft: list[float] | None = None,
                 centre: list[float] | None = None) -> None:
        super().__init__()
        self.dim = dim
        self.eps = eps
        soft = list(soft or [0.0] * dim)
        centre = list(centre or [0.0] * dim)
        if len(soft) != dim or len(centre) != dim or any(v < 0 for v in soft):
            raise ValueError(f"normalizer: soft and centre need {dim} entries (soft >= 0), got {soft} / {centre}")
        self.soft = torch.tensor(soft, dtype=torch.float32)
        self.centre = torch.tensor(centre, dtype=torch.float32)
        self._companded = bool((self.soft > 0).any())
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
        x = self._compand(x)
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

    def _compand(self, x: torch.Tensor) -> torch.Tensor:
        if not self._companded:
            return x
        s, c = self.soft.to(x.dtype), self.centre.to(x.dtype)
        safe = torch.where(s > 0, s, torch.ones_like(s))
        return torch.where(s > 0, safe * torch.asinh((x - c) / safe), x)

    def _expand(self, x: torch.Tensor) -> torch.Tensor:
        if not self._companded:
            return x
        s, c = self.soft.to(x.dtype), self.centre.to(x.dtype)
        safe = torch.where(s > 0, s, torch.ones_like(s))
        return torch.where(s > 0, safe * torch.sinh(x / safe) + c, x)

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        """Raw -> [-1, 1] (constant dims -> ``x - lo``)."""
        self._check(x)
        return (self._compand(x) - self.lo) * self.scale + self.shift

    def unnormalize(self, y: torch.Tensor) -> torch.Tensor:
        """[-1, 1] -> raw (inverse of :meth:`normalize`; constant dimensions -> their training value)."""
        self._check(y)
        x = (y - self.shift) / self.scale + self.lo
        const = self.shift == 0
        x = torch.where(const, self.lo.expand_as(x), x) if bool(const.any()) else x
        return self._expand(x)

    def constant_dims(self) -> list[int]:
        """Indices of the dimensions that were constant in the fitted data."""
        return [i for i, s in enumerate(self.shift.tolist()) if s == 0.0]
