"""Seeded trial randomization: structure placement, camera jitter, lighting, distractors, feeder noise.

``make_trial(structure, seed, cfg)`` draws everything from ``numpy.random.default_rng(seed)``; the same seed
gives the same :class:`Trial`, and ``brickcraft.sim.build.build_world(trial)`` the same world, in any process.
Plain data: nothing here touches a live world.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from brickcraft.bricks.model import Structure
from brickcraft.sim.camera import CameraModel, Lighting, nominal_workspace_camera
from brickcraft.sim.geometry import NOMINAL_OFFSET_STUDS, PLATE_STUDS


@dataclass
class TrialConfig:
    """Randomization ranges (uniform)."""

    offset_range_studs: tuple[int, int] = (3, 3)
    camera_pos_mm: float = 5.0
    camera_ang_deg: float = 2.0
    light_dir_jitter: float = 0.3
    ambient_range: tuple[float, float] = (0.5, 0.7)
    diffuse_range: tuple[float, float] = (0.4, 0.6)
    distractors: tuple[int, int] = (0, 3)
    feeder_xy_mm: float = 3.0
    feeder_yaw_deg: float = 3.0

    @classmethod
    def fixed(cls) -> TrialConfig:
        """No randomization: nominal placement and camera, mid light, no distractors, no feeder noise."""
        return cls(offset_range_studs=(0, 0), camera_pos_mm=0.0, camera_ang_deg=0.0, light_dir_jitter=0.0,
                   ambient_range=(0.6, 0.6), diffuse_range=(0.5, 0.5), distractors=(0, 0), feeder_xy_mm=0.0,
                   feeder_yaw_deg=0.0)


@dataclass
class Distractor:
    """A static visual clutter object on the table."""

    kind: str
    pos_m: tuple[float, float, float]
    size_m: float
    rgba: tuple[float, float, float, float]


@dataclass
class Trial:
    """Everything random about one trial."""

    seed: int
    offset_studs: tuple[int, int]
    camera: CameraModel
    lighting: Lighting
    distractors: list[Distractor] = field(default_factory=list)
    feeder_dpos_m: tuple[float, float] = (0.0, 0.0)
    feeder_dyaw_rad: float = 0.0


def placement_bounds(structure: Structure, cfg: TrialConfig) -> tuple[range, range]:
    """Allowed stud offsets (x, y) around the nominal placement that keep the structure on the baseplate."""
    xs = [b.pos[0] for b in structure] + [b.pos[0] + b.footprint[0] for b in structure] or [0]
    ys = [b.pos[1] for b in structure] + [b.pos[1] + b.footprint[1] for b in structure] or [0]
    rx, ry = cfg.offset_range_studs
    nx, ny = NOMINAL_OFFSET_STUDS
    lo_x, hi_x = max(nx - rx, -min(xs)), min(nx + rx, PLATE_STUDS[0] - max(xs))
    lo_y, hi_y = max(ny - ry, -min(ys)), min(ny + ry, PLATE_STUDS[1] - max(ys))
    if lo_x > hi_x or lo_y > hi_y:
        raise ValueError(f"structure {structure.name!r} does not fit on the {PLATE_STUDS} baseplate")
    return range(lo_x, hi_x + 1), range(lo_y, hi_y + 1)


def make_trial(structure: Structure, seed: int, cfg: TrialConfig | None = None) -> Trial:
    """Draw one trial; same (structure footprint, seed, cfg) -> same trial."""
    cfg = cfg or TrialConfig()
    rng = np.random.default_rng(seed)
    bx, by = placement_bounds(structure, cfg)
    offset = (int(rng.choice(list(bx))), int(rng.choice(list(by))))
    camera = nominal_workspace_camera().jittered(rng, cfg.camera_pos_mm, cfg.camera_ang_deg)
    base = np.array(Lighting().direction)
    d = base + rng.uniform(-cfg.light_dir_jitter, cfg.light_dir_jitter, 3)
    lighting = Lighting(direction=tuple(float(v) for v in d), ambient=float(rng.uniform(*cfg.ambient_range)),
                        diffuse=float(rng.uniform(*cfg.diffuse_range)))
    n = int(rng.integers(cfg.distractors[0], cfg.distractors[1] + 1))
    distractors = []
    for _ in range(n):
        # on the table beside the baseplate, away from the feeder and the arm's path
        x = float(rng.uniform(0.30, 0.70))
        y = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.22, 0.32))
        if y > 0 and abs(x - 0.42) < 0.08:
            x += 0.16
        size = float(rng.uniform(0.02, 0.05))
        kind = str(rng.choice(["box", "cylinder", "sphere"]))
        rgba = tuple(float(v) for v in rng.uniform(0.1, 0.9, 3)) + (1.0,)
        distractors.append(Distractor(kind, (x, y, size / 2), size, rgba))
    feeder = tuple(float(v) for v in rng.uniform(-cfg.feeder_xy_mm, cfg.feeder_xy_mm, 2) / 1000.0)
    fyaw = float(np.radians(rng.uniform(-cfg.feeder_yaw_deg, cfg.feeder_yaw_deg)))
    return Trial(seed, offset, camera, lighting, distractors, feeder, fyaw)
