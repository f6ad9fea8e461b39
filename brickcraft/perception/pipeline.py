"""Execution by pixels: the perception pipeline that grounds, tracks, overlays and verifies each plan step.

Per plan step (:meth:`PerceptionPipeline.before_skill`): render the expected state from the nominal camera,
segment the live workspace frame, ECC-align the rendered structure onto it (-> M_ref) and check the visual
pre-condition. Every control cycle (:meth:`~PerceptionPipeline.on_cycle`): track {M_ref, M_grip, M_tgt} and
overlay them -> the situated manual. After the skill (:meth:`~PerceptionPipeline.after_skill`): the visual
post-condition, which decides whether the step is retried. A grounding failure or a failed pre-condition
raises :class:`brickcraft.perception.types.PerceptionError` (the step is classified ``perception``), never a crash.

``oracle`` options read the simulator (segmentation buffer, ``World.engaged()``): with
``segmentation=oracle tracking=oracle verification=oracle`` the pipeline decides as the simulator-state runner
does (a failed ECC grounding is then only counted, since the oracle tracker takes M_ref from the buffer).

:func:`perception_config` builds the picklable :class:`PerceptionConfig` from the five option dicts of a recipe
(``_stage_`` + fields); unknown options and keys raise ``ValueError`` naming them.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from brickcraft.paths import resolve_weights
from brickcraft.perception.alignment import AlignConfig, align_reference
from brickcraft.perception.overlay import BBoxOptions, DimOptions, make_overlay
from brickcraft.perception.render import ReferenceRenderer, RenderConfig
from brickcraft.perception.segmentation import ColorConfig, fill_structure_holes, segment_color, segment_oracle
from brickcraft.perception.sheet import save_png, step_sheet
from brickcraft.perception.tracking import Sam2Options, TrackOptions, load_sam2_predictor, make_tracker, track_config
from brickcraft.perception.types import Condition, EntityMasks, Grounding, SituatedManual, VisualReference
from brickcraft.perception.unet_config import UNetOptions
from brickcraft.perception.verification import OracleVerifyOptions, VerifyConfig, check_oracle, check_postcondition, \
    check_precondition, rank_placement


@dataclass
class NoOptions:
    pass


@dataclass
class VisualOptions(VerifyConfig):
    """Visual verification thresholds; ``mode`` (pre/post): what the ``verification.visual`` stage checks (the
    pipeline checks both).

    ``post_warp``: which warp maps the rendered after-state into the after-image: ``step`` (the step's
    grounding, as ``check_postcondition``), ``after`` (a fresh ECC alignment of the rendered after-structure
    onto the after-image) or ``either`` (accept when one of the two passes; the pipeline's default: in the
    loop the step warp falsely rejected 32 of 186 correct placements, ``either`` none; on randomized steps it
    accepts more one-stud-off bricks, see docs/pixels.md). With either warp the ranking check
    (``post_rank``, :func:`~brickcraft.perception.verification.rank_placement`) runs with the step's warp.
    """

    mode: str = "post"
    post_warp: str = "either"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.post_warp not in POST_WARPS:
            raise ValueError(f"verification.visual: post_warp must be one of {', '.join(POST_WARPS)}, "
                             f"got {self.post_warp!r}")


_LOG = logging.getLogger("brickcraft.perception")

POST_WARPS = ("step", "after", "either")


def visual_postcondition(ref: VisualReference, observed: EntityMasks, grounding: Grounding,
                         cfg: VerifyConfig | None = None, post_warp: str = "step",
                         align_cfg: AlignConfig | None = None) -> Condition:
    """The visual post-condition with the warp chosen by ``post_warp`` (see :class:`VisualOptions`).

    ``after`` / ``either`` re-align the rendered after-structure onto the observed structure (gripper and held
    brick ignored): the step's grounding was fitted to the structure *before* the step, and its warp errs by a
    few pixels at a new layer when the real camera differs from the nominal one (parallax).
    """
    if post_warp not in POST_WARPS:
        raise ValueError(f"post_warp must be one of {', '.join(POST_WARPS)}, got {post_warp!r}")
    cfg = cfg or VerifyConfig()
    first = check_postcondition(ref, observed, grounding, cfg) if post_warp != "after" else None
    if post_warp == "step" or (first is not None and first.ok):
        return first
    g2 = align_reference(ref.mask_str_after, ref.mask_tgt_after, observed.structure,
                         ignore=observed.gripper | observed.target, cfg=align_cfg)
    second = check_postcondition(ref, observed, g2, cfg, rank=False)
    second.details["warp"] = "after"
    if not g2.ok:
        second = Condition(False, second.score, f"after-state not grounded ({g2.reason})", second.details)
    elif second.ok and cfg.post_rank:
        # Rank with the step's warp: the after warp is fitted to the designed after-state and absorbs a
        # one-stud error (a warp shifted by a stud to fit a wrong brick makes that brick look right). Only an
        # ungrounded step (its warp is the centroid fallback) ranks with the after warp.
        r_ok, r_det = rank_placement(ref, observed, grounding.warp if grounding.ok else g2.warp, cfg)
        second.details.update(r_det)
        if not r_ok:
            second = Condition(False, second.score, f"{r_det['rank_best']} fits better "
                               f"({r_det['rank_best_score']:.2f} > designed {r_det['rank_designed']:.2f} + "
                               f"{cfg.post_rank_margin:.2f})", second.details)
    if first is not None and not second.ok:
        return Condition(False, max(first.score, second.score), f"step warp: {first.reason}; after warp: "
                         f"{second.reason}", {"step": first.details, "after": second.details})
    return second


def verify_config(opts: VerifyConfig) -> VerifyConfig:
    """The plain :class:`VerifyConfig` part of an options object."""
    return VerifyConfig(**{f.name: getattr(opts, f.name) for f in dataclasses.fields(VerifyConfig)})


#: group -> option name -> options dataclass
OPTIONS: dict[str, dict[str, type]] = {
    "segmentation": {"oracle": NoOptions, "color": ColorConfig, "unet": UNetOptions},
    "alignment": {"ecc": AlignConfig},
    "tracking": {"reseg": TrackOptions, "flow": TrackOptions, "oracle": TrackOptions, "sam2": Sam2Options},
    "overlay": {"dim": DimOptions, "bbox": BBoxOptions, "none": NoOptions},
    "verification": {"visual": VisualOptions, "oracle": OracleVerifyOptions},
}


@dataclass
class PerceptionConfig:
    """The whole perception pipeline (picklable): one option name + its settings per group.

    Attributes:
        track_every: track + overlay every N control cycles (1 = every cycle; each costs one render).
        sheets: write ``sheets/step_XX.png`` per plan step (when the pipeline has a ``sheets_dir``).
    """

    segmentation: str = "unet"
    segmentation_opts: Any = field(default_factory=UNetOptions)
    alignment: str = "ecc"
    alignment_opts: AlignConfig = field(default_factory=AlignConfig)
    tracking: str = "reseg"
    tracking_opts: TrackOptions = field(default_factory=TrackOptions)
    overlay: str = "dim"
    overlay_opts: Any = field(default_factory=DimOptions)
    verification: str = "visual"
    verification_opts: Any = field(default_factory=VisualOptions)
    render: RenderConfig = field(default_factory=RenderConfig)
    track_every: int = 1
    sheets: bool = True

    @property
    def label(self) -> str:
        return (f"segmentation={self.segmentation} alignment={self.alignment} tracking={self.tracking} "
                f"overlay={self.overlay} verification={self.verification}")


def _options(group: str, spec: Mapping[str, Any] | None) -> tuple[str, Any]:
    """(option name, options dataclass) from ``{"_stage_": "<group>.<name>", **fields}``."""
    known = OPTIONS[group]
    spec = dict(spec or {})
    stage = str(spec.pop("_stage_", ""))
    name = stage.split(".", 1)[1] if stage.startswith(group + ".") else stage
    if name not in known:
        raise ValueError(f"perception {group}: unknown option {stage!r}; known: "
                         f"{', '.join(f'{group}.{k}' for k in known)}")
    cls = known[name]
    valid = {f.name: f for f in dataclasses.fields(cls)}
    bad = [k for k in spec if k not in valid]
    if bad:
        raise ValueError(f"perception {group}.{name}: unknown key(s) {', '.join(map(repr, bad))}; valid keys: "
                         f"{', '.join(valid) or '(none)'}")
    kw = {}
    for k, v in spec.items():
        default = valid[k].default
        if isinstance(v, list) and isinstance(default, tuple):
            v = tuple(v)
        kw[k] = v
    return name, cls(**kw)


def perception_config(segmentation: Mapping | None = None, alignment: Mapping | None = None,
                      tracking: Mapping | None = None, overlay: Mapping | None = None,
                      verification: Mapping | None = None, render: RenderConfig | None = None,
                      track_every: int = 1, sheets: bool = True, unet_checkpoint: str = "") -> PerceptionConfig:
    """Build a :class:`PerceptionConfig` from option dicts (``_stage_`` + fields, as in ``stages/<group>/``).

    A missing group takes the default option (unet / ecc / reseg / dim / visual). ``unet_checkpoint``: weights
    for the ``unet`` option when its own ``checkpoint`` is empty (a path, or a file name in
    ``brickcraft/perception/weights/``; "" = the committed ``unet_seg.pt``).
    """
    defaults = {"segmentation": "segmentation.unet", "alignment": "alignment.ecc", "tracking": "tracking.reseg",
                "overlay": "overlay.dim", "verification": "verification.visual"}
    given = {"segmentation": segmentation, "alignment": alignment, "tracking": tracking, "overlay": overlay,
             "verification": verification}
    kw: dict[str, Any] = {}
    for g, spec in given.items():
        spec = dict(spec) if spec else {"_stage_": defaults[g]}
        kw[g], kw[f"{g}_opts"] = _options(g, spec)
    if kw["segmentation"] == "unet" and not kw["segmentation_opts"].checkpoint and unet_checkpoint:
        kw["segmentation_opts"].checkpoint = str(resolve_weights(unet_checkpoint, "perception"))
    if int(track_every) < 1:
        raise ValueError(f"perception: track_every must be >= 1, got {track_every}")
    return PerceptionConfig(**kw, render=render or RenderConfig(), track_every=int(track_every), sheets=sheets)


def oracle_config(**kw) -> PerceptionConfig:
    """The simulator-state pipeline: oracle segmentation, tracking and verification (ECC still runs)."""
    return perception_config({"_stage_": "segmentation.oracle"}, None, {"_stage_": "tracking.oracle"}, None,
                             {"_stage_": "verification.oracle"}, **kw)


def label_image(masks: EntityMasks) -> np.ndarray:
    """uint8[H,W,3] colour picture of the masks: structure grey, reference cyan, gripper magenta, target yellow."""
    out = np.zeros((*masks.shape, 3), np.uint8)
    out[masks.structure] = (150, 150, 150)
    if masks.reference is not None:
        out[masks.reference] = (0, 230, 230)
    out[masks.gripper] = (230, 0, 230)
    out[masks.target] = (240, 220, 0)
    return out


@dataclass
class StepPerception:
    """What the pipeline saw for the current plan step."""

    step_id: int
    reference: VisualReference
    frame_rgb: np.ndarray
    masks: EntityMasks
    grounding: Grounding
    pre: Condition
    manual: SituatedManual
    post: Condition | None = None


class PerceptionPipeline:
    """Grounding, tracking, overlay and verification for :func:`brickcraft.execution.step.run_step`.

    Hooks used by the runner: ``before_skill(world, step)`` (raises ``PerceptionError``), ``on_cycle(world,
    step, obs, action)``, ``after_skill(world, step, truth_failure) -> bool`` (visual post-condition verdict).

    Args:
        cfg: the pipeline's options.
        sheets_dir: folder for ``step_XX.png`` picture sheets (None: none).
        error: the exception class raised on grounding failures (default ``types.PerceptionError``).
    """

    def __init__(self, cfg: PerceptionConfig | None = None, sheets_dir: str | Path | None = None,
                 error: type[Exception] | None = None) -> None:
        self.cfg = cfg or PerceptionConfig()
        self.sheets_dir = Path(sheets_dir) if sheets_dir is not None and self.cfg.sheets else None
        if error is None:
            from brickcraft.perception.types import PerceptionError as error
        self.error = error
        self._renderer: ReferenceRenderer | None = None
        self._refs: dict[Any, VisualReference] = {}
        self._seg_fn: Callable[[np.ndarray], EntityMasks] | None = None
        self._sam2 = None  # the SAM 2 predictor (tracking=sam2), loaded once
        self._frame = None
        self._world = None
        self._step = None
        self.tracker = None
        self.current: StepPerception | None = None
        self.last_frame = None
        self._last_t = None
        self.last_masks: EntityMasks | None = None
        self.last_manual: SituatedManual | None = None
        self._sheet_manual: SituatedManual | None = None
        self._cycle = 0
        self.stats = {"groundings": 0, "grounded": 0, "pre_checks": 0, "pre_fail": 0, "post_checks": 0,
                      "post_reject": 0, "post_false_accept": 0, "post_false_reject": 0, "post_truth_ok": 0,
                      "post_truth_fail": 0, "frames": 0, "track_s": 0.0, "ground_s": 0.0}
        self.grounding_reasons: list[str] = []

    # -- resources ------------------------------------------------------------------------------------------------
    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> "PerceptionPipeline":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _reference(self, step) -> VisualReference:
        key = getattr(step, "step_id", id(step))
        if key not in self._refs:
            if self._renderer is None:
                self._renderer = ReferenceRenderer(self.cfg.render)
            self._refs[key] = self._renderer.render_plan_step(step)
        return self._refs[key]

    def _segmenter(self) -> Callable[[np.ndarray], EntityMasks]:
        if self._seg_fn is None:
            c = self.cfg
            if c.segmentation == "unet":
                from brickcraft.perception.unet import UNetSegmenter

                unet = UNetSegmenter(c.segmentation_opts.checkpoint or None, threads=c.segmentation_opts.threads)
                fill = int(c.segmentation_opts.fill_holes_px)
                self._seg_fn = (lambda rgb: fill_structure_holes(unet(rgb), fill)) if fill > 0 else unet
            elif c.segmentation == "color":
                opts = c.segmentation_opts
                self._seg_fn = lambda rgb: segment_color(rgb, opts)
            else:  # oracle: the current frame's segmentation buffer
                self._seg_fn = lambda rgb: self._oracle_masks(self._world, self._frame)
        return self._seg_fn

    @staticmethod
    def _ids(world, step) -> dict:
        held = world.held
        structure = [world.bodies[b] for b in world.engaged() if b in world.bodies and world.bodies[b] != held]
        ref = world.bodies.get(step.ref.id) if getattr(step, "ref", None) is not None else None
        return {"structure": structure, "gripper": [world.robot.body],
                "target": [held] if held is not None else [], "reference": ref}

    def _oracle_masks(self, world, frame) -> EntityMasks:
        ids = self._ids(world, self._step)
        return segment_oracle(frame.seg, ids["structure"], ids["gripper"], ids["target"])

    def _observe(self, world):
        self._world = world
        self._frame = world.render("workspace")
        return self._frame

    def _segment(self, frame) -> EntityMasks:
        return self._segmenter()(frame.rgb)

    def _overlay(self, rgb: np.ndarray, masks: EntityMasks) -> SituatedManual:
        return make_overlay(self.cfg.overlay, rgb, masks, **dataclasses.asdict(self.cfg.overlay_opts))

    # -- hooks ----------------------------------------------------------------------------------------------------
    def before_skill(self, world, step) -> StepPerception:
        """Ground the step in the live workspace frame and check the pre-condition (raises PerceptionError)."""
        t0 = time.perf_counter()
        c = self.cfg
        self._step = step
        frame = self._observe(world)
        h, w = frame.rgb.shape[:2]
        if (c.render.height, c.render.width) != (h, w):  # render at the world's camera resolution
            self.cfg = c = dataclasses.replace(c, render=dataclasses.replace(c.render, width=w, height=h))
            self.close()
            self._refs.clear()
        ref = self._reference(step)
        masks = self._segment(frame)
        g = align_reference(ref.mask_str, ref.mask_ref, masks.structure, ignore=masks.gripper | masks.target,
                            cfg=c.alignment_opts)
        self.stats["groundings"] += 1
        self.stats["grounded"] += int(g.ok)
        if not g.ok:
            self.grounding_reasons.append(g.reason)
        if c.verification == "visual":
            pre, _ = check_precondition(ref, masks, g, verify_config(c.verification_opts))
        else:
            pre = check_oracle(world.engaged(), step.before)
        opts = c.tracking_opts
        tcfg = track_config(opts)
        if c.tracking == "oracle":
            ids = self._ids(world, step)
            self.tracker = make_tracker("oracle", cfg=tcfg, structure_ids=ids["structure"],
                                        gripper_ids=ids["gripper"], target_ids=ids["target"],
                                        ref_id=ids["reference"])
            self.tracker.reset(frame.rgb, g.mask_ref)
            tracked = self.tracker.update(frame.rgb, frame.seg)
        else:
            sam2 = None
            if c.tracking == "sam2":
                if self._sam2 is None:
                    self._sam2 = load_sam2_predictor(opts.checkpoint, opts.model_cfg, opts.device)
                sam2 = {"predictor": self._sam2}
            self.tracker = make_tracker(c.tracking, self._segmenter(), tcfg, sam2=sam2)
            tracked = self.tracker.reset(frame.rgb, g.mask_ref, masks)
        manual = self._overlay(frame.rgb, tracked)
        self.current = StepPerception(step.step_id, ref, frame.rgb, masks, g, pre, manual)
        self.last_frame, self.last_masks, self.last_manual = frame, tracked, manual
        self._sheet_manual = manual
        self._cycle = 0
        self.stats["ground_s"] += time.perf_counter() - t0
        if not g.ok and c.tracking != "oracle":
            raise self.error(f"step {step.step_id}: grounding failed ({g.reason})")
        self.stats["pre_checks"] += 1
        if not pre.ok:
            self.stats["pre_fail"] += 1
            _LOG.info("step %s: pre-condition rejected: %s %s", step.step_id, pre.reason, pre.details)
            self._write_sheet(step)
            raise self.error(f"step {step.step_id}: pre-condition failed ({pre.reason})")
        return self.current

    def on_cycle(self, world, step, obs, action) -> None:
        """Track the masks and overlay them on this cycle's workspace frame (every ``track_every`` cycles)."""
        if self.tracker is None or self.current is None:
            return
        self._cycle += 1
        if self._cycle % self.cfg.track_every:
            return
        t0 = time.perf_counter()
        frame = obs.frames.get("workspace") if getattr(obs, "frames", None) else None
        self._world = world
        self._frame = frame = frame if frame is not None else world.render("workspace")
        masks = self.tracker.update(frame.rgb, frame.seg)
        manual = self._overlay(frame.rgb, masks)
        self.last_frame, self.last_masks, self.last_manual = frame, masks, manual
        self._last_t = getattr(world, "t", None)
        if getattr(action, "gripper", 0.0) >= 0.5:
            self._sheet_manual = manual  # the last manual while carrying the brick goes on the sheet
        self.stats["frames"] += 1
        self.stats["track_s"] += time.perf_counter() - t0

    def after_skill(self, world, step, truth_failure: str | None = None) -> bool:
        """The visual post-condition's verdict (``True`` = accept the step); counts it against the ground truth
        ``truth_failure`` (None = the simulator says the step succeeded)."""
        if self.current is None:
            raise RuntimeError("after_skill() before before_skill()")
        c = self.cfg
        frame = self._observe(world)
        if c.verification == "visual":
            masks = self._segment(frame)
            vo = c.verification_opts
            post = visual_postcondition(self.current.reference, masks, self.current.grounding, verify_config(vo),
                                        vo.post_warp, c.alignment_opts)
        else:
            post = check_oracle(world.engaged(), step.after)
        self.current.post = post
        if not post.ok:
            _LOG.info("step %s: post-condition rejected (truth: %s): %s", step.step_id, truth_failure or "ok",
                      post.reason)
        s = self.stats
        s["post_checks"] += 1
        s["post_reject"] += int(not post.ok)
        if truth_failure is None:
            s["post_truth_ok"] += 1
            s["post_false_reject"] += int(not post.ok)
        else:
            s["post_truth_fail"] += 1
            s["post_false_accept"] += int(post.ok)
        self._write_sheet(step)
        return bool(post.ok)

    # -- outputs --------------------------------------------------------------------------------------------------
    def _write_sheet(self, step) -> None:
        cur = self.current
        if self.sheets_dir is None or cur is None:
            return
        img = step_sheet(cur.reference, cur.frame_rgb, cur.grounding, self._sheet_manual or cur.manual)
        save_png(self.sheets_dir / f"step_{int(step.step_id):02d}.png", img)

    def frame_now(self, world):
        """The workspace frame tracked at the world's current time step (None if none: render it yourself)."""
        t = getattr(world, "t", None)
        return self.last_frame if self.last_frame is not None and t is not None and t == self._last_t else None

    def images(self) -> dict[str, np.ndarray]:
        """The latest tracked pictures for a recording: ``manual`` (situated manual), ``masks`` (label colours),
        ``reference`` (the step's rendered reference)."""
        out: dict[str, np.ndarray] = {}
        if self.last_manual is not None:
            out["manual"] = self.last_manual.rgb
        if self.last_masks is not None:
            out["masks"] = label_image(self.last_masks)
        if self.current is not None:
            out["reference"] = self.current.reference.rgb
        return out

    def metrics(self) -> dict[str, float]:
        """Flat ``perception/...`` headline numbers of everything seen so far."""
        s = self.stats
        n_ok, n_fail = s["post_truth_ok"], s["post_truth_fail"]
        out = {"perception/groundings": s["groundings"],
               "perception/grounded_rate": s["grounded"] / s["groundings"] if s["groundings"] else 1.0,
               "perception/pre_checks": s["pre_checks"], "perception/pre_fail": s["pre_fail"],
               "perception/post_checks": s["post_checks"], "perception/post_reject": s["post_reject"],
               "perception/post_false_reject": s["post_false_reject"],
               "perception/post_false_accept": s["post_false_accept"],
               "perception/post_truth_ok": n_ok, "perception/post_truth_fail": n_fail,
               "perception/frames": s["frames"],
               "perception/track_ms": 1000.0 * s["track_s"] / s["frames"] if s["frames"] else 0.0,
               "perception/ground_ms": 1000.0 * s["ground_s"] / s["groundings"] if s["groundings"] else 0.0}
        if n_ok:
            out["perception/post_false_reject_rate"] = s["post_false_reject"] / n_ok
        if n_fail:
            out["perception/post_false_accept_rate"] = s["post_false_accept"] / n_fail
        return out
