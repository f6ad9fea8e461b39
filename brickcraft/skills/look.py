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
from brickcraft.skills.approach import CoarseApproachConfig, CoarseApproachPolicy
from brickcraft.skills.servo import designed_body_top_z_m, tau_offset_xy_m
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


def look_window_origin_px(base_px: int = 96, size: int = DEFAULT_SIZE, factor: int = 2) -> tuple[int, int]:
    """(left, top): the hi-resolution pixel of the look window's first column and row (as :func:`zoom_crop`)."""
    cu, cv = (np.asarray(LOOK_WINDOW_CENTRE_PX, dtype=float) * base_px / 96.0 * factor)
    return int(round(cu - size / 2.0)), int(round(cv - size / 2.0))


def top_view(window: np.ndarray, ee_pos_m: np.ndarray, ee_quat_xyzw: np.ndarray, calib, plane_z_m: float,
             base_px: int = 96, size: int = DEFAULT_SIZE, m_per_px: float = 0.001) -> tuple[np.ndarray, np.ndarray]:
    """The look window resampled as a world-aligned top view of the plane ``z = plane_z_m``, and its centre.

    The hand camera's pose is exact (proprioception and the hand-eye calibration), so every pixel of the view is
    the window's pixel where that point of the plane projects: the reference's top face appears undistorted, the
    same way up whatever the tool's yaw (columns along world +x, rows along world +y, ``m_per_px`` each), and a
    world offset from the centre is a pixel offset. Points outside the window repeat its edge.

    Returns:
        uint8[size,size,3] the view, and float[2] its centre: the point of the plane straight below the camera.
    """
    from brickcraft.sim.camera import RENDER_PIXEL_UV, wrist_camera_model

    img = np.asarray(window, dtype=np.uint8)
    factor = 2
    cam = wrist_camera_model(ee_pos_m, ee_quat_xyzw, calib.wrist_cam_offset_m, calib.wrist_fov_deg,
                             base_px * factor)
    centre = np.asarray(cam.eye_m[:2], dtype=float)
    half = (size - 1) / 2.0
    g = (np.arange(size) - half) * m_per_px
    xx, yy = np.meshgrid(centre[0] + g, centre[1] + g)  # row i: y, column j: x
    pts = np.stack([xx.ravel(), yy.ravel(), np.full(xx.size, float(plane_z_m))], axis=1)
    uv = cam.project(pts)
    left, top = look_window_origin_px(base_px, size, factor)
    map_x = (uv[:, 0] - RENDER_PIXEL_UV[0] - left).reshape(size, size).astype(np.float32)
    map_y = (uv[:, 1] - RENDER_PIXEL_UV[1] - top).reshape(size, size).astype(np.float32)
    import cv2

    out = cv2.remap(img, map_x, map_y, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    return out, centre


class LookFrame:
    """The look frame's pre- and post-processing: x/y of proprioception and actions relative to ``look_xy_m``.

    z relative to ``z_m`` (0: z stays in the world frame; a target frame passes the target's designed body top, from
    plan symbols and the fixed plate height); yaw and the gripper unchanged.
    """

    def __init__(self, look_xy_m: np.ndarray, z_m: float = 0.0) -> None:
        self.look_xy_m = np.asarray(look_xy_m, dtype=np.float64).reshape(2)
        self.z_m = float(z_m)

    def proprio_in(self, proprio: np.ndarray) -> np.ndarray:
        """float[..., D] raw proprio or world-frame actions (both lead with x, y, z) -> relative to the look."""
        p = np.array(proprio, dtype=np.float64, copy=True)
        p[..., :2] -= self.look_xy_m
        p[..., 2] -= self.z_m
        return p

    #: the demonstrations' action labels go into the look frame the same way
    action_in = proprio_in

    def action_out(self, action: np.ndarray) -> np.ndarray:
        """float[..., A] actions in the look frame -> world frame."""
        a = np.array(action, dtype=np.float64, copy=True)
        a[..., :2] += self.look_xy_m
        a[..., 2] += self.z_m
        return a


class LookApproachPolicy(CoarseApproachPolicy):
    """``inner`` after the look approach (see the module docstring); the protocol of the wrapped policy.

    At the hand-over it keeps :attr:`look_rgb` and :attr:`look_xy_m`, and the window's top view of the reference's
    designed top plane (:attr:`top_rgb`, centred on :attr:`top_xy_m`), and gives them to ``inner.set_look`` (when
    the wrapped policy has one) before resetting it.
    """

    def __init__(self, inner: Any, config: LookApproachConfig | None = None) -> None:
        super().__init__(inner, config or LookApproachConfig())
        self.look_rgb: np.ndarray | None = None
        self.look_xy_m: np.ndarray | None = None
        #: float[7] the end effector's position (m) and quaternion (xyzw) where the window was taken
        self.look_pose: np.ndarray | None = None
        self.top_rgb: np.ndarray | None = None
        self.top_xy_m: np.ndarray | None = None

    @property
    def views(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys((*super().views, "wrist", "wrist_hi")))

    def reset(self, ctx: StepContext, obs: Observation, privileged: Any = None) -> None:
        """Estimate the reference from this frame and plan the carry to the look pose above it."""
        self.look_rgb = self.look_xy_m = self.top_rgb = self.top_xy_m = self.look_pose = None
        super().reset(ctx, obs, privileged)

    def _hand_over_pose(self, ctx: StepContext, yaw_rad: float) -> np.ndarray:
        """The look pose above the reference the servo's estimate implies (tau inverted)."""
        step = ctx.step
        ref_xy = np.asarray(self._servo.target_pos_m[:2], dtype=float) - tau_offset_xy_m(
            step.tau, step.ref.type, step.ref.rot, step.tgt.type)
        return look_pose_m(ref_xy, yaw_rad, step, ctx.calibration, self.cfg.camera_height_m, self.cfg.clearance_m)

    def act(self, obs: Observation):
        if not self._fine and self._i >= len(self._plan):
            f = obs.frames.get("wrist_hi")
            if f is None:
                raise KeyError("look approach: the observation lacks the wrist_hi view (the 2x hand camera)")
            base = int(obs.frames["wrist"].rgb.shape[0]) if "wrist" in obs.frames else 96
            self.look_rgb = look_window(f.rgb, base)
            self.look_xy_m = np.asarray(obs.proprio.ee_pos_m, dtype=float)[:2].copy()
            self.look_pose = np.r_[np.asarray(obs.proprio.ee_pos_m, dtype=float),
                                   np.asarray(obs.proprio.ee_quat, dtype=float)]
            calib = self._ctx.calibration
            plane_z = designed_body_top_z_m(self._ctx.step.ref, float(calib.plate_origin_m[2]))
            self.top_rgb, self.top_xy_m = top_view(self.look_rgb, obs.proprio.ee_pos_m, obs.proprio.ee_quat, calib,
                                                   plane_z, base)
            if hasattr(self.inner, "set_look"):
                self.inner.set_look(self.look_rgb, self.look_xy_m, self.top_rgb, self.top_xy_m)
        return super().act(obs)
