"""Engine adapters of the perception stages (the logic lives in the sibling modules)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

from brickcraft.engine.codec import register_dataclasses
from brickcraft.engine.stage import Stage, register
from brickcraft.perception.alignment import AlignConfig, align_reference
from brickcraft.perception.overlay import BBoxOptions, DimOptions, overlay_bbox, overlay_dim, overlay_none
from brickcraft.perception.pipeline import (OPTIONS, PerceptionConfig, VisualOptions, perception_config, verify_config,
                                           visual_postcondition)
from brickcraft.perception.render import ReferenceRenderer, RenderConfig
from brickcraft.perception.segmentation import ColorConfig, segment_color, segment_oracle
from brickcraft.perception.tracking import Sam2Options, TrackOptions, make_tracker, track_config
from brickcraft.perception.unet_config import TrainConfig, UNetOptions
from brickcraft.perception.types import Condition, EntityMasks, Grounding, SituatedManual, VisualReference
from brickcraft.perception.verification import OracleVerifyOptions, check_oracle, check_precondition
from brickcraft.reasoning.plan import PlanStep
from brickcraft.sim.camera import CameraModel, Frame


# Cache codecs of the perception artifacts and of the perception config with every group's options.
register_dataclasses("perception", VisualReference, EntityMasks, Grounding, SituatedManual, Condition,
                     PerceptionConfig, RenderConfig, AlignConfig,
                     *sorted({c for group in OPTIONS.values() for c in group.values()}, key=lambda c: c.__name__))


def _log(ctx: Any):
    return getattr(ctx, "log", None)


# --- reference rendering -----------------------------------------------------------------------------------------
@register("render.reference")
class RenderReferenceStage(Stage):
    """Render the expected state before / after a plan step from the nominal workspace camera."""

    version = "2"  # 2: also the misplaced after-states (VisualReference.alt_after) for the ranking check
    seeded = False
    inputs = {"step": PlanStep, "camera": CameraModel}
    optional_inputs = frozenset({"camera"})
    outputs = {"reference": VisualReference}
    Config = RenderConfig

    def run(self, ctx: Any, step: PlanStep, camera: CameraModel | None = None) -> dict[str, Any]:
        with ReferenceRenderer(self.config) as r:
            return {"reference": r.render_plan_step(step, camera)}


# --- segmentation ------------------------------------------------------------------------------------------------
@register("segmentation.oracle")
class OracleSegmentationStage(Stage):
    """Masks from the segmentation buffer; ``ids`` = {"structure": [...], "gripper": [...], "target": [...]}."""

    version = "1"
    seeded = False
    inputs = {"frame": Frame, "ids": dict}
    outputs = {"masks": EntityMasks}

    def run(self, ctx: Any, frame: Frame, ids: dict) -> dict[str, Any]:
        missing = [k for k in ("structure", "gripper") if k not in ids]
        if missing:
            raise KeyError(f"segmentation.oracle: ids lacks {', '.join(missing)} (have {', '.join(ids)})")
        return {"masks": segment_oracle(frame.seg, ids["structure"], ids["gripper"], ids.get("target", ()))}


@register("segmentation.color")
class ColorSegmentationStage(Stage):
    """Classical HSV + morphology segmentation."""

    version = "1"
    seeded = False
    inputs = {"frame": Frame}
    outputs = {"masks": EntityMasks}
    Config = ColorConfig

    def run(self, ctx: Any, frame: Frame) -> dict[str, Any]:
        return {"masks": segment_color(frame.rgb, self.config)}


_UNETS: dict[str, Any] = {}


def _unet(path: str, threads: int):
    from brickcraft.perception.unet import UNetSegmenter

    key = path or "<default>"
    if key not in _UNETS:
        _UNETS[key] = UNetSegmenter(path or None, threads=threads)
    return _UNETS[key]


@register("segmentation.unet")
class UNetSegmentationStage(Stage):
    """The small learned U-Net segmenter."""

    version = "2"
    seeded = False
    inputs = {"frame": Frame}
    outputs = {"masks": EntityMasks}
    Config = UNetOptions
    input_files = {"checkpoint": "file"}

    def run(self, ctx: Any, frame: Frame) -> dict[str, Any]:
        from brickcraft.perception.segmentation import fill_structure_holes

        masks = _unet(self.config.checkpoint, self.config.threads)(frame.rgb)
        return {"masks": fill_structure_holes(masks, int(self.config.fill_holes_px))}


@register("segmentation.train_unet")
class TrainUNetStage(Stage):
    """Train the U-Net on randomized world scenes; writes the checkpoint (``out``, default in the run folder)."""

    version = "1"
    cacheable = False
    outputs = {"checkpoint": str, "metrics": dict}
    input_files = {"init": "file"}  # not 'out': the checkpoint written

    Config = TrainConfig

    def run(self, ctx: Any) -> dict[str, Any]:
        from brickcraft.perception.unet import train_unet

        kw = {f.name: getattr(self.config, f.name) for f in fields(TrainConfig)}
        if not kw.get("out"):
            kw["out"] = str(ctx.run_dir / "unet_seg.pt")
        kw["channels"] = tuple(kw["channels"])
        kw["class_weights"] = tuple(kw["class_weights"])
        log = _log(ctx)
        metrics = train_unet(TrainConfig(**kw), progress=getattr(ctx, "progress", None),
                             log=log.info if log else print)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics({k: v for k, v in metrics.items() if isinstance(v, (int, float))})
        return {"checkpoint": kw["out"], "metrics": metrics}


# --- alignment -----------------------------------------------------------------------------------------------------
@register("alignment.ecc")
class ECCAlignmentStage(Stage):
    """Ground the rendered reference brick in the observation (ECC affine, coarse to fine)."""

    version = "1"
    seeded = False
    inputs = {"reference": VisualReference, "masks": EntityMasks}
    outputs = {"grounding": Grounding}
    Config = AlignConfig

    def run(self, ctx: Any, reference: VisualReference, masks: EntityMasks) -> dict[str, Any]:
        g = align_reference(reference.mask_str, reference.mask_ref, masks.structure,
                            ignore=masks.gripper | masks.target, cfg=self.config)
        log = _log(ctx)
        if not g.ok and log is not None:
            log.warning("grounding failed: %s", g.reason)
        return {"grounding": g}


# --- tracking ------------------------------------------------------------------------------------------------------
def _segmenter(name: str, checkpoint: str = ""):
    if name == "unet":
        return _unet(checkpoint, 1)
    if name == "color":
        return lambda rgb: segment_color(rgb)
    raise ValueError(f"tracking: unknown segmenter {name!r} (unet, color)")


class _TrackStage(Stage):
    version = "1"
    seeded = False
    cacheable = False
    inputs = {"frame": Frame, "grounding": Grounding, "state": Any, "masks": EntityMasks, "ids": dict}
    optional_inputs = frozenset({"state", "masks", "ids"})
    outputs = {"masks": EntityMasks, "state": Any}
    Config = TrackOptions
    input_files = {"checkpoint": "file"}  # the U-Net weights of the re-segmentation
    kind = ""

    def run(self, ctx: Any, frame: Frame, grounding: Grounding, state: Any = None, masks: EntityMasks | None = None,
            ids: dict | None = None) -> dict[str, Any]:
        c = self.config
        if state is None:
            tcfg = track_config(c)
            if self.kind == "oracle":
                if ids is None:
                    raise ValueError("tracking.oracle needs the ids input")
                state = make_tracker("oracle", cfg=tcfg, structure_ids=ids["structure"], gripper_ids=ids["gripper"],
                                     target_ids=ids.get("target", ()), ref_id=ids.get("reference"))
                state.reset(frame.rgb, grounding.mask_ref)
                out = state.update(frame.rgb, frame.seg)
            else:
                state = make_tracker(self.kind, _segmenter(c.segmenter, c.checkpoint), tcfg)
                out = state.reset(frame.rgb, grounding.mask_ref, masks)
        else:
            out = state.update(frame.rgb, frame.seg)
        return {"masks": out, "state": state}


for _kind in ("reseg", "flow", "oracle"):
    _cls = type(f"Track{_kind.capitalize()}Stage", (_TrackStage,), {"kind": _kind,
                                                                     "__doc__": f"Mask tracking: {_kind}."})
    _cls.__module__ = __name__
    register(f"tracking.{_kind}")(_cls)


_SAM2: dict[tuple, Any] = {}


@register("tracking.sam2")
class TrackSam2Stage(_TrackStage):
    """Mask tracking: sam2 (optional; needs the sam2 package and local weights)."""

    Config = Sam2Options
    input_files = {"segmenter_checkpoint": "file"}  # the SAM 2 weights are checked by the config itself
    kind = "sam2"

    def run(self, ctx: Any, frame: Frame, grounding: Grounding, state: Any = None, masks: EntityMasks | None = None,
            ids: dict | None = None) -> dict[str, Any]:
        c = self.config
        if state is None:
            from brickcraft.perception.tracking import load_sam2_predictor

            key = (c.checkpoint, c.model_cfg, c.device)
            if key not in _SAM2:
                _SAM2[key] = load_sam2_predictor(c.checkpoint, c.model_cfg, c.device)
            tcfg = track_config(c)
            state = make_tracker("sam2", _segmenter(c.segmenter, c.segmenter_checkpoint), tcfg,
                                 sam2={"predictor": _SAM2[key]})
            out = state.reset(frame.rgb, grounding.mask_ref, masks)
        else:
            out = state.update(frame.rgb, frame.seg)
        return {"masks": out, "state": state}


# --- overlay -------------------------------------------------------------------------------------------------------
@register("overlay.dim")
class DimOverlayStage(Stage):
    """Situated manual: everything but reference, gripper and target dimmed to 25 % (10-px ramp)."""

    version = "1"
    seeded = False
    inputs = {"frame": Frame, "masks": EntityMasks}
    outputs = {"manual": SituatedManual}
    Config = DimOptions

    def run(self, ctx: Any, frame: Frame, masks: EntityMasks) -> dict[str, Any]:
        return {"manual": overlay_dim(frame.rgb, masks, self.config.floor, self.config.ramp_px)}


@register("overlay.bbox")
class BBoxOverlayStage(Stage):
    """Boxes around reference, gripper and target (the paper's ablation)."""

    version = "1"
    seeded = False
    inputs = {"frame": Frame, "masks": EntityMasks}
    outputs = {"manual": SituatedManual}
    Config = BBoxOptions

    def run(self, ctx: Any, frame: Frame, masks: EntityMasks) -> dict[str, Any]:
        return {"manual": overlay_bbox(frame.rgb, masks, self.config.thickness)}


@register("overlay.none")
class NoOverlayStage(Stage):
    """The raw image (no situated manual)."""

    version = "1"
    seeded = False
    inputs = {"frame": Frame, "masks": EntityMasks}
    outputs = {"manual": SituatedManual}

    def run(self, ctx: Any, frame: Frame, masks: EntityMasks) -> dict[str, Any]:
        return {"manual": overlay_none(frame.rgb, masks)}


# --- verification --------------------------------------------------------------------------------------------------
@register("verification.visual")
class VisualVerificationStage(Stage):
    """Pre-condition (observed structure = expected before) or post-condition (= expected after), with the
    perception pipeline's rule (``post_warp``, default alignment settings for the ``after`` warp)."""

    version = "2"  # 2: the post-condition follows post_warp (default either), as the pipeline's
    seeded = False
    inputs = {"reference": VisualReference, "masks": EntityMasks, "grounding": Grounding}
    optional_inputs = frozenset({"grounding"})
    outputs = {"condition": Condition}
    Config = VisualOptions

    def run(self, ctx: Any, reference: VisualReference, masks: EntityMasks,
            grounding: Grounding | None = None) -> dict[str, Any]:
        c = self.config
        vc = verify_config(c)
        if c.mode == "pre":
            cond, _ = check_precondition(reference, masks, grounding, vc)
        elif c.mode == "post":
            if grounding is None:
                _, grounding = check_precondition(reference, masks, None, vc)
            cond = visual_postcondition(reference, masks, grounding, vc, c.post_warp)
        else:
            raise ValueError(f"verification.visual: mode must be 'pre' or 'post', got {c.mode!r}")
        return {"condition": cond}


@register("verification.oracle")
class OracleVerificationStage(Stage):
    """Ground truth from the simulator: ``engaged`` = the world's ``engaged()``."""

    version = "1"
    seeded = False
    cacheable = False
    inputs = {"step": PlanStep, "engaged": dict}
    outputs = {"condition": Condition}
    Config = OracleVerifyOptions

    def run(self, ctx: Any, step: PlanStep, engaged: dict) -> dict[str, Any]:
        if self.config.mode not in ("pre", "post"):
            raise ValueError(f"verification.oracle: mode must be 'pre' or 'post', got {self.config.mode!r}")
        expected = step.before if self.config.mode == "pre" else step.after
        return {"condition": check_oracle(engaged, expected)}


# --- measurements --------------------------------------------------------------------------------------------------
@dataclass
class BenchConfig:
    """``frames``: rendered frames; ``size``: image size; ``repeats``: passes over the frames."""

    frames: int = 60
    size: int = 96
    repeats: int = 3


@register("bench.perception")
class PerceptionBenchStage(Stage):
    """Tracking + overlay latency per frame on one core (see :mod:`brickcraft.perception.bench`)."""

    version = "1"
    seeded = False
    cacheable = False
    outputs = {"report": dict}
    Config = BenchConfig

    def run(self, ctx: Any) -> dict[str, Any]:
        from brickcraft.perception.bench import run_bench

        rep = run_bench(self.config.frames, self.config.size, self.config.repeats)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics({f"latency_ms/{r['tracker']}": r["median_ms"] for r in rep["trackers"]})
        return {"report": rep}


@dataclass
class EvalConfig:
    """``what``: segmentation | alignment | verification; ``segmenter``: oracle | color | unet; ``n`` trials."""

    what: str = "alignment"
    segmenter: str = "unet"
    n: int = 200
    seed: int = 7


def _flat(prefix: str, d: Any, out: dict) -> dict:
    if isinstance(d, dict):
        for k, v in d.items():
            _flat(f"{prefix}/{k}" if prefix else str(k), v, out)
    elif isinstance(d, (int, float)) and not isinstance(d, bool):
        out[prefix] = d
    return out


@register("perception.evaluate")
class PerceptionEvalStage(Stage):
    """Measure a perception stage against simulator ground truth (see :mod:`brickcraft.perception.evaluate`)."""

    version = "1"
    seeded = False
    cacheable = False  # depends on the checkpoint file and the world, which the cache key does not see
    outputs = {"report": dict}
    Config = EvalConfig

    def run(self, ctx: Any) -> dict[str, Any]:
        from brickcraft.perception import evaluate as ev

        c = self.config
        fns = {"segmentation": ev.eval_segmentation, "alignment": ev.eval_alignment,
               "verification": ev.eval_verification}
        if c.what not in fns:
            raise ValueError(f"perception.evaluate: unknown what {c.what!r}; known: {', '.join(fns)}")
        rep = fns[c.what](c.segmenter, c.n, c.seed)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(_flat(f"{c.what}.{c.segmenter}", {k: v for k, v in rep.items()
                                                              if k not in ("n", "seed")}, {}))
        return {"report": rep}


# --- execution by pixels -------------------------------------------------------------------------------------------
@dataclass
class PipelineStageConfig:
    """The five perception groups' selected options (``_stage_`` + fields each; {} = the default option) and
    ``track_every`` (track + overlay every N control cycles) / ``sheets`` (per-step picture sheets) /
    ``unet_checkpoint`` (weights for ``segmentation=unet`` when its option leaves ``checkpoint`` empty: a path or
    a file name in ``brickcraft/perception/weights/``)."""

    segmentation: dict = field(default_factory=dict)
    alignment: dict = field(default_factory=dict)
    tracking: dict = field(default_factory=dict)
    overlay: dict = field(default_factory=dict)
    verification: dict = field(default_factory=dict)
    track_every: int = 1
    sheets: bool = True
    unet_checkpoint: str = ""

    def __post_init__(self) -> None:
        for g in ("segmentation", "alignment", "tracking", "overlay", "verification"):
            v = getattr(self, g)
            setattr(self, g, dict(v) if v else {})
        # builds (and so checks) every group's option name and keys: unknown ones fail validation
        self.built = perception_config(self.segmentation, self.alignment, self.tracking, self.overlay,
                                       self.verification, track_every=self.track_every, sheets=self.sheets,
                                       unet_checkpoint=self.unet_checkpoint)


@register("perception.pipeline")
class PerceptionPipelineStage(Stage):
    """The perception pipeline's configuration (segmentation, alignment, tracking, overlay, verification) for
    ``sim.execute_plan``'s ``perception`` input; the executor builds the live pipeline in its own world."""

    version = "2"  # 2: verification options carry post_rank*, tracking may be sam2
    seeded = False
    outputs = {"perception": PerceptionConfig}
    Config = PipelineStageConfig
    # U-Net weights named in the selected options ('unet_checkpoint' is checked by the config itself)
    input_files = {"segmentation.checkpoint": "file", "tracking.checkpoint": "file"}

    def run(self, ctx: Any) -> dict[str, Any]:
        log = _log(ctx)
        if log is not None:
            log.info("perception: %s", self.config.built.label)
        return {"perception": self.config.built}
