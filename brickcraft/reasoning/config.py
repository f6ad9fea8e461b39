"""PlannerConfig: skill set, criteria toggles, thresholds, camera and gripper models.

World frame (shared with the simulator): +z up, metres; grid cell (x, y, z) has its min corner at
(x * pitch, y * pitch, z * height) from the baseplate's min corner. The camera eye / target are given
relative to the structure's base centre (the centre of its footprint bounding box, at baseplate height).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from brickcraft.bricks.model import Structure
from brickcraft.bricks.tau import SkillSet, get_skill_set
from brickcraft.reasoning.stability import G, ContactModel

CRITERIA = ("connectivity", "operability", "observability", "stability")


@dataclass(frozen=True)
class PlannerConfig:
    """Everything the assembly planner needs besides the structure.

    Attributes:
        skills: skill set name (``paper``, ``general``) or a custom name used with ``taus``.
        taus: custom skill set rows ``[dx, dy, dz, dtheta, ref_is_2x4, tgt_is_2x4]`` (None: by name).
        prefer_taus: rows of taus whose references the planner tries first (growing a skill set: reuse what it
            has); None: none preferred.
        reach: with ``taus``, how many studs away a reference that the target does not touch may stand (0: it must
            touch; a derived set such as ``T_general`` keeps the far placements it was derived with).
        connectivity, observability, operability, stability: criteria toggles.
        visible_fraction: least visible fraction of a brick's camera-facing surface (0..1).
        ray_grid: sample points per face edge for the ray casts (grid ray_grid x ray_grid per face).
        camera_eye_m: camera position relative to the structure's base centre, m (default: from -y,
            0.45 m away, 0.25 m up).
        camera_target_m: point the camera looks at, relative to the base centre, m.
        camera_anchor: ``structure`` (eye / target relative to the structure's base centre) or ``baseplate``
            (relative to the baseplate's centre, so the camera does not depend on the bricks).
        grasp_axis: the preferred closing axis of the fingers, ``y`` or ``x`` (world).
        grasp_choice: ``any`` (issue 17: operability tries every grasp the gripper can make -- a square brick
            closed along x or y, a 2x4 across its short side or along its long side where the opening allows --
            preferred axis first, and the plan records the one chosen per step) or ``fixed`` (only
            ``grasp_axis``, the behaviour before).
        max_opening_m: the widest pad gap of the gripper (``panda_long``: 80 mm of finger travel less the pads'
            4.5 mm offsets), m.
        min_clearance_m: least free gap per side between a pad and the brick when the fingers open over it, m.
        finger_thickness_m: finger size along the grasp axis, m.
        finger_width_m: finger size across the grasp axis (horizontal), m.
        finger_depth_m: how far below the brick's top the fingertips reach, m.
        clearance_m: height above the brick's top the swept volume extends to, m.
        hand: include the hand (palm) body in the operability swept volume.
        hand_half_along_m: half size of the hand along the grasp axis (the fingers' travel), m.
        hand_half_across_m: half size of the hand across the grasp axis (horizontal), m.
        hand_above_grasp_m: height of the hand's lowest point above the grasp point, m.
        grasp_below_top_m: depth of the grasp point below the brick's top face, m.
        The hand defaults are the simulator's default robot ``panda_long`` (brickcraft/sim/robot.py: the Panda
        hand, about +-32 mm x +-104 mm, with 40 mm finger extensions, so its underside is 79 mm above the grasp
        point; the pick grasps 4 mm above the body centre, 5.6 mm below a Duplo brick's top), with a few mm margin.
        duplo_clutch_n, system_clutch_n: clutch capacity per stud, N.
        bend_k: per-joint bending allowance in clutch * pitch units.
        max_states: search budget (sub-states expanded) before giving up.
        max_seconds: wall-clock search budget, s.
    """

    skills: str = "paper"
    taus: Sequence[Sequence[int]] | None = None
    reach: int = 0
    prefer_taus: Sequence[Sequence[int]] | None = None
    connectivity: bool = True
    observability: bool = True
    operability: bool = True
    stability: bool = True
    visible_fraction: float = 0.25
    ray_grid: int = 3
    camera_eye_m: tuple[float, float, float] = (0.0, -0.45, 0.25)
    camera_target_m: tuple[float, float, float] = (0.0, 0.0, 0.03)
    camera_anchor: str = "structure"
    grasp_axis: str = "y"
    grasp_choice: str = "any"
    max_opening_m: float = 0.071
    min_clearance_m: float = 0.003
    finger_thickness_m: float = 0.008
    finger_width_m: float = 0.016
    finger_depth_m: float = 0.012
    clearance_m: float = 0.08
    hand: bool = True
    hand_half_along_m: float = 0.106
    hand_half_across_m: float = 0.036
    hand_above_grasp_m: float = 0.075
    grasp_below_top_m: float = 0.0056
    duplo_clutch_n: float = 1.0
    system_clutch_n: float = 100e-3 * G
    bend_k: float = 5.0
    max_states: int = 50_000
    max_seconds: float = 60.0

    def __post_init__(self) -> None:
        if self.grasp_axis not in ("x", "y"):
            raise ValueError(f"grasp_axis must be 'x' or 'y', got {self.grasp_axis!r}")
        if self.grasp_choice not in ("any", "fixed"):
            raise ValueError(f"grasp_choice must be 'any' or 'fixed', got {self.grasp_choice!r}")
        if self.camera_anchor not in ("structure", "baseplate"):
            raise ValueError(f"camera_anchor must be 'structure' or 'baseplate', got {self.camera_anchor!r}")
        if not 0.0 <= self.visible_fraction <= 1.0:
            raise ValueError(f"visible_fraction must be in 0..1, got {self.visible_fraction}")
        if self.ray_grid < 1:
            raise ValueError(f"ray_grid must be >= 1, got {self.ray_grid}")
        object.__setattr__(self, "camera_eye_m", tuple(float(v) for v in self.camera_eye_m))
        object.__setattr__(self, "camera_target_m", tuple(float(v) for v in self.camera_target_m))
        if self.taus is not None:
            object.__setattr__(self, "taus", tuple(tuple(int(v) for v in r) for r in self.taus))
        if self.prefer_taus is not None:
            object.__setattr__(self, "prefer_taus", tuple(tuple(int(v) for v in r) for r in self.prefer_taus))

    @staticmethod
    def from_mapping(m: Mapping[str, Any]) -> "PlannerConfig":
        """Build from a plain mapping (recipe config), rejecting unknown keys with the known ones named."""
        known = set(PlannerConfig.__dataclass_fields__)
        bad = set(m) - known
        if bad:
            raise ValueError(f"unknown planner config keys {sorted(bad)}; known: {sorted(known)}")
        return PlannerConfig(**dict(m))

    def preferred(self) -> frozenset:
        """The canonical taus of ``prefer_taus``."""
        from brickcraft.bricks.tau import Tau

        return frozenset(Tau.from_paper(r).canonical() for r in self.prefer_taus or ())

    def skill_set(self) -> SkillSet:
        """The skill set T."""
        return get_skill_set(self.skills, self.taus, self.reach)

    def contact_models(self) -> dict[str, ContactModel]:
        return {"duplo": ContactModel(self.duplo_clutch_n, self.bend_k),
                "system": ContactModel(self.system_clutch_n, self.bend_k)}

    def grasp_axes(self, extent_m: tuple[float, float]) -> tuple[str, ...]:
        """The world closing axes to try for a brick of footprint ``extent_m`` (x, y extents, m): across the
        shorter side first (a 2x4 across its width; a square brick: the preferred axis first), then the other; an
        axis only where the brick's extent along it fits between the opened pads."""
        if self.grasp_choice == "fixed":
            return (self.grasp_axis,)
        axes = sorted(("x", "y"), key=lambda a: (round(extent_m[0 if a == "x" else 1], 6), a != self.grasp_axis))
        return tuple(a for a in axes if extent_m[0 if a == "x" else 1] + 2 * self.min_clearance_m <= self.max_opening_m)

    def enabled(self) -> tuple[str, ...]:
        """Names of the enabled criteria, in evaluation order (cheap first)."""
        return tuple(c for c in CRITERIA if getattr(self, c))


def brick_boxes_m(structure: Structure) -> np.ndarray:
    """Axis-aligned body boxes of every brick, float[N, 2, 3] (min, max) in metres (world frame)."""
    out = np.zeros((len(structure), 2, 3))
    for i, b in enumerate(structure.bricks):
        (x0, y0, z0), (x1, y1, z1) = b.box
        p, h = b.type.pitch_m, b.type.height_m
        out[i, 0] = (x0 * p, y0 * p, z0 * h)
        out[i, 1] = (x1 * p, y1 * p, z1 * h)
    return out


def camera_world(structure: Structure, config: PlannerConfig) -> tuple[np.ndarray, np.ndarray]:
    """(eye, target) of the workspace camera in world metres for ``structure``."""
    boxes = brick_boxes_m(structure)
    if config.camera_anchor == "baseplate":
        p = structure.bricks[0].type.pitch_m if len(structure) else 0.016
        base = np.array([structure.baseplate[0] * p / 2, structure.baseplate[1] * p / 2, 0.0])
    elif len(boxes) == 0:
        base = np.zeros(3)
    else:
        lo, hi = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
        base = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
    return base + np.array(config.camera_eye_m), base + np.array(config.camera_target_m)
