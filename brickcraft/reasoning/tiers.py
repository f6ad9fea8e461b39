"""Benchmark tiers of Duplo designs, after the public WorkBenchMark Duplo benchmark.

Four tiers of growing difficulty, every design drawn from its own seed:

- tier 1: 2-brick stacks (one brick on another, aligned or offset);
- tier 2: 3-5-brick towers, one brick per layer, with offsets between layers;
- tier 3: 3D layouts of 3-12 bricks over 2-5 layers, with bricks beside each other along x and along y;
- tier 4: 6-14-brick "products" from parametric templates (:mod:`brickcraft.reasoning.tier_products`): walls
  (running bond, footings, windows), bridges (piers and decks resting on two supports), small houses (pinwheel
  courses with a door or window gap in each, roofs) and cars.

Every design uses Duplo 2x2 / 2x4 bricks in red, blue, green or yellow, rot 0 or 1, layers 0..4, inside the
12x12-stud region at (0, 0) (the design's baseplate), and passes :func:`design_problems`
(:mod:`brickcraft.reasoning.tier_rules`): no overlaps, every brick above layer 0 on at least one stud of a brick
in the layer below, one connected structure (stud interlocks and side contacts), every prefix of the bottom-up
build order (bricks sorted by layer, the order the file lists them in) stable under
:func:`brickcraft.reasoning.stability.analyze_stability`, and some build order the parallel gripper can carry out
(:func:`brickcraft.reasoning.buildable.check_buildable`: the gripper model's oracle, no skill set). The generator
never asks the planner: planning success is measured on these sets, so filtering by it would be circular.

``brickcraft generate --tier N --seed S --count K --out DIR`` (:func:`main`) writes one YAML file per design.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from brickcraft.bricks.io import save_design
from brickcraft.bricks.model import Brick, Structure
from brickcraft.reasoning.tier_products import _TEMPLATES, TIER4_KINDS, _place
from brickcraft.reasoning.tier_rules import (COLORS, MAX_LAYERS, REGION, ROTS, TIERS, TYPES, _footprint, _Part,
                                             _pick, _separation, build_order, design_problems)

__all__ = ["COLORS", "MAX_COUNT", "MAX_LAYERS", "REGION", "ROTS", "TIER4_KINDS", "TIERS", "TYPES", "build_order",
           "design_name", "design_problems", "design_rng", "generate_design", "generate_tier", "main",
           "write_tier_set"]

MAX_COUNT = 10_000  # designs per call: far more than a benchmark needs, small enough to refuse typos early
_ATTEMPTS = 2000  # draws per design before giving up (a few suffice in practice; see tests)


# ---------------------------------------------------------------------------------------------------- seeds
def design_rng(tier: int, seed: int, index: int) -> np.random.Generator:
    """The random stream of design ``index`` of (``tier``, ``seed``): its own, so designs do not depend on
    each other or on ``count``."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(tier), int(index)]))


def design_name(tier: int, seed: int, index: int) -> str:
    """``t{tier}_s{seed}_{index:03d}``, e.g. ``t3_s7_004``."""
    return f"t{tier}_s{seed}_{index:03d}"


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
    p = _Parser(prog="brickcraft generate", description="Generate a benchmark tier of valid, stable, buildable Duplo "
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
