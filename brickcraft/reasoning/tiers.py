"""Benchmark tiers of Duplo designs, after the public WorkBenchMark Duplo benchmark.

Four tiers of growing difficulty, every design drawn from its own seed:

- tier 1: 2-brick stacks (one brick on another, aligned or offset);
- tier 2: 3-5-brick towers, one brick per layer, with offsets between layers;
- tier 3: 3D layouts of 3-12 bricks over 2-5 layers, with bricks beside each other along x and along y;
- tier 4: 6-14-brick "products" from parametric templates: walls (running bond, footings, windows),
  bridges (piers and decks resting on two supports), small houses (pinwheel walls, doors, roofs) and cars.

Every design uses Duplo 2x2 / 2x4 bricks in red, blue, green or yellow, rot 0 or 1, layers 0..4, inside the
12x12-stud region at (0, 0) (the design's baseplate), and passes :func:`design_problems`: no overlaps, every
brick above layer 0 on at least one stud of a brick in the layer below, one connected structure (stud
interlocks and side contacts), and every prefix of the bottom-up build order (bricks sorted by layer, the
order the file lists them in) stable under :func:`brickcraft.reasoning.stability.analyze_stability`. The
generator never asks the planner: planning success is measured on these sets, so filtering by it would be
circular.

``brickcraft generate --tier N --seed S --count K --out DIR`` (:func:`main`) writes one YAML file per design.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, NamedTuple, Sequence

import numpy as np

from brickcraft.bricks.geometry import footprint_rect, overlapping_pairs, side_contact, stud_contact
from brickcraft.bricks.io import save_design
from brickcraft.bricks.model import Brick, Structure
from brickcraft.reasoning.stability import analyze_stability

REGION = 12  # studs along x and y; designs lie in [0, REGION) and the baseplate is this region
MAX_LAYERS = 5  # layers 0..4
COLORS = ("red", "blue", "green", "yellow")
TYPES = ("duplo_2x2", "duplo_2x4")
ROTS = (0, 1)  # yaw 0 or 90 degrees; 2 and 3 repeat these footprints
TIERS: dict[int, tuple[int, int]] = {1: (2, 2), 2: (3, 5), 3: (3, 12), 4: (6, 14)}  # brick count ranges
TIER4_KINDS = ("wall", "bridge", "house", "car")
MAX_COUNT = 10_000  # designs per call: far more than a benchmark needs, small enough to refuse typos early
_ATTEMPTS = 2000  # draws per design before giving up (a few suffice in practice; see tests)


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


# ---------------------------------------------------------------------------------------------------- seeds
def design_rng(tier: int, seed: int, index: int) -> np.random.Generator:
    """The random stream of design ``index`` of (``tier``, ``seed``): its own, so designs do not depend on
    each other or on ``count``."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(tier), int(index)]))


def design_name(tier: int, seed: int, index: int) -> str:
    """``t{tier}_s{seed}_{index:03d}``, e.g. ``t3_s7_004``."""
    return f"t{tier}_s{seed}_{index:03d}"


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


def design_problems(structure: Structure, tier: int | None = None, stability: bool = True) -> list[str]:
    """Every rule a tier design breaks (empty when it is valid and buildable).

    The stability LP runs only when every other rule holds (a floating or overlapping design has no
    meaningful equilibrium), and reports the first prefix that does not stand.

    Args:
        structure: the design, bricks in build order or not.
        tier: also check the tier's brick count and shape (stack, tower, 3D layout, product); None: skip.
        stability: solve the stability LP for the whole design and every prefix of :func:`build_order`.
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
    return out


# ---------------------------------------------------------------------------------------------------- drafts
@dataclass
class _Draft:
    """Bricks placed so far and the cells each layer occupies (cell -> part index)."""

    parts: list[_Part]
    occ: list[dict[tuple[int, int], int]]

    @staticmethod
    def empty() -> _Draft:
        return _Draft([], [{} for _ in range(MAX_LAYERS)])

    def add(self, p: _Part) -> None:
        for c in p.cells:
            self.occ[p.z][c] = len(self.parts)
        self.parts.append(p)

    def free(self, p: _Part) -> bool:
        x0, y0, x1, y1 = p.rect
        return x0 >= 0 and y0 >= 0 and x1 <= REGION and y1 <= REGION and not any(c in self.occ[p.z] for c in p.cells)

    def supports(self, p: _Part) -> tuple[int, set[int]]:
        """(studs, indices of the bricks) of layer z - 1 under ``p``."""
        below = self.occ[p.z - 1]
        hit = [below[c] for c in p.cells if c in below]
        return len(hit), set(hit)


def _shapes(rng: np.random.Generator, p_2x4: float = 0.5) -> list[tuple[str, int]]:
    """(type, rot) pairs in a random order, 2x4 first with probability ``p_2x4``."""
    t = ["duplo_2x4", "duplo_2x2"] if rng.random() < p_2x4 else ["duplo_2x2", "duplo_2x4"]
    rots = [0, 1] if rng.random() < 0.5 else [1, 0]
    # a 2x2 turned is the same footprint: one rot is enough
    return [(tt, r) for tt in t for r in (rots if tt == "duplo_2x4" else [0])]


def _first_brick(rng: np.random.Generator, colors: Callable[[], str], margin: int = 0) -> _Part:
    """A random brick on layer 0, ``margin`` studs from the region's edges where it fits."""
    t, r = _shapes(rng)[0]
    dx, dy = _footprint(t, r)
    m = margin if REGION - dx - 2 * margin >= 0 and REGION - dy - 2 * margin >= 0 else 0
    x = int(rng.integers(m, REGION - dx - m + 1))
    y = int(rng.integers(m, REGION - dy - m + 1))
    return _Part(t, x, y, 0, r, colors())


def _on_top(d: _Draft, z: int, t: str, r: int) -> list[tuple[_Part, int, set[int]]]:
    """Every free placement of (t, r) on layer ``z`` that stands on a stud of layer z - 1, with its stud count
    and supporting bricks."""
    dx, dy = _footprint(t, r)
    out = []
    for x in range(REGION - dx + 1):
        for y in range(REGION - dy + 1):
            p = _Part(t, x, y, z, r)
            if not d.free(p):
                continue
            n, sup = d.supports(p)
            if n:
                out.append((p, n, sup))
    return out


def _stack_next(d: _Draft, rng: np.random.Generator, z: int, colors: Callable[[], str]) -> _Part | None:
    """A brick on the one brick of layer z - 1: aligned (most studs engaged) or offset by a random amount."""
    for t, r in _shapes(rng):
        cands = _on_top(d, z, t, r)
        if not cands:
            continue
        if rng.random() < 0.4:  # aligned / centred: as many studs engaged as the shapes allow
            best = max(n for _, n, _ in cands)
            cands = [c for c in cands if c[1] == best]
        p = cands[int(rng.integers(len(cands)))][0]
        return p._replace(color=colors())
    return None


def _color_fn(rng: np.random.Generator) -> Callable[[], str]:
    """A colour scheme: one colour, two alternating at random, or any of the four."""
    k = int(rng.integers(1, 5))
    palette = [COLORS[i] for i in rng.permutation(len(COLORS))[:k]]
    return lambda: palette[int(rng.integers(len(palette)))]


# ---------------------------------------------------------------------------------------------------- tiers 1-3
def _tier12(rng: np.random.Generator, n: int) -> list[_Part] | None:
    """A stack / tower of ``n`` bricks, one per layer, each on the one below."""
    colors = _color_fn(rng)
    d = _Draft.empty()
    d.add(_first_brick(rng, colors, margin=2))
    for z in range(1, n):
        p = _stack_next(d, rng, z, colors)
        if p is None:
            return None
        d.add(p)
    return d.parts


def _layer_counts(rng: np.random.Generator, n: int) -> list[int]:
    """Bricks per layer for a 3D layout of ``n``: 2..5 layers, two or more on layer 0, fewer going up."""
    layers = int(rng.integers(2, min(MAX_LAYERS, n - 1) + 1))
    counts = [1] * layers
    counts[0] = 2
    weights = np.arange(layers, 0, -1, dtype=float)  # wider at the bottom, as built things are
    for _ in range(n - sum(counts)):
        counts[int(rng.choice(layers, p=weights / weights.sum()))] += 1
    return counts


def _near(d: _Draft, rng: np.random.Generator, colors: Callable[[], str]) -> _Part | None:
    """A layer-0 brick next to the layer-0 bricks: touching a side (most likely), a corner, or up to two studs
    away (a gap that a brick above may bridge)."""
    ground = [p.rect for p in d.parts if p.z == 0]
    cands: list[_Part] = []
    weights: list[float] = []
    for t, r in _shapes(rng):
        dx, dy = _footprint(t, r)
        for x in range(REGION - dx + 1):
            for y in range(REGION - dy + 1):
                p = _Part(t, x, y, 0, r)
                if not d.free(p):
                    continue
                best = 0.0
                for g in ground:
                    sx, sy = _separation(p.rect, g)
                    if max(sx, sy) > 2:
                        continue
                    side = (sx == 0 and sy < 0) or (sy == 0 and sx < 0)
                    best = max(best, 6.0 if side else 2.0 if sx <= 0 and sy <= 0 else 0.5)
                if best:
                    cands.append(p)
                    weights.append(best)
    if not cands:
        return None
    return _pick(rng, cands, weights)._replace(color=colors())


def _tier3(rng: np.random.Generator, n: int) -> list[_Part] | None:
    """A 3D layout of ``n`` bricks: a cluster on layer 0, then each layer on the one below, preferring bricks
    that bridge separate groups or rest on several bricks."""
    colors = _color_fn(rng)
    counts = _layer_counts(rng, n)
    d = _Draft.empty()
    d.add(_first_brick(rng, colors, margin=3))
    for _ in range(counts[0] - 1):
        p = _near(d, rng, colors)
        if p is None:
            return None
        d.add(p)
    for z in range(1, len(counts)):
        for _ in range(counts[z]):
            group = _group_labels(d.parts)
            cands, weights = [], []
            for t, r in _shapes(rng):
                for p, studs, sup in _on_top(d, z, t, r):
                    joins = len({group[i] for i in sup})
                    beside = any(q.z == z and _touch(p.rect, q.rect) for q in d.parts)
                    cands.append(p)
                    weights.append(1.0 + 2.0 * (len(sup) - 1) + 6.0 * (joins - 1) + 1.0 * beside + 0.1 * studs)
            if not cands:
                return None
            d.add(_pick(rng, cands, weights)._replace(color=colors()))
    return d.parts


def _touch(a: tuple[int, int, int, int], b: tuple[int, int, int, int]) -> bool:
    sx, sy = _separation(a, b)
    return (sx == 0 and sy < 0) or (sy == 0 and sx < 0)


def _group_labels(parts: Sequence[_Part]) -> list[int]:
    """Connected-group label per part (stud interlocks and side contacts), for bridging preferences."""
    label = list(range(len(parts)))
    changed = True
    while changed:  # tiny drafts: label propagation is simpler than union-find and fast enough
        changed = False
        for i, a in enumerate(parts):
            for j, b in enumerate(parts):
                if label[j] >= label[i] or abs(a.z - b.z) > 1:
                    continue
                sx, sy = _separation(a.rect, b.rect)
                linked = (a.z != b.z and sx < 0 and sy < 0) or (a.z == b.z and _touch(a.rect, b.rect))
                if linked:
                    label[i] = label[j]
                    changed = True
    return label


# ---------------------------------------------------------------------------------------------------- tier 4
# Templates in a local frame (x along the product's length); _place turns, shifts and colours them. Each
# returns (part, role) pairs: the role ("wall", "roof", ...) lets one part of a product share a colour.
_Role = str


def _running_bond(length: int, start_half: bool) -> list[tuple[str, int]]:
    """(type, x) of one course of a wall of ``length`` studs: 2x4s, staggered by a 2x2 on alternate courses."""
    out, x = [], 0
    if start_half:
        out.append(("duplo_2x2", 0))
        x = 2
    while x < length:
        t = "duplo_2x4" if length - x >= 4 else "duplo_2x2"
        out.append((t, x))
        x += 4 if t == "duplo_2x4" else 2
    return out


def _wall(rng: np.random.Generator) -> list[tuple[_Part, _Role]]:
    """A running-bond wall 6-12 studs long, 2-5 courses, maybe on a wider footing, maybe with a window."""
    length = int(_pick(rng, [6, 8, 10, 12]))
    courses = int(rng.integers(2, MAX_LAYERS + 1))
    footing = rng.random() < 0.4
    out: list[tuple[_Part, _Role]] = []
    y = 0
    z0 = 0
    if footing:
        # 2x4s across the wall: a base 4 studs deep under a wall 2 deep (a wider base)
        out += [(_Part("duplo_2x4", x, 0, 0, 1), "base") for x in range(0, length, 2)]
        y, z0 = 1, 1
    for z in range(z0, courses):
        out += [(_Part(t, x, y, z, 0), "wall") for t, x in _running_bond(length, (z - z0) % 2 == 1)]
    if courses - z0 >= 3 and rng.random() < 0.5:
        # a window: leave out one brick of a middle course; the course above spans it on two supports
        mids = [i for i, (p, role) in enumerate(out) if role == "wall" and z0 < p.z < courses - 1
                and 0 < p.x and p.rect[2] < length]
        if mids:
            out.pop(int(_pick(rng, mids)))
    return out


def _bridge(rng: np.random.Generator) -> list[tuple[_Part, _Role]]:
    """Piers 1-3 layers high, 4 studs apart, with 2x4 decks resting on two piers; 2 or 4 studs wide."""
    spans = int(rng.integers(1, 3))
    height = int(rng.integers(1, 4))
    wide = rng.random() < 0.5
    wide_base = not wide and rng.random() < 0.5
    out: list[tuple[_Part, _Role]] = []
    rows = [0, 2] if wide else [1 if wide_base else 0]
    for k in range(spans + 1):
        x = 4 * k
        for z in range(height):
            if wide:
                out.append((_Part("duplo_2x4", x, 0, z, 1), "pier"))
            elif wide_base and z == 0:
                out.append((_Part("duplo_2x4", x, 0, 0, 1), "pier"))  # a foot 4 studs deep under the pier
            else:
                out.append((_Part("duplo_2x2", x, rows[0], z, 0), "pier"))
    for k in range(spans):
        out += [(_Part("duplo_2x4", 1 + 4 * k, y, height, 0), "deck") for y in rows]
    top = _pick(rng, ["none", "rail", "posts"])
    if top == "rail" and height + 1 < MAX_LAYERS:
        if wide:  # 2x4s across the deck rows tie them together
            out += [(_Part("duplo_2x4", 2 + 4 * k, 0, height + 1, 1), "top") for k in range(spans)]
        elif spans == 2:  # one 2x4 over the joint of the two decks
            out.append((_Part("duplo_2x4", 3, rows[0], height + 1, 0), "top"))
    elif top == "posts" and height + 1 < MAX_LAYERS:
        out += [(_Part("duplo_2x2", 1 + 4 * k, y, height + 1, 0), "top") for k in range(spans) for y in rows]
    return out


# The two pinwheel courses of a 6x6 ring of 2x4s (an inner 2x2 hole); alternating them bonds the corners.
_PINWHEEL = (((0, 0, 0), (4, 0, 1), (2, 4, 0), (0, 2, 1)), ((0, 0, 1), (0, 4, 0), (4, 2, 1), (2, 0, 0)))


def _house(rng: np.random.Generator) -> list[tuple[_Part, _Role]]:
    """A 6x6 house: 1-3 courses of pinwheel walls, maybe a door, a flat or slab roof, maybe a ridge."""
    courses = int(rng.integers(1, 4))
    out: list[tuple[_Part, _Role]] = []
    for z in range(courses):
        out += [(_Part("duplo_2x4", x, y, z, r), "wall") for x, y, r in _PINWHEEL[z % 2]]
    if courses >= 2 and rng.random() < 0.5:
        # a door: the front 2x4 of course 0 becomes a 2x2, leaving a 2-stud opening under course 1
        out[2] = (_Part("duplo_2x2", 4, 4, 0, 0), "wall")
    roof = _pick(rng, ["flat", "slab"])
    if roof == "flat":  # two 2x4s over the hole, each on six ring studs
        out += [(_Part("duplo_2x4", 1, y, courses, 0), "roof") for y in (1, 3)]
        ridge = _Part("duplo_2x2", 2, 2, courses + 1, 0)
    else:  # three 2x4s across, the middle one spanning the hole on two supports
        out += [(_Part("duplo_2x4", x, 1, courses, 1), "roof") for x in (0, 2, 4)]
        ridge = _Part("duplo_2x4", 1, 2, courses + 1, 0)
    if courses + 1 < MAX_LAYERS and rng.random() < 0.6:
        out.append((ridge, "ridge"))
    return out


def _car(rng: np.random.Generator) -> list[tuple[_Part, _Role]]:
    """A car 4 studs wide: wheels (2x2s or 2x4 axles), a chassis on the wheels, a cabin, maybe a roof."""
    long = rng.random() < 0.5
    rear = 6 if long else 4
    axles = rng.random() < 0.5
    out: list[tuple[_Part, _Role]] = []
    for x in (0, rear):
        if axles:
            out.append((_Part("duplo_2x4", x, 0, 0, 1), "wheel"))
        else:
            out += [(_Part("duplo_2x2", x, y, 0, 0), "wheel") for y in (0, 2)]
    if long:
        # chassis halves over each wheel pair, a deck over their joint (resting on both), then the cabin
        out += [(_Part("duplo_2x4", x, y, 1, 0), "body") for x in (0, 4) for y in (0, 2)]
        out += [(_Part("duplo_2x4", 2, y, 2, 0), "body") for y in (0, 2)]
        cabin_z, cabin_x = 3, int(_pick(rng, [2, 3, 4]))
    else:
        out += [(_Part("duplo_2x4", 1, y, 1, 0), "body") for y in (0, 2)]  # each on the front and rear wheels
        cabin_z, cabin_x = 2, int(_pick(rng, [1, 2, 3]))
        if rng.random() < 0.5:  # a bonnet beside the cabin
            hx = 3 if cabin_x == 1 else 1
            if abs(hx - cabin_x) >= 2:
                out += [(_Part("duplo_2x2", hx, y, 2, 0), "hood") for y in (0, 2)]
    out.append((_Part("duplo_2x4", cabin_x, 0, cabin_z, 1), "cabin"))
    if cabin_z + 1 < MAX_LAYERS and rng.random() < 0.6:
        roof = _pick(rng, [_Part("duplo_2x2", cabin_x, 1, cabin_z + 1, 0), _Part("duplo_2x4", cabin_x, 0, cabin_z + 1, 1)])
        out.append((roof, "roof"))
    return out


_TEMPLATES: dict[str, Callable[[np.random.Generator], list[tuple[_Part, _Role]]]] = {
    "wall": _wall, "bridge": _bridge, "house": _house, "car": _car}


def _place(rng: np.random.Generator, parts: list[tuple[_Part, _Role]]) -> list[_Part] | None:
    """Turn a template a quarter (transpose) at random, shift it to a random spot of the region and colour it
    by role (each role one colour, or every brick its own): None when it does not fit the region."""
    if rng.random() < 0.5:
        # swapping x and y maps each footprint onto the other rot of the same type (2x2 stays rot 0)
        parts = [(p._replace(x=p.y, y=p.x, rot=(1 - p.rot) if p.type == "duplo_2x4" else 0), role)
                 for p, role in parts]
    rects = [p.rect for p, _ in parts]
    x0, y0 = min(r[0] for r in rects), min(r[1] for r in rects)
    w, h = max(r[2] for r in rects) - x0, max(r[3] for r in rects) - y0
    if w > REGION or h > REGION:
        return None
    sx = int(rng.integers(0, REGION - w + 1)) - x0
    sy = int(rng.integers(0, REGION - h + 1)) - y0
    per_brick = rng.random() < 0.25
    roles = sorted({role for _, role in parts})
    role_color = {role: _pick(rng, COLORS) for role in roles}
    return [p._replace(x=p.x + sx, y=p.y + sy, color=_pick(rng, COLORS) if per_brick else role_color[role])
            for p, role in parts]


# ---------------------------------------------------------------------------------------------------- api
def _structure(parts: Sequence[_Part], name: str) -> Structure:
    """The Structure of ``parts`` in build order (by layer), ids b1, b2, ..."""
    ordered = sorted(parts, key=lambda p: p.z)
    bricks = tuple(Brick.make(f"b{i + 1}", p.type, (p.x, p.y, p.z), p.rot, p.color) for i, p in enumerate(ordered))
    return Structure(bricks, (REGION, REGION), name)


def _check_tier(tier: int) -> None:
    if tier not in TIERS:
        raise ValueError(f"tier must be one of {sorted(TIERS)}, got {tier!r}")


def _at_origin(s: Structure) -> Structure:
    """The design moved so that its footprint starts at stud (0, 0), like the other designs (the trials place it on
    the baseplate; measured: a design far from the origin sits off the nominal camera's centre and its situated
    manual does not ground)."""
    dx = min(b.pos[0] for b in s.bricks)
    dy = min(b.pos[1] for b in s.bricks)
    if dx == 0 and dy == 0:
        return s
    return replace(s, bricks=tuple(b.moved((b.pos[0] - dx, b.pos[1] - dy, b.pos[2])) for b in s.bricks))


def generate_design(tier: int, seed: int, index: int) -> Structure:
    """Design ``index`` of (``tier``, ``seed``), drawn from its own seed (:func:`design_rng`).

    Draws are repeated (from the same stream, so reproducibly) until one passes :func:`design_problems`.
    Tier 4 cycles through :data:`TIER4_KINDS` by index so that every product kind appears in a set.

    Raises:
        ValueError: an unknown tier.
        RuntimeError: no valid draw in the attempt budget (not seen in practice).
    """
    _check_tier(tier)
    rng = design_rng(tier, seed, index)
    name = design_name(tier, seed, index)
    lo, hi = TIERS[tier]
    # the size is drawn once, not per attempt, so that hard sizes are not silently traded for easy ones
    n = int(rng.integers(lo, hi + 1))
    kind = TIER4_KINDS[index % len(TIER4_KINDS)]
    for _ in range(_ATTEMPTS):
        if tier in (1, 2):
            parts = _tier12(rng, n)
        elif tier == 3:
            parts = _tier3(rng, n)
        else:
            parts = _place(rng, _TEMPLATES[kind](rng))
        if not parts:
            continue
        s = _structure(parts, name)
        if not design_problems(s, tier):
            return _at_origin(s)
    raise RuntimeError(f"{name}: no valid tier {tier} design in {_ATTEMPTS} draws")


def generate_tier(tier: int, seed: int, count: int) -> list[Structure]:
    """``count`` designs of ``tier``, named ``t{tier}_s{seed}_{i:03d}``; the same arguments give the same
    designs, and design i does not depend on ``count``.

    Raises:
        ValueError: tier not 1..4, count < 1 or above :data:`MAX_COUNT`, seed < 0.
    """
    _check_tier(tier)
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= MAX_COUNT:
        raise ValueError(f"count must be an integer in 1..{MAX_COUNT}, got {count!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return [generate_design(tier, seed, i) for i in range(count)]


def write_tier_set(out_dir: str | Path, tier: int, seed: int, count: int) -> list[Path]:
    """Generate a tier set and write one ``<name>.yaml`` per design into ``out_dir`` (created if needed),
    each through :func:`brickcraft.bricks.io.save_design` (atomic, checked to load back unchanged)."""
    designs = generate_tier(tier, seed, count)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [save_design(s, out / f"{s.name}.yaml") for s in designs]


class _BadArgs(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one clear line and a return code, not argparse's exit
        raise _BadArgs(message)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="brickcraft generate", description="Generate a benchmark tier of valid, stable Duplo "
                "designs (tier 1: 2-brick stacks, 2: 3-5-brick towers, 3: 3D layouts of 3-12 bricks, "
                "4: 6-14-brick products) as YAML files.", epilog="Exit codes: 0 ok, 2 bad arguments, "
                "1 generation or writing failed.")
    p.add_argument("--tier", type=int, required=True, help="1..4")
    p.add_argument("--seed", type=int, default=0, help="base seed, >= 0 (default 0)")
    p.add_argument("--count", type=int, default=25, help=f"designs to write, 1..{MAX_COUNT} (default 25)")
    p.add_argument("--out", required=True, help="folder for the design files (created if missing)")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``brickcraft generate --tier N --seed S --count K --out DIR``; returns the exit code."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = _parser().parse_args(argv)
        if args.tier not in TIERS:
            raise _BadArgs(f"--tier must be 1, 2, 3 or 4, got {args.tier}")
        if not 1 <= args.count <= MAX_COUNT:
            raise _BadArgs(f"--count must be in 1..{MAX_COUNT}, got {args.count}")
        if args.seed < 0:
            raise _BadArgs(f"--seed must be >= 0, got {args.seed}")
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise _BadArgs(f"--out {out} exists and is not a folder")
    except _BadArgs as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except SystemExit as exc:  # --help
        return int(exc.code or 0)
    t0 = time.perf_counter()
    try:
        paths = write_tier_set(out, args.tier, args.seed, args.count)
    except (OSError, RuntimeError) as exc:
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {len(paths)} tier {args.tier} designs (seed {args.seed}) to {out} "
          f"in {time.perf_counter() - t0:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
