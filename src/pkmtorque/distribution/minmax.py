"""Exact min-max torque distribution: minimise ``max_i |tau_i| / s_i`` s.t. ``j tau = w``.

Two routes, and why. Every solution is ``tau = a + N c`` with ``a = pinv(j) w`` and N an
orthonormal null-space basis (n, r); unlike the paper's particular solution this needs no
square sub-matrix, so it exists wherever j has full row rank. In ``c`` the objective is the
upper envelope of the 2n hyperplanes ``±(q_i + g_i.c)``, ``q = a/s``, ``g_i = N_i/s_i``. The
LP dual, ``max q.u`` s.t. ``sum_i u_i g_i = 0``, ``||u||_1 <= 1``, has as vertices the
*circuits* of the rows g_i (generically r + 1 rows; coefficients mu = signed r x r minors),
which in wrench space are the facet normals of the zonotope ``j W [-1, 1]^n``::

    t* = max over (r+1)-subsets T of |sum_{l in T} mu_l q_l| / sum_{l in T} |mu_l|

1. Closed forms, vectorised over the batch, where that enumeration is small (no iteration,
   no solver tolerance; agreement with HiGHS ~1e-12 relative on well-conditioned j):

   * r = 0: the unique solution.
   * r = 1, m in (2, 3) (planar mechanisms): the facet formula on cross products of the
     columns (:class:`._linalg.PlanarFactor`); samples too ill-conditioned for minors go to
     the Householder route. r = 1, other m: pairs of lines, Householder QR of j^T.
   * Bounds, r = 1: they cut c to an interval; the optimum is the unconstrained one if it
     meets that interval, else the nearest end point (f is convex in c). Infeasible bounds:
     the smallest maximal violation, again a min-max of lines, in closed form.
   * r = 2 without bounds: triples of rows of G, 2 x 2 cross products. With bounds the
     unbounded optimum is kept where it meets them.

2. The exact engine (:mod:`._engine`) for everything else: r >= 3 (C(n, r + 1) circuits of
   r x r minors cost ~100 us per 6 x 9 configuration already), binding bounds for r >= 2,
   degenerate optimal faces, a closed-form answer whose certificate does not close. Per
   configuration one LP in the efforts, built vectorised and solved by DAQP (a compiled dual
   active-set LP/QP solver, ~5-15 us a call), polished on its working set, checked against
   the data and certified; a second QP for the tie-break where the optimum may not be a point.
   DAQP rather than HiGHS: HiGHS costs 0.4-3 ms a call here (model setup dominates these
   tiny LPs), DAQP a few microseconds, and an active-set method names the working set that
   the polish and the uniqueness test need. HiGHS remains the last resort of the engine.

Certificate. Every answer carries ``lower_bound = (w.y - sum h(mu)) / ||W (j^T y - mu)||_1``
for the dual vector y of its active circuit or working set (``_linalg.dual_bound``,
``_batch.dual_bound_rows``), computed from the data alone, hence a valid bound whatever went
wrong. A closed-form answer is accepted only if its evaluated objective is within ``tol`` of
its bound; otherwise the engine decides, and the better of the two answers is kept.

Tie-break. The optimal set is often a segment (symmetric legs, an actuator outside the null
space); we return its minimum 2-norm point. As a is orthogonal to N, ``||tau||^2 = ||a||^2 +
||c||^2``: for r = 1 that is ``c = 0`` clipped to the optimal interval of c (widened by 1e-12
relative against rounding); for r = 2 a best circuit with all coefficients non-zero pins c to
a point, unless a degenerate circuit (a zero coefficient) comes within rounding of it (rounding
may then have ranked the end vertex of a segment first): those samples, like every other
face, go to the engine's least-norm QP. ``unique``: for r = 1, the optimal interval is narrower
than 1e-6 relative; for r = 2, every coefficient of the best circuit carries at least 1e-6 of
its weight; in the engine, every pinned row of a nonsingular working set carries at least 1e-6
of the multipliers, or the face at the least-norm point is tested directly.

Infeasible bounds: ``tau`` is the point of smallest maximal bound violation on ``j tau = w``,
clipped into the bounds (so it violates ``j tau = w`` instead, see ``residual``);
``violation`` is that smallest violation and ``lower_bound`` is NaN.

A single unbatched configuration takes :func:`.minmax_single.single_any`: the r = 1 closed
forms on Python floats, or the engine's LP for one configuration with few array operations
(numpy's ~1 us per operation dominates at that size), and where the bounds admit no
solution the least violation, by the same means.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools

import numpy as np

from pkmtorque.errors import InputError

from . import _engine
from ._batch import closes
from ._linalg import (
    FACE_RTOL,
    FLAT_B,
    UNIQUE_RTOL,
    Factor,
    HouseholderFactor,
    PlanarFactor,
    check_actuation,
    dual_bound,
    factor,
    gram_screen,
)
from .minmax_single import single_any
from .problem import MethodResult, Problem
from .registry import MethodRecord, register

__all__ = ["minmax"]

_SUPPORT_RTOL = 1e-6  # a circuit coefficient below this share of the weight counts as zero
_TIE_RTOL = 1e-10  # circuit values this close are ties (rounding may order them either way)

# Arrays below have the batch axis last: (n, N), (n, r, N), ...


class _State:
    """Per-sample results being filled in; ``done`` marks the samples that are final."""

    def __init__(self, N: int, n: int):
        self.tau = np.zeros((n, N))
        self.lb = np.full(N, np.nan)
        self.unique = np.zeros(N, bool)
        self.viol = np.zeros(N)
        self.done = np.zeros(N, bool)
        self.certify = np.zeros(N, bool)  # done samples whose certificate must be checked
        self.obj = None
        self.cand = np.zeros(N, bool)  # not done, but holding a valid feasible answer

    def take(self, cols, other: _State) -> None:
        """Overwrite samples ``cols`` with the results of a sub-problem."""
        self.tau[:, cols] = other.tau
        self.lb[cols], self.unique[cols], self.viol[cols] = other.lb, other.unique, other.viol
        self.done[cols], self.certify[cols] = other.done, False
        self.cand[cols] = other.cand

    def put(self, cols, tau, lb, unique, viol=0.0, certify=True, obj=None):
        self.tau[:, cols] = tau
        if obj is not None:
            self.obj = obj  # the weighted peak of every sample, spares _certify a pass
        self.lb[cols] = lb
        self.unique[cols] = unique
        self.viol[cols] = viol
        self.done[cols] = True
        self.certify[cols] = certify


_SAFE = 1e30  # data magnitudes within [1/_SAFE, _SAFE] are solved as they are


def _exponent(x: np.ndarray) -> np.ndarray:
    """Binary exponents e with ``x = f 2**e``, ``0.5 <= f < 1`` (0 where x is 0)."""
    return np.frexp(x)[1]


def minmax(p: Problem) -> MethodResult:
    """Exact min-max distribution (see the module docstring).

    Each sample's j and w are first scaled by a power of two to unit magnitude (exact in
    floating point; j tau = w and tau are unchanged), then w alone (tau scales with it; per
    sample without bounds, for the whole batch with bounds, which then scale too), and the
    weights (the minimiser does not change): the closed forms form products of up to m + 1
    entries, which overflow or underflow beyond ~1e±100 otherwise.
    """
    N, n = p.N, p.n
    if N == 0:
        return MethodResult(np.zeros((0, n)), np.zeros(0), np.zeros(0, bool), np.zeros(0))
    # screen on squared norms (one fast contiguous reduction each; overflow or underflow of a
    # square only sends the sample to the exact scaling below)
    jn2 = np.einsum("kij,kij->k", p.j, p.j)
    wn2 = np.einsum("ki,ki->k", p.w, p.w)
    smax = 1.0 if p.weights is None else float(p.weights.max())
    fin = np.concatenate([p.lo[np.isfinite(p.lo)], p.hi[np.isfinite(p.hi)]])
    bmax = float(np.max(np.abs(fin), initial=0.0))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        tsc = wn2 / jn2
    lim = _SAFE * _SAFE

    def inside(x) -> bool:
        return bool(np.all((x > 1 / lim) & (x < lim)))

    if (
        inside(jn2)
        and inside(np.where(wn2 > 0, tsc, 1.0))
        and 1 / _SAFE < smax < _SAFE
        and (bmax == 0 or 1 / _SAFE < bmax < _SAFE)
    ):
        res = _minmax(p)
    else:
        jmax = np.abs(p.j).reshape(N, -1).max(axis=1)
        wmax = np.abs(p.w).max(axis=1)
        ej = _exponent(jmax)
        j1 = np.ldexp(p.j, -ej[:, None, None])
        w1 = np.ldexp(p.w, -ej[:, None])
        if p.has_bounds:  # one exponent for the batch: the bounds are shared
            ew = np.full(N, _exponent(max(float(np.abs(w1).max()), bmax)))
        else:
            ew = np.where(wmax > 0, _exponent(np.abs(w1).max(axis=1)), 0)
        es = 0 if p.weights is None else int(_exponent(smax))
        sub = dataclasses.replace(
            p,
            j=j1,
            w=np.ldexp(w1, -ew[:, None]),
            lower=None if p.lower is None else np.ldexp(p.lower, -ew[0]),
            upper=None if p.upper is None else np.ldexp(p.upper, -ew[0]),
            weights=None if p.weights is None else np.ldexp(p.weights, -es),
        )
        r = _minmax(sub)
        viol = None if r.violation is None else np.ldexp(r.violation, ew)
        res = MethodResult(
            np.ldexp(r.tau, ew[:, None]), np.ldexp(r.lower_bound, ew - es), r.unique, viol
        )
        if p.has_bounds:  # (lo * 2**-e) * 2**e is lo exactly, but keep the promise explicit
            res = dataclasses.replace(res, tau=np.clip(res.tau, p.lo, p.hi))
    if not np.isfinite(res.tau).all():
        k = int(np.argmax(~np.isfinite(res.tau).all(axis=1)))
        raise InputError(
            f"minmax found no finite torques{p.at(k)}: w / j is beyond the range of double "
            "precision (|tau| would exceed ~1e308): rescale the units",
            key="w",
        )
    return res


def _minmax(p: Problem) -> MethodResult:
    """:func:`minmax` on data of moderate magnitude."""
    N, n, r = p.N, p.n, p.r
    st = _State(N, n)
    if r >= 3:  # no closed form: the rank test, then the engine for every sample
        check_actuation(p, gram_screen(p))
    else:
        f = factor(p)
    if r == 0:
        _square(p, f, st)
    elif r == 1:
        _r1(p, f, st)
        if isinstance(f, PlanarFactor) and f.ill.any():  # too ill-conditioned for minors
            idx = np.flatnonzero(f.ill)
            sub = dataclasses.replace(p, j=p.j[idx], w=p.w[idx], batched=True)
            st2 = _State(idx.size, n)
            _r1(sub, HouseholderFactor(sub), st2)
            _certify(sub, st2)
            st.take(idx, st2)
    elif r == 2:
        _circuits2(p, f, st)
    _certify(p, st)
    rest = np.flatnonzero(~st.done)
    if rest.size:  # everything the closed forms did not settle: the exact engine
        o = _engine.minmax(p.j[rest], p.w[rest], p.s, p.lo, p.hi, p.tol)
        keep = st.cand[rest] & ~o.checked & o.feasible  # a valid closed-form answer stays
        if keep.any():
            k = rest[keep]
            mine = (np.abs(st.tau[:, k]) / p.s[:, None]).max(axis=0)
            theirs = (np.abs(o.tau[keep]) / p.s).max(axis=1)
            better = mine <= theirs
            o.tau[np.flatnonzero(keep)[better]] = st.tau[:, k[better]].T
            o.lower_bound[keep] = np.fmax(o.lower_bound[keep], st.lb[k])
        st.put(rest, o.tau.T, o.lower_bound, o.unique, o.violation, certify=False)
    tau = np.ascontiguousarray(st.tau.T)
    return MethodResult(tau, st.lb, st.unique, st.viol if p.has_bounds else None)


def _certify(p: Problem, st: _State) -> None:
    """Un-mark fast-path samples whose objective is not within tol of their dual bound."""
    if st.obj is not None and st.certify.all():
        cols = slice(None)
        obj = st.obj
    else:
        cols = np.flatnonzero(st.certify)
        if cols.size == 0:
            return
        obj = (np.abs(st.tau[:, cols]) / p.s[:, None]).max(axis=0)
    bad = ~closes(obj, st.lb[cols], p.tol)  # NaN-safe; w = 0: tau = 0, nothing to certify
    if bad.any():  # a gap: the exact solver decides, this answer stays a candidate
        rows = np.arange(st.done.size)[cols][bad]
        st.done[rows] = False
        # a candidate for the engine to compare with: a valid bound, not one above its own
        # objective (that bound is broken, and would be kept as the answer's certificate)
        st.cand[rows] = np.isfinite(st.lb[rows]) & (st.lb[rows] - obj[bad] <= p.tol * obj[bad])
    st.certify[cols] = False


def _sign(x: np.ndarray) -> np.ndarray:
    """Sign, never 0 (±0 -> ±1): every use only needs a consistent non-zero sign."""
    return np.copysign(1.0, x)


def _in_bounds(p: Problem, tau: np.ndarray) -> np.ndarray:
    """Samples whose tau (n, K) meets the bounds up to rounding."""
    viol = np.maximum(p.lo[:, None] - tau, tau - p.hi[:, None]).max(axis=0)
    return viol <= 1e-12 * np.maximum(np.abs(tau).max(axis=0), 1e-300)


# --------------------------------------------------------------------------------------------
# r = 0: the unique solution


def _square(p: Problem, f: Factor, st: _State) -> None:
    tau, s = f.a, p.s
    N = p.N
    cols = np.arange(N)
    k = np.argmax(np.abs(tau) / s[:, None], axis=0)
    z = np.zeros_like(tau)
    z[k, cols] = _sign(tau[k, cols]) / s[k]
    lb = dual_bound(p, f, f.dual(z))
    if not p.has_bounds:
        st.put(cols, tau, lb, True)
        return
    ok = _in_bounds(p, tau)
    viol = np.maximum(np.maximum(p.lo[:, None] - tau, tau - p.hi[:, None]).max(axis=0), 0.0)
    st.put(
        cols,
        np.clip(tau, p.lo[:, None], p.hi[:, None]),
        np.where(ok, lb, np.nan),
        ok,
        np.where(ok, 0.0, viol),
        certify=False,
    )
    st.certify[:] = ok


# --------------------------------------------------------------------------------------------
# r = 1: interval arithmetic on the lines tau_i(c) = a_i + b_i c


def _interval(alpha: np.ndarray, beta: np.ndarray, cap: np.ndarray):
    """``[lo, hi]`` = the c with ``alpha_k + beta_k c <= cap`` for all k (columns of (K, N))."""
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (cap - alpha) / beta
    hi = np.where(beta > 0, x, np.inf).min(axis=0)
    lo = np.where(beta < 0, x, -np.inf).max(axis=0)
    return lo, hi


def _min_of_max_lines(alpha: np.ndarray, beta: np.ndarray):
    """Exact ``min_c max_k (alpha_k + beta_k c)`` for columns of (K, N) lines.

    The value is the LP dual optimum: the best intersection of a rising and a falling line, or
    a flat line (alpha may be -inf: an absent line).

    Returns:
        (value, lo, hi): the minimum and the interval of minimisers (widened by rounding slack).
    """
    bi, bk = beta[:, None], beta[None]
    ai, ak = alpha[:, None], alpha[None]
    with np.errstate(invalid="ignore", divide="ignore"):
        val = (ai * (-bk) + ak * bi) / (bi - bk)
    v = np.where((bi > 0) & (bk < 0), val, -np.inf).max(axis=(0, 1))
    v = np.maximum(v, np.where(beta == 0, alpha, -np.inf).max(axis=0))
    fin = np.where(np.isfinite(alpha), np.abs(alpha), 0.0).max(axis=0)
    lo, hi = _interval(alpha, beta, v + FACE_RTOL * np.maximum(np.abs(v), fin))
    return v, lo, hi


def _r1(p: Problem, f: Factor, st: _State) -> None:
    a, b = f.a, f.null[:, 0]
    s = p.s[:, None]
    n, N = a.shape
    cols = np.arange(N)
    sg = _sign(b)
    # entries of the unit null vector at rounding level are zeros (parallel or zero columns):
    # their lines are flat; a slope of 1e-17 would bound the optimal set at c ~ 1e5 t and
    # misplace the minimum-norm point
    flat = np.abs(b) < FLAT_B
    pp = np.where(flat, 0.0, np.abs(b) / s)  # slope of the rising line of actuator i
    qq = sg * a / s  # its intercept; the falling line is -(qq + pp c)
    planar = isinstance(f, PlanarFactor)
    if planar:  # t* and its certificate from the zonotope facets
        t_u = f.facet_bound
    else:  # t* = max over pairs (i rising, k falling) of the height of their intersection
        iu, ku = _pairs(n)
        den = pp[iu] + pp[ku]
        with np.errstate(invalid="ignore", divide="ignore"):
            V = (qq[iu] * pp[ku] - pp[iu] * qq[ku]) / den
        V = np.where(den > 0, V, 0.0)  # both flat: no information
        best = np.abs(V).argmax(axis=0)
        vb = V[best, cols]
        t_u = np.abs(vb)
        i = np.where(vb >= 0, iu[best], ku[best])  # rising line
        k = np.where(vb >= 0, ku[best], iu[best])  # falling line
    # a rounding allowance relative to t itself: one relative to max|a_i|/s_i would grow like
    # 1/min(s) and let the shallow lines (large s) drift off the optimum
    cap = t_u * (1.0 + FACE_RTOL)
    with np.errstate(invalid="ignore", divide="ignore"):
        hi_o = np.fmin.reduce(np.where(flat, np.inf, (cap - qq) / pp), axis=0)
        lo_o = np.fmax.reduce(np.where(flat, -np.inf, (-cap - qq) / pp), axis=0)
    c_mn = -(a * b).sum(axis=0)  # ~0: a is orthogonal to b

    z = None
    if not planar:
        # dual of the pair: weight pp_k/(pp_i+pp_k) on i's rising line, pp_i/(..) on k's
        dk = pp[i, cols] + pp[k, cols]
        with np.errstate(invalid="ignore", divide="ignore"):
            lam_i = np.where(dk > 0, pp[k, cols] / dk, 0.0)
            lam_k = np.where(dk > 0, pp[i, cols] / dk, 0.0)
        z = np.zeros((n, N))
        z[i, cols] = lam_i * sg[i, cols] / p.s[i]
        z[k, cols] -= lam_k * sg[k, cols] / p.s[k]

    if not p.has_bounds:
        c = np.minimum(np.maximum(c_mn, lo_o), np.maximum(lo_o, hi_o))
        width = np.maximum(hi_o - lo_o, 0.0)
        todo = cols
        end = np.zeros(0, np.intp)
    else:
        lo_b, hi_b = p.lo[:, None], p.hi[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            lc, hc = (lo_b - a) / b, (hi_b - a) / b
        inside = (lo_b <= a) & (a <= hi_b)
        cl_i = np.where(flat, np.where(inside, -np.inf, np.inf), np.where(b > 0, lc, hc))
        cu_i = np.where(flat, np.where(inside, np.inf, -np.inf), np.where(b > 0, hc, lc))
        ibl, ibu = cl_i.argmax(axis=0), cu_i.argmin(axis=0)
        cL, cU = cl_i[ibl, cols], cu_i[ibu, cols]
        infeasible = ~(cL <= cU)
        if infeasible.any():
            _r1_infeasible(p, a, b, c_mn, np.flatnonzero(infeasible), st)
        todo = np.flatnonzero(~infeasible)
        in_lo, in_hi = np.maximum(lo_o, cL), np.minimum(hi_o, cU)
        inter = in_lo <= in_hi
        right = ~inter & (hi_o < cL)  # optimum lies below the feasible interval: c* = cL
        c = np.where(inter, np.clip(c_mn, in_lo, in_hi), np.where(right, cL, cU))
        # no unbounded optimal set: t_u is below t* (a facet left out), so the end of the
        # segment nearer to that set is unknown; the exact engine decides
        lost = ~(lo_o <= hi_o) & ~infeasible
        c = np.where(infeasible | lost, 0.0, c)  # infeasible samples are final already
        width = np.where(inter, in_hi - in_lo, 0.0)
        end = np.flatnonzero(~inter & ~infeasible & ~lost)
        if end.size:  # at an end point the dual is the peak line there plus the binding bound
            te = a[:, end] + b[:, end] * c[end]
            kk = np.argmax(np.abs(te) / s, axis=0)
            sk = _sign(te[kk, np.arange(end.size)])
            ib = np.where(right[end], ibl[end], ibu[end])
            mub = -sk * b[kk, end] / (p.s[kk] * b[ib, end])
            ze = np.zeros((n, end.size))
            ze[kk, np.arange(end.size)] = sk / p.s[kk]
            ze[ib, np.arange(end.size)] += mub
            mue = np.zeros((n, end.size))
            mue[ib, np.arange(end.size)] = mub

    tau = a + b * c
    if p.has_bounds:
        tau = np.clip(tau, p.lo[:, None], p.hi[:, None])
    unique = width * pp.max(axis=0) <= UNIQUE_RTOL * t_u
    lb = t_u.copy() if planar else dual_bound(p, f, f.dual(z))
    if end.size:
        lb[end] = dual_bound(p, f, f.dual(ze, cols=end), mue, cols=end)
    if p.has_bounds:
        lb[lost] = np.nan
    if todo.size == N:
        st.put(slice(None), tau, lb, unique, obj=(np.abs(tau) / s).max(axis=0))
    else:
        st.put(todo, tau[:, todo], lb[todo], unique[todo])


@functools.lru_cache(maxsize=64)
def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    return tuple(np.array(x, dtype=np.intp) for x in zip(*itertools.combinations(range(n), 2)))


def _r1_infeasible(p, a, b, c_mn, cols, st) -> None:
    """Smallest maximal violation: min over c of max_i max(lo_i - tau_i, tau_i - hi_i)."""
    A, B = a[:, cols], b[:, cols]
    Bf = np.where(np.abs(B) < FLAT_B, 0.0, B)  # (as in _r1: rounding of zeros is flat)
    lo, hi = p.lo[:, None], p.hi[:, None]
    v, vlo, vhi = _min_of_max_lines(np.concatenate([lo - A, A - hi]), np.concatenate([-Bf, Bf]))
    c = np.where(vlo <= vhi, np.clip(c_mn[cols], vlo, vhi), 0.5 * (vlo + vhi))
    tv = A + B * c
    viol = np.maximum(lo - tv, tv - hi).max(axis=0)
    real = viol > 1e-9 * np.maximum(np.abs(tv).max(axis=0), 1e-300)
    # below that it is feasible up to rounding: left to the exact solver. The violation
    # reported is the minimum itself (c lies in its set widened against rounding, where the
    # attained one may exceed it by 1e-12 of the bounds' magnitude)
    viol = np.where(np.isfinite(v), np.minimum(viol, v), viol)
    st.put(cols[real], np.clip(tv[:, real], lo, hi), np.nan, False, viol[real], certify=False)


# --------------------------------------------------------------------------------------------
# r >= 2: circuit enumeration


@functools.lru_cache(maxsize=64)
def _tables(n: int, r: int):
    """The (r+1)-subsets of range(n); for r = 2 also the pair indices of their 2-subsets."""
    T = np.array(list(itertools.combinations(range(n), r + 1)), dtype=np.intp)
    if r != 2:
        return T, None
    pid = -np.ones((n, n), dtype=np.intp)
    P = np.array(list(itertools.combinations(range(n), 2)), dtype=np.intp)
    pid[P[:, 0], P[:, 1]] = np.arange(len(P))
    return T, (P, pid[T[:, 1], T[:, 2]], pid[T[:, 0], T[:, 2]], pid[T[:, 0], T[:, 1]])


def _circuits2(p: Problem, f: Factor, st: _State) -> None:
    """r = 2: circuits are row triples of G = N/s, coefficients the 2x2 cross products."""
    a, Nb, s = f.a, f.null, p.s
    n, _, N = Nb.shape
    cols = np.arange(N)
    G = Nb / s[:, None, None]
    q = a / s[:, None]
    T, (P, p12, p02, p01) = _tables(n, 2)
    X = G[P[:, 0], 0] * G[P[:, 1], 1] - G[P[:, 0], 1] * G[P[:, 1], 0]  # (pairs, N)
    Xa = np.abs(X)
    # triple (i, j, k): mu = (X_jk, -X_ik, X_ij), sum_l mu_l g_l = 0
    num = X[p12] * q[T[:, 0]]
    num -= X[p02] * q[T[:, 1]]
    num += X[p01] * q[T[:, 2]]
    den = Xa[p12]
    den += Xa[p02]
    den += Xa[p01]
    thr = 1e-12 * (G * G).sum(axis=1).max(axis=0)  # rounding noise is ~1e-16 of that
    val = np.abs(num)
    val /= np.maximum(den, 1e-300)
    val *= den > thr
    best = val.argmax(axis=0)
    db, nb = den[best, cols], num[best, cols]
    Tb = [T[best, l] for l in range(3)]
    mb = [X[p12[best], cols], -X[p02[best], cols], X[p01[best], cols]]
    amin = np.minimum(np.minimum(np.abs(mb[0]), np.abs(mb[1])), np.abs(mb[2]))
    full = (db > thr) & (amin >= _SUPPORT_RTOL * db)
    # another circuit within rounding of the best (a degenerate one, with a zero coefficient,
    # would mean the optimal set may be a segment whose end vertex rounding ranked first):
    # the engine (tie-break and face test) decides; generic data have no such ties
    full &= (val >= (1.0 - _TIE_RTOL) * val[best, cols]).sum(axis=0) == 1

    # vertex: the three lines sig_l (q_l + g_l.c) = t of the circuit meet at t = |num| / den
    # (accurate: the dual value). Solve the two lines whose cross product |mu_l| is largest,
    # the best-conditioned pair; subtracting lines instead loses digits when the weights
    # (hence the rows of G) differ by orders of magnitude.
    eps = _sign(nb)
    sig = [eps * _sign(x) for x in mb]
    with np.errstate(divide="ignore", invalid="ignore"):
        tv = np.abs(nb) / db
    lx = np.argmax(np.stack([np.abs(x) for x in mb]), axis=0)  # the line left out
    ua = np.where(lx == 0, 1, 0)
    ub = np.where(lx == 2, 1, 2)

    def line(u):
        tu = np.choose(u, Tb)
        su = np.choose(u, sig)
        return su * G[tu, 0, cols], su * G[tu, 1, cols], tv - su * q[tu, cols]

    ax, ay, ea = line(ua)
    bx, by, eb = line(ub)
    with np.errstate(divide="ignore", invalid="ignore"):
        rdet = 1.0 / (ax * by - ay * bx)
    cx = (ea * by - eb * ay) * rdet
    cy = (ax * eb - bx * ea) * rdet
    tau = a + Nb[:, 0] * cx + Nb[:, 1] * cy
    z = np.zeros((n, N))
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(full, eps / db, 0.0)
    for l in range(3):
        z[Tb[l], cols] = mb[l] * scale / s[Tb[l]]
    lb = dual_bound(p, f, f.dual(z))
    ok = full & np.isfinite(cx) & np.isfinite(cy)
    if p.has_bounds:
        ok &= _in_bounds(p, tau)
        tau = np.clip(tau, p.lo[:, None], p.hi[:, None])
    if ok.all():
        st.put(slice(None), tau, lb, True, obj=(np.abs(tau) / s[:, None]).max(axis=0))
    else:
        idx = np.flatnonzero(ok)
        st.put(idx, tau[:, idx], lb[idx], True)


register(
    MethodRecord(
        "minmax",
        minmax,
        single=single_any,
        bounds=True,
        parameters=("weights",),
        label="min-max",
        color="#d62728",
        linestyle="-",
        description="exact minimum of the (weighted) peak max_i |tau_i|; bounds enforced",
    )
)
