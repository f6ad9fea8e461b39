"""The ``policy=servo`` pixel-geometry baseline of issue #15: the target pose from pixels, then scripted waypoints.

A non-learned reference that sees what the learned policy sees. The target pose comes from the observation only:

1. the reference brick's mask ``M_ref`` in the workspace image (the alignment's grounding of the situated manual),
   the workspace depth image and the fixed camera calibration: the mask's pixels back-projected into world points
   (:func:`backproject_m`);
2. the reference's top-face centre: the median x/y of its top-most points (:func:`top_face_centre_m`); its height
   from the same points (or from the plan's designed layer, ``z_from``);
3. tau (grid units to metres through the brick types' pitch and height): the target's body centre and yaw
   (:func:`target_from_pixels`).

:class:`ServoPolicy` then plays the scripted expert's waypoint shape (lift, above, aligned, touch, press, release,
retreat with :class:`~brickcraft.skills.scripted.ScriptedConfig`'s heights and speeds) to that target, sampled by
the expert's own min-jerk sampler (:func:`brickcraft.sim.trajectory.sample_min_jerk`), with the expert's
force-guarded press (no lower once the wrist feels ``press_force_n``). The held brick is assumed at the pick
skill's nominal grasp (centred, ``grasp_z_offset_m`` below the grasp point): the servo has no privileged view of
the brick in the hand.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from brickcraft.bricks.library import BrickType, get_brick_type
from brickcraft.sim.camera import RENDER_PIXEL_UV, CameraModel
from brickcraft.sim.geometry import STUD_HEIGHT_M
from brickcraft.sim.interface import Action, Calibration, Observation, StepContext
from brickcraft.sim.trajectory import Waypoint, sample_min_jerk
from brickcraft.skills.pick import PickConfig, grasp_yaw
from brickcraft.skills.scripted import ScriptedConfig

METHODS = ("face", "top")


def _camera(calib: Calibration | CameraModel, shape: tuple[int, int]) -> CameraModel:
    cam = calib.workspace_camera if isinstance(calib, Calibration) else calib
    h, w = shape
    return cam if (cam.width, cam.height) == (w, h) else cam.resized(w, h)


def backproject_m(mask: np.ndarray, depth_m: np.ndarray, calib: Calibration | CameraModel,
                  pixel_uv: tuple[float, float] = RENDER_PIXEL_UV) -> np.ndarray:
    """World points float[N,3] of the ``mask`` pixels at their ``depth_m`` (along the view axis).

    ``pixel_uv``: where pixel (i, j) sits in (u - j, v - i): the renderer's measured sampling by default
    (:data:`~brickcraft.sim.camera.RENDER_PIXEL_UV`); ``(0.5, 0.5)`` is the pixel centre this used before (issue 16
    found the one-pixel bias).

    Pixels at or beyond 99 % of the far plane (nothing hit) are dropped. ``calib``: the calibration whose nominal
    workspace camera took the image, or a camera model (resized to the image when its size differs).
    """
    mask = np.asarray(mask, dtype=bool)
    depth = np.asarray(depth_m, dtype=float)
    if mask.shape != depth.shape:
        raise ValueError(f"servo: mask {mask.shape} and depth {depth.shape} differ in shape")
    cam = _camera(calib, depth.shape)
    ii, jj = np.nonzero(mask & np.isfinite(depth) & (depth < 0.99 * cam.far_m))
    d = depth[ii, jj]
    k = cam.intrinsics()
    u, v = jj + pixel_uv[0], ii + pixel_uv[1]
    cam_pts = np.stack([(u - k[0, 2]) / k[0, 0] * d, -(v - k[1, 2]) / k[1, 1] * d, -d, np.ones_like(d)], axis=1)
    world = (np.linalg.inv(cam.view_4x4()) @ cam_pts.T).T
    return world[:, :3]


def top_face_centre_m(points_m: np.ndarray, band_m: float = STUD_HEIGHT_M + 0.002,
                      top_quantile: float = 0.95) -> np.ndarray:
    """float[3] robust top-face centre of a brick's visible points: the median of its top-most points.

    The top-most points are those within ``band_m`` below the ``top_quantile`` height (the stud tops, the face
    between them); the result's z is that height minus the studs, i.e. the body's top face.
    """
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if len(pts) == 0:
        raise ValueError("servo: no reference pixels with depth (empty M_ref?)")
    hi = float(np.quantile(pts[:, 2], top_quantile))
    top = pts[pts[:, 2] >= hi - band_m]
    x, y = np.median(top[:, 0]), np.median(top[:, 1])
    return np.array([x, y, hi - STUD_HEIGHT_M])


def box_centre_m(points_m: np.ndarray, footprint_m: tuple[float, float], top_z_m: float,
                 face_gap_m: float = 0.002, edge_quantile: float = 0.02) -> np.ndarray:
    """float[3] top-face centre of a brick of known footprint from its visible points, by its camera-side face.

    The workspace camera looks from -y: the brick's -y face is seen whole even where a brick on top hides its top
    face, and the top face itself is seen at a grazing angle (8 mm per pixel along y). So the -y face's points
    (``face_gap_m`` or more below ``top_z_m``) give y (their median, plus half the footprint's y size) and x (the
    middle of their ``edge_quantile`` .. ``1 - edge_quantile`` extent). With no such points: the top points' median.
    """
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    if len(pts) == 0:
        raise ValueError("servo: no reference pixels with depth (empty M_ref?)")
    face = pts[pts[:, 2] <= top_z_m - face_gap_m]
    if len(face) < 3:
        c = np.median(pts[:, :2], axis=0)
        return np.array([c[0], c[1], top_z_m])
    lo, hi = np.quantile(face[:, 0], [edge_quantile, 1.0 - edge_quantile])
    y = float(np.median(face[:, 1])) + footprint_m[1] / 2.0
    return np.array([(lo + hi) / 2.0, y, top_z_m])


def snap_to_grid_xy_m(centre_xy_m: np.ndarray, footprint: tuple[int, int], plate_origin_m,
                      pitch_m: float) -> np.ndarray:
    """float[2] the nearest x/y a brick of ``footprint`` (studs) can be seated at on the baseplate's stud grid.

    The baseplate's pose is fixed calibration: a seated brick's min corner lies on a stud cell, so an estimate
    within half a pitch (8 mm for Duplo) of the truth snaps onto it exactly.
    """
    origin = np.asarray(plate_origin_m, dtype=float)[:2]
    half = np.asarray(footprint, dtype=float) * pitch_m / 2.0
    cell = np.round((np.asarray(centre_xy_m, dtype=float)[:2] - half - origin) / pitch_m)
    return origin + cell * pitch_m + half


def target_type(tau: Any, ref_brick_type: BrickType) -> BrickType:
    """The target's brick type: tau's target shape in the reference's family (``duplo_2x4`` ...)."""
    return get_brick_type(f"{ref_brick_type.family}_{tau.tgt_shape}")


def tau_offset_xy_m(tau: Any, ref_t: BrickType, ref_rot: int, tgt_t: BrickType) -> np.ndarray:
    """float[2]: the target's footprint centre minus the reference's, in metres (tau's offsets between min corners,
    the two footprints at their rots)."""
    rdx, rdy = ref_t.footprint(ref_rot)
    tdx, tdy = tgt_t.footprint((ref_rot + int(tau.dtheta)) % 4)
    return (np.array([tau.dx, tau.dy]) + (np.array([tdx, tdy]) - np.array([rdx, rdy])) / 2.0) * ref_t.pitch_m


def target_from_pixels(mask_ref: np.ndarray, depth_m: np.ndarray, calib: Calibration | CameraModel, tau: Any,
                       ref_brick_type: BrickType, ref_rot: int = 0, tgt_brick_type: BrickType | None = None,
                       ref_top_z_m: float | None = None, method: str = "face",
                       snap: bool = False, pixel_uv: tuple[float, float] = RENDER_PIXEL_UV) -> tuple[np.ndarray, float]:
    """The target brick's world body centre and yaw from the reference's pixels, depth, calibration and tau.

    Args:
        mask_ref: bool[H,W] the reference brick's pixels (any mask: the alignment's ``M_ref`` in the loop).
        depth_m: float[H,W] the workspace depth image (metres along the view axis).
        calib: the fixed calibration (its nominal workspace camera) or a camera model.
        tau: the step's task encoding (``dx``, ``dy``, ``dz``, ``dtheta``, ``tgt_shape``; grid units).
        ref_brick_type: the reference's brick type (pitch, height, footprint).
        ref_rot: the reference's designed rot (quarter turns; a plan symbol).
        tgt_brick_type: the target's type (default: tau's target shape in the reference's family).
        ref_top_z_m: the reference's body-top height when known from the plan (its designed layer); None: from
            the pixels (the top-most points less the studs).
        method: ``face``: x/y from the camera-side face of the known box (:func:`box_centre_m`); ``top``: the
            median of the top-most points (:func:`top_face_centre_m`).
        snap: snap the target's x/y onto the baseplate's stud grid (:func:`snap_to_grid_xy_m`; needs ``calib``
            to be a :class:`~brickcraft.sim.interface.Calibration`, whose ``plate_origin_m`` it reads).

    Returns:
        (pos_m float[3] the target's body-box centre, yaw_rad the target brick's yaw).
    """
    ref_t = ref_brick_type
    tgt_t = tgt_brick_type or target_type(tau, ref_t)
    if method not in METHODS:
        raise ValueError(f"servo: method must be one of {METHODS}, got {method!r}")
    pts = backproject_m(mask_ref, depth_m, calib, pixel_uv)
    top = top_face_centre_m(pts)
    if ref_top_z_m is not None:
        top[2] = float(ref_top_z_m)
    rdx, rdy = ref_t.footprint(ref_rot)
    if method == "face":
        top = box_centre_m(pts, (rdx * ref_t.pitch_m, rdy * ref_t.pitch_m), float(top[2]))
    tgt_rot = (ref_rot + int(tau.dtheta)) % 4
    tdx, tdy = tgt_t.footprint(tgt_rot)
    centre_xy = top[:2] + tau_offset_xy_m(tau, ref_t, ref_rot, tgt_t)
    if snap:
        if not isinstance(calib, Calibration):
            raise ValueError("servo: snap=True needs a Calibration (the baseplate's pose)")
        centre_xy = snap_to_grid_xy_m(centre_xy, (tdx, tdy), calib.plate_origin_m, tgt_t.pitch_m)
    ref_centre_z = top[2] - ref_t.height_m / 2.0
    centre_z = ref_centre_z + int(tau.dz) * ref_t.height_m + (tgt_t.height_m - ref_t.height_m) / 2.0
    return np.array([centre_xy[0], centre_xy[1], centre_z]), float(tgt_rot * math.pi / 2.0)


def default_servo_perception() -> dict[str, dict]:
    """The perception phases whose grounding gives the servo its ``M_ref`` (the learned policy's defaults)."""
    from brickcraft.skills.learned import default_manual_perception

    return default_manual_perception()


@dataclass
class ServoConfig:
    """Settings of the servo baseline (``stages/policy/servo.yaml``).

    Attributes:
        method: how the reference's top-face centre is found (``face`` | ``top``; :func:`target_from_pixels`).
        snap: snap the target onto the baseplate's stud grid (the plate pose is fixed calibration).
        z_from: ``plan``: the reference's height from its designed layer (allowed: the designed layer's height);
            ``pixels``: from the depth image.
        perception: the perception phases the execution layer runs where the loop has none (option dicts as in
            ``stages/<group>/``); their grounding's ``mask_ref`` is the servo's input.
        waypoints: the scripted expert's heights, speeds and holds (its noise and DART keys are not used).
        pixel_uv: the back-projection's pixel sampling (:func:`backproject_m`); ``[0.5, 0.5]``: the pixel centre,
            as measured in issue 15 before the renderer's sampling was found.
    """

    method: str = "face"
    snap: bool = True
    z_from: str = "plan"
    perception: dict = field(default_factory=default_servo_perception)
    waypoints: ScriptedConfig = field(default_factory=ScriptedConfig)
    pixel_uv: tuple = RENDER_PIXEL_UV

    def __post_init__(self) -> None:
        from brickcraft.skills.controller import coerce_nested

        coerce_nested(self)
        if self.method not in METHODS:
            raise ValueError(f"servo: method must be one of {METHODS}, got {self.method!r}")
        if self.z_from not in ("plan", "pixels"):
            raise ValueError(f"servo: z_from must be 'plan' or 'pixels', got {self.z_from!r}")


def designed_body_top_z_m(brick: Any, plate_z_m: float) -> float:
    """Height (m) of a brick's body top at its designed layer (no studs)."""
    return float(plate_z_m) + (int(brick.pos[2]) + 1) * brick.type.height_m


def designed_target_top_z_m(ref: Any, dz: int, plate_z_m: float) -> float:
    """Height (m) of the target's body top ``dz`` layers above the reference's designed layer (tau's dz; the
    target's bricks are as tall as the reference's)."""
    return float(plate_z_m) + (int(ref.pos[2]) + int(dz) + 1) * ref.type.height_m


class ServoPolicy:
    """The pixel-geometry baseline: target from ``M_ref``, depth, calibration and tau; then the expert's waypoints.

    ``reset(ctx, obs, mask_ref=None)`` computes the target once from the first workspace frame (``mask_ref``: the
    alignment's reference mask; default ``obs.manual.mask_ref`` when the loop's manual carries it) and plans the
    min-jerk path; ``act(obs)`` plays it, holding the height once the wrist feels a full press (the expert's
    force-guarded press). The held brick is taken to sit at the pick's nominal grasp.
    """

    views: tuple[str, ...] = ("workspace",)
    privileged: bool = False
    handover: str = "staging"  # in a whole plan: from a staging pose after the pick, as the learned skill
    handover_min_m: float = 0.0

    def __init__(self, config: ServoConfig | None = None) -> None:
        self.cfg = config or ServoConfig()
        self._plan: list = []
        self._i = 0
        self._z_floor: float | None = None
        self._last_z: float | None = None
        self.phase = ""
        self.target_pos_m: np.ndarray | None = None
        self.target_yaw_rad = 0.0

    @property
    def done(self) -> bool:
        return self._i >= len(self._plan)

    @property
    def perception(self) -> dict[str, dict]:
        """The perception phases the execution layer runs where the loop has none (for ``M_ref``)."""
        groups = {k: dict(v or {}) for k, v in dict(self.cfg.perception).items()}
        groups.setdefault("overlay", {}).setdefault("_stage_", "overlay.dim")
        return groups

    def reset(self, ctx: StepContext, obs: Observation, mask_ref: np.ndarray | None = None) -> None:
        """Find the target in the first workspace frame and plan the waypoints to it."""
        from brickcraft.perception.types import PerceptionError

        step = ctx.step
        if step.ref is None or step.tau is None:
            raise ValueError(f"servo: step {getattr(step, 'step_id', '?')} has no reference / tau (first brick?)")
        if mask_ref is None:
            mask_ref = getattr(obs.manual, "mask_ref", None)
        if mask_ref is None or not np.any(mask_ref):
            raise PerceptionError(f"servo: no reference mask for step {getattr(step, 'step_id', '?')} (the loop "
                                  "must hand over the grounding's mask_ref)")
        frame = obs.frames["workspace"]
        calib = ctx.calibration
        plate_z = float(calib.plate_origin_m[2])
        top_z = designed_body_top_z_m(step.ref, plate_z) if self.cfg.z_from == "plan" else None
        centre, yaw = target_from_pixels(mask_ref, frame.depth_m, calib, step.tau, step.ref.type, step.ref.rot,
                                         step.tgt.type, ref_top_z_m=top_z, method=self.cfg.method,
                                         snap=self.cfg.snap, pixel_uv=tuple(self.cfg.pixel_uv))
        self.target_pos_m, self.target_yaw_rad = centre, yaw
        cur = np.asarray(obs.proprio.ee_pos_m, dtype=float)
        from brickcraft.skills.learned import tool_yaw_rad

        cur_yaw = float(obs.commanded[1]) if obs.commanded is not None else tool_yaw_rad(obs.proprio.ee_quat)
        self._plan = sample_min_jerk(cur, cur_yaw, self.waypoints(ctx, centre, yaw, cur, cur_yaw),
                                     calib.control_hz)
        self._i = 0
        self._z_floor = self._last_z = None
        self.phase = ""

    def waypoints(self, ctx: StepContext, centre_m: np.ndarray, brick_yaw_rad: float, cur_m: np.ndarray,
                  cur_yaw_rad: float) -> list[Waypoint]:
        """The scripted expert's waypoint shape to the pixel target (held brick at the nominal grasp)."""
        c = self.cfg.waypoints
        bt = ctx.step.tgt.type
        grasp_z = PickConfig().grasp_z_offset_m
        period = math.pi / 2 if bt.length == bt.width else math.pi
        seat = grasp_yaw(brick_yaw_rad, bt.length, bt.width)
        seat += round((cur_yaw_rad - seat) / period) * period  # the symmetric seating yaw nearest the tool's
        ee = np.asarray(centre_m, dtype=float) + np.array([0.0, 0.0, grasp_z])
        plate_z = float(ctx.calibration.plate_origin_m[2])
        top_z = max([plate_z] + [designed_body_top_z_m(b, plate_z) for b in ctx.step.before]) + STUD_HEIGHT_M
        bottom_below_ee = bt.height_m / 2.0 + grasp_z
        safe_z = max(top_z + c.clearance_m + bottom_below_ee, float(ee[2]) + c.clearance_m)
        press = ee - np.array([0.0, 0.0, c.press_depth_m])
        return [
            Waypoint(np.array([cur_m[0], cur_m[1], max(safe_z, cur_m[2])]), cur_yaw_rad, 1.0, c.speed_mps,
                     name="lift"),
            Waypoint(np.array([ee[0], ee[1], safe_z]), seat, 1.0, c.speed_mps, name="above"),
            Waypoint(ee + np.array([0, 0, STUD_HEIGHT_M + c.align_height_m]), seat, 1.0, c.align_speed_mps, hold=1,
                     name="aligned"),
            Waypoint(ee + np.array([0, 0, STUD_HEIGHT_M + c.touch_height_m]), seat, 1.0, c.align_speed_mps,
                     name="aligned"),
            Waypoint(press, seat, 1.0, c.press_speed_mps, hold=c.press_hold, name="press"),
            Waypoint(press, seat, 0.0, c.press_speed_mps, hold=c.release_hold, name="release"),
            Waypoint(press + np.array([0, 0, c.retreat_m]), seat, 0.0, c.speed_mps, name="retreat"),
        ]

    def act(self, obs: Observation) -> Action:
        """The next 10 Hz action of the planned path (force-guarded during the press)."""
        if self.done:
            raise RuntimeError("servo: act() after done; call reset() for the next step")
        p, y, g, name = self._plan[self._i]
        self._i += 1
        self.phase = name
        p = np.asarray(p, dtype=float).copy()
        if name == "press" and self._z_floor is None and \
                float(obs.proprio.wrist_force_n[2]) >= self.cfg.waypoints.press_force_n:
            self._z_floor = float(self._last_z if self._last_z is not None else p[2])
        if self._z_floor is not None and name in ("press", "release"):
            p[2] = max(p[2], self._z_floor)
        self._last_z = float(p[2])
        return Action(p, float(y), float(g))
