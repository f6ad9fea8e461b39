"""World frame and grid geometry of the simulated workspace (no PyBullet world here).

World frame: +z up, metres. The robot base sits at the origin on the table top (z = 0) and faces +x.
The baseplate lies in front of the robot; its stud (0, 0) min corner on its top surface is
:data:`PLATE_ORIGIN_M`. Grid cell (x, y, z) (studs, studs, layers) has its min corner at
``PLATE_ORIGIN_M + (x * pitch, y * pitch, z * height)``. Structures from design files start at stud
(0, 0); the simulator places them at ``offset_studs`` (nominal :data:`NOMINAL_OFFSET_STUDS`, randomized
per trial), so a brick's baseplate cell is ``brick.pos + offset``.
"""

from __future__ import annotations

import math

import numpy as np

from brickcraft.bricks.library import DUPLO_HEIGHT_M, DUPLO_PITCH_M
from brickcraft.bricks.model import Brick, Structure

#: Baseplate thickness (its top surface is at this height above the table).
PLATE_THICKNESS_M = 0.004
#: Baseplate size in studs (x, y).
PLATE_STUDS = (24, 24)
#: World position of the min corner of baseplate stud (0, 0), on the baseplate's top surface.
PLATE_ORIGIN_M = np.array([0.30, -0.192, PLATE_THICKNESS_M])
#: Duplo stud height and diameter.
STUD_HEIGHT_M = 0.0045
#: the long fingers' pads (the robot build): thickness along the closing axis, width across it (m)
PAD_THICKNESS_M = 0.010
PAD_WIDTH_M = 0.018
STUD_DIAMETER_M = 0.0094
#: Where a design's stud (0, 0) lands on the baseplate by default: a single row at y = 0 is centred on y = 0 m.
NOMINAL_OFFSET_STUDS = (6, 11)


def yaw_quat_xyzw(yaw_rad: float) -> np.ndarray:
    """Quaternion (x, y, z, w) of a rotation by ``yaw_rad`` about +z."""
    return np.array([0.0, 0.0, math.sin(yaw_rad / 2.0), math.cos(yaw_rad / 2.0)])


def quat_yaw_rad(quat_xyzw) -> float:
    """Yaw (rotation about +z) of a quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quat_xyzw)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def cell_corner_m(cell: tuple[float, float, float], pitch_m: float = DUPLO_PITCH_M,
                  height_m: float = DUPLO_HEIGHT_M) -> np.ndarray:
    """World position float[3] of the min corner of baseplate grid cell ``cell`` (studs, studs, layers)."""
    x, y, z = cell
    return PLATE_ORIGIN_M + np.array([x * pitch_m, y * pitch_m, z * height_m])


def brick_pose_m(brick: Brick, offset_studs: tuple[int, int] = (0, 0)) -> tuple[np.ndarray, np.ndarray]:
    """World pose of a brick's body centre.

    Args:
        brick: grid brick (pos = min-corner cell, rot in quarter turns).
        offset_studs: placement of the structure's stud (0, 0) on the baseplate.

    Returns:
        (pos_m float[3] centre of the body box without studs, quat_xyzw float[4]).
    """
    bt = brick.type
    dx, dy = brick.footprint
    x, y, z = brick.pos
    corner = cell_corner_m((x + offset_studs[0], y + offset_studs[1], z), bt.pitch_m, bt.height_m)
    centre = corner + np.array([dx * bt.pitch_m / 2.0, dy * bt.pitch_m / 2.0, bt.height_m / 2.0])
    return centre, yaw_quat_xyzw(brick.rot * math.pi / 2.0)


def brick_aabb_m(brick: Brick, offset_studs: tuple[int, int] = (0, 0),
                 include_studs: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """World axis-aligned box (min float[3], max float[3]) of a brick at its grid pose."""
    bt = brick.type
    dx, dy = brick.footprint
    x, y, z = brick.pos
    lo = cell_corner_m((x + offset_studs[0], y + offset_studs[1], z), bt.pitch_m, bt.height_m)
    hi = lo + np.array([dx * bt.pitch_m, dy * bt.pitch_m, bt.height_m + (STUD_HEIGHT_M if include_studs else 0.0)])
    return lo, hi


def structure_aabb_m(structure: Structure, offset_studs: tuple[int, int] = (0, 0),
                     include_studs: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """World box around every brick of a structure (the baseplate cell (0,0) corner when empty)."""
    if len(structure) == 0:
        c = cell_corner_m((offset_studs[0], offset_studs[1], 0))
        return c.copy(), c.copy()
    boxes = [brick_aabb_m(b, offset_studs, include_studs) for b in structure]
    return np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)


def structure_center_m(structure: Structure, offset_studs: tuple[int, int] = (0, 0)) -> np.ndarray:
    """Centre float[3] of a structure's world box."""
    lo, hi = structure_aabb_m(structure, offset_studs)
    return (lo + hi) / 2.0


def grid_pose_from_world(pos_m, yaw_rad: float, footprint_at_rot0: tuple[int, int],
                         pitch_m: float = DUPLO_PITCH_M, height_m: float = DUPLO_HEIGHT_M
                         ) -> tuple[tuple[int, int, int], int, np.ndarray, float]:
    """Nearest grid pose of a body at world pose (centre ``pos_m``, ``yaw_rad``).

    Args:
        pos_m: body centre float[3].
        yaw_rad: body yaw.
        footprint_at_rot0: (length, width) in studs at rot 0.

    Returns:
        (cell (x, y, z) on the baseplate grid, rot 0..3, xy error float[2] in metres, yaw error in radians).
        A brick's rotation is only defined modulo a half turn for symmetric footprints; rot is the nearest
        quarter turn of the yaw itself.
    """
    pos_m = np.asarray(pos_m, dtype=float)
    rot = int(round(yaw_rad / (math.pi / 2.0))) % 4
    yaw_err = (yaw_rad - rot * math.pi / 2.0 + math.pi) % (2 * math.pi) - math.pi
    l, w = footprint_at_rot0
    dx, dy = (w, l) if rot % 2 else (l, w)
    rel = pos_m - PLATE_ORIGIN_M
    fx = rel[0] / pitch_m - dx / 2.0
    fy = rel[1] / pitch_m - dy / 2.0
    fz = rel[2] / height_m - 0.5
    cell = (int(round(fx)), int(round(fy)), int(round(fz)))
    err = np.array([(fx - cell[0]) * pitch_m, (fy - cell[1]) * pitch_m])
    return cell, rot, err, yaw_err
