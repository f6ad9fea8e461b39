"""Assembly by disassembly: DFS over sub-states (bitmasks), removing one valid brick at a time.

Removal of brick b from state S is valid when (each criterion can be switched off in PlannerConfig):
connectivity (some b_ref in S - b with rel(b, b_ref) in T), operability (b's vertical swept volume plus the
fingers hits nothing else in S), observability (b visible in S and b_ref visible in S - b, each at least
``visible_fraction``), stability (S - b is statically stable). The last brick is placed by hand. The
removal sequence reversed is the plan.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from brickcraft.bricks.model import Structure
from brickcraft.reasoning.config import PlannerConfig, brick_boxes_m, camera_world
from brickcraft.reasoning.criteria import (grasp_axes_of, grasp_choice, nearest_tau, operability_blockers,
                                          reference_candidates, visible_fraction)
from brickcraft.reasoning.plan import AssemblyPlan
from brickcraft.reasoning.stability import analyze_stability


class PlanningError(Exception):
    """No assembly plan exists (or the search budget ran out).

    Attributes:
        explanation: brick id -> ``"<criterion>: <detail>"`` for each brick that could never be removed
            (key ``"*"`` for a problem of the whole design).
    """

    def __init__(self, message: str, explanation: dict[str, str]) -> None:
        self.explanation = dict(explanation)
        lines = [message] + [f"  {k}: {v}" for k, v in self.explanation.items()]
        super().__init__("\n".join(lines))


@dataclass
class _Search:
    structure: Structure
    config: PlannerConfig
    boxes: np.ndarray
    eye: np.ndarray
    refs: list[list[int]]
    order: list[int]
    skills: Any = None
    edge_src: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    edge_dst: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    deadline: float = float("inf")
    failed: set[int] = field(default_factory=set)
    stable_memo: dict[int, tuple[bool, float]] = field(default_factory=dict)
    blocked: dict[int, str] = field(default_factory=dict)
    ever_removed: set[int] = field(default_factory=set)
    expanded: int = 0
    last_axis: str | None = None  # the grasp axis of the last valid removal (the step's closing axis)

    def members(self, mask: int) -> np.ndarray:
        return np.array([i for i in range(len(self.boxes)) if mask >> i & 1], dtype=int)

    def stable(self, mask: int) -> tuple[bool, float]:
        hit = self.stable_memo.get(mask)
        if hit is None:
            sub = Structure(tuple(self.structure.bricks[i] for i in self.members(mask)),
                            self.structure.baseplate, self.structure.name)
            models = self.config.contact_models()
            r = analyze_stability(sub, models, verdict_only=True)
            # the utilization only matters for explanations; solve the min-max LP just then
            u = 1.0 if r.stable else analyze_stability(sub, models).max_utilization
            hit = (r.stable, u)
            self.stable_memo[mask] = hit
        return hit

    def removal(self, mask: int, b: int) -> tuple[int | None, str | None]:
        """(reference index, None) when removing b from mask is valid, else (None, reason)."""
        cfg, bricks = self.config, self.structure.bricks
        rest = mask & ~(1 << b)
        refs = [r for r in self.refs[b] if rest >> r & 1]
        if cfg.connectivity and not refs:
            present = [bricks[i].id for i in self.members(rest)]
            return None, f"connectivity: no reference with tau in T; nearest tau " \
                         f"{nearest_tau(self.structure, bricks[b].id, self.skills, present)}"
        if not cfg.connectivity:
            refs = refs or [None]  # type: ignore[list-item]
        members = self.members(mask)
        axis = None
        if cfg.operability:
            axis, blocked = grasp_choice(self.boxes, b, members, cfg)
            if axis is None:
                return None, "operability: " + ("; ".join(
                    f"fingers closing along {a} hit {', '.join(bricks[k].id for k in blk)}" for a, blk in blocked)
                    or "no grasp fits: the brick is wider than the opened gripper along both axes")
        self.last_axis = axis
        if cfg.observability:
            frac = visible_fraction(self.boxes, b, members, self.eye, cfg.ray_grid)
            if frac < cfg.visible_fraction:
                return None, f"observability: visible fraction {frac:.2f} < {cfg.visible_fraction:.2f}"
        chosen = refs[0]
        if cfg.observability and refs[0] is not None:
            rest_members = self.members(rest)
            chosen = None
            best = 0.0
            for r in refs:
                fr = visible_fraction(self.boxes, r, rest_members, self.eye, cfg.ray_grid)
                if fr >= cfg.visible_fraction:
                    chosen = r
                    break
                best = max(best, fr)
            if chosen is None:
                return None, f"observability: no visible reference (best visible fraction {best:.2f})"
        if cfg.stability:
            ok, u = self.stable(rest)
            if not ok:
                return None, f"stability: the rest collapses without it (max utilization {u:.2f})"
        return (chosen if chosen is not None else -1), None

    def _may_finish(self, mask: int) -> bool:
        """Prune with a necessary condition: in the reference graph (edge r -> b when b may be placed relative
        to r) restricted to the state, one brick on the baseplate must reach every other. That holds iff the
        graph has a single source strongly connected component and it contains a layer-0 brick."""
        import scipy.sparse as sp  # lazily: importing the planner must not load scipy (see lp_solve)
        from scipy.sparse.csgraph import connected_components

        inside = np.array([(mask >> i) & 1 for i in range(len(self.boxes))], dtype=bool)
        keep = inside[self.edge_src] & inside[self.edge_dst]
        idx = np.nonzero(inside)[0]
        pos = np.full(len(inside), -1)
        pos[idx] = np.arange(idx.size)
        m = idx.size
        g = sp.coo_matrix((np.ones(keep.sum()), (pos[self.edge_src[keep]], pos[self.edge_dst[keep]])), shape=(m, m))
        ncomp, label = connected_components(g, directed=True, connection="strong")
        has_in = np.zeros(ncomp, dtype=bool)
        src_l, dst_l = label[pos[self.edge_src[keep]]], label[pos[self.edge_dst[keep]]]
        has_in[dst_l[src_l != dst_l]] = True
        sources = np.nonzero(~has_in)[0]
        ground = np.array([self.structure.bricks[i].pos[2] == 0 for i in idx])
        if len(sources) == 1 and ground[label == sources[0]].any():
            return True
        # explain: bricks of the source components that cannot be the root's
        # keep the likely root group: on the baseplate, largest, then earliest in the design
        ranked = [(bool(ground[label == c].any()), int((label == c).sum()), -int(idx[label == c].min()), int(c))
                  for c in sources]
        best = max(ranked)
        keep_c = best[3] if best[0] else -1
        for c in sources:
            if c == keep_c:
                continue
            members = [int(idx[k]) for k in np.nonzero(label == c)[0]]
            outside = [self.structure.bricks[i].id for i in idx if i not in members]
            for b in members:
                if b in self.blocked:
                    continue
                bid = self.structure.bricks[b].id
                near = nearest_tau(self.structure, bid, self.skills, outside)
                if len(members) == 1:
                    self.blocked[b] = f"connectivity: no reference with tau in T; nearest tau {near}"
                else:
                    group = ", ".join(self.structure.bricks[i].id for i in members)
                    self.blocked[b] = (f"connectivity: its group ({group}) is reached by no other brick with a "
                                       f"tau in T; nearest tau {near}")
        return False

    def dfs(self, mask: int, out: list[tuple[int, int]]) -> bool:
        if mask & (mask - 1) == 0:  # one brick left: a person places it, so it must stand on the baseplate
            last = mask.bit_length() - 1
            if self.structure.bricks[last].pos[2] == 0:
                return True
            self.blocked.setdefault(last, "hand placement: the first brick must stand on the baseplate")
            return False
        if mask in self.failed:
            return False
        if self.config.connectivity and not self._may_finish(mask):
            self.failed.add(mask)
            return False
        self.expanded += 1
        if self.expanded > self.config.max_states or time.perf_counter() > self.deadline:
            raise _Budget()
        for b in self.order:
            if not mask >> b & 1:
                continue
            ref, why = self.removal(mask, b)
            if why is not None:
                self.blocked.setdefault(b, why)
                continue
            self.ever_removed.add(b)
            out.append((b, ref, self.last_axis))  # type: ignore[arg-type]
            if self.dfs(mask & ~(1 << b), out):
                return True
            out.pop()
        self.failed.add(mask)
        return False


class _Budget(Exception):
    pass


def _check_precedence_cycles(search: _Search) -> None:
    """Operability blocking is pairwise and static (c in b's swept volume blocks b while c stands), so c must
    be removed before b; bricks on a cycle of that relation can never all be removed."""
    n = len(search.boxes)
    allidx = np.arange(n)
    src, dst = [], []
    blockers: dict[int, list[int]] = {}
    for b in range(n):
        # c must go before b only when c blocks every grasp of b
        per_axis = [set(int(c) for c in operability_blockers(search.boxes, b, allidx, search.config, a))
                    for a in grasp_axes_of(search.boxes, b, search.config)]
        blk = sorted(set.intersection(*per_axis)) if per_axis else []
        blockers[b] = blk
        src += blk
        dst += [b] * len(blk)
    if not src:
        return
    import scipy.sparse as sp  # lazily, see _Search._may_finish
    from scipy.sparse.csgraph import connected_components

    g = sp.coo_matrix((np.ones(len(src)), (src, dst)), shape=(n, n))
    ncomp, label = connected_components(g, directed=True, connection="strong")
    sizes = np.bincount(label, minlength=ncomp)
    cyc = [b for b in range(n) if sizes[label[b]] > 1]
    if cyc:
        ids = search.structure.bricks
        expl = {ids[b].id: "operability: blocked by " + ", ".join(ids[c].id for c in blockers[b]
                                                                   if label[c] == label[b])
                           + ", which it blocks in turn (the fingers / swept volumes collide both ways, at every "
                             "grasp axis)"
                for b in cyc}
        raise PlanningError(f"{search.structure.name}: no assembly plan: bricks block each other's grasp", expl)


def plan_assembly(structure: Structure, config: PlannerConfig | None = None) -> AssemblyPlan:
    """Plan the assembly of ``structure`` by disassembly.

    Raises:
        PlanningError: no valid order exists (explanation per blocked brick and criterion), the design
            itself is unstable, or the search budget ``config.max_states`` ran out.
    """
    config = config or PlannerConfig()
    n = len(structure)
    if n == 0:
        raise PlanningError("nothing to plan: the structure has no bricks", {"*": "empty structure"})
    skills = config.skill_set()
    full = (1 << n) - 1
    search = _Search(structure, config, brick_boxes_m(structure), camera_world(structure, config)[0],
                     reference_candidates(structure, skills, config.preferred()),
                     sorted(range(n), key=lambda i: (-structure.bricks[i].pos[2], -i)), skills)
    if config.stability:
        ok, u = search.stable(full)
        if not ok:
            raise PlanningError(f"{structure.name}: the design itself is not stable",
                                {"*": f"stability: max utilization {u:.2f} > 1"})
    if config.operability:
        _check_precedence_cycles(search)
    search.edge_src = np.array([r for b in range(n) for r in search.refs[b]], dtype=int)
    search.edge_dst = np.array([b for b in range(n) for _ in search.refs[b]], dtype=int)
    search.deadline = time.perf_counter() + config.max_seconds
    removed: list[tuple[int, int]] = []
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 4 * n + 100))
    try:
        found = search.dfs(full, removed)
    except _Budget:
        raise PlanningError(f"{structure.name}: search budget exhausted ({search.expanded} sub-states, "
                            f"limits {config.max_states} sub-states / {config.max_seconds:g} s)",
                            {structure.bricks[b].id: r for b, r in search.blocked.items()
                             if b not in search.ever_removed} or {"*": "budget exhausted"}) from None
    finally:
        sys.setrecursionlimit(limit)
    if not found:
        expl = {structure.bricks[b].id: why for b, why in sorted(search.blocked.items())
                if b not in search.ever_removed}
        if not expl:
            expl = {"*": "every brick is removable in some state, but no complete order exists "
                         f"({search.expanded} sub-states explored)"}
        raise PlanningError(f"{structure.name}: no assembly plan with skill set {skills.name!r}", expl)
    remaining = [i for i in range(n) if full >> i & 1 and i not in {b for b, _, _ in removed}]
    first = remaining[0]
    order = [(structure.bricks[first].id, None, None)]
    for b, r, axis in reversed(removed):
        order.append((structure.bricks[b].id, structure.bricks[r].id if r >= 0 else None, axis))
    return AssemblyPlan.from_order(structure, order, skills.name)
