"""Visual pre- and post-conditions of a plan step, and the ground-truth (oracle) check.

Pre-condition: the observed structure is the rendered expected state: after ECC alignment, the IoU of the
warped rendered structure mask with the observed one (gripper and held brick left out) reaches ``pre_iou``.

Post-condition: after the skill, the observation matches the rendered assembled state. The after-render is
warped with the step's grounding warp (the camera and the structure did not move), then two IoUs must pass:
the whole structure (``post_iou``) and the added brick's region (``added_iou``: expected target pixels vs.
observed structure pixels that the structure did not cover before), which is what tells a brick placed one
stud off from a right one. The ranking check (``post_rank``) then compares the designed after-state with the
same after-state with the target moved one stud along x or y, two along x, or missing, all under the step's
warp and only near the target: the designed pose must fit about as well as the best of them (a brick one stud
off along y, the camera's depth direction, moves only 1-2 px in a 96-px image and passes the IoUs otherwise).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import cv2
import numpy as np

from brickcraft.bricks.model import Structure
from brickcraft.perception.alignment import AlignConfig, align_reference, warp_mask
from brickcraft.perception.depth_check import (DEPTH_MODES, DepthCheckConfig, added_height_check, dilate_mask,
                                               observed_height_m, rank_depth)
from brickcraft.perception.types import Condition, EntityMasks, Grounding, VisualReference, iou


RANK_SCORES = ("corr", "iou")


@dataclass
class VerifyConfig:
    """Thresholds of the visual checks.

    Attributes:
        pre_iou: pre-condition: aligned structure IoU at least this.
        post_iou: post-condition: whole-structure IoU at least this.
        added_iou: post-condition: added-brick region IoU at least this.
        cover_min: every expected brick (pre) / the target (post) must be covered by the observed structure
            to this fraction of its visible, unoccluded warped pixels.
        extra_max_frac: observed structure pixels farther than ``extra_margin_px`` from the expected structure
            may amount to at most this fraction of a typical brick's visible area.
        extra_margin_px: tolerance band around the expected structure for the "unexplained pixels" count.
        min_brick_px: bricks with fewer visible (unoccluded) pixels are not checked one by one.
        ignore_dilate_px: gripper / held-brick pixels (dilated by this) are left out of every IoU.
        before_margin_px: the "not covered before" region excludes this margin around the old structure.
        pre_iou_boundary: scale the pre-condition's IoU threshold to the structure's pixel size: the threshold
            is ``min(pre_iou, 1 - pre_iou_boundary * boundary_px / area_px)`` of the warped expected
            structure (a one-pixel misfit costs about boundary/area of IoU, ~0.4 for one brick at 96 px,
            ~0.2 for a castle); 0 = a fixed ``pre_iou``.
        pre_iou_floor: the scaled threshold never goes below this.
        post_rank: post-condition: also require that the designed pose fits the observation near the target at
            least as well as each rendered misplacement (``VisualReference.alt_after`` and the target missing)
            minus ``post_rank_margin``, all under the step's warp (:func:`rank_placement`); False = the IoU checks
            alone (the rule before; 16.2 % false accepts on the randomized steps of docs/pixels.md).
        post_rank_margin: how much better (score in the window) a misplacement must fit to reject the step.
        post_rank_window_px: the window: the union of every candidate's warped target mask, dilated by this.
        post_rank_score: ``corr`` (normalized cross-correlation of the Gaussian-blurred masks, sigma
            ``post_rank_blur_px``; less sensitive to single-pixel segmentation noise) or ``iou`` (binary IoU).
        post_rank_blur_px: the blur of ``corr``.
        post_depth: where the post-condition uses the observed depth (needs it): ``off``; ``fallback``
            (default): where the silhouette cannot see the added brick (its pixels outside the before-structure
            are under ``depth_fallback_frac`` of its visible pixels: a brick stacked where the structure already
            covered the image), the added-brick IoU and its coverage give way to
            :func:`~brickcraft.perception.depth_check.added_height_check` (a surface at the target's top height
            where the after-render has one), and the silhouette ranking leaves out the missing-target candidate
            (it judges the one-stud misplacements only).
        depth_fallback_frac: see ``post_depth``.
        depth_min_frac: the depth check accepts when at least this fraction of the top surface the after-render
            adds is observed.
        depth_overturn_max_frac: the depth ranking overturns the silhouette's "y±1 fits better" only when at most
            this fraction of the pixels where their depths differ is nearer the y±1 render (a clearer verdict than
            its veto, which needs more than the depth ranking's ``max_frac``, 0.5); 0.5 = any depth verdict
            for the design overturns.
    """

    pre_iou: float = 0.75
    post_iou: float = 0.75
    added_iou: float = 0.7
    cover_min: float = 0.6
    extra_max_frac: float = 0.5
    extra_margin_px: int = 2
    min_brick_px: int = 8
    ignore_dilate_px: int = 2
    before_margin_px: int = 1
    pre_iou_boundary: float = 1.0
    pre_iou_floor: float = 0.55
    post_rank: bool = True
    post_rank_margin: float = 0.02
    post_rank_window_px: int = 2
    post_rank_score: str = "corr"
    post_rank_blur_px: float = 1.0
    post_depth: str = "fallback"
    depth_fallback_frac: float = 0.5
    depth_min_frac: float = 0.5
    depth_overturn_max_frac: float = 0.5

    def __post_init__(self) -> None:
        if not 0.0 <= self.depth_overturn_max_frac <= 1.0:
            raise ValueError(f"verification: depth_overturn_max_frac must be in [0, 1], got "
                             f"{self.depth_overturn_max_frac}")
        if self.post_rank_score not in RANK_SCORES:
            raise ValueError(f"verification: post_rank_score must be one of {', '.join(RANK_SCORES)}, got "
                             f"{self.post_rank_score!r}")
        if self.post_depth not in DEPTH_MODES:
            raise ValueError(f"verification: post_depth must be one of {', '.join(DEPTH_MODES)}, got "
                             f"{self.post_depth!r}")


def _coverage(expected: np.ndarray, observed: np.ndarray, valid: np.ndarray, min_px: int) -> float | None:
    e = expected & valid
    n = int(np.count_nonzero(e))
    if n < min_px:
        return None
    return float(np.count_nonzero(e & observed)) / n


def pre_iou_threshold(expected: np.ndarray, cfg: VerifyConfig) -> float:
    """The pre-condition's IoU threshold for the warped expected structure ``expected`` (bool[H,W])."""
    area = int(expected.sum())
    if cfg.pre_iou_boundary <= 0 or area == 0:
        return cfg.pre_iou
    inner = cv2.erode(expected.astype(np.uint8), np.ones((3, 3), np.uint8), borderValue=0) > 0
    boundary = area - int(inner.sum())
    return float(max(cfg.pre_iou_floor, min(cfg.pre_iou, 1.0 - cfg.pre_iou_boundary * boundary / area)))


def _brick_px(ref: VisualReference) -> float:
    sizes = [int(np.count_nonzero(m)) for m in ref.brick_masks.values() if m.any()]
    if sizes:
        return float(np.median(sizes))
    return float(max(1, np.count_nonzero(ref.mask_str)))


def _extra_px(expected: np.ndarray, observed: np.ndarray, valid: np.ndarray, margin: int) -> int:
    return int(np.count_nonzero(observed & valid & ~dilate_mask(expected, margin)))


def check_precondition(ref: VisualReference, observed: EntityMasks, grounding: Grounding | None = None,
                       cfg: VerifyConfig | None = None, align_cfg: AlignConfig | None = None
                       ) -> tuple[Condition, Grounding]:
    """Is the observed structure the expected one? Returns the condition and the grounding it used.

    Checks: ECC grounding succeeded; aligned structure IoU >= ``pre_iou``; every expected brick (visible and
    unoccluded) is covered >= ``cover_min``; unexplained observed structure pixels <= ``extra_max_frac`` brick.
    """
    cfg = cfg or VerifyConfig()
    if grounding is None:
        grounding = align_reference(ref.mask_str, ref.mask_ref, observed.structure,
                                    ignore=observed.gripper | observed.target, cfg=align_cfg)
    details: dict = {"iou_structure": grounding.score}
    if not grounding.ok:
        return Condition(False, grounding.score, f"not grounded: {grounding.reason}", details), grounding
    shape = observed.shape
    valid = ~dilate_mask(observed.gripper | observed.target, cfg.ignore_dilate_px)
    covers = {}
    for bid, m in ref.brick_masks.items():
        c = _coverage(warp_mask(m, grounding.warp, shape), observed.structure, valid, cfg.min_brick_px)
        if c is not None:
            covers[bid] = c
    exp_str = grounding.mask_str if grounding.mask_str is not None else warp_mask(ref.mask_str, grounding.warp,
                                                                                  shape)
    extra = _extra_px(exp_str, observed.structure, valid, cfg.extra_margin_px)
    extra_max = cfg.extra_max_frac * _brick_px(ref)
    min_cover = min(covers.values()) if covers else 1.0
    thr = pre_iou_threshold(exp_str, cfg)
    details.update(min_brick_cover=min_cover, extra_px=extra, extra_max_px=extra_max, pre_iou=thr)
    reasons = []
    if grounding.score < thr:
        reasons.append(f"structure IoU {grounding.score:.2f} < {thr:.2f}")
    if min_cover < cfg.cover_min:
        worst = min(covers, key=covers.get)
        reasons.append(f"brick {worst} covered {min_cover:.2f} < {cfg.cover_min:.2f}")
    if extra > extra_max:
        reasons.append(f"{extra} unexpected structure px > {extra_max:.0f}")
    return Condition(not reasons, float(min(grounding.score, min_cover)), "; ".join(reasons), details), grounding


def rank_placement(ref: VisualReference, observed: EntityMasks, warp: np.ndarray,
                   cfg: VerifyConfig | None = None, skip: tuple[str, ...] = ()) -> tuple[bool, dict]:
    """Does the designed after-state explain the observation near the target about as well as any misplacement?

    Every candidate (the designed after-state, each ``ref.alt_after`` misplacement, and the before-state =
    target missing) is warped with ``warp`` (the step's grounding); its score compares its structure mask with
    the observed structure inside a window (the union of all candidates' warped target masks, dilated by
    ``post_rank_window_px``), gripper and held-brick pixels left out: ``corr`` = normalized cross-correlation of
    the blurred masks, ``iou`` = IoU. Accept when the designed score is at least the best other score minus
    ``post_rank_margin``. Without rendered alternatives it accepts (``details`` say so). ``skip``: candidates
    left out (``missing`` where the silhouette cannot see the added brick). Returns (ok, details) with the
    scores and the best alternative.
    """
    cfg = cfg or VerifyConfig()
    if not getattr(ref, "alt_after", None):  # also a VisualReference pickled before alt_after existed
        return True, {"rank": "no alternatives rendered"}
    shape = observed.shape
    cands = {"designed": (ref.mask_str_after, ref.mask_tgt_after), **ref.alt_after}
    win = np.zeros(shape, dtype=bool)
    for _, mt in cands.values():
        win |= warp_mask(mt, warp, shape)
    win = dilate_mask(win, cfg.post_rank_window_px)
    cands["missing"] = (ref.mask_str, None)
    for k in skip:
        cands.pop(k, None)
    valid = ~dilate_mask(observed.gripper | observed.target, cfg.ignore_dilate_px)
    if cfg.post_rank_score == "iou":
        obs = observed.structure & win
        scores = {k: iou(warp_mask(ms, warp, shape) & win, obs, valid) for k, (ms, _) in cands.items()}
    else:
        sel = win & valid
        sig = float(cfg.post_rank_blur_px)

        def soft(m: np.ndarray, w: np.ndarray | None) -> np.ndarray:
            f = m.astype(np.float32)
            if w is not None:
                f = cv2.warpAffine(f, np.asarray(w, dtype=np.float32), (shape[1], shape[0]), flags=cv2.INTER_LINEAR)
            return cv2.GaussianBlur(f, (0, 0), sig) if sig > 0 else f

        o = soft(observed.structure, None)[sel]
        o = o - o.mean() if o.size else o
        scores = {}
        for k, (ms, _) in cands.items():
            e = soft(ms, warp)[sel]
            e = e - e.mean() if e.size else e
            den = float(np.sqrt((e * e).sum() * (o * o).sum()))
            scores[k] = float((e * o).sum() / den) if den > 1e-9 else 0.0
    des = scores.pop("designed")
    best = max(scores, key=scores.get)
    ok = des >= scores[best] - cfg.post_rank_margin
    return bool(ok), {"rank_designed": des, "rank_best": best, "rank_best_score": scores[best],
                      "rank_scores": scores}


#: the misplacements the depth ranking judges: one stud along y, the camera's depth direction, where the
#: silhouette moves by 1-2 px only
DEPTH_RANKED = ("y+1", "y-1")


def rank_with_depth(ref: VisualReference, observed: EntityMasks, warp: np.ndarray, cfg: VerifyConfig,
                    skip: tuple[str, ...] = (), depth_m: np.ndarray | None = None,
                    depth_warp: np.ndarray | None = None) -> tuple[bool, dict, str]:
    """The ranking check (:func:`rank_placement`), with the observed depth judging the misplacements along y
    (:func:`~brickcraft.perception.depth_check.rank_depth`) when given: depth overturns the silhouette's "y±1
    fits better" when it finds the designed pose nearer, and rejects a step the silhouette accepted when a y±1
    render explains the depth better (not with ``cfg.post_depth: off``). Returns (ok, details, reason)."""
    r_ok, r_det = rank_placement(ref, observed, warp, cfg, skip=skip)
    reason = "" if r_ok else (f"{r_det['rank_best']} fits better ({r_det['rank_best_score']:.2f} > designed "
                              f"{r_det['rank_designed']:.2f} + {cfg.post_rank_margin:.2f})")
    if depth_m is None or cfg.post_depth == "off" or ref.depth_after is None:
        return r_ok, r_det, reason
    d_ok, d_det = rank_depth(ref, observed, depth_m, warp if depth_warp is None else depth_warp, DEPTH_RANKED)
    r_det.update(d_det)
    if not r_ok and r_det.get("rank_best") in DEPTH_RANKED and d_ok is True:
        if d_det["depth_rank_best_frac"] > cfg.depth_overturn_max_frac:  # too weak a split to overturn
            r_det["rank_overturn_refused"] = True
            return r_ok, r_det, reason
        r_det["rank_overturned_by_depth"] = True
        return True, r_det, ""
    if r_ok and d_ok is False:
        return False, r_det, (f"depth: {d_det['depth_rank_best']} explains {d_det['depth_rank_best_frac']:.0%} of "
                              f"the pixels where its depth differs from the design's")
    return r_ok, r_det, reason


def check_postcondition(ref: VisualReference, observed: EntityMasks, grounding: Grounding,
                        cfg: VerifyConfig | None = None, rank: bool | None = None,
                        depth_m: np.ndarray | None = None, rank_warp: np.ndarray | None = None) -> Condition:
    """Does the observation after the skill match the rendered assembled state?

    Checks: whole-structure IoU >= ``post_iou``; added-region IoU >= ``added_iou``; target coverage >=
    ``cover_min``; unexplained observed structure pixels <= ``extra_max_frac`` of a brick; with ``post_rank``,
    the designed pose fits at least as well as every rendered misplacement (:func:`rank_placement`, with this
    grounding's warp). With ``cfg.post_depth: fallback`` and ``height_m``, a step these reject only by the
    added brick's IoU, coverage or ranking while the silhouette cannot see that brick (``depth_fallback_frac``)
    is judged again: :func:`~brickcraft.perception.depth_check.added_height_check` and the ranking without the
    missing candidate.

    Args:
        ref: the step's reference (needs ``mask_str_after`` and ``mask_tgt_after``).
        observed: masks segmented from the image after the skill.
        grounding: the step's grounding (its warp maps rendered to observed pixels).
        cfg: thresholds.
        rank: run the ranking check (None: ``cfg.post_rank``).
        depth_m: float32[H,W] the observed workspace depth (m along the view axis) for ``cfg.post_depth``;
            None: the silhouette alone.
        rank_warp: the warp of the depth checks (default: ``grounding``'s; the caller passes the step's warp
            when ``grounding`` is a fresh alignment of the after-state).
    """
    cfg = cfg or VerifyConfig()
    if ref.mask_str_after is None or ref.mask_tgt_after is None:
        raise ValueError("check_postcondition: the VisualReference has no after-render (render with after=...)")
    shape = observed.shape
    w = grounding.warp
    exp_after = warp_mask(ref.mask_str_after, w, shape)
    exp_before = warp_mask(ref.mask_str, w, shape)
    exp_tgt = warp_mask(ref.mask_tgt_after, w, shape)
    valid = ~dilate_mask(observed.gripper | observed.target, cfg.ignore_dilate_px)
    s_all = iou(exp_after, observed.structure, valid)
    new_region = ~dilate_mask(exp_before, cfg.before_margin_px)
    s_add = iou(exp_tgt & new_region, observed.structure & new_region, valid)
    cov = _coverage(exp_tgt, observed.structure, valid, cfg.min_brick_px)
    extra = _extra_px(exp_after, observed.structure, valid, cfg.extra_margin_px)
    extra_max = cfg.extra_max_frac * _brick_px(ref)
    n_tgt = int(np.count_nonzero(exp_tgt & valid))
    n_new = int(np.count_nonzero(exp_tgt & new_region & valid))
    depth = depth_m is not None and cfg.post_depth != "off" and ref.height_after is not None
    dw = w if rank_warp is None else rank_warp
    blind = depth and n_new < cfg.depth_fallback_frac * max(1, n_tgt)
    details = {"iou_structure": s_all, "iou_added": s_add, "target_cover": cov, "extra_px": extra,
               "extra_max_px": extra_max, "grounded": bool(grounding.ok), "target_px": n_tgt, "added_px": n_new,
               "silhouette_blind": bool(blind)}
    do_rank = cfg.post_rank if rank is None else rank
    reasons = []
    if s_all < cfg.post_iou:
        reasons.append(f"structure IoU {s_all:.2f} < {cfg.post_iou:.2f}")
    if s_add < cfg.added_iou:
        reasons.append(f"added-brick IoU {s_add:.2f} < {cfg.added_iou:.2f}")
    if cov is not None and cov < cfg.cover_min:
        reasons.append(f"target covered {cov:.2f} < {cfg.cover_min:.2f}")
    if extra > extra_max:
        reasons.append(f"{extra} unexpected structure px > {extra_max:.0f}")
    gross = s_all < cfg.post_iou or extra > extra_max  # the structure as a whole is wrong: depth cannot excuse it
    if do_rank and not reasons:
        r_ok, r_det, r_reason = rank_with_depth(ref, observed, w, cfg, depth_m=depth_m, depth_warp=dw)
        details.update(r_det)
        if not r_ok:
            reasons.append(r_reason)
    if reasons and blind and not gross:
        # The silhouette rejected a brick it cannot see; depth decides whether the brick is there at all, and the
        # silhouette ranking without the missing candidate still judges a brick moved by a stud (it sticks out).
        # So the presence check only overturns rejections the silhouette could not make (the ranking along y by
        # depth, in rank_with_depth, can also reject).
        d_ok, d_det = added_height_check(ref, observed, observed_height_m(depth_m), dw,
                                         DepthCheckConfig(min_frac=cfg.depth_min_frac))
        details.update(d_det)
        again = []
        if d_ok is False:
            again.append(f"depth: {d_det['depth_added_frac']:.0%} of the target's top surface seen "
                         f"(< {cfg.depth_min_frac:.0%})")
        elif d_ok is None:
            again.append(f"depth gives no verdict ({d_det.get('depth', '')})")
        if do_rank and not again:
            r_ok, r_det, r_reason = rank_with_depth(ref, observed, w, cfg, skip=("missing",), depth_m=depth_m,
                                                    depth_warp=dw)
            details.update({f"blind_{k}": v for k, v in r_det.items()})
            if not r_ok:
                again.append(r_reason)
        details["silhouette_reason"] = "; ".join(reasons)
        reasons = [f"silhouette: {'; '.join(reasons)}; depth rule: {'; '.join(again)}"] if again else []
    ok = not reasons
    if not grounding.ok:  # the fallback warp was used; the IoUs still decide, the reason says so
        reasons.append(f"step was not grounded ({grounding.reason})")
    return Condition(ok, float(min(s_all, s_add)), "; ".join(reasons), details)


def _same_pose(bt_len: int, bt_wid: int, a: tuple, b: tuple) -> bool:
    (pa, ra), (pb, rb) = a, b
    if tuple(pa) != tuple(pb):
        return False
    if bt_len == bt_wid:
        return True
    return (int(ra) - int(rb)) % 2 == 0


def check_oracle(engaged: Mapping[str, tuple], expected: Structure) -> Condition:
    """Ground truth: every brick of ``expected`` is engaged at its grid pose, and nothing else is.

    Args:
        engaged: brick id -> (design-frame grid pos, rot) of the bricks locked to the baseplate (the world's
            ``engaged()``).
        expected: the structure that should stand.
    """
    wrong, missing = [], []
    for b in expected:
        got = engaged.get(b.id)
        if got is None:
            missing.append(b.id)
        elif not _same_pose(b.type.length, b.type.width, got, (b.pos, b.rot)):
            wrong.append(b.id)
    extra = sorted(set(engaged) - set(expected.ids))
    n = max(1, len(expected))
    score = 1.0 - (len(wrong) + len(missing)) / n
    reasons = []
    if missing:
        reasons.append(f"missing {', '.join(missing)}")
    if wrong:
        reasons.append(f"misplaced {', '.join(wrong)}")
    if extra:
        reasons.append(f"unexpected {', '.join(extra)}")
    return Condition(not reasons, float(score), "; ".join(reasons),
                     {"missing": missing, "misplaced": wrong, "extra": extra})


@dataclass
class OracleVerifyOptions:
    """``verification=oracle``: ``mode``: ``pre`` (compare with the step's ``before``) or ``post`` (``after``)."""

    mode: str = "post"
