"""The exact min-max engine for a batch: any r, with or without bounds, certified.

Every configuration is one small LP in the efforts themselves, built for the whole batch
with numpy (only the solver call loops, :mod:`._solvers`):

* min-max, in ``x = tau / (s sigma)``: ``min t`` s.t. ``(j S) x = w / sigma``, ``|x_i| <= t``,
  ``lower <= s sigma x <= upper`` — the LP of Choi, Seo & Lee's min-max problem;
* the tie-break, in ``v = tau / sigma``: ``min ||v||^2`` over the optimal set widened by 1e-11
  of t*, ``|v_i| <= t* s_i (1 + 1e-11)`` and the bounds (a strictly convex QP,
  :func:`._leastnorm.least_norm_qp`);
* where the bounds admit no solution, the least violation (:func:`._leastnorm.least_violation`).

Each configuration is normalised first (:mod:`._batch`: rows of j to unit norm, ``sigma`` a
lower bound of the optimum from the data), so that the solver's absolute tolerances act on
O(1) numbers whatever the scale of j, w and the bounds: the answers are invariant under
scaling the data.

Why DAQP (Arnström, Bemporad & Axehill 2022), in the efforts rather than null-space
coordinates: the dual active-set method ends on a working set whose equations it solved
exactly, and its multipliers name that set; so every LP answer is *polished* (the working set
solved again from the data as a square system, primal and dual) and *checked*: the point must
hold ``j tau = w`` and the bounds (:func:`._batch.primal_ok`), the objective is recomputed from
tau, the dual lower bound from the raw data and the polished multipliers (``y`` for
``j tau = w``, ``mu`` for the bounds, :func:`._batch.dual_bound_rows`), and the multipliers
must keep their sides. The per-call cost (about 5-15 us for 6 x 8 to 6 x 12) is mostly the
wrapper's; in the efforts no null-space basis is needed, so one formulation serves the batch
and the single call (:mod:`.minmax_single`) alike. HiGHS costs 0.4-3 ms per call here (model
setup dominates these tiny LPs) and is kept as the last resort. Configurations whose LP DAQP
does not settle (j near singular: its equality rows nearly dependent) are solved again in
null-space coordinates (:mod:`._reduced`, no equality rows), which also tells an infeasible
configuration from a hard one. An answer DAQP calls optimal whose certificate does not close
(seen at cond(j) ~ 1e5-1e7, 1-17 % above the optimum, or where ``sigma`` misjudged the optimum
by 1e4) is solved again (:func:`_settle`): scaled by its own peak, in null-space coordinates,
and where still more than 1e-4 off, by HiGHS; the best answer and the best bound are kept.

``unique``: a polished vertex whose pinned rows all carry strictly positive multipliers (each
at least 1e-6 of their sum) is the only optimal point (complementary slackness pins every
optimum to that nonsingular working set). Otherwise the tie-break runs and the optimal face at
its point is tested directly: it is a single point when the columns of j not at an active
constraint are independent and no direction in the null space of j leaves the active ones
(an LP over the feasible directions, value 0).
"""

from __future__ import annotations

import functools

import numpy as np

from ._batch import (
    ACTIVE,
    FEAS,
    SUPPORT,
    Solved,
    chunks,
    closes,
    dual_bound_rows,
    effort_scale,
    primal_ok,
    ratio,
    unit_rows,
)
from ._leastnorm import least_norm, least_norm_qp, least_violation
from ._reduced import minmax_reduced
from ._solvers import BIG, INFEASIBLE, daqp_loop, linprog_solve

__all__ = ["Solved", "minmax", "least_norm", "least_violation", "dual_bound_rows"]

_EPS_FACE = 1e-11  # widening of the optimal set for the tie-break (relative to t*)
_HIGHS_GAP = 1e-4  # relative certificate gap beyond which _settle asks HiGHS


# --------------------------------------------------------------------------------------------
# helpers


# --------------------------------------------------------------------------------------------
# min-max


def minmax(j, w, s, lo, hi, tol: float, _retry: bool = True) -> Solved:
    """The exact min-max distribution of every configuration (see the module docstring).

    Args:
        j: (K, m, n) full row rank; w: (K, m) [N, N·m]; s: (n,) positive weights;
        lo, hi: (n,) or (K, n) bounds with +-inf [N·m or N]; tol: relative optimality
        tolerance of the certificate check.
    """
    K, _, n = j.shape
    out = Solved.empty(K, n)
    lo, hi = np.broadcast_to(lo, (K, n)), np.broadcast_to(hi, (K, n))
    # w = 0 with 0 inside the bounds: tau = 0 is the optimum exactly (peak 0, the only point);
    # the LP would be scaled by the bounds alone and judge its rounding (1e-17) against a
    # peak of zero
    zero = ~w.any(axis=1) & (lo <= 0).all(axis=1) & (hi >= 0).all(axis=1)
    out.lower_bound[zero], out.unique[zero], out.checked[zero] = 0.0, True, True
    rest = np.flatnonzero(~zero)
    for c in chunks(rest.size):
        k = c if rest.size == K else rest[c]  # slices (views) where no row is zero
        out.put(k, _minmax_chunk(j[k], w[k], s, lo[k], hi[k], tol))
    if _retry:
        _settle(out, j, w, s, lo, hi, tol)
    # a violation within rounding of zero: feasible after all; solve again with the bounds
    # widened by it (the clipped answer would miss j tau = w by that much)
    near = ~out.feasible & (out.violation <= FEAS * np.abs(out.tau).max(axis=1, initial=0))
    if _retry and near.any():
        k = np.flatnonzero(near)
        v = 2.0 * out.violation[k, None]
        again = minmax(j[k], w[k], s, lo[k] - v, hi[k] + v, tol, _retry=False)
        again.tau = np.clip(again.tau, lo[k], hi[k])
        out.put(k, again)
    return out


def _settle(out: Solved, j, w, s, lo, hi, tol) -> None:
    """Answers whose certificate does not close (DAQP stopped at a point its tolerances took
    for optimal: seen where cond(j) ~ 1e5, or where the scale of the optimum was misjudged by
    1e4) solved again, in place: the same LP scaled by the answer's own peak (then O(1)), in
    null-space coordinates, and by HiGHS, until one closes; each configuration keeps its best
    answer and the best of the valid dual bounds."""
    k = np.flatnonzero(out.feasible & ~out.checked & np.isfinite(out.lower_bound))
    for route in ("rescaled", "reduced", "highs"):
        if route == "highs":  # only answers clearly off: near cond(j) ~ 1e10 no method
            # certifies to 1e-9 in double precision, and HiGHS costs a millisecond each
            gap = 1.0 - out.lower_bound[k] / (np.abs(out.tau[k]) / s).max(axis=1)
            k = k[gap > _HIGHS_GAP]
        if not k.size:
            return
        peak = (np.abs(out.tau[k]) / s).max(axis=1)
        if route == "reduced":
            new = minmax_reduced(j[k], w[k], s, lo[k], hi[k], tol)
        else:
            sig = np.where(peak > 0, peak, 1.0)
            new = _minmax_chunk(j[k], w[k], s, lo[k], hi[k], tol, sig, highs=route == "highs")
        valid = new.feasible & np.isfinite(new.lower_bound)
        lb = np.fmax(out.lower_bound[k], np.where(valid, new.lower_bound, np.nan))
        better = valid & ((np.abs(new.tau) / s).max(axis=1) <= peak)
        out.put(k[better], new.take(better))
        out.lower_bound[k] = lb
        obj = (np.abs(out.tau[k]) / s).max(axis=1)
        out.checked[k] = closes(obj, lb, tol)
        k = k[~out.checked[k]]


def _minmax_chunk(j, w, s, lo, hi, tol, sig=None, highs: bool = False) -> Solved:
    """One chunk of :func:`minmax`; ``sig`` a per-configuration scale of the optimum (default
    the cheap lower bound of :func:`._batch.effort_scale`). What DAQP does not settle here goes to
    the null-space formulation (:mod:`._reduced`), and what that does not settle to HiGHS."""
    K, m, n = j.shape
    nv = n + 1
    bounded = bool(np.isfinite(lo).any() or np.isfinite(hi).any())
    ns = n if bounded else 0  # simple bounds on x only where there are bounds (DAQP is faster)
    Aeq, weq, rho = unit_rows(j * s, w)
    if sig is None:
        sig = effort_scale(Aeq, weq, lo, hi, s)
    xs = s * sig[:, None]  # tau = x * xs
    r1, r2 = ns + m, ns + m + n
    nc = r2 + n
    Af = np.empty((K, nc, nv))
    Af[:] = _template(m, n, ns)  # the constant rows, then each configuration's j
    Af[:, ns:r1, :n] = Aeq
    bu, bl = np.empty((K, nc)), np.empty((K, nc))
    if bounded:
        bu[:, :n], bl[:, :n] = ratio(hi, xs, BIG), ratio(lo, xs, -BIG)
    bu[:, ns:r1] = bl[:, ns:r1] = weq / sig[:, None]
    bu[:, r1:r2], bl[:, r1:r2] = 0.0, -BIG
    bu[:, r2:], bl[:, r2:] = BIG, 0.0
    sense = np.zeros(nc, np.int32)
    sense[ns:r1] = 5
    f = np.zeros(nv)
    f[n] = 1.0

    if highs:  # the last resort of _settle: HiGHS, its multipliers from the active rows
        X, L, F = np.zeros((K, nv)), np.zeros((K, nc)), np.full(K, -1)
        for i in range(K):
            x, _ = linprog_solve(f, Af[i, ns:], bu[i], bl[i])
            if x is not None:
                X[i], L[i], F[i] = x, _multipliers(Af[i], bu[i], bl[i], x, f), 1
    else:
        X, L, F = daqp_loop(None, f, Af[:, ns:], bu, bl, sense)
    X, L, basic, ws = _polish(Af, bu, bl, X, L, F >= 0, m, ns)
    opt = (F >= 0) & primal_ok(j, w, X[:, :n] * xs, lo, hi)
    # DAQP did not settle, found the bounds infeasible, or claims an optimum its point does
    # not support: the null-space formulation tells infeasible from hard, HiGHS the rest
    hard = np.flatnonzero(~opt)
    red = None
    if hard.size:  # the same problem in null-space coordinates (no equality rows)
        red = _reduced_answers(j[hard], w[hard], s, lo[hard], hi[hard], tol, F[hard])
        # last resort, HiGHS: where no formulation gave an optimum (an uncertified one at
        # cond(j) ~ 1e10 stays: no double-precision method certifies it to 1e-9)
        for i in np.flatnonzero(np.isnan(red.lower_bound) & red.feasible):
            k = hard[i]
            x, _ = linprog_solve(f, Af[k, ns:], bu[k], bl[k])
            if (
                x is not None
                and primal_ok(
                    j[k : k + 1], w[k : k + 1], x[None, :n] * xs[k], lo[k : k + 1], hi[k : k + 1]
                )[0]
            ):
                X[k], L[k], opt[k] = x, _multipliers(Af[k], bu[k], bl[k], x, f), True
        basic &= opt

    out = Solved.empty(K, n)
    k = np.flatnonzero(opt)
    if k.size:
        tau = np.clip(X[k, :n] * xs[k], lo[k], hi[k])  # within rounding of the bounds: exactly
        y, mu = -L[k, ns:r1] / rho[k], L[k, :n] / s if bounded else None
        lb = dual_bound_rows(j[k], w[k], y, mu, lo[k], hi[k], s)
        obj = (np.abs(tau) / s).max(axis=1)
        # every pinned row of the working set binding (even one multiplier at zero leaves a
        # direction along which the optimum can move)
        ne = np.where(ws[k], np.abs(L[k]), 0.0)
        share = ~ws[k] | (ne >= SUPPORT * ne.sum(axis=1, keepdims=True))
        out.tau[k], out.lower_bound[k] = tau, lb
        out.unique[k] = basic[k] & share.all(axis=1)
        out.checked[k] = closes(obj, lb, tol)
        tie = k[~out.unique[k]]
        if tie.size:  # the optimal set may be more than a point: its minimum-norm point
            t_hat = (np.abs(out.tau[tie]) / xs[tie]).max(axis=1)
            t, u, ok = _tie_break(j[tie], w[tie], s, lo[tie], hi[tie], sig[tie], t_hat)
            out.tau[tie[ok]] = t[ok]
            out.unique[tie] = u & ok
    if red is not None:  # the null-space answers, where HiGHS did not replace them
        keep = ~opt[hard]
        out.put(hard[keep], red.take(keep))
    return out


def _reduced_answers(j, w, s, lo, hi, tol, flags) -> Solved:
    """:func:`._reduced.minmax_reduced` for the configurations DAQP did not settle in the
    efforts; those it proved infeasible are confirmed by the least-violation LP alone, in the
    efforts too (:func:`._leastnorm.least_violation`: one LP instead of two, no SVD), and
    only where that finds no violation after all (j near singular) solved as min-max again."""
    out = Solved.empty(len(j), j.shape[2])
    inf = np.flatnonzero(flags == INFEASIBLE)
    if inf.size:  # in the efforts (no SVD; null-space coordinates where j tau = w is missed)
        lv = least_violation(j[inf], w[inf], lo[inf], hi[inf])
        done = ~lv.feasible
        out.put(inf[done], lv.take(done))
        rest = np.setdiff1d(np.arange(len(j)), inf[done])
    else:
        rest = np.arange(len(j))
    if rest.size:
        out.put(rest, minmax_reduced(j[rest], w[rest], s, lo[rest], hi[rest], tol))
    return out


@functools.lru_cache(maxsize=64)
def _template(m: int, n: int, ns: int) -> np.ndarray:
    """The constant rows of the min-max LP (simple bounds on x if ns, |x_i| <= t)."""
    nv, r1 = n + 1, ns + m
    r2 = r1 + n
    T = np.zeros((r2 + n, nv))
    i = np.arange(n)
    T[i[:ns], i[:ns]] = 1.0
    T[r1 + i, i] = T[r2 + i, i] = 1.0
    T[r1:r2, n], T[r2:, n] = -1.0, 1.0
    T.flags.writeable = False
    return T


def _multipliers(Af, bu, bl, x, f) -> np.ndarray:
    """Least-squares multipliers on the constraints active at x (one configuration); any
    multipliers give a valid dual bound, these a tight one where x is optimal."""
    v = Af @ x
    tol = ACTIVE * max(1.0, float(np.abs(x).max()))
    act = (v >= bu - tol) | (v <= bl + tol)
    lam = np.zeros(bu.size)
    if act.any():
        lam[act] = np.linalg.lstsq(Af[act].T, -f, rcond=None)[0]
    return lam


def _polish(Af, bu, bl, X, L, sel, m, ns):
    """Solve each selected min-max working set again, primal and dual, from the data.

    A square working set holds the m rows ``(j S) x = w`` and r + 1 rows each pinning one
    coordinate, ``x_i = beta_i - c_i t`` (``c_i = -+1`` at the peak ``x_i = +-t``, 0 at a
    bound). Eliminating the pinned ones leaves an m x m system in (x_free, t), and its
    transpose gives the multipliers ``y`` of ``(j S) x = w`` (the others follow from them).

    Returns:
        X, L replaced by the polished values where the polish succeeded (square working set,
        each coordinate pinned at most once, the polished point feasible and the multipliers
        keeping their signs), that mask ("basic"), and the pinned rows of each working set.
    """
    K, nc, nv = Af.shape
    n = nv - 1
    r1, r2 = ns + m, ns + m + n
    basic = np.zeros(K, bool)
    ws = L != 0
    ws[:, ns:r1] = False  # the equality rows are always in: not "pinned" rows
    up, dn = ws[:, r1:r2], ws[:, r2:]
    bnd = ws[:, :n] if ns else np.zeros_like(up)
    pin = bnd.astype(np.int8) + up + dn
    ok = sel & (pin.sum(axis=1) == n + 1 - m) & (pin.max(axis=1) <= 1)
    if not ok.any() or m == 0:
        return X, L, basic, ws
    idx = slice(None) if ok.all() else np.flatnonzero(ok)  # a slice copies nothing
    A = Af[idx, ns:r1, :n]
    upk, dnk = up[idx], dn[idx]
    c = dnk.astype(float) - upk
    K2 = A.shape[0]
    beta = np.zeros((K2, n))
    if ns:
        bk = bnd[idx]
        beta = np.where(bk, np.where(L[idx, :n] > 0, bu[idx, :n], bl[idx, :n]), 0.0)
    free = np.argsort(pin[idx], axis=1, kind="stable")[:, : m - 1]  # the m - 1 free ones
    M = np.empty((K2, m, m))
    M[:, :, : m - 1] = np.take_along_axis(A, free[:, None, :], axis=2)
    M[:, :, m - 1] = -np.einsum("kij,kj->ki", A, c)
    rhs = bu[idx, ns:r1] - np.einsum("kij,kj->ki", A, beta)
    inv, okm = _inverse(M)  # one factorisation for the primal and the dual
    z = np.einsum("kij,kj->ki", inv, rhs)
    y = -inv[:, m - 1, :]  # M^T y = -e_m
    t = z[:, m - 1]
    x = beta - c * t[:, None]
    np.put_along_axis(x, free, z[:, : m - 1], axis=1)
    g = -np.einsum("kij,ki->kj", A, y)  # the multiplier of coordinate i's pinning row
    lam = np.zeros((K2, nc))
    lam[:, ns:r1] = y
    if ns:
        lam[:, :n] = g * bk
    lam[:, r1:r2] = g * upk
    lam[:, r2:] = g * dnk
    # the rows at the polished point from the structure (no product with Af), feasibility
    ax = np.einsum("kij,kj->ki", A, x)
    v = np.concatenate([x[:, :ns], ax, x - t[:, None], x + t[:, None]], axis=1)
    tol = FEAS * np.maximum(1.0, np.abs(x).max(axis=1, initial=np.abs(t).max()))
    feas = np.maximum(v - bu[idx], bl[idx] - v).max(axis=1) <= tol
    # and the multipliers keep the sides DAQP found
    sgn = np.sign(L[idx])
    sgn[:, ns:r1] = 0.0
    signs = (lam * sgn).min(axis=1) >= -FEAS * np.abs(lam).max(axis=1)
    good = okm & feas & signs
    rows = np.arange(K)[idx][good]
    X = X.copy()
    L = L.copy()
    X[rows, :n], X[rows, n] = x[good], t[good]
    L[rows] = lam[good]
    basic[rows] = True
    return X, L, basic, ws


def _inverse(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Batched inverse (K, p, p); ok False where M is singular or the inverse not finite."""
    try:
        inv = np.linalg.inv(M)
    except np.linalg.LinAlgError:
        inv = np.full(M.shape, np.nan)
        for k in range(M.shape[0]):
            try:
                inv[k] = np.linalg.inv(M[k])
            except np.linalg.LinAlgError:
                pass
    ok = np.isfinite(inv).all(axis=(1, 2))
    return np.nan_to_num(inv), ok


# --------------------------------------------------------------------------------------------
# the tie-break and the uniqueness test


def _tie_break(j, w, s, lo, hi, sig, t_hat):
    """Minimum 2-norm point of the optimal set; whether that set is a single point.

    Returns:
        tau (K, n), unique (K,), ok (K,) (the QP solved and its KKT conditions checked).
    """
    K, m, n = j.shape
    Aj, wj, _ = unit_rows(j, w)
    cap = (t_hat * (1.0 + _EPS_FACE))[:, None] * s
    vu = np.minimum(ratio(hi, sig[:, None], BIG), cap)
    vl = np.maximum(ratio(lo, sig[:, None], -BIG), -cap)
    vl = np.minimum(vl, vu)  # rounding of a bound at the cap
    V, ok = least_norm_qp(Aj, wj / sig[:, None], vl, vu)
    V = np.clip(V, vl, vu)
    tau = V * sig[:, None]
    ok &= primal_ok(j, w, tau, lo, hi)
    unique = _is_point(Aj, V, vl, vu) & ok
    return np.clip(tau, lo, hi), unique, ok


def _is_point(A, v, vl, vu) -> np.ndarray:
    """Whether ``{z : A z = A v, vl <= z <= vu}`` is the single point v (K,).

    True when the free columns (no active bound) of A are independent and no direction d in
    the null space of A moves off the active bounds (``min sum +-d_i`` over the feasible
    directions in the unit box is 0, an LP).
    """
    K, m, n = A.shape
    d = ACTIVE * np.maximum(
        np.abs(np.where(np.abs(vl) < BIG, vl, 0)), np.abs(np.where(np.abs(vu) < BIG, vu, 0))
    )
    d = np.maximum(d, ACTIVE * np.abs(v).max(axis=1, keepdims=True) * 1e-3)
    at_u, at_l = v >= vu - d, v <= vl + d
    free = ~(at_u | at_l)
    sv = np.linalg.svd(A * free[:, None, :], compute_uv=False)
    rank = (sv > 1e-9 * np.maximum(sv[:, :1], 1e-300)).sum(axis=1)
    point = rank == free.sum(axis=1)
    idx = np.flatnonzero(point & ~free.all(axis=1) & (free.sum(axis=1) < n))
    if idx.size:
        au, al = at_u[idx], at_l[idx]
        du = np.where(au, 0.0, 1.0)
        dl = np.where(al, 0.0, -1.0)
        cost = au.astype(float) - al.astype(float)
        zeros = np.zeros((idx.size, m))
        bu = np.concatenate([du, zeros], axis=1)
        bl = np.concatenate([dl, zeros], axis=1)
        sense = np.r_[np.zeros(n), np.full(m, 5)].astype(np.int32)
        D, _, F = daqp_loop(None, cost, np.ascontiguousarray(A[idx]), bu, bl, sense)
        val = (cost * D).sum(axis=1)
        point[idx] = (F >= 0) & (val >= -1e-7)
    return point


# --------------------------------------------------------------------------------------------
# least norm and least violation
