"""Scene building: the table, the studded baseplate, bricks (locked in the structure or free), the feeder and
static distractors, plus the interlock bookkeeping that locks bricks to the plate.

The scene owns the body registry (brick id <-> PyBullet body); the grasp, control and sensing parts of a
:class:`~brickcraft.sim.world.World` read it.
"""

from __future__ import annotations

import math

import numpy as np

from brickcraft.bricks.library import DUPLO_PITCH_M, BrickType
from brickcraft.bricks.model import Brick
from brickcraft.sim.config import WorldConfig
from brickcraft.sim.geometry import PLATE_ORIGIN_M, PLATE_STUDS, PLATE_THICKNESS_M, brick_pose_m, yaw_quat_xyzw
from brickcraft.sim.interlock import Interlock
from brickcraft.sim.meshes import create_brick_shapes, create_plate_shapes

PLATE_RGBA = (0.2, 0.55, 0.25, 1)
TABLE_RGBA = (0.75, 0.65, 0.5, 1)


def color_rgba(name: str) -> tuple[float, float, float, float]:
    """RGBA of a colour name from :mod:`brickcraft.bricks.colors` (unknown names raise there)."""
    from brickcraft.bricks.colors import rgb

    return (*rgb(name), 1.0)


class Scene:
    """The static workspace and the bricks of one PyBullet client.

    Attributes:
        offset: placement of the design on the baseplate in studs (privileged: the trial's placement offset).
        table, plate: static body ids.
        interlock: lock bookkeeping of the bricks on the plate.
        bodies: brick id -> body; ``brick_of``: body -> :class:`Brick`; ``distractors``: static body ids.
    """

    def __init__(self, p, cid: int, cfg: WorldConfig) -> None:
        self.p = p
        self.cid = cid
        self.cfg = cfg
        self.offset = tuple(cfg.offset_studs)
        self._shape_cache: dict[tuple[str, str], tuple[int, int]] = {}
        self._build_static()
        # the interlock creates no bodies, so building it here keeps the body ids of the original build order
        self.interlock = Interlock(cid, self.plate, cfg.interlock)
        self.bodies: dict[str, int] = {}
        self.brick_of: dict[int, Brick] = {}
        self.distractors: list[int] = []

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

    def remove_brick(self, brick_id: str) -> int:
        """Delete a brick's body (the caller releases a grasp on it first); returns the removed body id."""
        body = self.bodies.pop(brick_id)
        self.interlock.remove_brick(body)
        self.brick_of.pop(body, None)
        self.p.removeBody(body, physicsClientId=self.cid)
        return body

    def rename_brick(self, old_id: str, brick: Brick) -> int:
        """Give the body of ``old_id`` the identity ``brick`` (its id, type and colour must describe the same body:
        a loose brick taken from the pick area becomes the plan's brick it was picked for)."""
        if brick.id in self.bodies and brick.id != old_id:
            raise ValueError(f"brick id {brick.id!r} already in the world")
        body = self.bodies.pop(old_id)
        self.bodies[brick.id] = body
        self.brick_of[body] = brick
        return body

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

    def push(self, brick_id: str, force_n, point_m=None) -> None:
        """Apply an external force for one physics step (world frame, N): to a free brick physically, to a locked
        one as a load on the structure (it may break connections). A test / disturbance input, not a skill's."""
        body = self.bodies[brick_id]
        if point_m is None:
            pos, _ = self.p.getBasePositionAndOrientation(body, physicsClientId=self.cid)
            point = np.asarray(pos)
        else:
            point = np.asarray(point_m, float)
        if self.interlock.locked(body):
            self.interlock.add_external_load(body, force_n, point)
        else:
            self.p.applyExternalForce(body, -1, list(force_n), point.tolist(), self.p.WORLD_FRAME,
                                      physicsClientId=self.cid)
