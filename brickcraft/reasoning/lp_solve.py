"""A thin, low-overhead call of the HiGHS LP solver for small problems.

``scipy.optimize.linprog`` spends more time validating and converting its inputs, and setting HiGHS options one
by one, than HiGHS needs to solve the stability LP of a 20-brick structure. :func:`solve_lp` hands a CSC matrix
straight to the HiGHS object that scipy ships (``scipy.optimize._highspy._core``, present since scipy 1.15) with
one options object built once; when that private module is missing or changed it falls back to ``linprog``
with the same settings (dual simplex, no presolve), so results do not depend on the path taken.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Iterator

import numpy as np

if TYPE_CHECKING:
    import scipy.sparse as sp

# scipy is imported on the first solve, not with this module: importing scipy.optimize costs about 0.4 s, which
# commands that never solve an LP (``brickcraft plan --help``, a design that does not load) should not pay.
_hc: Any = None
_HIGHS_OK: bool | None = None  # None until _highs() has looked


def _highs() -> bool:
    """Import scipy's HiGHS module once; True when its private API has what the direct path needs."""
    global _hc, _HIGHS_OK
    if _HIGHS_OK is None:
        try:  # private scipy API: guarded, with a public fallback in solve_lp
            import scipy.optimize._highspy._core as hc

            _hc = hc
            _HIGHS_OK = all(hasattr(hc, a) for a in ("_Highs", "HighsLp", "HighsOptions", "HighsModelStatus",
                                                     "MatrixFormat"))
        except ImportError:  # pragma: no cover - older scipy
            _HIGHS_OK = False
    return _HIGHS_OK


_OPTIONS = None


@dataclass(frozen=True)
class LpSolution:
    """Outcome of :func:`solve_lp`.

    Attributes:
        ok: True when an optimal solution was found.
        x: the solution float[n] (None unless ``ok``).
        message: the solver's status text.
    """

    ok: bool
    x: np.ndarray | None
    message: str


def _options():
    """The HiGHS options object (built once): dual simplex, no presolve, silent."""
    global _OPTIONS
    if _OPTIONS is None:
        o = _hc.HighsOptions()
        o.presolve = "off"
        o.solver = "simplex"
        o.simplex_strategy = 1  # dual simplex, as linprog(method="highs-ds")
        o.output_flag = False
        o.log_to_console = False
        _OPTIONS = o
    return _OPTIONS


@contextmanager
def highs_settings(**overrides: Any) -> Iterator[None]:
    """Temporarily change HiGHS options of the direct path (e.g. ``solver="ipm"``, ``presolve="on"``,
    ``simplex_strategy=4``); used by the benchmark to compare settings. Not thread-safe."""
    if not _highs():
        raise RuntimeError("highs_settings needs scipy's HiGHS module (scipy >= 1.15)")
    o = _options()
    old = {k: getattr(o, k) for k in overrides}
    try:
        for k, v in overrides.items():
            setattr(o, k, v)
        yield
    finally:
        for k, v in old.items():
            setattr(o, k, v)


def solve_lp(cost: np.ndarray, a: sp.csc_matrix, row_lo: np.ndarray, row_hi: np.ndarray,
             col_lo: np.ndarray, col_hi: np.ndarray, direct: bool = True) -> LpSolution:
    """Minimize ``cost @ x`` subject to ``row_lo <= a @ x <= row_hi`` and ``col_lo <= x <= col_hi``.

    Args:
        cost: float[n] objective.
        a: the constraint matrix, (m, n), CSC.
        row_lo, row_hi: float[m] row bounds (``-inf`` / ``inf`` for none; equal for an equality).
        col_lo, col_hi: float[n] variable bounds.
        direct: use the direct HiGHS call when available (False forces ``linprog``; used by tests).
    """
    if direct and _highs():
        return _solve_direct(cost, a, row_lo, row_hi, col_lo, col_hi)
    return _solve_linprog(cost, a, row_lo, row_hi, col_lo, col_hi)


def _solve_direct(cost, a, row_lo, row_hi, col_lo, col_hi) -> LpSolution:
    """The direct HiGHS path."""
    m, n = a.shape
    lp = _hc.HighsLp()
    lp.num_col_ = n
    lp.num_row_ = m
    lp.col_cost_ = np.ascontiguousarray(cost, dtype=np.float64)
    lp.col_lower_ = np.ascontiguousarray(col_lo, dtype=np.float64)
    lp.col_upper_ = np.ascontiguousarray(col_hi, dtype=np.float64)
    lp.row_lower_ = np.ascontiguousarray(row_lo, dtype=np.float64)
    lp.row_upper_ = np.ascontiguousarray(row_hi, dtype=np.float64)
    mat = lp.a_matrix_
    mat.num_col_ = n
    mat.num_row_ = m
    mat.format_ = _hc.MatrixFormat.kColwise
    mat.start_ = a.indptr
    mat.index_ = a.indices
    mat.value_ = a.data
    lp.a_matrix_ = mat
    h = _hc._Highs()
    h.passOptions(_options())
    if h.passModel(lp) == _hc.HighsStatus.kError:
        return LpSolution(False, None, "model error")
    h.run()
    status = h.getModelStatus()
    message = h.modelStatusToString(status)
    if status != _hc.HighsModelStatus.kOptimal:
        return LpSolution(False, None, message)
    return LpSolution(True, np.array(h.getSolution().col_value), message)


def _solve_linprog(cost, a, row_lo, row_hi, col_lo, col_hi) -> LpSolution:
    """The public ``scipy.optimize.linprog`` path (rows split into equalities and ``<=`` rows)."""
    import scipy.sparse as sp
    from scipy.optimize import linprog

    a = sp.csr_matrix(a)
    eq = row_lo == row_hi
    up = ~eq & np.isfinite(row_hi)
    lo = ~eq & np.isfinite(row_lo)
    a_ub = sp.vstack([a[up], -a[lo]]).tocsr() if (up.any() or lo.any()) else None
    b_ub = np.concatenate([row_hi[up], -row_lo[lo]]) if a_ub is not None else None
    res = linprog(cost, A_ub=a_ub, b_ub=b_ub, A_eq=a[eq] if eq.any() else None,
                  b_eq=row_hi[eq] if eq.any() else None, bounds=np.stack([col_lo, col_hi], axis=1),
                  method="highs-ds", options={"presolve": False})
    ok = res.status == 0 and res.x is not None
    return LpSolution(ok, np.asarray(res.x) if ok else None, str(res.message))
