"""Measurements of the perception stages against simulator ground truth (numbers for docs/perception.md).

    python -m brickcraft.perception.evaluate segmentation --segmenter unet --n 200
    python -m brickcraft.perception.evaluate alignment --segmenter unet --n 200
    python -m brickcraft.perception.evaluate verification --segmenter unet --n 200

Every trial is a randomized scene of the simulated world (:mod:`brickcraft.perception.scenes`): a partial
paper design at a random placement on the baseplate (x offset 3..9, y 9..13 studs; nominal 6, 11), a workspace
camera jittered by up to 5 mm and 2 degrees, randomized light, the hand away / near / holding the next brick.
Held-out seeds: the U-Net was trained on seed 0 and validated on seed 1000003; these default to seed 7.
"""

from __future__ import annotations

import argparse
import json
import re
from dataclasses import dataclass
from typing import Any, Callable, Iterator

import numpy as np

from brickcraft.atomic import atomic_write_text
from brickcraft.bricks.model import Brick
from brickcraft.perception.alignment import AlignConfig, align_reference, clean_mask
from brickcraft.perception.render import ReferenceRenderer
from brickcraft.perception.scenes import Scene, SceneConfig, SceneGenerator, random_structure
from brickcraft.perception.segmentation import ColorSegmenter, fill_structure_holes, per_class_iou
from brickcraft.perception.types import EntityMasks, iou
from brickcraft.perception.verification import VerifyConfig, check_postcondition, check_precondition
from brickcraft.paths import resolve_weights
from brickcraft.sim.camera import nominal_workspace_camera


def make_segmenter(name: str, checkpoint: str | None = None) -> Callable[[Scene], EntityMasks]:
    """A scene -> masks function: ``oracle`` (labels), ``color`` or ``unet``."""
    if name == "oracle":
        return lambda sc: EntityMasks.from_labels(sc.labels)
    if name == "color":
        seg = ColorSegmenter()
        return lambda sc: seg(sc.rgb)
    if name == "unet":
        from brickcraft.perception.unet import UNetSegmenter

        u = UNetSegmenter(checkpoint)
        return lambda sc: u(sc.rgb)
    raise ValueError(f"unknown segmenter {name!r} (oracle, color, unet)")


def _summary(values: list[float]) -> dict:
    a = np.asarray(values, dtype=float)
    a = a[np.isfinite(a)]
    if a.size == 0:
        return {"n": 0}
    return {"n": int(a.size), "median": float(np.median(a)), "mean": float(a.mean()),
            "p10": float(np.percentile(a, 10)), "p90": float(np.percentile(a, 90))}


def eval_segmentation(segmenter: str, n: int = 200, seed: int = 7, scene_cfg: SceneConfig | None = None,
                      checkpoint: str | None = None) -> dict:
    """Per-class IoU on ``n`` held-out randomized scenes: pooled over all pixels and per-image statistics."""
    seg = make_segmenter(segmenter, checkpoint)
    inter = {k: 0 for k in ("structure", "gripper", "target")}
    union = dict(inter)
    per = {k: [] for k in inter}
    rng = np.random.default_rng(seed)
    with SceneGenerator(scene_cfg) as gen:
        for _ in range(n):
            sc = gen.sample(rng)
            m = seg(sc)
            for k, lab in (("structure", 1), ("gripper", 2), ("target", 3)):
                gt, pm = sc.labels == lab, getattr(m, k)
                inter[k] += int(np.count_nonzero(gt & pm))
                union[k] += int(np.count_nonzero(gt | pm))
            for k, v in per_class_iou(m, sc.labels).items():
                per[k].append(v)
    return {"segmenter": segmenter, "n": n, "seed": seed,
            "iou_pooled": {k: inter[k] / union[k] if union[k] else float("nan") for k in inter},
            "iou_per_image": {k: _summary(v) for k, v in per.items()}}


def eval_alignment(segmenter: str, n: int = 200, seed: int = 7, cfg: AlignConfig | None = None,
                   hand: str | None = None, scene_cfg: SceneConfig | None = None, checkpoint: str | None = None,
                   fill_holes_px: int = 0) -> dict:
    """IoU(M_ref, true visible reference mask) and the grounded fraction over ``n`` randomized placements.

    M_ref is the rendered reference warped by the ECC grounding, minus the segmented gripper / held-brick
    pixels (``iou_ref``); ``iou_ref_clipped`` also intersects it with the segmented structure, as the trackers
    do every frame (``clip_ref_to_structure``). The truth is the reference brick's pixels in the segmentation
    buffer. The reference is a random
    brick of the partial structure. ``checkpoint`` / ``fill_holes_px``: as :func:`eval_verification`.
    """
    seg0 = make_segmenter(segmenter, checkpoint)

    def seg(sc: Scene) -> EntityMasks:
        return fill_structure_holes(seg0(sc), fill_holes_px)

    rng = np.random.default_rng(seed)
    ious, ious_clip, ok, reasons = [], [], [], {}
    with SceneGenerator(scene_cfg) as gen, ReferenceRenderer() as rr:
        for _ in range(n):
            st, nxt = random_structure(rng, gen.cfg)
            sc = gen.sample(rng, structure=st, target=nxt, hand=hand)
            ref = st.bricks[int(rng.integers(len(st)))]
            vr = rr.render_step(st, ref.id)
            m = seg(sc)
            occ = m.gripper | m.target
            g = align_reference(vr.mask_str, vr.mask_ref, m.structure, ignore=occ, cfg=cfg)
            truth = sc.seg == sc.body_of[ref.id]
            ious.append(iou(g.mask_ref & ~occ, truth))
            ious_clip.append(iou(g.mask_ref & ~occ & clean_mask(m.structure, cfg.clean_min_frac if cfg else 0.2),
                                 truth))
            ok.append(g.ok)
            if not g.ok:
                key = re.sub(r"\d+(\.\d+)?", "#", g.reason.split(" (")[0].split(":")[0])
                reasons[key] = reasons.get(key, 0) + 1
    return {"segmenter": segmenter, "n": n, "seed": seed, "hand": hand or "random",
            "iou_ref": _summary(ious), "iou_ref_clipped": _summary(ious_clip), "grounded_frac": float(np.mean(ok)), "failures": reasons}


def wrong_variant(rng: np.random.Generator, tgt: Brick) -> tuple[Brick | None, str]:
    """A wrong placement of ``tgt`` for the post-condition's false-accept measurement: (brick, kind)."""
    k = int(rng.integers(5))
    x, y, z = tgt.pos
    if k == 0:
        return tgt.moved((x + 1, y, z)), "x+1"
    if k == 1:
        return tgt.moved((x - 1, y, z)), "x-1"
    if k == 2:
        return tgt.moved((x + int(rng.choice([-2, 2])), y, z)), "x+-2"
    if k == 3:
        return tgt.moved((x, y + int(rng.choice([-1, 1])), z)), "y+-1"
    return None, "missing"



@dataclass
class VerificationCase:
    """One randomized step for measuring the visual pre- and post-conditions.

    Attributes:
        reference: the step's rendered expected state.
        before: the scene before the skill (expected: the pre-condition accepts).
        before_wrong: the same with one random brick removed (expected: reject); None for one-brick structures.
        after: the scene after the skill: the target where the plan says (``right``) or a wrong variant.
        right: whether ``after`` shows the designed placement.
        kind: ``right`` or the wrong variant's name (``x+1``, ``missing``, ...).
    """

    reference: Any
    before: Scene
    before_wrong: Scene | None
    after: Scene
    right: bool
    kind: str


def verification_cases(rng: np.random.Generator, gen: SceneGenerator, rr: ReferenceRenderer,
                       n: int) -> Iterator[VerificationCase]:
    """``n`` randomized steps drawn from ``rng`` in one fixed order (every measurement of the checks uses this,
    so the same seed gives the same scenes): structure and target, placement offset, jittered camera, hand
    before, the scene before, the brick-removed scene, right or a wrong variant, hand after, the scene after."""
    for _ in range(n):
        st, tgt = random_structure(rng, gen.cfg)
        after = st.with_brick(tgt)
        vr = rr.render_step(st, st.bricks[-1].id, after, tgt.id)
        off = (int(rng.integers(gen.cfg.offset_x[0], gen.cfg.offset_x[1] + 1)),
               int(rng.integers(gen.cfg.offset_y[0], gen.cfg.offset_y[1] + 1)))
        cam = nominal_workspace_camera(gen.cfg.width, gen.cfg.height).jittered(rng, gen.cfg.cam_pos_mm,
                                                                             gen.cfg.cam_ang_deg)
        hand_pre = str(rng.choice(["away", "empty", "held"]))
        sc0 = gen.sample(rng, structure=st, target=tgt, offset_studs=off, camera=cam, hand=hand_pre)
        scw = None
        if len(st) >= 2:
            drop = st.bricks[int(rng.integers(len(st)))].id
            scw = gen.sample(rng, structure=st.without(drop), target=tgt, offset_studs=off, camera=cam, hand=hand_pre)
        right = bool(rng.random() < 0.5)
        if right:
            placed, kind = after, "right"
        else:
            wb, kind = wrong_variant(rng, tgt)
            placed = st if wb is None else st.with_brick(wb)
        sc1 = gen.sample(rng, structure=placed, target=None, offset_studs=off, camera=cam,
                         hand=str(rng.choice(["away", "empty"])))
        yield VerificationCase(vr, sc0, scw, sc1, right, kind)

def eval_verification(segmenter: str, n: int = 200, seed: int = 7, cfg: VerifyConfig | None = None,
                      scene_cfg: SceneConfig | None = None, checkpoint: str | None = None,
                      fill_holes_px: int = 0) -> dict:
    """False-accept / false-reject rates of the visual post-condition (and pre-condition) over ``n`` steps.

    Each step: ground on the observed structure before the step (hand near or away), then observe the state
    after the skill: half of the steps the target sits where the plan says, the other half it is one or two
    studs off along x, one off along y, or missing. The hand hovers near or is away in the after-image.
    Pre-condition: the before-image of every step (expected: accept) and, for structures of two or more bricks,
    the before-image with one random brick removed (expected: reject). ``checkpoint``: U-Net weights;
    ``fill_holes_px``: :func:`fill_structure_holes` on every segmentation (as the pipeline's ``unet`` option).
    """
    seg0 = make_segmenter(segmenter, checkpoint)

    def seg(sc: Scene) -> EntityMasks:
        return fill_structure_holes(seg0(sc), fill_holes_px)

    cfg = cfg or VerifyConfig()
    rng = np.random.default_rng(seed)
    post = {"fa": 0, "fr": 0, "right": 0, "wrong": 0}
    pre = {"fa": 0, "fr": 0, "right": 0, "wrong": 0}
    by_kind: dict[str, list[int]] = {}
    with SceneGenerator(scene_cfg) as gen, ReferenceRenderer() as rr:
        for case in verification_cases(rng, gen, rr, n):
            c_pre, g = check_precondition(case.reference, seg(case.before), None, cfg)
            pre["right"] += 1
            pre["fr"] += int(not c_pre.ok)
            if case.before_wrong is not None:
                c_w, _ = check_precondition(case.reference, seg(case.before_wrong), None, cfg)
                pre["wrong"] += 1
                pre["fa"] += int(c_w.ok)
            c = check_postcondition(case.reference, seg(case.after), g, cfg)
            by_kind.setdefault(case.kind, []).append(int(c.ok))
            if case.right:
                post["right"] += 1
                post["fr"] += int(not c.ok)
            else:
                post["wrong"] += 1
                post["fa"] += int(c.ok)

    def rates(d: dict) -> dict:
        return {"false_accept": d["fa"] / max(1, d["wrong"]), "false_reject": d["fr"] / max(1, d["right"]),
                "n_right": d["right"], "n_wrong": d["wrong"]}

    return {"segmenter": segmenter, "n": n, "seed": seed, "post": rates(post), "pre": rates(pre),
            "accept_rate_by_kind": {k: float(np.mean(v)) for k, v in sorted(by_kind.items())}}


def _write_json(path: str, obj: dict) -> None:
    atomic_write_text(path, json.dumps(obj, indent=2))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="Measure perception against simulator ground truth.")
    ap.add_argument("what", choices=["segmentation", "alignment", "verification"])
    ap.add_argument("--segmenter", default="unet", choices=["oracle", "color", "unet"])
    ap.add_argument("--n", type=int, default=200)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--hand", default=None, choices=[None, "away", "empty", "held"])
    ap.add_argument("--world-look", action="store_true",
                    help="the world's own table / baseplate colours and light (no recolouring, no light jitter)")
    ap.add_argument("--visual-detail", default="full", choices=["full", "low"],
                    help="the world's robot / baseplate visual meshes")
    ap.add_argument("--out", default="", help="also write the JSON here")
    ap.add_argument("--checkpoint", default="",
                    help="U-Net weights: a path or a file name in brickcraft/perception/weights/ (default: unet_seg.pt)")
    ap.add_argument("--grey", action="store_true",
                    help="add light_grey / dark_grey to the brick palette (the castle's ground-floor colours)")
    ap.add_argument("--fill-holes", type=int, default=0,
                    help="alignment / verification: fill structure holes up to N px (the pipeline uses 40)")
    ap.add_argument("--pre-iou-boundary", type=float, default=VerifyConfig.pre_iou_boundary,
                    help="verification: size-scaled pre-condition IoU threshold (0: fixed pre_iou)")
    a = ap.parse_args(argv)
    kw: dict = {"visual_detail": a.visual_detail}
    if a.world_look:
        kw.update(recolor_prob=0.0, light_jitter=False)
    if a.grey:
        kw["colors"] = (*SceneConfig().colors, "light_grey", "dark_grey")
    sc = SceneConfig(**kw)
    ckpt = str(resolve_weights(a.checkpoint, "perception")) if a.checkpoint else None
    if a.what == "segmentation":
        res = eval_segmentation(a.segmenter, a.n, a.seed, sc, checkpoint=ckpt)
    elif a.what == "alignment":
        res = eval_alignment(a.segmenter, a.n, a.seed, hand=a.hand, scene_cfg=sc, checkpoint=ckpt,
                             fill_holes_px=a.fill_holes)
    else:
        res = eval_verification(a.segmenter, a.n, a.seed, scene_cfg=sc, checkpoint=ckpt, fill_holes_px=a.fill_holes,
                                cfg=VerifyConfig(pre_iou_boundary=a.pre_iou_boundary))
    res["world_look"] = bool(a.world_look)
    res["grey"] = bool(a.grey)
    res["checkpoint"] = a.checkpoint or "unet_seg.pt"
    res["visual_detail"] = a.visual_detail
    print(json.dumps(res, indent=2))
    if a.out:
        _write_json(a.out, res)


if __name__ == "__main__":
    main()
