"""The LP oracle of the distribution tests: scipy.optimize.linprog (HiGHS), written plainly."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

_TIGHT = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def lp_minmax(j, w, lower=None, upper=None, weights=None):
    """min t s.t. j tau = w, |tau_i| <= t s_i, lower <= tau <= upper; None if infeasible."""
    m, n = j.shape
    s = np.ones(n) if weights is None else np.asarray(weights, float)
    lo = np.full(n, -np.inf) if lower is None else np.broadcast_to(lower, (n,))
    hi = np.full(n, np.inf) if upper is None else np.broadcast_to(upper, (n,))
    a_ub = np.block([[np.eye(n), -s[:, None]], [-np.eye(n), -s[:, None]]])
    bounds = [
        (x if np.isfinite(x) else None, y if np.isfinite(y) else None) for x, y in zip(lo, hi)
    ] + [(0, None)]
    res = linprog(
        np.r_[np.zeros(n), 1.0],
        A_ub=a_ub,
        b_ub=np.zeros(2 * n),
        A_eq=np.c_[j, np.zeros(m)],
        b_eq=w,
        bounds=bounds,
        method="highs",
        options=_TIGHT,
    )
    return res.fun if res.status == 0 else None


def lp_min_violation(j, w, lower, upper):
    """min v s.t. j tau = w, lower - v <= tau <= upper + v (infinite bounds allowed)."""
    m, n = j.shape
    lo = np.broadcast_to(np.asarray(lower, float), (n,))
    hi = np.broadcast_to(np.asarray(upper, float), (n,))
    fl, fh = np.isfinite(lo), np.isfinite(hi)
    a_ub = np.vstack(
        [np.c_[np.eye(n)[fh], -np.ones(fh.sum())], np.c_[-np.eye(n)[fl], -np.ones(fl.sum())]]
    )
    res = linprog(
        np.r_[np.zeros(n), 1.0],
        A_ub=a_ub,
        b_ub=np.r_[hi[fh], -lo[fl]],
        A_eq=np.c_[j, np.zeros(m)],
        b_eq=w,
        bounds=[(None, None)] * n + [(0, None)],
        method="highs",
        options=_TIGHT,
    )
    return res.fun


def lp_minmax_weighted(j, w, weights, lower=None, upper=None):
    """:func:`lp_minmax` posed in x = tau / weights: HiGHS's absolute tolerances then act on
    numbers of one scale, which matters when the weights span orders of magnitude."""
    s = np.asarray(weights, float)
    n = s.size
    lo = np.full(n, -np.inf) if lower is None else np.broadcast_to(lower, (n,)) / s
    hi = np.full(n, np.inf) if upper is None else np.broadcast_to(upper, (n,)) / s
    return lp_minmax(np.asarray(j, float) * s, w, lo, hi)


def qp_min_norm(j, w, t, weights=None, lower=None, upper=None, rel=1e-10):
    """The minimum 2-norm tau with ``j tau = w``, ``|tau_i| <= t s_i (1 + rel)`` and the bounds:
    HiGHS's QP solver (through highspy directly) in tau itself, independent of the library's
    formulation, or cvxopt's interior point where HiGHS reports a solve error. Returns tau,
    or None if neither finds an optimum."""
    j = np.asarray(j, float)
    n = j.shape[1]
    s = np.ones(n) if weights is None else np.asarray(weights, float)
    cap = t * s * (1.0 + rel)
    lo = -cap if lower is None else np.maximum(-cap, np.broadcast_to(lower, (n,)))
    hi = cap if upper is None else np.minimum(cap, np.broadcast_to(upper, (n,)))
    return qp_box_norm(j, w, lo, hi)


def qp_box_norm(j, w, lower, upper, scales=None):
    """``min sum (tau_i / c_i)^2`` s.t. ``j tau = w``, ``lower <= tau <= upper`` (HiGHS's QP
    through highspy, cvxopt where HiGHS gives up); None if neither finds an optimum."""
    import highspy

    j = np.asarray(j, float)
    m, n = j.shape
    c = np.ones(n) if scales is None else np.asarray(scales, float)
    # tau at unit magnitude (both solvers' tolerances are absolute)
    sc = float(np.abs(np.linalg.pinv(j) @ np.asarray(w, float)).max()) or 1.0
    w = np.asarray(w, float) / sc
    lo = np.broadcast_to(np.asarray(lower, float), (n,)) / sc
    hi = np.broadcast_to(np.asarray(upper, float), (n,)) / sc
    h = highspy.Highs()
    h.setOptionValue("output_flag", False)
    h.setOptionValue("time_limit", 5.0)  # HiGHS's QP can stall on a degenerate face
    for opt in ("primal_feasibility_tolerance", "dual_feasibility_tolerance"):
        h.setOptionValue(opt, 1e-10)
    inf = highspy.kHighsInf
    lp = highspy.HighsLp()
    lp.num_col_, lp.num_row_ = n, m
    lp.col_cost_ = np.zeros(n)
    lp.col_lower_ = np.where(np.isfinite(lo), lo, -inf)
    lp.col_upper_ = np.where(np.isfinite(hi), hi, inf)
    lp.row_lower_ = lp.row_upper_ = np.asarray(w, float)
    lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
    lp.a_matrix_.start_ = np.arange(0, m * n + 1, m, dtype=np.int32)
    lp.a_matrix_.index_ = np.tile(np.arange(m, dtype=np.int32), n)
    lp.a_matrix_.value_ = np.ascontiguousarray(j.T).ravel()
    h.passModel(lp)
    hess = highspy.HighsHessian()
    hess.dim_ = n
    hess.format_ = highspy.HessianFormat.kTriangular
    hess.start_ = np.arange(n + 1, dtype=np.int32)
    hess.index_ = np.arange(n, dtype=np.int32)
    hess.value_ = 2.0 / c**2
    h.passHessian(hess)
    h.run()
    if h.getModelStatus() == highspy.HighsModelStatus.kOptimal:
        return np.asarray(h.getSolution().col_value, float) * sc
    x = _cvxopt_min_norm(j, w, lo, hi, c)
    return None if x is None else x * sc


def _cvxopt_min_norm(j, w, lo, hi, c):
    """The same QP by cvxopt's interior-point solver (where HiGHS's active set gives up)."""
    from cvxopt import matrix, solvers

    m, n = j.shape
    fin_lo, fin_hi = np.isfinite(lo), np.isfinite(hi)
    G = np.vstack([np.eye(n)[fin_hi], -np.eye(n)[fin_lo]])
    h = np.r_[hi[fin_hi], -lo[fin_lo]]
    opts = {"show_progress": False, "abstol": 1e-13, "reltol": 1e-13, "feastol": 1e-13}
    res = solvers.qp(
        matrix(np.diag(2.0 / c**2)),
        matrix(np.zeros(n)),
        matrix(G),
        matrix(h),
        matrix(np.asarray(j, float)),
        matrix(np.asarray(w, float)),
        options=opts,
    )
    if res["status"] not in ("optimal", "unknown") or res["x"] is None:
        return None
    return np.asarray(res["x"], float).ravel()
