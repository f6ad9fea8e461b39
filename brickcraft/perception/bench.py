"""Per-frame latency of tracking + overlay at the policy's resolution on one core.

    python -m brickcraft.perception.bench [--frames 60] [--size 96] [--repeats 3]

A scripted approach is rendered once in the simulated world (the hand carries a brick down onto a partial
castle); then each tracker (``reseg`` with the colour or U-Net segmenter, ``flow`` re-seeding every 5 frames,
``oracle``) runs over the frames with ``overlay.dim`` on every frame, timed per frame with OpenCV and torch
limited to one thread. Rendering is not timed.
"""

from __future__ import annotations

import argparse
import json
import time

import cv2
import numpy as np

from brickcraft.perception.overlay import overlay_dim
from brickcraft.perception.segmentation import ColorSegmenter, segment_oracle
from brickcraft.perception.tracking import TrackConfig, make_tracker
from brickcraft.perception.unet_config import DEFAULT_CHECKPOINT


def render_sequence(n_frames: int = 60, size: int = 96, seed: int = 0):
    """Frames of the hand carrying a brick down to its place; returns (rgb list, seg list, ids dict, ref mask)."""
    from brickcraft.bricks.model import Brick
    from brickcraft.perception.render import ReferenceRenderer, RenderConfig
    from brickcraft.perception.scenes import design_structure
    from brickcraft.sim.geometry import brick_pose_m, yaw_quat_xyzw
    from brickcraft.perception.scenes import make_world

    st = design_structure("castle", 8)
    tgt = Brick.make("tgt", "duplo_2x2", (5, 0, 2), 0, "red")
    rgbs, segs = [], []
    with make_world(size, "full") as w:
        bodies = [w.add_brick(b) for b in st]
        goal, _ = brick_pose_m(tgt, w.offset)
        start = goal + np.array([-0.10, -0.03, 0.15])
        w.teleport_ee(start, 0.0, gripper=0.6)
        tb = w.add_brick(tgt, locked=False, pos_m=w.robot.ee_pose()[0], quat_xyzw=yaw_quat_xyzw(0.0))
        for k in range(n_frames):
            a = k / max(1, n_frames - 1)
            pos = start + a * (goal + np.array([0, 0, 0.01]) - start)
            w.teleport_ee(pos, 0.0, gripper=0.6, iters=2)
            w.p.resetBasePositionAndOrientation(tb, w.robot.ee_pose()[0].tolist(), [0, 0, 0, 1],
                                                physicsClientId=w.cid)
            f = w.render("workspace")
            rgbs.append(f.rgb)
            segs.append(f.seg)
        ids = {"structure": bodies, "gripper": [w.robot.body], "target": [tb], "reference": bodies[5]}
    with ReferenceRenderer(RenderConfig(width=size, height=size)) as rr:
        ref_mask = rr.render_step(st, "b5").mask_ref
    return rgbs, segs, ids, ref_mask


def tracking_inputs(n_frames: int = 30, size: int = 96) -> dict:
    """The rendered approach as a tracking stage's inputs: ``frames`` (list of Frame, depth not rendered),
    the step's ``grounding`` (identity warp, the rendered reference mask) and its first ``masks`` (oracle)."""
    from brickcraft.perception.types import Grounding
    from brickcraft.sim.camera import Frame

    rgbs, segs, ids, ref_mask = render_sequence(n_frames, size)
    frames = [Frame(rgb, np.zeros(rgb.shape[:2], np.float32), seg, None) for rgb, seg in zip(rgbs, segs)]
    g = Grounding(np.eye(2, 3, dtype=np.float32), ref_mask, 1.0, True)
    return {"frames": frames, "grounding": g,
            "masks": segment_oracle(segs[0], ids["structure"], ids["gripper"], ids["target"])}


def _time_tracker(name: str, tracker, rgbs, segs, ref_mask, first_masks, repeats: int) -> dict:
    per = []
    for _ in range(repeats):
        tracker.reset(rgbs[0], ref_mask, first_masks)
        for rgb, seg in zip(rgbs[1:], segs[1:]):
            t0 = time.perf_counter()
            m = tracker.update(rgb, seg)
            overlay_dim(rgb, m)
            per.append((time.perf_counter() - t0) * 1e3)
    a = np.asarray(per)
    return {"tracker": name, "median_ms": float(np.median(a)), "mean_ms": float(a.mean()),
            "p90_ms": float(np.percentile(a, 90)),
            "max_ms": float(a.max()), "frames": int(a.size)}


def run_bench(n_frames: int = 60, size: int = 96, repeats: int = 3, use_unet: bool | None = None,
              checkpoint: str = "", fill_holes_px: int = 40) -> dict:
    """Time every tracker (+ dim overlay) per frame on one thread; returns a report dict.

    ``checkpoint`` / ``fill_holes_px``: the U-Net weights (a path or a name in ``weights/``; "" = committed) and
    the hole filling of the recipe's ``segmentation: unet`` option, for the ``flow+unet+fill`` rows.
    """
    cv2.setNumThreads(1)
    rgbs, segs, ids, ref_mask = render_sequence(n_frames, size)
    oracle0 = segment_oracle(segs[0], ids["structure"], ids["gripper"], ids["target"])
    color = ColorSegmenter()
    cases = [("reseg+color", make_tracker("reseg", color)),
             ("flow+color (reseed 5)", make_tracker("flow", color, TrackConfig(reseed_every=5))),
             ("flow (no reseed)", make_tracker("flow", None, TrackConfig(reseed_every=0))),
             ("oracle", make_tracker("oracle", structure_ids=ids["structure"], gripper_ids=ids["gripper"],
                                     target_ids=ids["target"]))]
    if use_unet is None:
        use_unet = DEFAULT_CHECKPOINT.exists()
    if use_unet:
        from brickcraft.perception.unet import UNetSegmenter

        from brickcraft.paths import resolve_weights
        from brickcraft.perception.segmentation import fill_structure_holes

        unet = UNetSegmenter(str(resolve_weights(checkpoint, "perception")) if checkpoint else None, threads=1)

        def unet_fill(rgb):
            return fill_structure_holes(unet(rgb), fill_holes_px)

        cases += [("reseg+unet", make_tracker("reseg", unet)),
                  ("flow+unet (reseed 5)", make_tracker("flow", unet, TrackConfig(reseed_every=5))),
                  ("flow+unet+fill (reseed 5)", make_tracker("flow", unet_fill, TrackConfig(reseed_every=5))),
                  ("flow+unet+fill (reseed 10)", make_tracker("flow", unet_fill, TrackConfig(reseed_every=10)))]
    rows = [_time_tracker(n, t, rgbs, segs, ref_mask, oracle0, repeats) for n, t in cases]
    # The parts alone, for reference.
    parts = {}
    for name, fn in [("overlay.dim", lambda r: overlay_dim(r, oracle0)), ("segment.color", color)] + (
            [("segment.unet", unet)] if use_unet else []):
        ts = []
        for r in rgbs:
            t0 = time.perf_counter()
            fn(r)
            ts.append((time.perf_counter() - t0) * 1e3)
        parts[name] = float(np.median(ts))
    return {"size": size, "frames": n_frames, "repeats": repeats, "threads": 1, "checkpoint": checkpoint,
            "trackers": rows,
            "parts_median_ms": parts}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="Tracking + overlay latency per frame (one core).")
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--size", type=int, default=96)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--checkpoint", default="", help="U-Net weights: a path or a name in weights/ (default unet_seg.pt)")
    ap.add_argument("--fill-holes", type=int, default=40, help="hole filling of the flow+unet+fill rows (px)")
    a = ap.parse_args(argv)
    rep = run_bench(a.frames, a.size, a.repeats, checkpoint=a.checkpoint, fill_holes_px=a.fill_holes)
    print(json.dumps(rep, indent=2))
    print(f"{'tracker + overlay.dim':<24} {'median ms':>10} {'mean ms':>8} {'p90 ms':>8}")
    for r in rep["trackers"]:
        print(f"{r['tracker']:<24} {r['median_ms']:>10.2f} {r['mean_ms']:>8.2f} {r['p90_ms']:>8.2f}")


if __name__ == "__main__":
    main()
