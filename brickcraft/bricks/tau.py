"""Task encoding tau and skill sets.

tau = (target pos - reference pos) in grid units (studs, studs, layers), tau_theta = (target rot - reference
rot) mod 4, together with both shapes (``2x2``, ``2x4``). The paper publishes it as six numbers
``[tx, ty, tz, ttheta, ref_is_2x4, tgt_is_2x4]``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Iterable, Sequence

from brickcraft.bricks.geometry import interlocked, side_contact
from brickcraft.bricks.model import Brick


def _is_square(shape: str) -> bool:
    a, _, b = shape.partition("x")
    return a == b


@dataclass(frozen=True)
class Tau:
    """Relative placement of a target brick with respect to a reference brick.

    Attributes:
        dx, dy: stud offset of the target's min corner from the reference's.
        dz: layer offset.
        dtheta: (target rot - reference rot) mod 4.
        ref_shape, tgt_shape: shape labels such as ``2x2`` / ``2x4``.
    """

    dx: int
    dy: int
    dz: int
    dtheta: int
    ref_shape: str = "2x2"
    tgt_shape: str = "2x2"

    def __post_init__(self) -> None:
        for name in ("dx", "dy", "dz", "dtheta"):
            v = getattr(self, name)
            if isinstance(v, bool) or int(v) != v:
                raise ValueError(f"Tau.{name} must be an integer, got {v!r}")
            object.__setattr__(self, name, int(v))
        object.__setattr__(self, "dtheta", self.dtheta % 4)

    @property
    def vector(self) -> tuple[int, int, int, int]:
        """(dx, dy, dz, dtheta)."""
        return (self.dx, self.dy, self.dz, self.dtheta)

    def paper(self) -> list[int]:
        """The paper's six-number encoding ``[dx, dy, dz, dtheta, ref_is_2x4, tgt_is_2x4]``."""
        return [*self.vector, int(self.ref_shape == "2x4"), int(self.tgt_shape == "2x4")]

    def canonical(self) -> "Tau":
        """Same placement with dtheta reduced by the target's symmetry (square: 0; rectangle: mod 2)."""
        mod = 1 if _is_square(self.tgt_shape) else 2
        return Tau(self.dx, self.dy, self.dz, self.dtheta % mod, self.ref_shape, self.tgt_shape)

    @staticmethod
    def between(ref: Brick, tgt: Brick) -> "Tau":
        """The encoding of ``tgt`` placed relative to ``ref``."""
        return Tau(tgt.pos[0] - ref.pos[0], tgt.pos[1] - ref.pos[1], tgt.pos[2] - ref.pos[2],
                   (tgt.rot - ref.rot) % 4, ref.type.shape, tgt.type.shape)

    def apply(self, ref: Brick) -> tuple[tuple[int, int, int], int]:
        """Decode: the target's (pos, rot) given the reference brick."""
        x, y, z = ref.pos
        return (x + self.dx, y + self.dy, z + self.dz), (ref.rot + self.dtheta) % 4

    @staticmethod
    def from_paper(values: Sequence[int], ref_shape: str | None = None, tgt_shape: str | None = None) -> "Tau":
        """Parse ``[dx, dy, dz, dtheta]`` or the six-number paper form.

        The 2x4 flags give the shapes (``2x4`` when 1, ``2x2`` when 0) unless ``ref_shape`` / ``tgt_shape``
        are given.
        """
        vals = list(values)
        if len(vals) not in (4, 6):
            raise ValueError(f"a task encoding has 4 or 6 numbers, got {len(vals)}: {vals!r}")
        r = ref_shape or ("2x4" if len(vals) == 6 and int(vals[4]) else "2x2")
        t = tgt_shape or ("2x4" if len(vals) == 6 and int(vals[5]) else "2x2")
        return Tau(vals[0], vals[1], vals[2], vals[3], r, t)

    def __str__(self) -> str:
        return f"[{self.dx},{self.dy},{self.dz},{self.dtheta}] {self.ref_shape}->{self.tgt_shape}"


def skill_name(tau: Tau) -> str:
    """The paper's primitive a tau belongs to: ``stack``, ``stack_offset``, ``beside`` (or ``other``)."""
    if tau.dz == 1:
        return "stack" if (tau.dx, tau.dy) == (0, 0) else "stack_offset"
    if tau.dz == 0:
        return "beside"
    return "other"


@dataclass(frozen=True)
class SkillSet:
    """A set T of allowed relative placements.

    Attributes:
        name: ``paper``, ``general`` or a custom name.
        taus: the allowed encodings (canonical forms). For ``general`` it lists the Duplo placements for
            display; membership is geometric (:meth:`allows`).
        geometric: when True, any placement where the target interlocks with or abuts the reference is allowed.
        reach: a reference may also stand up to this many studs away in the same or the next layer, not touching
            the target (the ``reach`` set and derived sets, issue 17: the second pier of a bridge is placed relative
            to the first); a listed set still needs the placement's tau in ``taus``.
    """

    name: str
    taus: frozenset = field(default_factory=frozenset)
    geometric: bool = False
    reach: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "taus", frozenset(t.canonical() for t in self.taus))

    def allows(self, ref: Brick, tgt: Brick) -> bool:
        """True when placing ``tgt`` relative to ``ref`` is a skill in this set (and touches ``ref``, or lies
        within ``reach`` studs of it)."""
        if not (interlocked(ref, tgt) or side_contact(ref, tgt)):
            if not (self.reach > 0 and _gap_studs(ref, tgt) <= self.reach and abs(tgt.pos[2] - ref.pos[2]) <= 1):
                return False
        return self.geometric or Tau.between(ref, tgt).canonical() in self.taus

    def __contains__(self, tau: object) -> bool:
        return isinstance(tau, Tau) and tau.canonical() in self.taus

    @staticmethod
    def from_lists(name: str, rows: Iterable[Sequence[int]], reach: int = 0) -> "SkillSet":
        """Build from paper-form rows (``[dx, dy, dz, dtheta, ref_is_2x4, tgt_is_2x4]``)."""
        return SkillSet(name, frozenset(Tau.from_paper(r) for r in rows), reach=int(reach))

    def to_lists(self) -> list[list[int]]:
        """Paper-form rows, sorted."""
        return sorted(t.paper() for t in self.taus)


PAPER_TAUS: tuple[tuple[int, ...], ...] = (
    (0, 0, 1, 0, 0, 0),  # stack a 2x2 on top of a 2x2
    (1, 0, 1, 0, 0, 0),  # stack offset one stud along +x
    (2, 0, 0, 0, 0, 0),  # beside, same layer, two studs along +x
    (4, 0, 0, 0, 1, 0),  # a 2x2 beside a 2x4 reference
    (0, 0, 1, 0, 1, 0),  # a 2x2 on a 2x4 reference
    (0, 0, 1, 0, 0, 1),  # a 2x4 on a 2x2 reference
    (0, 0, 1, 0, 1, 1),  # a 2x4 on a 2x4 reference
)


@lru_cache(maxsize=1)
def _general_taus() -> frozenset:
    from brickcraft.bricks.library import get_brick_type

    types = [get_brick_type("duplo_2x2"), get_brick_type("duplo_2x4")]
    out = set()
    for rt in types:
        for rr in (0, 1):
            ref = Brick("r", rt, (0, 0, 0), rr)
            for tt in types:
                for tr in (0, 1):
                    for dz in (-1, 0, 1):
                        for dx in range(-4, 5):
                            for dy in range(-4, 5):
                                tgt = Brick("t", tt, (dx, dy, dz), tr)
                                if (dz and interlocked(ref, tgt)) or (dz == 0 and side_contact(ref, tgt)):
                                    out.add(Tau.between(ref, tgt))
    return frozenset(out)


def get_skill_set(name: str, rows: Iterable[Sequence[int]] | None = None, reach: int = 0) -> SkillSet:
    """``paper``, ``general``, ``reach`` (general plus references up to :data:`REACH_STUDS` away), or a custom set
    from paper-form ``rows``."""
    if rows is not None:
        return SkillSet.from_lists(name, rows, reach)
    if name == "paper":
        return SkillSet.from_lists("paper", PAPER_TAUS)
    if name == "general":
        return SkillSet("general", _general_taus(), geometric=True)
    if name == "reach":
        return SkillSet("reach", _general_taus(), geometric=True, reach=REACH_STUDS)
    raise KeyError(f"unknown skill set {name!r}; known: paper, general, reach (or give taus)")


#: how far (studs, footprint to footprint) the ``reach`` set's reference may stand from the target
REACH_STUDS = 6


def _gap_studs(a: Brick, b: Brick) -> int:
    """The larger of the x and y gaps between two footprints, in studs (0 when they touch or overlap)."""
    (ax0, ay0, _), (ax1, ay1, _) = a.box
    (bx0, by0, _), (bx1, by1, _) = b.box
    return max(max(bx0 - ax1, ax0 - bx1, 0), max(by0 - ay1, ay0 - by1, 0))
