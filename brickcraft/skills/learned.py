"""The learned assembly skill as a closed-loop policy of the simulator's runner.

:class:`LearnedPolicy` wraps a trained :class:`~brickcraft.skills.diffusion.DiffusionPolicy` (BrickCraft or
GI-DP) behind the runner's protocol (``reset(step, world)``, ``act(obs) -> Action``, ``done``, ``views``,
``phase``). Per skill execution:

* handover (``LearnedConfig.handover``): when the held brick is far from where the demonstrations start (above
  its target; e.g. right after the pick at the feeder), a scripted min-jerk carry takes it there first and the
  grounding below happens on the first frame after it.
* ``reset``: render the expected state of the step from the nominal camera (``ReferenceRenderer``); for the
  BrickCraft variant segment the first workspace frame and ECC-align the rendered structure onto it
  (``align_reference`` -> the reference mask ``M_ref``), then start the mask tracker; for GI-DP keep the
  rendered after-state as the goal image. A failed grounding raises ``perception.types.PerceptionError``
  (the runner classifies the step as ``perception``).
* ``act``: track the masks on the new workspace frame, build the situated manual (overlay ``dim`` or ``bbox``,
  the same functions and parameters that made the training layer), push ``[manual, wrist, proprio]`` into the
  two-step :class:`~brickcraft.skills.diffusion.ObservationHistory`, and when the action queue is empty draw a
  chunk (``LearnedConfig.sampler``: horizon 16, the first ``action_horizon`` = 8 executed); the command of the
  cycle then goes through the controller's ordered rules (:mod:`brickcraft.skills.controller`: velocity limit,
  slow zone, press rules, release rules, termination), which also decide ``done`` and ``phase``.
"""

from __future__ import annotations

import dataclasses
import typing
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from brickcraft.perception.types import PerceptionError
from brickcraft.paths import resolve_repo_path
from brickcraft.sim.interface import Action
from brickcraft.skills.controller import (RuleContext, RulesConfig, SignalsConfig, build_controller, checked_value,
                                          coerce_nested)
from brickcraft.skills.proprio import ProprioView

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
    """

    samples: int = 4
    noise_scale: float = 1.0
    noise_scale_xy: float = 0.3
    execute_steps: int = 0

    def __post_init__(self) -> None:
        if self.samples < 1 or self.execute_steps < 0 or self.noise_scale < 0 or self.noise_scale_xy < 0:
            raise ValueError(f"sampler: samples must be >= 1, execute_steps and noise scales >= 0, got "
                             f"samples={self.samples} execute_steps={self.execute_steps} "
                             f"noise_scale={self.noise_scale} noise_scale_xy={self.noise_scale_xy}")


@dataclass
class LearnedConfig:
    """Settings of the learned policy: checkpoint, perception, handover, sampler and controller rules.

    Attributes:
        checkpoint: policy checkpoint (``.pt``), relative to the working directory or the repository root.
        preset: the policy config the recipe expects (``small``, ``resnet18``, ``gi_dp``, ``gi_dp_resnet18``);
            a checkpoint trained with another config is refused. ``""`` accepts whatever the file holds.
        overlay: situated-manual style ``dim`` | ``bbox`` (must match the layer the policy was trained on).
        floor, ramp_px: ``dim`` overlay parameters; thickness: ``bbox`` line width.
        segmenter: ``color`` (default: what augmentation used for the training manuals) or ``unet``.
        fallback_segmenter: tried when grounding with ``segmenter`` fails (``unet``: the castle's grey bricks
            defeat the colour segmenter); the one that grounded also tracks. ``""``: none.
        segmenter_checkpoint: U-Net weights (default the held-brick fine-tuned ones; "" = ``unet_seg.pt``).
        tracker: ``reseg`` or ``flow``.
        min_align_score: grounding with a lower ECC score counts as failed (0 = trust ``Grounding.ok``).
        handover: ``above``: when the held brick is farther than ``handover_min_m`` from the pose the
            demonstrations start at (above the target, e.g. right after the pick at the feeder), first carry it
            there with a scripted min-jerk move (the scripted expert's ``lift`` + ``above`` waypoints, from the
            simulator pose as the pick skill uses it), then ground and run the learned policy. ``none``: never.
        handover_min_m: distance below which no carry is made (single-step trials start there already).
        num_threads: torch intra-op threads for inference (0 = leave torch's default).
        seed: seeds the diffusion noise (same seed, same actions).
        sampler: how each chunk is drawn (:class:`SamplerConfig`).
        signals: the contact readings the rules share (:class:`~brickcraft.skills.controller.SignalsConfig`).
        rules: one config per controller rule, in the order they apply
            (:class:`~brickcraft.skills.controller.RulesConfig`; docs/learned.md lists them).
    """

    checkpoint: str = ""
    preset: str = "small"
    overlay: str = "dim"
    floor: float = 0.25
    ramp_px: float = 10.0
    thickness: int = 1
    segmenter: str = "color"
    fallback_segmenter: str = "unet"
    segmenter_checkpoint: str = "brickcraft/perception/weights/unet_seg_held.pt"
    tracker: str = "reseg"
    min_align_score: float = 0.0
    handover: str = "above"
    handover_min_m: float = 0.03
    num_threads: int = 1
    seed: int = 0
    sampler: SamplerConfig = field(default_factory=SamplerConfig)
    signals: SignalsConfig = field(default_factory=SignalsConfig)
    rules: RulesConfig = field(default_factory=RulesConfig)

    def __post_init__(self) -> None:
        coerce_nested(self)  # YAML / Hydra hand the nested groups over as plain mappings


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


def _make_segmenter(cfg: LearnedConfig, name: str | None = None):
    name = cfg.segmenter if name is None else name
    if name == "color":
        from brickcraft.perception.segmentation import segment_color

        return segment_color
    if name == "unet":
        from brickcraft.perception.unet import UNetSegmenter

        ckpt = str(resolve_repo_path(cfg.segmenter_checkpoint)) if cfg.segmenter_checkpoint else None
        return UNetSegmenter(ckpt, threads=1)
    raise ValueError(f"learned policy: unknown segmenter {name!r} (color, unet)")


class LearnedPolicy:
    """A trained diffusion policy driving the simulated arm (see the module docstring for the loop).

    Args:
        policy: a ``DiffusionPolicy`` (e.g. from ``load_checkpoint``).
        config: closed-loop settings.
    """

    views: tuple[str, ...] = ("workspace", "wrist")

    def __init__(self, policy: Any, config: LearnedConfig | None = None) -> None:
        self.policy = policy
        self.cfg = config or LearnedConfig()
        self.cfg.overlay = self.cfg.overlay.removeprefix("overlay.")
        if self.cfg.overlay not in ("dim", "bbox"):
            raise ValueError(f"learned policy: overlay must be 'dim' or 'bbox', got {self.cfg.overlay!r}")
        pc = policy.config
        self.variant: str = pc.variant
        execute = int(self.cfg.sampler.execute_steps)
        if not 0 <= execute <= int(pc.action_horizon):
            raise ValueError(f"learned policy: sampler.execute_steps={execute} must be in "
                             f"[0, {pc.action_horizon}] (the checkpoint's action_horizon; 0 = all of it)")
        self.action_horizon: int = int(execute or pc.action_horizon)
        self._segment = _make_segmenter(self.cfg) if self.variant == "brickcraft" else None
        fb = self.cfg.fallback_segmenter
        if fb and fb == self.cfg.segmenter:
            raise ValueError(f"learned policy: fallback_segmenter {fb!r} is the segmenter itself")
        self._fallback = (lambda rgb: self._load_fallback()(rgb)) if fb and self.variant == "brickcraft" else None
        self._fallback_impl = None
        self.fallback_groundings = 0
        from brickcraft.skills.diffusion import ObservationHistory

        self.history = ObservationHistory(pc.obs_horizon)
        self._queue: deque[np.ndarray] = deque()
        self._rng_seed = int(self.cfg.seed)
        self._calls = 0
        #: the ordered controller rules and their shared state (phase, release, done)
        self.controller = build_controller(self.cfg.rules, self.cfg.signals)
        self.chunks = 0
        self.grounding = None
        self.reference = None
        self.manual: np.ndarray | None = None
        self._tracker = None
        self._first_masks = None
        self._carry: deque = deque()
        self._step = None
        self._grounded = False
        self.handover_cycles = 0

    # -- protocol --------------------------------------------------------------------------------------------
    @property
    def done(self) -> bool:
        return self.controller.state.done

    @property
    def phase(self) -> str:
        """``lift`` / ``above`` (handover carry), then the controller's ``approach`` ... ``retreat`` (or ``lost``)."""
        return self.controller.state.phase

    @property
    def cycles(self) -> int:
        """Learned cycles of the current skill execution (the handover carry not counted)."""
        return self.controller.state.cycle

    @property
    def aborted(self) -> bool:
        """The current skill execution ended by the grasp-loss abort."""
        return self.controller.state.aborted

    @property
    def rule_counts(self) -> dict[str, int]:
        """Cycles in which each active controller rule changed the command, in the current skill execution."""
        return self.controller.counts

    @property
    def carrying(self) -> bool:
        """True while scripted handover-carry actions remain (see ``LearnedConfig.handover``)."""
        return bool(self._carry)

    def reset(self, step: Any, world: Any) -> None:
        """Ground the step: reference render, first-frame segmentation + ECC alignment (or the goal image).

        With a handover carry pending, grounding is deferred to the first frame after the carry.
        """
        if step.tau is None:
            raise ValueError(f"learned policy: step {getattr(step, 'step_id', '?')} has no tau (first brick?)")
        if self.cfg.handover not in ("above", "none"):
            raise ValueError(f"learned policy: handover must be 'above' or 'none', got {self.cfg.handover!r}")
        self._queue.clear()
        self.controller.reset(RuleContext(step), float(world.robot.ee_yaw()))
        self.chunks, self.handover_cycles = 0, 0
        self._step, self._first_masks, self._tracker, self._grounded = step, None, None, False
        self.reference = self.grounding = None
        self._carry = deque(self._handover_plan(step, world)) if self.cfg.handover == "above" else deque()
        if self._carry:
            self.controller.state.phase = "lift"
            return  # grounding happens on the first frame after the carry
        self._ground(np.asarray(world.render("workspace").rgb, dtype=np.uint8))

    def _handover_plan(self, step: Any, world: Any) -> list:
        from brickcraft.sim.trajectory import sample_min_jerk
        from brickcraft.skills.scripted import ScriptedExpert

        if world.held is None:
            return []
        expert = ScriptedExpert()
        lift, above = expert.waypoints(step, world)[:2]
        cur, _ = world.robot.ee_pose()
        if float(np.linalg.norm(np.asarray(above.pos_m) - np.asarray(cur))) < self.cfg.handover_min_m:
            return []
        cur_yaw = world._last_target[1] if world._last_target is not None else world.robot.ee_yaw()
        return sample_min_jerk(cur, cur_yaw, [lift, above], world.cfg.control_hz)

    def _ground(self, ws: np.ndarray) -> None:
        """Reference render + (BrickCraft) segmentation, ECC alignment and tracker start on frame ``ws``."""
        from brickcraft.perception.render import ReferenceRenderer, RenderConfig

        step = self._step
        h, w = ws.shape[:2]
        with ReferenceRenderer(RenderConfig(width=w, height=h)) as r:
            self.reference = r.render_plan_step(step, alternatives=())  # no ranking check here
        tau = np.asarray(step.tau.paper(), dtype=np.int64)
        if self.variant == "gi_dp":
            self.history.reset(goal_rgb=np.asarray(self.reference.rgb_after, dtype=np.uint8))
            self.history.tau = None
            self._grounded = True
            return
        from brickcraft.perception.alignment import align_reference
        from brickcraft.perception.tracking import make_tracker

        segment = self._segment
        for attempt in ((self._segment, self._fallback) if self._fallback is not None else (self._segment,)):
            m0 = attempt(ws)
            g = align_reference(self.reference.mask_str, self.reference.mask_ref, m0.structure,
                                ignore=m0.gripper | m0.target)
            segment = attempt
            if g.ok and float(g.score) >= self.cfg.min_align_score:
                break
        self.grounding = g
        if not g.ok or float(g.score) < self.cfg.min_align_score:
            raise PerceptionError(f"learned policy: grounding of step {getattr(step, 'step_id', '?')} failed: "
                                  f"{g.reason or 'no reason given'} (ECC score {float(g.score):.3f})")
        if segment is not self._segment:
            self.fallback_groundings += 1
        self._tracker = make_tracker(self.cfg.tracker, segment)
        self._first_masks = self._tracker.reset(ws, g.mask_ref, m0)
        self.history.reset(tau=tau)
        self._grounded = True

    def act(self, obs: Any) -> Action:
        """One 10 Hz action from the current observation (predicts a new chunk when the queue is empty)."""
        if self.done:
            raise RuntimeError("learned policy: act() after done; call reset() for the next step")
        state = self.controller.state
        if self._carry:
            p, y, g, name = self._carry.popleft()
            state.phase = name
            self.handover_cycles += 1
            state.yaw_cmd = float(y)
            return Action(np.asarray(p, dtype=float).copy(), float(y), float(g))
        proprio = np.asarray(obs.proprio.as_array(), dtype=np.float64)
        view = ProprioView(proprio)
        stop = self.controller.preempt(view)  # e.g. the grasp-loss abort: no network call, no grounding
        if stop is not None:
            return stop
        frames = obs.frames
        missing = [v for v in self.views if v not in frames]
        if missing:
            raise KeyError(f"learned policy: observation lacks view(s) {missing}")
        ws = np.asarray(frames["workspace"].rgb, dtype=np.uint8)
        if not self._grounded:
            self._ground(ws)
            state.phase = "approach"
        wrist = np.asarray(frames["wrist"].rgb, dtype=np.uint8)
        self.manual = self._workspace_input(ws)
        self.history.push(self.manual, wrist, proprio)
        if not self._queue:
            chunk = self._predict(self.history.observation())
            self._queue.extend(np.asarray(chunk, dtype=np.float64)[: self.action_horizon])
            self.chunks += 1
        a = self._queue.popleft()
        action = Action(np.asarray(a[:3], dtype=float), float(a[3]), float(np.clip(a[4], 0.0, 1.0)))
        self.controller.apply(action, view)
        return action

    # -- internals ---------------------------------------------------------------------------------------------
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

    def _load_fallback(self):
        """The fallback segmenter, built on first use (most steps ground with the primary one)."""
        if self._fallback_impl is None:
            self._fallback_impl = _make_segmenter(self.cfg, self.cfg.fallback_segmenter)
        return self._fallback_impl

    def _next_seed(self) -> int:
        self._calls += 1
        return self._rng_seed * 1_000_003 + self._calls

    def _workspace_input(self, ws: np.ndarray) -> np.ndarray:
        if self.variant == "gi_dp":
            return ws
        if self._first_masks is not None:  # the first observation is the frame grounded at reset
            masks, self._first_masks = self._first_masks, None
        else:
            masks = self._tracker.update(ws)
        from brickcraft.perception.overlay import overlay_bbox, overlay_dim

        if self.cfg.overlay == "dim":
            return overlay_dim(ws, masks, self.cfg.floor, self.cfg.ramp_px).rgb
        return overlay_bbox(ws, masks, self.cfg.thickness).rgb


def load_learned_policy(config: LearnedConfig, policy_overrides: dict | None = None) -> LearnedPolicy:
    """Load ``config.checkpoint`` (refusing a config mismatch with ``CheckpointConfigMismatch``) and wrap it.

    Also refuses a checkpoint whose recorded training overlay (``extra["overlay"]``) differs from
    ``config.overlay`` for the BrickCraft variant.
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
    return LearnedPolicy(policy, config)
