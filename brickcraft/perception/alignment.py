"""ECC alignment of the rendered expected structure onto the observed one.

The rendered masks come from the nominal workspace camera with the structure at its nominal place; the
observation differs by the structure's placement on the baseplate and the camera's jitter. An affine warp
``W`` (float32[2,3], rendered pixel -> observed pixel) absorbs both to first order:

1. initial guess: translation between the mask centroids (or phase correlation of the blurred masks);
2. ECC (``cv2.findTransformECCWithMask``, affine) on Gaussian-blurred float32 masks, coarse to fine over an
   image pyramid, with the gripper and held-brick pixels of the observation masked out;
3. the rendered reference mask warped with ``W`` into the observation -> ``M_ref``.

Non-convergence (cv2.error), empty masks, non-overlapping masks, a degenerate warp or a low final IoU all give
``Grounding(ok=False, reason=...)`` with the centroid-translation fallback warp; nothing here raises on bad
input masks.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import cv2
import numpy as np

from brickcraft.perception.types import Grounding, iou


@dataclass
class AlignConfig:
    """ECC alignment settings.

    Attributes:
        motion: ``affine`` (default), ``euclidean`` or ``translation``.
        init: ``centroid``, ``phase`` or ``identity`` initial guess.
        levels: pyramid levels (1 = full resolution only).
        blur_sigma_px: Gaussian blur of the float masks at full resolution, in pixels.
        max_iters: ECC iterations per level.
        eps: ECC convergence threshold on the correlation increment.
        gauss_filt_size: ECC's own gradient smoothing kernel (odd).
        ignore_dilate_px: dilation of the gripper / held-brick mask before masking it out.
        min_iou: grounded only when the warped structure IoU reaches this.
        max_scale_dev: grounded only when both singular values of the linear part lie within 1 +- this.
        min_mask_px: a mask with fewer pixels counts as empty.
        clean_min_frac: observed-structure blobs smaller than this fraction of the largest one are dropped
            before aligning (stray segmentation specks, loose bricks); 0 keeps everything.
        fallback_motions: when the warp fails the sanity checks, retry with these simpler motions in order.
        prune_blobs: when the alignment fails (low IoU or a bad warp) and the observed structure has several
            blobs, retry without one blob at a time, up to this many blobs, keeping a removal only when it
            raises the aligned IoU (a distractor or a stretch of table labelled structure, away from the
            structure, drags ECC off; a true part of the structure, removed, can only lower the IoU); 0 = off.
    """

    motion: str = "affine"
    init: str = "centroid"
    levels: int = 3
    blur_sigma_px: float = 2.0
    max_iters: int = 60
    eps: float = 1e-5
    gauss_filt_size: int = 5
    ignore_dilate_px: int = 2
    min_iou: float = 0.6
    max_scale_dev: float = 0.15
    min_mask_px: int = 4
    clean_min_frac: float = 0.2
    fallback_motions: tuple[str, ...] = ("euclidean", "translation")
    prune_blobs: int = 2


_MOTIONS = {"affine": cv2.MOTION_AFFINE, "euclidean": cv2.MOTION_EUCLIDEAN, "translation": cv2.MOTION_TRANSLATION}


def identity_warp() -> np.ndarray:
    """float32[2,3] identity affine map."""
    return np.array([[1, 0, 0], [0, 1, 0]], dtype=np.float32)


def _centroid(mask: np.ndarray) -> np.ndarray | None:
    ys, xs = np.nonzero(mask)
    if xs.size == 0:
        return None
    return np.array([xs.mean(), ys.mean()], dtype=np.float64)


def warp_mask(mask: np.ndarray, warp: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """Warp a bool mask from the rendered frame into the observed frame (``shape`` = (H, W)) with ``warp``."""
    out = cv2.warpAffine(mask.astype(np.float32), np.asarray(warp, dtype=np.float32), (shape[1], shape[0]),
                         flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0.0)
    return out >= 0.5


def _blurred(mask: np.ndarray, sigma: float) -> np.ndarray:
    f = mask.astype(np.float32)
    if sigma > 0:
        f = cv2.GaussianBlur(f, (0, 0), sigmaX=sigma, sigmaY=sigma, borderType=cv2.BORDER_CONSTANT)
    return f


def _initial_warp(rendered: np.ndarray, observed: np.ndarray, valid: np.ndarray, how: str,
                  sigma: float) -> np.ndarray:
    w = identity_warp()
    if how == "identity":
        return w
    if how == "centroid":
        # The rendered centroid is taken over the pixels the observation could show (not occluded by the arm),
        # assuming the masks already roughly overlap; if not, over the whole mask.
        c_r = _centroid(rendered)
        c_o = _centroid(observed & valid)
        if c_r is None or c_o is None:
            return w
        w[:, 2] = (c_o - c_r).astype(np.float32)
        return w
    if how == "phase":
        a = _blurred(rendered, sigma)
        b = _blurred(observed & valid, sigma)
        (dx, dy), _ = cv2.phaseCorrelate(a, b)
        w[:, 2] = (dx, dy)
        return w
    raise ValueError(f"alignment: unknown init {how!r}; known: centroid, phase, identity")


def clean_mask(mask: np.ndarray, min_frac: float) -> np.ndarray:
    """Drop connected blobs smaller than ``min_frac`` of the largest one."""
    if min_frac <= 0 or not mask.any():
        return mask
    n, lab, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 2:
        return mask
    area = stats[1:, cv2.CC_STAT_AREA]
    keep = np.zeros(n, dtype=bool)
    keep[1:] = area >= min_frac * area.max()
    return keep[lab]


def _warp_ok(warp: np.ndarray, max_dev: float) -> tuple[bool, str]:
    if not np.all(np.isfinite(warp)):
        return False, "warp has non-finite entries"
    s = np.linalg.svd(warp[:, :2].astype(np.float64), compute_uv=False)
    if s.min() < 1.0 - max_dev or s.max() > 1.0 + max_dev:
        return False, f"warp scale out of range (singular values {s[0]:.2f}, {s[1]:.2f})"
    if np.linalg.det(warp[:, :2]) <= 0:
        return False, "warp flips the image"
    return True, ""


def ecc_coarse_to_fine(template: np.ndarray, image: np.ndarray, valid: np.ndarray, warp0: np.ndarray,
                       cfg: AlignConfig) -> tuple[np.ndarray, float]:
    """Run ECC over a pyramid; raises cv2.error when ECC does not converge.

    Args:
        template: bool[H,W] rendered structure mask (ECC's template).
        image: bool[H,W] observed structure mask (ECC's input).
        valid: bool[H,W] observed pixels allowed to take part (not gripper / held brick).
        warp0: float32[2,3] initial warp at full resolution (rendered -> observed).
        cfg: settings.

    Returns:
        (warp float32[2,3] at full resolution, final correlation coefficient).
    """
    motion = _MOTIONS.get(cfg.motion)
    if motion is None:
        raise ValueError(f"alignment: unknown motion {cfg.motion!r}; known: {', '.join(_MOTIONS)}")
    levels = max(1, int(cfg.levels))
    h, w = template.shape
    # Never go below ~16 px on the short side.
    while levels > 1 and min(h, w) / 2 ** (levels - 1) < 16:
        levels -= 1
    tf = _blurred(template, cfg.blur_sigma_px)
    im = _blurred(image, cfg.blur_sigma_px)
    vm = valid.astype(np.uint8)
    pyr = [(tf, im, vm)]
    for _ in range(levels - 1):
        t, i, v = pyr[-1]
        pyr.append((cv2.pyrDown(t), cv2.pyrDown(i), cv2.resize(v, (i.shape[1] // 2 + i.shape[1] % 2,
                                                                   i.shape[0] // 2 + i.shape[0] % 2),
                                                               interpolation=cv2.INTER_NEAREST)))
    scale = 2.0 ** (levels - 1)
    warp = warp0.astype(np.float32).copy()
    warp[:, 2] /= scale
    criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, int(cfg.max_iters), float(cfg.eps))
    rho = 0.0
    for lvl in range(levels - 1, -1, -1):
        t, i, v = pyr[lvl]
        tmask = np.ones(t.shape, dtype=np.uint8)
        rho, warp = cv2.findTransformECCWithMask(t, i, tmask, v, warp, motion, criteria, int(cfg.gauss_filt_size))
        if lvl > 0:
            warp[:, 2] *= 2.0
    return warp.astype(np.float32), float(rho)


def align_reference(mask_str_rendered: np.ndarray, mask_ref_rendered: np.ndarray, mask_str_observed: np.ndarray,
                    ignore: np.ndarray | None = None, cfg: AlignConfig | None = None) -> Grounding:
    """Ground the rendered reference brick in the observation.

    Args:
        mask_str_rendered: bool[H,W] M*_str, the expected structure from the nominal camera.
        mask_ref_rendered: bool[H,W] M*_ref, the expected reference brick (may be empty: baseplate reference).
        mask_str_observed: bool[H,W] M_str segmented from the workspace image.
        ignore: bool[H,W] observed pixels to leave out (gripper and held brick), or None.
        cfg: settings (defaults if None).

    Returns:
        A Grounding; ``ok=False`` with a reason (and the centroid fallback warp) when alignment fails.
    """
    cfg = cfg or AlignConfig()
    o = clean_mask(np.asarray(mask_str_observed, dtype=bool), cfg.clean_min_frac)
    g = _align_once(mask_str_rendered, mask_ref_rendered, o, ignore, cfg)
    if not g.ok and cfg.prune_blobs > 0 and not g.reason.startswith("empty"):
        g = _prune_blobs(np.asarray(mask_str_rendered, dtype=bool), np.asarray(mask_ref_rendered, dtype=bool), o,
                         ignore, cfg, g)
    return g


def _align_once(mask_str_rendered: np.ndarray, mask_ref_rendered: np.ndarray, mask_str_observed: np.ndarray,
                ignore: np.ndarray | None, cfg: AlignConfig) -> Grounding:
    """One alignment (no blob pruning); the observed mask is cleaned again (a no-op on a cleaned mask)."""
    cfg = cfg or AlignConfig()
    r = np.asarray(mask_str_rendered, dtype=bool)
    o = np.asarray(mask_str_observed, dtype=bool)
    ref = np.asarray(mask_ref_rendered, dtype=bool)
    if r.shape != o.shape or ref.shape != r.shape:
        raise ValueError(f"alignment: mask shapes differ: rendered {r.shape}, reference {ref.shape}, "
                         f"observed {o.shape}")
    shape = o.shape
    o = clean_mask(o, cfg.clean_min_frac)
    if ignore is None:
        valid = np.ones(shape, dtype=bool)
    else:
        ign = np.asarray(ignore, dtype=bool)
        if cfg.ignore_dilate_px > 0 and ign.any():
            k = 2 * int(cfg.ignore_dilate_px) + 1
            ign = cv2.dilate(ign.astype(np.uint8), np.ones((k, k), np.uint8)) > 0
        valid = ~ign

    def result(warp: np.ndarray, ok: bool, reason: str) -> Grounding:
        ms = warp_mask(r, warp, shape)
        return Grounding(warp=warp.astype(np.float32), mask_ref=warp_mask(ref, warp, shape),
                         score=iou(ms, o, valid), ok=ok, reason=reason, mask_str=ms)

    n_r, n_o = int(np.count_nonzero(r)), int(np.count_nonzero(o & valid))
    if n_r < cfg.min_mask_px:
        return result(identity_warp(), False, f"empty rendered structure mask ({n_r} px)")
    if n_o < cfg.min_mask_px:
        return result(identity_warp(), False, f"empty observed structure mask ({n_o} visible px)")
    fallback = _initial_warp(r, o, valid, "centroid", cfg.blur_sigma_px)
    warp0 = _initial_warp(r, o, valid, cfg.init, cfg.blur_sigma_px)
    if not (warp_mask(r, warp0, shape) & o).any():
        # No overlap at the start: ECC has no gradient to follow.
        return result(fallback, False, f"rendered and observed structure masks do not overlap (init {cfg.init})")
    # Retries after a non-convergence: full resolution only, then a translation-only warm start.
    attempts = [cfg, replace(cfg, levels=1)]
    if cfg.motion != "translation":
        attempts.append("translation-first")
    warp, rho, errors = None, 0.0, []
    for att in attempts:
        try:
            if att == "translation-first":
                w_t, _ = ecc_coarse_to_fine(r, o, valid, warp0, replace(cfg, motion="translation", levels=1))
                warp, rho = ecc_coarse_to_fine(r, o, valid, w_t, replace(cfg, levels=1))
            else:
                warp, rho = ecc_coarse_to_fine(r, o, valid, warp0, att)
            break
        except cv2.error as exc:
            text = str(exc).strip()
            errors.append(f"cv2.error {getattr(exc, 'code', '?')}: {text.splitlines()[-1] if text else repr(exc)}")
    if warp is None:
        return result(fallback, False, f"ECC did not converge ({len(errors)} tries; last {errors[-1]})")
    good, why = _warp_ok(warp, cfg.max_scale_dev)
    for motion in cfg.fallback_motions if not good else ():
        try:
            w2, rho2 = ecc_coarse_to_fine(r, o, valid, warp0, replace(cfg, motion=motion))
        except cv2.error:
            continue
        if _warp_ok(w2, cfg.max_scale_dev)[0]:
            warp, rho, good = w2, rho2, True
            break
    if not good:
        g = result(fallback, False, why)
    else:
        g = result(warp, True, "")
        if g.score < cfg.min_iou:
            g.ok = False
            g.reason = f"aligned structure IoU {g.score:.2f} < {cfg.min_iou:.2f} (ECC rho {rho:.2f})"
    return g


def _prune_blobs(r: np.ndarray, ref: np.ndarray, o: np.ndarray, ignore: np.ndarray | None, cfg: AlignConfig,
                 g: Grounding) -> Grounding:
    """Retry a failed alignment without one observed blob at a time (``AlignConfig.prune_blobs``)."""
    best, mask, dropped = g, o, 0
    for _ in range(int(cfg.prune_blobs)):
        n, lab, _, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
        if n <= 2:
            break
        cand = None
        for k in range(1, n):
            m_k = mask & (lab != k)
            g_k = _align_once(r, ref, m_k, ignore, cfg)
            if g_k.reason.startswith("empty"):
                continue
            if cand is None or g_k.score > cand[0].score:
                cand = (g_k, m_k)
        if cand is None or cand[0].score <= best.score:
            break
        best, mask = cand
        dropped += 1
        if best.ok:
            break
    if best is not g and not best.ok:
        best.reason = f"{best.reason} (after ignoring {dropped} observed blob(s); before: {g.reason})"
    return best
