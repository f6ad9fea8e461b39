"""Ground-truth step outcomes, failure classes and completion counts (no simulator dependency).

Failure classes (the paper's, as automatically decided from simulator ground truth):
  * ``misalignment``: the target was pressed but is not engaged at its grid pose (engaged elsewhere, or resting
    unengaged on the studs);
  * ``collision``: the held brick struck built bricks (horizontal contact force above a threshold) before
    insertion and the target did not engage;
  * ``deformation``: a brick built earlier detached or moved;
  * ``grasp``: the target was lost from the gripper or never held;
  * ``perception``: a perception stage failed (raised by the policy / grounding).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Iterable, Mapping

FAILURE_CLASSES = ("misalignment", "collision", "deformation", "grasp", "perception")

GridPose = tuple[tuple[int, int, int], int]


def _same_pose(a: GridPose | None, b: GridPose, square: bool) -> bool:
    if a is None:
        return False
    if tuple(a[0]) != tuple(b[0]):
        return False
    mod = 1 if square else 2
    return (a[1] - b[1]) % mod == 0


@dataclass
class StepEvidence:
    """What a step's attempt left behind, as ground truth.

    Attributes:
        engaged: brick id -> grid pose of every brick locked to the baseplate (design frame).
        expected_before: brick id -> grid pose of the bricks built before this step.
        target_id: the step's brick.
        target_pose: its designated grid pose.
        target_square: True for a square footprint (rotation only matters mod 1 quarter turn; else mod 2).
        square_ids: ids of square bricks among ``expected_before``.
        held_lost: the grasp was lost (slip) or the brick was never held.
        collision_n: the largest horizontal contact force between the held brick and built bricks.
        perception_failed: a perception stage raised.
    """

    engaged: Mapping[str, GridPose]
    expected_before: Mapping[str, GridPose]
    target_id: str
    target_pose: GridPose
    target_square: bool = True
    square_ids: frozenset = frozenset()
    held_lost: bool = False
    collision_n: float = 0.0
    perception_failed: bool = False


def is_square(brick) -> bool:
    """True for a square footprint (its rotation only matters mod one quarter turn)."""
    return brick.type.length == brick.type.width


def design_poses(bricks) -> dict[str, GridPose]:
    """Brick id -> designed grid pose ``(pos, rot)``."""
    return {b.id: (tuple(b.pos), b.rot) for b in bricks}


def disturbed_bricks(ev: StepEvidence) -> list[str]:
    """Earlier bricks that are no longer engaged at their pose."""
    return [bid for bid, pose in ev.expected_before.items()
            if not _same_pose(ev.engaged.get(bid), pose, bid in ev.square_ids)]


def target_ok(ev: StepEvidence) -> bool:
    return _same_pose(ev.engaged.get(ev.target_id), ev.target_pose, ev.target_square)


def classify_step(ev: StepEvidence, collision_threshold_n: float = 8.0) -> str | None:
    """None on success (target engaged at its pose and nothing earlier disturbed), else a failure class."""
    if ev.perception_failed:
        return "perception"
    if disturbed_bricks(ev):
        return "deformation"
    if target_ok(ev):
        return None
    if ev.target_id in ev.engaged:
        return "misalignment"
    if ev.held_lost:
        return "grasp"
    if ev.collision_n > collision_threshold_n:
        return "collision"
    return "misalignment"


def correct_count(engaged: Mapping[str, GridPose], design: Mapping[str, GridPose],
                  square_ids: Iterable[str] = ()) -> int:
    """Number of design bricks engaged exactly at their designated grid pose."""
    sq = set(square_ids)
    return sum(1 for bid, pose in design.items() if _same_pose(engaged.get(bid), pose, bid in sq))


def failure_counts(classes: Iterable[str | None]) -> dict[str, int]:
    """Counts per failure class (every class present, zero when absent)."""
    c = Counter(x for x in classes if x)
    return {k: int(c.get(k, 0)) for k in FAILURE_CLASSES}
