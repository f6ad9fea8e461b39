"""Privileged ground truth: what the simulator knows and a real robot's sensors do not.

Everything here is PRIVILEGED: body poses, which bricks are engaged where, contact and support forces, the
trial's placement offset. Together with the ``seg`` buffer of rendered frames (PyBullet body ids per pixel,
see :class:`~brickcraft.sim.camera.Frame`) this is what the observation contract keeps away from skills,
controller rules and perception stages; oracle stages, the scripted demonstrator, verification of results and
failure classification may read it, and a run that does is privileged.
"""

from __future__ import annotations

import math

import numpy as np

from brickcraft.sim.grasp import Grasp
from brickcraft.sim.robot import RobotArm
from brickcraft.sim.scene import Scene


class GroundTruth:
    """Privileged queries on one world (``World.truth``).

    Attributes:
        max_contact_n: locked body -> largest horizontal contact force (N) the held brick pushed it with since
            the last ``clear()`` (collision evidence, recorded every physics step while something is held).
    """

    def __init__(self, p, cid: int, scene: Scene, grasp: Grasp, robot: RobotArm) -> None:
        self.p = p
        self.cid = cid
        self.scene = scene
        self.grasp = grasp
        self.robot = robot
        self.max_contact_n: dict[int, float] = {}

    @property
    def offset(self) -> tuple[int, int]:
        """PRIVILEGED. The design's placement on the baseplate, studs (randomized per trial)."""
        return self.scene.offset

    def engaged(self) -> dict[str, tuple[tuple[int, int, int], int]]:
        """PRIVILEGED. Brick id -> (design-frame grid pos, rot) of every brick locked to the baseplate."""
        out = {}
        off = self.scene.offset
        for body, (cell, rot) in self.scene.interlock.engaged().items():
            b = self.scene.brick_of.get(body)
            if b is not None:
                out[b.id] = ((cell[0] - off[0], cell[1] - off[1], cell[2]), rot)
        return out

    def brick_pose(self, brick_id: str) -> tuple[np.ndarray, np.ndarray]:
        """PRIVILEGED. World pose (centre float[3], quat_xyzw float[4]) of a brick body."""
        pos, q = self.p.getBasePositionAndOrientation(self.scene.bodies[brick_id], physicsClientId=self.cid)
        return np.asarray(pos), np.asarray(q)

    def support_force_n(self) -> float:
        """PRIVILEGED (contact query). Upward contact force (N) that the things below push back with on the held
        brick and on the hand; the simulated arm's guarded move reads it inside the control cycle.

        For a held brick that has clicked in, its share is the pads' downward push on it. 0 when nothing is held.
        """
        held = self.grasp.held
        if held is None:
            return 0.0
        rb = self.robot.body
        up = 0.0
        if self.grasp.hold_anchor is not None:  # clicked in, still held: the pads push on the structure
            up += max(0.0, -float(self.grasp.hold_force_n()[2]))
        else:
            for c in self.p.getContactPoints(bodyA=held, physicsClientId=self.cid):
                if c[2] != rb:
                    up += c[9] * c[7][2]  # normal on B points towards A: upward support has a positive z
        for c in self.p.getContactPoints(bodyA=rb, physicsClientId=self.cid):
            if c[2] != held:  # fingers or hand on the plate / the structure
                up += c[9] * c[7][2]
        return max(0.0, up)

    def record_contacts(self) -> None:
        """Update ``max_contact_n`` with the held brick's horizontal contact forces on locked bricks."""
        brick_of, interlock = self.scene.brick_of, self.scene.interlock
        for c in self.p.getContactPoints(bodyA=self.grasp.held, physicsClientId=self.cid):
            other = c[2]
            if other in brick_of and interlock.locked(other):
                horiz = c[9] * math.hypot(c[7][0], c[7][1])
                if horiz > self.max_contact_n.get(other, 0.0):
                    self.max_contact_n[other] = horiz
