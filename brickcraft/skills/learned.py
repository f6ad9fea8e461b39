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
  rendered after-state as the goal image. A failed grounding raises :class:`~brickcraft.sim.execute.PerceptionError`
  (the runner classifies the step as ``perception``).
* ``act``: track the masks on the new workspace frame, build the situated manual (overlay ``dim`` or ``bbox``,
  the same functions and parameters that made the training layer), push ``[manual, wrist, proprio]`` into the
  two-step :class:`~brickcraft.skills.diffusion.ObservationHistory`, and when the action queue is empty predict a
  chunk (horizon 16, the first ``action_horizon`` = 8 executed); return one :class:`~brickcraft.sim.world.Action`
  per 10 Hz cycle.

Termination rule (``done``): the policy is done when (a) it has commanded the gripper open (``gripper <
open_below``) for the first time -- the release -- and afterwards the end-effector has risen ``retreat_m`` above
its height at the release, or ``retreat_cycles`` cycles have passed since the release; or (b) ``max_cycles``
cycles have run (the runner's own ``max_cycles`` also applies). ``phase`` reports ``approach`` -> ``press``
(wrist force z >= ``press_force_n`` felt while closed) -> ``release`` -> ``retreat`` for the runner's
grasp-loss and collision bookkeeping.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from brickcraft.sim.execute import PerceptionError
from brickcraft.sim.world import Action

_REPO_ROOT = Path(__file__).resolve().parents[2]


def resolve_repo_path(path: str | Path) -> Path:
    """``path`` as given when it exists (or is absolute), else relative to the repository root."""
    p = Path(path)
    if p.exists() or p.is_absolute():
        return p
    alt = _REPO_ROOT / p
    return alt if alt.exists() else p


@dataclass
class LearnedConfig:
    """Closed-loop settings of the learned policy.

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
        open_below: a commanded gripper below this is "open".
        press_force_n: wrist force z that marks the press phase, and the force guard's threshold.
        force_guard: the scripted expert's force-guarded press as the low-level controller's rule: once the
            wrist force z reaches ``press_force_n`` while the gripper is commanded closed, commanded heights go no
            lower than the last command before it (until the skill ends). The demonstrations' press commands
            were clamped the same way, so the policy is trained on actions of this controller.
        guard_cycles: consecutive cycles of that force that count as contact (a single-cycle spike is the held
            brick's inertia when a chunk starts with a fast move).
        retreat_m: rise above the release height that ends the skill.
        retreat_cycles: cycles after the release that end the skill even without that rise.
        max_cycles: hard cycle limit of one skill execution (learned cycles; the handover carry is extra).
        execute_steps: actions executed per predicted chunk before predicting again (0 = the checkpoint's
            ``action_horizon``, 8); fewer means more frequent re-planning from fresh force and images.
        max_step_m: velocity limit of the controller: a command farther than this from the current EE position
            is moved onto that sphere (0.01 m per 10 Hz cycle = 0.1 m/s; the expert's descent peaks at 8.3 mm per
            cycle). It bounds the impact when a new chunk starts with a jump, and the speed at which the held brick
            meets the studs. 0 = off.
        samples: denoised chunks per prediction (one batched call); the executed chunk is their per-step median,
            which drops the occasional sample from the wrong phase (e.g. "still descending" at the studs).
        noise_scale: initial-noise scale of each denoising chain (sampling temperature; 1 = the trained
            distribution, 0 = deterministic) of every action dimension but x/y; ``noise_scale_xy`` that of x/y.
        press_timeout: the expert's timed press as a controller rule: after this many consecutive cycles with the
            wrist at ``press_force_n`` or more (gripper closed), the release is commanded (then latched). A seated
            brick the network keeps pressing on loads a cantilevered structure until it tips. 0 = off.
        contact_press, contact_n, press_step_m, max_press_m: press compliance while the held brick is in contact
            (see ``LearnedPolicy._contact``).
        contact_xy: in contact (as ``contact_press`` detects it): ``policy`` keeps the commanded x/y; ``follow``
            commands the current EE x/y (laterally compliant press: a position error cannot shear the structure).
        max_push_n: guarded move of the arm's controller (``Action.max_push_n``, checked at physics rate): the
            descent stops for the rest of a cycle once what the held brick or the hand rests on pushes back
            harder than this. 0 = off. Only while closed and before the release.
        slow_zone_m: planned-contact slow zone: within this height above the EE height at which the held brick's
            underside would meet the studs of the layer below the target (from the plan: the target's designed
            layer, the baseplate height and the pick skill's nominal grasp offset -- no simulator state), a descent
            command goes at most ``slow_step_m`` below the EE per cycle (the expert touches at 1 mm per cycle; an
            8 mm-per-cycle touch-down makes a physics-rate impact that tips cantilevered structures). 0 = off.
        slow_step_m: the descent limit in the slow zone (m per 10 Hz cycle).
        release_below: once the held brick has been in contact (``contact_n`` for ``guard_cycles`` cycles), a
            commanded gripper below this counts as the release; from the release on the gripper is commanded open
            (latched) until the skill ends. The demonstrations' gripper is binary, so a policy output near 0.5
            is a release half the samples voted for: without the latch it can lift a brick that already engaged
            still gripped (pulling the structure apart) or re-close on it. ``open_below`` still decides a
            release before any contact.
        hold_until_contact: no release before that contact: a gripper command below ``open_below`` while the held
            brick has not yet touched anything is held closed (a release in free air drops the brick; the
            demonstrations only ever open after the press). Needs ``release_below`` > 0.
        abort_on_loss: the skill ends (``phase`` ``lost``, gripper opened, the arm holding its pose) once the finger
            opening has fallen more than ``loss_opening_m`` below its value at the skill's first learned cycle
            while nothing was released: the brick slipped out and the closing fingers felt nothing. Without it the
            empty hand keeps descending into the structure (hundreds of newtons on the wrist); the runner's
            post-condition then retries with a fresh pick.
        handover: ``above``: when the held brick is farther than ``handover_min_m`` from the pose the
            demonstrations start at (above the target, e.g. right after the pick at the feeder), first carry it
            there with a scripted min-jerk move (the scripted expert's ``lift`` + ``above`` waypoints, from the
            simulator pose as the pick skill uses it), then ground and run the learned policy. ``none``: never.
        handover_min_m: distance below which no carry is made (single-step trials start there already).
        num_threads: torch intra-op threads for inference (0 = leave torch's default).
        seed: seeds the diffusion noise (same seed, same actions).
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
    open_below: float = 0.5
    press_force_n: float = 10.0
    force_guard: bool = True
    guard_cycles: int = 2
    retreat_m: float = 0.06
    retreat_cycles: int = 20
    max_cycles: int = 150
    execute_steps: int = 0
    max_step_m: float = 0.01
    samples: int = 4
    noise_scale: float = 1.0
    noise_scale_xy: float = 0.3
    press_timeout: int = 8
    contact_press: bool = True
    contact_n: float = 3.0
    press_step_m: float = 0.001
    max_press_m: float = 0.002
    max_push_n: float = 12.0
    contact_xy: str = "policy"
    slow_zone_m: float = 0.008
    slow_step_m: float = 0.0015
    release_below: float = 0.9
    hold_until_contact: bool = True
    abort_on_loss: bool = True
    loss_opening_m: float = 0.005
    handover: str = "above"
    handover_min_m: float = 0.03
    num_threads: int = 1
    seed: int = 0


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
        if not 0 <= int(self.cfg.execute_steps) <= int(pc.action_horizon):
            raise ValueError(f"learned policy: execute_steps={self.cfg.execute_steps} must be in "
                             f"[0, {pc.action_horizon}] (the checkpoint's action_horizon; 0 = all of it)")
        self.action_horizon: int = int(self.cfg.execute_steps or pc.action_horizon)
        if self.cfg.contact_xy not in ("policy", "follow"):
            raise ValueError(f"learned policy: contact_xy must be 'policy' or 'follow', got {self.cfg.contact_xy!r}")
        if self.cfg.max_push_n < 0:
            raise ValueError(f"learned policy: max_push_n must be >= 0 (0 = off), got {self.cfg.max_push_n}")
        if self.cfg.slow_zone_m < 0 or self.cfg.slow_step_m <= 0:
            raise ValueError(f"learned policy: slow_zone_m must be >= 0 (0 = off) and slow_step_m > 0, got "
                             f"{self.cfg.slow_zone_m} / {self.cfg.slow_step_m}")
        if not 0.0 <= self.cfg.release_below < 1.0:
            raise ValueError(f"learned policy: release_below must be in [0, 1) (0 = off), got {self.cfg.release_below}")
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
        self.phase = ""
        self.cycles = 0
        self.chunks = 0
        self.grounding = None
        self.reference = None
        self.manual: np.ndarray | None = None
        self._tracker = None
        self._first_masks = None
        self._released_at: int | None = None
        self._release_z = 0.0
        self._z_floor: float | None = None
        self._last_cmd_z: float | None = None
        self._floor_candidate: float | None = None
        self._streak = 0
        self.guarded_cycles = self.limited_cycles = self.contact_cycles = self._contact_streak = 0
        self._done = False
        self._carry: deque = deque()
        self._contact_z: float | None = None
        self._touched = False
        self._touch_streak = self.slowed_cycles = self.held_open_cycles = 0
        self._press_streak = self.timeout_releases = 0
        self._grip_open0: float | None = None
        self.aborted = False
        self._yaw_cmd = 0.0
        self._step = None
        self._grounded = False
        self.handover_cycles = 0

    # -- protocol --------------------------------------------------------------------------------------------
    @property
    def done(self) -> bool:
        return self._done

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
        self._released_at, self._done = None, False
        self._z_floor = self._last_cmd_z = self._floor_candidate = None
        self._streak = 0
        self.guarded_cycles = self.limited_cycles = self.contact_cycles = self._contact_streak = 0
        self.cycles, self.chunks, self.handover_cycles, self.phase = 0, 0, 0, "approach"
        self._touched, self._touch_streak, self.slowed_cycles, self.held_open_cycles = False, 0, 0, 0
        self._grip_open0, self.aborted = None, False
        self._yaw_cmd = float(world.robot.ee_yaw())
        self._contact_z = planned_contact_ee_z(step) if self.cfg.slow_zone_m > 0 else None
        self._step, self._first_masks, self._tracker, self._grounded = step, None, None, False
        self.reference = self.grounding = None
        self._carry = deque(self._handover_plan(step, world)) if self.cfg.handover == "above" else deque()
        if self._carry:
            self.phase = "lift"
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
        if self._done:
            raise RuntimeError("learned policy: act() after done; call reset() for the next step")
        if self._carry:
            p, y, g, name = self._carry.popleft()
            self.phase = name
            self.handover_cycles += 1
            self._yaw_cmd = float(y)
            return Action(np.asarray(p, dtype=float).copy(), float(y), float(g))
        proprio = np.asarray(obs.proprio.as_array(), dtype=np.float64)
        if self._lost_brick(proprio):
            self._done, self.phase, self.aborted = True, "lost", True
            return Action(np.asarray(proprio[:3], dtype=float).copy(), self._yaw_cmd, 0.0)
        frames = obs.frames
        missing = [v for v in self.views if v not in frames]
        if missing:
            raise KeyError(f"learned policy: observation lacks view(s) {missing}")
        ws = np.asarray(frames["workspace"].rgb, dtype=np.uint8)
        if not self._grounded:
            self._ground(ws)
            self.phase = "approach"
        wrist = np.asarray(frames["wrist"].rgb, dtype=np.uint8)
        self.manual = self._workspace_input(ws)
        self.history.push(self.manual, wrist, proprio)
        if not self._queue:
            chunk = self._predict(self.history.observation())
            self._queue.extend(np.asarray(chunk, dtype=np.float64)[: self.action_horizon])
            self.chunks += 1
        a = self._queue.popleft()
        action = Action(np.asarray(a[:3], dtype=float), float(a[3]), float(np.clip(a[4], 0.0, 1.0)))
        self._yaw_cmd = float(action.yaw_rad)
        self._latch_release(action, proprio)
        self._press_timeout(action, proprio)
        self._limit_step(action, proprio)
        self._slow_zone(action, proprio)
        self._contact(action, proprio)
        self._guard(action, proprio)
        self._guarded_move(action)
        self._update_phase(action, proprio)
        self.cycles += 1
        if self.cycles >= self.cfg.max_cycles:
            self._done = True
        return action

    # -- internals ---------------------------------------------------------------------------------------------
    def _lost_brick(self, proprio: np.ndarray) -> bool:
        """Grasp-loss abort (``LearnedConfig.abort_on_loss``): the fingers closed past the held brick's width."""
        if not self.cfg.abort_on_loss or self._released_at is not None:
            return False
        opening = float(proprio[7])
        if self._grip_open0 is None:
            self._grip_open0 = opening
            return False
        return opening < self._grip_open0 - self.cfg.loss_opening_m

    def _predict(self, obs: dict) -> np.ndarray:
        """One chunk; with ``samples > 1`` the per-step median of that many denoised chunks (one encoder pass)."""
        k = int(self.cfg.samples)
        scale = [float(self.cfg.noise_scale)] * int(self.policy.config.action_dim)
        scale[0] = scale[1] = float(self.cfg.noise_scale_xy)  # world x/y offsets (both action frames)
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

    def _limit_step(self, action: Action, proprio: np.ndarray) -> None:
        """Velocity limit (``LearnedConfig.max_step_m``): the command stays within that distance of the EE."""
        lim = float(self.cfg.max_step_m)
        if lim <= 0:
            return
        ee = np.asarray(proprio[:3], dtype=float)
        d = action.pos_m - ee
        n = float(np.linalg.norm(d))
        if n > lim:
            action.pos_m[:] = ee + d * (lim / n)
            self.limited_cycles += 1

    def _touching(self, action: Action, proprio: np.ndarray) -> bool:
        """This cycle counts towards contact: commanded closed and wrist force z at least ``contact_n``."""
        return action.gripper >= self.cfg.open_below and float(proprio[10]) >= self.cfg.contact_n

    def _latch_release(self, action: Action, proprio: np.ndarray) -> None:
        """Release hysteresis (``LearnedConfig.release_below``): set ``action.gripper`` in place."""
        if self.cfg.release_below <= 0:
            return
        if self._released_at is not None:
            action.gripper = 0.0
            return
        if self._touching(action, proprio):
            self._touch_streak += 1
            self._touched = self._touched or self._touch_streak >= self.cfg.guard_cycles
        else:
            self._touch_streak = 0
        if self._touched and action.gripper < self.cfg.release_below:
            action.gripper = 0.0
        elif not self._touched and self.cfg.hold_until_contact and action.gripper < self.cfg.open_below:
            action.gripper = 1.0
            self.held_open_cycles += 1

    def _pressing(self, action: Action, proprio: np.ndarray) -> bool:
        """A full press: gripper commanded closed and the wrist at ``press_force_n`` or more."""
        return action.gripper >= self.cfg.open_below and float(proprio[10]) >= self.cfg.press_force_n

    def _press_timeout(self, action: Action, proprio: np.ndarray) -> None:
        """Press timeout (``LearnedConfig.press_timeout``): release after that many cycles of a full press."""
        if self.cfg.press_timeout <= 0 or self._released_at is not None:
            return
        self._press_streak = self._press_streak + 1 if self._pressing(action, proprio) else 0
        if self._press_streak > self.cfg.press_timeout:
            action.gripper = 0.0
            self.timeout_releases += 1

    def _slow_zone(self, action: Action, proprio: np.ndarray) -> None:
        """Planned-contact slow zone (``LearnedConfig.slow_zone_m``): bound a descent command in place."""
        if self._contact_z is None or self._released_at is not None:
            return
        z = float(proprio[2])
        if z > self._contact_z + self.cfg.slow_zone_m + self.cfg.max_step_m:
            return
        # from above the zone a command may enter it by one slow step at most
        floor = min(z, self._contact_z + self.cfg.slow_zone_m) - self.cfg.slow_step_m
        if float(action.pos_m[2]) < floor:
            action.pos_m[2] = floor
            self.slowed_cycles += 1

    def _contact(self, action: Action, proprio: np.ndarray) -> None:
        """Press compliance in contact (``LearnedConfig.contact_press``): clamp ``action.pos_m[2]`` in place.

        While the held brick rests on something (wrist force z >= ``contact_n`` for ``guard_cycles`` cycles, gripper
        commanded closed, no release yet): a command more than ``max_press_m`` below the EE is raised to that depth
        (bounded push, bounded force), and a command that holds the height (within ``press_step_m``) while the
        force is still below ``press_force_n`` becomes a ``press_step_m`` push -- the policy decides where and
        when; the controller supplies the engagement force a millimetre of position cannot express.
        """
        if not self.cfg.contact_press or self._released_at is not None:
            return
        f, z = float(proprio[10]), float(proprio[2])
        self._contact_streak = self._contact_streak + 1 if self._touching(action, proprio) else 0
        if self._contact_streak < self.cfg.guard_cycles:
            return
        if self.cfg.contact_xy == "follow":  # laterally compliant: no position error pushes the structure sideways
            action.pos_m[:2] = np.asarray(proprio[:2], dtype=float)
        step, deepest = float(self.cfg.press_step_m), z - float(self.cfg.max_press_m)
        zc = float(action.pos_m[2])
        if zc < deepest:
            action.pos_m[2] = deepest
        elif abs(zc - z) <= step and f < self.cfg.press_force_n:
            action.pos_m[2] = z - step
        else:
            return
        self.contact_cycles += 1

    def _guarded_move(self, action: Action) -> None:
        """Ask the arm for a guarded move (``LearnedConfig.max_push_n``) while holding, before the release."""
        if self.cfg.max_push_n > 0 and self._released_at is None and action.gripper >= self.cfg.open_below:
            action.max_push_n = float(self.cfg.max_push_n)

    def _guard(self, action: Action, proprio: np.ndarray) -> None:
        """Force-guarded press (``LearnedConfig.force_guard``): clamp ``action.pos_m[2]`` in place."""
        if not self.cfg.force_guard:
            return
        if self._z_floor is None:
            pressing = self._pressing(action, proprio)
            if pressing and not self._streak:  # remember the command before the contact began
                self._floor_candidate = self._last_cmd_z if self._last_cmd_z is not None else float(proprio[2])
            self._streak = self._streak + 1 if pressing else 0
            # a sustained force is contact; a single-cycle spike is the held brick's inertia on a fast move
            if self._streak >= self.cfg.guard_cycles:
                self._z_floor = self._floor_candidate
        if self._z_floor is not None and action.pos_m[2] < self._z_floor:
            action.pos_m[2] = self._z_floor
            self.guarded_cycles += 1
        self._last_cmd_z = float(action.pos_m[2])

    def _update_phase(self, action: Action, proprio: np.ndarray) -> None:
        z = float(proprio[2])
        if self._released_at is None:
            if action.gripper < self.cfg.open_below:
                self._released_at, self._release_z, self.phase = self.cycles, z, "release"
            elif float(proprio[10]) >= self.cfg.press_force_n:
                self.phase = "press"
            return
        self.phase = "retreat" if self.cycles > self._released_at else "release"
        if z >= self._release_z + self.cfg.retreat_m or self.cycles - self._released_at >= self.cfg.retreat_cycles:
            self._done = True


def planned_contact_ee_z(step: Any) -> float:
    """EE height (m) at which the step's target, held at the pick skill's nominal grasp, first touches the studs.

    From the plan only: the target's designed (seated) centre height plus the stud height, plus the grasp's
    nominal EE-above-centre offset. Horizontal placement does not enter.
    """
    from brickcraft.sim.geometry import STUD_HEIGHT_M, brick_pose_m
    from brickcraft.skills.pick import PickConfig

    centre, _ = brick_pose_m(step.tgt, (0, 0))
    return float(centre[2]) + STUD_HEIGHT_M + PickConfig().grasp_z_offset_m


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
