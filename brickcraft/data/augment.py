"""Situated-manual augmentation of recorded episodes: the loop's perception pipeline over every frame.

Per episode: the same :class:`~brickcraft.perception.pipeline.PerceptionPipeline`, with the same phase stages and
parameters, that grounds and tracks a step in the execution loop (and that a single-step trial runs for the learned
policy, ``LearnedConfig.perception``): render the expected state of its step from the nominal camera, segment the
first workspace frame, align the rendered structure onto it with ECC, track the reference / gripper / target masks
through the remaining frames and overlay them (``dim`` or ``bbox``). The result is a layer ``manual_<style>``
beside the raw frames (see :mod:`brickcraft.data.store`). With ``segmenter="oracle"`` the recorded ground-truth
masks replace segmentation, alignment and tracking (the overlay is still the pipeline's).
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

    def phases(self) -> dict[str, dict]:
        """The perception phases as option dicts (``_stage_`` + fields), as ``LearnedConfig.perception`` gives them."""
        if self.overlay not in ("dim", "bbox"):
            raise ValueError(f"augment: unknown overlay {self.overlay!r} (dim, bbox)")
        if self.segmenter not in ("color", "unet", "oracle"):
            raise ValueError(f"augment: unknown segmenter {self.segmenter!r} (unet, color, oracle)")
        seg: dict[str, Any] = {"_stage_": f"segmentation.{self.segmenter if self.segmenter != 'oracle' else 'color'}"}
        if self.segmenter == "unet":
            seg.update(checkpoint=self.checkpoint, threads=1)
        ov: dict[str, Any] = {"floor": self.floor, "ramp_px": self.ramp_px} if self.overlay == "dim" \
            else {"thickness": self.thickness}
        return {"segmentation": seg, "alignment": {"_stage_": "alignment.ecc"},
                "tracking": {"_stage_": f"tracking.{self.tracker}"}, "overlay": {"_stage_": f"overlay.{self.overlay}", **ov}}


_CONFIGS: dict[tuple, Any] = {}


def _pipeline(s: AugmentSettings):
    """A fresh pipeline for one episode; the phases (and a loaded U-Net) are built once per settings."""
    from brickcraft.perception.pipeline import PerceptionPipeline
    from brickcraft.perception.stages import perception_config

    key = tuple(sorted((k, str(v)) for k, v in vars(s).items()))
    if key not in _CONFIGS:
        _CONFIGS[key] = perception_config(**s.phases(), sheets=False)
    return PerceptionPipeline(_CONFIGS[key], sheets_dir=None)


def _case_step(entry: dict):
    from brickcraft.execution.cases import as_skill_case
    from brickcraft.reasoning.evalset import load_eval_case

    path = entry.get("case_file")
    if not path:
        raise StoreError(f"episode {entry['episode']}: no case_file in its index entry (cannot render its step)")
    return as_skill_case(load_eval_case(path)).plan_step()


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    u = np.count_nonzero(a | b)
    return 1.0 if u == 0 else float(np.count_nonzero(a & b)) / u


def augment_episode(store: EpisodeStore, episode: int, settings: AugmentSettings | None = None,
                    overwrite: bool = False) -> dict:
    """Write the situated-manual layer of one episode; returns its layer index entry (existing one: resume)."""
    from brickcraft.perception.types import EntityMasks, PerceptionError
    from brickcraft.sim.camera import Frame
    from brickcraft.sim.interface import Observation

    s = settings or AugmentSettings()
    s.phases()  # unknown options fail before any work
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
    ctx = _StepOnly(step)
    gt = all(k in a for k in ("mask_ref", "mask_str", "mask_grip", "mask_tgt"))
    pp = _pipeline(s)
    try:
        if s.segmenter == "oracle":
            if not gt:
                raise StoreError(f"episode {episode}: no recorded masks for segmenter='oracle'")
            masks = [EntityMasks(a["mask_str"][t], a["mask_grip"][t], a["mask_tgt"][t], a["mask_ref"][t])
                     for t in range(len(ws))]
            overlay = pp.phases["overlay"]  # the pipeline's overlay phase, called through its ports
            manual = np.stack([overlay(frame=Frame(ws[t], None, None, None), masks=masks[t])["manual"].rgb
                               for t in range(len(ws))])
            from brickcraft.perception.render import ReferenceRenderer, RenderConfig

            with ReferenceRenderer(RenderConfig(width=w, height=h)) as r:
                ref = r.render_plan_step(step, alternatives=())
            grounded, score, reason = True, 1.0, "oracle"
        else:
            def obs(t: int) -> Observation:
                return Observation({"workspace": Frame(ws[t], None, None, None)}, None, t)

            try:  # a failed grounding still tracks (from the fallback warp) and is recorded as not grounded
                first = pp.before_skill(ctx, obs(0), check=False)
            except PerceptionError:
                first = pp.current
            g = first.grounding
            grounded, score, reason = bool(g.ok), float(g.score), g.reason
            ref = first.reference
            manual, masks = [first.manual.rgb], [pp.last_masks]
            for t in range(1, len(ws)):
                manual.append(pp.on_cycle(obs(t)).rgb)
                masks.append(pp.last_masks)
            manual = np.stack(manual)
    finally:
        pp.close()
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


@dataclass
class _StepOnly:
    """The part of a :class:`~brickcraft.sim.interface.StepContext` the pipeline reads: the plan step."""

    step: Any
