"""Single unbatched min-max calls whose bounds admit no solution: the batched route's least
violation for that one configuration, with few array operations (:mod:`.minmax_single`
takes them here when DAQP finds its min-max LP infeasible, or the r = 1 closed form finds
no feasible segment).

* r = 1: the exact closed form of the batched ``minmax._r1_infeasible`` on plain floats
  (:func:`r1_least_violation`);
* r >= 2: :func:`._leastnorm.least_violation`'s LP, its scaling and its checks, on this
  thread's arrays.

Both return :class:`~.registry.Infeasible` (the efforts clipped into the bounds, the
violation), or None where the batched route must decide.
"""

from __future__ import annotations

import math
import threading

import numpy as np

from . import _solvers
from ._batch import FEAS, bound_scale, forced_effort
from ._linalg import FACE_RTOL, FLAT_B, SINGULAR_RTOL
from ._solvers import BIG, DAQP_SETTINGS
from .registry import Infeasible

__all__ = ["infeasible", "r1_least_violation"]

_WORK = threading.local()  # per thread: .lp, (m, n, "violation") -> that shape's LP arrays


def r1_least_violation(a, b, ll, hl):
    """r = 1, bounds that admit no c: the smallest maximal violation, ``min over c of max_k``
    of the 2n lines ``lo_k - tau_k(c)`` and ``tau_k(c) - hi_k``, exact, on plain floats (the
    batched ``_r1_infeasible``'s steps: the best intersection of a rising and a falling
    line, or a flat line; c in the set of minimisers, widened against rounding, nearest the
    minimum-norm c).

    Returns :class:`Infeasible` (tau clipped into the bounds, the minimum as the violation),
    or None where the violation is within rounding of zero (the LP decides).
    """
    al, be = [], []
    cm = 0.0
    for ak, bk, lk, hk in zip(a, b, ll, hl):
        bf = 0.0 if abs(bk) < FLAT_B else bk
        al += (lk - ak, ak - hk)
        be += (-bf, bf)
        cm -= ak * bk
    v = -math.inf
    for ai, bi in zip(al, be):
        if bi > 0:
            for ak, bk in zip(al, be):
                if bk < 0:
                    x = (ai * -bk + ak * bi) / (bi - bk)
                    if x > v:
                        v = x
        elif bi == 0 and ai > v:
            v = ai
    fin = max((abs(x) for x in al if abs(x) < math.inf), default=0.0)
    cap = v + FACE_RTOL * max(abs(v), fin)
    lo, hi = -math.inf, math.inf
    for ai, bi in zip(al, be):
        if bi > 0:
            x = (cap - ai) / bi
            if x < hi:
                hi = x
        elif bi < 0:
            x = (cap - ai) / bi
            if x > lo:
                lo = x
    c = (lo if cm < lo else hi if cm > hi else cm) if lo <= hi else 0.5 * (lo + hi)
    tv = [ak + bk * c for ak, bk in zip(a, b)]
    viol = max(max(lk - t, t - hk) for t, lk, hk in zip(tv, ll, hl))
    if not (viol > 1e-9 * max(max(map(abs, tv)), 1e-300) and math.isfinite(viol)):
        return None  # feasible up to rounding (or overflow): the exact solver decides
    if math.isfinite(v) and v < viol:
        viol = v  # the minimum itself (c in its widened set may exceed it by rounding)
    tau = [lk if t < lk else hk if t > hk else t for t, lk, hk in zip(tv, ll, hl)]
    return Infeasible(tau, viol)


def infeasible(j, w, lo, hi):
    """One configuration whose min-max LP DAQP found infeasible: the batched route's least
    violation for it. r = 1: the exact closed form (:func:`r1_least_violation`) on the
    null vector of one LAPACK SVD, as the batched ``_r1_infeasible``; r >= 2: the batched
    least-violation LP (:func:`_least_violation`). Unweighted either way, as the violation
    is.

    Returns :class:`Infeasible`, or None where j is rank-deficient or the least violation
    finds the bounds feasible after all (the batched route decides).
    """
    m, n = j.shape
    if n == m + 1:
        u, sv, vt, info = _solvers.lapack_gesdd(j)
        svl = sv.tolist()
        if info != 0 or not (svl[0] > 0.0 and svl[-1] >= SINGULAR_RTOL * svl[0]):
            return None
        a = vt[:m].T @ ((u.T @ w) / sv)
        return r1_least_violation(a.tolist(), vt[m].tolist(), lo.tolist(), hi.tolist())
    return _least_violation(j, w, lo, hi)


def _least_violation(j, w, lo, hi):
    """:func:`._leastnorm.least_violation` for one configuration with few array operations:
    its scaling (unit rows, the scale of :func:`._batch.effort_scale`), its LP (``min v``
    s.t. ``j tau = w``, ``lower - v <= tau <= upper + v``, on this thread's arrays) and its
    checks; None where those send the batched route on (a point that misses ``j tau = w``,
    a violation within rounding)."""
    m, n = j.shape
    key = (m, n, "violation")
    try:
        Af, bu, bl, sense, f = _WORK.lp[key]
    except (AttributeError, KeyError):  # this thread's first call at this shape
        Af, bu, bl, sense, f = _violation_work(key)
    rho = np.sqrt((j * j).sum(axis=1))
    if not min(rho.tolist()) > 0.0:
        rho[rho == 0] = 1.0  # (a zero row: as unit_rows)
    A = np.divide(j, rho[:, None], out=Af[:m, :n])
    b = w / rho
    g = float(np.abs(b @ A).sum())
    sig = float(b @ b) / g if g > 0 else 0.0
    if not 0.0 < sig < math.inf:
        sig = float(bound_scale(lo[None], hi[None], np.ones(n))[0])
    else:  # the larger of the two lower bounds (:func:`._batch.effort_scale`)
        sig = max(sig, float(forced_effort(lo[None], hi[None], np.ones(n))[0]))
    nv = n + 1
    rhs = b / sig
    bu[nv : nv + m] = rhs
    bl[nv : nv + m] = rhs
    ll, hl = lo.tolist(), hi.tolist()
    # ratio(hi, sig, BIG), ratio(lo, sig, -BIG) on plain floats: x / sig clamped to +-BIG
    # (a quotient beyond range is inf, clamped too), an infinite bound none
    inf = math.inf
    qu = [(h / sig if -BIG <= h / sig <= BIG else BIG if h > 0 else -BIG) for h in hl]
    ql = [(a / sig if -BIG <= a / sig <= BIG else BIG if a > 0 else -BIG) for a in ll]
    bu[nv + m : nv + m + n] = [q if -inf < h < inf else BIG for q, h in zip(qu, hl)]
    bl[nv + m + n :] = [q if -inf < a < inf else -BIG for q, a in zip(ql, ll)]
    x, _, flag, _ = _solvers.daqp_solve(None, f, Af, bu, bl, sense, **DAQP_SETTINGS)
    if flag < 0:
        return None
    tv = x[:n] * sig
    r = j @ tv
    r -= w
    res = max(map(abs, r.tolist()))
    scale = float((np.abs(j) @ np.abs(tv) + np.abs(w)).max())
    if not res <= FEAS * scale:
        return None  # near-dependent rows: the batched route's null-space coordinates
    tl = tv.tolist()
    viol = max(0.0, max(max(a - t, t - b_) for t, a, b_ in zip(tl, ll, hl)))
    if not viol > FEAS * max(max(map(abs, tl)), 1e-300):
        return None  # feasible to rounding: the min-max route decides
    tau = [a if t < a else b_ if t > b_ else t for t, a, b_ in zip(tl, ll, hl)]
    return Infeasible(tau, viol)


def _violation_work(key):
    """This thread's arrays of :func:`_least_violation`'s LP for one shape (the layout of
    :func:`._leastnorm.least_violation`): variables (tau, v), simple bounds ``v >= 0``, rows
    ``[A 0] = b``, ``tau - v <= upper``, ``tau + v >= lower`` (the data parts refilled by
    every call)."""
    m, n, _ = key
    nv = n + 1
    Af = np.zeros((m + 2 * n, nv))
    i = np.arange(n)
    Af[m + i, i] = 1.0
    Af[m : m + n, n] = -1.0
    Af[m + n + i, i] = 1.0
    Af[m + n :, n] = 1.0
    bu = np.full(nv + m + 2 * n, BIG)
    bl = np.full(nv + m + 2 * n, -BIG)
    bl[n] = 0.0  # v >= 0
    sense = np.zeros(bu.size, np.int32)
    sense[nv : nv + m] = 5
    f = np.zeros(nv)
    f[n] = 1.0
    out = (Af, bu, bl, sense, f)
    if not hasattr(_WORK, "lp"):
        _WORK.lp = {}
    _WORK.lp[key] = out
    return out
