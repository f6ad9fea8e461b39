"""The simulated workspace: table, studded baseplate, arm + gripper, brick feeder, two cameras, interlocks.

One PyBullet DIRECT client per :class:`World`; several worlds per process are fine, and a world is
rebuilt from its (picklable) :class:`WorldConfig` in any process. Control is a 10 Hz loop of absolute
end-effector targets (:class:`Action`); each control cycle runs ``substeps`` physics steps at 240 Hz with
IK + joint position control on a target interpolated linearly from the previous one.

Grasping: when the gripper is commanded closed and both fingers touch the same free brick, a fixed
"grasp" constraint with a maximum force of ``grasp_force_n`` (the friction the pads can hold) attaches it to
the hand; if the brick then slips more than ``slip_m`` / ``slip_deg`` from its grasped pose (overload), the
grasp is lost. Opening the gripper releases it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from brickcraft.bricks.library import DUPLO_PITCH_M, BrickType
from brickcraft.bricks.model import Brick
from brickcraft.sim.camera import CameraModel, Frame, Lighting, nominal_workspace_camera
from brickcraft.sim.geometry import (NOMINAL_OFFSET_STUDS, PLATE_ORIGIN_M, PLATE_STUDS, PLATE_THICKNESS_M,
                                     brick_pose_m, yaw_quat_xyzw)
from brickcraft.sim.interlock import Interlock, InterlockConfig
from brickcraft.sim.meshes import create_brick_shapes, create_plate_shapes
from brickcraft.sim.robot import ROBOTS, RobotArm, tool_quat_xyzw

PLATE_RGBA = (0.2, 0.55, 0.25, 1)
TABLE_RGBA = (0.75, 0.65, 0.5, 1)


def color_rgba(name: str) -> tuple[float, float, float, float]:
    """RGBA of a colour name from :mod:`brickcraft.bricks.colors` (unknown names raise there)."""
    from brickcraft.bricks.colors import rgb

    return (*rgb(name), 1.0)


@dataclass
class Action:
    """One 10 Hz command: absolute EE target (world frame) and gripper.

    Attributes:
        pos_m: grasp-point target float[3] (world, metres).
        yaw_rad: tool yaw about world z (0: fingers close along world y).
        gripper: 0 = open .. 1 = closed.
        max_push_n: guarded move (0 = off): while something is held and ``World.support_force_n`` (what the held
            brick and the hand rest on pushes back with) exceeds this, checked at every IK update of the cycle,
            the descent holds at the current height (backing off a little) for the rest of the cycle -- the
            force-limited Cartesian move of a real arm, at physics rate instead of the 10 Hz of the policy.
    """

    pos_m: np.ndarray
    yaw_rad: float
    gripper: float
    max_push_n: float = 0.0

    @staticmethod
    def from_delta(proprio: "Proprio", dpos_m, dyaw_rad: float, gripper: float, yaw_rad: float) -> "Action":
        """An absolute action from a delta on the current EE position and a given current yaw."""
        return Action(np.asarray(proprio.ee_pos_m) + np.asarray(dpos_m), yaw_rad + dyaw_rad, gripper)

    def as_array(self) -> np.ndarray:
        """float[5]: x, y, z, yaw, gripper."""
        return np.array([*np.asarray(self.pos_m, dtype=float), self.yaw_rad, self.gripper])


@dataclass
class Proprio:
    """Proprioception.

    Attributes:
        ee_pos_m: float[3] grasp point.
        ee_quat: float[4] xyzw.
        gripper_opening_m: distance between the pads.
        wrist_force_n: float[3] external force on the hand (world axes), minus the hand's and held brick's weight.
    """

    ee_pos_m: np.ndarray
    ee_quat: np.ndarray
    gripper_opening_m: float
    wrist_force_n: np.ndarray

    def as_array(self) -> np.ndarray:
        return np.concatenate([self.ee_pos_m, self.ee_quat, [self.gripper_opening_m], self.wrist_force_n])


@dataclass
class Observation:
    """What one control cycle observes: rendered views by name and proprioception."""

    frames: dict[str, Frame]
    proprio: Proprio
    t: int


@dataclass
class WorldConfig:
    """Everything a world is built from (picklable)."""

    robot: str = "panda_long"
    time_step_s: float = 1.0 / 240.0
    control_hz: float = 10.0
    workspace_size: int = 96
    wrist_size: int = 96
    wrist_fov_deg: float = 70.0
    renderer: str = "tiny"
    #: ``low``: decimated robot visual meshes and a lighter baseplate visual mesh (see docs/sim.md, Speed);
    #: ``full``: the stock Panda visual meshes and the plate's collision mesh as its visual. Physics is identical.
    visual_detail: str = "low"
    solver_iterations: int = 60
    grasp_force_n: float = 40.0
    hold_stiffness_n_per_m: float = 5000.0
    #: guarded moves (``Action.max_push_n``): back-off per newton above the limit and at most per IK update
    push_backoff_m_per_n: float = 2e-5
    push_backoff_max_m: float = 2e-4
    slip_m: float = 0.006
    slip_deg: float = 8.0
    feeder_pos_m: tuple[float, float] = (0.42, 0.26)
    feeder_yaw_rad: float = 0.0
    offset_studs: tuple[int, int] = NOMINAL_OFFSET_STUDS
    interlock: InterlockConfig = field(default_factory=InterlockConfig)

    @property
    def substeps(self) -> int:
        return int(round(1.0 / (self.control_hz * self.time_step_s)))


class World:
    """One live PyBullet world."""

    def __init__(self, config: WorldConfig | None = None) -> None:
        import pybullet as p

        self.p = p
        self.cfg = config or WorldConfig()
        if self.cfg.robot not in ROBOTS:
            raise KeyError(f"unknown robot {self.cfg.robot!r}; known: {', '.join(ROBOTS)}")
        self.cid = p.connect(p.DIRECT)
        p.resetSimulation(physicsClientId=self.cid)
        p.setGravity(0, 0, -9.81, physicsClientId=self.cid)
        p.setPhysicsEngineParameter(fixedTimeStep=self.cfg.time_step_s, numSolverIterations=self.cfg.solver_iterations,
                                    physicsClientId=self.cid)
        self.offset = tuple(self.cfg.offset_studs)
        self.camera: CameraModel = nominal_workspace_camera(self.cfg.workspace_size, self.cfg.workspace_size)
        self.lighting = Lighting()
        self._shape_cache: dict[tuple[str, str], tuple[int, int]] = {}
        self._build_static()
        self.robot = RobotArm(self.cid, ROBOTS[self.cfg.robot],
                              visual="lowpoly" if self.cfg.visual_detail == "low" else "full")
        self.interlock = Interlock(self.cid, self.plate, self.cfg.interlock)
        self.bodies: dict[str, int] = {}
        self.brick_of: dict[int, Brick] = {}
        self.distractors: list[int] = []
        self.held: int | None = None
        self._grasp_cid: int | None = None
        self._grasp_rel = None
        self._hold_anchor: np.ndarray | None = None
        self._finger_nocollide: set[int] = set()
        self.events: list[tuple] = []
        self.t = 0
        self._last_target = None
        self.max_contact_n: dict[int, float] = {}
        self.push_stops = 0  # cycles in which a guarded move (Action.max_push_n) stopped the descent
        self._calibrate_wrist()

    # --- construction ---------------------------------------------------------------------------------------
    def _build_static(self) -> None:
        p, c = self.p, self.cid
        half = [0.6, 0.6, 0.02]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=list(TABLE_RGBA), physicsClientId=c)
        self.table = p.createMultiBody(0, col, vis, [0.4, 0.0, -0.02], physicsClientId=c)
        if self.cfg.visual_detail not in ("low", "full"):
            raise ValueError(f"visual_detail must be 'low' or 'full', got {self.cfg.visual_detail!r}")
        col, vis = create_plate_shapes(c, DUPLO_PITCH_M, PLATE_RGBA, light_visual=self.cfg.visual_detail == "low")
        centre = PLATE_ORIGIN_M + np.array([PLATE_STUDS[0] * DUPLO_PITCH_M / 2, PLATE_STUDS[1] * DUPLO_PITCH_M / 2,
                                            -PLATE_THICKNESS_M / 2])
        self.plate = p.createMultiBody(0, col, vis, centre.tolist(), physicsClientId=c)
        for b in (self.table, self.plate):
            p.changeDynamics(b, -1, lateralFriction=0.6, physicsClientId=c)

    def _shapes(self, bt: BrickType, color: str) -> tuple[int, int]:
        key = (bt.name, color)
        if key not in self._shape_cache:
            self._shape_cache[key] = create_brick_shapes(self.cid, bt, color_rgba(color))
        return self._shape_cache[key]

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self.cid is not None:
            try:
                self.p.disconnect(physicsClientId=self.cid)
            except Exception:  # already gone
                pass
            self.cid = None

    def __enter__(self) -> "World":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    # --- bricks ---------------------------------------------------------------------------------------------
    def add_brick(self, brick: Brick, locked: bool = True, pos_m=None, quat_xyzw=None) -> int:
        """Create a brick body; at its grid pose (``brick.pos`` + offset) locked, or free at a world pose."""
        p = self.p
        if brick.id in self.bodies:
            raise ValueError(f"brick id {brick.id!r} already in the world")
        col, vis = self._shapes(brick.type, brick.color)
        if pos_m is None:
            pos_m, q = brick_pose_m(brick, self.offset)
            quat_xyzw = q if quat_xyzw is None else quat_xyzw
        quat_xyzw = yaw_quat_xyzw(0.0) if quat_xyzw is None else quat_xyzw
        body = p.createMultiBody(brick.type.mass_kg, col, vis, list(pos_m), list(quat_xyzw), physicsClientId=self.cid)
        p.changeDynamics(body, -1, lateralFriction=0.6, spinningFriction=0.001, physicsClientId=self.cid)
        self.bodies[brick.id] = body
        self.brick_of[body] = brick
        self.interlock.add_brick(body, brick.type)
        if locked:
            x, y, z = brick.pos
            self.interlock.lock_at(body, (x + self.offset[0], y + self.offset[1], z), brick.rot)
        else:
            p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.cid)
        return body

    def remove_brick(self, brick_id: str) -> None:
        body = self.bodies.pop(brick_id)
        if self.held == body:
            self.release_grasp()
        self.interlock.remove_brick(body)
        self.brick_of.pop(body, None)
        self.p.removeBody(body, physicsClientId=self.cid)

    def spawn_at_feeder(self, brick: Brick, dpos_m=(0.0, 0.0), dyaw_rad: float = 0.0) -> int:
        """Put a free brick on the table at the feeder (the supply the pick skill takes from)."""
        fx, fy = self.cfg.feeder_pos_m
        pos = [fx + dpos_m[0], fy + dpos_m[1], brick.type.height_m / 2.0 + 0.0005]
        return self.add_brick(brick, locked=False, pos_m=pos,
                              quat_xyzw=yaw_quat_xyzw(self.cfg.feeder_yaw_rad + dyaw_rad + brick.rot * math.pi / 2))

    def add_distractor(self, kind: str, pos_m, size_m: float, rgba) -> int:
        """A static distractor object on the table (``box`` / ``cylinder`` / ``sphere``)."""
        p, c = self.p, self.cid
        if kind == "box":
            vis = p.createVisualShape(p.GEOM_BOX, halfExtents=[size_m / 2] * 3, rgbaColor=list(rgba), physicsClientId=c)
        elif kind == "cylinder":
            vis = p.createVisualShape(p.GEOM_CYLINDER, radius=size_m / 2, length=size_m, rgbaColor=list(rgba),
                                      physicsClientId=c)
        elif kind == "sphere":
            vis = p.createVisualShape(p.GEOM_SPHERE, radius=size_m / 2, rgbaColor=list(rgba), physicsClientId=c)
        else:
            raise ValueError(f"unknown distractor kind {kind!r} (box, cylinder, sphere)")
        body = p.createMultiBody(0, -1, vis, list(pos_m), physicsClientId=c)
        self.distractors.append(body)
        return body

    def brick_pose(self, brick_id: str) -> tuple[np.ndarray, np.ndarray]:
        """World pose (centre float[3], quat_xyzw float[4]) of a brick body."""
        pos, q = self.p.getBasePositionAndOrientation(self.bodies[brick_id], physicsClientId=self.cid)
        return np.asarray(pos), np.asarray(q)

    def push(self, brick_id: str, force_n, point_m=None) -> None:
        """Apply an external force for one physics step (world frame, N): to a free brick physically, to a locked
        one as a load on the structure (it may break connections)."""
        body = self.bodies[brick_id]
        point = self.brick_pose(brick_id)[0] if point_m is None else np.asarray(point_m, float)
        if self.interlock.locked(body):
            self.interlock.add_external_load(body, force_n, point)
        else:
            self.p.applyExternalForce(body, -1, list(force_n), point.tolist(), self.p.WORLD_FRAME,
                                      physicsClientId=self.cid)

    def step_physics(self, n: int = 1) -> None:
        """Advance physics (and interlock bookkeeping) by ``n`` steps without new commands."""
        for _ in range(n):
            self.robot.apply_targets()
            self.p.stepSimulation(physicsClientId=self.cid)
            self.t += 1
            self.interlock.step()

    def engaged(self) -> dict[str, tuple[tuple[int, int, int], int]]:
        """Ground truth: brick id -> (design-frame grid pos, rot) of every brick locked to the baseplate."""
        out = {}
        for body, (cell, rot) in self.interlock.engaged().items():
            b = self.brick_of.get(body)
            if b is not None:
                out[b.id] = ((cell[0] - self.offset[0], cell[1] - self.offset[1], cell[2]), rot)
        return out

    # --- grasp ----------------------------------------------------------------------------------------------
    def _finger_contacts(self) -> set[int]:
        p, s = self.p, self.robot.spec
        touched = None
        for j in s.finger_joints:
            bodies = {c[2] for c in p.getContactPoints(bodyA=self.robot.body, linkIndexA=j, physicsClientId=self.cid)
                      if c[2] in self.brick_of}
            touched = bodies if touched is None else touched & bodies
        return touched or set()

    def _try_grasp(self) -> None:
        for body in self._finger_contacts():
            self._attach_body(body)
            self.events.append(("grasp", self.t, body))
            return

    def _attach_body(self, body: int, opening_m: float | None = None) -> None:
        """Fixed grasp constraint hand -> body at the current relative pose; fingers frozen, their collisions off."""
        p = self.p
        ee_pos, ee_q = self.robot.ee_pose()
        bpos, bq = p.getBasePositionAndOrientation(body, physicsClientId=self.cid)
        ipos, iq = p.invertTransform(ee_pos.tolist(), ee_q.tolist())
        rpos, rq = p.multiplyTransforms(ipos, iq, bpos, bq)
        self._grasp_rel = (np.asarray(rpos), np.asarray(rq))
        self.held = body
        if self.interlock.locked(body):
            # a brick fixed in the structure: the hand holds it through the compliant pad model
            self._hold_anchor = ee_pos.copy()
            self._grasp_cid = None
        else:
            self._hold_anchor = None
            self._grasp_cid = p.createConstraint(self.robot.body, self.robot.spec.ee_link, body, -1, p.JOINT_FIXED,
                                                 [0, 0, 0], rpos, [0, 0, 0], parentFrameOrientation=rq,
                                                 physicsClientId=self.cid)
            p.changeConstraint(self._grasp_cid, maxForce=self.cfg.grasp_force_n, physicsClientId=self.cid)
        for j in self.robot.spec.finger_joints:
            p.setCollisionFilterPair(self.robot.body, body, j, -1, 0, physicsClientId=self.cid)
        self._finger_nocollide.discard(body)
        self.robot.freeze_fingers(self.robot.opening_m() if opening_m is None else opening_m)

    def release_grasp(self, reason: str = "release") -> None:
        """Drop the grasp constraint (the brick stays where physics takes it); the fingers follow commands again."""
        if self._grasp_cid is not None:
            self.p.removeConstraint(self._grasp_cid, physicsClientId=self.cid)
        if self.held is not None:
            self.events.append((reason, self.t, self.held))
            self._finger_nocollide.add(self.held)
        self._grasp_cid, self.held, self._grasp_rel, self._hold_anchor = None, None, None, None
        self.robot.freeze_fingers(None)

    def _restore_finger_collisions(self) -> None:
        """Fingers collide with a released brick again once they have opened clear of it."""
        p = self.p
        for body in list(self._finger_nocollide):
            if body not in self.brick_of:
                self._finger_nocollide.discard(body)
                continue
            if self.robot.opening_m() > self.brick_of[body].type.width * self.brick_of[body].type.pitch_m + 0.004 \
                    or self._ee_distance(body) > 0.06:
                for j in self.robot.spec.finger_joints:
                    p.setCollisionFilterPair(self.robot.body, body, j, -1, 1, physicsClientId=self.cid)
                self._finger_nocollide.discard(body)

    def _ee_distance(self, body: int) -> float:
        bpos, _ = self.p.getBasePositionAndOrientation(body, physicsClientId=self.cid)
        return float(np.linalg.norm(np.asarray(bpos) - self.robot.ee_pose()[0]))

    def _regrasp_in_place(self) -> None:
        """Re-anchor the grasp constraint at the current relative pose (after a snap)."""
        body = self.held
        if body is None:
            return
        opening = self.robot.frozen_opening_m
        if self._grasp_cid is not None:
            self.p.removeConstraint(self._grasp_cid, physicsClientId=self.cid)
        self._grasp_cid = None
        self._attach_body(body, opening)

    def hold_force_n(self) -> np.ndarray:
        """Force float[3] the pads exert on a held *locked* brick (zero otherwise): a stiff spring from the grasp
        pose, saturating at ``grasp_force_n``."""
        if self.held is None or self._hold_anchor is None:
            return np.zeros(3)
        d = self.robot.ee_pose()[0] - self._hold_anchor
        f = self.cfg.hold_stiffness_n_per_m * d
        n = float(np.linalg.norm(f))
        return f * (self.cfg.grasp_force_n / n) if n > self.cfg.grasp_force_n else f

    def _check_slip(self) -> None:
        if self.held is None or self._hold_anchor is not None:
            return
        p = self.p
        ee_pos, ee_q = self.robot.ee_pose()
        bpos, bq = p.getBasePositionAndOrientation(self.held, physicsClientId=self.cid)
        ipos, iq = p.invertTransform(ee_pos.tolist(), ee_q.tolist())
        rpos, rq = p.multiplyTransforms(ipos, iq, bpos, bq)
        dpos = np.linalg.norm(np.asarray(rpos) - self._grasp_rel[0])
        dq = abs(float(np.dot(np.asarray(rq), self._grasp_rel[1])))
        dang = math.degrees(2 * math.acos(min(1.0, dq)))
        if dpos > self.cfg.slip_m or dang > self.cfg.slip_deg:
            self.release_grasp("slip")

    # --- control --------------------------------------------------------------------------------------------
    def teleport_ee(self, pos_m, yaw_rad: float, gripper: float = 0.0, iters: int = 4) -> None:
        """Reset the arm to an IK solution of an EE pose (setup only; no physics in between)."""
        q = None
        for _ in range(iters):
            q = self.robot.solve_ik(pos_m, tool_quat_xyzw(yaw_rad))
            for j, v in zip(self.robot.spec.arm_joints, q):
                self.p.resetJointState(self.robot.body, j, v, 0.0, physicsClientId=self.cid)
        self.robot.set_arm_target(q)
        self.robot.set_gripper(gripper)
        for j in self.robot.spec.finger_joints:
            self.p.resetJointState(self.robot.body, j, self.robot.finger_target, 0.0, physicsClientId=self.cid)
        self.robot.apply_targets()
        self._last_target = (np.asarray(pos_m, dtype=float), float(yaw_rad))

    def attach(self, brick_id: str) -> None:
        """Grasp a brick that is already between the fingers (setup for trials that start holding it)."""
        self.release_grasp()
        body = self.bodies[brick_id]
        self.interlock.release(body)
        bt = self.brick_of[body].type
        self._attach_body(body, bt.width * bt.pitch_m - 0.001)
        for j in self.robot.spec.finger_joints:
            self.p.resetJointState(self.robot.body, j, self.robot.finger_target, 0.0, physicsClientId=self.cid)

    def step(self, action: Action) -> None:
        """Run one control cycle (``substeps`` physics steps) towards an absolute action."""
        p, r = self.p, self.robot
        tgt = np.asarray(action.pos_m, dtype=float)
        if self._last_target is None:
            self._last_target = (r.ee_pose()[0], r.ee_yaw())
        p0, y0 = self._last_target
        dyaw = (float(action.yaw_rad) - y0 + math.pi) % (2 * math.pi) - math.pi
        r.set_gripper(action.gripper)
        n = self.cfg.substeps
        guard = float(action.max_push_n)
        stop_z: float | None = None
        for k in range(1, n + 1):
            a = k / n
            if k % 2 == 0 or k == n:
                sub = p0 + a * (tgt - p0)
                f_up = self.support_force_n() if guard > 0 and self.held is not None else 0.0
                if guard > 0 and f_up > guard:
                    # admittance: hold here, backing off in proportion to the excess (a stiff contact would
                    # otherwise keep the position controller's full force on it)
                    z_hold = float(r.ee_pose()[0][2]) + min(self.cfg.push_backoff_max_m,
                                                            (f_up - guard) * self.cfg.push_backoff_m_per_n)
                    if stop_z is None:
                        self.push_stops += 1
                    stop_z = z_hold if stop_z is None else max(stop_z, z_hold)
                if stop_z is not None and sub[2] < stop_z:
                    sub = np.array([sub[0], sub[1], stop_z])
                q = r.solve_ik(sub, tool_quat_xyzw(y0 + a * dyaw))
                r.set_arm_target(q)
            r.apply_targets()
            p.stepSimulation(physicsClientId=self.cid)
            self.t += 1
            if self.held is not None:
                self._track_contacts()
            if self._hold_anchor is not None and (self.interlock.t + 1) % self.interlock.cfg.check_every == 0:
                # a locked brick still in the hand: the pads' pull/push is a load on the structure
                self.interlock.add_external_load(self.held, self.hold_force_n(), self.robot.ee_pose()[0])
            engaged = self.interlock.step()
            if self.held is not None and (self.held in engaged or
                                          (self._hold_anchor is not None and not self.interlock.locked(self.held))):
                self._regrasp_in_place()  # clicked in (compliant hold) or pulled free (rigid grasp again)
            if self.held is None and action.gripper >= 0.5:
                self._try_grasp()
            elif self.held is not None and action.gripper < 0.5:
                self.release_grasp()
            if k % 4 == 0:
                self._check_slip()
                if self._finger_nocollide:
                    self._restore_finger_collisions()
        if stop_z is not None and tgt[2] < stop_z:
            tgt = np.array([tgt[0], tgt[1], stop_z])
        self._last_target = (tgt, y0 + dyaw)

    def support_force_n(self) -> float:
        """Upward contact force (N) that the things below push back with on the held brick and on the hand.

        For a held brick that has clicked in, its share is the pads' downward push on it. 0 when nothing is held.
        """
        if self.held is None:
            return 0.0
        rb = self.robot.body
        up = 0.0
        if self._hold_anchor is not None:  # clicked in, still held: the pads push on the structure
            up += max(0.0, -float(self.hold_force_n()[2]))
        else:
            for c in self.p.getContactPoints(bodyA=self.held, physicsClientId=self.cid):
                if c[2] != rb:
                    up += c[9] * c[7][2]  # normal on B points towards A: upward support has a positive z
        for c in self.p.getContactPoints(bodyA=rb, physicsClientId=self.cid):
            if c[2] != self.held:  # fingers or hand on the plate / the structure
                up += c[9] * c[7][2]
        return max(0.0, up)

    def _track_contacts(self) -> None:
        """Largest horizontal contact force between the held brick and each locked brick (collision evidence)."""
        for c in self.p.getContactPoints(bodyA=self.held, physicsClientId=self.cid):
            other = c[2]
            if other in self.brick_of and self.interlock.locked(other):
                horiz = c[9] * math.hypot(c[7][0], c[7][1])
                if horiz > self.max_contact_n.get(other, 0.0):
                    self.max_contact_n[other] = horiz

    def settle(self, cycles: int = 3) -> None:
        """Hold the current targets for a few control cycles."""
        pos, yaw = self._last_target if self._last_target is not None else (self.robot.ee_pose()[0], self.robot.ee_yaw())
        g = 1.0 if self.held is not None else 0.0
        for _ in range(cycles):
            self.step(Action(pos, yaw, g))

    # --- sensing --------------------------------------------------------------------------------------------
    def _calibrate_wrist(self) -> None:
        p = self.p
        m = sum(p.getDynamicsInfo(self.robot.body, j, physicsClientId=self.cid)[0] for j in self.robot.spec.hand_links)
        self._hand_mass = m

    def proprio(self) -> Proprio:
        ee_pos, ee_q = self.robot.ee_pose()
        raw = self.robot.wrist_wrench()[:3]
        f_world = self.robot.hand_rotation() @ raw
        load = self._hand_mass + (self.brick_of[self.held].type.mass_kg if self.held is not None else 0.0)
        # the sensor reads the force the arm applies to the hand; at rest it balances the hand's weight
        ext = -(f_world - np.array([0.0, 0.0, load * 9.81])) - self.hold_force_n()
        return Proprio(ee_pos, ee_q, self.robot.opening_m(), ext)

    def wrist_camera(self) -> CameraModel:
        """The hand camera: behind the fingers, looking along the tool axis."""
        p = self.p
        ee_pos, ee_q = self.robot.ee_pose()
        rot = np.asarray(p.getMatrixFromQuaternion(ee_q)).reshape(3, 3)
        eye = ee_pos + rot @ np.asarray(self.robot.spec.wrist_cam_offset_m)
        tgt = ee_pos + rot @ np.array([0.0, 0.0, 0.10])
        return CameraModel(eye_m=tuple(eye), target_m=tuple(tgt), up=tuple(rot[:, 0]), fov_deg=self.cfg.wrist_fov_deg,
                           width=self.cfg.wrist_size, height=self.cfg.wrist_size, near_m=0.01, far_m=1.5)

    def _renderer(self) -> int:
        return self.p.ER_BULLET_HARDWARE_OPENGL if self.cfg.renderer == "opengl" else self.p.ER_TINY_RENDERER

    def render(self, view: str = "workspace") -> Frame:
        """Render one view: ``workspace`` or ``wrist``."""
        if view == "workspace":
            cam = self.camera
        elif view == "wrist":
            cam = self.wrist_camera()
        else:
            raise ValueError(f"unknown view {view!r} (workspace, wrist)")
        return cam.render(self.cid, self._renderer(), self.lighting)

    def observe(self, views=("workspace", "wrist")) -> Observation:
        """Proprioception plus only the requested views."""
        return Observation({v: self.render(v) for v in views}, self.proprio(), self.t)
