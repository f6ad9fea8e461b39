"""EigenCAM: the first principal component of an encoder's last feature map, as a heatmap over the image."""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from .encoders import ImageEncoder
from .policy import DiffusionPolicy


@torch.no_grad()
def eigencam_map(encoder: ImageEncoder, image: np.ndarray) -> np.ndarray:
    """Heatmap ``float32[H, W]`` in [0, 1] for ``image: uint8[H, W, 3]``.

    The feature map ``[C, h, w]`` is read as ``h*w`` samples of C features; their projection on the first
    right singular vector (sign chosen so the map is mostly positive) is the map. It is upsampled to the
    (center-)cropped square, placed back in the resized frame, and resized to the input image.
    """
    h_img, w_img = image.shape[:2]
    fmap = encoder.feature_map(torch.as_tensor(np.ascontiguousarray(image))[None])[0].float()  # [C, h, w]
    c, h, w = fmap.shape
    acts = fmap.reshape(c, h * w).T  # [h*w, C]
    _, _, vh = torch.linalg.svd(acts, full_matrices=False)
    cam = acts @ vh[0]
    if cam.sum() < 0:
        cam = -cam
    cam = cam.clamp_min(0).reshape(1, 1, h, w)
    pre = encoder.preprocess
    crop = F.interpolate(cam, size=(pre.crop, pre.crop), mode="bilinear", align_corners=False)
    full = torch.zeros(1, 1, pre.resize, pre.resize)
    off = (pre.resize - pre.crop) // 2
    full[..., off:off + pre.crop, off:off + pre.crop] = crop
    out = F.interpolate(full, size=(h_img, w_img), mode="bilinear", align_corners=False)[0, 0]
    peak = float(out.max())
    return (out / peak if peak > 0 else out).numpy().astype(np.float32)


def policy_eigencam(policy: DiffusionPolicy, ws_rgb: np.ndarray, view: str = "ws") -> np.ndarray:
    """EigenCAM of the policy's inference (EMA) encoder for ``view`` (``ws``, ``wrist`` or ``goal``)."""
    obs_net = policy.inference_nets()["obs"]
    encoder = {"ws": obs_net.ws_encoder, "wrist": obs_net.wrist_encoder, "goal": obs_net.goal_encoder}.get(view)
    if encoder is None:
        raise ValueError(f"policy (variant {policy.config.variant!r}) has no {view!r} encoder")
    return eigencam_map(encoder, ws_rgb)


def overlay_heatmap(image: np.ndarray, heat: np.ndarray, alpha: float = 0.5) -> np.ndarray:
    """Blend a [0, 1] heatmap (JET colours) over ``uint8[H, W, 3]`` RGB; returns ``uint8[H, W, 3]``."""
    import cv2

    colour = cv2.applyColorMap((np.clip(heat, 0, 1) * 255).astype(np.uint8), cv2.COLORMAP_JET)[..., ::-1]
    return (image.astype(np.float32) * (1 - alpha) + colour.astype(np.float32) * alpha).astype(np.uint8)
