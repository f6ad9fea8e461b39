"""The reduced stability LP (corner studs, substituted utilizations, direct HiGHS call) against a plain per-stud
formulation of the same contact model solved with ``scipy.optimize.linprog``."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import linprog

from brickcraft.bricks import Brick, Structure
from brickcraft.bricks.io import load_design
from brickcraft.reasoning import lp_solve
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.generate import random_structure
from brickcraft.reasoning.stability import CONTACT_MODELS, G, ContactModel, _joints, analyze_stability

DATA = Path(__file__).parent / "data"
CASES = ("stair_19", "stair_20", "stick_light", "stick_heavy", "external_weight_fail")


def _per_stud_lp(s: Structure, models=CONTACT_MODELS, press=None):
    """(u, objective, per-brick stress) of the per-stud LP (None when infeasible): a free stud force f >= -T v at every engaged stud,
    couples |m| <= K T v, v <= u, force and moment balance per brick; minimize u + 1e-3 mean(v)."""
    n = len(s)
    lower, upper, rects = _joints(s)
    studs = [(j, x + 0.5, y + 0.5) for j, (x0, y0, x1, y1) in enumerate(rects)
             for y in range(y0, y1) for x in range(x0, x1)]
    ns, nj = len(studs), len(upper)
    nv = ns + 3 * nj + 1  # f, mx, my, v, u
    com = [(b.pos[0] + b.footprint[0] / 2, b.pos[1] + b.footprint[1] / 2) for b in s.bricks]
    t = [models[s.bricks[u].type.family].clutch_n for u in upper]
    k = [models[s.bricks[u].type.family].bend_k * t[j] for j, u in enumerate(upper)]
    a_eq = np.zeros((3 * n, nv))
    for i, (j, x, y) in enumerate(studs):
        for b, sign in ((upper[j], 1), (lower[j], -1)):
            if b >= 0:
                a_eq[3 * b:3 * b + 3, i] += sign * np.array([1, x - com[b][0], y - com[b][1]])
    for j in range(nj):
        for b, sign in ((upper[j], 1), (lower[j], -1)):
            if b >= 0:
                a_eq[3 * b + 2, ns + j] += sign  # mx
                a_eq[3 * b + 1, ns + nj + j] += sign  # my
    b_eq = np.zeros(3 * n)
    b_eq[0::3] = [b.type.mass_kg * G for b in s.bricks]
    for bid, f in (press or {}).items():
        b_eq[3 * s.ids.index(bid)] += f
    rows = []
    for i, (j, _, _) in enumerate(studs):
        r = np.zeros(nv)
        r[i], r[ns + 2 * nj + j] = -1, -t[j]
        rows.append(r)
    for j in range(nj):
        for col in (ns + j, ns + nj + j):
            for sign in (1, -1):
                r = np.zeros(nv)
                r[col], r[ns + 2 * nj + j] = sign, -k[j]
                rows.append(r)
        r = np.zeros(nv)
        r[ns + 2 * nj + j], r[-1] = 1, -1
        rows.append(r)
    cost = np.zeros(nv)
    cost[-1] = 1
    cost[ns + 2 * nj:-1] = 1e-3 / nj
    bounds = [(None, None)] * (ns + 2 * nj) + [(0, None)] * (nj + 1)
    res = linprog(cost, A_ub=np.array(rows), b_ub=np.zeros(len(rows)), A_eq=a_eq, b_eq=b_eq, bounds=bounds,
                  method="highs")
    if res.status == 2:
        return None
    assert res.status == 0, res.message
    v = res.x[ns + 2 * nj:-1]
    stress = np.zeros(n)
    for j in range(nj):
        stress[upper[j]] = max(stress[upper[j]], v[j])
        if lower[j] >= 0:
            stress[lower[j]] = max(stress[lower[j]], v[j])
    return res.x[-1], res.fun, dict(zip(s.ids, stress))


@pytest.mark.parametrize("name", CASES)
def test_reduced_lp_matches_per_stud_lp_on_stablelego(name):
    s = load_design(DATA / f"{name}.json")
    u, obj, stress = _per_stud_lp(s)
    r = analyze_stability(s)
    assert r.max_utilization == pytest.approx(u, rel=1e-7, abs=1e-9)
    assert r.objective == pytest.approx(obj, rel=1e-7, abs=1e-9)
    # these optima are not degenerate: the per-brick scores agree too
    for bid in s.ids:
        assert r.stress[bid] == pytest.approx(stress[bid], rel=1e-6, abs=1e-9), bid
    assert analyze_stability(s, verdict_only=True).stable is bool(u <= 1 + 1e-6)


def _mixed_structure() -> Structure:
    """Duplo bricks of both sizes, rotated, 1- and 2-wide overlaps, a cantilever and a bridge."""
    b = [Brick.make("a", "duplo_2x4", (0, 0, 0)), Brick.make("b", "duplo_2x4", (6, 0, 0)),
         Brick.make("c", "duplo_2x4", (3, 0, 1)), Brick.make("d", "duplo_2x2", (1, 1, 1)),
         Brick.make("e", "duplo_2x4", (1, 1, 2), rot=1), Brick.make("f", "duplo_2x4", (5, 1, 2)),
         Brick.make("g", "duplo_2x2", (8, 1, 3))]
    return Structure(tuple(b), (24, 24), "mixed")


def _offset_stack() -> Structure:
    """2x4s stepping out two studs per layer (2x2 overlaps) on a 2x4: a cantilever without 1-wide joints."""
    return Structure(tuple(Brick.make(f"s{i}", "duplo_2x4", (2 * i, 0, i)) for i in range(4)), (24, 24), "stack")


@pytest.mark.parametrize("models", [CONTACT_MODELS, {"duplo": ContactModel(clutch_n=0.05, bend_k=0.0)},
                                    {"duplo": ContactModel(clutch_n=0.2, bend_k=1.0)}])
@pytest.mark.parametrize("make", [_mixed_structure, _offset_stack])
def test_reduced_lp_matches_per_stud_lp_on_duplo(models, make):
    s = make()
    press = {s.ids[-1]: 0.3}
    ref = _per_stud_lp(s, models, press)
    r = analyze_stability(s, models, press_n=press)
    verdict = analyze_stability(s, models, verdict_only=True, press_n=press)
    if ref is None:  # no equilibrium at all
        assert not r.stable and math.isinf(r.max_utilization) and r.status != "ok" and not verdict.stable
        return
    u, obj, _ = ref
    assert r.max_utilization == pytest.approx(u, rel=1e-7, abs=1e-9)
    assert r.objective == pytest.approx(obj, rel=1e-7, abs=1e-9)
    assert max(r.stress.values()) == pytest.approx(u, rel=1e-7, abs=1e-9)
    assert verdict.stable is bool(u <= 1 + 1e-6)


def test_per_stud_reference_covers_feasible_and_collapsing_cases():
    weak = {"duplo": ContactModel(clutch_n=0.05, bend_k=0.0)}
    assert _per_stud_lp(_mixed_structure(), weak) is None  # a 1-wide joint with no couple allowance
    ref = _per_stud_lp(_offset_stack(), weak)
    assert ref is not None and ref[0] > 1  # feasible, but past capacity
    assert _per_stud_lp(_offset_stack())[0] < 1


def test_reduced_lp_matches_per_stud_lp_on_random_walls():
    cfg = PlannerConfig(skills="general", camera_anchor="baseplate")
    for n in (8, 20):
        s = random_structure(n, n, cfg)
        u, obj, _ = _per_stud_lp(s)
        r = analyze_stability(s)
        assert r.max_utilization == pytest.approx(u, rel=1e-7, abs=1e-9)
        assert r.objective == pytest.approx(obj, rel=1e-7, abs=1e-9)


def test_cached_topology_gives_the_same_answers():
    s = load_design(DATA / "stick_heavy.json")
    fresh = analyze_stability(s)
    v = analyze_stability(s, verdict_only=True)  # fills the cache for s
    again = analyze_stability(s)
    assert not v.stable and again.stress == fresh.stress and again.max_utilization == fresh.max_utilization
    other = analyze_stability(s, press_n={s.ids[-1]: 5.0})  # same bricks, other loads: not a cache hit
    assert other.max_utilization > fresh.max_utilization
    assert analyze_stability(s).max_utilization == fresh.max_utilization


def test_direct_highs_and_linprog_fallback_agree():
    import scipy.sparse as sp

    a = sp.csc_matrix(np.array([[1.0, 1.0, 0.0], [1.0, -1.0, 1.0]]))
    args = (np.array([1.0, 2.0, 0.5]), a, np.array([1.0, -np.inf]), np.array([1.0, 0.25]),
            np.zeros(3), np.array([np.inf, np.inf, 0.1]))
    d, f = lp_solve.solve_lp(*args), lp_solve.solve_lp(*args, direct=False)
    assert d.ok and f.ok
    np.testing.assert_allclose(d.x, f.x, atol=1e-9)
    bad = (args[0], a, np.array([1.0, 5.0]), np.array([1.0, 5.0]), np.zeros(3), np.array([0.1, 0.1, 0.1]))
    assert not lp_solve.solve_lp(*bad).ok and not lp_solve.solve_lp(*bad, direct=False).ok
    assert math.isnan(analyze_stability(_mixed_structure(), verdict_only=True).objective)
