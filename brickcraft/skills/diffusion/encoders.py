"""Image encoders: a GroupNorm ResNet-18 (the paper's) and a small CNN with spatial softmax (CPU default).

Both share one code path: ``uint8[B, H, W, 3]`` -> :class:`ImagePreprocess` (resize, crop/shift augmentation)
-> backbone ``feature_map`` ``float[B, C, h, w]`` -> head -> ``float[B, feature_dim]``. ``feature_map`` is what
EigenCAM looks at.
"""

from __future__ import annotations

import cv2
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from .config import EncoderConfig


def resize_square_uint8(images: np.ndarray, size: int) -> np.ndarray:
    """``uint8[N, H, W, 3]`` -> ``uint8[N, size, size, 3]`` with OpenCV INTER_AREA (no-op at the right size).

    The one resize used everywhere (dataset pre-resizing and inference), so training and deployment see the
    same pixels.
    """
    if images.shape[1:3] == (size, size):
        return images
    return np.stack([cv2.resize(np.ascontiguousarray(im), (size, size), interpolation=cv2.INTER_AREA)
                     for im in images])


class ImagePreprocess(nn.Module):
    """uint8 HWC images -> float CHW in [-1, 1], resized and cropped.

    ``crop < resize``: a random ``crop`` window in training, the center one at eval.
    ``crop == resize``: in training a random shift by up to ``shift_px`` (replicate padding), none at eval.
    The same window is used for all images of one sample (``group`` consecutive images).
    """

    def __init__(self, resize: int, crop: int, shift_px: int = 0) -> None:
        super().__init__()
        self.resize, self.crop, self.shift_px = resize, crop, shift_px

    def to_float(self, images: torch.Tensor) -> torch.Tensor:
        """``uint8[B, H, W, 3]`` -> ``float[B, 3, resize, resize]`` in [-1, 1] (no crop)."""
        if images.dim() != 4 or images.shape[-1] != 3:
            raise ValueError(f"images must be uint8[B, H, W, 3], got shape {tuple(images.shape)}")
        if images.shape[1:3] != (self.resize, self.resize):
            images = torch.from_numpy(resize_square_uint8(images.numpy(), self.resize))
        return images.permute(0, 3, 1, 2).float().div_(127.5).sub_(1.0)

    def forward(self, images: torch.Tensor, group: int = 1, generator: torch.Generator | None = None) -> torch.Tensor:
        """Preprocess ``uint8[B, H, W, 3]`` (B a multiple of ``group``) -> ``float[B, 3, crop, crop]``."""
        x = self.to_float(images)
        if self.crop < self.resize:
            if not self.training:
                off = (self.resize - self.crop) // 2
                return x[:, :, off:off + self.crop, off:off + self.crop]
            return self._random_windows(x, self.resize - self.crop, group, generator)
        if self.training and self.shift_px > 0:
            pad = self.shift_px
            x = F.pad(x, (pad, pad, pad, pad), mode="replicate")
            return self._random_windows(x, 2 * pad, group, generator)
        return x

    def _random_windows(self, x: torch.Tensor, max_off: int, group: int, generator: torch.Generator | None
                        ) -> torch.Tensor:
        n = x.shape[0] // group
        offs = torch.randint(0, max_off + 1, (n, 2), generator=generator).tolist()
        size = self.crop
        out = x.new_empty((x.shape[0], x.shape[1], size, size))
        for i, (r, c) in enumerate(offs):  # plain slices: much cheaper than a gather on CPU
            out[i * group:(i + 1) * group] = x[i * group:(i + 1) * group, :, r:r + size, c:c + size]
        return out


class SpatialSoftmax(nn.Module):
    """``float[B, K, h, w]`` -> expected (x, y) in [-1, 1] of each channel's softmax: ``float[B, 2K]``."""

    def __init__(self) -> None:
        super().__init__()
        self.log_temperature = nn.Parameter(torch.zeros(()))

    def forward(self, fmap: torch.Tensor) -> torch.Tensor:
        b, k, h, w = fmap.shape
        attn = torch.softmax(fmap.reshape(b, k, h * w) / self.log_temperature.exp(), dim=-1).reshape(b, k, h, w)
        ys = torch.linspace(-1.0, 1.0, h, dtype=fmap.dtype)
        xs = torch.linspace(-1.0, 1.0, w, dtype=fmap.dtype)
        ex = (attn.sum(dim=2) * xs).sum(dim=-1)
        ey = (attn.sum(dim=3) * ys).sum(dim=-1)
        return torch.cat([ex, ey], dim=-1)


class SmallCNN(nn.Module):
    """Strided 3x3 convs with GroupNorm + ReLU, a 1x1 conv to keypoint maps, spatial softmax, a linear head."""

    def __init__(self, channels: list[int], strides: list[int], keypoints: int, feature_dim: int) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        c_prev = 3
        for c, stride in zip(channels, strides):
            k, pad = (3, 1) if stride <= 2 else (stride, 0)  # stride > 2: non-overlapping patches
            layers += [nn.Conv2d(c_prev, c, k, stride=stride, padding=pad), nn.GroupNorm(min(8, c), c), nn.ReLU()]
            c_prev = c
        self.body = nn.Sequential(*layers)
        self.keypoint_conv = nn.Conv2d(c_prev, keypoints, 1)
        self.softmax = SpatialSoftmax()
        self.head = nn.Sequential(nn.Linear(2 * keypoints, feature_dim), nn.LayerNorm(feature_dim))

    def feature_map(self, x: torch.Tensor) -> torch.Tensor:
        """Last conv feature map ``float[B, C, h, w]`` (before the keypoint conv)."""
        return self.body(x)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.softmax(self.keypoint_conv(self.feature_map(x))))


class _BasicBlock(nn.Module):
    def __init__(self, c_in: int, c_out: int, stride: int, groups_per_channel: int) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(c_in, c_out, 3, stride=stride, padding=1, bias=False)
        self.norm1 = nn.GroupNorm(c_out // groups_per_channel, c_out)
        self.conv2 = nn.Conv2d(c_out, c_out, 3, padding=1, bias=False)
        self.norm2 = nn.GroupNorm(c_out // groups_per_channel, c_out)
        self.down = None
        if stride != 1 or c_in != c_out:
            self.down = nn.Sequential(nn.Conv2d(c_in, c_out, 1, stride=stride, bias=False),
                                      nn.GroupNorm(c_out // groups_per_channel, c_out))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        h = F.relu(self.norm1(self.conv1(x)))
        h = self.norm2(self.conv2(h))
        return F.relu(h + (x if self.down is None else self.down(x)))


class ResNet18GN(nn.Module):
    """ResNet-18 (2-2-2-2 basic blocks, 64..512 channels) with GroupNorm, random init, global average pool."""

    def __init__(self, feature_dim: int = 512, groups_per_channel: int = 16) -> None:
        super().__init__()
        g = groups_per_channel
        self.stem = nn.Sequential(nn.Conv2d(3, 64, 7, stride=2, padding=3, bias=False), nn.GroupNorm(64 // g, 64),
                                  nn.ReLU(), nn.MaxPool2d(3, stride=2, padding=1))
        stages = []
        c_prev = 64
        for c, stride in ((64, 1), (128, 2), (256, 2), (512, 2)):
            stages.append(nn.Sequential(_BasicBlock(c_prev, c, stride, g), _BasicBlock(c, c, 1, g)))
            c_prev = c
        self.stages = nn.Sequential(*stages)
        self.head = nn.Identity() if feature_dim == 512 else nn.Linear(512, feature_dim)

    def feature_map(self, x: torch.Tensor) -> torch.Tensor:
        """Last stage output ``float[B, 512, h/32, w/32]``."""
        return self.stages(self.stem(x))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.feature_map(x).mean(dim=(2, 3)))


class ImageEncoder(nn.Module):
    """Preprocess + backbone for one camera view: ``uint8[B, H, W, 3]`` -> ``float[B, feature_dim]``."""

    def __init__(self, cfg: EncoderConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.preprocess = ImagePreprocess(cfg.resize, cfg.crop, cfg.shift_px)
        if cfg.name == "small":
            self.backbone: nn.Module = SmallCNN(list(cfg.channels), list(cfg.strides), cfg.keypoints, cfg.feature_dim)
        elif cfg.name == "resnet18":
            self.backbone = ResNet18GN(cfg.feature_dim, cfg.groups_per_channel)
        else:
            raise ValueError(f"unknown encoder {cfg.name!r} (expected 'small' or 'resnet18')")
        self.feature_dim = cfg.feature_dim

    def forward(self, images: torch.Tensor, group: int = 1, generator: torch.Generator | None = None
                ) -> torch.Tensor:
        return self.backbone(self.preprocess(images, group=group, generator=generator))

    def feature_map(self, images: torch.Tensor) -> torch.Tensor:
        """Backbone's last feature map on eval-mode preprocessing (center crop / no shift)."""
        was = self.preprocess.training
        self.preprocess.eval()
        try:
            return self.backbone.feature_map(self.preprocess(images))
        finally:
            self.preprocess.train(was)
