"""The simulated workspace: table, studded baseplate, arm + gripper, brick feeder, two cameras, interlocks.

One PyBullet DIRECT client per :class:`World`; several worlds per process are fine, and a world is
rebuilt from its (picklable) :class:`WorldConfig` in any process. ``World`` is the one public facade over
parts that each do one job:

* ``world.scene`` (:mod:`~brickcraft.sim.scene`): table, plate, bricks, feeder, distractors, interlock;
* ``world.grasp`` (:mod:`~brickcraft.sim.grasp`): attach / release, the held brick, slip;
* ``world.control`` (:mod:`~brickcraft.sim.control`): the 10 Hz cycle of :class:`Action`, IK, guarded moves;
* ``world.sensing`` (:mod:`~brickcraft.sim.sensing`): cameras, :class:`Proprio`, :class:`Observation`;
* ``world.truth`` (:mod:`~brickcraft.sim.truth`): PRIVILEGED ground truth (body poses, engaged bricks,
  contact / support forces, placement offset) that skills and perception must not read.

The methods and attributes below keep the names used before the split; each says which part it forwards to.
The plain data types (:class:`Action`, :class:`Proprio`, :class:`Observation`) live in
:mod:`~brickcraft.sim.interface`, importable without the world.
"""

from __future__ import annotations

import numpy as np

from brickcraft.bricks.model import Brick
from brickcraft.sim.camera import CameraModel, Frame, Lighting
from brickcraft.sim.config import WorldConfig
from brickcraft.sim.control import Control
from brickcraft.sim.grasp import Grasp
from brickcraft.sim.interface import Action, Observation, Proprio
from brickcraft.sim.robot import ROBOTS, RobotArm
from brickcraft.sim.scene import PLATE_RGBA, TABLE_RGBA, Scene, color_rgba
from brickcraft.sim.sensing import Sensing
from brickcraft.sim.truth import GroundTruth

__all__ = ["Action", "Observation", "PLATE_RGBA", "Proprio", "TABLE_RGBA", "World", "WorldConfig", "color_rgba"]


class World:
    """One live PyBullet world: the composition of its scene, robot, grasp, control, sensing and truth parts.

    Attributes:
        p: the ``pybullet`` module; ``cid``: the client id (None once closed); ``cfg``: the :class:`WorldConfig`.
        robot: the :class:`RobotArm`.
        interlock, bodies, brick_of, distractors, table, plate: the scene's (see :class:`Scene`).
        events: grasp / release / slip events of the grasp part.
        max_contact_n: PRIVILEGED collision evidence of the truth part.
    """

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
        # build order fixes the body ids: table, plate, then the robot
        self.scene = Scene(p, self.cid, self.cfg)
        self.robot = RobotArm(self.cid, ROBOTS[self.cfg.robot],
                              visual="lowpoly" if self.cfg.visual_detail == "low" else "full")
        self.grasp = Grasp(p, self.cid, self.cfg, self.robot, self.scene)
        self.truth = GroundTruth(p, self.cid, self.scene, self.grasp, self.robot)
        self.control = Control(p, self.cid, self.cfg, self.robot, self.scene.interlock, self.grasp, self.truth)
        self.sensing = Sensing(p, self.cid, self.cfg, self.robot, self.scene, self.grasp)
        # the parts' containers, shared (never rebound), under their pre-split names
        self.interlock = self.scene.interlock
        self.bodies = self.scene.bodies
        self.brick_of = self.scene.brick_of
        self.distractors = self.scene.distractors
        self.table, self.plate = self.scene.table, self.scene.plate
        self.events = self.grasp.events
        self.max_contact_n = self.truth.max_contact_n
        #: the pick area (:class:`~brickcraft.sim.pick_area.PickArea`) once set up, else None (bricks at the feeder)
        self.pick_area = None

    # --- lifetime -------------------------------------------------------------------------------------------
    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self.cid is not None:
            try:
                self.p.disconnect(physicsClientId=self.cid)
            except Exception:  # already gone
                pass
            self.cid = None

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass

    # --- state owned by the parts ---------------------------------------------------------------------------
    @property
    def t(self) -> int:
        """Physics steps run so far (``control.t``)."""
        return self.control.t

    @property
    def held(self) -> int | None:
        """Body id of the held brick or None (``grasp.held``)."""
        return self.grasp.held

    @property
    def push_stops(self) -> int:
        """Cycles in which a guarded move stopped the descent (``control.push_stops``)."""
        return self.control.push_stops

    @property
    def _last_target(self) -> tuple[np.ndarray, float] | None:
        """``control.last_target``; skills still read it for the current commanded yaw (item 2 of issue #14
        replaces that with proprioception)."""
        return self.control.last_target

    @property
    def offset(self) -> tuple[int, int]:
        """PRIVILEGED placement offset in studs (``scene.offset``; scene generators set it)."""
        return self.scene.offset

    @offset.setter
    def offset(self, value: tuple[int, int]) -> None:
        self.scene.offset = tuple(value)

    @property
    def camera(self) -> CameraModel:
        """The workspace camera (``sensing.camera``; trials set a jittered one)."""
        return self.sensing.camera

    @camera.setter
    def camera(self, value: CameraModel) -> None:
        self.sensing.camera = value

    @property
    def lighting(self) -> Lighting:
        """The light views are rendered under (``sensing.lighting``)."""
        return self.sensing.lighting

    @lighting.setter
    def lighting(self, value: Lighting) -> None:
        self.sensing.lighting = value

    # --- scene ----------------------------------------------------------------------------------------------
    def add_brick(self, brick: Brick, locked: bool = True, pos_m=None, quat_xyzw=None) -> int:
        """Create a brick body; at its grid pose (``brick.pos`` + offset) locked, or free at a world pose."""
        return self.scene.add_brick(brick, locked, pos_m, quat_xyzw)

    def remove_brick(self, brick_id: str) -> None:
        """Delete a brick (released first if held)."""
        if self.grasp.held == self.scene.bodies[brick_id]:
            self.release_grasp()
        self.scene.remove_brick(brick_id)

    def rename_brick(self, old_id: str, brick: Brick) -> int:
        """Give the body of ``old_id`` the identity ``brick`` (see :meth:`Scene.rename_brick`)."""
        return self.scene.rename_brick(old_id, brick)

    def spawn_at_feeder(self, brick: Brick, dpos_m=(0.0, 0.0), dyaw_rad: float = 0.0) -> int:
        """Put a free brick on the table at the feeder (the supply the pick skill takes from)."""
        return self.scene.spawn_at_feeder(brick, dpos_m, dyaw_rad)

    def add_distractor(self, kind: str, pos_m, size_m: float, rgba) -> int:
        """A static distractor object on the table (``box`` / ``cylinder`` / ``sphere``)."""
        return self.scene.add_distractor(kind, pos_m, size_m, rgba)

    def push(self, brick_id: str, force_n, point_m=None) -> None:
        """External force on a brick for one physics step (see :meth:`Scene.push`)."""
        self.scene.push(brick_id, force_n, point_m)

    # --- privileged ground truth ----------------------------------------------------------------------------
    def engaged(self) -> dict[str, tuple[tuple[int, int, int], int]]:
        """PRIVILEGED. Brick id -> (design-frame grid pos, rot) of every locked brick (``truth.engaged``)."""
        return self.truth.engaged()

    def brick_pose(self, brick_id: str) -> tuple[np.ndarray, np.ndarray]:
        """PRIVILEGED. World pose (centre float[3], quat_xyzw float[4]) of a brick (``truth.brick_pose``)."""
        return self.truth.brick_pose(brick_id)

    def support_force_n(self) -> float:
        """PRIVILEGED. Upward contact force (N) on the held brick and the hand (``truth.support_force_n``)."""
        return self.truth.support_force_n()

    # --- grasp ----------------------------------------------------------------------------------------------
    def attach(self, brick_id: str) -> None:
        """Grasp a brick that is already between the fingers (setup for trials that start holding it)."""
        self.grasp.attach(brick_id, self.control.t)

    def release_grasp(self, reason: str = "release") -> None:
        """Drop the grasp (the brick stays where physics takes it); the fingers follow commands again."""
        self.grasp.release(reason, self.control.t)

    def hold_force_n(self) -> np.ndarray:
        """Force float[3] the pads exert on a held locked brick (``grasp.hold_force_n``)."""
        return self.grasp.hold_force_n()

    # --- control --------------------------------------------------------------------------------------------
    def teleport_ee(self, pos_m, yaw_rad: float, gripper: float = 0.0, iters: int = 4) -> None:
        """Reset the arm to an IK solution of an EE pose (setup only; no physics in between)."""
        self.control.teleport_ee(pos_m, yaw_rad, gripper, iters)

    def step(self, action: Action) -> None:
        """Run one control cycle (``substeps`` physics steps) towards an absolute action."""
        self.control.step(action)

    def step_physics(self, n: int = 1) -> None:
        """Advance physics (and interlock bookkeeping) by ``n`` steps without new commands."""
        self.control.step_physics(n)

    def settle(self, cycles: int = 3) -> None:
        """Hold the current targets for a few control cycles."""
        action = self.control.hold_action()
        for _ in range(cycles):
            self.step(action)  # through self.step, so a wrapped step (the benchmark's) sees these cycles too

    # --- sensing --------------------------------------------------------------------------------------------
    def proprio(self) -> Proprio:
        """Proprioception now (``sensing.proprio``)."""
        return self.sensing.proprio()

    def wrist_camera(self, size: int | None = None) -> CameraModel:
        """The hand camera: behind the fingers, looking along the tool axis."""
        return self.sensing.wrist_camera(size)

    def render(self, view: str = "workspace") -> Frame:
        """Render one view: ``workspace`` or ``wrist`` (the frame's ``seg`` buffer is privileged)."""
        return self.sensing.render(view)

    def observe(self, views=("workspace", "wrist")) -> Observation:
        """Proprioception plus only the requested views."""
        return self.sensing.observe(self.control.t, views)
