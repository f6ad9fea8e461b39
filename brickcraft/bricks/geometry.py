"""Grid relations between bricks: stud contacts, side contacts, connectivity to the baseplate.

All quantities are in grid units: studs along x / y, layers along z.
"""

from __future__ import annotations

from typing import Iterable, Sequence

from brickcraft.bricks.model import Brick


def footprint_rect(b: Brick) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) of the brick's footprint in studs, max exclusive."""
    x, y, _ = b.pos
    dx, dy = b.footprint
    return x, y, x + dx, y + dy


def overlap_rect(a: Brick, b: Brick) -> tuple[int, int, int, int] | None:
    """Intersection of two footprints (x0, y0, x1, y1), or None when they share no stud cell."""
    ax0, ay0, ax1, ay1 = footprint_rect(a)
    bx0, by0, bx1, by1 = footprint_rect(b)
    x0, y0, x1, y1 = max(ax0, bx0), max(ay0, by0), min(ax1, bx1), min(ay1, by1)
    if x0 >= x1 or y0 >= y1:
        return None
    return x0, y0, x1, y1


def same_family(a: Brick, b: Brick) -> bool:
    """Bricks of different families (Duplo / system) never interlock."""
    return a.type.family == b.type.family


def stud_contact(lower: Brick, upper: Brick) -> tuple[int, int, int, int] | None:
    """Stud cells by which ``upper`` sits on ``lower`` (one layer apart, overlapping), or None."""
    if upper.pos[2] != lower.pos[2] + 1 or not same_family(lower, upper):
        return None
    return overlap_rect(lower, upper)


def side_contact(a: Brick, b: Brick) -> bool:
    """True when two bricks in the same layer touch along a side of positive length."""
    if a.pos[2] != b.pos[2]:
        return False
    ax0, ay0, ax1, ay1 = footprint_rect(a)
    bx0, by0, bx1, by1 = footprint_rect(b)
    if (ax1 == bx0 or bx1 == ax0) and min(ay1, by1) > max(ay0, by0):
        return True
    return (ay1 == by0 or by1 == ay0) and min(ax1, bx1) > max(ax0, bx0)


def interlocked(a: Brick, b: Brick) -> bool:
    """True when one brick's studs hold the other (either is on top)."""
    return stud_contact(a, b) is not None or stud_contact(b, a) is not None


def overlapping_pairs(bricks: Sequence[Brick]) -> list[tuple[str, str]]:
    """Pairs of brick ids that occupy a common grid cell."""
    owner: dict[tuple[int, int, int], str] = {}
    pairs: list[tuple[str, str]] = []
    seen: set[tuple[str, str]] = set()
    for b in bricks:
        for c in b.cells:
            other = owner.get(c)
            if other is None:
                owner[c] = b.id
            elif (other, b.id) not in seen:
                seen.add((other, b.id))
                pairs.append((other, b.id))
    return pairs


def grounded_ids(bricks: Iterable[Brick]) -> set[str]:
    """Ids of bricks connected to the baseplate (layer 0) through stud contacts."""
    bricks = list(bricks)
    # index every occupied cell so that a brick finds the bricks above and below it through its own cells:
    # linear in the number of cells, where comparing each brick with its whole neighbouring layer was quadratic
    owners: dict[tuple[int, int, int], list[Brick]] = {}
    for b in bricks:
        for c in b.cells:
            owners.setdefault(c, []).append(b)
    frontier = [b for b in bricks if b.pos[2] == 0]
    reached = {b.id for b in frontier}
    while frontier:
        nxt: list[Brick] = []
        for b in frontier:
            for x, y, z in b.cells:
                for dz in (-1, 1):
                    for o in owners.get((x, y, z + dz), ()):
                        if o.id not in reached and same_family(b, o):
                            reached.add(o.id)
                            nxt.append(o)
        frontier = nxt
    return reached


def brick_center_m(b: Brick) -> tuple[float, float, float]:
    """World position (m) of the brick body's centre: grid cell (x, y, z) has its min corner at
    (x * pitch, y * pitch, z * height) from the baseplate's min corner; +z up."""
    x, y, z = b.pos
    dx, dy = b.footprint
    p, h = b.type.pitch_m, b.type.height_m
    return ((x + dx / 2) * p, (y + dy / 2) * p, (z + 0.5) * h)


def brick_yaw_rad(b: Brick) -> float:
    """Yaw about +z in radians (rot quarter turns; the length lies along x at 0)."""
    import math

    return b.rot * math.pi / 2
