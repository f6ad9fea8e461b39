"""The privileged handle: the one explicit way an oracle part reaches the simulator's ground truth.

The observation contract (:mod:`brickcraft.sim.interface`) keeps the world away from skills, controller rules and
perception. Oracle parts -- the scripted demonstrator, the pose pick, oracle segmentation / tracking /
verification, the single-step trial's held start and the handover carry -- get a :class:`Privileged` handle
instead, and only from the execution layer, through :meth:`PrivilegeLog.handle`, which records who took it. A run
whose log holds any name reports ``privileged: 1`` in its metrics.

This module imports nothing of the live world: the handle wraps whatever world the execution layer hosts.
"""

from __future__ import annotations

from typing import Any

import numpy as np


class Privileged:
    """Ground-truth queries on one world, for oracle parts only (every method is PRIVILEGED).

    Args:
        world: the live world (:class:`~brickcraft.sim.world.World`).
    """

    def __init__(self, world: Any) -> None:
        self._world = world

    @property
    def world(self) -> Any:
        """The live world itself, for the oracle parts that act in the simulator directly (the pose pick runs its
        own waypoints; the trial setup and the handover carry move the arm)."""
        return self._world

    @property
    def offset(self) -> tuple[int, int]:
        """The trial's placement of the design on the baseplate (studs)."""
        return self._world.offset

    def engaged(self) -> dict[str, tuple[tuple[int, int, int], int]]:
        """Brick id -> (design-frame grid pos, rot) of every brick locked to the baseplate."""
        return self._world.engaged()

    def brick_pose(self, brick_id: str) -> tuple[np.ndarray, np.ndarray]:
        """World pose (centre float[3], quat_xyzw float[4]) of a brick."""
        return self._world.brick_pose(brick_id)

    def held_brick(self) -> str | None:
        """Id of the brick held in the hand, None when nothing is."""
        held = self._world.held
        if held is None:
            return None
        return self._world.brick_of[held].id

    def brick_type(self, brick_id: str) -> Any:
        """The :class:`~brickcraft.bricks.model.BrickType` of a brick body in the world."""
        w = self._world
        return w.brick_of[w.bodies[brick_id]].type

    def ee_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """The end effector's pose from the arm's kinematics (position float[3], quat_xyzw float[4])."""
        return self._world.robot.ee_pose()

    def ee_yaw(self) -> float:
        """The tool's yaw about world z from the arm's kinematics."""
        return float(self._world.robot.ee_yaw())

    def structure_top_z(self) -> float:
        """Height of the highest top among the baseplate and every brick locked to it (axis-aligned boxes)."""
        w = self._world
        top = w.p.getAABB(w.plate, physicsClientId=w.cid)[1][2]
        for body in w.interlock.engaged():
            top = max(top, w.p.getAABB(body, physicsClientId=w.cid)[1][2])
        return top

    def support_force_n(self) -> float:
        """Upward contact force (N) on the held brick and the hand (a contact query)."""
        return self._world.support_force_n()

    def body_ids(self, step: Any) -> dict[str, Any]:
        """PyBullet body ids of a step's entities, to read a frame's ``seg`` buffer with.

        Returns ``structure`` (locked bricks other than the held one), ``gripper``, ``target`` (the held brick, if
        any) and ``reference`` (the step's reference brick or None).
        """
        w = self._world
        held = w.held
        structure = [w.bodies[b] for b in w.engaged() if b in w.bodies and w.bodies[b] != held]
        ref = w.bodies.get(step.ref.id) if getattr(step, "ref", None) is not None else None
        return {"structure": structure, "gripper": [w.robot.body], "target": [held] if held is not None else [],
                "reference": ref}


class PrivilegeLog:
    """Which privileged parts ran in one run; hands out the :class:`Privileged` handle and records each taker.

    The execution layer owns one per run and reports :attr:`privileged` (``0`` / ``1``) with the run's metrics,
    so a privileged part cannot run unreported: the only way to the handle is :meth:`handle`.

    Args:
        world: the world the run executes in (None: a log that only merges others, e.g. an evaluation's).
    """

    def __init__(self, world: Any = None) -> None:
        self._handle = Privileged(world) if world is not None else None
        self.used: set[str] = set()

    def handle(self, who: str) -> Privileged:
        """The privileged handle for the part called ``who`` (recorded)."""
        if self._handle is None:
            raise RuntimeError(f"{who}: this privilege log has no world to hand out")
        self.used.add(who)
        return self._handle

    def merge(self, names: Any) -> None:
        """Add the names recorded elsewhere (another trial's log)."""
        self.used.update(names)

    @property
    def privileged(self) -> int:
        """1 when any privileged part ran, else 0."""
        return int(bool(self.used))

    def metrics(self) -> dict[str, int]:
        """``{"privileged": 0|1}`` for a run's metrics."""
        return {"privileged": self.privileged}
