"""Brick, Structure: the grid model every stage shares.

Grid: x, y in studs (min-corner cell of the footprint), z in layers (0 = on the baseplate);
rot in quarter turns about +z; odd rot swaps the footprint.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Iterable, Iterator

from brickcraft.bricks.library import BrickType, get_brick_type


@dataclass(frozen=True)
class Brick:
    """One placed brick.

    Attributes:
        id: unique name within a structure.
        type: its BrickType.
        pos: (x, y, z) min-corner stud cell and layer.
        rot: quarter turns about +z, 0..3.
        color: colour name.
    """

    id: str
    type: BrickType
    pos: tuple[int, int, int]
    rot: int = 0
    color: str = ""

    def __post_init__(self) -> None:
        if not self.color:
            object.__setattr__(self, "color", self.type.color)
        object.__setattr__(self, "pos", tuple(int(v) for v in self.pos))
        object.__setattr__(self, "rot", int(self.rot) % 4)

    @property
    def footprint(self) -> tuple[int, int]:
        """(dx, dy) in studs."""
        return self.type.footprint(self.rot)

    @property
    def cells(self) -> frozenset[tuple[int, int, int]]:
        """Every (x, y, z) grid cell the brick occupies."""
        x, y, z = self.pos
        dx, dy = self.footprint
        return frozenset((x + i, y + j, z) for i in range(dx) for j in range(dy))

    @property
    def box(self) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
        """Axis-aligned grid box: (min corner, max corner exclusive) in (studs, studs, layers)."""
        x, y, z = self.pos
        dx, dy = self.footprint
        return (x, y, z), (x + dx, y + dy, z + 1)

    def moved(self, pos: tuple[int, int, int] | None = None, rot: int | None = None) -> "Brick":
        """A copy at another pose."""
        return replace(self, pos=self.pos if pos is None else pos, rot=self.rot if rot is None else rot)

    @staticmethod
    def make(id: str, type: str | BrickType, pos: Iterable[int], rot: int = 0, color: str = "") -> "Brick":
        """Build a brick from a type name or BrickType."""
        bt = get_brick_type(type) if isinstance(type, str) else type
        return Brick(id, bt, tuple(pos), rot, color)


@dataclass(frozen=True)
class Structure:
    """A set of bricks on a baseplate.

    Attributes:
        bricks: the bricks, in design order.
        baseplate: (studs along x, studs along y).
        name: design name.
    """

    bricks: tuple[Brick, ...]
    baseplate: tuple[int, int] = (24, 24)
    name: str = "structure"
    _index: dict = field(default=None, repr=False, compare=False, hash=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        object.__setattr__(self, "bricks", tuple(self.bricks))
        object.__setattr__(self, "baseplate", tuple(int(v) for v in self.baseplate))
        object.__setattr__(self, "_index", {b.id: b for b in self.bricks})

    def __len__(self) -> int:
        return len(self.bricks)

    def __iter__(self) -> Iterator[Brick]:
        return iter(self.bricks)

    def __contains__(self, brick_id: object) -> bool:
        return brick_id in self._index

    def __getitem__(self, brick_id: str) -> Brick:
        return self._index[brick_id]

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(b.id for b in self.bricks)

    def subset(self, ids: Iterable[str]) -> "Structure":
        """The structure restricted to ``ids`` (design order kept)."""
        keep = set(ids)
        return replace(self, bricks=tuple(b for b in self.bricks if b.id in keep))

    def without(self, brick_id: str) -> "Structure":
        return replace(self, bricks=tuple(b for b in self.bricks if b.id != brick_id))

    def with_brick(self, brick: Brick) -> "Structure":
        return replace(self, bricks=self.bricks + (brick,))

    def translated(self, dx: int, dy: int) -> "Structure":
        """Shift every brick by whole studs (placement randomization)."""
        return replace(self, bricks=tuple(b.moved((b.pos[0] + dx, b.pos[1] + dy, b.pos[2])) for b in self.bricks))
