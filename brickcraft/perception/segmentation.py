"""Segmentation of the workspace image into structure, gripper and held target brick.

* ``oracle``: from the simulator's segmentation buffer and the ids of the structure bricks, the gripper links
  and the held brick (an upper bound and a test aid).
* ``color``: classical: HSV thresholds for the (saturated) brick colours and the (unsaturated, bright) gripper,
  morphology, then geometry to tell the held brick from the structure: brick-coloured blobs touching the
  gripper are the target; where such a blob also reaches the structure, only its pixels near the gripper are.
* ``unet``: a small learned segmenter (:mod:`brickcraft.perception.unet`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import cv2
import numpy as np

from brickcraft.perception.types import EntityMasks

_LINK_SHIFT = 24
_OBJ_MASK = (1 << _LINK_SHIFT) - 1


def decode_seg(seg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split a PyBullet segmentation buffer into (object uid int64[H,W], link index int64[H,W]).

    Buffers rendered with ``ER_SEGMENTATION_MASK_OBJECT_AND_LINKINDEX`` encode ``uid + ((link + 1) << 24)``;
    plain buffers hold the uid only (link then reads -1, the base). Background is -1 in both.
    """
    s = np.asarray(seg, dtype=np.int64)
    obj = np.where(s >= 0, s & _OBJ_MASK, -1)
    link = np.where(s >= 0, (s >> _LINK_SHIFT) - 1, -2)
    return obj, link


def _match(obj: np.ndarray, link: np.ndarray, ids: Iterable) -> np.ndarray:
    """Pixels of any id: an int is a whole body; a (uid, link) pair one link of it."""
    out = np.zeros(obj.shape, dtype=bool)
    bodies = []
    for i in ids:
        if isinstance(i, (tuple, list)):
            out |= (obj == int(i[0])) & (link == int(i[1]))
        else:
            bodies.append(int(i))
    if bodies:
        out |= np.isin(obj, bodies)
    return out


def segment_oracle(seg: np.ndarray, structure_ids: Iterable, gripper_ids: Iterable,
                   target_ids: Iterable = ()) -> EntityMasks:
    """Entity masks from a segmentation buffer.

    Args:
        seg: int32[H,W] PyBullet segmentation buffer (plain or object-and-link encoded).
        structure_ids: body uids of the bricks on the baseplate.
        gripper_ids: body uids or (uid, link) pairs of the gripper.
        target_ids: body uid(s) of the held brick (empty when nothing is held).
    """
    obj, link = decode_seg(seg)
    tgt = _match(obj, link, target_ids)
    grip = _match(obj, link, gripper_ids) & ~tgt
    struct = _match(obj, link, structure_ids) & ~tgt & ~grip
    return EntityMasks(struct, grip, tgt)


# ---------------------------------------------------------------------------------------------------------------
@dataclass
class ColorConfig:
    """Classical colour segmentation settings (OpenCV HSV: H in 0..179, S and V in 0..255).

    Attributes:
        brick_s_min, brick_v_min: brick pixels are at least this saturated and bright.
        exclude_hues: hue centres of saturated scene parts that are not bricks (default: the world's green
            baseplate, hue 64).
        exclude_hue_tol: half width of each excluded hue band.
        exclude_s_max: excluded hue bands only apply up to this saturation (vivid bricks of the same hue stay).
        grip_s_max, grip_v_min: gripper pixels are at most this saturated and at least this bright.
        on_plate_px: structure blobs must come this close to baseplate pixels (the first excluded hue);
            loose bricks on the table are not structure (0 = no such check).
        sky_v_min: unsaturated pixels at least this bright are the renderer's empty background, not gripper.
        grip_from_top: keep only gripper blobs that touch the image's top border or a brick blob held by them.
        open_px, close_px: morphology kernel radii (kernel 2 r + 1; 0 = none).
        min_area_px: blobs smaller than this are dropped.
        target_max_area_frac: a blob touching the gripper larger than this fraction of all brick pixels is
            the structure merged with the held brick; then only pixels within ``target_radius_px`` of the
            gripper count as target.
        target_radius_px: see above.
    """

    brick_s_min: int = 120
    brick_v_min: int = 60
    exclude_hues: Sequence[int] = (64,)
    exclude_hue_tol: int = 10
    exclude_s_max: int = 190
    sky_v_min: int = 254
    grip_s_max: int = 40
    grip_v_min: int = 110
    on_plate_px: int = 3
    grip_from_top: bool = True
    open_px: int = 1
    close_px: int = 1
    min_area_px: int = 6
    target_max_area_frac: float = 0.6
    target_radius_px: int = 6


def _morph(mask: np.ndarray, open_px: int, close_px: int) -> np.ndarray:
    m = mask.astype(np.uint8)
    if open_px > 0:
        k = np.ones((2 * open_px + 1, 2 * open_px + 1), np.uint8)
        m = cv2.morphologyEx(m, cv2.MORPH_OPEN, k)
    if close_px > 0:
        k = np.ones((2 * close_px + 1, 2 * close_px + 1), np.uint8)
        m = cv2.morphologyEx(m, cv2.MORPH_CLOSE, k)
    return m > 0


def _drop_small(mask: np.ndarray, min_area: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n, lab, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    keep = np.zeros(n, dtype=bool)
    keep[1:] = stats[1:, cv2.CC_STAT_AREA] >= min_area
    return keep[lab], lab, keep


def segment_color(rgb: np.ndarray, cfg: ColorConfig | None = None) -> EntityMasks:
    """Classical segmentation of a workspace image (see module doc)."""
    cfg = cfg or ColorConfig()
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3:
        raise ValueError(f"segment_color: expected RGB uint8[H,W,3], got shape {rgb.shape}")
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb, dtype=np.uint8), cv2.COLOR_RGB2HSV)
    h, s, v = hsv[..., 0].astype(np.int16), hsv[..., 1], hsv[..., 2]
    brick = (s >= cfg.brick_s_min) & (v >= cfg.brick_v_min)
    for hue in cfg.exclude_hues:
        d = np.abs(h - int(hue))
        d = np.minimum(d, 180 - d)
        brick &= ~((d <= cfg.exclude_hue_tol) & (s <= cfg.exclude_s_max))
    grip = (s <= cfg.grip_s_max) & (v >= cfg.grip_v_min) & ~((v >= cfg.sky_v_min) & (s <= 2))
    brick = _morph(brick, cfg.open_px, cfg.close_px)
    grip = _morph(grip, cfg.open_px, cfg.close_px) & ~brick
    brick, blab, _ = _drop_small(brick, cfg.min_area_px)
    grip, glab, gkeep = _drop_small(grip, cfg.min_area_px)
    if cfg.grip_from_top and grip.any():
        top = set(np.unique(glab[0][grip[0]]).tolist())
        ok = np.zeros(gkeep.shape, dtype=bool)
        ok[list(top)] = True
        grip = ok[glab] & grip
    target = np.zeros_like(brick)
    if grip.any() and brick.any():
        near_grip = cv2.dilate(grip.astype(np.uint8), np.ones((7, 7), np.uint8)) > 0
        total = int(np.count_nonzero(brick))
        for lbl in np.unique(blab[brick & near_grip]):
            comp = blab == lbl
            if np.count_nonzero(comp) <= cfg.target_max_area_frac * total:
                target |= comp
            else:
                dist = cv2.distanceTransform((~grip).astype(np.uint8), cv2.DIST_L2, 3)
                target |= comp & (dist <= cfg.target_radius_px)
    structure = brick & ~target
    if cfg.on_plate_px > 0 and len(cfg.exclude_hues) and structure.any():
        d = np.abs(h - int(cfg.exclude_hues[0]))
        d = np.minimum(d, 180 - d)
        plate = (d <= cfg.exclude_hue_tol) & (s >= 60) & (s <= cfg.exclude_s_max)
        k = 2 * cfg.on_plate_px + 1
        near_plate = cv2.dilate(plate.astype(np.uint8), np.ones((k, k), np.uint8)) > 0
        slab = blab * structure
        keep_ids = np.unique(slab[near_plate & structure])
        structure = np.isin(slab, keep_ids[keep_ids > 0])
    return EntityMasks(structure, grip, target)


class ColorSegmenter:
    """Callable wrapper: ``ColorSegmenter(cfg)(rgb) -> EntityMasks``."""

    def __init__(self, cfg: ColorConfig | None = None) -> None:
        self.cfg = cfg or ColorConfig()

    def __call__(self, rgb: np.ndarray) -> EntityMasks:
        return segment_color(rgb, self.cfg)


def per_class_iou(pred: EntityMasks, labels: np.ndarray) -> dict[str, float]:
    """IoU per class against an int label image (1 structure, 2 gripper, 3 target); NaN where both empty."""
    out = {}
    for k, name in ((1, "structure"), (2, "gripper"), (3, "target")):
        gt = labels == k
        pm = getattr(pred, name)
        union = np.count_nonzero(gt | pm)
        out[name] = float("nan") if union == 0 else float(np.count_nonzero(gt & pm)) / union
    return out


def fill_structure_holes(masks: EntityMasks, max_area_px: int, min_structure_frac: float = 0.6) -> EntityMasks:
    """Fill small background holes enclosed by the structure (a segmenter's misses inside a brick face).

    A hole is a 4-connected background component of the foreground (structure, gripper or target, closed with
    a 3x3 cross to seal one-pixel leaks) that does not touch the image border, has at most ``max_area_px``
    pixels, and whose 4-neighbour ring is at least ``min_structure_frac`` structure. Its background pixels
    become structure. Larger gaps (a courtyard between walls) and holes framed by the arm are kept.

    Args:
        masks: segmenter output (bool[H,W] per class).
        max_area_px: largest hole filled, pixels (<= 0: return ``masks`` unchanged).
        min_structure_frac: fraction of the hole's ring that must be structure.
    """
    if max_area_px <= 0 or not masks.structure.any():
        return masks
    st = masks.structure
    cross = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], np.uint8)
    fg = (st | masks.gripper | masks.target).astype(np.uint8)
    fg = cv2.morphologyEx(fg, cv2.MORPH_CLOSE, cross) > 0
    n, lab, stats, _ = cv2.connectedComponentsWithStats((~fg).astype(np.uint8), connectivity=4)
    h, w = st.shape
    filled = st.copy()
    free = ~(st | masks.gripper | masks.target)
    for k in range(1, n):
        x, y, bw, bh, area = stats[k]
        if area > max_area_px or x == 0 or y == 0 or x + bw >= w or y + bh >= h:
            continue
        ys, xs = slice(y - 1, y + bh + 1), slice(x - 1, x + bw + 1)
        comp = lab[ys, xs] == k
        comp = cv2.dilate(comp.astype(np.uint8), cross) > 0  # the hole plus what the closing sealed
        ring = (cv2.dilate(comp.astype(np.uint8), cross) > 0) & ~comp
        ring_st = st[ys, xs][ring]
        if ring_st.size and ring_st.mean() >= min_structure_frac:
            filled[ys, xs] |= comp & free[ys, xs]
    return EntityMasks(filled, masks.gripper, masks.target, masks.reference)
