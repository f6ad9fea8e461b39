"""The learned assembly skill as a closed-loop policy of the execution loop.

:class:`LearnedPolicy` wraps a trained :class:`~brickcraft.skills.diffusion.DiffusionPolicy` (BrickCraft or
GI-DP) behind the loop's protocol (``reset(ctx, obs)``, ``act(obs) -> Action``, ``done``, ``views``, ``phase``).
It sees only what the observation contract allows (:mod:`brickcraft.sim.interface`): the
:class:`~brickcraft.sim.interface.StepContext` (the step's symbols, calibration, the rendered expected state) and
each cycle's :class:`~brickcraft.sim.interface.Observation`, never the world. Per skill execution:

* ``reset``: the controller's rules start from the arm's last commanded yaw (``obs.commanded``); GI-DP keeps the
  rendered after-state of the step (``ctx.expected``) as its goal image.
* ``act``: the BrickCraft variant reads the situated manual that the loop's perception produced for this very
  frame (``obs.manual``: one perception pass per frame; the policy has no segmenter, aligner or tracker of its
  own), pushes ``[manual, wrist, proprio]`` into the two-step
  :class:`~brickcraft.skills.diffusion.ObservationHistory`, and when the action queue is empty draws a chunk
  (``LearnedConfig.sampler``: horizon 16, the first ``action_horizon`` = 8 executed); the command of the cycle then
  goes through the controller's ordered rules (:mod:`brickcraft.skills.controller`: velocity limit, slow zone,
  press rules, release rules, termination), which also decide ``done`` and ``phase``.

What the loop does around it (:mod:`brickcraft.execution`): with ``handover: above`` the execution layer first
carries the picked brick above its target (a PRIVILEGED setup, :mod:`brickcraft.execution.handover`); where no
perception pipeline runs (single-step trials) it runs one with the settings of ``LearnedConfig.perception`` (the
ones the training manuals were made with, :mod:`brickcraft.data.augment`).
"""

from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from brickcraft.perception.types import PerceptionError
from brickcraft.paths import resolve_repo_path
from brickcraft.sim.interface import Action, Observation, StepContext
from brickcraft.skills.ablations import Ablations, check_ablations
from brickcraft.skills.approach import APPROACHES, FINE_PHASE_STARTS, CoarseApproachConfig, with_approach
from brickcraft.skills.controller.policy import ControlledPolicy
from brickcraft.skills.look import LookApproachConfig, LookFrame
from brickcraft.skills.controller import (RuleContext, RulesConfig, SignalsConfig, build_controller, checked_value,
                                          coerce_nested)
from brickcraft.skills.proprio import ProprioView
from brickcraft.skills.zoom import DEFAULT_SIZE, mask_centroid_px, wrist_zoom, zoom_crop


#: what the execution layer does with a picked brick before this skill (LearnedConfig.handover)
HANDOVERS = ("staging", "above", "none")


def default_manual_perception() -> dict[str, dict]:
    """The perception phases that made the training manuals (``brickcraft.data.augment``'s defaults)."""
    return {"segmentation": {"_stage_": "segmentation.color"}, "alignment": {"_stage_": "alignment.ecc"},
            "tracking": {"_stage_": "tracking.reseg"}, "overlay": {"floor": 0.25, "ramp_px": 10.0}}


@dataclass
class SamplerConfig:
    """How each action chunk is drawn from the network (``policy.sampler``; not a controller rule).

    Attributes:
        samples: denoised chunks per prediction (one batched call); the executed chunk is their per-step median,
            which drops the occasional sample from the wrong phase (e.g. "still descending" at the studs).
        noise_scale: initial-noise scale of each denoising chain (sampling temperature; 1 = the trained
            distribution, 0 = deterministic) of every action dimension but x/y.
        noise_scale_xy: the same for the x/y offsets (colder: less x/y drift towards a neighbouring brick).
        execute_steps: actions executed per predicted chunk before predicting again (0 = the checkpoint's
            ``action_horizon``, 8); fewer means more frequent re-planning from fresh force and images.
        denoise_steps: DDIM steps per chunk (0 = the checkpoint's ``scheduler.num_inference_steps``, 10); fewer is
            faster (the U-Net runs once per step and sample).
        trace: run the U-Net as a frozen TorchScript trace with oneDNN (``DiffusionPolicy.freeze_for_inference``):
            the same chunks up to float rounding, about 40 % less time per chunk on one core; false = the eager module.
    """

    samples: int = 4
    noise_scale: float = 1.0
    noise_scale_xy: float = 0.3
    execute_steps: int = 0
    denoise_steps: int = 0
    trace: bool = True

    def __post_init__(self) -> None:
        if self.denoise_steps < 0:
            raise ValueError(f"sampler: denoise_steps must be >= 0 (0 = the checkpoint's), got {self.denoise_steps}")
        if self.samples < 1 or self.execute_steps < 0 or self.noise_scale < 0 or self.noise_scale_xy < 0:
            raise ValueError(f"sampler: samples must be >= 1, execute_steps and noise scales >= 0, got "
                             f"samples={self.samples} execute_steps={self.execute_steps} "
                             f"noise_scale={self.noise_scale} noise_scale_xy={self.noise_scale_xy}")


@dataclass
class LearnedConfig:
    """Settings of the learned policy: checkpoint, manual perception, handover, sampler and controller rules.

    Attributes:
        checkpoint: policy checkpoint (``.pt``), relative to the working directory or the repository root.
        preset: the policy config the recipe expects (``small_look_target_abs``: the committed look design;
            ``small``: the staging design; ``resnet18``, ``gi_dp_look``, ``gi_dp``, ...); a checkpoint trained with
            another config is refused. ``""`` accepts whatever the file holds.
        overlay: situated-manual style ``dim`` | ``bbox`` (must match the layer the policy was trained on).
        perception: the perception phases the execution layer runs for this policy where the loop has no
            perception pipeline of its own (single-step trials, rollouts): option dicts (``_stage_`` + fields, as
            in ``stages/<group>/``) for ``segmentation``, ``alignment``, ``tracking`` and ``overlay`` (its stage is
            ``overlay.<overlay>``; give only its fields). The defaults are the ones augmentation made the training
            manuals with. A recipe with perception nodes (``castle.yaml``) uses its own phases instead.
        handover: ``staging``: the execution layer first carries a picked brick to a staging pose drawn
            independently of the target (issue #15; :func:`brickcraft.execution.handover.run_staging_carry`, not
            privileged); ``above``: the execution layer first carries a held brick that is farther than
            ``handover_min_m`` from the pose the demonstrations start at (above the target, e.g. right after the
            pick at the feeder) there with a scripted min-jerk move -- a PRIVILEGED setup from simulator state
            (:mod:`brickcraft.execution.handover`); ``none``: never.
        handover_min_m: distance below which no carry is made (single-step trials start there already).
        num_threads: torch intra-op threads for inference (0 = leave torch's default).
        seed: seeds the diffusion noise (same seed, same actions).
        sampler: how each chunk is drawn (:class:`SamplerConfig`).
        signals: the contact readings the rules share (:class:`~brickcraft.skills.controller.SignalsConfig`).
        rules: one config per controller rule, in the order they apply
            (:class:`~brickcraft.skills.controller.RulesConfig`; docs/learned.md lists them).
        ablations: input ablations applied before the network reads its inputs (``wrong_tau``,
            ``blank_manual``: :mod:`brickcraft.skills.ablations`); empty for the method itself.
        approach: ``staging``: the network drives the whole skill from its start; ``coarse``: a non-learned
            coarse approach first carries the brick to a hover above the pixel servo's estimate, and the network
            takes over there (:mod:`brickcraft.skills.approach`; the checkpoint must be trained on ``hover`` or
            ``coarse`` demonstrations); ``look`` (the default, the committed checkpoint's): a non-learned approach
            to the wrist servo's look pose, whose hand-camera window the network keeps (:mod:`brickcraft.skills.look`;
            ``look`` demonstrations).
        coarse: the coarse approach's settings (:class:`~brickcraft.skills.approach.CoarseApproachConfig`).
        look: the look approach's settings (``approach: look``; :class:`~brickcraft.skills.look.LookApproachConfig`).
        snap_target: a target-head checkpoint's target frame snapped to the baseplate's stud grid (its fixed
            calibration and the target's designed footprint, as ``servo_wrist`` snaps its target): a head within
            half a stud of the truth then gives the exact lattice point. Off by default.
    """

    checkpoint: str = ""
    preset: str = "small_look_target_abs"
    overlay: str = "dim"
    perception: dict = field(default_factory=default_manual_perception)
    handover: str = "staging"
    handover_min_m: float = 0.03
    num_threads: int = 1
    seed: int = 0
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    signals: SignalsConfig = field(default_factory=SignalsConfig)
    rules: RulesConfig = field(default_factory=RulesConfig)
    ablations: list = field(default_factory=list)
    approach: str = "look"
    coarse: CoarseApproachConfig = field(default_factory=CoarseApproachConfig)
    look: LookApproachConfig = field(default_factory=LookApproachConfig)
    snap_target: bool = False

    def __post_init__(self) -> None:
        coerce_nested(self)  # YAML / Hydra hand the nested groups over as plain mappings
        if isinstance(self.coarse, dict):
            self.coarse = CoarseApproachConfig(**self.coarse)
        if isinstance(self.look, dict):
            self.look = LookApproachConfig(**self.look)
        if self.approach not in APPROACHES:
            raise ValueError(f"learned policy: approach must be one of {APPROACHES}, got {self.approach!r}")
        self.ablations = check_ablations(self.ablations)
        if self.handover not in HANDOVERS:
            raise ValueError(f"learned policy: handover must be one of {HANDOVERS}, got {self.handover!r}")
        bad = [k for k in dict(self.perception) if k not in ("segmentation", "alignment", "tracking", "overlay")]
        if bad:
            raise ValueError(f"learned policy: perception has unknown group(s) {bad}; groups: segmentation, "
                             "alignment, tracking, overlay")

    def manual_perception(self) -> dict[str, dict]:
        """The option dicts of :attr:`perception` with the overlay's stage set to ``overlay.<overlay>``.

        Raises ValueError when ``perception.overlay`` names another overlay stage than :attr:`overlay`.
        """
        groups = {k: dict(v or {}) for k, v in dict(self.perception).items()}
        style = self.overlay.removeprefix("overlay.")
        ov = groups.get("overlay", {})
        stage = str(ov.get("_stage_", f"overlay.{style}"))
        if stage != f"overlay.{style}":
            raise ValueError(f"learned policy: perception.overlay is {stage!r} but overlay={style!r} (the manual "
                             "must be the style the policy was trained on)")
        groups["overlay"] = {**ov, "_stage_": stage}
        return groups


def set_config_key(cfg: Any, key: str, value: Any) -> None:
    """Set the dotted ``key`` (e.g. ``rules.slow_zone.step_m``) of a config dataclass tree in place.

    Raises KeyError naming the first part of ``key`` that is not a field, ValueError for a value of the wrong type
    or one the group's checks refuse.
    """
    *parents, leaf = key.split(".")
    obj = cfg
    for part in parents:
        if not dataclasses.is_dataclass(obj) or not hasattr(obj, part):
            raise KeyError(f"{key}: no config group {part!r}")
        obj = getattr(obj, part)
    if not dataclasses.is_dataclass(obj) or leaf not in {f.name for f in dataclasses.fields(obj)}:
        raise KeyError(f"{key}: no config key {leaf!r}")
    old = getattr(obj, leaf)
    setattr(obj, leaf, checked_value(value, typing.get_type_hints(type(obj)).get(leaf), key))
    try:
        if hasattr(obj, "__post_init__"):
            obj.__post_init__()  # the group's own checks
    except ValueError:
        setattr(obj, leaf, old)  # leave the config as it was
        raise


def expected_policy_config(preset: str, overrides: dict | None = None):
    """The ``DiffusionPolicyConfig`` a recipe expects (None for ``preset == ""``: accept any checkpoint)."""
    if not preset:
        return None
    from brickcraft.skills.diffusion import config_from_dict, config_to_dict, preset_config
    from brickcraft.skills.diffusion.config import DiffusionPolicyConfig

    cfg = preset_config(preset)
    if overrides:
        merged = _deep_merge(config_to_dict(cfg), overrides)
        cfg = config_from_dict(DiffusionPolicyConfig, merged)
    return cfg


def _deep_merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def tool_yaw_rad(quat_xyzw: np.ndarray) -> float:
    """Tool yaw about world z from the end effector's orientation (the fingers close along the tool's y axis)."""
    x, y, z, w = (float(v) for v in quat_xyzw)
    # the rotation matrix's y column; at yaw 0 it is world -y
    y_axis = (2 * (x * y - z * w), 1 - 2 * (x * x + z * z))
    return math.atan2(y_axis[0], -y_axis[1])


class LearnedPolicy(ControlledPolicy):
    """A trained diffusion policy driving the arm through observations (see the module docstring for the loop).

    Args:
        policy: a ``DiffusionPolicy`` (e.g. from ``load_checkpoint``).
        config: closed-loop settings.
    """

    views: tuple[str, ...] = ("workspace", "wrist")
    #: under the observation contract: the execution layer gives it no privileged handle
    privileged: bool = False

    def __init__(self, policy: Any, config: LearnedConfig | None = None) -> None:
        super().__init__()
        self.policy = policy
        self.cfg = config or LearnedConfig()
        self.cfg.overlay = self.cfg.overlay.removeprefix("overlay.")
        if self.cfg.overlay not in ("dim", "bbox"):
            raise ValueError(f"learned policy: overlay must be 'dim' or 'bbox', got {self.cfg.overlay!r}")
        self.cfg.manual_perception()  # a mismatched overlay is refused here, not in the first trial
        pc = policy.config
        self.variant: str = pc.variant
        #: a ``use_zoom`` checkpoint also reads the reference-centred crop of ``workspace_hi`` (skills.zoom), or
        #: with ``zoom_source: wrist`` the fixed window of ``wrist_hi``
        self.zoom: bool = bool(getattr(pc, "use_zoom", False))
        self.zoom_source: str = str(getattr(pc, "zoom_source", "workspace"))
        if self.zoom and not self.zoom_source.startswith("look"):  # the look window is kept by the look approach
            self.views = ("workspace", "wrist", "wrist_hi" if self.zoom_source == "wrist" else "workspace_hi")
        self._zoom_centre: np.ndarray | None = None
        self._look_rgb: np.ndarray | None = None
        self._look: LookFrame | None = None
        #: a target-head checkpoint's frame origin before its prediction is added (the top view's centre)
        self._look_centre_m: np.ndarray | None = None
        #: the target head's last reference and target, relative to the top view's centre (m)
        self.reference_xy_m: np.ndarray | None = None
        self.target_xy_m: np.ndarray | None = None
        execute = int(self.cfg.sampler.execute_steps)
        if not 0 <= execute <= int(pc.action_horizon):
            raise ValueError(f"learned policy: sampler.execute_steps={execute} must be in "
                             f"[0, {pc.action_horizon}] (the checkpoint's action_horizon; 0 = all of it)")
        self.action_horizon: int = int(execute or pc.action_horizon)
        if self.cfg.sampler.denoise_steps:
            policy.set_inference_steps(int(self.cfg.sampler.denoise_steps))
        freeze = getattr(policy, "freeze_for_inference", None)  # stand-ins without a U-Net have none
        if freeze is not None:
            freeze(bool(self.cfg.sampler.trace))
        from brickcraft.skills.diffusion import ObservationHistory

        self.history = ObservationHistory(pc.obs_horizon)
        self._rng_seed = int(self.cfg.seed)
        self._calls = 0
        #: the ordered controller rules and their shared state (phase, release, done)
        self.controller = build_controller(self.cfg.rules, self.cfg.signals)
        self.ablations = Ablations(self.cfg.ablations)
        self.chunks = 0
        self.reference = None
        self.manual: np.ndarray | None = None
        self._step = None

    # -- protocol (done, phase, cycles, aborted, rule_counts: ControlledPolicy) ------------------------------
    @property
    def handover(self) -> str:
        """The setup the execution layer runs before this skill (``above`` / ``none``; see ``LearnedConfig``)."""
        return self.cfg.handover

    @property
    def handover_min_m(self) -> float:
        """No handover carry when the held brick is already this close to where the demonstrations start."""
        return float(self.cfg.handover_min_m)

    @property
    def perception(self) -> dict[str, dict] | None:
        """The perception phases (option dicts) the execution layer runs where the loop has none: the BrickCraft
        variant reads their situated manual; GI-DP needs none (None)."""
        return self.cfg.manual_perception() if self.variant == "brickcraft" else None

    def set_look(self, look_rgb: np.ndarray, look_xy_m: np.ndarray, top_rgb: np.ndarray | None = None,
                 top_xy_m: np.ndarray | None = None) -> None:
        """The look approach's kept window ``uint8[H,W,3]`` and the end effector's x/y there (m), and the window's
        top view with its centre (a ``look_top`` checkpoint reads those instead), for the next :meth:`reset`
        (:mod:`brickcraft.skills.look`)."""
        if self.zoom_source == "look_top":
            if top_rgb is None or top_xy_m is None:
                raise ValueError("learned policy: a look_top checkpoint needs the look's top view")
            look_rgb, look_xy_m = top_rgb, top_xy_m
        self._look_rgb = np.asarray(look_rgb, dtype=np.uint8)
        self._look = LookFrame(look_xy_m)
        self._look_centre_m = np.asarray(look_xy_m, dtype=np.float64).reshape(2).copy()

    def reset(self, ctx: StepContext, obs: Observation) -> None:
        """Start a skill execution for the step of ``ctx`` at observation ``obs``."""
        step = ctx.step
        if step.tau is None:
            raise ValueError(f"learned policy: step {getattr(step, 'step_id', '?')} has no tau (first brick?)")
        if self.zoom and self.zoom_source.startswith("look") and self._look is None:
            raise RuntimeError("learned policy: a zoom_source 'look' checkpoint runs behind the look approach "
                               "(policy.approach=look), which gives it the look window")
        self._clear_queue()
        yaw = obs.commanded[1] if obs.commanded is not None else tool_yaw_rad(obs.proprio.ee_quat)
        self.controller.reset(RuleContext(step), float(yaw))
        self._step = step
        self.reference = None
        self.manual = None
        self._zoom_centre = None
        if self.zoom and self.zoom_source == "workspace":  # centred once per execution on the grounding's M_ref
            m = getattr(obs.manual, "mask_ref", None) if obs.manual is not None else None
            c = mask_centroid_px(m) if m is not None else None
            if c is None:
                raise PerceptionError(f"learned policy: the grounding gave no reference mask for step "
                                      f"{getattr(step, 'step_id', '?')} (the zoom view is centred on it)")
            self._zoom_centre = c
        if self.variant == "gi_dp":
            ws = obs.frames.get("workspace")
            if ws is None:
                raise KeyError("learned policy: observation lacks the workspace view")
            h, w = ws.rgb.shape[:2]
            self.reference = ctx.expected(w, h)
            self.history.reset(goal_rgb=np.asarray(self.reference.rgb_after, dtype=np.uint8))
            self.history.tau = None
            return
        tau = self.ablations.tau(step)
        if getattr(self.policy.config, "target_head", None) is not None and self.policy.config.target_head.enabled:
            self._look = self._target_frame(step, tau, ctx)
        self.history.reset(tau=tau)

    def act(self, obs: Observation) -> Action:
        """One 10 Hz action from the current observation (predicts a new chunk when the queue is empty)."""
        if self.done:
            raise RuntimeError("learned policy: act() after done; call reset() for the next step")
        proprio = np.asarray(obs.proprio.as_array(), dtype=np.float64)
        view = ProprioView(proprio)
        stop = self.controller.preempt(view)  # e.g. the grasp-loss abort: no network call
        if stop is not None:
            return stop
        frames = obs.frames
        missing = [v for v in self.views if v not in frames]
        if missing:
            raise KeyError(f"learned policy: observation lacks view(s) {missing}")
        if self.variant == "gi_dp":
            self.manual = np.asarray(frames["workspace"].rgb, dtype=np.uint8)
        elif obs.manual is None:
            raise PerceptionError(f"learned policy: no situated manual for step "
                                  f"{getattr(self._step, 'step_id', '?')} (the loop runs no perception)")
        else:
            self.manual = np.asarray(obs.manual.rgb, dtype=np.uint8)
        self.manual = self.ablations.manual(self.manual)
        wrist = np.asarray(frames["wrist"].rgb, dtype=np.uint8)
        zoom = None
        if self.zoom and self.zoom_source.startswith("look"):  # kept from the look pose (set_look)
            zoom = self.ablations.look(self._look_rgb)
        elif self.zoom and self.zoom_source == "wrist":  # a fixed window of the hand camera: not a manual
            zoom = wrist_zoom(np.asarray(frames["wrist_hi"].rgb, dtype=np.uint8), wrist.shape[0])
        elif self.zoom:
            hi = np.asarray(frames["workspace_hi"].rgb, dtype=np.uint8)
            factor = max(1, int(round(hi.shape[0] / max(1, self.manual.shape[0]))))
            zoom = self.ablations.manual(zoom_crop(hi, self._zoom_centre, factor, DEFAULT_SIZE))
        look = self._look if self.zoom and self.zoom_source.startswith("look") else None
        if look is None:
            self.history.push(self.manual, wrist, proprio, zoom)
            return self._next_action(view, lambda: self._predict(self.history.observation()), self.action_horizon)
        self.history.push(self.manual, wrist, look.proprio_in(proprio), zoom)
        return self._next_action(view, lambda: look.action_out(self._predict(self.history.observation())),
                                 self.action_horizon)

    # -- internals ---------------------------------------------------------------------------------------------
    def _target_frame(self, step: Any, tau: np.ndarray, ctx: StepContext) -> LookFrame:
        """The target frame, once per execution (:mod:`brickcraft.skills.diffusion.target_head`): x/y at the
        reference the target head finds in the (ablated) top view plus the designed offset of the (ablated) tau,
        snapped to the baseplate's stud grid with ``snap_target``; z at that tau's designed target top with the
        head's ``frame_z`` (else 0: world z)."""
        from brickcraft.bricks.colors import rgb
        from brickcraft.bricks.tau import Tau
        from brickcraft.skills.diffusion.target_head import reference_cond
        from brickcraft.skills.servo import designed_target_top_z_m, snap_to_grid_xy_m, tau_offset_xy_m

        cond = reference_cond(rgb(step.ref.color), step.tau.ref_shape == "2x4")
        self.reference_xy_m = self.policy.predict_reference_xy_m(self.ablations.look(self._look_rgb), cond)
        t = Tau.from_paper([int(v) for v in tau], step.tau.ref_shape, step.tau.tgt_shape)
        self.target_xy_m = self.reference_xy_m + tau_offset_xy_m(t, step.ref.type, step.ref.rot, step.tgt.type)
        origin = self._look_centre_m + self.target_xy_m
        if self.cfg.snap_target:
            tgt_t = step.tgt.type
            foot = tgt_t.footprint((step.ref.rot + int(t.dtheta)) % 4)
            origin = snap_to_grid_xy_m(origin, foot, ctx.calibration.plate_origin_m, tgt_t.pitch_m)
            self.target_xy_m = origin - self._look_centre_m
        if not self.policy.config.target_head.frame_z:
            return LookFrame(origin)
        return LookFrame(origin, designed_target_top_z_m(step.ref, t.dz, float(ctx.calibration.plate_origin_m[2])))

    def _predict(self, obs: dict) -> np.ndarray:
        """One chunk; with ``samples > 1`` the per-step median of that many denoised chunks (one encoder pass)."""
        s = self.cfg.sampler
        k = int(s.samples)
        scale = [float(s.noise_scale)] * int(self.policy.config.action_dim)
        scale[0] = scale[1] = float(s.noise_scale_xy)  # world x/y offsets (both action frames)
        if k <= 1 and all(v == 1.0 for v in scale):
            return self.policy.predict_action(obs, seed=self._next_seed())
        chunks = self.policy.predict_action_samples(obs, max(k, 1), seed=self._next_seed(), noise_scale=scale)
        return np.median(np.asarray(chunks), axis=0)

    def _next_seed(self) -> int:
        self._calls += 1
        return self._rng_seed * 1_000_003 + self._calls


def load_learned_policy(config: LearnedConfig, policy_overrides: dict | None = None) -> Any:
    """Load ``config.checkpoint`` (refusing a config mismatch with ``CheckpointConfigMismatch``) and wrap it: a
    :class:`LearnedPolicy`, behind the coarse or look approach when ``config.approach`` says so.

    Also refuses a checkpoint whose recorded training overlay (``extra["overlay"]``) differs from
    ``config.overlay`` for the BrickCraft variant, and one whose demonstrations started elsewhere than the
    approach hands over (``extra["start"]``: ``hover`` or ``coarse`` for ``coarse``, ``look`` for ``look``, anything
    else for ``staging``).
    """
    import torch

    from brickcraft.skills.diffusion import load_checkpoint

    config.overlay = config.overlay.removeprefix("overlay.")
    if not config.checkpoint:
        raise ValueError("learned policy: no checkpoint given (set policy.checkpoint=path/to/policy.pt; "
                         "recipes/train.yaml writes one)")
    path = resolve_repo_path(config.checkpoint)
    if not path.is_file():
        raise FileNotFoundError(f"learned policy: no checkpoint at {config.checkpoint!r} (looked at {path})")
    if config.num_threads > 0:
        torch.set_num_threads(config.num_threads)
    expected = expected_policy_config(config.preset, policy_overrides)
    if expected is not None:  # the training seed is not part of what a recipe must match
        from brickcraft.skills.diffusion import config_to_dict, read_checkpoint

        expected = config_to_dict(expected)
        expected["seed"] = read_checkpoint(path)["config"].get("seed", expected["seed"])
    policy = load_checkpoint(path, expect_config=expected)
    trained_overlay = (getattr(policy, "checkpoint_extra", {}) or {}).get("overlay")
    if policy.config.variant == "brickcraft" and trained_overlay and trained_overlay != config.overlay:
        raise ValueError(f"checkpoint {path} was trained on the manual_{trained_overlay} layer but the recipe "
                         f"asks for overlay={config.overlay!r}; pass overlay={trained_overlay} or another checkpoint")
    # checkpoints written before the hover start existed record no start: none of them was trained on it
    trained_start = (getattr(policy, "checkpoint_extra", {}) or {}).get("start") or "staging or held"
    want = FINE_PHASE_STARTS.get(trained_start, "staging")
    if want != config.approach:
        raise ValueError(f"checkpoint {path} was trained on demonstrations starting at {trained_start!r} but the "
                         f"recipe asks for approach={config.approach!r}; pass policy.approach={want} or another "
                         "checkpoint")
    return with_approach(LearnedPolicy(policy, config), config.approach, config.coarse, config.look)
