"""Least-norm and least-violation distributions of a batch, each configuration a DAQP QP or
LP built vectorised (the engine's other problems besides min-max, :mod:`._engine`).

* least norm (``minnorm``, ``weighted``, ``smooth``, the min-max tie-break):
  ``min ||tau / c||^2`` s.t. ``j tau = w`` and box bounds, a strictly convex QP; its answer is
  checked in the caller's units, solved again on its active set in the null-space split where
  the scaled QP falls short, and by an exact primal active set (:mod:`._boxnorm`) from a
  feasible point where even that fails (weights spread over many orders of magnitude);
* least violation, where the bounds admit no solution: ``min v`` s.t. ``j tau = w``,
  ``lower - v <= tau <= upper + v``.
"""

from __future__ import annotations

import numpy as np

from ._batch import (
    ACTIVE,
    FEAS,
    Solved,
    chunks,
    effort_scale,
    primal_ok,
    ratio,
    unit_rows,
)
from ._boxnorm import box_least_norm
from ._reduced import least_violation_reduced
from ._solvers import BIG, daqp_loop

__all__ = ["least_norm_qp", "least_norm", "least_violation"]


def least_norm_qp(A, b, zl, zu):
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
            ((L[:, :n] <= 0) | (Z >= zu - ACTIVE * scale[:, None]))
            & ((L[:, :n] >= 0) | (Z <= zl + ACTIVE * scale[:, None])),
            axis=1,
        )
    ok = (F >= 0) & sign & (np.maximum(np.maximum(stat, res), box) <= FEAS * scale)
    return Z, ok


# --------------------------------------------------------------------------------------------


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
    for ch in chunks(K):
        jc, wc, lc, hc = j[ch], w[ch], lo[ch], hi[ch]
        A, b, _ = unit_rows(jc * c, wc)
        sig = effort_scale(A, b, lc, hc, c)
        zs = c * sig[:, None]
        Z, ok = least_norm_qp(A, b / sig[:, None], ratio(lc, zs, -BIG), ratio(hc, zs, BIG))
        tau = Z * zs
        good = ok & primal_ok(jc, wc, tau, lc, hc)
        # solved in scaled units but short of j tau = w in the caller's (weights spread by
        # orders of magnitude): the same active set solved again in the null-space split
        # (a feasible point on that set is no answer by itself: the set may be wrong, as
        # where DAQP stopped short; the exact active set, from there, settles the multipliers)
        for k in np.flatnonzero(~good & np.isfinite(tau).all(axis=1)):
            one = (jc[k : k + 1], wc[k : k + 1])
            t = refine(jc[k], wc[k], c, lc[k], hc[k], tau[k])
            if t is not None and primal_ok(*one, t[None], lc[k : k + 1], hc[k : k + 1])[0]:
                t = box_least_norm(jc[k], wc[k], c, lc[k], hc[k], t)
                if t is not None and primal_ok(*one, t[None], lc[k : k + 1], hc[k : k + 1])[0]:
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
                    and primal_ok(
                        jc[k : k + 1], wc[k : k + 1], t[None], lc[k : k + 1], hc[k : k + 1]
                    )[0]
                )
                part.tau[k] = t if ok else lv.tau[i]  # a feasible point at least
                part.checked[k] = ok
        out.put(ch, part)
    return out


def refine(j, w, c, lo, hi, tau):
    """The least-norm point on the active set of ``tau``, in the null-space split (one
    configuration): ``j tau = w`` exact whatever the spread of c; None if that set fails."""
    m, n = j.shape
    d = ACTIVE * max(float(np.abs(tau).max()), 1e-300)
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
    A, b, _ = unit_rows(j, w)
    lo, hi = np.broadcast_to(lo, (K, n)), np.broadcast_to(hi, (K, n))
    sig = effort_scale(A, b, lo, hi, np.ones(n))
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
            ratio(hi, s2, BIG),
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
            ratio(lo, s2, -BIG),
        ],
        axis=1,
    )
    sense = np.zeros(bu.shape[1], np.int32)
    sense[nv : nv + m] = 5
    f = np.zeros(nv)
    f[n] = 1.0
    X, _, F = daqp_loop(None, f, Af, bu, bl, sense)
    out = Solved.empty(K, n)
    tv = X[:, :n] * s2
    # a point that misses j tau = w is no answer (near-dependent rows of j): the same LP
    # without equality rows, in null-space coordinates
    good = (F >= 0) & primal_ok(j, w, tv, np.full(n, -np.inf), np.full(n, np.inf))
    if not good.all():
        k = np.flatnonzero(~good)
        out.put(k, least_violation_reduced(j[k], w[k], lo[k], hi[k]))
    k = np.flatnonzero(good)
    viol = np.maximum(np.maximum(lo[k] - tv[k], tv[k] - hi[k]).max(axis=1), 0.0)
    scale = np.maximum(np.abs(tv[k]).max(axis=1), 1e-300)
    out.feasible[k] = viol <= FEAS * scale
    out.tau[k] = np.clip(tv[k], lo[k], hi[k])
    out.violation[k] = np.where(out.feasible[k], 0.0, viol)
    return out
