"""Tier-4 products: parametric templates of walls, bridges, houses and cars, and their placement in the region.

Each template draws its parts in a local frame (x along the product's length); :func:`_place` turns, shifts
and colours them. Split from :mod:`brickcraft.reasoning.tiers`, which draws from :data:`_TEMPLATES`.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from brickcraft.reasoning.tier_rules import COLORS, MAX_LAYERS, REGION, _pick, _Part

TIER4_KINDS = ("wall", "bridge", "house", "car")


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


def _gap(x: int, y: int, r: int, keep_end: bool) -> _Part:
    """The 2x2 left of a pinwheel 2x4 at (x, y, r) when an opening takes the other half (``keep_end``: the
    half away from the min corner stays)."""
    k = 2 if keep_end else 0
    return _Part("duplo_2x2", x + (k if r == 0 else 0), y + (k if r == 1 else 0), 0, 0)


def _house(rng: np.random.Generator) -> list[tuple[_Part, _Role]]:
    """A 6x6 house: 1-3 pinwheel courses, each with an opening (a door in the front wall of course 0, a window
    in a random wall above), a flat or slab roof, maybe a ridge.

    Every course keeps an opening because a closed ring of four 2x4s cannot be built with a parallel gripper:
    each 2x4 of a pinwheel is blocked along one closing axis by each of its two neighbours, so the last brick
    of the ring has no grasp left (:func:`brickcraft.reasoning.buildable.check_buildable`). The generator's
    buildability rule rejects the draws whose openings still leave no order.
    """
    courses = int(rng.integers(1, 4))
    out: list[tuple[_Part, _Role]] = []
    for z in range(courses):
        # course 0's door is in the front wall (index 2); a window above goes in any wall
        gap = 2 if z == 0 else int(rng.integers(4))
        keep_end = bool(rng.random() < 0.5)
        for k, (x, y, r) in enumerate(_PINWHEEL[z % 2]):
            part = _gap(x, y, r, keep_end)._replace(z=z) if k == gap else _Part("duplo_2x4", x, y, z, r)
            out.append((part, "wall"))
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
        # a staggered chassis on the wheel pairs (a 2x4 and a 2x2 per side, long ends at opposite wheels; four
        # 2x4s in a block would leave the last one no grasp axis), a deck over its joints, then the cabin
        out += [(_Part("duplo_2x4", 0, 0, 1, 0), "body"), (_Part("duplo_2x2", 6, 0, 1, 0), "body"),
                (_Part("duplo_2x2", 0, 2, 1, 0), "body"), (_Part("duplo_2x4", 4, 2, 1, 0), "body")]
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
