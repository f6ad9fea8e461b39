"""The target head: where the reference sits in the look's top view, learned; the target follows by tau.

Behind the look approach (:mod:`brickcraft.skills.look`) the diffusion policy read the top view only as a
condition and touched down 3-25 mm off, while the engagement needs 3 mm. The top view is world-aligned at
``m_per_px`` per pixel, so a point ``k`` pixels from the view's centre is ``k * m_per_px`` from the point below the
camera: finding the reference is a translation-equivariant problem, and a heatmap answers it.

:class:`TargetHead` maps the top view ``uint8[B,H,W,3]`` and the reference's plan symbols (its colour and shape,
FiLM on the middle layers: :func:`reference_cond`) to one heatmap, whose spatial soft-argmax is the reference's
top-face centre relative to the view's centre (``float[B,2]``, metres). It is trained with its own loss on labels
from the demonstrations (the expert's release pose less tau's designed offset), on views moved by a whole-pixel
shift, a quarter turn, a mirror and a permutation of the colour channels, with the label and the colour moved alike
(:func:`augment_views`): exact for a world-aligned view, and what lets a few hundred looks of some fifty structures
find the reference of structures never seen.

The policy then runs in the *target frame*: x/y of proprioception and actions relative to that reference plus tau's
designed offset (:func:`brickcraft.skills.servo.tau_offset_xy_m`, the plan's geometry), a declared pre- and
post-processing step (:class:`~brickcraft.skills.look.LookFrame`). The head reads what the policy reads: the kept
hand-camera window, the plan's symbols and calibration.
"""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from .config import TargetHeadConfig


#: the head's condition: the reference's colour (RGB in [-1, 1]) and whether it is a 2x4
COND_DIM = 4


def reference_cond(rgb01: tuple[float, float, float], is_2x4: bool) -> np.ndarray:
    """float32[4]: the reference's designed colour (RGB 0..1, a plan symbol) scaled to [-1, 1], and its 2x4 flag."""
    c = np.asarray(rgb01, dtype=np.float64).reshape(3)
    return np.array([*(2.0 * c - 1.0), float(bool(is_2x4))], dtype=np.float32)


class TargetHead(nn.Module):
    """Top view + the reference's colour and shape -> its top-face centre relative to the view's centre (m).

    A stride-2 conv, a conv, three dilated convs (dilation 2, 4, 8: a receptive field wider than a 2x4 brick and
    its neighbour), FiLM from the condition on the first two of them, a 1x1 conv to one heatmap, its soft-argmax.
    """

    def __init__(self, cfg: TargetHeadConfig) -> None:
        super().__init__()
        self.cfg = cfg.validate()
        c, c2 = cfg.channels, 2 * cfg.channels
        self.conv = nn.ModuleList([
            nn.Conv2d(3, c, 5, stride=2, padding=2), nn.Conv2d(c, c, 3, padding=1),
            nn.Conv2d(c, c2, 3, padding=2, dilation=2), nn.Conv2d(c2, c2, 3, padding=4, dilation=4),
            nn.Conv2d(c2, c2, 3, padding=8, dilation=8)])
        self.norm = nn.ModuleList([nn.GroupNorm(8, n) for n in (c, c, c2, c2, c2)])
        self.film = nn.Sequential(nn.Linear(COND_DIM, 64), nn.Mish(), nn.Linear(64, 4 * c2))
        self.heat = nn.Conv2d(c2, 1, 1)
        self.log_temperature = nn.Parameter(torch.zeros(()))

    def heatmap(self, views: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        """``views: uint8[B,H,W,3]``, ``cond: float[B,4]`` (:func:`reference_cond`) -> the softmax
        ``float[B, H/2, W/2]`` over the view."""
        if views.dim() != 4 or views.shape[-1] != 3:
            raise ValueError(f"target head: views must be uint8[B, H, W, 3], got {tuple(views.shape)}")
        x = views.permute(0, 3, 1, 2).float().div(127.5).sub(1.0)
        h = F.relu(self.norm[0](self.conv[0](x)))
        h = F.relu(self.norm[1](self.conv[1](h)))
        s1, b1, s2, b2 = (v[..., None, None] for v in self.film(cond.float()).chunk(4, dim=1))
        h = F.relu(self.norm[2](self.conv[2](h)) * (1.0 + s1) + b1)
        h = F.relu(self.norm[3](self.conv[3](h)) * (1.0 + s2) + b2)
        h = F.relu(self.norm[4](self.conv[4](h)))
        logits = self.heat(h)[:, 0]
        b, hh, ww = logits.shape
        return torch.softmax(logits.reshape(b, -1) / self.log_temperature.exp(), dim=-1).reshape(b, hh, ww)

    def forward(self, views: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        """``views: uint8[B,H,W,3]``, ``cond: float[B,4]`` -> ``float[B,2]`` (m): x along columns, y along rows."""
        attn = self.heatmap(views, cond)
        _, hh, ww = attn.shape
        h_img, w_img = views.shape[1], views.shape[2]
        # feature cell k covers view pixels 2k and 2k+1; view pixel j sits (j - (W-1)/2) pixels from the centre
        xs = (torch.arange(ww, dtype=torch.float32) * (w_img / ww) + (w_img / ww - 1) / 2.0) - (w_img - 1) / 2.0
        ys = (torch.arange(hh, dtype=torch.float32) * (h_img / hh) + (h_img / hh - 1) / 2.0) - (h_img - 1) / 2.0
        px = torch.stack([(attn.sum(dim=1) * xs).sum(dim=-1), (attn.sum(dim=2) * ys).sum(dim=-1)], dim=-1)
        return px * self.cfg.m_per_px

    def loss(self, views: torch.Tensor, cond: torch.Tensor, ref_xy_m: torch.Tensor) -> torch.Tensor:
        """Smooth-L1 (beta 1 mm) in millimetres between the prediction and the labels ``float[B,2]`` (m)."""
        pred_mm = self(views, cond) * 1000.0
        return F.smooth_l1_loss(pred_mm, ref_xy_m.float() * 1000.0, beta=1.0)


def augment_views(views: np.ndarray, ref_xy_m: np.ndarray, cond: np.ndarray, max_shift_px: int, m_per_px: float,
                  generator: torch.Generator | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Move each top view ``uint8[B,H,W,3]`` and its label ``float[B,2]`` (m) and condition ``float[B,4]`` alike.

    Per view: a whole-pixel shift (edge padding; content moved ``sx`` columns right and ``sy`` rows down sits
    ``(sx, sy) * m_per_px`` further along +x, +y), a mirror of the columns (x -> -x), 0-3 quarter turns
    (``np.rot90``: (x, y) -> (y, -x) each) and a permutation of the colour channels (the condition's colour
    permuted alike). The view is world-aligned (columns along +x, rows along +y), so each is again a true top view
    of a world where the reference sits at the moved label.
    """
    views = np.asarray(views, dtype=np.uint8)
    n, h, w = views.shape[:3]
    if h != w:
        raise ValueError(f"augment_views: top views must be square, got {h}x{w}")
    labels = np.array(ref_xy_m, dtype=np.float64, copy=True).reshape(n, 2)
    cond = np.array(cond, dtype=np.float32, copy=True).reshape(n, -1)
    s = int(max_shift_px)
    shifts = torch.randint(-s, s + 1, (n, 2), generator=generator).numpy()
    flips = torch.randint(0, 2, (n,), generator=generator).numpy()
    turns = torch.randint(0, 4, (n,), generator=generator).numpy()
    perms = torch.argsort(torch.rand((n, 3), generator=generator), dim=1).numpy()
    padded = np.pad(views, ((0, 0), (s, s), (s, s), (0, 0)), mode="edge")
    out = np.empty_like(views)
    for i in range(n):
        sx, sy = shifts[i]
        im = padded[i, s - sy:s - sy + h, s - sx:s - sx + w]
        x, y = labels[i] + shifts[i] * m_per_px
        if flips[i]:
            im, x = im[:, ::-1], -x
        for _ in range(int(turns[i])):
            im, (x, y) = np.rot90(im), (y, -x)
        out[i] = im[..., perms[i]]
        labels[i] = (x, y)
        cond[i, :3] = cond[i, perms[i]]
    return out, labels, cond
