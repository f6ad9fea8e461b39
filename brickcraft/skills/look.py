"""The look approach: a non-learned first phase that takes a close look with the hand camera, then hands over.

Behind the coarse approach (:mod:`brickcraft.skills.approach`) the fine phase starts at a hover where the held brick
hides the target from the hand camera. ``policy=servo_wrist`` shows what the hand camera gives when it can see:
looking down from beside the held brick, at about 1.2 mm per pixel and with a pose known exactly from
proprioception. The look approach gives a learned fine phase that very view:

1. **coarse** (not learned, not privileged): the pixel-geometry servo's estimate of the reference's top-face centre
   (M_ref, workspace depth, nominal calibration, tau inverted; unsnapped), then a min-jerk carry to the *look pose*
   of ``servo_wrist`` (:func:`~brickcraft.skills.wrist_servo.look_pose_m`): the hand camera straight above that
   estimate, the held brick beside it;
2. **the look**: the centre window of the 2x hand camera at the look pose (:func:`look_window`, uint8[96,96,3])
   and the end effector's observed x/y there (``look_xy_m``) are kept for the whole fine phase;
3. **fine** (the wrapped policy): from the look pose to the seated brick. A ``zoom_source: look`` network reads the
   kept window as its third view and works in the *look frame*: proprioception and actions with ``look_xy_m``
   subtracted from x/y (:class:`LookFrame`), so where the reference sits in the window maps to where to go.

The estimate is wherever the workspace camera puts it (its jitter moves it by a stud or more); the window shows
the truth around it. Demonstrations for this fine phase record the same approach (``start: look`` in
:mod:`brickcraft.data.collect`: the staging start, this approach, then the scripted expert; only the expert's
cycles are recorded).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from brickcraft.sim.interface import Observation, StepContext
from brickcraft.sim.trajectory import Waypoint, sample_min_jerk
from brickcraft.skills.approach import CoarseApproachConfig, CoarseApproachPolicy
from brickcraft.skills.servo import tau_offset_xy_m
from brickcraft.skills.wrist_servo import look_pose_m
from brickcraft.skills.zoom import DEFAULT_SIZE, zoom_crop


@dataclass
class LookApproachConfig(CoarseApproachConfig):
    """The coarse approach's settings plus the look's (``policy.look.<key>``).

    Attributes:
        camera_height_m: the hand camera's height above the reference's designed top at the look pose
            (``servo_wrist``'s ``look_camera_height_m``).
    """

    camera_height_m: float = 0.16

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.camera_height_m <= 0:
            raise ValueError(f"look approach: camera_height_m must be > 0, got {self.camera_height_m}")


#: where the point straight below the hand camera appears in a 96-px wrist image (u, v): the camera looks from 6 cm
#: beside and 10 cm above the end effector at a point 10 cm below it (sim.camera.wrist_camera_model), 16.7 deg off
#: the vertical, so at a 70 deg field of view the point below it is tan(16.7) / tan(35) * 48 = 21 px above centre
LOOK_WINDOW_CENTRE_PX = (48.0, 27.0)


def look_window(wrist_hi: np.ndarray, base_px: int = 96, size: int = DEFAULT_SIZE) -> np.ndarray:
    """uint8[size,size,3]: the window of the 2x hand camera ``wrist_hi`` (``2 * base_px`` square) around the point
    straight below the camera (:data:`LOOK_WINDOW_CENTRE_PX`), where the reference appears at the look pose (about
    1.2 mm per pixel at 0.16 m)."""
    img = np.asarray(wrist_hi, dtype=np.uint8)
    factor = max(1, int(round(img.shape[0] / float(base_px))))
    centre = np.asarray(LOOK_WINDOW_CENTRE_PX, dtype=float) * base_px / 96.0
    return zoom_crop(img, centre, factor, size)


class LookFrame:
    """The look frame's pre- and post-processing: x/y of proprioception and actions relative to ``look_xy_m``.

    z stays in the world frame (the layers' designed heights are plan symbols); yaw and the gripper unchanged.
    """

    def __init__(self, look_xy_m: np.ndarray) -> None:
        self.look_xy_m = np.asarray(look_xy_m, dtype=np.float64).reshape(2)

    def proprio_in(self, proprio: np.ndarray) -> np.ndarray:
        """float[..., 11] raw proprio -> the same with x/y relative to the look pose."""
        p = np.array(proprio, dtype=np.float64, copy=True)
        p[..., :2] -= self.look_xy_m
        return p

    def action_in(self, action: np.ndarray) -> np.ndarray:
        """float[..., A] world-frame actions -> the look frame (the recorded demonstrations' labels)."""
        a = np.array(action, dtype=np.float64, copy=True)
        a[..., :2] -= self.look_xy_m
        return a

    def action_out(self, action: np.ndarray) -> np.ndarray:
        """float[..., A] actions in the look frame -> world frame."""
        a = np.array(action, dtype=np.float64, copy=True)
        a[..., :2] += self.look_xy_m
        return a


class LookApproachPolicy(CoarseApproachPolicy):
    """``inner`` after the look approach (see the module docstring); the protocol of the wrapped policy.

    At the hand-over it keeps :attr:`look_rgb` and :attr:`look_xy_m` and gives them to ``inner.set_look`` (when
    the wrapped policy has one) before resetting it.
    """

    def __init__(self, inner: Any, config: LookApproachConfig | None = None) -> None:
        super().__init__(inner, config or LookApproachConfig())
        self.look_rgb: np.ndarray | None = None
        self.look_xy_m: np.ndarray | None = None

    @property
    def views(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys((*super().views, "wrist", "wrist_hi")))

    def reset(self, ctx: StepContext, obs: Observation, privileged: Any = None) -> None:
        """Estimate the reference from this frame and plan the carry to the look pose above it."""
        self._servo.reset(ctx, obs)
        self._ctx, self._fine, self._i, self._priv = ctx, False, 0, privileged
        self.look_rgb = self.look_xy_m = None
        step = ctx.step
        ref_xy = np.asarray(self._servo.target_pos_m[:2], dtype=float) - tau_offset_xy_m(
            step.tau, step.ref.type, step.ref.rot, step.tgt.type)
        cur = np.asarray(obs.proprio.ee_pos_m, dtype=float)
        from brickcraft.skills.learned import tool_yaw_rad

        yaw = float(obs.commanded[1]) if obs.commanded is not None else tool_yaw_rad(obs.proprio.ee_quat)
        cfg = self.cfg
        look = look_pose_m(ref_xy, yaw, step, ctx.calibration, cfg.camera_height_m, cfg.clearance_m)
        self.hover_m = look
        lift = np.array([cur[0], cur[1], max(cur[2], float(look[2]))])
        self._plan = sample_min_jerk(cur, yaw, [
            Waypoint(lift, yaw, 1.0, cfg.speed_mps, name="lift"),
            Waypoint(look, yaw, 1.0, cfg.speed_mps, hold=cfg.hold, name="above")], ctx.calibration.control_hz)
        self.phase = "lift"

    def act(self, obs: Observation):
        if not self._fine and self._i >= len(self._plan):
            f = obs.frames.get("wrist_hi")
            if f is None:
                raise KeyError("look approach: the observation lacks the wrist_hi view (the 2x hand camera)")
            base = int(obs.frames["wrist"].rgb.shape[0]) if "wrist" in obs.frames else 96
            self.look_rgb = look_window(f.rgb, base)
            self.look_xy_m = np.asarray(obs.proprio.ee_pos_m, dtype=float)[:2].copy()
            if hasattr(self.inner, "set_look"):
                self.inner.set_look(self.look_rgb, self.look_xy_m)
        return super().act(obs)
