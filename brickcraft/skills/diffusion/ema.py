"""Exponential moving average of network weights with a power-schedule decay."""

from __future__ import annotations

import copy

import torch
from torch import nn


def ema_decay(step: int, inv_gamma: float = 1.0, power: float = 0.75, min_decay: float = 0.0,
              max_decay: float = 0.9999, update_after_step: int = 0) -> float:
    """Decay at optimisation ``step``: ``1 - (1 + s / inv_gamma) ** -power``, clipped, ``s = step - after - 1``.

    Starts at 0 (the average copies the weights) and rises towards ``max_decay``; with power 3/4 it reaches
    0.999 at about 10k steps.
    """
    s = max(0, step - update_after_step - 1)
    if s <= 0:
        return 0.0
    value = 1.0 - (1.0 + s / inv_gamma) ** -power
    return float(min(max(value, min_decay), max_decay))


class EMA(nn.Module):
    """Holds ``averaged``, a frozen copy of ``model`` updated by :meth:`update`.

    The step counter is a buffer, so a resumed training continues the same decay schedule.
    """

    def __init__(self, model: nn.Module, inv_gamma: float = 1.0, power: float = 0.75, min_decay: float = 0.0,
                 max_decay: float = 0.9999, update_after_step: int = 0) -> None:
        super().__init__()
        self.averaged = copy.deepcopy(model)
        self.averaged.requires_grad_(False)
        self.averaged.eval()
        self.params = dict(inv_gamma=inv_gamma, power=power, min_decay=min_decay, max_decay=max_decay,
                           update_after_step=update_after_step)
        self.register_buffer("step", torch.zeros((), dtype=torch.long))

    def train(self, mode: bool = True) -> "EMA":
        """The averaged copy always stays in eval mode."""
        super().train(mode)
        self.averaged.eval()
        return self

    @torch.no_grad()
    def update(self, model: nn.Module) -> float:
        """Blend ``model``'s parameters into the average; returns the decay used."""
        self.step += 1
        decay = ema_decay(int(self.step), **self.params)
        avg_params = dict(self.averaged.named_parameters())
        for name, param in model.named_parameters():
            avg = avg_params[name]
            avg.mul_(decay).add_(param.detach(), alpha=1.0 - decay)
        avg_buffers = dict(self.averaged.named_buffers())
        for name, buf in model.named_buffers():
            avg_buffers[name].copy_(buf)
        return decay
