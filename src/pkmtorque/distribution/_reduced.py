"""The engine's second formulation, in null-space coordinates: for the configurations whose
LP in the efforts DAQP cannot settle (j near singular, cond(j) ~ 1e9 and beyond, where the
m equality rows are nearly dependent).

``tau = a + N c`` with ``a = pinv(j) w`` and N an orthonormal null-space basis, both from a
batched SVD (backward stable: ``j tau = w`` holds to the accuracy of j whatever c is). The
equality constraints are gone; what remains are inequalities in (c, t), well-conditioned
because N is orthonormal:

* min-max: ``min t`` s.t. ``|a_i + N_i c| <= t s_i``, ``lower <= a + N c <= upper``;
* where the bounds admit no solution: ``min v`` s.t. ``lower - v <= a + N c <= upper + v``;
* the tie-break: ``min ||c||`` (``||tau||^2 = ||a||^2 + ||c||^2``) over the optimal set
  widened by 1e-11 of t*.

Every answer is polished (the square working set solved again), certified by a dual bound
from the data (the multipliers mapped back to ``y = pinv(j^T) z``), and the face at the
tie-break point is tested for a single point (rank of the active rows and an LP over the
feasible directions).
"""

from __future__ import annotations

import numpy as np

from ._batch import FEAS, SUPPORT, Solved, closes, dual_bound_rows, forced_effort, primal_ok
from ._solvers import BIG, OPTIMAL, daqp_loop, linprog_solve

__all__ = ["minmax_reduced", "least_violation_reduced"]

_EPS_FACE = 1e-11


def _split(j, w):
    """a = pinv(j) w (K, n), N (K, n, r), and the SVD for the dual map."""
    u, sv, vt = np.linalg.svd(j)
    m = j.shape[1]
    a = np.einsum("kji,kj->ki", vt[:, :m], np.einsum("kji,kj->ki", u, w) / sv)
    return a, np.swapaxes(vt[:, m:], 1, 2), (u, sv, vt[:, :m])


def _rows(a, N, s, lo, hi, sig):
    """The inequality rows in (c_hat, t) with c = sig c_hat, each scaled to unit norm:
    ``+-(q_i + G_i c_hat) <= t`` (q = a / (s sig), G = N / s) and the bounds on ``N c_hat``.

    Returns:
        A (K, 2n + n, r + 1), bu, bl (K, 3n), the row norms (K, 3n).
    """
    K, n, r = N.shape
    G = N / s[:, None]
    q = a / (s * sig[:, None])
    A = np.zeros((K, 3 * n, r + 1))
    A[:, :n, :r] = G
    A[:, :n, r] = -1.0
    A[:, n : 2 * n, :r] = G
    A[:, n : 2 * n, r] = 1.0
    A[:, 2 * n :, :r] = N
    bu = np.concatenate([-q, np.full((K, n), BIG), (hi - a) / sig[:, None]], axis=1)
    bl = np.concatenate([np.full((K, n), -BIG), -q, (lo - a) / sig[:, None]], axis=1)
    bu = np.where(np.isfinite(bu), np.minimum(bu, BIG), BIG)
    bl = np.where(np.isfinite(bl), np.maximum(bl, -BIG), -BIG)
    nrm = np.sqrt(np.einsum("kij,kij->ki", A, A))
    nrm = np.where(nrm > 0, nrm, 1.0)
    return A / nrm[..., None], bu / nrm, bl / nrm, nrm


def _polish(A, bu, bl, X, L, sel):
    """Square working sets solved again (batched inverse); returns X, L, basic mask."""
    K, nc, nv = A.shape
    ws = L != 0
    ok = sel & (ws.sum(axis=1) == nv)
    basic = np.zeros(K, bool)
    if not ok.any():
        return X, L, basic
    idx = np.flatnonzero(ok)
    order = np.argsort(~ws[idx], axis=1, kind="stable")[:, :nv]
    M = np.take_along_axis(A[idx], order[:, :, None], axis=1)
    side = np.take_along_axis(np.where(L[idx] > 0, bu[idx], bl[idx]), order, axis=1)
    try:
        inv = np.linalg.inv(M)
    except np.linalg.LinAlgError:
        return X, L, basic
    z = np.einsum("kij,kj->ki", inv, side)
    lw = -inv[:, nv - 1, :]  # M^T lam = -f with f = e_t
    v = np.einsum("kij,kj->ki", A[idx], z)
    tol = FEAS * np.maximum(1.0, np.abs(z).max(axis=1))[:, None]
    feas = np.all((v <= bu[idx] + tol) & (v >= bl[idx] - tol), axis=1)
    sgn = np.take_along_axis(np.sign(L[idx]), order, axis=1)
    signs = (lw * sgn).min(axis=1) >= -FEAS * np.abs(lw).max(axis=1)
    good = feas & signs & np.isfinite(z).all(axis=1)
    g = idx[good]
    X, L = X.copy(), L.copy()
    X[g] = z[good]
    Lg = np.zeros((g.size, nc))
    np.put_along_axis(Lg, order[good], lw[good], axis=1)
    L[g] = Lg
    basic[g] = True
    return X, L, basic


def _bound(j, w, s, lo, hi, L, nrm, svd):
    """The dual bound from the multipliers: z on the peak rows, mu on the bounds, in tau
    units; y = pinv(j^T) (z + mu); both signs tried (each is a valid bound)."""
    K, nc = L.shape
    n = nc // 3
    lam = L / nrm
    z = (lam[:, :n] + lam[:, n : 2 * n]) / s
    mu = lam[:, 2 * n :]
    u, sv, v1 = svd
    y = np.einsum("kij,kj->ki", u, np.einsum("kij,kj->ki", v1, z + mu) / sv)
    b1 = dual_bound_rows(j, w, y, mu, lo, hi, s)
    b2 = dual_bound_rows(j, w, -y, -mu, lo, hi, s)
    return np.maximum(b1, b2)


def minmax_reduced(j, w, s, lo, hi, tol) -> Solved:
    """Min-max (bounds, least violation, tie-break) in null-space coordinates, batched.

    Args: as :func:`._engine.minmax` (lo, hi (K, n)).
    """
    K, m, n = j.shape
    r = n - m
    out = Solved.empty(K, n)
    a, N, svd = _split(j, w)
    sig = np.abs(a / s).max(axis=1)  # t* <= this (c = 0), and >= it / sqrt(n)
    sig = np.maximum(sig, forced_effort(lo, hi, s))  # (w = 0, or efforts the bounds force)
    sig = np.where((sig > 0) & np.isfinite(sig), sig, 1.0)
    A, bu, bl, nrm = _rows(a, N, s, lo, hi, sig)
    f = np.zeros(r + 1)
    f[r] = 1.0
    sense = np.zeros(3 * n, np.int32)
    X, L, F = daqp_loop(None, f, A, bu, bl, sense)
    X, L, basic = _polish(A, bu, bl, X, L, F >= 0)
    tau = a + sig[:, None] * np.einsum("kir,kr->ki", N, X[:, :r])
    opt = (F >= 0) & primal_ok(j, w, tau, lo, hi)
    k = np.flatnonzero(opt)
    if k.size:
        lb = _bound(j[k], w[k], s, lo[k], hi[k], L[k], nrm[k], tuple(x[k] for x in svd))
        tk = np.clip(tau[k], lo[k], hi[k])
        obj = (np.abs(tk) / s).max(axis=1)
        ne = np.abs(np.where(L[k] != 0, L[k], np.nan))
        share = np.nan_to_num(ne / np.nansum(ne, axis=1, keepdims=True), nan=1.0)
        out.tau[k], out.lower_bound[k] = tk, lb
        out.checked[k] = closes(obj, lb, tol)
        out.unique[k] = basic[k] & (share >= SUPPORT).all(axis=1)
        tie = k[~out.unique[k]]
        if tie.size:
            t_hat = (np.abs(out.tau[tie]) / s).max(axis=1) / sig[tie]
            c, u, ok = _tie_break(A[tie], bu[tie], bl[tie], nrm[tie], t_hat, r)
            t2 = a[tie] + sig[tie, None] * np.einsum("kir,kr->ki", N[tie], c)
            ok &= primal_ok(j[tie], w[tie], t2, lo[tie], hi[tie])
            out.tau[tie[ok]] = np.clip(t2[ok], lo[tie[ok]], hi[tie[ok]])
            out.unique[tie] = u & ok
    bad = np.flatnonzero(~opt)
    if bad.size:  # infeasible, or unsettled (then feasible with checked False)
        out.put(bad, least_violation_reduced(j[bad], w[bad], lo[bad], hi[bad], (a[bad], N[bad])))
    return out


def _tie_break(A, bu, bl, nrm, t_hat, r):
    """min ||c_hat|| over the optimal rows at t = t_hat (1 + eps) (a QP without equalities),
    and whether the face there is a single point."""
    K, nc, _ = A.shape
    # the rows with t fixed: +-(q + G c) <= t_cap, bounds unchanged
    T = (t_hat * (1.0 + _EPS_FACE))[:, None]
    C = A[:, :, :r]
    shift = A[:, :, r] * T  # the t column times t, moved to the right-hand side
    bu2 = np.where(np.abs(bu) < BIG, bu - shift, BIG)
    bl2 = np.where(np.abs(bl) < BIG, bl - shift, -BIG)
    sense = np.zeros(nc, np.int32)
    Z, Lz, Fz = daqp_loop(np.eye(r), np.zeros(r), np.ascontiguousarray(C), bu2, bl2, sense)
    v = np.einsum("kij,kj->ki", C, Z)
    ok = (Fz >= 0) & np.all((v <= bu2 + 1e-9) & (v >= bl2 - 1e-9), axis=1)
    # face test: active rows at Z; a point iff they have rank r and no feasible direction
    d = 1e-9 * np.maximum(1.0, np.abs(bu2).clip(max=1e6))
    up = v >= bu2 - d
    lo_ = v <= bl2 + d
    act = up | lo_
    point = np.zeros(K, bool)
    for i in np.flatnonzero(ok):
        Aa = C[i][act[i]]
        if Aa.shape[0] < r or np.linalg.matrix_rank(Aa, tol=1e-9) < r:
            continue
        sgn = np.where(up[i][act[i]], 1.0, -1.0)  # feasible directions: sgn * Aa d <= 0
        B = sgn[:, None] * Aa
        cost = B.sum(axis=0)  # min sum (B d) over B d <= 0, |d| <= 1: 0 iff B d = 0 only
        bu_d = np.r_[np.ones(r), np.zeros(B.shape[0])]
        bl_d = np.r_[-np.ones(r), np.full(B.shape[0], -BIG)]
        D, _, Fd = daqp_loop(None, cost, B[None], bu_d[None], bl_d[None],
                             np.zeros(r + B.shape[0], np.int32))  # fmt: skip
        point[i] = Fd[0] >= 0 and float(cost @ D[0]) >= -1e-7
    return Z, point, ok


def least_violation_reduced(j, w, lo, hi, split=None) -> Solved:
    """min v s.t. lo - v <= a + N c <= hi + v (no equalities), tau clipped into the bounds;
    ``checked`` False (it is not a min-max answer)."""
    a, N = split if split is not None else _split(j, w)[:2]
    K, n, r = N.shape
    # the scale of the efforts: |a|, or the bounds that keep tau from zero (else the LP's
    # numbers span the bounds' magnitude against O(1) and DAQP may not settle it)
    sig = np.maximum(np.abs(a).max(axis=1), forced_effort(lo, hi, 1.0))
    sig = np.where((sig > 0) & np.isfinite(sig), sig, 1.0)
    out = Solved.empty(K, n)
    A = np.zeros((K, 2 * n, r + 1))
    A[:, :n, :r] = N
    A[:, :n, r] = -1.0
    A[:, n:, :r] = N
    A[:, n:, r] = 1.0
    s2 = sig[:, None]
    bu = np.concatenate([(hi - a) / s2, np.full((K, n), BIG)], axis=1)
    bl = np.concatenate([np.full((K, n), -BIG), (lo - a) / s2], axis=1)
    bu = np.where(np.isfinite(bu), np.minimum(bu, BIG), BIG)
    bl = np.where(np.isfinite(bl), np.maximum(bl, -BIG), -BIG)
    f = np.zeros(r + 1)
    f[r] = 1.0
    X, _, F = daqp_loop(None, f, A, bu, bl, np.zeros(2 * n, np.int32))
    # this LP always has a solution (v as large as needed): a DAQP failure is numerical and
    # must not read as a violation; HiGHS settles it
    for k in np.flatnonzero(F < 0):
        x, _ = linprog_solve(f, A[k], bu[k], bl[k])
        if x is not None:
            X[k], F[k] = x, OPTIMAL
    tv = a + s2 * np.einsum("kir,kr->ki", N, X[:, :r])
    viol = np.maximum(np.maximum(lo - tv, tv - hi).max(axis=1), 0.0)
    out.feasible = (F >= 0) & (viol <= FEAS * np.maximum(np.abs(tv).max(axis=1), 1e-300))
    out.tau = np.clip(tv, lo, hi)
    out.violation = np.where(out.feasible, 0.0, viol)
    out.checked[:] = False
    return out
