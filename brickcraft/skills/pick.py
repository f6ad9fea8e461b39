"""Pick skill: pose-based top grasp of the next brick from the feeder (or wherever it lies).

The brick's pose comes from the simulator plus configurable Gaussian noise — the documented stand-in for a
6D pose estimator. Motion: Cartesian min-jerk approach above the brick, descend, close, lift.
Pre-condition: the brick is visible from the workspace camera (ray casts to its top), reachable, and upright
(tilt within ``upright_tol_deg``: a top grasp of a brick lying on an edge or its side holds it skewed).
Post-condition: a stable grasp — the brick is held, moved up with the gripper, upright in the hand, and the
finger opening matches its width.

PRIVILEGED: this is the pose pick, an oracle (the named oracle module of the observation contract). It reads
simulator poses and ray casts and drives the world itself, so it takes the
:class:`~brickcraft.sim.privileged.Privileged` handle (``pick(priv, ...)``); a run that picks this way reports
``privileged: 1``. The helpers below take that handle's world.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brickcraft.sim.geometry import quat_yaw_rad
from brickcraft.sim.privileged import Privileged
from brickcraft.sim.trajectory import Waypoint, run_waypoints


@dataclass
class PickConfig:
    """Pick parameters (metres, m/s, degrees)."""

    pose_noise_xy_mm: float = 0.5
    pose_noise_yaw_deg: float = 1.0
    approach_height_m: float = 0.07
    lift_height_m: float = 0.14
    grasp_z_offset_m: float = 0.004
    speed_mps: float = 0.3
    descend_speed_mps: float = 0.1
    close_cycles: int = 6
    width_tol_m: float = 0.004
    min_lift_m: float = 0.03
    reach_min_m: float = 0.25
    reach_max_m: float = 0.80
    upright_tol_deg: float = 10.0
    #: least height of the way to the brick (0: as high as the brick's approach or the hand already is)
    transit_height_m: float = 0.0


@dataclass
class Condition:
    """A checked pre-/post-condition."""

    ok: bool
    reason: str = ""


@dataclass
class PickResult:
    """Outcome of one pick.

    Attributes:
        discard: after a failure, the brick cannot be picked where it lies (out of the arm's reach, off the
            table, not visible, not upright): the runner takes it away and the feeder supplies a fresh one.
    """

    ok: bool
    reason: str
    cycles: int
    opening_m: float
    discard: bool = False


def estimate_pose(world, brick_id: str, rng: np.random.Generator, cfg: PickConfig) -> tuple[np.ndarray, float]:
    """Noisy brick pose (centre float[3], yaw rad): simulator truth plus Gaussian noise (6D-estimation stand-in)."""
    pos, quat = world.brick_pose(brick_id)
    noisy = pos + np.r_[rng.normal(0.0, cfg.pose_noise_xy_mm / 1000.0, 2), 0.0]
    return noisy, quat_yaw_rad(quat) + math.radians(rng.normal(0.0, cfg.pose_noise_yaw_deg))


def grasp_yaw(brick_yaw: float, length: int, width: int) -> float:
    """Tool yaw that closes the fingers across the brick's width (its y side), nearest to 0."""
    # fingers close along tool y; the brick's width is along its own y axis
    period = math.pi / 2 if length == width else math.pi
    return (brick_yaw + period / 2) % period - period / 2


def visible(world, brick_id: str) -> bool:
    """True when a ray from the workspace camera reaches the brick's top (centre or a corner) first.

    The robot's own links do not count as occluders (they move out of the way; the pose estimate is taken
    from an unoccluded view in a real system).
    """
    p = world.p
    body = world.bodies[brick_id]
    pos, quat = world.brick_pose(brick_id)
    bt = world.brick_of[body].type
    rot = np.asarray(p.getMatrixFromQuaternion(quat)).reshape(3, 3)
    sx, sy, sz = bt.size_m
    pts = [pos + rot @ np.array([ax * sx * 0.4, ay * sy * 0.4, sz / 2 - 0.002])
           for ax, ay in ((0, 0), (1, 1), (-1, 1), (1, -1), (-1, -1))]
    eye = np.asarray(world.camera.eye_m)
    uv = world.camera.project(np.asarray(pts))
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < world.camera.width) & (uv[:, 1] >= 0) & (uv[:, 1] < world.camera.height)
    if not inside.any():
        return False
    from brickcraft.sim.robot import SCENE_RAY_MASK

    hits = p.rayTestBatch([eye.tolist()] * len(pts), [list(x) for x in pts], collisionFilterMask=SCENE_RAY_MASK,
                          physicsClientId=world.cid)
    return any(h[0] == body for h, ok in zip(hits, inside) if ok)


def tilt_deg(world, brick_id: str) -> float:
    """Angle (degrees) between the brick's up axis and the world's (the 6D pose estimate's tilt)."""
    _, quat = world.brick_pose(brick_id)
    up_z = float(np.asarray(world.p.getMatrixFromQuaternion(quat)).reshape(3, 3)[2, 2])
    return math.degrees(math.acos(max(-1.0, min(1.0, up_z))))


def upright_condition(world, brick_id: str, cfg: PickConfig, where: str = "lies") -> Condition:
    """The brick stands (or hangs) within ``upright_tol_deg`` of upright."""
    t = tilt_deg(world, brick_id)
    if t > cfg.upright_tol_deg:
        return Condition(False, f"brick {brick_id!r} is not upright: it {where} tilted {t:.0f} deg "
                                f"(a top grasp needs <= {cfg.upright_tol_deg:.0f})")
    return Condition(True)


def pick_precondition(world, brick_id: str, cfg: PickConfig) -> Condition:
    """Brick visible from the workspace camera, within the arm's reach, and upright."""
    if brick_id not in world.bodies:
        return Condition(False, f"brick {brick_id!r} is not in the world")
    pos, _ = world.brick_pose(brick_id)
    r = float(np.hypot(pos[0], pos[1]))
    if not cfg.reach_min_m <= r <= cfg.reach_max_m or pos[2] < -0.01:
        return Condition(False, f"brick {brick_id!r} out of reach (radius {r:.3f} m)")
    if not visible(world, brick_id):
        return Condition(False, f"brick {brick_id!r} not visible from the workspace camera")
    return upright_condition(world, brick_id, cfg)


def grasp_postcondition(world, brick_id: str, cfg: PickConfig, rest_z_m: float | None = None,
                        across: str | None = None) -> Condition:
    """Stable grasp: held, lifted with the gripper, upright in the hand, finger opening at the brick's width (its
    length when ``across`` is ``length``)."""
    body = world.bodies.get(brick_id)
    if body is None or world.held != body:
        return Condition(False, "brick not held (dropped or never grasped)")
    bt = world.brick_of[body].type
    opening = world.robot.opening_m()
    span = (bt.length if across == "length" else bt.width) * bt.pitch_m
    if abs(opening - span) > cfg.width_tol_m:
        return Condition(False, f"finger opening {opening * 1000:.1f} mm does not match the brick's "
                                f"{'length' if across == 'length' else 'width'} {span * 1000:.1f} mm")
    pos, _ = world.brick_pose(brick_id)
    ee, _ = world.robot.ee_pose()
    if np.linalg.norm(pos - ee) > 0.03:
        return Condition(False, "brick is not between the fingers")
    if rest_z_m is not None and pos[2] - rest_z_m < cfg.min_lift_m:
        return Condition(False, f"brick did not lift with the gripper ({(pos[2] - rest_z_m) * 1000:.0f} mm)")
    return upright_condition(world, brick_id, cfg, where="hangs in the hand")


def pick(priv: Privileged, brick_id: str, cfg: PickConfig | None = None, rng: np.random.Generator | None = None,
         check_visible: bool = True, across: str | None = None) -> PickResult:
    """Pick a brick: approach, descend, close, lift; then check the post-condition (``priv``: the handle).
    ``across="length"``: close the fingers along a 2x4's long side (the plan's grasp axis), else across its width."""
    world = priv.world
    cfg = cfg or PickConfig()
    rng = rng or np.random.default_rng(0)
    pre = pick_precondition(world, brick_id, cfg) if check_visible else Condition(True)
    if not pre.ok:
        return _failed(world, brick_id, cfg, pre, 0)
    if world.held is not None:
        world.release_grasp()
    bt = world.brick_of[world.bodies[brick_id]].type
    pos, yaw = estimate_pose(world, brick_id, rng, cfg)
    rest_z = float(world.brick_pose(brick_id)[0][2])
    gy = grasp_yaw(yaw, bt.length, bt.width)
    if across == "length" and bt.length != bt.width:
        gy = (gy + math.pi) % math.pi - math.pi / 2  # a quarter turn: the fingers close along the length
    ee_now, _ = world.robot.ee_pose()
    last = world.control.last_target  # the arm's last command: keep its yaw on the way up
    safe_z = max(float(ee_now[2]), pos[2] + cfg.approach_height_m, cfg.transit_height_m)
    grasp_p = pos + np.array([0.0, 0.0, cfg.grasp_z_offset_m])
    wps = [
        Waypoint(np.array([ee_now[0], ee_now[1], safe_z]), last[1] if last else gy,
                 0.0, cfg.speed_mps, name="up"),
        Waypoint(np.array([pos[0], pos[1], safe_z]), gy, 0.0, cfg.speed_mps, name="above"),
        Waypoint(grasp_p, gy, 0.0, cfg.descend_speed_mps, hold=1, name="descend"),
        Waypoint(grasp_p, gy, 1.0, cfg.descend_speed_mps, hold=cfg.close_cycles, name="close"),
        Waypoint(np.array([pos[0], pos[1], pos[2] + cfg.lift_height_m]), gy, 1.0, cfg.speed_mps, name="lift"),
    ]
    cycles = run_waypoints(world, wps)
    post = grasp_postcondition(world, brick_id, cfg, rest_z, across)
    if not post.ok:
        return _failed(world, brick_id, cfg, post, cycles)
    return PickResult(True, post.reason, cycles, world.robot.opening_m())


def _failed(world, brick_id: str, cfg: PickConfig, why: Condition, cycles: int) -> PickResult:
    """A failed pick: a brick still in the hand is put down (a skewed grasp is not assembled), and the result
    says whether the brick can be tried again where it now lies."""
    opening = world.robot.opening_m()
    body = world.bodies.get(brick_id)
    if body is not None and world.held == body:
        world.release_grasp("pick failed")
    discard = True
    if body is not None:
        pos, _ = world.brick_pose(brick_id)
        discard = bool(np.hypot(pos[0], pos[1]) > cfg.reach_max_m or pos[2] < -0.05 or "visible" in why.reason
                       or "upright" in why.reason)
    return PickResult(False, why.reason, cycles, opening, discard)
