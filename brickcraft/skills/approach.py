"""The coarse approach: a non-learned first phase that carries the held brick to a hover above a pixel estimate.

Under issue 15's staging protocol the learned skill starts several centimetres from its target, and a network that
regresses the whole move from a 96-px frame lands 3-13 mm off (a brick engages within 3 mm). The coarse approach
splits the skill in two:

1. **coarse** (this module, not learned, not privileged): the pixel-geometry servo's target estimate
   (:class:`~brickcraft.skills.servo.ServoPolicy`: the grounding's ``M_ref``, the workspace depth, the nominal
   calibration, tau; no snapping), then a min-jerk carry to the *hover pose*: the held brick straight above that
   estimate, ``clearance_m`` above the structure's designed top (:func:`hover_pose_m`), the tool's yaw kept;
2. **fine** (the wrapped policy, e.g. the diffusion network): from the hover to the seated brick, closed loop on
   its own observations (the wrist camera looks down past the held brick at the studs below it).

The hover is wherever the workspace camera's estimate puts it -- a trial jitters that camera by up to 2 deg, so
often a stud or more off. Its control is the wrapped null policy: straight down from the hover (the coarse
estimate's own success). Demonstrations for the fine phase start either at a hover drawn around the true target
(``start: hover`` in :mod:`brickcraft.execution.trial`, a privileged demonstrator setup) or where this very approach
puts the brick (``start: coarse`` in :mod:`brickcraft.data.collect`: the staging start, this approach, then the
scripted expert; only the fine phase is recorded). The second gives the hover the error the workspace camera's
jitter really causes, the same error the situated manual of those frames carries.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from brickcraft.sim.geometry import STUD_HEIGHT_M
from brickcraft.sim.interface import Action, Observation, StepContext
from brickcraft.sim.trajectory import Waypoint, sample_min_jerk
from brickcraft.skills.pick import PickConfig
from brickcraft.skills.servo import ServoConfig, ServoPolicy, designed_body_top_z_m

#: how a skill reaches its fine phase (``LearnedConfig.approach``; ``look``: :mod:`brickcraft.skills.look`)
APPROACHES = ("staging", "coarse", "look")

#: the approach a checkpoint's demonstration start (``extra["start"]``) needs; any other start: ``staging``
FINE_PHASE_STARTS = {"hover": "coarse", "coarse": "coarse", "look": "look"}


@dataclass
class CoarseApproachConfig:
    """Settings of the coarse approach (``policy.coarse.<key>``).

    Attributes:
        clearance_m: the held brick's bottom above the structure's designed top at the hover (m); the scripted
            expert's ``clearance_m``, so a demonstration from the hover needs no lift.
        speed_mps: carry speed to the hover.
        hold: control cycles held at the hover before the fine phase (the arm settles).
        method: how the servo finds the reference's top-face centre (``face`` | ``top``;
            :func:`~brickcraft.skills.servo.target_from_pixels`); never snapped: the fine phase finds the studs.
    """

    clearance_m: float = 0.05
    speed_mps: float = 0.3
    hold: int = 2
    method: str = "face"

    def servo(self) -> ServoConfig:
        """The pixel-geometry estimate's settings (the servo's defaults, unsnapped)."""
        return ServoConfig(method=self.method, snap=False)

    def __post_init__(self) -> None:
        if self.clearance_m <= 0 or self.speed_mps <= 0 or self.hold < 0:
            raise ValueError(f"coarse approach: clearance_m and speed_mps must be > 0 and hold >= 0, got "
                             f"{self.clearance_m} / {self.speed_mps} / {self.hold}")


def hover_pose_m(target_xy_m: np.ndarray, step: Any, plate_z_m: float, clearance_m: float) -> np.ndarray:
    """float[3] the grasp point of the hover: the held brick (at the pick's nominal grasp) straight above
    ``target_xy_m``, its bottom ``clearance_m`` above the highest designed stud top of ``step.before``."""
    bt = step.tgt.type
    top_z = max([plate_z_m] + [designed_body_top_z_m(b, plate_z_m) for b in step.before]) + STUD_HEIGHT_M
    z = top_z + clearance_m + bt.height_m / 2.0 + PickConfig().grasp_z_offset_m
    return np.array([float(target_xy_m[0]), float(target_xy_m[1]), z])


class CoarseApproachPolicy:
    """``inner`` after a coarse approach (see the module docstring); the protocol of the wrapped policy.

    Until the hover is reached this plays the carry (phases ``lift`` / ``above``: the loop checks collisions); then
    it resets ``inner`` on that cycle's observation and hands every further call to it. Any other attribute
    (``controller``, ``variant``, ``chunks`` ...) is the wrapped policy's. A privileged ``inner`` (the scripted
    expert recording ``start: coarse`` demonstrations) gets the loop's privileged handle at its reset; the carry
    itself never reads it.
    """

    def __init__(self, inner: Any, config: CoarseApproachConfig | None = None) -> None:
        self.inner = inner
        self.cfg = config or CoarseApproachConfig()
        self._servo = ServoPolicy(self.cfg.servo())
        self._plan: list = []
        self._i = 0
        self._ctx: StepContext | None = None
        self._fine = False
        self._priv: Any = None
        self.hover_m: np.ndarray | None = None
        self.phase = ""

    # -- what the execution layer reads -------------------------------------------------------------------------
    @property
    def views(self) -> tuple[str, ...]:
        own = tuple(getattr(self.inner, "views", ()))
        return own + tuple(v for v in ServoPolicy.views if v not in own)

    @property
    def perception(self) -> dict | None:
        """The inner policy's perception phases (their grounding gives the servo ``M_ref`` too), else the servo's."""
        return getattr(self.inner, "perception", None) or self._servo.perception

    @property
    def privileged(self) -> bool:
        """The wrapped policy's flag (the carry reads no privileged state)."""
        return bool(getattr(self.inner, "privileged", False))

    @property
    def handed_over(self) -> bool:
        """True once the wrapped policy runs (a recorder keeps only these cycles)."""
        return self._fine

    handover = "staging"
    handover_min_m = 0.0

    def __getattr__(self, name: str) -> Any:
        if name == "inner":  # not yet set (copy / unpickling)
            raise AttributeError(name)
        return getattr(self.inner, name)

    # -- protocol -------------------------------------------------------------------------------------------------
    def reset(self, ctx: StepContext, obs: Observation, privileged: Any = None) -> None:
        """Estimate the target from this frame and plan the carry to the hover above it (``privileged``: kept for
        a privileged ``inner`` only)."""
        self._servo.reset(ctx, obs)
        self._ctx, self._fine, self._i, self._priv = ctx, False, 0, privileged
        cur = np.asarray(obs.proprio.ee_pos_m, dtype=float)
        from brickcraft.skills.learned import tool_yaw_rad

        yaw = float(obs.commanded[1]) if obs.commanded is not None else tool_yaw_rad(obs.proprio.ee_quat)
        self.hover_m = self._hand_over_pose(ctx, yaw)
        lift = np.array([cur[0], cur[1], max(cur[2], float(self.hover_m[2]))])
        self._plan = sample_min_jerk(cur, yaw, [
            Waypoint(lift, yaw, 1.0, self.cfg.speed_mps, name="lift"),
            Waypoint(self.hover_m, yaw, 1.0, self.cfg.speed_mps, hold=self.cfg.hold, name="above")],
            ctx.calibration.control_hz)
        self.phase = "lift"

    def _hand_over_pose(self, ctx: StepContext, yaw_rad: float) -> np.ndarray:
        """float[3] where the carry ends and the inner policy takes over: the hover above the servo's estimate."""
        plate_z = float(ctx.calibration.plate_origin_m[2])
        return hover_pose_m(self._servo.target_pos_m[:2], ctx.step, plate_z, self.cfg.clearance_m)

    def act(self, obs: Observation) -> Action:
        if not self._fine and self._i >= len(self._plan):
            self._fine = True
            if self.privileged:
                self.inner.reset(self._ctx, obs, self._priv)
            else:
                self.inner.reset(self._ctx, obs)
        if self._fine:
            a = self.inner.act(obs)
            self.phase = getattr(self.inner, "phase", "")
            return a
        p, y, g, name = self._plan[self._i]
        self._i += 1
        self.phase = name
        return Action(np.asarray(p, dtype=float), float(y), float(g))

    @property
    def done(self) -> bool:
        return self._fine and bool(self.inner.done)


def with_approach(policy: Any, approach: str, config: CoarseApproachConfig | None = None,
                  look: Any = None) -> Any:
    """``policy`` as it is (``staging``), behind the coarse approach (``coarse``, settings ``config``) or behind the
    look approach (``look``, settings ``look``: a :class:`~brickcraft.skills.look.LookApproachConfig`)."""
    if approach not in APPROACHES:
        raise ValueError(f"approach must be one of {APPROACHES}, got {approach!r}")
    if approach == "look":
        from brickcraft.skills.look import LookApproachPolicy

        return LookApproachPolicy(policy, look)
    return CoarseApproachPolicy(policy, config) if approach == "coarse" else policy

