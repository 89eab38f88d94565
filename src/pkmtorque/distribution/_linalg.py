"""Batched linear algebra shared by the methods: rank tests, factorisations, dual bounds.

Singularity is judged on singular values: a matrix is singular when
``sigma_min < SINGULAR_RTOL * sigma_max`` (condition number above 1e12, where a double
precision solve keeps fewer than ~4 significant digits). Exact SVDs are costly in a batch, so the
fast paths first compute a cheap *guaranteed* lower bound of ``sigma_min / sigma_max``
(``|det| / ||A||_F**m``, since ``sigma_min >= |det| / sigma_max**(m-1)`` and
``sigma_max <= ||A||_F``) and run the exact SVD only on the samples where that bound is below
``_SCREEN``; the verdict is therefore always the exact one.

Layout: the min-max fast paths work on "structure of arrays" with the batch axis *last*
(``jS`` is (m, n, N)): numpy reduces and broadcasts over a long contiguous axis ~20x faster
than over the short trailing axes of (N, m, n) stacks.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from pkmtorque.errors import SingularityError

from .problem import Problem, actuator_list

SINGULAR_RTOL = 1e-12
_SCREEN = 1e-8
FACE_RTOL = 1e-12  # widening of an optimal set against rounding (relative to t*)
UNIQUE_RTOL = 1e-6  # an optimal interval narrower than this (relative) is a point
PLANAR_MIN_LB = 1e-3  # below this conditioning measure the closed-form minors lose digits
# a zonotope facet counts only where its minors exceed this share of their Hadamard bounds
# (the products of their columns' norms): their rounding (~1e-15 of that bound) then moves its
# quotient by less than 1e-11
FACET_FLOOR = 1e-4
# entries of a unit null vector below this are rounding of zeros (parallel or zero columns)
FLAT_B = 1e-12


def regular(smin, smax):
    """Where ``smin >= SINGULAR_RTOL * smax`` and ``smax > 0``: full rank.

    False for an all-zero matrix (``0 >= 0`` alone would pass) and for NaN or inf.
    """
    with np.errstate(invalid="ignore"):
        return (smin >= SINGULAR_RTOL * smax) & (smax > 0) & (smax < np.inf)


def sv_extremes(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest singular values of a stack of matrices (..., p, q)."""
    sv = np.linalg.svd(a, compute_uv=False)
    return sv[..., -1], sv[..., 0]


def _first_singular(a: np.ndarray, screen_lb: np.ndarray | None):
    """Index, sigma_min, sigma_max of the first singular matrix of the stack, or None."""
    if a.shape[0] == 0:
        return None
    idx = np.arange(a.shape[0]) if screen_lb is None else np.flatnonzero(~(screen_lb >= _SCREEN))
    if idx.size == 0:
        return None
    smin, smax = sv_extremes(a[idx])
    bad = ~regular(smin, smax)
    if not bad.any():
        return None
    b = int(np.argmax(bad))
    return int(idx[b]), float(smin[b]), float(smax[b])


def gram_screen(p: Problem) -> np.ndarray:
    """Cheap guaranteed lower bounds of sigma_min / sigma_max of every j (N,).

    ``prod(sigma) = sqrt(det(j j^T))`` and ``sigma_max <= ||j||_F``, so
    ``sigma_min / sigma_max >= sqrt(det(j j^T)) / ||j||_F^m`` (one batched m x m determinant;
    rounding in the Gram matrix only lowers the bound where it matters, sending the sample to
    the exact SVD test).
    """
    g = np.einsum("kij,klj->kil", p.j, p.j)
    fro2 = np.einsum("kii->k", g)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore", under="ignore"):
        lb = np.sqrt(np.maximum(np.linalg.det(g), 0.0)) / fro2 ** (p.m / 2)
    return np.where(np.isfinite(lb), lb, 0.0)


def check_actuation(p: Problem, screen_lb: np.ndarray | None = None) -> None:
    """Raise ``SingularityError(kind="actuation")`` if some j has rank < m.

    Args:
        p: the problem.
        screen_lb: optional cheap lower bounds of sigma_min/sigma_max per sample; only samples
            below ``_SCREEN`` (or NaN) get the exact test.
    """
    hit = _first_singular(p.j, screen_lb)
    if hit is None:
        return
    k, smin, smax = hit
    if not smax > 0:
        raise SingularityError(
            f"j is all zero{p.at(k)}: the actuators cannot balance any wrench (actuation "
            "singularity)",
            kind="actuation",
            sigma_min=0.0,
            index=k if p.batched else None,
        )
    raise SingularityError(
        f"j is rank-deficient{p.at(k)}: its smallest singular value {smin:.3g} is below "
        f"{SINGULAR_RTOL:g} x its largest ({smax:.3g}), so the actuators cannot balance every "
        "wrench direction (actuation singularity)",
        kind="actuation",
        sigma_min=smin,
        index=k if p.batched else None,
    )


def drop_keep(p: Problem) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """The dropped actuators (``drop`` or the last r) and the kept ones, in order."""
    drop = p.drop if p.drop is not None else tuple(range(p.m, p.n))
    keep = tuple(i for i in range(p.n) if i not in drop)
    return drop, keep


def solve_square(p: Problem, keep: tuple[int, ...], drop: tuple[int, ...]) -> np.ndarray:
    """Solve ``j[:, keep] x = w`` per sample; raise ``kind="square"`` where it is singular.

    Returns:
        x (N, m) [N·m or N].
    """
    jsq = p.j[:, :, list(keep)]
    if p.N == 0:
        return np.zeros((0, p.m))
    u, sv, vt = np.linalg.svd(jsq)
    bad = ~regular(sv[:, -1], sv[:, 0])
    if bad.any():
        k = int(np.argmax(bad))
        ratio = sv[k, -1] / sv[k, 0] if sv[k, 0] > 0 else 0.0
        raise SingularityError(
            f"the square sub-matrix of j keeping actuators {actuator_list(p, keep)} (dropping "
            f"{actuator_list(p, drop)}) is singular{p.at(k)}: sigma_min/sigma_max = "
            f"{ratio:.3g} < {SINGULAR_RTOL:g}. This is the stated limitation of the "
            "particular-solution approach (Choi, Seo & Lee, Sec. 5): choose another `drop`, or "
            "use method='minmax', which needs no square sub-matrix",
            kind="square",
            sigma_min=float(sv[k, -1]),
            index=k if p.batched else None,
        )
    # x = V S^-1 U^T w: the SVD is at hand and is the most accurate solve
    return np.einsum("kji,kj->ki", vt, np.einsum("kji,kj->ki", u, p.w) / sv)


# --------------------------------------------------------------------------------------------
# factorisations for min-max, batch axis last


@dataclass(eq=False)
class Factor:
    """What the min-max solvers need from j, batch axis last.

    Attributes:
        a: (n, N) the minimum-norm solution ``pinv(j) w`` [N·m or N].
        null: (n, r, N) an orthonormal basis of the null space of j.
        jS: (m, n, N) j; wS: (m, N) w.
    """

    a: np.ndarray
    null: np.ndarray
    jS: np.ndarray
    wS: np.ndarray

    def dual(self, z: np.ndarray, cols=slice(None)) -> np.ndarray:
        """Least-squares y (m, K) of ``j^T y = z`` for z (n, K) in range(j^T), samples cols."""
        raise NotImplementedError


def soa(p: Problem) -> tuple[np.ndarray, np.ndarray]:
    """j as (m, n, N) and w as (m, N), contiguous."""
    return np.ascontiguousarray(p.j.transpose(1, 2, 0)), np.ascontiguousarray(p.w.T)


class HouseholderFactor(Factor):
    """Householder QR of j^T, vectorised over the batch (batch axis last), any m and r.

    ``j^T = Q R`` with ``Q = H_0 ... H_{m-1}``, ``H_k = I - beta_k v_k v_k^T``: the first m
    columns of Q span range(j^T), the last r the null space; ``pinv(j) w = Q [R^-T w; 0]`` and
    the dual solve is ``y = R^-1 (Q^T z)[:m]``. Written in numpy rather than calling LAPACK per
    matrix because the loop runs over the m columns, not over the N configurations.
    """

    def __init__(self, p: Problem):
        m, n, N = p.m, p.n, p.N
        # an explicit copy: for some input layouts ascontiguousarray would return a view, and
        # the factorisation below overwrites A
        A = p.j.transpose(2, 1, 0).copy()  # (n, m, N): j^T
        jS = A.transpose(1, 0, 2).copy()
        wS = np.ascontiguousarray(p.w.T)
        fro = np.sqrt((A * A).sum(axis=(0, 1)))
        vs, betas = [], []
        for k in range(m):
            x = A[k:, k]
            nx = np.sqrt((x * x).sum(axis=0))
            alpha = np.where(x[0] >= 0, -nx, nx)  # the sign that avoids cancellation
            v = x.copy()
            v[0] -= alpha
            with np.errstate(divide="ignore", invalid="ignore"):
                beta = 1.0 / (nx * (nx + np.abs(x[0])))  # = 2 / ||v||^2
            beta[~np.isfinite(beta)] = 0.0
            if k + 1 < m:
                d = np.einsum("ik,ijk->jk", v, A[k:, k + 1 :]) * beta
                A[k:, k + 1 :] -= v[:, None] * d[None]
            A[k, k] = alpha
            vs.append(v)
            betas.append(beta)
        self.vs, self.betas, self.m, self.n = vs, betas, m, n
        self.R = A[:m]  # R[i, k] for i <= k
        diag = np.abs(np.stack([A[k, k] for k in range(m)]))
        with np.errstate(divide="ignore", invalid="ignore"):
            lb = np.exp(np.log(diag).sum(axis=0) - m * np.log(fro))
        check_actuation(p, lb)
        y = np.zeros((n, N))
        for k in range(m):  # forward substitution R^T y = w
            acc = wS[k] - (self.R[:k, k] * y[:k]).sum(axis=0) if k else wS[k]
            y[k] = acc / self.R[k, k]
        e = np.zeros((n, n - m, N))
        for c in range(n - m):
            e[m + c, c] = 1.0
        super().__init__(self._apply(y, transpose=False), self._apply(e, transpose=False), jS, wS)

    def _apply(self, x: np.ndarray, transpose: bool) -> np.ndarray:
        """Q x (or Q^T x) for x (n, ..., N)."""
        shape = x.shape
        x = x.reshape(shape[0], -1, shape[-1]).copy()
        for k in range(self.m) if transpose else range(self.m - 1, -1, -1):
            v = self.vs[k][:, None, :]
            d = (v * x[k:]).sum(axis=0) * self.betas[k]
            x[k:] -= v * d
        return x.reshape(shape)

    def dual(self, z: np.ndarray, cols=slice(None)) -> np.ndarray:
        if not isinstance(cols, slice):
            full = np.zeros((self.n, self.a.shape[1]))
            full[:, cols] = z
            return self.dual(full)[:, cols]
        u = self._apply(z, transpose=True)[: self.m]
        m, R = self.m, self.R
        y = np.zeros_like(u)
        for k in range(m - 1, -1, -1):  # back substitution R y = u
            acc = u[k] - (R[k, k + 1 :] * y[k + 1 :]).sum(axis=0) if k < m - 1 else u[k]
            y[k] = acc / R[k, k]
        return y


def _lstsq_dual(p: Problem, z: np.ndarray, cols) -> np.ndarray:
    """y (m, K) minimising ||j^T y - z|| for the samples ``cols`` (batched pinv)."""
    pj = np.linalg.pinv(np.swapaxes(p.j[cols], 1, 2))  # (K, m, n)
    return np.einsum("kmi,ik->mk", pj, z)


def _planar_tables(m: int):
    """Index tables for the closed form with n = m + 1 columns.

    keeps[q]: the columns left when q is dropped; terms[(q, k)]: the (sign, key) with
    ``det(j[:, keeps[q]] with column k replaced by w) = sign * wt[key]``; facets: (key, l1, l2)
    for each facet spanned by m - 1 columns, l1 < l2 the other two.
    """
    n = m + 1
    keeps = [tuple(c for c in range(n) if c != q) for q in range(n)]
    terms = {}
    for q, kp in enumerate(keeps):
        if m == 2:  # det(w, c_v) and det(c_u, w) = -det(w, c_u)
            u, v = kp
            terms[(q, u)], terms[(q, v)] = (1.0, (v,)), (-1.0, (u,))
        else:  # w.(c_v x c_x), w.(c_x x c_u) = -w.(c_u x c_x), w.(c_u x c_v)
            u, v, x = kp
            terms[(q, u)], terms[(q, v)], terms[(q, x)] = (
                (1.0, (v, x)),
                (-1.0, (u, x)),
                (1.0, (u, v)),
            )
    facets = []
    for key in itertools.combinations(range(n), m - 1):
        l1, l2 = (c for c in range(n) if c not in key)
        facets.append((key, l1, l2))
    return keeps, terms, facets


_PLANAR = {m: _planar_tables(m) for m in (2, 3)}


def _first_max(x: list[np.ndarray]) -> list[np.ndarray]:
    """One-hot float masks of the first maximum over a few (N,) arrays (faster than argmax
    over a short leading axis; exactly one mask is 1 per sample, ties go to the first)."""
    k = len(x)
    left, right = [None] * k, [None] * k
    for q in range(1, k):
        left[q] = x[q - 1] if q == 1 else np.maximum(left[q - 1], x[q - 1])
    for q in range(k - 2, -1, -1):
        right[q] = x[q + 1] if q == k - 2 else np.maximum(right[q + 1], x[q + 1])
    out = []
    for q in range(k):
        m = np.ones(x[q].shape, bool) if q == 0 else x[q] > left[q]
        if q < k - 1:
            m &= x[q] >= right[q]
        out.append(m.astype(float))
    return out


class PlanarFactor(Factor):
    """Closed form for r = 1 and m in (2, 3) (planar mechanisms), from the maximal minors.

    With ``d_q = det(j without column q)`` (cross products for m = 3):

    * the null vector is ``((-1)^q d_q)`` (Cramer's identity), normalised;
    * ``pinv(j) w`` is the basic solution (Cramer's rule) on the square sub-matrix of
      largest |determinant| — the best-conditioned one by volume — projected onto the row
      space;
    * the optimal weighted peak is the zonotope-facet formula: for each facet spanned by
      m - 1 columns, with normal y (a cross product), ``|w.y| / sum_l s_l |c_l.y|``; the
      maximum over the C(n, m-1) facets is t*, and each such value is by itself a valid dual
      bound, so ``lower_bound`` comes for free.

    Minors computed by cofactor expansion have relative errors ~ eps / lb with
    ``lb = prod(sigma) / ||j||_F^m``; samples with ``lb < PLANAR_MIN_LB`` are flagged in
    ``ill`` and re-solved with :class:`HouseholderFactor` (backward-stable for any condition).
    """

    def __init__(self, p: Problem):
        m, n = p.m, p.n
        jS, wS = soa(p)
        keeps, terms, facets = _PLANAR[m]
        c = [[jS[d, i] for d in range(m)] for i in range(n)]
        w = [wS[d] for d in range(m)]
        if m == 2:

            def det2(x, y):
                return x[0] * y[1] - x[1] * y[0]

            dets = [det2(c[u], c[v]) for u, v in keeps]
            wt = {(k,): det2(w, c[k]) for k in range(n)}
        else:

            def cross(x, y):
                return (
                    x[1] * y[2] - x[2] * y[1],
                    x[2] * y[0] - x[0] * y[2],
                    x[0] * y[1] - x[1] * y[0],
                )

            def dot(x, y):
                return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]

            X = {key: cross(c[key[0]], c[key[1]]) for key in itertools.combinations(range(n), 2)}
            dets = [dot(c[u], X[(v, x)]) for u, v, x in keeps]
            wt = {key: dot(w, Xk) for key, Xk in X.items()}
        D = dets[0] * dets[0]
        for d in dets[1:]:
            D = D + d * d
        fro = np.sqrt(np.einsum("ijk,ijk->k", jS, jS))
        with np.errstate(divide="ignore", invalid="ignore"):
            lb = np.sqrt(D) / fro**m  # sqrt(D) = prod(sigma) (Cauchy-Binet)
            check_actuation(p, lb)
            rn = 1.0 / np.sqrt(D)
        # minors carry a relative error ~ eps / lb: beyond that use Householder instead
        self.ill = ~(lb >= PLANAR_MIN_LB)
        b = np.stack([(rn if q % 2 == 0 else -rn) * dets[q] for q in range(n)])
        # the basic solution on the square sub-matrix of largest |det| (error ~ eps cond(j);
        # the det^2-weighted average of all of them is exactly pinv(j) w but loses cond^2)
        pick = _first_max([np.abs(d) for d in dets])  # one-hot float masks
        with np.errstate(divide="ignore", invalid="ignore"):
            rdet = 1.0 / sum(pick[q] * dets[q] for q in range(n))
        araw = np.zeros((n, p.N))
        for (q, k), (sign, key) in terms.items():
            araw[k] += pick[q] * wt[key] if sign > 0 else -pick[q] * wt[key]
        araw *= rdet
        a = araw - (araw * b).sum(axis=0) * b  # onto the row space: pinv(j) w
        s = p.s
        t = None
        # a facet whose minors are degenerate beside their own columns (two parallel columns:
        # |d| / prod |c_k| at rounding level) says nothing: its quotient is noise over noise
        # (once infinite). Relative to each minor's Hadamard bound, so that accurate facets on
        # short columns or small weights stay (dropping one that sets t* would misplace the
        # optimal set)
        cn = [np.sqrt(sum(x * x for x in ci)) for ci in c]
        had = [np.prod([cn[k] for k in keep], axis=0) for keep in keeps]
        for key, l1, l2 in facets:
            den = s[l1] * np.abs(dets[l2]) + s[l2] * np.abs(dets[l1])
            floor = FACET_FLOOR * (s[l1] * had[l2] + s[l2] * had[l1])
            with np.errstate(divide="ignore", invalid="ignore"):
                v = np.where(den > floor, np.abs(wt[key]) / den, 0.0)
            t = v if t is None else np.fmax(t, v)
        self.facet_bound = np.nan_to_num(t, nan=0.0)
        self._p = p
        super().__init__(a, b[:, None, :], jS, wS)

    def dual(self, z: np.ndarray, cols=slice(None)) -> np.ndarray:
        return _lstsq_dual(self._p, z, cols)


class SVDFactor(Factor):
    """Batched SVD of j (exact rank test); used for r = 0."""

    def __init__(self, p: Problem):
        m = p.m
        jS, wS = soa(p)
        u, sv, vt = np.linalg.svd(p.j)
        check_actuation(p, np.where(regular(sv[:, -1], sv[:, 0]), np.inf, 0.0))
        v1 = np.swapaxes(vt[:, :m, :], 1, 2)
        a = np.einsum("kim,km->ik", v1, np.einsum("kji,kj->ki", u, p.w) / sv)
        self._u, self._sv, self._v1 = u, sv, v1
        super().__init__(a, np.ascontiguousarray(vt[:, m:, :].transpose(2, 1, 0)), jS, wS)

    def dual(self, z: np.ndarray, cols=slice(None)) -> np.ndarray:
        t = np.einsum("kim,ik->km", self._v1[cols], z) / self._sv[cols]
        return np.einsum("kij,kj->ik", self._u[cols], t)


def factor(p: Problem) -> Factor:
    """The fastest exact factorisation for the shape of ``p``."""
    if p.r == 0:
        return SVDFactor(p)
    if p.r == 1 and p.m in (2, 3):
        return PlanarFactor(p)
    return HouseholderFactor(p)


def dual_bound(
    p: Problem, f: Factor, y: np.ndarray, mu: np.ndarray | None = None, cols=slice(None)
) -> np.ndarray:
    """Weak-duality lower bound on the optimal weighted peak, from the data alone.

    For any y (m,) and split ``j^T y = lam + mu``, every feasible tau (``j tau = w``,
    ``lower <= tau <= upper``, ``|tau_i| <= t s_i``) has
    ``w.y = tau.lam + tau.mu <= t * sum(s |lam|) + sum(h(mu))`` with ``h_i(mu) = upper_i mu``
    for mu > 0 and ``lower_i mu`` for mu < 0; so
    ``t >= (w.y - sum h(mu)) / ||W lam||_1``. Without bounds (mu = 0) this is
    ``|w.y| / ||W j^T y||_1``.

    Args:
        p: the problem; f: its factor (for the data in batch-last layout).
        y: (m, K) dual vectors; mu: (n, K) bound multipliers, or None.
        cols: the samples the K columns belong to.

    Returns:
        (K,) lower bounds (>= 0).
    """
    jS, wS = f.jS[:, :, cols], f.wS[:, cols]
    z = np.einsum("mik,mk->ik", jS, y)
    num = (wS * y).sum(axis=0)
    if mu is not None:
        lo, hi = p.lo[:, None], p.hi[:, None]
        mu = np.where(((mu > 0) & ~np.isfinite(hi)) | ((mu < 0) & ~np.isfinite(lo)), 0.0, mu)
        lam = z - mu
        with np.errstate(invalid="ignore"):
            h = np.where(mu > 0, hi * mu, np.where(mu < 0, lo * mu, 0.0))
        num = num - h.sum(axis=0)
    else:
        lam = z
        num = np.abs(num)
    den = (np.abs(lam) * p.s[:, None]).sum(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        lb = np.where(den > 0, num / den, 0.0)
    return np.maximum(np.nan_to_num(lb, nan=0.0, neginf=0.0), 0.0)
