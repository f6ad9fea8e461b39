"""``pick=oracle``: the pixel pick with the simulator's poses in place of its localization (PRIVILEGED).

The upper bound of :mod:`brickcraft.skills.pixel_pick`: the same candidate order, grasp choice (the fingers'
swept boxes against the neighbours' true footprints), motion and post-condition, but every detection comes from
the simulator (body poses, types, colours, tilt), so its results isolate what the pixels cost. It takes the
:class:`~brickcraft.sim.privileged.Privileged` handle; a run that picks this way reports ``privileged: 1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brickcraft.sim.geometry import quat_yaw_rad
from brickcraft.sim.privileged import Privileged
from brickcraft.skills.pixel_pick import Arm, PickOutcome, PixelPick, PixelPickConfig
from brickcraft.perception.bricks_detect import BrickDetection


@dataclass
class OraclePickConfig(PixelPickConfig):
    """The oracle pick's settings: those of the pixel pick (the looks are skipped)."""


def _footprint_points(pos: np.ndarray, yaw: float, size_xy: tuple[float, float], step_m: float = 0.004) -> np.ndarray:
    """float[N,2] points on a grid over a footprint (the obstacle stand-in of a true pose)."""
    lx, ly = size_xy
    xs = np.arange(-lx / 2, lx / 2 + 1e-9, step_m)
    ys = np.arange(-ly / 2, ly / 2 + 1e-9, step_m)
    g = np.stack(np.meshgrid(xs, ys), -1).reshape(-1, 2)
    c, s = math.cos(yaw), math.sin(yaw)
    return g @ np.array([[c, s], [-s, c]]) + pos[:2]


class OraclePick(PixelPick):
    """:class:`PixelPick` whose survey and close look read the simulator (``priv``) instead of the cameras."""

    def __init__(self, cfg: OraclePickConfig, calib, priv: Privileged) -> None:
        super().__init__(cfg, calib, None)
        self._priv = priv

    def _truth(self) -> list[BrickDetection]:
        world = self._priv.world
        out = []
        for bid in world.pick_area.ids if world.pick_area is not None else ():
            body = world.bodies.get(bid)
            if body is None or body == world.held:
                continue
            b = world.brick_of[body]
            pos, q = world.brick_pose(bid)
            rot = np.asarray(world.p.getMatrixFromQuaternion(q)).reshape(3, 3)
            upright = math.degrees(math.acos(max(-1.0, min(1.0, float(rot[2, 2]))))) <= self.cfg.upright_tol_deg
            bt = b.type
            size = (bt.length * bt.pitch_m, bt.width * bt.pitch_m)
            period = math.pi / 2 if bt.length == bt.width else math.pi
            yaw = (quat_yaw_rad(q) + period / 2) % period - period / 2
            top = float(pos[2] + bt.height_m / 2 + 0.0045) if upright else float(pos[2] + max(size) / 2)
            out.append(BrickDetection(bt.name if upright else None, b.color, np.asarray(pos, float), yaw, size,
                                      top - self.calib.table_height_m, upright, 0, np.zeros((0, 0), bool),
                                      _footprint_points(np.asarray(pos), quat_yaw_rad(q), size)))
        return out

    def survey(self, arm: Arm, out: PickOutcome) -> list[BrickDetection]:
        return self._truth()

    def close_look(self, arm: Arm, cand: BrickDetection, yaw: float, out: PickOutcome):
        near = [b for b in self._truth() if np.hypot(*(b.pos_m[:2] - cand.pos_m[:2])) < 1e-6]
        if not near:
            return None, np.zeros((0, 2))
        others = [b.points_xy_m for b in self._truth() if b is not near[0]
                  and np.hypot(*(b.pos_m[:2] - cand.pos_m[:2])) > 1e-6]
        return near[0], (np.concatenate(others) if others else np.zeros((0, 2)))
