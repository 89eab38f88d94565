"""The general exact engine: min-max, least-norm and least-violation distributions of a batch.

Every configuration is one small LP or QP in the efforts themselves, built for the whole
batch with numpy (only the solver call loops, :mod:`._solvers`):

* min-max, in ``x = tau / (s sigma)``: ``min t`` s.t. ``(j S) x = w / sigma``, ``|x_i| <= t``,
  ``lower <= s sigma x <= upper`` — the LP of Choi, Seo & Lee's min-max problem, any r,
  with or without bounds;
* the tie-break, in ``v = tau / sigma``: ``min ||v||^2`` over the optimal set widened by 1e-11
  of t*, ``|v_i| <= t* s_i (1 + 1e-11)`` and the bounds (a strictly convex QP);
* least norm (``minnorm``, ``weighted``, ``smooth``): ``min ||tau / c||^2`` s.t. ``j tau = w``
  and box bounds;
* least violation, where the bounds admit no solution: ``min v`` s.t. ``j tau = w``,
  ``lower - v <= tau <= upper + v``.

Each configuration is normalised first (rows of j to unit norm, ``sigma`` a lower bound of the
optimum from the data, so that the solver's absolute tolerances act on O(1) numbers whatever
the scale of j, w and the bounds: the answers are invariant under scaling the data).

Why DAQP, in the efforts rather than null-space coordinates: the dual active-set method ends
on a working set whose equations it solved exactly, and its multipliers name that set; so
every LP answer is *polished* (the working set solved again as a square system, primal and
dual) and *checked*: the objective is recomputed from tau, the dual lower bound from the raw
data and the polished multipliers (``y`` for ``j tau = w``, ``mu`` for the bounds, see
:func:`dual_bound_rows`), primal feasibility and the signs of the multipliers. The per-call
cost (about 5-15 us for 6 x 8 to 6 x 12) is mostly the wrapper's; in the efforts no null-space
basis is needed, so one formulation serves the batch and the single call alike. HiGHS (an
interior simplex) costs about 1 ms per call here and is kept as the last resort.

``unique``: a polished vertex whose working set carries strictly positive multipliers (each
at least 1e-6 of their sum) is the only optimal point (complementary slackness pins every
optimum to that nonsingular working set). Otherwise the tie-break runs and the optimal face at
its point is tested directly: it is a single point when the columns of j not at an active
constraint are independent and no direction in the null space of j leaves the active ones
(an LP over the feasible directions, value 0).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ._boxnorm import box_least_norm
from ._solvers import BIG, daqp_loop, linprog_solve

__all__ = ["Solved", "minmax", "least_norm", "least_violation", "dual_bound_rows"]

_CHUNK = 2048  # configurations per vectorised build (bounds the memory of the matrices)
_EPS_FACE = 1e-11  # widening of the optimal set for the tie-break (relative to t*)
_SUPPORT = 1e-6  # a multiplier below this share of their sum counts as not binding
_ACTIVE = 1e-9  # relative distance within which a constraint counts as active
_FEAS = 1e-9  # relative primal tolerance of the checks (data normalised to O(1))


@dataclass(eq=False)
class Solved:
    """Per-configuration answers of the engine (batch axis first).

    Attributes:
        tau: (K, n) efforts [N·m or N], clipped into the bounds where infeasible.
        lower_bound: (K,) dual bound on the optimal weighted peak (NaN where infeasible).
        unique: (K,) whether the optimal set is a single point.
        violation: (K,) the smallest achievable bound violation where infeasible, else 0.
        feasible: (K,) whether some tau meets j tau = w and the bounds.
        checked: (K,) whether the answer passed the independent checks.
    """

    tau: np.ndarray
    lower_bound: np.ndarray
    unique: np.ndarray
    violation: np.ndarray
    feasible: np.ndarray
    checked: np.ndarray

    @classmethod
    def empty(cls, K: int, n: int) -> Solved:
        return cls(
            np.zeros((K, n)),
            np.full(K, np.nan),
            np.zeros(K, bool),
            np.zeros(K),
            np.ones(K, bool),
            np.zeros(K, bool),
        )

    def take(self, rows) -> Solved:
        """The configurations ``rows`` as a new :class:`Solved`."""
        return Solved(*(getattr(self, f)[rows] for f in Solved.__dataclass_fields__))

    def put(self, rows, other: Solved) -> None:
        for name in ("tau", "lower_bound", "unique", "violation", "feasible", "checked"):
            getattr(self, name)[rows] = getattr(other, name)


# --------------------------------------------------------------------------------------------
# helpers


def _rows(j: np.ndarray, w: np.ndarray):
    """j and w with the rows of j scaled to unit norm, and the norms (K, m)."""
    rho = np.sqrt(np.einsum("kij,kij->ki", j, j))
    rho = np.where(rho > 0, rho, 1.0)
    return j / rho[..., None], w / rho, rho


def _scale(A: np.ndarray, b: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """``|b|^2 / ||A^T b||_1``, a lower bound of ``min ||x||_inf`` s.t. ``A x = b`` (K,)."""
    g = np.abs(np.einsum("kij,ki->kj", A, b)).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (b * b).sum(axis=1) / g
    return np.where((t > 0) & np.isfinite(t), t, fallback)


def _bound_scale(lo: np.ndarray, hi: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Where w = 0: the largest finite |bound| / c per configuration, else 1 (K,)."""
    b = np.maximum(np.where(np.isfinite(lo), np.abs(lo), 0), np.where(np.isfinite(hi), hi, 0))
    b = np.maximum(b, np.where(np.isfinite(hi), -hi, 0)) / c
    m = b.max(axis=1)
    return np.where(m > 0, m, 1.0)


def _ratio(x: np.ndarray, d: np.ndarray, fill: float) -> np.ndarray:
    """x / d clamped to [-BIG, BIG], ``fill`` where x is infinite (no bound)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        r = np.clip(x / d, -BIG, BIG)
    return np.where(np.isfinite(x), r, fill)


def _solve(M: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Batched ``M x = b`` (K, p, p), (K, p); ok False where M is singular or x not finite."""
    K = M.shape[0]
    try:
        x = np.linalg.solve(M, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        x = np.full(b.shape, np.nan)
        for k in range(K):
            try:
                x[k] = np.linalg.solve(M[k], b[k])
            except np.linalg.LinAlgError:
                pass
    return x, np.isfinite(x).all(axis=1)


def dual_bound_rows(j, w, y, mu, lo, hi, s) -> np.ndarray:
    """Weak-duality lower bounds on the optimal weighted peak, batch axis first.

    For any y (m,) and mu (n,) every feasible tau has ``w.y = tau.(j^T y - mu) + tau.mu <=
    t ||S (j^T y - mu)||_1 + h(mu)`` with ``h_i = upper_i mu_i`` (mu_i > 0) or ``lower_i mu_i``
    (mu_i < 0); so ``t >= (w.y - h(mu)) / ||S (j^T y - mu)||_1``, from the data alone.

    Args:
        j: (K, m, n); w: (K, m); y: (K, m); mu: (K, n) or None; lo, hi: (n,) or (K, n) with
            +-inf; s: (n,) weights.

    Returns:
        (K,) bounds >= 0.
    """
    lam = np.einsum("kij,ki->kj", j, y)
    num = (w * y).sum(axis=1)
    if mu is not None:
        lo, hi = np.broadcast_to(lo, mu.shape), np.broadcast_to(hi, mu.shape)
        mu = np.where(((mu > 0) & ~np.isfinite(hi)) | ((mu < 0) & ~np.isfinite(lo)), 0.0, mu)
        with np.errstate(invalid="ignore"):
            h = np.where(mu > 0, hi * mu, np.where(mu < 0, lo * mu, 0.0)).sum(axis=1)
        free = ~(mu != 0).any(axis=1)
        num = np.where(free, np.abs(num), num - h)
        lam = lam - mu
    else:
        num = np.abs(num)
    den = (np.abs(lam) * s).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        lb = np.where(den > 0, num / den, 0.0)
    return np.maximum(np.nan_to_num(lb, nan=0.0, posinf=0.0, neginf=0.0), 0.0)


def _chunks(K: int):
    for a in range(0, K, _CHUNK):
        yield slice(a, min(K, a + _CHUNK))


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
    for c in _chunks(K):
        out.put(c, _minmax_chunk(j[c], w[c], s, lo[c], hi[c], tol))
    # a violation within rounding of zero: feasible after all; solve again with the bounds
    # widened by it (the clipped answer would miss j tau = w by that much)
    near = ~out.feasible & (out.violation <= _FEAS * np.abs(out.tau).max(axis=1, initial=0))
    if _retry and near.any():
        k = np.flatnonzero(near)
        v = 2.0 * out.violation[k, None]
        again = minmax(j[k], w[k], s, lo[k] - v, hi[k] + v, tol, _retry=False)
        again.tau = np.clip(again.tau, lo[k], hi[k])
        out.put(k, again)
    return out


def _minmax_chunk(j, w, s, lo, hi, tol) -> Solved:
    K, m, n = j.shape
    nv = n + 1
    bounded = bool(np.isfinite(lo).any() or np.isfinite(hi).any())
    ns = n if bounded else 0  # simple bounds on x only where there are bounds (DAQP is faster)
    Aeq, weq, rho = _rows(j * s, w)
    sig = _scale(Aeq, weq, _bound_scale(lo, hi, s))
    xs = s * sig[:, None]  # tau = x * xs
    r1, r2 = ns + m, ns + m + n
    nc = r2 + n
    Af = np.empty((K, nc, nv))
    Af[:] = _template(m, n, ns)  # the constant rows, then each configuration's j
    Af[:, ns:r1, :n] = Aeq
    bu, bl = np.empty((K, nc)), np.empty((K, nc))
    if bounded:
        bu[:, :n], bl[:, :n] = _ratio(hi, xs, BIG), _ratio(lo, xs, -BIG)
    bu[:, ns:r1] = bl[:, ns:r1] = weq / sig[:, None]
    bu[:, r1:r2], bl[:, r1:r2] = 0.0, -BIG
    bu[:, r2:], bl[:, r2:] = BIG, 0.0
    sense = np.zeros(nc, np.int32)
    sense[ns:r1] = 5
    f = np.zeros(nv)
    f[n] = 1.0

    X, L, F = daqp_loop(None, f, Af[:, ns:], bu, bl, sense)
    X, L, basic, ws = _polish(Af, bu, bl, X, L, F >= 0, m, ns)
    opt = (F >= 0) & _primal_ok(j, w, X[:, :n] * xs, lo, hi)
    infeasible = np.zeros(K, bool)
    # DAQP did not settle, found the bounds infeasible, or claims an optimum its point does
    # not support: the least violation tells infeasible from hard, HiGHS solves the hard ones
    hard = np.flatnonzero(~opt)
    lv = None
    if hard.size:
        lv = least_violation(j[hard], w[hard], lo[hard], hi[hard])
        infeasible[hard[~lv.feasible]] = True
        for k in hard[lv.feasible]:
            x, _ = linprog_solve(f, Af[k, ns:], bu[k], bl[k])
            if (
                x is not None
                and _primal_ok(
                    j[k : k + 1], w[k : k + 1], x[None, :n] * xs[k], lo[k : k + 1], hi[k : k + 1]
                )[0]
            ):
                X[k], L[k], opt[k] = x, _multipliers(Af[k], bu[k], bl[k], x, f), True
            else:
                infeasible[k] = True  # borderline: the least violation, then minmax's retry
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
        share = ~ws[k] | (ne >= _SUPPORT * ne.sum(axis=1, keepdims=True))
        out.tau[k], out.lower_bound[k] = tau, lb
        out.unique[k] = basic[k] & share.all(axis=1)
        out.checked[k] = (obj - lb <= tol * obj) | (obj == 0)
        tie = k[~out.unique[k]]
        if tie.size:  # the optimal set may be more than a point: its minimum-norm point
            t_hat = (np.abs(out.tau[tie]) / xs[tie]).max(axis=1)
            t, u, ok = _tie_break(j[tie], w[tie], s, lo[tie], hi[tie], sig[tie], t_hat)
            out.tau[tie[ok]] = t[ok]
            out.unique[tie] = u & ok
    if infeasible.any():
        rows = np.flatnonzero(infeasible[hard])
        lv.feasible[rows] = False  # borderline ones included (minmax retries them)
        out.put(hard[rows], lv.take(rows))
    return out


def _primal_ok(j, w, tau, lo, hi) -> np.ndarray:
    """Whether each tau (K, n) meets ``j tau = w`` and the bounds to rounding (K,)."""
    with np.errstate(invalid="ignore", over="ignore"):
        res = np.abs(np.einsum("kij,kj->ki", j, tau) - w).max(axis=1)
        scale = (np.einsum("kij,kj->ki", np.abs(j), np.abs(tau)) + np.abs(w)).max(axis=1)
        peak = np.abs(tau).max(axis=1)
        viol = np.maximum(lo - tau, tau - hi).max(axis=1)
        return (res <= _FEAS * scale) & ((viol <= _FEAS * peak) | (viol <= 0))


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
    tol = _ACTIVE * max(1.0, float(np.abs(x).max()))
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
    tol = _FEAS * np.maximum(1.0, np.abs(x).max(axis=1, initial=np.abs(t).max()))
    feas = np.maximum(v - bu[idx], bl[idx] - v).max(axis=1) <= tol
    # and the multipliers keep the sides DAQP found
    sgn = np.sign(L[idx])
    sgn[:, ns:r1] = 0.0
    signs = (lam * sgn).min(axis=1) >= -_FEAS * np.abs(lam).max(axis=1)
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
    Aj, wj, _ = _rows(j, w)
    cap = (t_hat * (1.0 + _EPS_FACE))[:, None] * s
    vu = np.minimum(_ratio(hi, sig[:, None], BIG), cap)
    vl = np.maximum(_ratio(lo, sig[:, None], -BIG), -cap)
    vl = np.minimum(vl, vu)  # rounding of a bound at the cap
    V, ok = _qp(Aj, wj / sig[:, None], vl, vu)
    V = np.clip(V, vl, vu)
    tau = V * sig[:, None]
    ok &= _primal_ok(j, w, tau, lo, hi)
    unique = _is_point(Aj, V, vl, vu) & ok
    return np.clip(tau, lo, hi), unique, ok


def _qp(A, b, zl, zu):
    """``min ||z||^2`` s.t. ``A z = b``, ``zl <= z <= zu`` per configuration (DAQP), checked.

    Returns:
        z (K, n) and ok (K,): solved, feasible and its KKT conditions met to rounding.
    """
    K, m, n = A.shape
    bu = np.concatenate([zu, b], axis=1)
    bl = np.concatenate([zl, b], axis=1)
    sense = np.r_[np.zeros(n), np.full(m, 5)].astype(np.int32)
    Z, L, F = daqp_loop(np.eye(n), np.zeros(n), np.ascontiguousarray(A), bu, bl, sense)
    with np.errstate(invalid="ignore", over="ignore"):
        scale = np.maximum(1.0, np.abs(Z).max(axis=1))
        stat = np.abs(Z + L[:, :n] + np.einsum("kij,ki->kj", A, L[:, n:])).max(axis=1)
        res = np.abs(np.einsum("kij,kj->ki", A, Z) - b).max(axis=1)
        box = np.maximum(zl - Z, Z - zu).max(axis=1)
        sign = np.all(
            ((L[:, :n] <= 0) | (Z >= zu - _ACTIVE * scale[:, None]))
            & ((L[:, :n] >= 0) | (Z <= zl + _ACTIVE * scale[:, None])),
            axis=1,
        )
    ok = (F >= 0) & sign & (np.maximum(np.maximum(stat, res), box) <= _FEAS * scale)
    return Z, ok


def _is_point(A, v, vl, vu) -> np.ndarray:
    """Whether ``{z : A z = A v, vl <= z <= vu}`` is the single point v (K,).

    True when the free columns (no active bound) of A are independent and no direction d in
    the null space of A moves off the active bounds (``min sum +-d_i`` over the feasible
    directions in the unit box is 0, an LP).
    """
    K, m, n = A.shape
    d = _ACTIVE * np.maximum(
        np.abs(np.where(np.abs(vl) < BIG, vl, 0)), np.abs(np.where(np.abs(vu) < BIG, vu, 0))
    )
    d = np.maximum(d, _ACTIVE * np.abs(v).max(axis=1, keepdims=True) * 1e-3)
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


def least_norm(j, w, c, lo, hi) -> Solved:
    """``min sum (tau_i / c_i)^2`` s.t. ``j tau = w``, ``lo <= tau <= hi`` per configuration.

    Args:
        j: (K, m, n); w: (K, m); c: (n,) positive column scales (1 for the 2-norm, the
            weights for the weighted norm); lo, hi: (n,) or (K, n) bounds with +-inf.

    Returns:
        :class:`Solved` (``lower_bound`` NaN, ``unique`` True where feasible: a strictly
        convex problem; ``checked`` where the answer passed the checks).
    """
    K, _, n = j.shape
    out = Solved.empty(K, n)
    lo, hi = np.broadcast_to(lo, (K, n)), np.broadcast_to(hi, (K, n))
    for ch in _chunks(K):
        jc, wc, lc, hc = j[ch], w[ch], lo[ch], hi[ch]
        A, b, _ = _rows(jc * c, wc)
        sig = _scale(A, b, _bound_scale(lc, hc, c))
        zs = c * sig[:, None]
        Z, ok = _qp(A, b / sig[:, None], _ratio(lc, zs, -BIG), _ratio(hc, zs, BIG))
        tau = Z * zs
        good = ok & _primal_ok(jc, wc, tau, lc, hc)
        # solved in scaled units but short of j tau = w in the caller's (weights spread by
        # orders of magnitude): the same active set solved again in the null-space split
        for k in np.flatnonzero(~good & np.isfinite(tau).all(axis=1)):
            t = _refine(jc[k], wc[k], c, lc[k], hc[k], tau[k])
            if (
                t is not None
                and _primal_ok(jc[k : k + 1], wc[k : k + 1], t[None], lc[k : k + 1], hc[k : k + 1])[
                    0
                ]
            ):
                tau[k], good[k] = t, True
        part = Solved.empty(Z.shape[0], n)
        part.tau = np.clip(np.nan_to_num(tau), lc, hc)
        part.unique[:] = True
        part.checked = good
        bad = np.flatnonzero(~good)
        if bad.size:  # infeasible, or unsettled: the least violation decides
            lv = least_violation(jc[bad], wc[bad], lc[bad], hc[bad])
            real = ~lv.feasible
            lv.unique[:] = False
            part.put(bad[real], lv.take(real))
            for i in np.flatnonzero(~real):  # feasible: the exact active set from that point
                k = bad[i]
                t = box_least_norm(jc[k], wc[k], c, lc[k], hc[k], lv.tau[i])
                ok = (
                    t is not None
                    and _primal_ok(
                        jc[k : k + 1], wc[k : k + 1], t[None], lc[k : k + 1], hc[k : k + 1]
                    )[0]
                )
                part.tau[k] = t if ok else lv.tau[i]  # a feasible point at least
                part.checked[k] = ok
        out.put(ch, part)
    return out


def _refine(j, w, c, lo, hi, tau):
    """The least-norm point on the active set of ``tau``, in the null-space split (one
    configuration): ``j tau = w`` exact whatever the spread of c; None if that set fails."""
    m, n = j.shape
    d = _ACTIVE * max(float(np.abs(tau).max()), 1e-300)
    low, up = tau <= lo + d, tau >= hi - d
    fix = low | up
    t = np.where(low, lo, np.where(up, hi, 0.0))
    free = np.flatnonzero(~fix)
    rhs = w - j[:, fix] @ t[fix]
    if free.size == 0:
        return t
    u, sv, vt = np.linalg.svd(j[:, free])
    rank = int((sv > 1e-12 * sv[0]).sum()) if sv.size and sv[0] > 0 else 0
    a = vt[:rank].T @ ((u[:, :rank].T @ rhs) / sv[:rank])
    null = vt[rank:].T
    cf = c[free]
    if null.shape[1]:
        a = a - null @ np.linalg.lstsq(null / cf[:, None], a / cf, rcond=None)[0]
    t[free] = a
    if np.any(a < lo[free] - d) or np.any(a > hi[free] + d):
        return None
    return np.clip(t, lo, hi)


def least_violation(j, w, lo, hi) -> Solved:
    """The smallest maximal bound violation ``min v`` s.t. ``j tau = w``,
    ``lo - v <= tau <= hi + v`` per configuration; tau clipped into the bounds."""
    K, m, n = j.shape
    A, b, _ = _rows(j, w)
    lo, hi = np.broadcast_to(lo, (K, n)), np.broadcast_to(hi, (K, n))
    sig = _scale(A, b, _bound_scale(lo, hi, np.ones(n)))
    nv = n + 1
    Af = np.zeros((K, m + 2 * n, nv))
    Af[:, :m, :n] = A
    i = np.arange(n)
    Af[:, m + i, i] = 1.0
    Af[:, m : m + n, n] = -1.0
    Af[:, m + n + i, i] = 1.0
    Af[:, m + n :, n] = 1.0
    s2 = sig[:, None]
    bu = np.concatenate(
        [
            np.full((K, n), BIG),
            np.full((K, 1), BIG),
            b / s2,
            _ratio(hi, s2, BIG),
            np.full((K, n), BIG),
        ],
        axis=1,
    )
    bl = np.concatenate(
        [
            np.full((K, n), -BIG),
            np.zeros((K, 1)),
            b / s2,
            np.full((K, n), -BIG),
            _ratio(lo, s2, -BIG),
        ],
        axis=1,
    )
    sense = np.zeros(bu.shape[1], np.int32)
    sense[nv : nv + m] = 5
    f = np.zeros(nv)
    f[n] = 1.0
    X, _, F = daqp_loop(None, f, Af, bu, bl, sense)
    for k in np.flatnonzero(F < 0):
        x, _ = linprog_solve(f, Af[k], bu[k], bl[k])
        if x is not None:
            X[k], F[k] = x, 1
    out = Solved.empty(K, n)
    tv = X[:, :n] * s2
    viol = np.maximum(np.maximum(lo - tv, tv - hi).max(axis=1), 0.0)
    scale = np.maximum(np.abs(tv).max(axis=1), 1e-300)
    out.feasible = viol <= _FEAS * scale
    out.tau = np.clip(tv, lo, hi)
    out.violation = np.where(out.feasible, 0.0, viol)
    out.checked = F >= 0
    return out
