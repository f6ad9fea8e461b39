"""Grasp state: which brick the hand holds and how.

When the gripper is commanded closed and both fingers touch the same free brick, a fixed "grasp" constraint
with a maximum force of ``grasp_force_n`` (the friction the pads can hold) attaches it to the hand; if the brick
then slips more than ``slip_m`` / ``slip_deg`` from its grasped pose (overload), the grasp is lost. A brick that
clicks into the structure while held is held through a compliant pad model instead (a stiff spring from the
grasp pose, :meth:`Grasp.hold_force_n`). Opening the gripper releases it.
"""

from __future__ import annotations

import math

import numpy as np

from brickcraft.sim.config import WorldConfig
from brickcraft.sim.robot import RobotArm
from brickcraft.sim.scene import Scene


class Grasp:
    """Attach / release and the held brick of one world.

    Attributes:
        held: body id of the held brick, or None.
        hold_anchor: EE position float[3] at which a held brick clicked in (compliant hold), else None.
        finger_nocollide: released bodies whose finger collisions stay off until the fingers are clear.
        events: ``(kind, physics step, body)`` for every grasp, release and slip.
    """

    def __init__(self, p, cid: int, cfg: WorldConfig, robot: RobotArm, scene: Scene) -> None:
        self.p = p
        self.cid = cid
        self.cfg = cfg
        self.robot = robot
        self.scene = scene
        self.held: int | None = None
        self.hold_anchor: np.ndarray | None = None
        self.finger_nocollide: set[int] = set()
        self.events: list[tuple] = []
        self._constraint: int | None = None
        self._rel: tuple[np.ndarray, np.ndarray] | None = None

    def _finger_contacts(self) -> set[int]:
        p, s = self.p, self.robot.spec
        touched = None
        for j in s.finger_joints:
            bodies = {c[2] for c in p.getContactPoints(bodyA=self.robot.body, linkIndexA=j, physicsClientId=self.cid)
                      if c[2] in self.scene.brick_of}
            touched = bodies if touched is None else touched & bodies
        return touched or set()

    def _relative_pose(self, body: int) -> tuple[tuple, tuple, np.ndarray]:
        """Pose of ``body`` in the EE frame (position, quat xyzw) and the EE position it was taken at."""
        p = self.p
        ee_pos, ee_q = self.robot.ee_pose()
        bpos, bq = p.getBasePositionAndOrientation(body, physicsClientId=self.cid)
        ipos, iq = p.invertTransform(ee_pos.tolist(), ee_q.tolist())
        rpos, rq = p.multiplyTransforms(ipos, iq, bpos, bq)
        return rpos, rq, ee_pos

    def try_grasp(self, t: int) -> None:
        """Attach a brick both fingers touch (called every physics step while closed and empty)."""
        for body in self._finger_contacts():
            self._attach_body(body)
            self.events.append(("grasp", t, body))
            return

    def _attach_body(self, body: int, opening_m: float | None = None) -> None:
        """Fixed grasp constraint hand -> body at the current relative pose; fingers frozen, their collisions off."""
        p = self.p
        rpos, rq, ee_pos = self._relative_pose(body)
        self._rel = (np.asarray(rpos), np.asarray(rq))
        self.held = body
        if self.scene.interlock.locked(body):
            # a brick fixed in the structure: the hand holds it through the compliant pad model
            self.hold_anchor = ee_pos.copy()
            self._constraint = None
        else:
            self.hold_anchor = None
            self._constraint = p.createConstraint(self.robot.body, self.robot.spec.ee_link, body, -1, p.JOINT_FIXED,
                                                  [0, 0, 0], rpos, [0, 0, 0], parentFrameOrientation=rq,
                                                  physicsClientId=self.cid)
            p.changeConstraint(self._constraint, maxForce=self.cfg.grasp_force_n, physicsClientId=self.cid)
        for j in self.robot.spec.finger_joints:
            p.setCollisionFilterPair(self.robot.body, body, j, -1, 0, physicsClientId=self.cid)
        self.finger_nocollide.discard(body)
        self.robot.freeze_fingers(self.robot.opening_m() if opening_m is None else opening_m)

    def attach(self, brick_id: str, t: int) -> None:
        """Grasp a brick that is already between the fingers (setup for trials that start holding it)."""
        self.release("release", t)
        body = self.scene.bodies[brick_id]
        self.scene.interlock.release(body)
        bt = self.scene.brick_of[body].type
        self._attach_body(body, bt.width * bt.pitch_m - 0.001)
        for j in self.robot.spec.finger_joints:
            self.p.resetJointState(self.robot.body, j, self.robot.finger_target, 0.0, physicsClientId=self.cid)

    def release(self, reason: str, t: int) -> None:
        """Drop the grasp constraint (the brick stays where physics takes it); the fingers follow commands again."""
        if self._constraint is not None:
            self.p.removeConstraint(self._constraint, physicsClientId=self.cid)
        if self.held is not None:
            self.events.append((reason, t, self.held))
            self.finger_nocollide.add(self.held)
        self._constraint, self.held, self._rel, self.hold_anchor = None, None, None, None
        self.robot.freeze_fingers(None)

    def restore_finger_collisions(self) -> None:
        """Fingers collide with a released brick again once they have opened clear of it."""
        p, brick_of = self.p, self.scene.brick_of
        for body in list(self.finger_nocollide):
            if body not in brick_of:
                self.finger_nocollide.discard(body)
                continue
            if self.robot.opening_m() > brick_of[body].type.width * brick_of[body].type.pitch_m + 0.004 \
                    or self._ee_distance(body) > 0.06:
                for j in self.robot.spec.finger_joints:
                    p.setCollisionFilterPair(self.robot.body, body, j, -1, 1, physicsClientId=self.cid)
                self.finger_nocollide.discard(body)

    def _ee_distance(self, body: int) -> float:
        bpos, _ = self.p.getBasePositionAndOrientation(body, physicsClientId=self.cid)
        return float(np.linalg.norm(np.asarray(bpos) - self.robot.ee_pose()[0]))

    def regrasp_in_place(self) -> None:
        """Re-anchor the grasp at the current relative pose (after the held brick clicked in or was pulled free)."""
        body = self.held
        if body is None:
            return
        opening = self.robot.frozen_opening_m
        if self._constraint is not None:
            self.p.removeConstraint(self._constraint, physicsClientId=self.cid)
        self._constraint = None
        self._attach_body(body, opening)

    def hold_force_n(self) -> np.ndarray:
        """Force float[3] the pads exert on a held *locked* brick (zero otherwise): a stiff spring from the grasp
        pose, saturating at ``grasp_force_n``."""
        if self.held is None or self.hold_anchor is None:
            return np.zeros(3)
        d = self.robot.ee_pose()[0] - self.hold_anchor
        f = self.cfg.hold_stiffness_n_per_m * d
        n = float(np.linalg.norm(f))
        return f * (self.cfg.grasp_force_n / n) if n > self.cfg.grasp_force_n else f

    def check_slip(self, t: int) -> None:
        """Lose a rigid grasp whose brick moved more than ``slip_m`` / ``slip_deg`` from its grasped pose."""
        if self.held is None or self.hold_anchor is not None:
            return
        rpos, rq, _ = self._relative_pose(self.held)
        dpos = np.linalg.norm(np.asarray(rpos) - self._rel[0])
        dq = abs(float(np.dot(np.asarray(rq), self._rel[1])))
        dang = math.degrees(2 * math.acos(min(1.0, dq)))
        if dpos > self.cfg.slip_m or dang > self.cfg.slip_deg:
            self.release("slip", t)
