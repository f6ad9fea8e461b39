"""``policy=servo_wrist``: the pixel-geometry baseline refined by a close look of the wrist camera (issue 15 control).

The workspace camera is only nominally calibrated (a trial jitters it by up to 2 deg: about 1.4 cm at the
structure), so the plain servo's target (:mod:`brickcraft.skills.servo`) is often a stud off. The hand camera's
pose is known exactly from proprioception and the hand-eye offset. This control:

1. takes the servo's coarse target from the workspace frame (M_ref, depth, calibration, tau);
2. carries the brick to a *look pose*: the hand camera straight above the coarse reference, the held brick beside
   it (out of the camera's way), clear of the structure's designed top;
3. finds the reference's top face in the 2x wrist view (:func:`reference_top_centre`; when other bricks cover
   it, the nearest uncovered face of the structure, or a row of one colour, with its designed offset:
   :func:`exposed_anchors`): pixels at the face's designed top height (the plan's layers), near the coarse
   estimate, of its colour (every
   horizontal face is lit alike: the baseplate's known colour gives the shading); of their components, the one
   whose minimum-area rectangle has the reference's footprint and lies nearest the coarse estimate;
4. re-plans the expert's waypoint shape to ``reference + tau`` (snapped to the stud grid of the fixed baseplate).

Not learned and not privileged: observations, the plan's symbols and fixed calibration only. It shows what a
precise pixel geometry scores on the staging protocol, beside the learned policy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from brickcraft.bricks.colors import rgb
from brickcraft.perception.bricks_detect import backproject_image
from brickcraft.sim.camera import CameraModel, wrist_camera_model
from brickcraft.sim.geometry import STUD_HEIGHT_M
from brickcraft.sim.interface import Action, Observation, StepContext
from brickcraft.sim.trajectory import Waypoint, sample_min_jerk
from brickcraft.skills.servo import (ServoConfig, ServoPolicy, designed_body_top_z_m, snap_to_grid_xy_m,
                                     tau_offset_xy_m)

#: the baseplate's known colour (fixed calibration), the shading reference of the close look
PLATE_RGB = (0.2, 0.55, 0.25)


def reference_top_centre(rgb_img: np.ndarray, depth_m: np.ndarray, camera: CameraModel, near_xy: np.ndarray,
                         top_z_m: float, color: str, plate_z_m: float, size_m: tuple[float, float],
                         radius_m: float = 0.045, min_pixels: int = 20) -> np.ndarray | None:
    """World x/y float[2] of the reference's top-face centre seen in one view, or None when not found.

    ``size_m``: the reference's footprint (long, short side); of the components of its colour at its top height
    the one of that size nearest ``near_xy`` is taken."""
    size_mm = (max(size_m) * 1000.0, min(size_m) * 1000.0)
    pts = backproject_image(depth_m, camera)
    img = np.asarray(rgb_img, dtype=float) / 255.0
    z = pts[..., 2]
    near = np.hypot(pts[..., 0] - near_xy[0], pts[..., 1] - near_xy[1]) <= radius_m
    plate = (np.abs(z - (plate_z_m + STUD_HEIGHT_M / 2)) <= STUD_HEIGHT_M / 2 + 0.001) & ~near
    shade = np.median(img[plate], axis=0) / np.asarray(PLATE_RGB) if plate.sum() > 20 else np.ones(3)
    band = near & (z >= top_z_m - 0.0015) & (z <= top_z_m + STUD_HEIGHT_M + 0.001)
    if band.sum() < min_pixels:
        return None
    from brickcraft.bricks.colors import COLORS

    names = list(COLORS)
    pal = np.clip(np.array([rgb(n) for n in names])[None, :, :] * shade[None, None, :], 0.0, 1.0)  # [1, C, 3]
    px = img[band]  # [N, 3]
    best = np.argmin(np.linalg.norm(px[:, None, :] - pal, axis=2), axis=1)
    mask = np.zeros(band.shape, np.uint8)
    ii, jj = np.nonzero(band)
    keep = np.asarray([names[k] == color for k in best])
    mask[ii[keep], jj[keep]] = 1
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    best_xy, best_d = None, math.inf
    for lab in range(1, n):
        if stats[lab, cv2.CC_STAT_AREA] < min_pixels:
            continue
        xy = pts[labels == lab][:, :2].astype(np.float32) * 1000.0
        (cx, cy), (w, h), _ = cv2.minAreaRect(xy)
        long_mm, short_mm = max(w, h), min(w, h)
        # a face of the reference's footprint (its sides a few mm short: the pixel centres, the studs' rims); a
        # larger blob is two same-coloured bricks side by side, a smaller one a sliver of a neighbour
        if not (abs(long_mm - size_mm[0]) <= 9.0 and abs(short_mm - size_mm[1]) <= 9.0):
            continue
        d = math.hypot(cx / 1000.0 - near_xy[0], cy / 1000.0 - near_xy[1])
        if d < best_d:
            best_xy, best_d = np.array([cx, cy]) / 1000.0, d
    return best_xy


def _centre_m(b) -> np.ndarray:
    dx, dy = b.footprint
    return (np.array([b.pos[0], b.pos[1]]) + np.array([dx, dy]) / 2.0) * b.type.pitch_m


@dataclass(frozen=True)
class Anchor:
    """What the close look searches for: an uncovered face of the structure (one brick, or a row of touching
    bricks of one colour and layer, whose top faces merge in the image), its colour, body-top height (m), size
    (long, short side, m) and its centre's designed x/y offset from the reference's centre (m)."""

    ids: tuple[str, ...]
    color: str
    top_z_m: float
    size_m: tuple[float, float]
    offset_m: np.ndarray


def exposed_anchors(before, ref, plate_z_m: float = 0.0, limit: int = 4) -> list[Anchor]:
    """The structure's uncovered top faces as the close look sees them, nearest the reference first (the
    reference's own first when uncovered). Touching uncovered bricks of one colour and layer are one anchor: their
    faces merge into one blob (a row of yellow bricks), found by its designed outline; groups that are not a
    rectangle are left out. A reference under other bricks (the bottom of a tower) is found through a face that
    is in view, with its designed offset."""
    from brickcraft.bricks.geometry import side_contact

    def covered(b) -> bool:
        cells = {(x, y) for (x, y, z) in b.cells}
        return any(o.pos[2] == b.pos[2] + 1 and cells & {(x, y) for (x, y, z) in o.cells} for o in before)

    free = [b for b in before if not covered(b)]
    groups: list[list] = []
    for b in free:  # touching, uncovered, one colour, one layer: one blob in the image
        joined = [g for g in groups if any(o.color == b.color and o.pos[2] == b.pos[2] and side_contact(o, b)
                                           for o in g)]
        merged = [b] + [o for g in joined for o in g]
        groups = [g for g in groups if g not in joined] + [merged]
    c0 = _centre_m(ref)
    out = []
    for g in groups:
        x0 = min(o.pos[0] for o in g)
        y0 = min(o.pos[1] for o in g)
        x1 = max(o.pos[0] + o.footprint[0] for o in g)
        y1 = max(o.pos[1] + o.footprint[1] for o in g)
        if (x1 - x0) * (y1 - y0) != sum(o.footprint[0] * o.footprint[1] for o in g):
            continue  # not a rectangle: its blob has no outline to match
        p = g[0].type.pitch_m
        centre = np.array([(x0 + x1) / 2.0, (y0 + y1) / 2.0]) * p
        sides = ((x1 - x0) * p, (y1 - y0) * p)
        out.append(Anchor(tuple(sorted(o.id for o in g)), g[0].color, designed_body_top_z_m(g[0], plate_z_m),
                          (max(sides), min(sides)), centre - c0))
    out.sort(key=lambda a: (ref.id not in a.ids, float(np.hypot(*a.offset_m))))
    return out[:limit]


def look_pose_m(ref_xy_m: np.ndarray, yaw_rad: float, step, calib, camera_height_m: float,
                clearance_m: float) -> np.ndarray:
    """float[3] the end effector's *look pose*: the hand camera straight above ``ref_xy_m`` (the reference's
    top-face centre), ``camera_height_m`` above its designed top, and the held brick's bottom at least
    ``clearance_m`` above the structure's designed top (designed heights and hand-eye calibration only)."""
    plate_z = float(calib.plate_origin_m[2])
    ref_top = designed_body_top_z_m(step.ref, plate_z)
    bottom_below_ee = step.tgt.type.height_m / 2.0 + 0.004
    top_z = max([plate_z] + [designed_body_top_z_m(b, plate_z) for b in step.before]) + STUD_HEIGHT_M
    off = np.asarray(calib.wrist_cam_offset_m, dtype=float)
    # the hand camera sits ``off`` from the end effector in the tool frame (x along the tool's x at its yaw)
    cam_xy = np.array([math.cos(yaw_rad) * off[0], math.sin(yaw_rad) * off[0]])
    look_z = max(ref_top + camera_height_m + off[2], top_z + clearance_m + bottom_below_ee)
    return np.array([ref_xy_m[0] - cam_xy[0], ref_xy_m[1] - cam_xy[1], look_z])


@dataclass
class WristServoConfig(ServoConfig):
    """The servo's settings plus the look: camera height above the reference's top, the search radius."""

    look_camera_height_m: float = 0.16
    radius_m: float = 0.045


class WristServoPolicy(ServoPolicy):
    """:class:`ServoPolicy` with a close look of the wrist camera before the descent (see the module docstring)."""

    views: tuple[str, ...] = ("workspace", "wrist_hi")

    def __init__(self, config: WristServoConfig | None = None) -> None:
        super().__init__(config or WristServoConfig())
        self._ctx: StepContext | None = None
        self._look_done = False
        self.refined = False

    def reset(self, ctx: StepContext, obs: Observation, mask_ref: np.ndarray | None = None) -> None:
        super().reset(ctx, obs, mask_ref)  # the coarse target (and a plan the look replaces)
        self._ctx, self._look_done, self.refined = ctx, False, False
        step, calib = ctx.step, ctx.calibration
        self._coarse_ref_xy = self._ref_xy_from_target(self.target_pos_m)
        cur = np.asarray(obs.proprio.ee_pos_m, dtype=float)
        yaw = float(obs.commanded[1]) if obs.commanded is not None else 0.0
        c = self.cfg.waypoints
        look = look_pose_m(self._coarse_ref_xy, yaw, step, calib, self.cfg.look_camera_height_m, c.clearance_m)
        lift = np.array([cur[0], cur[1], max(cur[2], float(look[2]))])
        self._plan = sample_min_jerk(cur, yaw, [Waypoint(lift, yaw, 1.0, c.speed_mps, name="lift"),
                                                Waypoint(look, yaw, 1.0, c.speed_mps, hold=2, name="look")],
                                     calib.control_hz)
        self._i = 0

    def _ref_xy_from_target(self, target_m: np.ndarray) -> np.ndarray:
        """The reference's top-face centre x/y implied by a target centre (tau inverted)."""
        step = self._ctx.step
        return np.asarray(target_m[:2]) - tau_offset_xy_m(step.tau, step.ref.type, step.ref.rot, step.tgt.type)

    def _refine(self, obs: Observation) -> None:
        ctx = self._ctx
        step, calib = ctx.step, ctx.calibration
        f = obs.frames["wrist_hi"]
        cam = wrist_camera_model(obs.proprio.ee_pos_m, obs.proprio.ee_quat, calib.wrist_cam_offset_m,
                                 calib.wrist_fov_deg, f.rgb.shape[1])
        plate_z = float(calib.plate_origin_m[2])
        ref_xy = None
        for a in exposed_anchors(step.before, step.ref, plate_z):
            found = reference_top_centre(f.rgb, f.depth_m, cam, self._coarse_ref_xy + a.offset_m, a.top_z_m,
                                         a.color, plate_z, a.size_m, self.cfg.radius_m + max(a.size_m) / 2)
            if found is not None:
                ref_xy = found - a.offset_m
                break
        target = np.asarray(self.target_pos_m, dtype=float).copy()
        if ref_xy is not None:
            tgt_t = step.tgt.type
            xy = ref_xy + tau_offset_xy_m(step.tau, step.ref.type, step.ref.rot, tgt_t)
            if self.cfg.snap:
                tdx, tdy = tgt_t.footprint((step.ref.rot + int(step.tau.dtheta)) % 4)
                xy = snap_to_grid_xy_m(xy, (tdx, tdy), calib.plate_origin_m, tgt_t.pitch_m)
            target[:2] = xy
            self.refined = True
        self.target_pos_m = target
        cur = np.asarray(obs.proprio.ee_pos_m, dtype=float)
        yaw = float(obs.commanded[1]) if obs.commanded is not None else 0.0
        self._plan = sample_min_jerk(cur, yaw, self.waypoints(ctx, target, self.target_yaw_rad, cur, yaw),
                                     calib.control_hz)
        self._i = 0

    def act(self, obs: Observation) -> Action:
        if not self._look_done and self._i >= len(self._plan):
            self._look_done = True
            self._refine(obs)
        return super().act(obs)

    @property
    def done(self) -> bool:
        return self._look_done and self._i >= len(self._plan)
