"""Situated-manual overlays: spotlight the step's entities in the workspace image.

``dim`` (the paper's): brightness outside the highlighted masks drops to ``floor`` (25 %) with a linear ramp
``ramp_px`` (10 px) wide starting at the mask boundary (Euclidean distance transform); pixels inside stay as
they are. ``bbox``: boxes drawn around each mask (the paper's ablation). ``none``: the image unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import cv2
import numpy as np

from brickcraft.perception.types import EntityMasks, SituatedManual

#: Box colours (RGB) per entity for the ``bbox`` overlay.
BBOX_COLORS: dict[str, tuple[int, int, int]] = {
    "reference": (0, 255, 255),
    "gripper": (255, 0, 255),
    "target": (255, 255, 0),
}


def _check_rgb(rgb: np.ndarray) -> np.ndarray:
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"overlay: expected uint8[H,W,3] RGB, got {rgb.dtype}{list(rgb.shape)}")
    return rgb


def _highlight_of(masks: EntityMasks | np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    hl = masks.highlight() if isinstance(masks, EntityMasks) else np.asarray(masks, dtype=bool)
    if hl.shape != shape:
        raise ValueError(f"overlay: mask shape {hl.shape} does not match image {shape}")
    return hl


def dim_weights(highlight: np.ndarray, floor: float = 0.25, ramp_px: float = 10.0) -> np.ndarray:
    """float32[H,W] brightness factor: 1 inside ``highlight``, falling linearly to ``floor`` over ``ramp_px``.

    Args:
        highlight: bool[H,W] pixels kept bright.
        floor: factor far outside (0.25 = 75 % attenuation).
        ramp_px: width of the ramp in pixels, measured from the mask boundary.
    """
    if not 0.0 <= floor <= 1.0:
        raise ValueError(f"dim: floor must lie in [0, 1], got {floor}")
    if ramp_px < 0:
        raise ValueError(f"dim: ramp_px must be >= 0, got {ramp_px}")
    if not highlight.any():
        return np.full(highlight.shape, floor, dtype=np.float32)
    # Distance of every pixel to the nearest highlighted pixel (0 inside the mask).
    outside = (~highlight).astype(np.uint8)
    dist = cv2.distanceTransform(outside, cv2.DIST_L2, cv2.DIST_MASK_PRECISE)
    if ramp_px == 0:
        return np.where(highlight, 1.0, floor).astype(np.float32)
    t = np.minimum(dist * np.float32(1.0 / ramp_px), np.float32(1.0))
    return (np.float32(1.0) - np.float32(1.0 - floor) * t).astype(np.float32, copy=False)


def overlay_dim(rgb: np.ndarray, masks: EntityMasks | np.ndarray, floor: float = 0.25,
                ramp_px: float = 10.0) -> SituatedManual:
    """Dim everything outside the masks (see module doc)."""
    rgb = _check_rgb(rgb)
    hl = _highlight_of(masks, rgb.shape[:2])
    w = dim_weights(hl, floor, ramp_px)
    out = rgb.astype(np.float32) * w[:, :, None]
    np.add(out, 0.5, out=out)  # round to nearest when truncating back to uint8
    return SituatedManual(out.astype(np.uint8), hl, "dim")


def overlay_bbox(rgb: np.ndarray, masks: EntityMasks | np.ndarray, thickness: int = 1) -> SituatedManual:
    """Draw an axis-aligned box around each entity mask; the image is otherwise unchanged."""
    rgb = _check_rgb(rgb)
    out = rgb.copy()
    if isinstance(masks, EntityMasks):
        items = [("reference", masks.reference), ("gripper", masks.gripper), ("target", masks.target)]
    else:
        items = [("reference", np.asarray(masks, dtype=bool))]
    hl = np.zeros(rgb.shape[:2], dtype=bool)
    for name, m in items:
        if m is None or not m.any():
            continue
        hl |= m
        x, y, w, h = cv2.boundingRect(m.astype(np.uint8))
        cv2.rectangle(out, (x, y), (x + w - 1, y + h - 1), BBOX_COLORS[name], thickness)
    return SituatedManual(out, hl, "bbox")


def overlay_none(rgb: np.ndarray, masks: EntityMasks | np.ndarray | None = None) -> SituatedManual:
    """The image as it is (the no-manual baseline)."""
    rgb = _check_rgb(rgb)
    hl = np.ones(rgb.shape[:2], dtype=bool) if masks is None else _highlight_of(masks, rgb.shape[:2])
    return SituatedManual(rgb.copy(), hl, "none")


OVERLAYS: dict[str, Callable[..., SituatedManual]] = {"dim": overlay_dim, "bbox": overlay_bbox, "none": overlay_none}


def make_overlay(style: str, rgb: np.ndarray, masks: EntityMasks | np.ndarray, **kwargs) -> SituatedManual:
    """Apply the overlay named ``style`` (``dim`` / ``bbox`` / ``none``)."""
    try:
        fn = OVERLAYS[style]
    except KeyError:
        raise ValueError(f"unknown overlay {style!r}; known: {', '.join(OVERLAYS)}") from None
    return fn(rgb, masks, **kwargs)


@dataclass
class DimOptions:
    """``overlay=dim``: ``floor``: brightness far outside the masks; ``ramp_px``: ramp width from the mask boundary."""

    floor: float = 0.25
    ramp_px: float = 10.0


@dataclass
class BBoxOptions:
    """``overlay=bbox``: ``thickness``: box line width in pixels."""

    thickness: int = 1
