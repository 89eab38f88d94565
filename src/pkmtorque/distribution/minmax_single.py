"""Min-max for one unbatched configuration: the lean routes of :mod:`.minmax`.

Per-call numpy overhead (~1 us per operation) dominates problems this small, so

* r = 1 without bounds runs the closed forms (planar facet formula, or pairs of lines after
  one LAPACK SVD, the interval tie-break, the dual certificate) on plain floats;
* r = 1 with bounds, m in (2, 3): the closed form on the segment of the null-space
  coordinate the bounds allow, and where they allow none the smallest maximal violation,
  exact (the batched route's closed forms);
* everything else (r >= 2, or bounds) is the engine's LP (:mod:`._engine`) for one
  configuration with as few array operations as possible: one DAQP call, the working set
  polished by a LAPACK solve, the dual bound from the data; where DAQP finds the bounds
  infeasible, the batched route's least violation for that one configuration (r = 1: its
  closed form on plain floats; r >= 2: its LP), without the rest of the batched route
  (40-150 us instead of 0.5-2 ms).

Every function returns ``None`` where the batched route must decide (rank deficiency or a
screen that cannot rule it out, non-finite input, a certificate gap, an optimal set that may
be more than a point: the tie-break lives there).
"""

from __future__ import annotations

import math
import threading

import numpy as np

from . import _solvers
from ._batch import SUPPORT, closes
from ._linalg import FACE_RTOL, FACET_FLOOR, FLAT_B, PLANAR_MIN_LB, SINGULAR_RTOL, UNIQUE_RTOL
from ._single_violation import infeasible, r1_least_violation
from ._solvers import BIG, DAQP_SETTINGS, INFEASIBLE

__all__ = ["single_any"]


def _single(j: np.ndarray, w: np.ndarray, s: np.ndarray | None, tol: float):
    """Fast path for one unbatched configuration with r = 1 and no bounds.

    Per-call numpy overhead (~1 us per operation) dominates tiny problems, so this runs the
    r = 1 closed form (pairs of lines, interval tie-break, pair dual) on Python floats after
    one LAPACK SVD, which also gives the exact rank test.

    Returns:
        (tau list, lower_bound, unique), or None when the general route must decide (rank
        deficiency, non-finite input, a certificate gap) — it then raises or solves as usual.
    """
    m, n = j.shape
    if not math.isfinite(float(j.sum()) + float(w.sum())):
        return None
    u, sv, vt, info = _solvers.lapack_gesdd(j)
    svl = sv.tolist()
    if info != 0 or not (svl[-1] >= SINGULAR_RTOL * svl[0] and svl[0] > 0.0):
        return None
    ul, vl, wl, jl = u.tolist(), vt.tolist(), w.tolist(), j.tolist()
    wn = max(map(abs, wl))
    if not (1e-60 < svl[0] < 1e60 and (wn == 0.0 or 1e-30 < wn / svl[0] < 1e30)):
        return _rescaled(j, w, s, tol)
    uw = [sum(ul[i][k] * wl[i] for i in range(m)) / svl[k] for k in range(m)]
    a = [sum(vl[k][i] * uw[k] for k in range(m)) for i in range(n)]
    b = vl[m]
    sl = [1.0] * n if s is None else s.tolist()
    pp = [abs(bi) / si for bi, si in zip(b, sl)]
    qq = [(ai if bi >= 0 else -ai) / si for ai, bi, si in zip(a, b, sl)]
    t, ri, fk = 0.0, 0, 0
    for i in range(n):
        pi, qi = pp[i], qq[i]
        for k in range(i + 1, n):
            d = pi + pp[k]
            if d > 0:
                v = (qi * pp[k] - pi * qq[k]) / d
                if v > t:
                    t, ri, fk = v, i, k
                elif -v > t:
                    t, ri, fk = -v, k, i
    # certificate: y = pinv(j^T) z with z on the rising line ri and the falling line fk
    lb = 0.0
    d = pp[ri] + pp[fk]
    if d > 0:
        zr = pp[fk] / d * (1.0 if b[ri] >= 0 else -1.0) / sl[ri]
        zf = -pp[ri] / d * (1.0 if b[fk] >= 0 else -1.0) / sl[fk]
        vz = [(vl[k][ri] * zr + vl[k][fk] * zf) / svl[k] for k in range(m)]
        y = [sum(ul[i][k] * vz[k] for k in range(m)) for i in range(m)]
        den = sum(abs(sum(jl[i][c_] * y[i] for i in range(m))) * sl[c_] for c_ in range(n))
        lb = abs(sum(wi * yi for wi, yi in zip(wl, y))) / den if den > 0 else 0.0
    return _r1_tail(a, b, t, lb, sl, tol)


def _single_planar(
    j: np.ndarray, w: np.ndarray, s: np.ndarray | None, tol: float, lo=None, hi=None
):
    """:class:`PlanarFactor` and its facet bound on Python floats (r = 1, m in (2, 3)).

    Unrolled: with (m + 1) columns there are few enough minors to write out, which is
    several times faster than table-driven loops at this size. With bounds (``lo``, ``hi``
    (n,) arrays) the optimum on the segment of feasible c (:func:`_r1_bounded`); ill-scaled or
    ill-conditioned data then return None (the LP decides).
    """
    m = j.shape[0]
    sl = [1.0, 1.0, 1.0, 1.0][: m + 1] if s is None else s.tolist()
    if m == 3:
        (x0, x1, x2, x3), (y0, y1, y2, y3), (z0, z1, z2, z3) = j.tolist()
        w0, w1, w2 = w.tolist()
        fro2 = (
            x0 * x0
            + x1 * x1
            + x2 * x2
            + x3 * x3
            + y0 * y0
            + y1 * y1
            + y2 * y2
            + y3 * y3
            + z0 * z0
            + z1 * z1
            + z2 * z2
            + z3 * z3
        )
        # pair cross products X_uv = c_u x c_v of the columns c_k = (x_k, y_k, z_k)
        p01 = (y0 * z1 - z0 * y1, z0 * x1 - x0 * z1, x0 * y1 - y0 * x1)
        p02 = (y0 * z2 - z0 * y2, z0 * x2 - x0 * z2, x0 * y2 - y0 * x2)
        p03 = (y0 * z3 - z0 * y3, z0 * x3 - x0 * z3, x0 * y3 - y0 * x3)
        p12 = (y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2)
        p13 = (y1 * z3 - z1 * y3, z1 * x3 - x1 * z3, x1 * y3 - y1 * x3)
        p23 = (y2 * z3 - z2 * y3, z2 * x3 - x2 * z3, x2 * y3 - y2 * x3)
        d0 = x1 * p23[0] + y1 * p23[1] + z1 * p23[2]  # det of the columns without 0
        d1 = x0 * p23[0] + y0 * p23[1] + z0 * p23[2]
        d2 = x0 * p13[0] + y0 * p13[1] + z0 * p13[2]
        d3 = x0 * p12[0] + y0 * p12[1] + z0 * p12[2]
        W = [w0 * p[0] + w1 * p[1] + w2 * p[2] for p in (p01, p02, p03, p12, p13, p23)]
        W01, W02, W03, W12, W13, W23 = W
        dets = (d0, d1, d2, d3)
        # basic solutions (Cramer) on the sub-matrix without column q
        basic = (
            (0.0, W23, -W13, W12),
            (W23, 0.0, -W03, W02),
            (W13, -W03, 0.0, W01),
            (W12, -W02, W01, 0.0),
        )
        # facets spanned by the pair (u, v): numerator, and (l1, l2) the other columns
        facets = ((W01, 2, 3), (W02, 1, 3), (W03, 1, 2), (W12, 0, 3), (W13, 0, 2), (W23, 0, 1))
        ww = w0 * w0 + w1 * w1 + w2 * w2
    else:
        (x0, x1, x2), (y0, y1, y2) = j.tolist()
        w0, w1 = w.tolist()
        fro2 = x0 * x0 + x1 * x1 + x2 * x2 + y0 * y0 + y1 * y1 + y2 * y2
        d0, d1, d2 = x1 * y2 - y1 * x2, x0 * y2 - y0 * x2, x0 * y1 - y0 * x1
        W0, W1, W2 = w0 * y0 - w1 * x0, w0 * y1 - w1 * x1, w0 * y2 - w1 * x2  # det(w, c_k)
        dets = (d0, d1, d2)
        basic = ((0.0, W2, -W1), (W2, 0.0, -W0), (W1, -W0, 0.0))
        facets = ((W0, 1, 2), (W1, 0, 2), (W2, 0, 1))
        ww = w0 * w0 + w1 * w1
    D = 0.0
    for d in dets:
        D += d * d
    if not (1e-60 < fro2 < 1e60 and ww < 1e60 * fro2 and (ww == 0.0 or ww > 1e-60 * fro2)):
        # minors of m entries would overflow or underflow
        return None if lo is not None else _rescaled(j, w, s, tol)
    if not (D > 0.0 and math.sqrt(D) >= PLANAR_MIN_LB * fro2 ** (m / 2)):
        # ill-conditioned or singular: SVD variant
        return None if lo is not None else _single(j, w, s, tol)
    rn = 1.0 / math.sqrt(D)
    b = [d * rn if q % 2 == 0 else -d * rn for q, d in enumerate(dets)]
    qs, best = 0, abs(dets[0])
    for q in range(1, m + 1):
        if abs(dets[q]) > best:
            qs, best = q, abs(dets[q])
    rq = 1.0 / dets[qs]
    a = [x * rq for x in basic[qs]]
    ab = 0.0
    for ai, bi in zip(a, b):
        ab += ai * bi
    a = [ai - ab * bi for ai, bi in zip(a, b)]  # onto the row space: pinv(j) w
    t = 0.0
    # facets whose minors are degenerate beside their Hadamard bounds say nothing (as
    # PlanarFactor's): had[q] = the product of the norms of the columns but q
    if m == 3:
        c0, c1, c2, c3 = (
            math.sqrt(x0 * x0 + y0 * y0 + z0 * z0),
            math.sqrt(x1 * x1 + y1 * y1 + z1 * z1),
            math.sqrt(x2 * x2 + y2 * y2 + z2 * z2),
            math.sqrt(x3 * x3 + y3 * y3 + z3 * z3),
        )
        had = (c1 * c2 * c3, c0 * c2 * c3, c0 * c1 * c3, c0 * c1 * c2)
    else:
        c0, c1, c2 = (
            math.sqrt(x0 * x0 + y0 * y0),
            math.sqrt(x1 * x1 + y1 * y1),
            math.sqrt(x2 * x2 + y2 * y2),
        )
        had = (c1 * c2, c0 * c2, c0 * c1)
    for num, l1, l2 in facets:
        den = sl[l1] * abs(dets[l2]) + sl[l2] * abs(dets[l1])
        floor = FACET_FLOOR * (sl[l1] * had[l2] + sl[l2] * had[l1])
        if den > floor and abs(num) > t * den:
            t = abs(num) / den
    if lo is not None:
        return _r1_bounded(a, b, t, sl, tol, lo.tolist(), hi.tolist(), j.T.tolist(), w.tolist())
    return _r1_tail(a, b, t, t, sl, tol)


def _r1_bounded(a, b, t, sl, tol, ll, hl, cols, wl):
    """r = 1 with bounds on plain floats: tau(c) = a + b c on the segment [cL, cU] of c that
    the bounds allow; f(c) = max_i |tau_i(c)| / s_i is convex, so the optimum is the
    unbounded one (value t, set [olo, ohi]) where the two meet, else the end of the segment
    nearer to it, a single point.

    The certificate at an end c_e (``cols``: the columns of j, m = 2 or 3; ``wl``: w) is the
    data's: y orthogonal to every column but the peak's i and the bound's p gives
    ``g_i tau_i + g_p tau_p = y.w`` for every tau with j tau = w (g_k = y.c_k), so every
    feasible tau has ``|tau_i| >= min over tau_p in [lo_p, hi_p] of |y.w - g_p tau_p| / |g_i|``.
    Where i = p the bound itself forces ``|tau_p|``. None where the bounds leave no c or the
    bound does not close (the LP and the batched route decide).
    """
    inf = math.inf
    cL, cU, pL, pU = -inf, inf, -1, -1
    cap = t * (1.0 + FACE_RTOL)
    olo, ohi, cm, pmax = -inf, inf, 0.0, 0.0
    k = 0
    for ak, bk, lk, hk, sk in zip(a, b, ll, hl, sl):
        if bk >= FLAT_B:
            x, y = (lk - ak) / bk, (hk - ak) / bk
            pk, qk = bk / sk, ak / sk
        elif bk <= -FLAT_B:
            x, y = (hk - ak) / bk, (lk - ak) / bk
            pk, qk = -bk / sk, -ak / sk
        else:  # a flat line (b_k is 0 or its rounding: parallel or zero columns): tau_k = a_k
            if not lk <= ak <= hk:
                return r1_least_violation(a, b, ll, hl)
            k += 1
            continue
        if x > cL:
            cL, pL = x, k
        if y < cU:
            cU, pU = y, k
        h, l_ = (cap - qk) / pk, (-cap - qk) / pk  # the unbounded optimal set
        if h < ohi:
            ohi = h
        if l_ > olo:
            olo = l_
        if pk > pmax:
            pmax = pk
        cm -= ak * bk  # c of the minimum-norm point, ~0
        k += 1
    if not cL <= cU:
        return r1_least_violation(a, b, ll, hl)
    if not olo <= ohi:
        return None  # t is below the optimum (a facet left out): no set to place it by
    lo_c = olo if olo > cL else cL
    hi_c = ohi if ohi < cU else cU
    if lo_c <= hi_c:  # the unbounded optimum is reachable: its value, its certificate
        c, lb, end = (lo_c if cm < lo_c else hi_c if cm > hi_c else cm), t, -1
        unique = (hi_c - lo_c) * pmax <= UNIQUE_RTOL * t
    else:
        c, end = (cL, pL) if ohi < cL else (cU, pU)
        unique = True  # f rises strictly away from its optimal set
    tau = []
    obj, i = 0.0, 0
    k = 0
    for ak, bk, lk, hk, sk in zip(a, b, ll, hl, sl):
        v = ak + bk * c
        if v < lk:
            v = lk
        elif v > hk:
            v = hk
        tau.append(v)
        if abs(v) / sk > obj:
            obj, i = abs(v) / sk, k
        k += 1
    if end >= 0:
        lb = _r1_end_bound(cols, wl, i, end, ll[end], hl[end]) / sl[i]
    if not closes(obj, lb, tol) or not math.isfinite(sum(tau)):
        return None
    return tau, lb, unique


def _r1_end_bound(cols, wl, i: int, p: int, lo_p: float, hi_p: float) -> float:
    """A lower bound of |tau_i| over every tau with j tau = w and lo_p <= tau_p <= hi_p, from
    the data (see :func:`_r1_bounded`); 0 where the pair gives none."""
    if i == p:  # the bound keeps tau_p away from zero, or nothing
        return max(lo_p, -hi_p, 0.0)
    rest = [k for k in range(len(cols)) if k != i and k != p]
    ci, cp = cols[i], cols[p]
    if len(cols) == 4:  # m = 3: y = c_u x c_v
        (u0, u1, u2), (v0, v1, v2) = cols[rest[0]], cols[rest[1]]
        y0, y1, y2 = u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0
        gi = ci[0] * y0 + ci[1] * y1 + ci[2] * y2
        gp = cp[0] * y0 + cp[1] * y1 + cp[2] * y2
        yw = wl[0] * y0 + wl[1] * y1 + wl[2] * y2
    else:  # m = 2: y perpendicular to c_u
        u0, u1 = cols[rest[0]]
        gi = ci[0] * u1 - ci[1] * u0
        gp = cp[0] * u1 - cp[1] * u0
        yw = wl[0] * u1 - wl[1] * u0
    if gi == 0.0:
        return 0.0
    if gp == 0.0:
        return abs(yw) / abs(gi)
    z = yw / gp  # |yw - gp tau_p| vanishes at tau_p = z
    if lo_p <= z <= hi_p:
        return 0.0
    e = lo_p if z < lo_p else hi_p  # the nearer end (finite: z lies beyond it)
    return abs(yw - gp * e) / abs(gi)


def _r1_tail(a, b, t, lb, sl, tol):
    """Interval tie-break and certificate check of the r = 1 single paths (plain floats;
    comparisons rather than min/max calls, which cost more at this size)."""
    pp, qq = [], []
    qmax = pmax = cm = 0.0
    for ai, bi, si in zip(a, b, sl):
        pi = abs(bi) / si if abs(bi) >= FLAT_B else 0.0  # (flat lines: as _r1_bounded's)
        qi = (ai if bi >= 0 else -ai) / si
        pp.append(pi)
        qq.append(qi)
        if abs(qi) > qmax:
            qmax = abs(qi)
        if pi > pmax:
            pmax = pi
        cm -= ai * bi  # c of the minimum-norm point, ~0
    cap = t * (1.0 + FACE_RTOL)  # relative to t, not to max|q| (see _r1)
    lo, hi = -math.inf, math.inf
    for pi, qi in zip(pp, qq):
        if pi > 0:
            h, l_ = (cap - qi) / pi, (-cap - qi) / pi
            if h < hi:
                hi = h
            if l_ > lo:
                lo = l_
    c = min(max(cm, lo), max(lo, hi))
    tau = [ai + bi * c for ai, bi in zip(a, b)]
    obj = 0.0
    for x, si in zip(tau, sl):
        if abs(x) / si > obj:
            obj = abs(x) / si
    if not closes(obj, lb, tol) or not math.isfinite(sum(tau)):
        return None
    return tau, lb, (hi - lo if hi > lo else 0.0) * pmax <= UNIQUE_RTOL * t


def _rescaled(j: np.ndarray, w: np.ndarray, s: np.ndarray | None, tol: float):
    """The single paths on j and w scaled by powers of two to unit magnitude (exact), for
    data whose products would overflow or underflow; None for non-finite or zero data.
    The scaled data pass the range tests (max|j| and max|w| in [0.25, 1)): no recursion."""
    jm, wm = float(np.abs(j).max()), float(np.abs(w).max())
    if not (0.0 < jm < math.inf and wm < math.inf):
        return None
    ej = math.frexp(jm)[1]
    ew = math.frexp(wm / jm)[1] if wm > 0.0 else 0  # tau ~ w / j
    out = single_any(np.ldexp(j, -ej), np.ldexp(w, -ej - ew), s, None, None, tol)
    if out is None:
        return None
    tau, lb, unique = out
    tau = [math.ldexp(x, ew) for x in tau]
    if not math.isfinite(sum(tau)):
        return None
    return tau, math.ldexp(lb, ew), unique


def single_any(j: np.ndarray, w: np.ndarray, s: np.ndarray | None, lo, hi, tol: float):
    """The ``single`` hook: r = 1 closed forms without bounds, else the lean LP."""
    m, n = j.shape
    if s is not None:
        sl = s.tolist()
        if not 1e-30 < min(sl) <= max(sl) < 1e30:
            return None  # the general route normalises the weights
    if n == m + 1 and m in (2, 3) and lo is not None:
        out = _single_planar(j, w, s, tol, lo, hi)
        return out if out is not None else _single_lp(j, w, s, lo, hi, tol)
    if n != m + 1 or lo is not None:
        return _single_lp(j, w, s, lo, hi, tol) if n > m else None
    if m in (2, 3):
        return _single_planar(j, w, s, tol)
    return _single(j, w, s, tol)


_WORK = threading.local()  # per thread: .lp, (m, n, bounded) -> that shape's LP arrays


def _lp_work(key: tuple[int, int, bool]):
    """This thread's arrays of the LP of :func:`._engine._minmax_chunk` for one shape: the
    constant parts built here once, the data parts (the equality rows of the matrix and of
    the bounds, the simple bounds) overwritten whole by every call before DAQP and gesv read
    them (neither writes its inputs). Per thread, so concurrent calls never share them."""
    m, n, bounded = key
    nv = n + 1
    ns = n if bounded else 0
    r1, r2 = ns + m, ns + m + n
    nc = r2 + n
    Af = np.zeros((nc, nv))
    i = np.arange(n)
    if bounded:
        Af[i, i] = 1.0
    Af[r1 + i, i] = 1.0
    Af[r1:r2, n] = -1.0
    Af[r2 + i, i] = 1.0
    Af[r2:, n] = 1.0
    bu, bl = np.zeros(nc), np.zeros(nc)
    bl[r1:r2], bu[r2:] = -BIG, BIG
    sense = np.zeros(nc, np.int32)
    sense[ns:r1] = 5
    f = np.zeros(nv)
    f[n] = 1.0
    screen = math.sqrt(m) * (m + 2.0 * (n + 1 - m)) ** (n / 2)  # of the rank screen
    out = (Af, Af[ns:], Af[ns : ns + m, :n], bu, bl, sense, f, ns, np.ones(n), screen)
    if not hasattr(_WORK, "lp"):
        _WORK.lp = {}
    _WORK.lp[key] = out
    return out


def _single_lp(j, w, s, lo, hi, tol):
    """One configuration, any r >= 1, bounds or not: the engine's min-max LP, lean.

    The steps of :func:`._engine._minmax_chunk` with as few array operations as possible:
    reductions and elementwise steps on these short vectors run on Python lists (numpy's
    per-call overhead costs more than the work here; IEEE arithmetic gives the same numbers),
    products and dot products stay numpy's (their rounding: fused or not), and the LP's arrays
    are this thread's, refilled (:func:`_lp_work`).

    Returns:
        (tau list, lower_bound, True) for a certified optimum that is the only optimal point,
        else None.
    """
    m, n = j.shape
    bounded = lo is not None
    key = (m, n, bounded)
    try:
        Af, A, Aeq, bu, bl, sense, f, ns, ones, screen = _WORK.lp[key]
    except (AttributeError, KeyError):  # this thread's first call at this shape
        Af, A, Aeq, bu, bl, sense, f, ns, ones, screen = _lp_work(key)
    js = j if s is None else j * s
    rho = np.sqrt((js * js) @ ones)
    rl = rho.tolist()
    if not (min(rl) > 1e-50 and max(rl) < 1e50):
        return None  # a zero row, or data to scale first: the batched route
    np.divide(js, rho[:, None], out=Aeq)
    weq = w / rho
    # the scale of the optimum: |w_i / rho_i| <= sqrt(n) max |x| on a unit row, so
    # t* >= max |weq| / sqrt(n): the LP's numbers are O(1)
    sig = max(map(abs, weq.tolist()))
    if not 0.0 < sig < math.inf:
        return None  # w = 0 or non-finite: the batched route
    if bounded:  # or the efforts the bounds force, where larger (:func:`._batch.effort_scale`)
        hl, ll = hi.tolist(), lo.tolist()
        sl = [1.0] * n if s is None else s.tolist()
        for a, h, si in zip(ll, hl, sl):
            fe = (a if a > 0.0 else -h if h < 0.0 else 0.0) / si
            if fe > sig:
                sig = fe
        if not sig < math.inf:
            return None
    rhs_eq = weq / sig
    bu[ns : ns + m] = rhs_eq
    bl[ns : ns + m] = rhs_eq
    xs = sig if s is None else s * sig
    if bounded:  # min(hi / xs, BIG), max(lo / xs, -BIG) on Python floats (a bound beyond
        # 1e308 / xs is none: its quotient overflows to inf quietly, no error state needed)
        if s is None:
            qu = [h / sig for h in hl]
            ql = [a / sig for a in ll]
        else:
            xl = xs.tolist()
            if not min(xl) > 0.0:
                return None  # s * sig underflows: the batched route scales
            qu = [h / x for h, x in zip(hl, xl)]
            ql = [a / x for a, x in zip(ll, xl)]
        bu[:n] = [q if q <= BIG else BIG for q in qu]
        bl[:n] = [q if q >= -BIG else -BIG for q in ql]
    x, _, flag, info = _solvers.daqp_solve(None, f, A, bu, bl, sense, **DAQP_SETTINGS)
    if flag < 0:
        return infeasible(j, w, lo, hi) if flag == INFEASIBLE and bounded else None
    lam = info["lam"]
    al = lam.tolist()
    r1 = ns + m
    # checks: the multipliers are all binding (a single optimal point): the m equality rows
    # and n + 1 - m pinned rows make the square working set of the polish
    lp = [abs(x) for x in al[:ns] + al[r1:] if x]  # the pinned rows' multipliers
    if not (len(lp) == n + 1 - m and min(lp) >= SUPPORT * sum(lp)):
        return None  # degenerate working set: the batched route polishes and ties-break
    if all(al[ns:r1]):
        idx = lam.nonzero()[0]
    else:  # an equality row with a zero multiplier is in the working set all the same
        act = lam != 0
        act[ns:r1] = True
        idx = act.nonzero()[0]
    # polish: the working set solved again as a square system (pinned rows: 0, or a bound)
    if bounded:
        side = np.where(lam > 0, bu, bl)
        rhs = side[idx]
    else:
        rhs = bu[: n + 1]  # the m equality rows come first, the pinned rows (0) after: bu's
        # head (gesv copies it, as it copies Af[idx])
    lu, _, z, info = _solvers.lapack_gesv(Af[idx], rhs)
    if info:
        return None
    # rank screen from that factorisation: the working set M holds [Aeq 0] as rows, so
    # sigma_min(Aeq) >= sigma_min(M) >= |det M| / ||M||_F^n, with sigma_max(Aeq) <= sqrt(m)
    # (unit rows) and ||M||_F^2 <= m + 2 (r + 1); j = D Aeq S^-1 widens the ratio by the
    # spreads of the row norms D and the weights S at most. Above the library's singular
    # threshold the verdict is the exact one; below, the exact tests decide
    ratio = abs(math.prod(lu.diagonal().tolist())) * min(rl) / max(rl)
    ratio /= screen  # sqrt(m) (m + 2 (r + 1))^(n / 2)
    if s is not None:
        sl_ = s.tolist()
        ratio *= min(sl_) / max(sl_)
    if not ratio >= SINGULAR_RTOL:
        return None
    # the certificate from the data; feasibility follows from the recomputed objective (a
    # row |x_i| <= t broken would exceed the bound), the clip into the bounds and the
    # caller's residual test (a bound broken would miss j tau = w after the clip). Short
    # vectors on Python floats: elementwise, the same numbers as numpy's
    zl = z.tolist()
    if s is None:
        tl = [v * sig for v in zl[:n]]
    else:
        tl = [v * x for v, x in zip(zl, xl if bounded else xs.tolist())]
    ny = lam[ns:r1] / rho  # -y (negation is exact: -lam_t and -num below are exactly so)
    nlam_t = ny @ j
    num = -float(w @ ny)
    if bounded:  # tau = min(max(tau, lo), hi) as numpy's maximum and minimum take it
        tl = [v if not v < a else a for v, a in zip(tl, ll)]
        tl = [v if not v > b else b for v, b in zip(tl, hl)]
        # mu = lam / s on the bounds; h(mu) = sum mu_i (upper_i or lower_i) is
        # sig * sum lam_i (bu_i or bl_i) in the LP's units (lam is 0 on an absent bound)
        lam_b = lam[:n]
        nlam_t += lam_b if s is None else lam_b / s
        num -= sig * float(lam_b @ side[:n])
    if s is None:
        dd = sum(map(abs, nlam_t.tolist()))  # |lam_t| @ ones (products by 1 are exact; the
        # sum in order; OpenBLAS's short dot gave the same number bit for bit in 120k trials)
        obj = max(map(abs, tl))
    else:
        dd = float(np.abs(nlam_t) @ s)
        obj = max(abs(t) / si for t, si in zip(tl, s.tolist()))
    lb = num / dd if dd > 0.0 else 0.0
    if not (math.isfinite(lb) and closes(obj, lb, tol)):
        return None
    return tl, max(lb, 0.0), True
