"""Static stability of a brick structure as a linear program (HiGHS through scipy.optimize.linprog).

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

Units: lengths in studs of the brick family (moments in N * stud), forces in N, masses in kg.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
import scipy.sparse as sp
from scipy.optimize import linprog
from scipy.sparse.csgraph import connected_components

from brickcraft.bricks.model import Structure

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
    """

    stable: bool
    max_utilization: float
    stress: dict[str, float] = field(default_factory=dict)
    status: str = "ok"
    n_joints: int = 0
    n_studs: int = 0
    solve_s: float = 0.0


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
    models = dict(CONTACT_MODELS if models is None else models)
    bricks = structure.bricks
    n = len(bricks)
    if n == 0:
        return StabilityResult(True, 0.0, {}, "ok", solve_s=time.perf_counter() - t0)
    lower, upper, rects = _joints(structure)
    nj = len(upper)
    # connected to the baseplate (node n) through stud joints?
    graph = sp.coo_matrix((np.ones(nj), (np.where(lower < 0, n, lower), upper)), shape=(n + 1, n + 1))
    _, label = connected_components(graph, directed=False)
    grounded = label[:n] == label[n]
    if not grounded.all():
        stress = {b.id: (0.0 if grounded[i] else math.inf) for i, b in enumerate(bricks)}
        return StabilityResult(False, math.inf, stress, "floating", solve_s=time.perf_counter() - t0)

    # per-stud arrays: the centre of every engaged stud cell of every joint
    w = rects[:, 2] - rects[:, 0]
    h = rects[:, 3] - rects[:, 1]
    cnt = w * h
    jof = np.repeat(np.arange(nj), cnt)
    local = np.arange(jof.size) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    xs_a = rects[jof, 0] + local % w[jof] + 0.5
    ys_a = rects[jof, 1] + local // w[jof] + 0.5
    ns = xs_a.size
    fam_of = {f: models[f] for f in {b.type.family for b in bricks}}
    t_b = np.array([fam_of[b.type.family].clutch_n for b in bricks])
    k_b = np.array([fam_of[b.type.family].bend_k for b in bricks])
    t_j = t_b[upper]
    k_j = k_b[upper] * t_j
    com = np.array([[b.pos[0] + b.footprint[0] / 2, b.pos[1] + b.footprint[1] / 2] for b in bricks])
    mass = np.array([b.type.mass_kg for b in bricks])

    # variables: f[ns] (net upward force on the upper brick at each stud: support - clutch, free),
    # mx[nj], my[nj] (joint couples), v[nj] (joint utilization), u (largest utilization).
    # Support and clutch act at the same stud point, so only their difference enters the balance; the least
    # clutch that realizes f is max(0, -f), and "clutch <= T v" becomes "-f <= T v".
    i_f, i_mx, i_my, i_v = 0, ns, ns + nj, ns + 2 * nj
    i_u = i_v + nj
    nv = i_u + 1
    sid = np.arange(ns)
    jid = np.arange(nj)
    up_s, lo_s = upper[jof], lower[jof]
    ok_lo = lo_s >= 0
    # equality rows per brick: 3b (vertical force), 3b+1 (moment about y, lever x), 3b+2 (moment about x)
    rows = [3 * up_s, 3 * up_s + 1, 3 * up_s + 2,
            3 * lo_s[ok_lo], 3 * lo_s[ok_lo] + 1, 3 * lo_s[ok_lo] + 2]
    cols = [i_f + sid] * 3 + [i_f + sid[ok_lo]] * 3
    vals = [np.ones(ns), xs_a - com[up_s, 0], ys_a - com[up_s, 1],
            -np.ones(ok_lo.sum()), -(xs_a[ok_lo] - com[lo_s[ok_lo], 0]), -(ys_a[ok_lo] - com[lo_s[ok_lo], 1])]
    ok_j = lower >= 0
    rows += [3 * upper + 1, 3 * upper + 2, 3 * lower[ok_j] + 1, 3 * lower[ok_j] + 2]
    cols += [i_my + jid, i_mx + jid, i_my + jid[ok_j], i_mx + jid[ok_j]]
    vals += [np.ones(nj), np.ones(nj), -np.ones(ok_j.sum()), -np.ones(ok_j.sum())]
    a_eq = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(3 * n, nv))
    b_eq = np.zeros(3 * n)
    b_eq[0::3] = mass * g
    for bid, f in (press_n or {}).items():
        b_eq[3 * structure.ids.index(bid)] += float(f)

    if verdict_only:
        return _feasible(structure, a_eq, b_eq, ns, nj, t_j[jof], k_j, tol, t0)

    # inequalities: -f_k - T v_j <= 0 ; +-m_j - K T v_j <= 0 ; v_j - u <= 0
    r_m = ns + np.arange(4 * nj)
    r_v = ns + 4 * nj + jid
    v4 = np.tile(i_v + jid, 4)
    ub_rows = np.concatenate([sid, sid, r_m, r_m, r_v, r_v])
    ub_cols = np.concatenate([i_f + sid, i_v + jof,
                              i_mx + jid, i_mx + jid, i_my + jid, i_my + jid, v4,
                              i_v + jid, np.full(nj, i_u)])
    ub_vals = np.concatenate([-np.ones(ns), -t_j[jof],
                              np.ones(nj), -np.ones(nj), np.ones(nj), -np.ones(nj), -np.tile(k_j, 4),
                              np.ones(nj), -np.ones(nj)])
    a_ub = sp.csr_matrix((ub_vals, (ub_rows, ub_cols)), shape=(ns + 5 * nj, nv))
    b_ub = np.zeros(ns + 5 * nj)

    cost = np.zeros(nv)
    cost[i_u] = 1.0
    cost[i_v:i_u] = 1e-3 / nj
    bounds = np.zeros((nv, 2))
    bounds[:, 1] = np.inf
    bounds[i_f:i_v, 0] = -np.inf
    res = linprog(cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=b_eq, bounds=bounds, method="highs-ds",
                  options={"presolve": False})
    dt = time.perf_counter() - t0
    if res.status != 0 or res.x is None:
        stress = {b.id: math.inf for b in bricks}
        return StabilityResult(False, math.inf, stress, str(res.message), nj, ns, dt)
    x = res.x
    util_j = x[i_v:i_u]
    stress_a = np.zeros(n)
    np.maximum.at(stress_a, upper, util_j)
    ok = lower >= 0
    np.maximum.at(stress_a, lower[ok], util_j[ok])
    u = float(x[i_u])
    return StabilityResult(u <= 1.0 + tol, u, {b.id: float(stress_a[i]) for i, b in enumerate(bricks)},
                           "ok", nj, ns, dt)


def _feasible(structure: Structure, a_eq: sp.csr_matrix, b_eq: np.ndarray, ns: int, nj: int, t_s: np.ndarray,
              k_j: np.ndarray, tol: float, t0: float) -> StabilityResult:
    """Feasibility form: f >= -T (1 + tol), |m| <= K T (1 + tol), equilibrium; columns of v and u dropped."""
    nv = ns + 2 * nj
    a = a_eq[:, :nv]
    lo = np.concatenate([-t_s, -k_j, -k_j]) * (1 + tol)
    hi = np.concatenate([np.full(ns, np.inf), k_j, k_j]) * (1 + tol)
    res = linprog(np.zeros(nv), A_eq=a, b_eq=b_eq, bounds=np.stack([lo, hi], axis=1), method="highs-ds",
                  options={"presolve": False})
    ok = res.status == 0
    return StabilityResult(ok, 1.0 if ok else math.inf, {}, "ok" if ok else str(res.message), nj, ns,
                           time.perf_counter() - t0)


def is_stable(structure: Structure, models: Mapping[str, ContactModel] | None = None) -> bool:
    """True when the stability LP finds an equilibrium with every utilization <= 1."""
    return analyze_stability(structure, models, verdict_only=True).stable
