"""Control: the 10 Hz loop of absolute end-effector targets.

Each control cycle (:meth:`Control.step`) runs ``substeps`` physics steps at 240 Hz with IK + joint position
control on a target interpolated linearly from the previous one; grasping, slip and interlock bookkeeping run
at every physics step. A guarded move (``Action.max_push_n``) holds the descent while the support force on the
held brick exceeds the limit, checked at every IK update -- the force-limited Cartesian move of a real arm.
"""

from __future__ import annotations

import math

import numpy as np

from brickcraft.sim.config import WorldConfig
from brickcraft.sim.grasp import Grasp
from brickcraft.sim.interface import Action
from brickcraft.sim.interlock import Interlock
from brickcraft.sim.robot import RobotArm, tool_quat_xyzw
from brickcraft.sim.truth import GroundTruth


class Control:
    """Steps one world's physics under commands.

    Attributes:
        t: physics steps run so far (the world's clock).
        last_target: ``(pos_m float[3], yaw_rad)`` the last cycle ended on (None before the first command).
        push_stops: cycles in which a guarded move stopped the descent.
    """

    def __init__(self, p, cid: int, cfg: WorldConfig, robot: RobotArm, interlock: Interlock, grasp: Grasp,
                 truth: GroundTruth) -> None:
        self.p = p
        self.cid = cid
        self.cfg = cfg
        self.robot = robot
        self.interlock = interlock
        self.grasp = grasp
        self.truth = truth
        self.t = 0
        self.last_target: tuple[np.ndarray, float] | None = None
        self.push_stops = 0

    def teleport_ee(self, pos_m, yaw_rad: float, gripper: float = 0.0, iters: int = 4) -> None:
        """Reset the arm to an IK solution of an EE pose (setup only; no physics in between)."""
        r = self.robot
        q = None
        for _ in range(iters):
            q = r.solve_ik(pos_m, tool_quat_xyzw(yaw_rad))
            for j, v in zip(r.spec.arm_joints, q):
                self.p.resetJointState(r.body, j, v, 0.0, physicsClientId=self.cid)
        r.set_arm_target(q)
        r.set_gripper(gripper)
        for j in r.spec.finger_joints:
            self.p.resetJointState(r.body, j, r.finger_target, 0.0, physicsClientId=self.cid)
        r.apply_targets()
        self.last_target = (np.asarray(pos_m, dtype=float), float(yaw_rad))

    def step_physics(self, n: int = 1) -> None:
        """Advance physics (and interlock bookkeeping) by ``n`` steps without new commands."""
        for _ in range(n):
            self.robot.apply_targets()
            self.p.stepSimulation(physicsClientId=self.cid)
            self.t += 1
            self.interlock.step()

    def step(self, action: Action) -> None:
        """Run one control cycle (``substeps`` physics steps) towards an absolute action."""
        p, r, g, lock, cfg = self.p, self.robot, self.grasp, self.interlock, self.cfg
        tgt = np.asarray(action.pos_m, dtype=float)
        if self.last_target is None:
            self.last_target = (r.ee_pose()[0], r.ee_yaw())
        p0, y0 = self.last_target
        dyaw = (float(action.yaw_rad) - y0 + math.pi) % (2 * math.pi) - math.pi
        r.set_gripper(action.gripper)
        n = cfg.substeps
        guard = float(action.max_push_n)
        stop_z: float | None = None
        for k in range(1, n + 1):
            a = k / n
            if k % 2 == 0 or k == n:
                sub = p0 + a * (tgt - p0)
                f_up = self.truth.support_force_n() if guard > 0 and g.held is not None else 0.0
                if guard > 0 and f_up > guard:
                    # admittance: hold here, backing off in proportion to the excess (a stiff contact would
                    # otherwise keep the position controller's full force on it)
                    z_hold = float(r.ee_pose()[0][2]) + min(cfg.push_backoff_max_m,
                                                            (f_up - guard) * cfg.push_backoff_m_per_n)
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
            if g.held is not None:
                self.truth.record_contacts()
            if g.hold_anchor is not None and (lock.t + 1) % lock.cfg.check_every == 0:
                # a locked brick still in the hand: the pads' pull/push is a load on the structure
                lock.add_external_load(g.held, g.hold_force_n(), r.ee_pose()[0])
            engaged = lock.step()
            if g.held is not None and (g.held in engaged or (g.hold_anchor is not None and not lock.locked(g.held))):
                g.regrasp_in_place()  # clicked in (compliant hold) or pulled free (rigid grasp again)
            if g.held is None and action.gripper >= 0.5:
                g.try_grasp(self.t)
            elif g.held is not None and action.gripper < 0.5:
                g.release("release", self.t)
            if k % 4 == 0:
                g.check_slip(self.t)
                if g.finger_nocollide:
                    g.restore_finger_collisions()
        if stop_z is not None and tgt[2] < stop_z:
            tgt = np.array([tgt[0], tgt[1], stop_z])
        self.last_target = (tgt, y0 + dyaw)

    def hold_action(self) -> Action:
        """The action that holds the current target and grip (what ``World.settle`` repeats)."""
        r = self.robot
        pos, yaw = self.last_target if self.last_target is not None else (r.ee_pose()[0], r.ee_yaw())
        return Action(pos, yaw, 1.0 if self.grasp.held is not None else 0.0)
