"""Static stability of a brick structure as a linear program (HiGHS, see :mod:`brickcraft.reasoning.lp_solve`).

Contact model. Every stud joint (a brick on the studs of the brick below, or of the baseplate) carries, at the
centre of each engaged stud cell, a compressive support force ``s >= 0`` and a clutch (pull) force
``0 <= c <= T`` (the per-stud clutch capacity), plus a bending couple about x and about y of magnitude at most
``K * T * pitch`` per joint (the knob-wedging allowance: a stud joint resists tilting better than its clutch
alone, calibrated on StableLego's captioned structures; see docs/reasoning.md). Each brick must be in exact
force balance (vertical) and moment balance (about x and y through its centre of mass) under gravity. The LP
minimizes the largest utilization ``u`` (clutch / T, |couple| / (K T pitch)) over all joints, plus a tiny
tie-breaking sum that spreads the load; the structure is stable when ``u <= 1``. A brick's stress score is the
largest utilization among the joints it takes part in. A brick not connected to the baseplate through studs
makes the structure collapse (stress ``inf``).

Reduced form (the same model, a smaller LP). Only the sums of the stud forces of a joint enter the balance, and
every stud centre of a joint's rectangle is a convex combination of its (up to) four corner stud centres, so
writing each stud force as ``f_k = g_k - T v`` (``g_k >= 0`` the part above the clutch limit) lets the
non-corner ``g_k`` be folded into the corners without changing the set of reachable (force, moment) sums: the
LP carries ``g`` at the corner studs only, the ``-T v`` part through the joint's stud count and centroid, and
no per-stud inequality rows at all. Couples are written ``m = p - K T v`` with ``0 <= p <= 2 K T v`` and joint
utilizations ``v = u - w`` with ``w >= 0``. The feasible set and objective are those of the per-stud LP, so the
verdict, ``u`` and the optimum value agree (``tests/reasoning/test_reasoning_stability_reduced.py`` compares
both); where that optimum is degenerate the two may pick different, equally optimal load splits ``v``.

Units: lengths in studs of the brick family (moments in N * stud), forces in N, masses in kg.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from brickcraft.bricks.model import Structure
from brickcraft.reasoning.lp_solve import solve_lp

G = 9.8  # m/s^2, as StableLego's config


@dataclass(frozen=True)
class ContactModel:
    """Per-family contact constants.

    Attributes:
        clutch_n: clutch capacity T per stud, N.
        bend_k: per-joint bending allowance, in units of T * stud pitch.
    """

    clutch_n: float
    bend_k: float = 5.0


CONTACT_MODELS: dict[str, ContactModel] = {
    # StableLego's T = 100 gf per stud (config.json: T = 100, g = 9.8).
    "system": ContactModel(clutch_n=100e-3 * G, bend_k=5.0),
    # Duplo: see docs/reasoning.md ("Duplo constants").
    "duplo": ContactModel(clutch_n=1.0, bend_k=5.0),
}


@dataclass(frozen=True)
class StabilityResult:
    """Outcome of the stability LP.

    Attributes:
        stable: True when every utilization is <= 1 (plus a 1e-6 tolerance).
        max_utilization: the LP optimum u (inf when infeasible / floating bricks).
        stress: brick id -> stress score (largest utilization of its joints; inf for floating bricks).
        status: ``ok``, ``floating`` or the solver's message.
        n_joints, n_studs: problem size.
        solve_s: wall time of the LP build and solve, s.
        objective: the min-max LP optimum ``u + 1e-3 * mean(v)`` (nan for verdict-only / failed solves). ``u`` and
            this value are unique; the split of the load among joints (hence the per-brick scores below ``u``)
            need not be when the optimum is degenerate.
    """

    stable: bool
    max_utilization: float
    stress: dict[str, float] = field(default_factory=dict)
    status: str = "ok"
    n_joints: int = 0
    n_studs: int = 0
    solve_s: float = 0.0
    objective: float = math.nan


def _joints(structure: Structure) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stud joints, vectorized: (lower index or -1 for the baseplate int[J], upper index int[J],
    overlap rects int[J, 4] as x0, y0, x1, y1 in studs)."""
    bricks = structure.bricks
    n = len(bricks)
    rect = np.empty((n, 4), dtype=np.int64)
    z = np.empty(n, dtype=np.int64)
    fam = np.empty(n, dtype=np.int64)
    fams: dict[str, int] = {}
    for i, b in enumerate(bricks):
        x, y, zz = b.pos
        dx, dy = b.footprint
        rect[i] = (x, y, x + dx, y + dy)
        z[i] = zz
        fam[i] = fams.setdefault(b.type.family, len(fams))
    ground = np.nonzero(z == 0)[0]
    lo, up = np.nonzero((z[None, :] == z[:, None] + 1) & (fam[None, :] == fam[:, None]))  # lo below up
    ov = np.stack([np.maximum(rect[lo, 0], rect[up, 0]), np.maximum(rect[lo, 1], rect[up, 1]),
                   np.minimum(rect[lo, 2], rect[up, 2]), np.minimum(rect[lo, 3], rect[up, 3])], axis=1)
    keep = (ov[:, 0] < ov[:, 2]) & (ov[:, 1] < ov[:, 3])
    lower = np.concatenate([np.full(ground.size, -1), lo[keep]])
    upper = np.concatenate([ground, up[keep]])
    rects = np.concatenate([rect[ground], ov[keep]]).reshape(-1, 4)
    return lower, upper, rects


@dataclass(frozen=True)
class _Topology:
    """The LP pieces shared by the verdict-only and the min-max pass of one structure.

    Attributes:
        n, nj, ns, nc: bricks, joints, engaged studs, corner studs.
        lower, upper: int[nj] joint's lower brick (-1 = baseplate) and upper brick.
        grounded: bool[n] connected to the baseplate through stud joints.
        base: (rows, cols, vals) triplets of the (3n, nc + 2 nj) equality matrix over the columns g (corners),
            p_x, p_y.
        vtrip: (rows, joint, vals) triplets of the coefficients of the joint utilizations v in the same rows.
        v_rowsum: float[3n] row sums of the v coefficients.
        b_eq: float[3n] gravity (and press) loads: rows 3b force, 3b+1 moment about y, 3b+2 moment about x.
        k_j: float[nj] K * T per joint, N * stud.
    """

    n: int
    nj: int
    ns: int
    nc: int
    lower: np.ndarray
    upper: np.ndarray
    grounded: np.ndarray
    base: tuple | None = None
    vtrip: tuple | None = None
    v_rowsum: np.ndarray | None = None
    b_eq: np.ndarray | None = None
    k_j: np.ndarray | None = None


# (key, topology) of the last structure analysed: the planner asks for the verdict, then (rarely) the min-max
# utilization of the same sub-structure object. Replaced as one tuple, so threads never see a mixed pair.
_CACHE: tuple | None = None


def _topology(structure: Structure, models: Mapping[str, ContactModel], g: float,
              press_n: Mapping[str, float] | None) -> _Topology:
    """Joints, connectivity and the equality rows of ``structure`` (cached for the last structure seen)."""
    global _CACHE
    key = (structure.bricks, tuple(sorted(models.items())), g, tuple(sorted((press_n or {}).items())))
    cached = _CACHE
    if cached is not None and cached[0][0] is key[0] and cached[0][1:] == key[1:]:
        return cached[1]
    topo = _build_topology(structure, models, g, press_n)
    _CACHE = (key, topo)
    return topo


def _build_topology(structure: Structure, models: Mapping[str, ContactModel], g: float,
                    press_n: Mapping[str, float] | None) -> _Topology:
    """Uncached :func:`_topology`."""
    import scipy.sparse as sp  # lazily: importing this module (for ContactModel, G) must not load scipy
    from scipy.sparse.csgraph import connected_components

    bricks = structure.bricks
    n = len(bricks)
    lower, upper, rects = _joints(structure)
    nj = len(upper)
    graph = sp.coo_matrix((np.ones(nj), (np.where(lower < 0, n, lower), upper)), shape=(n + 1, n + 1))
    _, label = connected_components(graph, directed=False)
    grounded = label[:n] == label[n]
    if not grounded.all():
        return _Topology(n, nj, 0, 0, lower, upper, grounded)

    per = np.empty((n, 5))  # com x, com y, mass, T, K (per brick)
    for i, b in enumerate(bricks):
        m = models[b.type.family]
        dx, dy = b.footprint
        per[i] = (b.pos[0] + dx / 2, b.pos[1] + dy / 2, b.type.mass_kg, m.clutch_n, m.bend_k)
    t_j = per[upper, 3]
    k_j = per[upper, 4] * t_j
    w = rects[:, 2] - rects[:, 0]
    h = rects[:, 3] - rects[:, 1]
    cnt = w * h
    ns = int(cnt.sum())
    cx = (rects[:, 0] + rects[:, 2]) / 2  # stud centroid of the joint
    cy = (rects[:, 1] + rects[:, 3]) / 2
    # corner stud centres: candidates (x0,y0), (x1,y0), (x0,y1), (x1,y1), duplicates dropped for 1-wide joints
    xa, xb = rects[:, 0] + 0.5, rects[:, 2] - 0.5
    ya, yb = rects[:, 1] + 0.5, rects[:, 3] - 0.5
    keep = np.stack([np.ones(nj, bool), w > 1, h > 1, (w > 1) & (h > 1)], axis=1).ravel()
    cxs = np.stack([xa, xb, xa, xb], axis=1).ravel()[keep]
    cys = np.stack([ya, ya, yb, yb], axis=1).ravel()[keep]
    cj = np.repeat(np.arange(nj), 4)[keep]
    nc = cj.size

    # rows are (brick, component); each joint acts +1 on its upper brick and -1 on its lower brick
    ok = lower >= 0
    sides = [(upper, 1.0, np.ones(nj, bool)), (lower, -1.0, ok)]
    r_b, c_b, v_b, r_v, c_v, v_v = [], [], [], [], [], []
    jid = np.arange(nj)
    for br, sign, sel in sides:
        sc = sel[cj]
        bc = br[cj][sc]
        r_b += [3 * bc, 3 * bc + 1, 3 * bc + 2]
        cols = np.nonzero(sc)[0]
        c_b += [cols, cols, cols]
        v_b += [np.full(bc.size, sign), sign * (cxs[sc] - per[bc, 0]), sign * (cys[sc] - per[bc, 1])]
        bj, jj = br[sel], jid[sel]
        r_b += [3 * bj + 1, 3 * bj + 2]  # couples: p_y in the moment-about-y row, p_x in the other
        c_b += [nc + nj + jj, nc + jj]
        v_b += [np.full(bj.size, sign)] * 2
        tn = t_j[sel] * cnt[sel]
        r_v += [3 * bj, 3 * bj + 1, 3 * bj + 2]
        c_v += [jj] * 3
        v_v += [-sign * tn, -sign * (tn * (cx[sel] - per[bj, 0]) + k_j[sel]),
                -sign * (tn * (cy[sel] - per[bj, 1]) + k_j[sel])]
    base = (np.concatenate(r_b), np.concatenate(c_b), np.concatenate(v_b))
    vtrip = (np.concatenate(r_v), np.concatenate(c_v), np.concatenate(v_v))
    v_rowsum = np.bincount(vtrip[0], weights=vtrip[2], minlength=3 * n)
    b_eq = np.zeros(3 * n)
    b_eq[0::3] = per[:, 2] * g
    for bid, f in (press_n or {}).items():
        b_eq[3 * structure.ids.index(bid)] += float(f)
    return _Topology(n, nj, ns, nc, lower, upper, grounded, base, vtrip, v_rowsum, b_eq, k_j)


def analyze_stability(structure: Structure, models: Mapping[str, ContactModel] | None = None,
                      g: float = G, tol: float = 1e-6, verdict_only: bool = False,
                      press_n: Mapping[str, float] | None = None) -> StabilityResult:
    """Solve the stability LP for ``structure``.

    Args:
        structure: the bricks (any subset of a design).
        models: contact constants per brick family (default :data:`CONTACT_MODELS`).
        g: gravity, m/s^2.
        tol: utilization tolerance for the verdict.
        verdict_only: solve only "is there an equilibrium with every utilization <= 1" (the capacities become
            variable bounds, no objective): the same verdict, faster; ``max_utilization`` is then 1.0 or inf
            and ``stress`` is empty.
        press_n: extra downward forces, N, at the centre of named bricks (e.g. a robot's insertion press on
            the brick it just placed).
    """
    t0 = time.perf_counter()
    models = CONTACT_MODELS if models is None else models
    bricks = structure.bricks
    if not bricks:
        return StabilityResult(True, 0.0, {}, "ok", solve_s=time.perf_counter() - t0)
    tp = _topology(structure, models, g, press_n)
    if not tp.grounded.all():
        stress = {b.id: (0.0 if tp.grounded[i] else math.inf) for i, b in enumerate(bricks)}
        return StabilityResult(False, math.inf, stress, "floating", solve_s=time.perf_counter() - t0)
    import scipy.sparse as sp  # lazily, see _build_topology

    nc, nj = tp.nc, tp.nj
    if verdict_only:
        # v fixed at 1 + tol: its columns move to the right-hand side; 0 <= p <= 2 K T (1 + tol)
        lim = 1.0 + tol
        rhs = tp.b_eq - lim * tp.v_rowsum
        hi = np.concatenate([np.full(nc, np.inf), 2 * lim * tp.k_j, 2 * lim * tp.k_j])
        r, c, v = tp.base
        a = sp.csc_matrix((v, (r, c)), shape=(3 * tp.n, nc + 2 * nj))
        sol = solve_lp(np.zeros(nc + 2 * nj), a, rhs, rhs, np.zeros(nc + 2 * nj), hi)
        return StabilityResult(sol.ok, 1.0 if sol.ok else math.inf, {}, "ok" if sol.ok else sol.message, nj,
                               tp.ns, time.perf_counter() - t0)

    # columns: g[nc], p_x[nj], p_y[nj], w[nj] (v = u - w), u; equality rows then 2 nj rows p - 2 K T v <= 0
    i_w = nc + 2 * nj
    i_u = i_w + nj
    nv = i_u + 1
    jid = np.arange(nj)
    m_eq = 3 * tp.n
    (rb, cb, vb), (rv, jv, vv) = tp.base, tp.vtrip
    nzr = np.nonzero(tp.v_rowsum)[0]
    two_k = 2 * tp.k_j
    # p - 2 K T (u - w) <= 0, for p_x (rows m_eq + j) and p_y (rows m_eq + nj + j)
    r_p = np.concatenate([m_eq + jid, m_eq + nj + jid])
    rows = [rb, rv, nzr, r_p, r_p, r_p]
    cols = [cb, i_w + jv, np.full(nzr.size, i_u), np.concatenate([nc + jid, nc + nj + jid]),
            np.tile(i_w + jid, 2), np.full(2 * nj, i_u)]
    vals = [vb, -vv, tp.v_rowsum[nzr], np.ones(2 * nj), np.tile(two_k, 2), -np.tile(two_k, 2)]
    flat = np.nonzero(tp.k_j <= 0)[0]  # no couple allowance: keep v >= 0 explicit (w - u <= 0)
    r_f = m_eq + 2 * nj + np.arange(flat.size)
    rows += [r_f, r_f]
    cols += [i_w + flat, np.full(flat.size, i_u)]
    vals += [np.ones(flat.size), -np.ones(flat.size)]
    n_ub = 2 * nj + flat.size
    a = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(m_eq + n_ub, nv))
    row_lo = np.concatenate([tp.b_eq, np.full(n_ub, -np.inf)])
    row_hi = np.concatenate([tp.b_eq, np.zeros(n_ub)])
    cost = np.zeros(nv)
    cost[i_u] = 1.0 + 1e-3  # u + 1e-3 mean(v), with v = u - w
    cost[i_w:i_u] = -1e-3 / nj
    sol = solve_lp(cost, a, row_lo, row_hi, np.zeros(nv), np.full(nv, np.inf))
    dt = time.perf_counter() - t0
    if not sol.ok:
        return StabilityResult(False, math.inf, {b.id: math.inf for b in bricks}, sol.message, nj, tp.ns, dt)
    u = float(sol.x[i_u])
    util_j = u - sol.x[i_w:i_u]
    stress_a = np.zeros(tp.n)
    np.maximum.at(stress_a, tp.upper, util_j)
    ok = tp.lower >= 0
    np.maximum.at(stress_a, tp.lower[ok], util_j[ok])
    return StabilityResult(u <= 1.0 + tol, u, {b.id: float(stress_a[i]) for i, b in enumerate(bricks)},
                           "ok", nj, tp.ns, dt, float(u + 1e-3 * util_j.mean()))


def is_stable(structure: Structure, models: Mapping[str, ContactModel] | None = None) -> bool:
    """True when the stability LP finds an equilibrium with every utilization <= 1."""
    return analyze_stability(structure, models, verdict_only=True).stable
