"""Engine adapters of the perception stages (the logic lives in the sibling modules).

One module for all of them (about 530 lines, most of it ports and docstrings): the architecture contract lets
only ``brickcraft.*.stages`` modules import the engine. The phases of the perception pipeline are resolved here
(:func:`perception_config`): each group's option names a registered stage whose ports fit the phase.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, fields
from typing import Any, Mapping

import numpy as np

from brickcraft.engine.calls import StageCall, fitting, resolve_call
from brickcraft.engine.codec import register_dataclasses
from brickcraft.engine.errors import ConfigKeyError
from brickcraft.engine.stage import Stage, register
from brickcraft.paths import resolve_weights
from brickcraft.perception.alignment import AlignConfig, align_reference
from brickcraft.perception.overlay import BBoxOptions, DimOptions, overlay_bbox, overlay_dim, overlay_none
from brickcraft.perception.pipeline import PHASES, PerceptionConfig, VisualOptions, verify_config, visual_postcondition
from brickcraft.perception.render import ReferenceRenderer, RenderConfig
from brickcraft.perception.segmentation import ColorConfig, segment_color, segment_oracle
from brickcraft.perception.tracking import Sam2Options, TrackOptions, make_tracker, track_config
from brickcraft.perception.unet_config import TrainConfig, UNetOptions
from brickcraft.perception.types import Condition, EntityMasks, Grounding, SituatedManual, VisualReference
from brickcraft.perception.verification import OracleVerifyOptions, check_oracle, check_precondition
from brickcraft.reasoning.plan import PlanStep
from brickcraft.sim.camera import CameraModel, Frame


# Cache codecs of the perception artifacts and of the perception config with the built-in phases' configs (a
# plugin stage's config has no codec: a pipeline using it is recomputed, which costs nothing).
register_dataclasses("perception", VisualReference, EntityMasks, Grounding, SituatedManual, Condition,
                     PerceptionConfig, RenderConfig, AlignConfig, ColorConfig, UNetOptions, TrackOptions, Sam2Options,
                     DimOptions, BBoxOptions, VisualOptions, OracleVerifyOptions)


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
    """Mask tracking: the first call of a step (``state`` None) starts a tracker from the grounding and the
    step's masks, later calls update it; ``segmenter`` (``rgb -> EntityMasks``, the loop's segmentation phase)
    replaces the config's own ``segmenter`` / ``checkpoint`` for re-segmentation."""

    version = "1"
    seeded = False
    cacheable = False
    inputs = {"frame": Frame, "grounding": Grounding, "state": Any, "masks": EntityMasks, "segmenter": Any}
    optional_inputs = frozenset({"grounding", "state", "masks", "segmenter"})
    outputs = {"masks": EntityMasks, "state": Any}
    Config = TrackOptions
    input_files = {"checkpoint": "file"}  # the U-Net weights of the re-segmentation
    kind = ""

    def _start(self, frame: Frame, grounding: Grounding, masks: EntityMasks | None, segmenter: Any):
        c = self.config
        state = make_tracker(self.kind, segmenter or _segmenter(c.segmenter, c.checkpoint), track_config(c))
        return state, state.reset(frame.rgb, grounding.mask_ref, masks)

    def run(self, ctx: Any, frame: Frame, grounding: Grounding | None = None, state: Any = None,
            masks: EntityMasks | None = None, segmenter: Any = None) -> dict[str, Any]:
        if state is not None:
            return {"masks": state.update(frame.rgb, frame.seg), "state": state}
        if grounding is None:
            raise ValueError(f"{self.name}: the first frame of a step needs the grounding input")
        state, out = self._start(frame, grounding, masks, segmenter)
        return {"masks": out, "state": state}


for _kind in ("reseg", "flow"):
    _cls = type(f"Track{_kind.capitalize()}Stage", (_TrackStage,), {"kind": _kind,
                                                                     "__doc__": f"Mask tracking: {_kind}."})
    _cls.__module__ = __name__
    register(f"tracking.{_kind}")(_cls)


@register("tracking.oracle")
class TrackOracleStage(Stage):
    """Mask tracking: oracle (privileged: the segmentation buffer and the body ``ids`` of the first frame)."""

    version = "1"
    seeded = False
    cacheable = False
    inputs = {"frame": Frame, "grounding": Grounding, "state": Any, "ids": dict}
    optional_inputs = frozenset({"grounding", "state", "ids"})
    outputs = {"masks": EntityMasks, "state": Any}
    Config = TrackOptions

    def run(self, ctx: Any, frame: Frame, grounding: Grounding | None = None, state: Any = None,
            ids: dict | None = None) -> dict[str, Any]:
        if state is None:
            if ids is None or grounding is None:
                raise ValueError("tracking.oracle: the first frame of a step needs the grounding and ids inputs")
            state = make_tracker("oracle", cfg=track_config(self.config), structure_ids=ids["structure"],
                                 gripper_ids=ids["gripper"], target_ids=ids.get("target", ()),
                                 ref_id=ids.get("reference"))
            state.reset(frame.rgb, grounding.mask_ref)
        return {"masks": state.update(frame.rgb, frame.seg), "state": state}


_SAM2: dict[tuple, Any] = {}


@register("tracking.sam2")
class TrackSam2Stage(_TrackStage):
    """Mask tracking: sam2 (optional; needs the sam2 package and local weights)."""

    Config = Sam2Options
    input_files = {"segmenter_checkpoint": "file"}  # the SAM 2 weights are checked by the config itself
    kind = "sam2"

    def _start(self, frame: Frame, grounding: Grounding, masks: EntityMasks | None, segmenter: Any):
        from brickcraft.perception.tracking import load_sam2_predictor

        c = self.config
        key = (c.checkpoint, c.model_cfg, c.device)
        if key not in _SAM2:
            _SAM2[key] = load_sam2_predictor(c.checkpoint, c.model_cfg, c.device)
        state = make_tracker("sam2", segmenter or _segmenter(c.segmenter, c.segmenter_checkpoint), track_config(c),
                             sam2={"predictor": _SAM2[key]})
        return state, state.reset(frame.rgb, grounding.mask_ref, masks)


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
    rule ``post_warp``. ``mode`` (input) overrides the config's; ``alignment``: the settings of the after-state
    re-alignment (default: AlignConfig's)."""

    version = "3"  # 3: the depth ranking (post_depth); 2: the post-condition follows post_warp
    seeded = False
    inputs = {"reference": VisualReference, "masks": EntityMasks, "grounding": Grounding, "mode": str,
              "alignment": AlignConfig, "depth_m": np.ndarray}
    optional_inputs = frozenset({"grounding", "mode", "alignment", "depth_m"})
    outputs = {"condition": Condition}
    Config = VisualOptions

    def run(self, ctx: Any, reference: VisualReference, masks: EntityMasks, grounding: Grounding | None = None,
            mode: str | None = None, alignment: AlignConfig | None = None,
            depth_m: np.ndarray | None = None) -> dict[str, Any]:
        c = self.config
        vc = verify_config(c)
        mode = mode or c.mode
        if mode == "pre":
            cond, _ = check_precondition(reference, masks, grounding, vc)
        elif mode == "post":
            if grounding is None:
                _, grounding = check_precondition(reference, masks, None, vc)
            cond = visual_postcondition(reference, masks, grounding, vc, c.post_warp, alignment, depth_m)
        else:
            raise ValueError(f"verification.visual: mode must be 'pre' or 'post', got {mode!r}")
        return {"condition": cond}


@register("verification.oracle")
class OracleVerificationStage(Stage):
    """Ground truth from the simulator (privileged): ``engaged`` = the world's ``engaged()``; ``mode`` (input)
    overrides the config's."""

    version = "1"
    seeded = False
    cacheable = False
    inputs = {"step": PlanStep, "engaged": dict, "mode": str}
    optional_inputs = frozenset({"mode"})
    outputs = {"condition": Condition}
    Config = OracleVerifyOptions

    def run(self, ctx: Any, step: PlanStep, engaged: dict, mode: str | None = None) -> dict[str, Any]:
        mode = mode or self.config.mode
        if mode not in ("pre", "post"):
            raise ValueError(f"verification.oracle: mode must be 'pre' or 'post', got {mode!r}")
        expected = step.before if mode == "pre" else step.after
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


@register("bench.track_frames")
class TrackFramesStage(Stage):
    """Recorded frames of an approach with the step's grounding and first masks, for the per-cycle engine
    benchmark (``bench.engine_loop``)."""

    version = "1"
    seeded = False
    cacheable = False
    outputs = {"frames": list, "grounding": Grounding, "masks": EntityMasks}
    Config = BenchConfig  # frames, size (repeats unused)

    def run(self, ctx: Any) -> dict[str, Any]:
        from brickcraft.perception.bench import tracking_inputs

        return tracking_inputs(self.config.frames, self.config.size)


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
register_dataclasses("perception", StageCall)  # a phase of the pipeline (its config: a registered dataclass)

#: The built-in stage of each phase when a recipe selects none.
DEFAULT_PHASES = {"segmentation": "segmentation.unet", "alignment": "alignment.ecc", "tracking": "tracking.reseg",
                  "overlay": "overlay.dim", "verification": "verification.visual"}


def phase(group: str, spec: Mapping[str, Any] | None) -> StageCall:
    """``group``'s phase from an option dict (``_stage_`` + fields, as in ``stages/<group>/``; empty: the default
    stage), checked against the ports of :data:`~brickcraft.perception.pipeline.PHASES` (raises
    ``ConfigKeyError``, a ValueError naming the group or key, the ports and the stages that fit)."""
    ports = PHASES[group]
    return resolve_call(group, spec or {"_stage_": DEFAULT_PHASES[group]}, ports.offers, ports.needs)


def fitting_stages(group: str) -> list[str]:
    """Registered ``<group>.*`` stages whose ports fit ``group``'s phase."""
    return fitting(group, PHASES[group].offers, PHASES[group].needs)


def perception_config(segmentation: Mapping | None = None, alignment: Mapping | None = None,
                      tracking: Mapping | None = None, overlay: Mapping | None = None,
                      verification: Mapping | None = None, render: RenderConfig | None = None,
                      track_every: int = 1, sheets: bool = True, unet_checkpoint: str = "") -> PerceptionConfig:
    """The perception pipeline from option dicts (``_stage_`` + fields; a missing group takes
    :data:`DEFAULT_PHASES`). ``unet_checkpoint``: weights for ``segmentation.unet`` when its own ``checkpoint``
    is empty (a path, or a file name in ``brickcraft/perception/weights/``; "" = the committed ``unet_seg.pt``)."""
    given = {"segmentation": segmentation, "alignment": alignment, "tracking": tracking, "overlay": overlay,
             "verification": verification}
    phases = {g: phase(g, spec) for g, spec in given.items()}
    seg = phases["segmentation"]
    if seg.stage == "segmentation.unet" and not seg.config.checkpoint and unet_checkpoint:
        phases["segmentation"] = StageCall(seg.stage, dataclasses.replace(
            seg.config, checkpoint=str(resolve_weights(unet_checkpoint, "perception"))))
    if int(track_every) < 1:
        raise ConfigKeyError("track_every", f"perception: track_every must be >= 1, got {track_every}")
    return PerceptionConfig(phases, render=render or RenderConfig(), track_every=int(track_every), sheets=sheets)


def oracle_config(**kw: Any) -> PerceptionConfig:
    """The simulator-state pipeline (privileged): oracle segmentation, tracking and verification (ECC still runs)."""
    return perception_config({"_stage_": "segmentation.oracle"}, None, {"_stage_": "tracking.oracle"}, None,
                             {"_stage_": "verification.oracle"}, **kw)


@dataclass
class PipelineStageConfig:
    """The five perception groups' selected options (``_stage_`` + fields each; {} = the default stage): any
    registered stage whose ports fit the phase (:data:`brickcraft.perception.pipeline.PHASES`). ``track_every``
    (track + overlay every N control cycles) / ``sheets`` (per-step picture sheets) / ``unet_checkpoint``
    (weights for ``segmentation.unet`` when its option leaves ``checkpoint`` empty: a path or a file name in
    ``brickcraft/perception/weights/``)."""

    segmentation: dict = field(default_factory=dict)
    alignment: dict = field(default_factory=dict)
    tracking: dict = field(default_factory=dict)
    overlay: dict = field(default_factory=dict)
    verification: dict = field(default_factory=dict)
    track_every: int = 1
    sheets: bool = True
    unet_checkpoint: str = ""

    def __post_init__(self) -> None:
        for g in PHASES:
            v = getattr(self, g)
            setattr(self, g, dict(v) if v else {})
        # resolves (and so checks) every phase's stage, ports and keys: a wrong one fails validation
        self.built = perception_config(self.segmentation, self.alignment, self.tracking, self.overlay,
                                       self.verification, track_every=self.track_every, sheets=self.sheets,
                                       unet_checkpoint=self.unet_checkpoint)


@register("perception.pipeline")
class PerceptionPipelineStage(Stage):
    """The perception pipeline (a phase stage per group: segmentation, alignment, tracking, overlay,
    verification) for ``sim.execute_plan``'s ``perception`` input; the executor builds the live pipeline in its
    own world."""

    version = "3"  # 3: the phases are registered stages called through their ports
    seeded = False
    outputs = {"perception": PerceptionConfig}
    Config = PipelineStageConfig
    # U-Net weights named in the selected options ('unet_checkpoint' is checked by the config itself)
    input_files = {"segmentation.checkpoint": "file", "tracking.checkpoint": "file"}

    def run(self, ctx: Any) -> dict[str, Any]:
        built = self.config.built
        log = _log(ctx)
        if log is not None:
            log.info("perception: %s%s", built.label, " (privileged: an oracle phase reads the simulator)"
                     if built.privileged else "")
        return {"perception": built}
