"""The rules and vocabulary of benchmark tier designs: region, colours, types, brick-count ranges, the draft
brick :class:`_Part`, and :func:`design_problems`, the validity check every generated design passes.

Split from :mod:`brickcraft.reasoning.tiers` (the generator) so that the rules can be read and tested on their
own; the generator re-exports the public names.
"""

from __future__ import annotations

from typing import NamedTuple, Sequence

import numpy as np

from brickcraft.bricks.geometry import footprint_rect, overlapping_pairs, side_contact, stud_contact
from brickcraft.bricks.model import Brick, Structure
from brickcraft.reasoning.buildable import check_buildable
from brickcraft.reasoning.stability import analyze_stability

REGION = 12  # studs along x and y; designs lie in [0, REGION) and the baseplate is this region
MAX_LAYERS = 5  # layers 0..4
COLORS = ("red", "blue", "green", "yellow")
TYPES = ("duplo_2x2", "duplo_2x4")
ROTS = (0, 1)  # yaw 0 or 90 degrees; 2 and 3 repeat these footprints
TIERS: dict[int, tuple[int, int]] = {1: (2, 2), 2: (3, 5), 3: (3, 12), 4: (6, 14)}  # brick count ranges


class _Part(NamedTuple):
    """A brick while a design is drawn: type name, min-corner cell, layer, rot, colour."""

    type: str
    x: int
    y: int
    z: int
    rot: int
    color: str = ""

    @property
    def rect(self) -> tuple[int, int, int, int]:
        """(x0, y0, x1, y1) footprint in studs, max exclusive."""
        dx, dy = _footprint(self.type, self.rot)
        return self.x, self.y, self.x + dx, self.y + dy

    @property
    def cells(self) -> list[tuple[int, int]]:
        x0, y0, x1, y1 = self.rect
        return [(x, y) for x in range(x0, x1) for y in range(y0, y1)]


def _footprint(type_name: str, rot: int) -> tuple[int, int]:
    """(dx, dy) in studs: a 2x4 is 4 long along x at rot 0."""
    length = 4 if type_name == "duplo_2x4" else 2
    return (2, length) if rot % 2 else (length, 2)


def _separation(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> tuple[int, int]:
    """Signed gaps (sx, sy) between two rects: < 0 overlapping ranges, 0 touching, > 0 a gap of that many studs."""
    return max(b[0] - a[2], a[0] - b[2]), max(b[1] - a[3], a[1] - b[3])


def _pick(rng: np.random.Generator, items: Sequence, weights: Sequence[float] | None = None):
    """One item, uniformly or by weight (index drawn by the generator, so it is reproducible)."""
    if weights is None:
        return items[int(rng.integers(len(items)))]
    w = np.asarray(weights, dtype=float)
    return items[int(rng.choice(len(items), p=w / w.sum()))]



# ---------------------------------------------------------------------------------------------------- checks
def build_order(structure: Structure) -> list[Brick]:
    """Bottom-up build order: bricks sorted by layer, design order kept within a layer."""
    return sorted(structure.bricks, key=lambda b: b.pos[2])


def _components(bricks: Sequence[Brick]) -> int:
    """Number of connected groups under stud interlocks and side contacts."""
    parent = list(range(len(bricks)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, a in enumerate(bricks):
        for j in range(i + 1, len(bricks)):
            b = bricks[j]
            if abs(a.pos[2] - b.pos[2]) <= 1 and (stud_contact(a, b) or stud_contact(b, a) or side_contact(a, b)):
                parent[find(i)] = find(j)
    return len({find(i) for i in range(len(bricks))})


def _beside(bricks: Sequence[Brick], axis: int) -> bool:
    """True when some layer holds two bricks whose footprints are disjoint along ``axis`` (0 = x, 1 = y)."""
    for i, a in enumerate(bricks):
        ra = footprint_rect(a)
        for b in bricks[i + 1:]:
            if a.pos[2] == b.pos[2] and _separation(ra, footprint_rect(b))[axis] >= 0:
                return True
    return False


def design_problems(structure: Structure, tier: int | None = None, stability: bool = True,
                    buildable: bool = True) -> list[str]:
    """Every rule a tier design breaks (empty when it is valid and buildable).

    The stability LP runs only when every other rule holds (a floating or overlapping design has no
    meaningful equilibrium), and reports the first prefix that does not stand; the buildability search only
    when the design is also stable.

    Args:
        structure: the design, bricks in build order or not.
        tier: also check the tier's brick count and shape (stack, tower, 3D layout, product); None: skip.
        stability: solve the stability LP for the whole design and every prefix of :func:`build_order`.
        buildable: require some build order the parallel gripper can carry out
            (:func:`brickcraft.reasoning.buildable.check_buildable`, the planner's gripper model with every grasp
            axis, no skill set); the problem names the bricks left blocked on every axis.
    """
    bricks = list(structure.bricks)
    out: list[str] = []
    if tier is not None:
        lo, hi = TIERS[tier]
        if not lo <= len(bricks) <= hi:
            out.append(f"{len(bricks)} bricks, tier {tier} takes {lo}..{hi}")
    if not bricks:
        return out + ["no bricks"]
    for b in bricks:
        x0, y0, x1, y1 = footprint_rect(b)
        if b.type.name not in TYPES:
            out.append(f"{b.id}: type {b.type.name} is not one of {TYPES}")
        if b.color not in COLORS:
            out.append(f"{b.id}: colour {b.color!r} is not one of {COLORS}")
        if b.rot not in ROTS:
            out.append(f"{b.id}: rot {b.rot} is not 0 or 1")
        if not 0 <= b.pos[2] < MAX_LAYERS:
            out.append(f"{b.id}: layer {b.pos[2]} outside 0..{MAX_LAYERS - 1}")
        if x0 < 0 or y0 < 0 or x1 > REGION or y1 > REGION:
            out.append(f"{b.id}: outside the {REGION}x{REGION} region")
    out += [f"{a} and {b} overlap" for a, b in overlapping_pairs(bricks)]
    for b in bricks:
        if b.pos[2] > 0 and not any(stud_contact(lo_b, b) for lo_b in bricks):
            out.append(f"{b.id}: no stud of a brick below it")
    if _components(bricks) != 1:
        out.append("not one connected structure")
    layers = sorted({b.pos[2] for b in bricks})
    if tier in (1, 2) and layers != list(range(len(bricks))):
        out.append("not a stack: one brick per layer from layer 0 up")
    if tier == 3:
        if len(layers) < 2:
            out.append("a 3D layout needs at least two layers")
        if not (_beside(bricks, 0) and _beside(bricks, 1)):
            out.append("a 3D layout needs bricks beside each other along x and along y in a layer")
    if tier == 4:
        if len(layers) < 2:
            out.append("a product needs at least two layers")
        if not any(sum(1 for lo_b in bricks if stud_contact(lo_b, b)) >= 2 for b in bricks):
            out.append("a product needs a brick resting on two supports")
    if stability and not out:
        order = build_order(structure)
        for k in range(1, len(order) + 1):
            sub = Structure(tuple(order[:k]), structure.baseplate, structure.name)
            # the verdict-only LP gives the same verdict as the min-max one, faster
            if not analyze_stability(sub, verdict_only=True).stable:
                what = "the design" if k == len(order) else f"the build prefix of {k} bricks (up to {order[k - 1].id})"
                out.append(f"{what} is not stable")
                break
    if buildable and stability and not out:
        verdict = check_buildable(structure)
        if not verdict.buildable:
            out.append("not buildable with the gripper in any order: " + "; ".join(
                f"{k} ({v})" for k, v in verdict.blocked.items()))
    return out
