"""The raw proprioception layout, named: one table, the slices built from it, and a read-only view.

The simulator's ``Proprio.as_array()`` writes this order (a test holds the two together), the episode store keeps
it in its ``proprio`` column, and the network's conditioning and the controller rules read it. Code names the
field it reads (``ProprioView(raw).wrist_force_n``) instead of an index, so the layout is written down once, here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PROPRIO_LAYOUT: tuple[tuple[str, int], ...] = (
    ("ee_pos_m", 3),           # grasp point, world frame (m)
    ("ee_quat_xyzw", 4),       # tool orientation
    ("gripper_opening_m", 1),  # distance between the pads (m)
    ("wrist_force_n", 3),      # external force on the hand, world axes (N), weight of hand and held brick removed
)
"""(name, width) of each raw proprio field, in array order."""


def _slices(layout: tuple[tuple[str, int], ...]) -> dict[str, slice]:
    out: dict[str, slice] = {}
    start = 0
    for name, width in layout:
        out[name] = slice(start, start + width)
        start += width
    return out


PROPRIO_SLICES: dict[str, slice] = _slices(PROPRIO_LAYOUT)
"""Field name -> slice of the last axis of a raw proprio array."""

RAW_PROPRIO_DIM: int = sum(width for _, width in PROPRIO_LAYOUT)
"""Values per raw proprio step (11)."""


@dataclass(frozen=True)
class ProprioView:
    """Named fields of a raw proprio array ``float[..., 11]`` (no copy; a batch works too).

    Attributes:
        raw: the array, laid out as :data:`PROPRIO_LAYOUT`.
    """

    raw: np.ndarray

    def __post_init__(self) -> None:
        if np.shape(self.raw)[-1:] != (RAW_PROPRIO_DIM,):
            raise ValueError(f"proprio must have {RAW_PROPRIO_DIM} values per step "
                             f"({', '.join(f'{n} {w}' for n, w in PROPRIO_LAYOUT)}), got shape {np.shape(self.raw)}")

    def field(self, name: str) -> np.ndarray:
        """The field ``name`` of :data:`PROPRIO_LAYOUT` as ``float[..., width]``."""
        return self.raw[..., PROPRIO_SLICES[name]]

    @property
    def ee_pos_m(self) -> np.ndarray:
        """End-effector (grasp point) position ``float[..., 3]``."""
        return self.field("ee_pos_m")

    @property
    def ee_quat_xyzw(self) -> np.ndarray:
        """End-effector orientation ``float[..., 4]`` (x, y, z, w)."""
        return self.field("ee_quat_xyzw")

    @property
    def ee_z_m(self) -> float | np.ndarray:
        """End-effector height (a float for one step)."""
        return self.raw[..., PROPRIO_SLICES["ee_pos_m"].start + 2]

    @property
    def gripper_opening_m(self) -> float | np.ndarray:
        """Distance between the pads (a float for one step)."""
        return self.raw[..., PROPRIO_SLICES["gripper_opening_m"].start]

    @property
    def wrist_force_n(self) -> np.ndarray:
        """External force on the hand ``float[..., 3]`` (world axes)."""
        return self.field("wrist_force_n")

    @property
    def wrist_force_z_n(self) -> float | np.ndarray:
        """Vertical wrist force: what the held brick (or the hand) rests on pushes up with (a float for one step)."""
        return self.raw[..., PROPRIO_SLICES["wrist_force_n"].start + 2]
