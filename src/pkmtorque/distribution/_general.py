"""The general exact min-max solver for one configuration (any r, bounds, degeneracy).

It backs the vectorised closed forms of :mod:`.minmax` wherever they do not apply (bounded
r >= 2, degenerate optimal faces, a failed certificate). Steps, all in units scaled so that
``max |pinv(j) w| = 1``:

1. Bounds: the smallest achievable violation, ``min v`` s.t. ``lower - v <= a + N c <= upper + v``
   (HiGHS); above tolerance the sample is infeasible and the answer is that point, clipped.
2. The optimal weighted peak t* by the LP ``min t`` s.t. ``j tau = w``, ``|tau_i| <= t s_i``,
   ``lower <= tau <= upper`` (HiGHS dual simplex, feasibility tolerances 1e-10), posed in the
   weighted variables ``tau_i / s_i`` so that the tolerances do not depend on the weights.
   Its duals give the certificate:
   ``lower_bound = (w.y - sum h(mu)) / ||W (j^T y - mu)||_1``, evaluated from the data, so
   the optimality of the result does not rest on trusting HiGHS.
3. The minimum 2-norm optimal point: with ``tau = a + N c``, ``a = pinv(j) w`` orthogonal to the
   orthonormal null basis N, ``||tau||^2 = ||a||^2 + ||c||^2``, so this is the least-distance
   problem ``min ||c||`` over the optimal face ``{c : |a + N c| <= t* s, bounds}`` — solved
   *exactly* (finite active set) by Lawson & Hanson's LDP-via-NNLS reduction (Solving Least
   Squares Problems, ch. 23) with ``scipy.optimize.nnls``. The face is widened by 1e-12
   of t* (wider on retry if rounding leaves it empty), and the NNLS point is polished by a
   minimum-norm solve on its active constraints.
4. ``unique``: the constraints active at that point (within 1e-9 relative) pin it down exactly
   when their normals positively span the null-space coordinates (rank r and a strictly
   positive combination summing to zero, tested with NNLS).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# scipy.optimize is imported where it is used: it costs ~0.5 s, which every command-line call
# would pay (the command line reads the method registry to build its help)

_HIGHS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}
_FACE_RTOL = 1e-12
_ACTIVE_RTOL = 1e-9


@dataclass
class OneResult:
    """Result for one configuration (unscaled units)."""

    tau: np.ndarray
    lower_bound: float
    unique: bool
    violation: float  # 0 when feasible
    feasible: bool


def dual_bound_one(j, w, y, mu, lo, hi, s) -> float:
    """Weak-duality lower bound for one configuration (see ``_linalg.dual_bound``)."""
    # a multiplier on an absent bound (rounding noise of the LP duals) would make the bound
    # -inf; zero is as valid a choice there (the bound holds for any mu)
    mu = np.where(((mu > 0) & ~np.isfinite(hi)) | ((mu < 0) & ~np.isfinite(lo)), 0.0, mu)
    lam = j.T @ y - mu
    with np.errstate(invalid="ignore"):
        h = np.where(mu > 0, hi * mu, np.where(mu < 0, lo * mu, 0.0)).sum()
    den = float(np.abs(lam) @ s)
    if not den > 0:
        return 0.0
    v = (float(w @ y) - h) / den
    return max(v, 0.0) if np.isfinite(v) else 0.0


def _ldp(A: np.ndarray, b: np.ndarray) -> np.ndarray | None:
    """Exact ``argmin ||c||`` s.t. ``A c <= b`` (Lawson-Hanson LDP via NNLS); None if empty."""
    r = A.shape[1]
    nr = np.linalg.norm(A, axis=1)
    flat = nr < 1e-14
    if np.any(b[flat] < -1e-12):
        return None
    A, b, nr = A[~flat], b[~flat], nr[~flat]
    if A.shape[0] == 0:
        return np.zeros(r)
    G, h = -A / nr[:, None], -b / nr
    E = np.vstack([G.T, h[None, :]])
    f = np.zeros(r + 1)
    f[r] = 1.0
    from scipy.optimize import nnls

    u, _ = nnls(E, f, maxiter=50 * E.shape[1])
    rho = E @ u - f
    if not -rho[r] > 1e-13:
        return None
    c = -rho[:r] / rho[r]
    # polish: the passive set of the NNLS is the active set of the LDP, and c is the minimum
    # norm solution of those constraints as equalities. NNLS rounding is absolute in the
    # scale of the largest b_i; this solve satisfies each active row to its own precision,
    # which matters for rows of tiny weight (b_i ~ t s_i)
    act = u > 0
    if act.any():
        c2 = np.linalg.lstsq(G[act], h[act], rcond=None)[0]
        if np.max(h - G @ c2) <= max(np.max(h - G @ c), 0.0):
            c = c2
    # NNLS can miss an (almost) empty set when the b_i differ by orders of magnitude: check
    if np.any(h - G @ c > 1e-9 * (np.abs(h) + np.linalg.norm(c))):  # G c >= h
        return None
    return c


def _positively_spanning(B: np.ndarray) -> bool:
    """Whether the rows of B (K, r) positively span R^r."""
    r = B.shape[1]
    nb = np.linalg.norm(B, axis=1)
    B, nb = B[nb > 1e-14], nb[nb > 1e-14]
    if B.shape[0] <= r:
        return False
    Bn = B / nb[:, None]
    if np.linalg.matrix_rank(Bn, tol=1e-9) < r:
        return False
    # a combination with all coefficients >= 1 summing to zero: lambda = 1 + u, u >= 0
    from scipy.optimize import nnls

    _, res = nnls(Bn.T, -Bn.sum(axis=0), maxiter=50 * Bn.shape[0])
    return res <= 1e-9 * Bn.shape[0]


def solve_one(j, w, lo, hi, s, has_bounds: bool) -> OneResult:
    """Exact minimum of ``max |tau_i|/s_i`` s.t. ``j tau = w``, ``lo <= tau <= hi``.

    Args:
        j: (m, n), full row rank (checked by the caller).
        w: (m,) [N, N·m].
        lo, hi: (n,) bounds, ±inf where absent [N·m or N].
        s: (n,) positive weights.
        has_bounds: whether any bound is finite.
    """
    from scipy.optimize import linprog

    m, n = j.shape
    r = n - m
    u, sv, vt = np.linalg.svd(j)
    a0 = vt[:m].T @ ((u.T @ w) / sv)
    Nb = vt[m:].T
    ts = float(np.max(np.abs(a0)))
    if ts == 0.0:  # w = 0: tau = 0 is optimal unless the bounds exclude it
        ts = 1.0
    a, w1, lo1, hi1 = a0 / ts, w / ts, lo / ts, hi / ts
    fin_lo, fin_hi = np.isfinite(lo1), np.isfinite(hi1)

    if has_bounds:
        # min v s.t. N c - v <= hi - a, -N c - v <= a - lo, v >= 0
        A = np.vstack(
            [np.c_[Nb[fin_hi], -np.ones(fin_hi.sum())], np.c_[-Nb[fin_lo], -np.ones(fin_lo.sum())]]
        )
        bb = np.r_[hi1[fin_hi] - a[fin_hi], a[fin_lo] - lo1[fin_lo]]
        cost = np.r_[np.zeros(r), 1.0]
        res = linprog(
            cost,
            A_ub=A,
            b_ub=bb,
            bounds=[(None, None)] * r + [(0, None)],
            method="highs",
            options=_HIGHS,
        )
        scale = max(1.0, float(np.max(np.abs(np.r_[lo1[fin_lo], hi1[fin_hi]]), initial=0.0)))
        if res.status == 0 and res.fun > 1e-9 * scale:
            tv = a + Nb @ res.x[:r]
            viol = float(np.max(np.maximum(lo1 - tv, tv - hi1)))
            # clip in the caller's units: (lo / ts) * ts may round past lo
            return OneResult(np.clip(tv * ts, lo, hi), np.nan, False, viol * ts, False)
        cfeas = res.x[:r] if res.status == 0 else np.zeros(r)
    # min t s.t. j tau = w, |tau_i| <= s_i t, lo <= tau <= hi, posed in the weighted variables
    # x = tau / (s g) with g = max|pinv(j S) w| ~ t*: HiGHS's absolute tolerances then act on
    # O(1) numbers whatever the spread of the weights (in tau they would be ~1e-10 / s_i)
    js = j * s
    us, svs, vts = np.linalg.svd(js, full_matrices=False)
    g = float(np.max(np.abs(vts.T @ ((us.T @ w1) / svs))))
    if not (g > 0 and np.isfinite(g)):
        g = 1.0
    sg = s * g
    A_ub = np.block([[np.eye(n), -np.ones((n, 1))], [-np.eye(n), -np.ones((n, 1))]])
    bnds = [
        (None if not np.isfinite(x) else x, None if not np.isfinite(y) else y)
        for x, y in zip(lo1 / sg, hi1 / sg)
    ] + [(0, None)]
    res = linprog(
        np.r_[np.zeros(n), 1.0],
        A_ub=A_ub,
        b_ub=np.zeros(2 * n),
        A_eq=np.c_[js, np.zeros(m)],
        b_eq=w1 / g,
        bounds=bnds,
        method="highs",
        options=_HIGHS,
    )
    if res.status == 0:
        t_h = float(res.fun) * g
        y = np.asarray(res.eqlin.marginals)
        mu = -(np.asarray(res.lower.marginals) + np.asarray(res.upper.marginals))[:n] / s
        lb = dual_bound_one(j, w1, y, mu, lo1, hi1, s)
        c_h = Nb.T @ (res.x[:n] * sg - a)
        # the face search starts from the certified value when it is the tighter one
        t_f = lb if 0.0 < lb <= t_h else t_h
    else:  # only on the feasibility boundary; start from the feasibility point
        c_h = cfeas if has_bounds else np.zeros(r)
        t_h = t_f = float(np.max(np.abs(a + Nb @ c_h) / s))
        lb = 0.0
    qmax = float(np.max(np.abs(a) / s))
    # relative to t: max|a_i|/s_i grows like 1/min(s) and would widen the face far beyond
    # rounding for unequal weights; a too-narrow start only costs a retry below
    slack = _FACE_RTOL * (t_f if t_f > 0 else qmax)
    c = None
    for _ in range(6):
        tc = t_f + slack
        A = np.vstack([Nb, -Nb, Nb[fin_hi], -Nb[fin_lo]])
        bb = np.r_[tc * s - a, tc * s + a, hi1[fin_hi] - a[fin_hi], a[fin_lo] - lo1[fin_lo]]
        c = _ldp(A, bb)
        if c is not None:
            break
        slack *= 100.0
    if c is None:
        c, tc = c_h, t_h
        A = np.vstack([Nb, -Nb, Nb[fin_hi], -Nb[fin_lo]])
        bb = np.r_[tc * s - a, tc * s + a, hi1[fin_hi] - a[fin_hi], a[fin_lo] - lo1[fin_lo]]
    tau = np.clip((a + Nb @ c) * ts, lo, hi)
    gap_row = bb - A @ c
    act_tol = _ACTIVE_RTOL * max(tc * float(np.max(s)), qmax, 1e-300)
    unique = _positively_spanning(A[gap_row <= act_tol])
    return OneResult(tau, lb * ts, bool(unique), 0.0, True)
