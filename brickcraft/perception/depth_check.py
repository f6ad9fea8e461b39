"""The post-condition's depth ranking: which rendered after-state explains the observed heights near the target.

A brick stacked on a brick of its own colour, or on the far end of a brick that runs along the camera's depth
direction, adds almost no pixels to the structure's silhouette: from the table-side camera its faces fall on
pixels the structure already covered (a 2x2 on the near half of a 2x4 turned along y, a tower's top brick).
The silhouette checks then cannot tell a placed brick from a missing one (the added-brick IoU of a correct
placement is 0-0.4). The workspace camera also gives depth. This check turns depth into height above the table
with the *nominal* camera (fixed calibration: the real camera is off by up to 2 deg, which shifts those heights
by up to ~1.5 cm nearly uniformly over a structure; the check removes that offset with the plate around the
target), and asks whether a surface appeared at the target's designed top height where the rendered
after-state puts one (:func:`added_height_check`).

Nothing here reads the simulator: the observed depth, the fixed calibration and the rendered plan states only.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from brickcraft.perception.bricks_detect import backproject_image
from brickcraft.perception.types import EntityMasks, VisualReference
from brickcraft.sim.camera import CameraModel, nominal_workspace_camera

#: where the post-condition uses depth: never, or where the silhouette cannot see the added brick
DEPTH_MODES = ("off", "fallback")


@dataclass
class DepthCheckConfig:
    """Settings of :func:`added_height_check`.

    Attributes:
        window_px: the window is the warped designed target mask dilated by this (generous: the step's warp errs
            by a few pixels at a new layer).
        ring_px: the pixels that fix the height offset (the structure the target stands on, else the plate) lie
            within this many pixels of the target.
        band_below_m / band_above_m: the height band of the target's top: from this far below the rendered top
            (the 95th percentile of the designed target's heights) to this far above it.
        min_frac: accept when the observed pixels in the band exceed the before-render's by at least this
            fraction of what the designed after-render adds there.
        min_px: the after-render must add at least this many band pixels for a verdict.
    """

    window_px: int = 4
    ring_px: int = 8
    band_below_m: float = 0.009
    band_above_m: float = 0.004
    min_frac: float = 0.5
    min_px: int = 8


def height_map_m(depth_m: np.ndarray, camera: CameraModel) -> np.ndarray:
    """float32[H,W] height (world z, metres) of every pixel of ``depth_m`` seen by ``camera``; NaN where the
    view hit nothing (the far plane)."""
    depth = np.asarray(depth_m, dtype=np.float64)
    z = backproject_image(depth, camera)[..., 2].astype(np.float32)
    z[~np.isfinite(depth) | (depth >= camera.far_m * 0.999)] = np.nan
    return z


def observed_height_m(depth_m: np.ndarray) -> np.ndarray:
    """float32[H,W] heights of an observed workspace depth image through the nominal camera (calibration)."""
    h, w = np.asarray(depth_m).shape
    return height_map_m(depth_m, nominal_workspace_camera(w, h))


def dilate_mask(mask: np.ndarray, px: int) -> np.ndarray:
    """``mask: bool[H,W]`` grown by ``px`` pixels (a square structuring element); unchanged for ``px <= 0``."""
    if px <= 0 or not mask.any():
        return mask
    return cv2.dilate(mask.astype(np.uint8), np.ones((2 * px + 1, 2 * px + 1), np.uint8)) > 0


def _warp(img: np.ndarray, warp: np.ndarray, shape: tuple[int, int], nearest: bool = True) -> np.ndarray:
    flags = cv2.INTER_NEAREST if nearest else cv2.INTER_LINEAR
    src = np.asarray(img, dtype=np.float32)
    return cv2.warpAffine(src, np.asarray(warp, dtype=np.float32), (shape[1], shape[0]), flags=flags,
                          borderMode=cv2.BORDER_CONSTANT, borderValue=float("nan"))


def added_height_check(ref: VisualReference, observed: EntityMasks, height_obs_m: np.ndarray, warp: np.ndarray,
                       cfg: DepthCheckConfig | None = None) -> tuple[bool | None, dict]:
    """Is there a surface at the target's designed top height where the target should be?

    Counts, in a window around the warped designed target (gripper and held-brick pixels left out), the pixels
    whose height is in the band of the target's top: observed (less ``offset``, the median observed-minus-rendered height of the
    structure below next to the target, or of the plate around it), in the before-render and in the
    after-render. A placed brick adds about
    what the after-render adds; a missing one adds nothing. Counting in a window rather than comparing pixel by
    pixel keeps the check indifferent to the few pixels the step's warp errs by at a new layer. Returns ``(ok,
    details)``; ``ok`` is None (no verdict) without rendered heights or when the after-render adds fewer than
    ``min_px`` band pixels (the target's top is hidden).
    """
    cfg = cfg or DepthCheckConfig()
    if ref.height_after is None or ref.height_str is None or ref.mask_tgt_after is None:
        return None, {"depth": "no heights rendered"}
    shape = observed.shape
    tgt = _warp(ref.mask_tgt_after, warp, shape) > 0.5
    h_after = _warp(ref.height_after, warp, shape)
    h_before = _warp(ref.height_str, warp, shape)
    top = h_after[tgt & np.isfinite(h_after)]
    if top.size == 0:
        return None, {"depth": "the target is not in view"}
    z_top = float(np.percentile(top, 95))
    grip = dilate_mask(observed.gripper | observed.target, 2)  # the hand, and a brick still in it, are no evidence
    win = dilate_mask(tgt, cfg.window_px) & ~grip
    h_obs = np.asarray(height_obs_m, dtype=np.float32)
    # the offset from the structure the target stands on where both views show it (the camera's error in height
    # grows with a point's height, so the plate alone misjudges a tower's top by several mm); the plate when
    # no such pixels are near
    str_before = _warp(ref.mask_str, warp, shape) > 0.5
    near = dilate_mask(tgt, cfg.ring_px) & ~dilate_mask(tgt, 2) & ~grip
    ring = near & str_before & observed.structure
    source = "structure"
    if np.count_nonzero(ring) < cfg.min_px:
        covered = observed.structure | observed.target | grip | (_warp(ref.mask_str_after, warp, shape) > 0.5)
        ring = dilate_mask(win, cfg.ring_px) & ~dilate_mask(covered, 1)
        source = "plate"
    diff = h_obs[ring] - h_before[ring]
    diff = diff[np.isfinite(diff)]
    offset = float(np.median(diff)) if diff.size >= cfg.min_px else 0.0

    def band(h: np.ndarray) -> int:
        with np.errstate(invalid="ignore"):
            return int(np.count_nonzero(win & (h >= z_top - cfg.band_below_m) & (h <= z_top + cfg.band_above_m)))

    n_obs, n_before, n_after = band(h_obs - offset), band(h_before), band(h_after)
    added = n_after - n_before
    details = {"depth_offset_m": offset, "depth_offset_from": source, "depth_ring_px": int(diff.size),
               "depth_band_obs": n_obs,
               "depth_band_before": n_before, "depth_band_after": n_after}
    if added < cfg.min_px:
        details["depth"] = f"the designed target adds {added} pixels at its top height (< {cfg.min_px})"
        return None, details
    frac = (n_obs - n_before) / added
    details["depth_added_frac"] = float(frac)
    return bool(frac >= cfg.min_frac), details


@dataclass
class DepthRankConfig:
    """Settings of :func:`rank_depth`.

    Attributes:
        window_px: the window is the union of the designed and the candidates' warped target masks, dilated.
        ring_px: the pixels that fix the depth offset lie within this many pixels of the target.
        differ_m: a pixel takes part in a designed-vs-candidate comparison where their rendered depths differ by
            more than this.
        max_frac: reject when a candidate explains more than this fraction of those pixels better.
        min_px: fewer differing pixels than this: that candidate gives no verdict.
    """

    window_px: int = 1
    ring_px: int = 8
    differ_m: float = 0.005
    max_frac: float = 0.5
    min_px: int = 8


def rank_depth(ref: VisualReference, observed: EntityMasks, depth_obs_m: np.ndarray, warp: np.ndarray,
               against: tuple[str, ...] = ("y+1", "y-1"), cfg: DepthRankConfig | None = None
               ) -> tuple[bool | None, dict]:
    """Does the designed after-state explain the observed *depth* near the target better than the target moved
    by a stud (by default along y, the camera's depth direction: one stud there moves the brick 1-2 px in the
    image but ~15 mm in depth)?

    The renders' depth maps are warped into the observation with ``warp``; the observed depth is offset by the
    median observed-minus-rendered depth of the structure next to the target (else of the plate around it: the
    real camera is not the nominal one). On the pixels of the window where the designed and a candidate's
    rendered depths differ by more than ``differ_m``, the fraction nearer the candidate's; over ``max_frac``
    for any candidate rejects. Returns ``(ok, details)``; None (no verdict) without rendered depths or when no
    candidate differs on ``min_px`` pixels.
    """
    cfg = cfg or DepthRankConfig()
    names = [k for k in against if k in ref.alt_depth and k in ref.alt_after]
    if ref.depth_after is None or ref.depth_str is None or not names:
        return None, {"depth_rank": "no depths rendered"}
    shape = observed.shape
    tgt = _warp(ref.mask_tgt_after, warp, shape) > 0.5
    win = tgt.copy()
    for k in names:
        win |= _warp(ref.alt_after[k][1], warp, shape) > 0.5
    grip = dilate_mask(observed.gripper | observed.target, 2)
    win = dilate_mask(win, cfg.window_px) & ~grip
    d_des = _warp(ref.depth_after, warp, shape)
    d_before = _warp(ref.depth_str, warp, shape)
    d_obs = np.asarray(depth_obs_m, dtype=np.float32)
    near = dilate_mask(tgt, cfg.ring_px) & ~dilate_mask(tgt, 2) & ~grip
    ring = near & (_warp(ref.mask_str, warp, shape) > 0.5) & observed.structure
    if np.count_nonzero(ring) < cfg.min_px:
        ring = near & ~dilate_mask(observed.structure | (_warp(ref.mask_str_after, warp, shape) > 0.5), 1)
    diff = d_obs[ring] - d_before[ring]
    diff = diff[np.isfinite(diff)]
    offset = float(np.median(diff)) if diff.size >= cfg.min_px else 0.0
    obs = d_obs - offset
    err_des = np.abs(obs - d_des)
    fracs: dict[str, float] = {}
    for k in names:
        d_k = _warp(ref.alt_depth[k], warp, shape)
        sel = win & np.isfinite(obs) & np.isfinite(d_des) & np.isfinite(d_k) & (np.abs(d_des - d_k) > cfg.differ_m)
        if np.count_nonzero(sel) >= cfg.min_px:
            fracs[k] = float(np.mean(np.abs(obs[sel] - d_k[sel]) < err_des[sel]))
    details: dict = {"depth_rank_offset_m": offset, "depth_rank_fracs": fracs}
    if not fracs:
        details["depth_rank"] = "no candidate differs in depth"
        return None, details
    best = max(fracs, key=fracs.get)
    details.update(depth_rank_best=best, depth_rank_best_frac=fracs[best])
    return bool(fracs[best] <= cfg.max_frac), details
