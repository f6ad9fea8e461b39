"""``pick=pixels``: find the brick a step needs among the scattered bricks of the pick area, from the robot's cameras.

Issue #16. Not privileged: the skill reads only observations (the pick-area camera's and the wrist camera's RGB-D,
proprioception), the step's symbols (the brick type, optionally its colour) and fixed calibration (the nominal
pick-area camera, the hand-eye offset, the table height, the gripper's opening map). It drives the arm through
an :class:`Arm` (waypoints out, observations in); it never sees the world.

1. **Survey.** :func:`~brickcraft.perception.bricks_detect.detect_bricks` on the pick-area view. The
   pre-condition: an upright brick of the type (and colour) is visible and within reach; otherwise the skill
   refuses with a :class:`PickOutcome` naming why (``perception``: none visible; ``grasp``: only fallen over or out
   of reach ones).
2. **Close look.** For the candidates in order of coarse clearance, the arm moves the wrist camera over the brick
   (``look_height_m`` above its top) and renders the close view (``wrist_hi``: the hand camera at 2x); the brick
   nearest the survey's estimate that matches is re-estimated there (the survey camera is only nominally
   calibrated; the hand camera's pose comes from proprioception).
3. **Grasp choice** (:func:`choose_grasp`): the fingers pre-open to the brick's width plus ``finger_clearance_m``
   per side; a tool yaw is kept only if neither finger's swept box (pad thickness x pad width, ``margin_m``
   grown) holds a point of another object seen in the close look. A square brick has two closing axes, a 2x4 one.
   No free yaw: the next candidate.
4. **Grasp** (descend, close, lift) and the **post-condition**: the finger opening matches the brick's width and
   the close-range wrist view shows the brick between the fingers (:func:`held_in_view`). A failed grasp opens
   the hand and tries again with a fresh survey (``attempts``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from brickcraft.bricks.library import get_brick_type
from brickcraft.perception.bricks_detect import BrickDetection, DetectConfig, backproject_image, detect_bricks
from brickcraft.sim.camera import CameraModel, wrist_camera_model
from brickcraft.sim.interface import Calibration, Observation, Proprio
from brickcraft.sim.geometry import PAD_THICKNESS_M, PAD_WIDTH_M  # the long fingers' build (fixed)
from brickcraft.sim.trajectory import Waypoint
from brickcraft.skills.pick import PickConfig, grasp_yaw



@dataclass
class PixelPickConfig(PickConfig):
    """The pixel pick: :class:`PickConfig`'s motion and checks (its pose-noise fields are unused) plus the looks.

    Attributes:
        look_height_m: the end effector's height above a brick's top for the close look.
        transit_height_m: (:class:`PickConfig`'s) the least height the hand travels at to the pick area (it
            rises first, clear of the structure, then moves over, then descends).
        finger_clearance_m: pre-shaped pad gap minus the brick's width, per side.
        margin_m: growth of the fingers' swept boxes in the clearance check.
        attempts: grasps tried, each after a fresh survey.
        candidates: bricks looked at closely per attempt before giving up.
        match_radius_m: how far the close look may find a brick from the survey's estimate.
        held_fraction: share of the held brick's expected pixels the wrist view must show at its depth.
        park_m: where the hand waits with the brick after a pick: behind the structure, above the workspace
            camera's view (the pick area is on the camera's side: a hand left there would hide the structure
            from the grounding that follows).
    """

    look_height_m: float = 0.10
    transit_height_m: float = 0.25  # PickConfig's field, here with a default that clears the structure
    finger_clearance_m: float = 0.008
    margin_m: float = 0.003
    attempts: int = 2
    candidates: int = 3
    match_radius_m: float = 0.035
    held_fraction: float = 0.4
    park_m: tuple[float, float, float] = (0.42, 0.22, 0.22)


class Arm(Protocol):
    """What the pick drives: waypoints out (control cycles used), observations of named views in."""

    def move(self, waypoints: list[Waypoint]) -> int: ...

    def observe(self, views: tuple[str, ...]) -> Observation: ...


@dataclass
class Grasp:
    """A chosen grasp: tool yaw (rad), pad gap to pre-open to (m), grasp point float[3] (m)."""

    yaw_rad: float
    opening_m: float
    point_m: np.ndarray


@dataclass
class PickOutcome:
    """The result of one pixel pick.

    Attributes:
        ok: a stable grasp of a matching brick (by the post-condition).
        failure: None, ``perception`` (no matching brick seen) or ``grasp`` (none reachable, upright or free to
            grasp; the grasp did not hold).
        reason: one sentence naming what was wanted and what went wrong.
        estimate: the close look's detection of the brick grasped (or last tried).
        localize_s: compute time of each detection (survey and close looks); ``look_s``: the close looks' alone.
        grasps: grasps executed.
        skipped: the matching bricks passed over, and why (fallen over, out of reach, no free grasp).
    """

    ok: bool
    failure: str | None
    reason: str
    cycles: int = 0
    estimate: BrickDetection | None = None
    grasp: Grasp | None = None
    localize_s: list[float] = field(default_factory=list)
    look_s: list[float] = field(default_factory=list)
    grasps: int = 0
    skipped: list[str] = field(default_factory=list)


def _want(btype: str, color: str | None) -> str:
    return f"{color + ' ' if color else ''}{btype}"


def finger_boxes(centre_xy: np.ndarray, yaw_rad: float, opening_m: float, margin_m: float) -> list[np.ndarray]:
    """The two pads' swept footprints float[4,2] (world x/y corners) at a grasp, grown by ``margin_m``."""
    n = np.array([-math.sin(yaw_rad), math.cos(yaw_rad)])  # the closing axis: tool y
    t = np.array([math.cos(yaw_rad), math.sin(yaw_rad)])
    lo, hi = opening_m / 2 - margin_m, opening_m / 2 + PAD_THICKNESS_M + margin_m
    half_w = PAD_WIDTH_M / 2 + margin_m
    boxes = []
    for side in (1.0, -1.0):
        a, b = side * lo, side * hi
        boxes.append(np.array([centre_xy + a * n + half_w * t, centre_xy + b * n + half_w * t,
                               centre_xy + b * n - half_w * t, centre_xy + a * n - half_w * t]))
    return boxes


def _inside(points: np.ndarray, centre_xy: np.ndarray, yaw_rad: float, opening_m: float, margin_m: float) -> int:
    """Points float[N,2] within either pad's swept box."""
    if len(points) == 0:
        return 0
    n = np.array([-math.sin(yaw_rad), math.cos(yaw_rad)])
    t = np.array([math.cos(yaw_rad), math.sin(yaw_rad)])
    rel = points - centre_xy
    along, across = np.abs(rel @ n), np.abs(rel @ t)
    hit = (along >= opening_m / 2 - margin_m) & (along <= opening_m / 2 + PAD_THICKNESS_M + margin_m) & \
        (across <= PAD_WIDTH_M / 2 + margin_m)
    return int(hit.sum())


def choose_grasp(target: BrickDetection, obstacles_xy: np.ndarray, cfg: PixelPickConfig,
                 prefer_yaw: float = 0.0, across: str | None = None,
                 max_opening_m: float = 0.071) -> tuple[Grasp | None, str]:
    """A collision-free top grasp of ``target`` given the x/y points of everything else near it.

    Tool yaws close the fingers across the brick's width (:func:`~brickcraft.skills.pick.grasp_yaw`); a square
    brick may also be taken across the other side. ``across="length"`` (a 2x4 the plan places closed along its
    long side, issue 17): the fingers close along its length instead, pre-opened as wide as the gripper allows.
    Each candidate must leave both pads' swept boxes empty of ``obstacles_xy``; among the free ones the yaw
    nearest ``prefer_yaw``. Returns (grasp, "") or (None, why).
    """
    bt = get_brick_type(target.type)
    g0 = grasp_yaw(target.yaw_rad, bt.length, bt.width)
    if bt.length != bt.width and across == "length":
        opening = min(bt.length * bt.pitch_m + 2 * cfg.finger_clearance_m, max_opening_m)
        if opening <= bt.length * bt.pitch_m:
            return None, f"the {target.describe()} is too long for the opened gripper ({max_opening_m * 1000:.0f} mm)"
        yaws = [g0 + math.pi / 2]
    else:
        opening = bt.width * bt.pitch_m + 2 * cfg.finger_clearance_m
        yaws = [g0, g0 + math.pi / 2] if bt.length == bt.width else [g0]
    yaws = [(y + math.pi / 2) % math.pi - math.pi / 2 for y in yaws]
    free, blocked = [], []
    for y in yaws:
        hits = _inside(np.asarray(obstacles_xy).reshape(-1, 2), target.pos_m[:2], y, opening, cfg.margin_m)
        (free if hits == 0 else blocked).append((y, hits))
    if not free:
        hits = ", ".join(f"{math.degrees(y):.0f} deg: {h} points" for y, h in blocked)
        return None, (f"no collision-free grasp of the {target.describe()}: a neighbour stands in the fingers' way "
                      f"at every closing axis ({hits})")
    y = min(free, key=lambda yh: abs((yh[0] - prefer_yaw + math.pi / 2) % math.pi - math.pi / 2))[0]
    point = np.array([target.pos_m[0], target.pos_m[1], target.pos_m[2] + cfg.grasp_z_offset_m])
    return Grasp(float(y), float(opening), point), ""


def wrist_camera(calib: Calibration, proprio: Proprio, size: int) -> CameraModel:
    """The hand camera at the proprioceptive pose (hand-eye calibration)."""
    return wrist_camera_model(proprio.ee_pos_m, proprio.ee_quat, calib.wrist_cam_offset_m, calib.wrist_fov_deg, size)


def held_in_view(depth_m: np.ndarray, camera: CameraModel, proprio: Proprio, btype: str,
                 grasp_z_offset_m: float, grow_m: float = 0.006) -> float:
    """Share of the pixels around the held brick's expected image position whose 3-D point lies in the brick's
    expected box below the fingers (tool frame from proprioception): 1.0 when it hangs where it should."""
    bt = get_brick_type(btype)
    from brickcraft.sim.camera import quat_matrix

    rot = quat_matrix(proprio.ee_quat)
    centre = np.asarray(proprio.ee_pos_m) + rot @ np.array([0.0, 0.0, grasp_z_offset_m])
    uv = camera.project(centre[None])[0]
    h, w = np.asarray(depth_m).shape
    r = max(2, w // 32)  # a window a few pixels wide, scaled with the image
    i0, i1 = int(max(0, uv[1] - r)), int(min(h, uv[1] + r + 1))
    j0, j1 = int(max(0, uv[0] - r)), int(min(w, uv[0] + r + 1))
    if i0 >= i1 or j0 >= j1:
        return 0.0
    pts = backproject_image(depth_m, camera)[i0:i1, j0:j1].reshape(-1, 3)
    local = (pts - centre) @ rot  # into the tool frame
    half = np.array([bt.length * bt.pitch_m, bt.width * bt.pitch_m, bt.height_m]) / 2 + grow_m
    # the brick's yaw in the hand is either axis for a square brick; accept both footprints
    inside = np.all(np.abs(local) <= half, axis=1) | np.all(np.abs(local) <= half[[1, 0, 2]], axis=1)
    return float(inside.mean())


class PixelPick:
    """The pick from pixels (see the module docstring).

    Args:
        cfg: the pick's settings.
        calib: fixed calibration (it must have a pick-area camera).
        colors: the palette (colour names) bricks are classified into; None: every known colour.
    """

    def __init__(self, cfg: PixelPickConfig, calib: Calibration, colors=None) -> None:
        if calib.pick_camera is None or calib.pick_area_m is None:
            raise ValueError("pick=pixels needs a pick area (sim.pick_area): the calibration has no pick-area camera")
        self.cfg = cfg
        self.calib = calib
        self.colors = sorted(set(colors)) if colors is not None else None

    # --- looking --------------------------------------------------------------------------------------------
    def survey(self, arm: Arm, out: PickOutcome) -> list[BrickDetection]:
        obs = arm.observe(("pick",))
        f = obs.frames["pick"]
        det = detect_bricks(f.rgb, f.depth_m, self.calib.pick_camera, self.calib.table_height_m,
                            self.calib.pick_area_m, self.colors, DetectConfig())
        out.localize_s.append(det.seconds)
        return [b for b in det.bricks if b.top_m < 0.08]

    def close_look(self, arm: Arm, cand: BrickDetection, yaw: float, out: PickOutcome
                   ) -> tuple[BrickDetection | None, np.ndarray]:
        """Move the hand camera over ``cand``, re-detect; returns (the matching detection or None, obstacle x/y)."""
        top = self.calib.table_height_m + cand.top_m
        look = np.array([cand.pos_m[0], cand.pos_m[1], top + self.cfg.look_height_m])
        out.cycles += arm.move(self._transit(arm, look, yaw) + [Waypoint(look, yaw, 0.0, self.cfg.speed_mps, hold=1,
                                                                          name="look")])
        obs = arm.observe(("wrist_hi",))
        f = obs.frames["wrist_hi"]
        cam = wrist_camera(self.calib, obs.proprio, f.rgb.shape[1])
        det = detect_bricks(f.rgb, f.depth_m, cam, self.calib.table_height_m, self.calib.pick_area_m, self.colors,
                            DetectConfig())
        out.localize_s.append(det.seconds)
        out.look_s.append(det.seconds)
        on_table = [b for b in det.bricks if b.top_m < 0.08]
        near = [b for b in on_table if not b.truncated and b.type == cand.type and b.color == cand.color
                and np.hypot(*(b.pos_m[:2] - cand.pos_m[:2])) <= self.cfg.match_radius_m]
        if not near:
            return None, np.zeros((0, 2))
        best = min(near, key=lambda b: np.hypot(*(b.pos_m[:2] - cand.pos_m[:2])))
        others = [b.points_xy_m for b in det.bricks if b is not best and b.top_m < 0.08]
        return best, (np.concatenate(others) if others else np.zeros((0, 2)))

    def _transit(self, arm: Arm, goal: np.ndarray, yaw: float, gripper: float = 0.0) -> list[Waypoint]:
        """Waypoints up to the transit height and over to above ``goal`` (none when already near it)."""
        here = np.asarray(arm.observe(()).proprio.ee_pos_m, dtype=float)
        if np.hypot(*(here[:2] - goal[:2])) < 0.06:
            return []
        z = max(float(here[2]), self.cfg.transit_height_m)
        return [Waypoint(np.array([here[0], here[1], z]), yaw, gripper, self.cfg.speed_mps, name="up"),
                Waypoint(np.array([goal[0], goal[1], z]), yaw, gripper, self.cfg.speed_mps, name="over")]

    # --- the skill ------------------------------------------------------------------------------------------
    def _refusal(self, seen: list[BrickDetection], btype: str, color: str | None, out: PickOutcome) -> PickOutcome:
        want = _want(btype, color)
        same = [b for b in seen if (color is None or b.color == color)]
        fallen = [b for b in same if not b.upright and b.type is None]
        far = [b for b in same if b.upright and b.type == btype and not self._reachable(b)]
        if far:
            out.failure = "grasp"
            out.reason = f"the {want} in the pick area is out of the arm's reach ({far[0].describe()})"
        elif fallen:
            out.failure, out.reason = "grasp", (f"no upright {want} in the pick area: a {fallen[0].color} brick there "
                                                f"has fallen over ({fallen[0].describe()})")
        else:
            kinds = ", ".join(sorted({f"{b.color} {b.type or 'unknown'}" for b in seen})) or "nothing"
            out.failure, out.reason = "perception", f"no {want} visible in the pick area (seen: {kinds})"
        return out

    def _reachable(self, b: BrickDetection) -> bool:
        r = float(np.hypot(b.pos_m[0], b.pos_m[1]))
        return self.cfg.reach_min_m <= r <= self.cfg.reach_max_m

    def run(self, arm: Arm, btype: str, color: str | None = None, across: str | None = None) -> PickOutcome:
        """Pick an upright ``btype`` brick (of ``color``, or any colour when None) from the pick area; ``across``:
        ``length`` to close the fingers along a 2x4's long side (the plan's grasp), else across its width."""
        cfg = self.cfg
        out = PickOutcome(False, None, "")
        get_brick_type(btype)  # an unknown type raises here, naming it
        tried: list[np.ndarray] = []
        last_why = ""
        for _ in range(max(1, cfg.attempts)):
            seen = self.survey(arm, out)
            cands = [b for b in seen if b.upright and b.type == btype and (color is None or b.color == color)
                     and self._reachable(b)]
            for b in seen:
                if color is not None and b.color != color:
                    continue
                note = (f"{b.describe()}: out of reach" if b.upright and b.type == btype and not self._reachable(b)
                        else f"{b.describe()}" if not b.upright else "")
                if note and note not in out.skipped:
                    out.skipped.append(note)
            if not cands:
                return self._refusal(seen, btype, color, out) if not last_why else self._failed(out, last_why)
            cands.sort(key=lambda b: (any(np.hypot(*(b.pos_m[:2] - t)) < 0.02 for t in tried),
                                      -_coarse_clearance(b, seen)))
            for cand in cands[:cfg.candidates]:
                seen_yaw = grasp_yaw(cand.yaw_rad, *_dims(btype))
                est, obstacles = self.close_look(arm, cand, seen_yaw, out)
                if est is None:
                    last_why = f"the close look lost the {cand.describe()}"
                    continue
                grasp, why = choose_grasp(est, obstacles, cfg, prefer_yaw=seen_yaw, across=across,
                                          max_opening_m=self.calib.gripper_max_opening_m
                                          + 2 * self.calib.gripper_pad_offset_m)
                if grasp is None:
                    last_why = why
                    out.skipped.append(why)
                    continue
                out.estimate, out.grasp = est, grasp
                ok, why = self._grasp(arm, grasp, est, out, across)
                if ok:
                    out.ok, out.failure = True, None
                    out.reason = f"grasped the {est.describe()}" + \
                        (f"; skipped: {'; '.join(out.skipped)}" if out.skipped else "")
                    park = np.asarray(cfg.park_m, dtype=float)
                    out.cycles += arm.move(self._transit(arm, park, grasp.yaw_rad, 1.0) +
                                           [Waypoint(park, grasp.yaw_rad, 1.0, cfg.speed_mps, name="park")])
                    return out
                tried.append(est.pos_m[:2].copy())
                last_why = why
                break  # a failed grasp: a fresh survey
            else:
                if last_why:
                    return self._failed(out, last_why)
        return self._failed(out, last_why or f"no {_want(btype, color)} could be grasped")

    @staticmethod
    def _failed(out: PickOutcome, why: str) -> PickOutcome:
        out.ok, out.failure = False, ("perception" if why.startswith("the close look lost") else "grasp")
        out.reason = why
        return out

    def _grasp(self, arm: Arm, g: Grasp, est: BrickDetection, out: PickOutcome,
               across: str | None = None) -> tuple[bool, str]:
        cfg, calib = self.cfg, self.calib
        pre = calib.gripper_command(g.opening_m)
        above = g.point_m + np.array([0.0, 0.0, cfg.approach_height_m])
        lift = g.point_m + np.array([0.0, 0.0, cfg.lift_height_m])
        out.grasps += 1
        out.cycles += arm.move(self._transit(arm, above, g.yaw_rad) + [
            Waypoint(above, g.yaw_rad, pre, cfg.speed_mps, name="above"),
            Waypoint(g.point_m, g.yaw_rad, pre, cfg.descend_speed_mps, hold=1, name="descend"),
            Waypoint(g.point_m, g.yaw_rad, 1.0, cfg.descend_speed_mps, hold=cfg.close_cycles, name="close"),
            Waypoint(lift, g.yaw_rad, 1.0, cfg.speed_mps, name="lift"),
        ])
        obs = arm.observe(("wrist",))
        bt = get_brick_type(est.type)
        width = (bt.length if across == "length" and bt.length != bt.width else bt.width) * bt.pitch_m
        opening = float(obs.proprio.gripper_opening_m)
        if abs(opening - width) > cfg.width_tol_m:
            why = (f"grasp of the {est.describe()} did not hold: finger opening {opening * 1000:.1f} mm, "
                   f"the brick is {width * 1000:.0f} mm across the grasp")
        else:
            f = obs.frames["wrist"]
            seen = held_in_view(f.depth_m, wrist_camera(calib, obs.proprio, f.rgb.shape[1]), obs.proprio, est.type,
                                cfg.grasp_z_offset_m)
            if seen >= cfg.held_fraction:
                return True, ""
            why = f"the wrist view does not show the {est.describe()} between the fingers ({seen:.0%} of it)"
        out.cycles += arm.move([Waypoint(lift, g.yaw_rad, 0.0, cfg.speed_mps, hold=3, name="open")])
        return False, why


def _dims(btype: str) -> tuple[int, int]:
    bt = get_brick_type(btype)
    return bt.length, bt.width


def _coarse_clearance(b: BrickDetection, seen: list[BrickDetection]) -> float:
    """The distance from ``b``'s centre to the nearest other brick's centre in the survey (m)."""
    d = [float(np.hypot(*(o.pos_m[:2] - b.pos_m[:2]))) for o in seen if o is not b]
    return min(d) if d else math.inf

