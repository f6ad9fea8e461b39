"""Execution by pixels: the perception pipeline that grounds, tracks, overlays and verifies each plan step.

Per plan step (:meth:`PerceptionPipeline.before_skill`): render the expected state from the nominal camera,
segment the live workspace frame, ECC-align the rendered structure onto it (-> M_ref) and check the visual
pre-condition. Every control cycle (:meth:`~PerceptionPipeline.on_cycle`): track {M_ref, M_grip, M_tgt} and
overlay them -> the situated manual. After the skill (:meth:`~PerceptionPipeline.after_skill`): the visual
post-condition, which decides whether the step is retried. A grounding failure or a failed pre-condition
raises :class:`brickcraft.perception.types.PerceptionError` (the step is classified ``perception``), never a crash.

Each phase (segmentation, alignment, tracking, overlay, verification) is a registered stage called through its
ports (:class:`Phase`): :data:`PHASES` says what the loop offers each phase and what it reads back, so any stage
whose ports fit can be selected, also one from another package. The phases are resolved from the recipe's
config groups by the engine adapter (``brickcraft.perception.stages.perception_config``); this module never
sees the registry.

Stages that take a privileged input (:data:`PRIVILEGED_PORTS`: body ids for the segmentation buffer,
``World.engaged()``) are the oracles: with ``segmentation=oracle tracking=oracle verification=oracle`` the
pipeline decides as the simulator-state runner does (a failed ECC grounding is then only counted, since the
oracle tracker takes M_ref from the buffer).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Protocol

import numpy as np

from brickcraft.perception.alignment import AlignConfig, align_reference
from brickcraft.perception.render import ReferenceRenderer, RenderConfig
from brickcraft.perception.sheet import save_png, step_sheet
from brickcraft.perception.types import Condition, EntityMasks, Grounding, SituatedManual, VisualReference
from brickcraft.perception.verification import VerifyConfig, check_postcondition, rank_with_depth
from brickcraft.reasoning.plan import PlanStep
from brickcraft.sim.camera import Frame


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
                         align_cfg: AlignConfig | None = None, depth_m: np.ndarray | None = None) -> Condition:
    """The visual post-condition with the warp chosen by ``post_warp`` (see :class:`VisualOptions`).

    ``after`` / ``either`` re-align the rendered after-structure onto the observed structure (gripper and held
    brick ignored): the step's grounding was fitted to the structure *before* the step, and its warp errs by a
    few pixels at a new layer when the real camera differs from the nominal one (parallax). ``depth_m``: the
    observed workspace depth for the depth checks (``cfg.post_depth``), always with the step's warp.
    """
    if post_warp not in POST_WARPS:
        raise ValueError(f"post_warp must be one of {', '.join(POST_WARPS)}, got {post_warp!r}")
    cfg = cfg or VerifyConfig()
    first = check_postcondition(ref, observed, grounding, cfg, depth_m=depth_m) if post_warp != "after" \
        else None
    if post_warp == "step" or (first is not None and first.ok):
        return first
    g2 = align_reference(ref.mask_str_after, ref.mask_tgt_after, observed.structure,
                         ignore=observed.gripper | observed.target, cfg=align_cfg)
    second = check_postcondition(ref, observed, g2, cfg, rank=False, depth_m=depth_m,
                                 rank_warp=grounding.warp if grounding.ok else g2.warp)
    second.details["warp"] = "after"
    if not g2.ok:
        second = Condition(False, second.score, f"after-state not grounded ({g2.reason})", second.details)
    elif second.ok and cfg.post_rank:
        # Rank with the step's warp: the after warp is fitted to the designed after-state and absorbs a
        # one-stud error (a warp shifted by a stud to fit a wrong brick makes that brick look right). Only an
        # ungrounded step (its warp is the centroid fallback) ranks with the after warp.
        r_ok, r_det, r_reason = rank_with_depth(ref, observed, grounding.warp if grounding.ok else g2.warp, cfg,
                                                skip=("missing",) if second.details.get("silhouette_blind") else (),
                                                depth_m=depth_m)
        second.details.update(r_det)
        if not r_ok:
            second = Condition(False, second.score, r_reason, second.details)
    if first is not None and not second.ok:
        return Condition(False, max(first.score, second.score), f"step warp: {first.reason}; after warp: "
                         f"{second.reason}", {"step": first.details, "after": second.details})
    return second


def verify_config(opts: VerifyConfig) -> VerifyConfig:
    """The plain :class:`VerifyConfig` part of an options object."""
    return VerifyConfig(**{f.name: getattr(opts, f.name) for f in dataclasses.fields(VerifyConfig)})


@dataclass(frozen=True)
class PhasePorts:
    """What the loop offers a phase's stage (input port -> type) and what it reads back (output port -> type)."""

    offers: dict[str, Any]
    needs: dict[str, Any]


#: The phases of a plan step. A stage fits a phase when each of its required inputs is offered (the loop passes
#: only the ports the stage declares) and it gives the needed outputs. ``tracking``: ``state`` is the stage's
#: own tracker state (None on the step's first frame), ``segmenter`` the loop's segmentation phase as
#: ``rgb -> EntityMasks``; ``verification``: ``mode`` is ``pre`` or ``post``, ``alignment`` the alignment
#: phase's settings when it is ECC (for a fresh alignment of the after-state), ``depth_m`` the frame's
#: float32[H,W] workspace depth (metres along the view axis; the post-condition's depth ranking).
PHASES: dict[str, PhasePorts] = {
    "segmentation": PhasePorts({"frame": Frame, "ids": dict}, {"masks": EntityMasks}),
    "alignment": PhasePorts({"reference": VisualReference, "masks": EntityMasks}, {"grounding": Grounding}),
    "tracking": PhasePorts({"frame": Frame, "grounding": Grounding, "masks": EntityMasks, "state": Any,
                            "ids": dict, "segmenter": Any}, {"masks": EntityMasks, "state": Any}),
    "overlay": PhasePorts({"frame": Frame, "masks": EntityMasks}, {"manual": SituatedManual}),
    "verification": PhasePorts({"reference": VisualReference, "masks": EntityMasks, "grounding": Grounding,
                                "mode": str, "alignment": AlignConfig, "step": PlanStep, "engaged": dict,
                                "depth_m": np.ndarray},
                               {"condition": Condition}),
}

#: Offered inputs that read the simulator: a stage taking one is an oracle (privileged).
PRIVILEGED_PORTS = frozenset({"ids", "engaged"})


class Phase(Protocol):
    """A phase's stage as the pipeline calls it: ``phase(**offered)`` passes the offered inputs that the stage
    declares (``inputs``) and returns its outputs by port name."""

    stage: str  # the registered stage name
    config: Any  # the stage's Config instance

    @property
    def inputs(self) -> frozenset[str]: ...

    def __call__(self, **offered: Any) -> dict[str, Any]: ...


@dataclass
class PerceptionConfig:
    """The whole perception pipeline (picklable): one phase per group of :data:`PHASES`.

    Attributes:
        phases: group -> :class:`Phase` (built by ``brickcraft.perception.stages.perception_config``).
        track_every: track + overlay every N control cycles (1 = every cycle; each costs one render).
        sheets: write ``sheets/step_XX.png`` per plan step (when the pipeline has a ``sheets_dir``).
    """

    phases: dict[str, Any] = field(default_factory=dict)
    render: RenderConfig = field(default_factory=RenderConfig)
    track_every: int = 1
    sheets: bool = True

    def stage(self, group: str) -> str:
        """The registered stage name of ``group``'s phase ("" when none is set)."""
        ph = self.phases.get(group)
        return str(ph.stage) if ph is not None else ""

    @property
    def privileged(self) -> bool:
        """True when a phase reads the simulator (an oracle stage)."""
        return any(set(ph.inputs) & PRIVILEGED_PORTS for ph in self.phases.values())

    @property
    def label(self) -> str:
        return " ".join(f"{g}={self.stage(g)}" for g in PHASES)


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

    Hooks used by the runner, each on an :class:`~brickcraft.sim.interface.Observation` with the ``workspace``
    view and the step's :class:`~brickcraft.sim.interface.StepContext` (never the world): ``before_skill(ctx, obs)``
    (raises ``PerceptionError``), ``on_cycle(obs, action) -> SituatedManual`` (the situated manual of this frame,
    which the runner hands to the policy), ``after_skill(ctx, obs, truth_failure) -> bool`` (visual post-condition
    verdict). Oracle phases (:attr:`needs_privileged`) also get the runner's privileged handle
    (:class:`~brickcraft.sim.privileged.Privileged`) as ``privileged=``.

    Args:
        cfg: the pipeline's options.
        sheets_dir: folder for ``step_XX.png`` picture sheets (None: none).
        error: the exception class raised on grounding failures (default ``types.PerceptionError``).
    """

    def __init__(self, cfg: PerceptionConfig | None = None, sheets_dir: str | Path | None = None,
                 error: type[Exception] | None = None) -> None:
        self.cfg = cfg or PerceptionConfig()
        missing = [g for g in PHASES if g not in self.cfg.phases]
        if missing:
            raise ValueError(f"perception pipeline: no phase for {', '.join(missing)} (build the config with "
                             "brickcraft.perception.stages.perception_config)")
        self.phases: dict[str, Phase] = dict(self.cfg.phases)
        self.sheets_dir = Path(sheets_dir) if sheets_dir is not None and self.cfg.sheets else None
        if error is None:
            from brickcraft.perception.types import PerceptionError as error
        self.error = error
        self._renderer: ReferenceRenderer | None = None
        self._refs: dict[Any, VisualReference] = {}
        self._seg_fn: Callable[[np.ndarray], EntityMasks] | None = None
        self._frame = None
        self._priv = None  # the privileged handle of the current hook call (oracle phases only)
        self._step = None
        self.tracker = None  # the tracking phase's state for the current step (None before the first grounding)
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
        """The segmentation phase as ``rgb -> EntityMasks`` (what the trackers re-segment with)."""
        if self._seg_fn is None:
            def seg(rgb: np.ndarray) -> EntityMasks:
                frame = self._frame
                if frame is None or frame.rgb is not rgb:  # a tracker's own image: same camera, other pixels
                    frame = dataclasses.replace(frame, rgb=rgb) if frame is not None else Frame(rgb, None, None, None)
                return self._segment(frame)

            self._seg_fn = seg
        return self._seg_fn

    @property
    def needs_privileged(self) -> bool:
        """True when a phase is an oracle: the runner then passes its privileged handle to every hook."""
        return bool(self.cfg.privileged)

    def _privileged(self):
        if self._priv is None:
            raise RuntimeError("perception: an oracle phase needs the privileged handle (the runner passes "
                               "privileged= when needs_privileged is true)")
        return self._priv

    def _offer(self, group: str, **offered: Any) -> dict[str, Any]:
        """Call ``group``'s phase with the offered inputs, adding the privileged ones only when it takes them."""
        ph = self.phases[group]
        if "ids" in ph.inputs:
            offered["ids"] = self._privileged().body_ids(self._step)
        if "engaged" in ph.inputs:
            offered["engaged"] = self._privileged().engaged()
        return ph(**offered)

    def _observe(self, obs, privileged) -> Frame:
        """This call's workspace frame (kept for the oracle segmenter) and privileged handle."""
        frame = obs.frames.get("workspace")
        if frame is None:
            raise KeyError("perception: the observation lacks the workspace view (the runner renders views)")
        self._priv = privileged
        self._frame = frame
        return frame

    def _segment(self, frame) -> EntityMasks:
        return self._offer("segmentation", frame=frame)["masks"]

    def _align(self, ref: VisualReference, masks: EntityMasks) -> Grounding:
        return self._offer("alignment", reference=ref, masks=masks)["grounding"]

    def _verify(self, mode: str, step, ref: VisualReference, masks: EntityMasks | None,
                grounding: Grounding) -> Condition:
        align = self.phases["alignment"].config
        depth = getattr(self._frame, "depth_m", None)
        return self._offer("verification", mode=mode, step=step, reference=ref, masks=masks, grounding=grounding,
                           alignment=align if isinstance(align, AlignConfig) else None,
                           depth_m=depth)["condition"]

    def _track(self, frame, grounding: Grounding | None = None, masks: EntityMasks | None = None) -> EntityMasks:
        """Track the masks into ``frame`` (the step's first frame: ``grounding`` and ``masks`` given, new state)."""
        out = self._offer("tracking", frame=frame, grounding=grounding, masks=masks, state=self.tracker,
                          segmenter=self._segmenter())
        self.tracker = out["state"]
        return out["masks"]

    def _overlay(self, frame, masks: EntityMasks) -> SituatedManual:
        return self._offer("overlay", frame=frame, masks=masks)["manual"]

    # -- hooks ----------------------------------------------------------------------------------------------------
    def before_skill(self, ctx, obs, privileged=None, check: bool = True) -> StepPerception:
        """Ground the step in the observation's workspace frame and check the pre-condition (raises
        PerceptionError); ``check=False`` grounds only (no pre-condition: a runner that verifies nothing)."""
        t0 = time.perf_counter()
        c = self.cfg
        step = ctx.step
        self._step = step
        frame = self._observe(obs, privileged)
        h, w = frame.rgb.shape[:2]
        if (c.render.height, c.render.width) != (h, w):  # render at the world's camera resolution
            self.cfg = c = dataclasses.replace(c, render=dataclasses.replace(c.render, width=w, height=h))
            self.close()
            self._refs.clear()
        ref = self._reference(step)
        masks = self._segment(frame)
        g = self._align(ref, masks)
        self.stats["groundings"] += 1
        self.stats["grounded"] += int(g.ok)
        if not g.ok:
            self.grounding_reasons.append(g.reason)
        pre = self._verify("pre", step, ref, masks, g) if check else Condition(True, 1.0, "not checked")
        self.tracker = None  # a new step: the tracking phase starts from this grounding
        tracked = self._track(frame, g, masks)
        manual = self._overlay(frame, tracked)
        if isinstance(manual, SituatedManual):  # the grounding frame's manual carries M_ref (the servo's input)
            manual = dataclasses.replace(manual, mask_ref=np.asarray(g.mask_ref, dtype=bool))
        self.current = StepPerception(step.step_id, ref, frame.rgb, masks, g, pre, manual)
        self.last_frame, self.last_masks, self.last_manual = frame, tracked, manual
        self._sheet_manual = manual
        self._cycle = 0
        self.stats["ground_s"] += time.perf_counter() - t0
        if not g.ok and c.stage("tracking") != "tracking.oracle":
            raise self.error(f"step {step.step_id}: grounding failed ({g.reason})")
        if not check:
            return self.current
        self.stats["pre_checks"] += 1
        if not pre.ok:
            self.stats["pre_fail"] += 1
            _LOG.info("step %s: pre-condition rejected: %s %s", step.step_id, pre.reason, pre.details)
            self._write_sheet(step)
            raise self.error(f"step {step.step_id}: pre-condition failed ({pre.reason})")
        return self.current

    def on_cycle(self, obs, action=None, privileged=None) -> SituatedManual | None:
        """Track the masks and overlay them on this cycle's workspace frame (every ``track_every`` cycles).

        ``action``: the command that led to this frame (the sheet keeps the last manual while carrying). Returns
        the situated manual of the frame (the last one between ``track_every`` cycles; None before grounding).
        """
        if self.tracker is None or self.current is None:
            return None
        self._cycle += 1
        if self._cycle % self.cfg.track_every:
            return self.last_manual
        t0 = time.perf_counter()
        frame = self._observe(obs, privileged)
        masks = self._track(frame)
        manual = self._overlay(frame, masks)
        self.last_frame, self.last_masks, self.last_manual = frame, masks, manual
        self._last_t = obs.t
        if getattr(action, "gripper", 0.0) >= 0.5:
            self._sheet_manual = manual  # the last manual while carrying the brick goes on the sheet
        self.stats["frames"] += 1
        self.stats["track_s"] += time.perf_counter() - t0
        return manual

    def after_skill(self, ctx, obs, truth_failure: str | None = None, privileged=None) -> bool:
        """The visual post-condition's verdict (``True`` = accept the step) on the observation after the skill;
        counts it against the ground truth ``truth_failure`` (None = the simulator says the step succeeded)."""
        if self.current is None:
            raise RuntimeError("after_skill() before before_skill()")
        step = ctx.step
        frame = self._observe(obs, privileged)
        self._step = step
        masks = self._segment(frame) if "masks" in self.phases["verification"].inputs else None
        post = self._verify("post", step, self.current.reference, masks, self.current.grounding)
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

    def frame_now(self, t: int | None):
        """The workspace frame tracked at time step ``t`` (None if none: render it yourself)."""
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
