"""The compiled LP/QP back-ends, called once per configuration on data built vectorised.

The engine (:mod:`._engine`) builds every configuration's constraint matrices at once with
numpy; only the solver call loops here. Two back-ends:

* DAQP (Arnström, Bemporad & Axehill, "A dual active-set solver for embedded quadratic
  programming using recursive LDL^T updates", IEEE TAC 67(8), 2022; ``pip install daqp``):
  a dual active-set method for small dense LPs and QPs, ``min 0.5 x'Hx + f'x`` s.t.
  ``bl <= [I; A] x <= bu`` (the first entries of the bounds are simple bounds on x). Its
  per-call overhead is a few microseconds, its answers are exact solutions of the final
  working set (so they can be polished and checked), and it reports that working set through
  its multipliers. This is the engine.
* HiGHS (through ``scipy.optimize.linprog``, which keeps it silent): the last resort for a
  configuration DAQP does not settle with either of its two settings (cycling, an iteration
  limit). No bundled path reaches it (tested); its result is checked the same way.

Neither answer is trusted: the engine recomputes the objective from tau, a dual bound from the
data and the multipliers, and polishes on the active set.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "BIG",
    "DAQP_SETTINGS",
    "daqp_loop",
    "daqp_solve",
    "lapack_gesv",
    "lapack_gesdd",
    "linprog_solve",
    "OPTIMAL",
    "INFEASIBLE",
]

BIG = 1e30  # "no bound" for both back-ends (|b| >= 1e30 is infinite to DAQP and HiGHS)
OPTIMAL = 1
INFEASIBLE = -1

# Tolerances on data normalised to O(1) (the engine scales every configuration): primal
# feasibility to 1e-11 so that the working set is the true active set to rounding; the
# polish on that set then makes the answer exact.
DAQP_SETTINGS = {
    "primal_tol": 1e-11,
    "dual_tol": 1e-12,
    "zero_tol": 1e-14,
    "eta_prox": 1e-12,
    "iter_limit": 2000,
}
# the second try for a problem the first did not settle: looser pivoting, a smaller progress
# tolerance against stalling in degenerate LPs
_RETRY = {
    "primal_tol": 1e-10,
    "pivot_tol": 1e-6,
    "progress_tol": 1e-16,
    "eta_prox": 1e-14,
    "iter_limit": 10000,
}


def _daqp():
    import daqp  # compiled, quick to import; kept here so a missing wheel fails at use

    return daqp


def daqp_loop(
    H: np.ndarray | None,
    f: np.ndarray,
    A: np.ndarray,
    bu: np.ndarray,
    bl: np.ndarray,
    sense: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve K problems ``min 0.5 x'Hx + f'x`` s.t. ``bl <= [I; A] x <= bu`` with DAQP.

    Args:
        H: (nv, nv) shared Hessian, or ``None`` for LPs.
        f: (nv,) shared cost, or (K, nv).
        A: (K, rows, nv) constraint rows (C-contiguous per problem).
        bu, bl: (K, ns + rows) bounds; the first ``ns`` are simple bounds on x (ns <= nv).
        sense: (ns + rows,) int32 DAQP constraint types (0 inequality, 5 equality).

    Returns:
        x (K, nv), lam (K, ns + rows) DAQP multipliers (``H x + f + [I; A]' lam = 0``,
        positive where an upper bound is active, negative at a lower one, zero off the
        working set), both zero where DAQP found no optimum; flag (K,) DAQP exit flags (1 or
        2 optimal, -1 infeasible, others failures).
    """
    solve = _daqp().solve
    K, _, nv = A.shape
    X = np.zeros((K, nv))
    L = np.zeros(bu.shape)
    F = np.zeros(K, np.int64)
    shared = f.ndim == 1
    for k in range(K):
        x, _, flag, info = solve(
            H, f if shared else f[k], A[k], bu[k], bl[k], sense, **DAQP_SETTINGS
        )
        if flag < 0 and flag != INFEASIBLE:
            x, _, flag, info = solve(H, f if shared else f[k], A[k], bu[k], bl[k], sense, **_RETRY)
        F[k] = flag
        if flag >= 0:
            X[k] = x
            L[k] = info["lam"]
    return X, L, F


def linprog_solve(
    f: np.ndarray, A: np.ndarray, bu: np.ndarray, bl: np.ndarray
) -> tuple[np.ndarray | None, bool]:
    """One LP of :func:`daqp_loop`'s form solved by HiGHS (through ``scipy.optimize.linprog``).

    The last resort for a configuration DAQP does not settle twice (cycling, an iteration
    limit): silent, slow (about 1 ms) and, like DAQP's answers, polished and checked by the
    caller.

    Args:
        f: (nv,); A: (rows, nv); bu, bl: (ns + rows,) with the simple bounds first.

    Returns:
        (x, infeasible): the primal solution or ``None``, and whether HiGHS proved the problem
        infeasible.
    """
    from scipy.optimize import linprog  # ~0.5 s to import: only here

    rows, nv = A.shape
    ns = bu.size - rows
    xl, xu = np.full(nv, -np.inf), np.full(nv, np.inf)
    xl[:ns], xu[:ns] = bl[:ns], bu[:ns]
    rl, ru = bl[ns:], bu[ns:]
    eq = rl == ru
    up, lo = ~eq & (ru < BIG), ~eq & (rl > -BIG)

    def none(x):
        return [None if abs(v) >= BIG else float(v) for v in x]

    res = linprog(
        f,
        A_ub=np.vstack([A[up], -A[lo]]),
        b_ub=np.r_[ru[up], -rl[lo]],
        A_eq=A[eq] if eq.any() else None,
        b_eq=rl[eq] if eq.any() else None,
        bounds=list(zip(none(xl), none(xu))),
        method="highs",
        options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10},
    )
    if res.status == 2:
        return None, True
    return (np.asarray(res.x, float) if res.status == 0 else None), False


# One call each, for the single-configuration routes (:mod:`.minmax_single`,
# :mod:`._single_violation`), where a microsecond counts: each binds its library function on
# first use, so that importing the package pays for neither DAQP nor scipy.linalg; callers
# reach them as ``_solvers.daqp_solve`` (a module attribute: the bound function after that).
def daqp_solve(*args, **kwargs):  # noqa: F811 (it rebinds itself on first use)
    """``daqp.solve``."""
    global daqp_solve
    daqp_solve = _daqp().solve
    return daqp_solve(*args, **kwargs)


def lapack_gesv(a, b):  # noqa: F811
    """LAPACK ``dgesv`` (scipy's binding): ``(lu, piv, x, info)``."""
    from scipy.linalg import lapack

    global lapack_gesv
    lapack_gesv = lapack.dgesv
    return lapack_gesv(a, b)


def lapack_gesdd(a):  # noqa: F811
    """LAPACK ``dgesdd`` (scipy's binding): ``(u, s, vt, info)``."""
    from scipy.linalg import lapack

    global lapack_gesdd
    lapack_gesdd = lapack.dgesdd
    return lapack_gesdd(a)
