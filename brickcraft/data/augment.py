"""Situated-manual augmentation of recorded episodes: the grounding sub-pipeline over every frame.

Per episode: render the expected state of its step from the nominal camera (``brickcraft.perception.render``),
segment the first workspace frame, align the rendered structure onto it with ECC (``alignment``), track the
reference / gripper / target masks through the remaining frames (``tracking``), and overlay (``overlay``: dim
or bbox). The result is a layer ``manual_<style>`` beside the raw frames (see :mod:`brickcraft.data.store`).
With ``segmenter="oracle"`` the recorded ground-truth masks replace segmentation, alignment and tracking.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from brickcraft.data.store import EpisodeRef, EpisodeStore, StoreError


@dataclass
class AugmentSettings:
    """Grounding pipeline choices for augmentation.

    Attributes:
        overlay: ``dim`` (the paper's) or ``bbox`` (the ablation); the layer is ``manual_<overlay>``.
        segmenter: ``color`` (default: grounds best on recorded demos, docs/data.md), ``unet`` (committed
            checkpoint), or ``oracle`` (recorded ground-truth masks).
        tracker: ``reseg`` or ``flow`` (ignored for ``oracle``).
        checkpoint: U-Net weights ("" = the committed ones).
        floor, ramp_px: dim overlay settings; thickness: bbox line width.
    """

    overlay: str = "dim"
    segmenter: str = "color"
    tracker: str = "reseg"
    checkpoint: str = ""
    floor: float = 0.25
    ramp_px: float = 10.0
    thickness: int = 1

    @property
    def layer(self) -> str:
        return f"manual_{self.overlay}"


_SEGMENTERS: dict[str, Any] = {}


def _segmenter(s: AugmentSettings):
    if s.segmenter == "color":
        from brickcraft.perception.segmentation import segment_color

        return segment_color
    if s.segmenter == "unet":
        if s.checkpoint not in _SEGMENTERS:
            from brickcraft.perception.unet import UNetSegmenter

            _SEGMENTERS[s.checkpoint] = UNetSegmenter(s.checkpoint or None, threads=1)
        return _SEGMENTERS[s.checkpoint]
    raise ValueError(f"augment: unknown segmenter {s.segmenter!r} (unet, color, oracle)")


def _case_step(entry: dict):
    from brickcraft.execution.cases import as_skill_case
    from brickcraft.reasoning.evalset import load_eval_case

    path = entry.get("case_file")
    if not path:
        raise StoreError(f"episode {entry['episode']}: no case_file in its index entry (cannot render its step)")
    return as_skill_case(load_eval_case(path)).plan_step()


def _overlay(s: AugmentSettings, rgb: np.ndarray, masks) -> np.ndarray:
    from brickcraft.perception.overlay import overlay_bbox, overlay_dim

    if s.overlay == "dim":
        return overlay_dim(rgb, masks, s.floor, s.ramp_px).rgb
    if s.overlay == "bbox":
        return overlay_bbox(rgb, masks, s.thickness).rgb
    raise ValueError(f"augment: unknown overlay {s.overlay!r} (dim, bbox)")


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    u = np.count_nonzero(a | b)
    return 1.0 if u == 0 else float(np.count_nonzero(a & b)) / u


def augment_episode(store: EpisodeStore, episode: int, settings: AugmentSettings | None = None,
                    overwrite: bool = False) -> dict:
    """Write the situated-manual layer of one episode; returns its layer index entry (existing one: resume)."""
    from brickcraft.perception.alignment import align_reference
    from brickcraft.perception.render import ReferenceRenderer, RenderConfig
    from brickcraft.perception.tracking import make_tracker
    from brickcraft.perception.types import EntityMasks

    s = settings or AugmentSettings()
    entry = store.entry(episode)
    if entry is None:
        raise StoreError(f"{store.root}: episode {episode} is not done (nothing to augment)")
    old = store.layer_entry(episode, s.layer)
    if old is not None and not overwrite and old.get("base_sha256") == entry["sha256"]:
        return {**old, "resumed": True}
    t0 = time.perf_counter()
    a = EpisodeRef(store, entry).load()
    ws = a["ws_rgb"]
    h, w = ws.shape[1:3]
    step = _case_step(entry)
    with ReferenceRenderer(RenderConfig(width=w, height=h)) as r:
        ref = r.render_plan_step(step, alternatives=())  # misplacements serve only verification
    gt = all(k in a for k in ("mask_ref", "mask_str", "mask_grip", "mask_tgt"))
    if s.segmenter == "oracle":
        if not gt:
            raise StoreError(f"episode {episode}: no recorded masks for segmenter='oracle'")
        masks = [EntityMasks(a["mask_str"][t], a["mask_grip"][t], a["mask_tgt"][t], a["mask_ref"][t])
                 for t in range(len(ws))]
        grounded, score, reason = True, 1.0, "oracle"
    else:
        seg = _segmenter(s)
        m0 = seg(ws[0])
        g = align_reference(ref.mask_str, ref.mask_ref, m0.structure, ignore=m0.gripper | m0.target)
        grounded, score, reason = bool(g.ok), float(g.score), g.reason
        tracker = make_tracker(s.tracker, seg)
        masks = [tracker.reset(ws[0], g.mask_ref, m0)]
        masks += [tracker.update(ws[t]) for t in range(1, len(ws))]
    manual = np.stack([_overlay(s, ws[t], masks[t]) for t in range(len(ws))])
    est = np.stack([m.reference if m.reference is not None else np.zeros((h, w), bool) for m in masks])
    info = {"overlay": s.overlay, "segmenter": s.segmenter, "tracker": s.tracker if s.segmenter != "oracle" else "",
            "grounded": grounded, "align_score": round(score, 4), "reason": reason,
            "wall_s": round(time.perf_counter() - t0, 3)}
    if gt:
        info["ref_iou_first"] = round(_iou(est[0], a["mask_ref"][0]), 4)
        info["ref_iou_mean"] = round(float(np.mean([_iou(est[t], a["mask_ref"][t]) for t in range(len(ws))])), 4)
    arrays = {"manual_rgb": manual, "mask_ref_est": est, "grounded": np.array(grounded),
              "ref_rgb": ref.rgb, "goal_rgb": ref.rgb_after}
    return store.write_layer(episode, s.layer, arrays, info)
