"""Duplo interlocking: capture, press-to-engage, snap-and-lock, finite clutch, breaking.

A free brick engages when all hold (checked every ``check_every`` physics steps):
  * its pose is within ``capture_xy_m`` / ``capture_yaw_deg`` / ``capture_tilt_deg`` of a grid pose and its
    body sits between 2 mm below the seated height and ``capture_z_m`` above it (on the studs or lower);
  * the grid pose is free and something supports it: the baseplate (layer 0) or locked bricks in the layer
    below under at least one of its studs;
  * it is pressed down: the normal force from its supports is at least ``engage_force_n``.
It is then snapped to the exact grid pose and *locked*: it becomes part of the rigid built structure (a static
body in PyBullet, so a locked structure never sags), with one connection per support recording the shared
studs. Static locked bricks never collide with each other (their studs sit inside the hollow undersides).

Loads and breaking. Every check, the force and moment that dynamic things (the held brick, the fingers, free
bricks, the grasp constraint of a locked-but-held brick, test loads) exert on each locked brick are summed,
the brick's weight added, and the result carried down the structure from the top: each brick's load goes to
its supports split by shared studs, applied at the connection's centre. A brick's connections fail when
  * pulled: the upward load exceeds the clutch ``clutch_per_stud_n x studs``;
  * sheared: the horizontal load exceeds ``shear_per_stud_n x studs``;
  * tipped: a downward load whose centre lies outside the supporting stud area (e.g. insertion on an
    unsupported cantilever) makes a moment ``|F_z| x overhang`` about the support's edge larger than the far stud
    row's clutch x its lever plus the knob-wedging allowance ``bend_k x clutch_per_stud_n x pitch x studs``
    (the same kind of bending allowance as the planner's stability model).
A brick left with no support, and everything resting only on it, is free again (dynamic); bricks that were
locked to each other in that detached group stay fixed to each other (constraints) and move together.
Misaligned bricks simply rest on the (collision) studs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brickcraft.bricks.library import BrickType
from brickcraft.sim.geometry import PLATE_ORIGIN_M, STUD_HEIGHT_M, brick_pose_m, grid_pose_from_world


@dataclass
class InterlockConfig:
    """Interlock constants (see docs/sim.md for their reasoning)."""

    capture_xy_m: float = 0.003
    capture_yaw_deg: float = 5.0
    capture_tilt_deg: float = 5.0
    capture_z_m: float = STUD_HEIGHT_M + 0.002
    engage_force_n: float = 6.0
    clutch_per_stud_n: float = 4.0
    shear_per_stud_n: float = 8.0
    bend_k: float = 1.0
    check_every: int = 4


@dataclass
class Connection:
    """One locked connection: ``child`` sits on ``parent`` (a brick body or the baseplate) over ``cells``."""

    child: int
    parent: int
    cells: tuple[tuple[int, int], ...]  # shared stud cells (x, y) on the baseplate grid
    centre_m: np.ndarray  # interface centre (world)

    @property
    def studs(self) -> int:
        return len(self.cells)


@dataclass
class InterlockEvent:
    """Something the interlock did: ``engage`` / ``break`` / ``detach``."""

    kind: str
    t: int
    child: int
    parent: int = -1
    cell: tuple = ()
    load: tuple = ()


@dataclass
class BrickState:
    body: int
    type: BrickType
    mass_kg: float
    cell: tuple[int, int, int] | None = None  # grid cell while locked
    rot: int | None = None


class Interlock:
    """The lock bookkeeping of one world."""

    def __init__(self, client: int, plate_body: int, config: InterlockConfig | None = None) -> None:
        import pybullet as p

        self.p = p
        self.cid = client
        self.plate = plate_body
        self.cfg = config or InterlockConfig()
        self.bricks: dict[int, BrickState] = {}
        self.connections: list[Connection] = []
        self.events: list[InterlockEvent] = []
        self.external: dict[int, list[tuple[np.ndarray, np.ndarray]]] = {}
        self._group_constraints: list[int] = []
        self.last_loads: dict[int, tuple[float, float, float]] = {}
        self.t = 0

    # --- registry -------------------------------------------------------------------------------------------
    def add_brick(self, body: int, bt: BrickType) -> None:
        self.bricks[body] = BrickState(body, bt, bt.mass_kg)

    def remove_brick(self, body: int) -> None:
        if body in self.bricks and self.bricks[body].cell is not None:
            self.release(body)
        self.bricks.pop(body, None)

    def locked(self, body: int) -> bool:
        st = self.bricks.get(body)
        return st is not None and st.cell is not None

    def occupancy(self) -> dict[tuple[int, int, int], int]:
        """Grid cell -> body of every locked brick."""
        occ = {}
        for st in self.bricks.values():
            if st.cell is not None:
                for c in _cells(st.cell, st.type.footprint(st.rot)):
                    occ[c] = st.body
        return occ

    def engaged(self) -> dict[int, tuple[tuple[int, int, int], int]]:
        """Ground truth: body -> (grid cell, rot) of every locked brick (all connect to the baseplate)."""
        return {b: (st.cell, st.rot) for b, st in self.bricks.items() if st.cell is not None}

    def connections_of(self, body: int) -> list[Connection]:
        return [c for c in self.connections if body in (c.child, c.parent)]

    def add_external_load(self, body: int, force_n, point_m) -> None:
        """A force (world, N) at a point on a locked brick during the coming physics step (counted when that step
        is a check step, like contact forces)."""
        self.external.setdefault(body, []).append((np.asarray(force_n, float), np.asarray(point_m, float)))

    # --- locking --------------------------------------------------------------------------------------------
    def _supports(self, bt: BrickType, cell, rot, occ) -> dict[int, list] | None:
        """Support body -> shared stud cells; None if the pose is occupied."""
        mine = _cells(cell, bt.footprint(rot))
        if any(c in occ for c in mine):
            return None
        if cell[2] == 0:
            return {self.plate: [(x, y) for x, y, _ in mine]}
        sup: dict[int, list] = {}
        for (x, y, z) in mine:
            b = occ.get((x, y, z - 1))
            if b is not None:
                sup.setdefault(b, []).append((x, y))
        return sup

    def lock_at(self, body: int, cell, rot: int) -> list[Connection]:
        """Snap ``body`` to grid pose (cell, rot) and lock it to its supports (hand placement / engagement)."""
        p, st = self.p, self.bricks[body]
        occ = {c: b for c, b in self.occupancy().items() if b != body}
        sup = self._supports(st.type, cell, rot, occ)
        if not sup:
            raise ValueError(f"cannot lock body {body} at {tuple(cell)} rot {rot}: "
                             f"{'occupied' if sup is None else 'nothing below to connect to'}")
        pos, quat = _grid_pose_m(st.type, cell, rot)
        p.resetBasePositionAndOrientation(body, pos.tolist(), quat.tolist(), physicsClientId=self.cid)
        p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.cid)
        p.changeDynamics(body, -1, mass=0.0, physicsClientId=self.cid)
        st.cell, st.rot = tuple(int(v) for v in cell), int(rot) % 4
        made = []
        pitch, h = st.type.pitch_m, st.type.height_m
        for parent, cells in sup.items():
            cx = np.mean([c[0] for c in cells]) + 0.5
            cy = np.mean([c[1] for c in cells]) + 0.5
            centre = PLATE_ORIGIN_M + np.array([cx * pitch, cy * pitch, st.cell[2] * h])
            con = Connection(body, parent, tuple(cells), centre)
            self.connections.append(con)
            made.append(con)
        self.events.append(InterlockEvent("engage", self.t, body, -1, st.cell))
        return made

    def release(self, body: int) -> None:
        """Free a brick by hand: its own connections go; bricks resting only on it detach with it."""
        self.connections = [c for c in self.connections if c.child != body]
        self._detach_unsupported(also=(body,))

    def _detach_unsupported(self, also=()) -> None:
        """Make every locked brick no longer connected to the baseplate dynamic again (as rigid groups)."""
        reach, frontier = {self.plate}, [self.plate]
        while frontier:
            b = frontier.pop()
            for c in self.connections:
                if c.parent == b and c.child not in reach:
                    reach.add(c.child)
                    frontier.append(c.child)
        loose = [b for b, st in self.bricks.items() if st.cell is not None and (b not in reach or b in also)]
        if not loose:
            return
        p = self.p
        loose_set = set(loose)
        for b in loose:
            st = self.bricks[b]
            p.changeDynamics(b, -1, mass=st.mass_kg, physicsClientId=self.cid)
            st.cell, st.rot = None, None
            self.events.append(InterlockEvent("detach", self.t, b))
        # locked pairs inside the loose group stay together; their overlapping studs must not collide
        for c in [c for c in self.connections if c.child in loose_set and c.parent in loose_set]:
            ppos, pq = p.getBasePositionAndOrientation(c.parent, physicsClientId=self.cid)
            cpos, cq = p.getBasePositionAndOrientation(c.child, physicsClientId=self.cid)
            ipos, iq = p.invertTransform(ppos, pq)
            rpos, rq = p.multiplyTransforms(ipos, iq, cpos, cq)
            k = p.createConstraint(c.parent, -1, c.child, -1, p.JOINT_FIXED, [0, 0, 0], rpos, [0, 0, 0],
                                   parentFrameOrientation=rq, physicsClientId=self.cid)
            p.setCollisionFilterPair(c.parent, c.child, -1, -1, 0, physicsClientId=self.cid)
            self._group_constraints.append(k)
        self.connections = [c for c in self.connections if c.child not in loose_set and c.parent not in loose_set]

    # --- per physics step -------------------------------------------------------------------------------------
    def step(self) -> list[int]:
        """Advance one physics step of bookkeeping; every ``check_every`` steps check loads and engagement.

        Returns:
            Bodies that engaged during this call.
        """
        self.t += 1
        if self.t % self.cfg.check_every:
            self.external.clear()  # loads are instantaneous, like contact forces: only the checked step counts
            return []
        self.check_loads()
        self.external.clear()
        return self._check_engage()

    def _contact_loads(self, body: int) -> tuple[np.ndarray, np.ndarray, list]:
        """(force float[3], unused, [(force, point)]) exerted on a locked brick by dynamic bodies this step."""
        p = self.p
        items = []
        for c in p.getContactPoints(bodyA=body, physicsClientId=self.cid):
            n = np.asarray(c[7])
            f = c[9] * n + c[10] * np.asarray(c[11]) + c[12] * np.asarray(c[13])
            if np.any(f):
                items.append((f, np.asarray(c[5])))
        items.extend(self.external.get(body, []))
        return items

    def check_loads(self) -> None:
        """Carry the loads down the structure and break overloaded connections."""
        if not self.connections:
            return
        cfg = self.cfg
        locked = sorted((st for st in self.bricks.values() if st.cell is not None), key=lambda s: -s.cell[2])
        passed: dict[int, list] = {}
        broken: list[tuple[Connection, tuple]] = []
        self.last_loads = {}
        for st in locked:
            b = st.body
            items = self._contact_loads(b) + passed.pop(b, [])
            pos, _ = self.p.getBasePositionAndOrientation(b, physicsClientId=self.cid)
            items.append((np.array([0.0, 0.0, -9.81 * st.mass_kg]), np.asarray(pos)))
            sup = [c for c in self.connections if c.child == b]
            if not sup:
                continue
            force = np.sum([f for f, _ in items], axis=0)
            studs = sum(c.studs for c in sup)
            pull = force[2]
            shear = float(np.hypot(force[0], force[1]))
            tip = self._tipping_moment(items, sup, st.type.pitch_m)
            self.last_loads[b] = (float(pull), shear, tip)
            cap = cfg.clutch_per_stud_n * studs
            if pull > cap or shear > cfg.shear_per_stud_n * studs or tip > self._moment_capacity(sup, st.type.pitch_m):
                broken.extend((c, (float(pull), shear, tip)) for c in sup)
                continue
            for c in sup:
                if c.parent in self.bricks:
                    share = c.studs / studs
                    passed.setdefault(c.parent, []).append((force * share, c.centre_m))
        if broken:
            for c, load in broken:
                if c in self.connections:
                    self.connections.remove(c)
                    self.events.append(InterlockEvent("break", self.t, c.child, c.parent, load=load))
            self._detach_unsupported()

    def _support_rect(self, sup: list[Connection], pitch: float) -> tuple[np.ndarray, np.ndarray]:
        cells = np.array([cc for c in sup for cc in c.cells], dtype=float)
        lo = PLATE_ORIGIN_M[:2] + cells.min(axis=0) * pitch
        hi = PLATE_ORIGIN_M[:2] + (cells.max(axis=0) + 1) * pitch
        return lo, hi

    def _tipping_moment(self, items, sup: list[Connection], pitch: float) -> float:
        """Moment (N m) about the support's edge when the downward load's centre lies outside the support area."""
        fz = sum(f[2] for f, _ in items)
        if fz >= -1e-9:
            return 0.0
        cop = sum(f[2] * r[:2] for f, r in items) / fz
        # horizontal forces applied above the interface shift the centre of pressure too
        h = sup[0].centre_m[2]
        cop = cop + sum((r[2] - h) * f[:2] for f, r in items) / fz
        lo, hi = self._support_rect(sup, pitch)
        over = np.maximum(lo - cop, 0.0) + np.maximum(cop - hi, 0.0)
        return float(-fz * np.max(over))

    def _moment_capacity(self, sup: list[Connection], pitch: float) -> float:
        """Tipping resistance: clutch of the far stud row x its lever, plus the knob-wedging allowance."""
        cfg = self.cfg
        studs = sum(c.studs for c in sup)
        lo, hi = self._support_rect(sup, pitch)
        lever = max(float(np.min(hi - lo)) - pitch / 2.0, pitch / 2.0)
        far_row = cfg.clutch_per_stud_n * max(1, min(studs, 2))
        return far_row * lever + cfg.bend_k * cfg.clutch_per_stud_n * pitch * studs

    def _check_engage(self) -> list[int]:
        p, cfg = self.p, self.cfg
        occ = None
        done = []
        for body, st in self.bricks.items():
            if st.cell is not None:
                continue
            pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=self.cid)
            zaxis = np.asarray(p.getMatrixFromQuaternion(quat)).reshape(3, 3)[:, 2]
            if math.degrees(math.acos(min(1.0, max(-1.0, zaxis[2])))) > cfg.capture_tilt_deg:
                continue
            yaw = math.atan2(2 * (quat[3] * quat[2] + quat[0] * quat[1]), 1 - 2 * (quat[1] ** 2 + quat[2] ** 2))
            cell, rot, err, yaw_err = grid_pose_from_world(pos, yaw, (st.type.length, st.type.width),
                                                           st.type.pitch_m, st.type.height_m)
            if np.hypot(*err) > cfg.capture_xy_m or abs(math.degrees(yaw_err)) > cfg.capture_yaw_deg:
                continue
            if cell[2] < 0:
                continue
            seat_z = PLATE_ORIGIN_M[2] + (cell[2] + 0.5) * st.type.height_m
            dz = pos[2] - seat_z
            if dz < -0.002 or dz > cfg.capture_z_m:
                continue
            if occ is None:
                occ = self.occupancy()
            sup = self._supports(st.type, cell, rot, occ)
            if not sup:
                continue
            force = 0.0
            for other in sup:
                for c in p.getContactPoints(bodyA=body, bodyB=other, physicsClientId=self.cid):
                    force += c[9] * max(0.0, c[7][2])  # contact normal on B points towards A: the upward part
            if force >= cfg.engage_force_n:
                self.lock_at(body, cell, rot)
                occ = None
                done.append(body)
        return done


def _cells(cell, fp) -> list[tuple[int, int, int]]:
    x, y, z = cell
    return [(x + i, y + j, z) for i in range(fp[0]) for j in range(fp[1])]


def _grid_pose_m(bt: BrickType, cell, rot) -> tuple[np.ndarray, np.ndarray]:
    from brickcraft.bricks.model import Brick

    return brick_pose_m(Brick("_", bt, tuple(cell), rot))
