"""The staging pose of issue #15: where an assembly skill starts, drawn independently of its target.

A skill starts with the brick held at a *staging pose*:

* x/y uniform in a fixed square (default 10 cm x 10 cm) centred on the workspace centre, a fixed calibration
  value (:func:`workspace_centre_xy_m`: the centre of the baseplate's stud grid, from ``Calibration.plate_origin_m``
  and the plate size; or the nominal workspace camera's look-at point);
* height a fixed clearance of the held brick's bottom above the structure's *designed* top (the plan's layers and
  brick heights: :func:`designed_top_z_m`; no simulator state);
* tool yaw uniform within +-20 deg of the nearest seating yaw of the target (:func:`seating_yaw_rad`: the fingers
  closing along the step's planned grasp axis; for a plan without one, the designed ``rot`` through the pick
  skill's grasp convention :func:`brickcraft.skills.pick.grasp_yaw`).

Nothing here reads the target's x/y or the trial's placement offset: with the same seed two different targets get
the same x/y draw. The start-to-target x/y distance (:func:`start_to_target_xy_m`) is a record for the metrics
(median and maximum, :func:`distance_summary`), computed by the caller that knows the target's world pose.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

import numpy as np

from brickcraft.bricks.library import DUPLO_PITCH_M
from brickcraft.bricks.model import Brick
from brickcraft.sim.geometry import PLATE_STUDS, STUD_HEIGHT_M
from brickcraft.sim.interface import Calibration
from brickcraft.skills.pick import PickConfig, grasp_yaw

CENTRES = ("plate", "camera")


@dataclass(frozen=True)
class StagingConfig:
    """The staging-pose distribution.

    Attributes:
        square_m: side of the x/y square (m); at least 0.10 per issue #15.
        centre: ``plate``: the centre of the baseplate's stud grid; ``camera``: the nominal workspace camera's
            look-at point (the nominal structure placement). Both are fixed calibration.
        clearance_m: height of the held brick's bottom above the structure's designed top (m).
        yaw_window_deg: half-width of the yaw window around the nearest seating yaw (degrees).
        grasp_z_offset_m: the grasp point's height above the held brick's centre (the pick skill's nominal grasp).
    """

    square_m: float = 0.10
    centre: str = "plate"
    clearance_m: float = 0.06
    yaw_window_deg: float = 20.0
    grasp_z_offset_m: float = PickConfig().grasp_z_offset_m

    def __post_init__(self) -> None:
        if self.square_m <= 0 or self.clearance_m <= 0 or self.yaw_window_deg < 0:
            raise ValueError(f"staging: square_m and clearance_m must be > 0 and yaw_window_deg >= 0, got "
                             f"{self.square_m} / {self.clearance_m} / {self.yaw_window_deg}")
        if self.centre not in CENTRES:
            raise ValueError(f"staging: centre must be one of {CENTRES}, got {self.centre!r}")


@dataclass(frozen=True)
class StagingPose:
    """Where the skill starts: the grasp point (world, m) and the tool yaw.

    Attributes:
        pos_m: float[3] grasp-point position (the arm's command).
        yaw_rad: tool yaw about world z (0: fingers close along world y).
    """

    pos_m: np.ndarray
    yaw_rad: float


def workspace_centre_xy_m(calib: Calibration, centre: str = "plate") -> np.ndarray:
    """float[2] world x/y of the workspace centre: the baseplate grid's centre or the nominal camera's target."""
    if centre == "camera":
        return np.asarray(calib.workspace_camera.target_m[:2], dtype=float)
    if centre != "plate":
        raise ValueError(f"staging: centre must be one of {CENTRES}, got {centre!r}")
    origin = np.asarray(calib.plate_origin_m[:2], dtype=float)
    return origin + np.array([PLATE_STUDS[0], PLATE_STUDS[1]], dtype=float) * DUPLO_PITCH_M / 2.0


def designed_top_z_m(bricks: Iterable[Brick], calib: Calibration) -> float:
    """Height (m, world) of the highest stud top of the designed ``bricks`` (the plate's studs when empty)."""
    top = float(calib.plate_origin_m[2])
    for b in bricks:
        top = max(top, float(calib.plate_origin_m[2]) + (b.pos[2] + 1) * b.type.height_m)
    return top + STUD_HEIGHT_M


def seating_yaw_rad(target: Brick, near_rad: float = 0.0, grasp_axis: str | None = None) -> float:
    """The tool yaw that seats ``target`` nearest to ``near_rad``: with the plan's ``grasp_axis`` (issue 17) the
    fingers close along that world axis (yaw 0 or 90 deg, modulo the fingers' half turn); without one, across the
    brick's width at its designed rot (the pick's convention)."""
    bt = target.type
    if grasp_axis is not None:
        base, period = (0.0 if grasp_axis == "y" else math.pi / 2), math.pi
        k = round((near_rad - base) / period)
        return float(base + k * period)
    base = grasp_yaw(target.rot * math.pi / 2.0, bt.length, bt.width)
    period = math.pi / 2 if bt.length == bt.width else math.pi
    k = round((near_rad - base) / period)
    return float(base + k * period)


def draw_staging_pose(step: Any, calib: Calibration, seed: int, cfg: StagingConfig | None = None) -> StagingPose:
    """Draw the staging pose of ``step`` (a plan step: ``before``, ``tgt``) from ``default_rng(seed)``.

    The x/y draw comes first and uses nothing of the step, so it is the same for every target at the same seed;
    the height reads only the designed layers of ``step.before``, the yaw only the target's designed rot.
    """
    cfg = cfg or StagingConfig()
    rng = np.random.default_rng(seed)
    half = cfg.square_m / 2.0
    xy = workspace_centre_xy_m(calib, cfg.centre) + rng.uniform(-half, half, size=2)
    dyaw = math.radians(float(rng.uniform(-cfg.yaw_window_deg, cfg.yaw_window_deg)))
    tgt = step.tgt
    bottom_z = designed_top_z_m(step.before, calib) + cfg.clearance_m
    z = bottom_z + tgt.type.height_m / 2.0 + cfg.grasp_z_offset_m
    return StagingPose(np.array([xy[0], xy[1], z]), seating_yaw_rad(tgt, 0.0, getattr(step, "grasp_axis", None)) + dyaw)


def start_to_target_xy_m(start: StagingPose, target_pos_m: Sequence[float]) -> float:
    """x/y distance (m) from the staging pose to the target's designed world position (a record, not an input)."""
    return float(np.hypot(*(np.asarray(target_pos_m, dtype=float)[:2] - np.asarray(start.pos_m, dtype=float)[:2])))


def distance_summary(distances_m: Iterable[float], prefix: str = "start_to_target_xy_m") -> dict[str, float]:
    """``{prefix}/median`` and ``{prefix}/max`` of the recorded distances (empty dict for none)."""
    d = np.asarray(list(distances_m), dtype=float)
    if d.size == 0:
        return {}
    return {f"{prefix}/median": float(np.median(d)), f"{prefix}/max": float(np.max(d))}
