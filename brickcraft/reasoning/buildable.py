"""Buildability with the gripper: does any build order exist that the parallel gripper can carry out?

The oracle of the planner's gripper model, independent of any skill set: a forward search over the sets of
placed bricks for an order in which every brick, when placed,

- stands on the baseplate (layer 0) or on a stud of a brick already placed (the design rules' support),
- can be held with at least one grasp axis whose fingers, hand and vertical swept volume hit no brick already
  placed (:func:`brickcraft.reasoning.criteria.operability_blockers`, the planner's own test), and
- leaves a statically stable structure (:func:`brickcraft.reasoning.stability.analyze_stability`).

No τ restriction and no camera: a design this check rejects cannot be planned with any skill set; one it
accepts may still fail the planner's connectivity (τ) or observability criteria.

Blocking is pairwise (a brick blocks an axis of another when it intersects one of that grasp's swept boxes), so
it is precomputed once as bitmasks, and a placed set in which some unplaced brick has every axis blocked is a
dead end at once (blockers only accumulate). Failed sets are memoised; designs of <= 14 bricks take
milliseconds (measured in docs/reasoning.md, "Buildability").
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from brickcraft.bricks.geometry import stud_contact
from brickcraft.bricks.model import Structure
from brickcraft.reasoning.config import PlannerConfig, brick_boxes_m
from brickcraft.reasoning.criteria import grasp_axes_of, operability_blockers
from brickcraft.reasoning.stability import analyze_stability

MAX_BRICKS = 24  # bitmask search: far above the tiers' 14, small enough that a typo'd design fails fast


@dataclass(frozen=True)
class Buildability:
    """The verdict of :func:`check_buildable`.

    Attributes:
        buildable: some build order passes every test.
        order: brick ids of one such order (empty when not buildable).
        axes: the closing axis used for each brick of ``order``.
        blocked: when not buildable, brick id -> why it could not be placed at the deepest dead ends reached
            (e.g. ``"fingers closing along y hit b4, along x hit b2 b3"``); ``"*"`` for the design.
        states: placed sets expanded.
        seconds: wall time of the search, s.
    """

    buildable: bool
    order: tuple[str, ...] = ()
    axes: tuple[str, ...] = ()
    blocked: dict[str, str] = field(default_factory=dict)
    states: int = 0
    seconds: float = 0.0

    def message(self) -> str:
        """One line: ``buildable`` or the blocked bricks and their reasons."""
        if self.buildable:
            return "buildable"
        return "no build order the gripper can carry out: " + "; ".join(
            f"{k} ({v})" for k, v in self.blocked.items())


class _Search:
    """Forward DFS over placed sets (bitmasks) with memoised failures and stability verdicts."""

    def __init__(self, structure: Structure, config: PlannerConfig) -> None:
        self.s = structure
        self.config = config
        bricks = structure.bricks
        n = len(bricks)
        self.n = n
        boxes = brick_boxes_m(structure)
        allidx = np.arange(n)
        # per brick, per grasp axis: the bitmask of bricks that block that grasp when present
        self.grasps: list[list[tuple[str, int]]] = []
        for b in range(n):
            row = []
            for a in grasp_axes_of(boxes, b, config):
                m = 0
                for c in operability_blockers(boxes, b, allidx, config, a):
                    m |= 1 << int(c)
                row.append((a, m))
            self.grasps.append(row)
        # per brick: bitmask of the bricks whose studs it may rest on (0 for layer 0: the baseplate holds it)
        self.below = [sum(1 << j for j, lo in enumerate(bricks) if stud_contact(lo, up)) for up in bricks]
        self.ground = [b.pos[2] == 0 for b in bricks]
        # try low layers first, design order within a layer: the usual build order succeeds at once
        self.order = sorted(range(n), key=lambda i: (bricks[i].pos[2], i))
        self.failed: set[int] = set()
        self.stable_memo: dict[int, bool] = {}
        self.dead_ends: list[tuple[int, dict[int, str]]] = []
        self.states = 0
        self.models = config.contact_models()

    def axis(self, b: int, placed: int) -> str | None:
        """The first grasp axis of ``b`` no placed brick blocks, or None."""
        for a, m in self.grasps[b]:
            if not m & placed:
                return a
        return None

    def why_blocked(self, b: int, placed: int) -> str:
        """``fingers closing along x hit b2, along y hit b4``: the placed bricks that block each axis of ``b``."""
        ids = self.s.bricks
        parts = [f"along {a} hit " + " ".join(ids[c].id for c in range(self.n) if (m & placed) >> c & 1)
                 for a, m in self.grasps[b]]
        return ("fingers closing " + ", ".join(parts)) if parts else "no grasp fits: wider than the opened gripper"

    def stable(self, mask: int) -> bool:
        """The stability LP's verdict on the bricks of ``mask`` (memoised)."""
        hit = self.stable_memo.get(mask)
        if hit is None:
            sub = Structure(tuple(self.s.bricks[i] for i in range(self.n) if mask >> i & 1), self.s.baseplate,
                            self.s.name)
            hit = analyze_stability(sub, self.models, verdict_only=True).stable
            self.stable_memo[mask] = hit
        return hit

    def dfs(self, placed: int, out: list[tuple[int, str]]) -> bool:
        """Extend ``placed`` to the whole design; on success ``out`` holds (brick, axis) in build order."""
        full = (1 << self.n) - 1
        if placed == full:
            return True
        if placed in self.failed:
            return False
        self.states += 1
        # a brick every grasp of which is already blocked can never be placed: blockers only accumulate
        stuck = {b: self.why_blocked(b, placed) for b in range(self.n)
                 if not placed >> b & 1 and self.axis(b, placed) is None}
        if stuck:
            self.dead_ends.append((placed, stuck))
            self.failed.add(placed)
            return False
        unstable: dict[int, str] = {}
        for b in self.order:
            if placed >> b & 1 or not (self.ground[b] or self.below[b] & placed):
                continue
            axis = self.axis(b, placed)
            nxt = placed | 1 << b
            if not self.stable(nxt):
                unstable[b] = "the structure is not stable once it is placed"
                continue
            out.append((b, axis or ""))
            if self.dfs(nxt, out):
                return True
            out.pop()
        if unstable:
            self.dead_ends.append((placed, unstable))
        self.failed.add(placed)
        return False


def check_buildable(structure: Structure, config: PlannerConfig | None = None) -> Buildability:
    """Search for a build order the gripper model can carry out (see the module docstring).

    Args:
        structure: the design (any brick order).
        config: the gripper and contact models (default :class:`PlannerConfig`: grasp-aware, the simulator's
            hand); its skill set and camera are not used.

    Raises:
        ValueError: more than :data:`MAX_BRICKS` bricks.
    """
    config = config or PlannerConfig()
    n = len(structure)
    if n > MAX_BRICKS:
        raise ValueError(f"{structure.name}: {n} bricks; the buildability search takes at most {MAX_BRICKS}")
    t0 = time.perf_counter()
    if n == 0:
        return Buildability(True, seconds=time.perf_counter() - t0)
    search = _Search(structure, config)
    out: list[tuple[int, str]] = []
    found = search.dfs(0, out)
    dt = time.perf_counter() - t0
    ids = structure.bricks
    if found:
        return Buildability(True, tuple(ids[b].id for b, _ in out), tuple(a for _, a in out), {}, search.states, dt)
    blocked: dict[str, str] = {}
    if search.dead_ends:
        # the deepest dead ends say most about the design: the bricks left over when nearly everything stands
        depth = max(bin(m).count("1") for m, _ in search.dead_ends)
        for m, why in search.dead_ends:
            if bin(m).count("1") == depth:
                for b, w in sorted(why.items()):
                    blocked.setdefault(ids[b].id, w)
    return Buildability(False, (), (), blocked or {"*": "no brick can be placed first"}, search.states, dt)
