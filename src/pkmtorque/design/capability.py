"""Force capability: the wrenches the actuators can hold, {j tau : lower <= tau <= upper}.

The set is a zonotope: the image of the box of actuator efforts under ``j``, with centre
``c = j (lower + upper) / 2`` and generators the columns ``g_i`` of ``j diag((upper - lower)
/ 2)``, so ``Z = {c + sum_i x_i g_i : -1 <= x_i <= 1}``. Its support in a direction ``u`` is
``u . c + sum_i |u . g_i|``. For an m-dimensional ``j`` of full row rank every facet of Z is
parallel to m - 1 generators: each (m - 1)-subset of generators spanning a hyperplane gives a
normal ``n`` and the two facets ``n . w <= n . c + sum_i |n . g_i|`` and the same for ``-n``
(Gouttefarde & Krut's hyperplane shifting method, which pycapacity implements too); parallel
normals from different subsets are one facet. Every such inequality is a supporting
half-space whatever rounding does to ``n``, so the facets below never cut into Z.

What a designer asks of Z, all exact (closed forms on the facets, no LP), batched over N
configurations:

* :meth:`Capability.max_along`: how far a load can grow along a direction ``d`` on top of a
  load already carried (the ``offset``, e.g. gravity): the largest ``s >= 0`` with
  ``offset + s d`` in Z;
* :attr:`Capability.force_radius`, :attr:`Capability.moment_radius`: the largest pure force
  (moment) magnitude available in every direction at the offset: the radius of the largest
  ball of the force (moment) subspace, centred at the offset, inside Z;
* :attr:`Capability.vertices` (m <= 3) and :meth:`Capability.faces` (m = 3), for figures.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError, ShapeError, SingularityError, as_float_array, require_finite

__all__ = ["Capability", "capability", "FORCE_COMPONENTS", "MOMENT_COMPONENTS"]

#: the wrench components of forces [N] and of moments [N·m]
FORCE_COMPONENTS = ("fx", "fy", "fz")
MOMENT_COMPONENTS = ("mx", "my", "mz")
_COMPONENTS = FORCE_COMPONENTS + MOMENT_COMPONENTS

#: relative tolerance: a generator subset spans a hyperplane when its (m-1)-th singular value
#: exceeds this times its largest; two unit normals are parallel within it
_RANK_TOL = 1e-9
#: relative tolerance of the inside test (rounding of b - H w)
_INSIDE_TOL = 1e-9


def _bounds(value: Any, n: int, key: str) -> np.ndarray:
    arr = as_float_array(value, key)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ShapeError(
            f"expected one bound or {n} (one per actuator), got shape {arr.shape}", key=key
        )
    if not np.all(np.isfinite(arr)):
        raise InputError(
            "the capability needs a finite bound for every actuator (an unbounded actuator "
            "makes the available wrench set unbounded)",
            key=key,
            value=arr.tolist(),
        )
    return arr


def _components(components: Sequence[str] | None, m: int) -> tuple[str, ...] | None:
    if components is None:
        return None
    comps = tuple(str(c) for c in components)
    if len(comps) != m:
        raise ShapeError(
            f"expected {m} wrench components (one per row of j), got {comps}", key="components"
        )
    for c in comps:
        if c not in _COMPONENTS:
            raise InputError(
                f"unknown wrench component '{c}'",
                key="components",
                value=c,
                valid=list(_COMPONENTS),
            )
    if len(set(comps)) != m:
        raise InputError(f"a wrench component is given twice in {comps}", key="components")
    return comps


def _normals(gens: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals of the hyperplanes spanned by every (m-1)-subset of the generators.

    Args:
        gens: (N, m, n) generators.

    Returns:
        (N, S, m) normals (S = C(n, m-1) subsets, in ``itertools.combinations`` order) and
        (N, S) whether the subset spans a hyperplane.
    """
    big_n, m, n = gens.shape
    if m == 1:
        return np.ones((big_n, 1, 1)), np.ones((big_n, 1), bool)
    subsets = np.array(list(itertools.combinations(range(n), m - 1)), dtype=int)
    sub = np.moveaxis(gens[:, :, subsets], 2, 1)  # (N, S, m, m-1)
    u, s, _ = np.linalg.svd(sub, full_matrices=True)
    normal = u[..., :, -1]
    spans = s[..., -1] > _RANK_TOL * np.maximum(s[..., 0], np.finfo(float).tiny)
    return normal, spans


@dataclass(frozen=True, eq=False)
class Capability:
    """The available wrench set {j tau : lower <= tau <= upper} at one or N configurations.

    Build it with :func:`capability`. Arrays carry a leading batch axis of length N when the
    matrices came as a batch; where ``regular`` is False (``j`` rank-deficient: the set is
    flat) the facets, ``max_along`` and the radii are NaN and the vertices empty.

    Attributes:
        center: (m,) or (N, m) centre ``c = j (lower + upper) / 2`` [N, N·m].
        generators: (m, n) or (N, m, n) generators ``j diag((upper - lower) / 2)``.
        offset: (m,) or (N, m) the load already carried, about which ``max_along`` and the
            radii are measured [N, N·m].
        components: the names of the rows (``fx fy mz`` ...), or ``None``.
        normals: (S, m) or (N, S, m) unit normals of the (m - 1)-subsets of generators.
        spans: (S,) or (N, S) whether each subset spans a hyperplane (gives two facets).
        regular: whether j has full row rank (bool, or (N,)).
    """

    center: np.ndarray
    generators: np.ndarray
    offset: np.ndarray
    components: tuple[str, ...] | None
    normals: np.ndarray
    spans: np.ndarray
    regular: np.ndarray | bool

    # ------------------------------------------------------------------ shape
    @property
    def batched(self) -> bool:
        return self.center.ndim == 2

    @property
    def m(self) -> int:
        """The wrench dimension."""
        return self.center.shape[-1]

    def __len__(self) -> int:
        if not self.batched:
            raise TypeError("an unbatched Capability has no len()")
        return self.center.shape[0]

    def __getitem__(self, k: int) -> Capability:
        """The k-th configuration of a batch, unbatched."""
        if not self.batched:
            raise TypeError("an unbatched Capability cannot be indexed")
        return Capability(
            self.center[k],
            self.generators[k],
            self.offset[k],
            self.components,
            self.normals[k],
            self.spans[k],
            bool(self.regular[k]),
        )

    def _b(self) -> tuple[np.ndarray, ...]:
        """Batched views: c, g, o (N, ...), normals (N, S, m), valid (N, S), h (N, S) the
        support offsets sum_i |n . g_i|, a (N, S) = n . (o - c)."""
        c, g, o = (np.atleast_2d(self.center), self.generators, np.atleast_2d(self.offset))
        if not self.batched:
            g = g[None]
        nrm = self.normals if self.batched else self.normals[None]
        spans = self.spans if self.batched else self.spans[None]
        valid = spans & np.atleast_1d(self.regular)[:, None]
        h = np.abs(np.einsum("ksm,kmi->ksi", nrm, g)).sum(axis=2)
        a = np.einsum("ksm,km->ks", nrm, o - c)
        return c, g, o, nrm, valid, h, a

    def _out(self, x: np.ndarray) -> Any:
        return x if self.batched else x[0]

    def _scale(self, c: np.ndarray, g: np.ndarray, o: np.ndarray) -> np.ndarray:
        """(N,) a size of the set and the offset, for relative tolerances."""
        return (
            np.linalg.norm(g, axis=1).sum(axis=1)
            + np.linalg.norm(c, axis=1)
            + np.linalg.norm(o, axis=1)
        )

    # ------------------------------------------------------------------ facets
    @property
    def facets(self) -> tuple[np.ndarray, np.ndarray]:
        """The facets ``(H, b)``: ``w`` is in the set exactly where ``H w <= b``.

        Unbatched: H (F, m) with unit rows and b (F,), every facet once (parallel normals
        from different generator subsets merged). Batched: H (N, 2S, m) and b (N, 2S), the
        rows of sample k that are not facets of it (a subset spanning no hyperplane, or one
        parallel to an earlier subset) set to ``H = 0, b = +inf`` (always satisfied); all
        NaN where j is rank-deficient.
        """
        c, _, _, nrm, valid, h, _ = self._b()
        nc = np.einsum("ksm,km->ks", nrm, c)
        # merge parallel normals: a subset is kept unless an earlier valid one is parallel
        gram = np.abs(np.einsum("ksm,ktm->kst", nrm, nrm)) > 1.0 - _RANK_TOL
        earlier = np.tril(np.ones(gram.shape[1:], bool), -1)
        dup = np.any(gram & earlier[None] & valid[:, None, :], axis=2)
        keep = valid & ~dup
        hh = np.concatenate([nrm, -nrm], axis=1)
        bb = np.concatenate([nc + h, -nc + h], axis=1)
        keep2 = np.concatenate([keep, keep], axis=1)
        if not self.batched:
            if not self.regular:
                raise SingularityError(
                    "j is rank-deficient: the available wrench set is flat (no facets)",
                    "actuation",
                    0.0,
                )
            return hh[0][keep2[0]], bb[0][keep2[0]]
        hh = np.where(keep2[..., None], hh, 0.0)
        bb = np.where(keep2, bb, np.inf)
        bad = ~np.atleast_1d(self.regular)
        hh[bad], bb[bad] = np.nan, np.nan
        return hh, bb

    def contains(self, w: Any) -> np.ndarray | bool:
        """Whether wrenches are in the set (to a relative 1e-9).

        Args:
            w: (m,) one wrench, or (N, m) one per configuration of a batch [N, N·m].
        """
        c, g, o, nrm, valid, h, _ = self._b()
        wa = np.atleast_2d(as_float_array(w, "wrench"))
        if wa.shape[-1] != self.m or wa.ndim != 2:
            raise ShapeError(
                f"expected {self.m} values per wrench, got shape {wa.shape}", key="wrench"
            )
        a = np.abs(np.einsum("ksm,km->ks", nrm, wa - c))
        tol = _INSIDE_TOL * self._scale(c, g, wa)
        ok = np.all(~valid | (a <= h + tol[:, None]), axis=1) & np.atleast_1d(self.regular)
        return ok if self.batched else bool(ok[0])

    @property
    def holds_offset(self) -> np.ndarray | bool:
        """Whether the offset itself (the load already carried) is in the set."""
        return self.contains(self.offset)

    # ------------------------------------------------------------------ margins
    def max_along(self, directions: Any) -> np.ndarray | float:
        """The largest ``s >= 0`` with ``offset + s d`` in the set, per direction ``d``.

        ``s`` is in units of ``d`` (give unit vectors for a magnitude in N or N·m). NaN where
        the offset itself is outside the set (it cannot be held: check :attr:`holds_offset`)
        or j is rank-deficient; ``inf`` for ``d = 0``.

        Args:
            directions: (m,) one direction, (K, m) several, or (N, K, m) per configuration.

        Returns:
            A float for one direction unbatched, (K,) for several, (N,) or (N, K) batched.
        """
        d = as_float_array(directions, "directions")
        if d.shape[-1:] != (self.m,) or d.ndim > 3 or (d.ndim == 3 and not self.batched):
            raise ShapeError(
                f"expected directions of {self.m} values ((m,), (K, m) or (N, K, m)), got "
                f"shape {d.shape}",
                key="directions",
            )
        require_finite(d, "directions")
        single = d.ndim == 1
        c, g, o, nrm, valid, h, a = self._b()
        dk = d[None, None] if d.ndim == 1 else (d[None] if d.ndim == 2 else d)
        rate = np.einsum("ksm,kdm->ksd", nrm, dk)  # (N, S, K)
        margin = h[..., None] - np.sign(rate) * a[..., None]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(valid[..., None] & (rate != 0), margin / np.abs(rate), np.inf)
        s = s.min(axis=1)  # (N, K)
        inside = self._inside_offset(c, g, o, valid, h, a)
        s = np.where(inside[:, None], np.maximum(s, 0.0), np.nan)
        if single:
            s = s[:, 0]
        if self.batched:
            return s
        return float(s[0]) if single else s[0]

    def _inside_offset(self, c, g, o, valid, h, a) -> np.ndarray:
        tol = _INSIDE_TOL * self._scale(c, g, o)
        ok = np.all(~valid | (np.abs(a) <= h + tol[:, None]), axis=1)
        return ok & np.atleast_1d(self.regular)

    def radius(self, rows: Sequence[int]) -> tuple[np.ndarray | float, np.ndarray]:
        """The largest r such that ``offset + u`` is in the set for every ``u`` with
        ``|u| <= r`` in the subspace of the given rows (the other components zero), and the
        weakest direction (a unit vector of that subspace along which ``r`` is reached).

        Args:
            rows: indices of the wrench components spanning the subspace.

        Returns:
            (r, direction): r a float or (N,) (NaN where the offset is outside the set or j
            is rank-deficient; 0 where the offset is on the boundary), direction (m,) or
            (N, m).
        """
        rows = np.asarray(rows, dtype=int)
        c, g, o, nrm, valid, h, a = self._b()
        if rows.size == 0:
            nan = np.full(len(c), np.nan)
            return self._out(nan), self._out(np.full((len(c), self.m), np.nan))
        proj = np.linalg.norm(nrm[..., rows], axis=2)  # (N, S)
        tiny = _RANK_TOL * np.maximum(np.abs(nrm).max(axis=2), 1e-300)
        use = valid & (proj > tiny)
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(use, (h - np.abs(a)) / proj, np.inf)
        best = np.argmin(r, axis=1)
        k = np.arange(len(c))
        value = r[k, best]
        sign = np.where(a[k, best] >= 0, 1.0, -1.0)
        direction = np.zeros((len(c), self.m))
        direction[:, rows] = sign[:, None] * nrm[k, best][:, rows] / proj[k, best][:, None]
        inside = self._inside_offset(c, g, o, valid, h, a)
        value = np.where(inside, np.maximum(value, 0.0), np.nan)
        direction[~inside] = np.nan
        if self.batched:
            return value, direction
        return float(value[0]), direction[0]

    def _rows_of(self, names: tuple[str, ...], what: str) -> list[int]:
        if self.components is None:
            raise InputError(
                f"the {what} radius needs the names of the wrench components: give "
                "components= (mech.wrench_components)",
                key="components",
            )
        return [k for k, c in enumerate(self.components) if c in names]

    @property
    def force_radius(self) -> np.ndarray | float:
        """The largest pure force magnitude available in every direction at the offset [N]
        (the moment rows zero); NaN where the task has no force component."""
        return self.radius(self._rows_of(FORCE_COMPONENTS, "force"))[0]

    @property
    def moment_radius(self) -> np.ndarray | float:
        """The largest pure moment magnitude available in every direction at the offset
        [N·m] (the force rows zero); NaN where the task has no moment component."""
        return self.radius(self._rows_of(MOMENT_COMPONENTS, "moment"))[0]

    # ------------------------------------------------------------------ geometry
    @property
    def volume(self) -> np.ndarray | float:
        """The set's volume, ``2^m sum |det g_S|`` over the m-subsets S of generators
        [product of the rows' units]."""
        g = self.generators if self.batched else self.generators[None]
        m, n = g.shape[1:]
        subsets = np.array(list(itertools.combinations(range(n), m)), dtype=int)
        dets = np.abs(np.linalg.det(np.moveaxis(g[:, :, subsets], 2, 1)))
        vol = 2.0**m * dets.sum(axis=1)
        return vol if self.batched else float(vol[0])

    @property
    def vertices(self) -> np.ndarray | list[np.ndarray]:
        """The vertices (V, m) for m <= 3: an interval (m = 1), a polygon counter-clockwise
        (m = 2) or the vertices of a polytope (m = 3); a list of them for a batch (empty
        where j is rank-deficient).

        Raises:
            InputError: m > 3.
        """
        if self.m > 3:
            raise InputError(
                f"vertices are given for m <= 3 wrench components, not {self.m}", key="vertices"
            )
        if self.batched:
            return [self[k].vertices for k in range(len(self))]
        if not self.regular:
            return np.zeros((0, self.m))
        if self.m == 1:
            h = float(np.abs(self.generators).sum())
            return np.array([[self.center[0] - h], [self.center[0] + h]])
        if self.m == 2:
            return _polygon(self.center, self.generators)
        return _unique_rows(np.concatenate(self.faces()), self._scale_one())

    def _scale_one(self) -> float:
        return float(np.linalg.norm(self.generators, axis=0).sum() + np.linalg.norm(self.center))

    def faces(self) -> list[np.ndarray]:
        """The facets of a 3-D set as polygons: a list of (k, 3) vertex arrays, each in
        order around its facet (for figures). Unbatched, m = 3 only.

        Raises:
            InputError: m != 3 or a batch; SingularityError: j rank-deficient.
        """
        if self.batched or self.m != 3:
            raise InputError(
                "faces are given for one configuration of m = 3 components", key="faces"
            )
        if not self.regular:
            raise SingularityError("j is rank-deficient: the set is flat", "actuation", 0.0)
        hh, _ = self.facets
        g = self.generators
        scale = np.linalg.norm(g, axis=0)
        out = []
        for n in hh:
            dots = n @ g
            flat = np.abs(dots) <= _RANK_TOL * np.maximum(scale, 1e-300)
            base = self.center + g[:, ~flat] @ np.sign(dots[~flat])
            # an orthonormal basis (e1, e2) of the facet's plane
            e1 = np.linalg.svd(np.eye(3) - np.outer(n, n))[0][:, 0]
            e2 = np.cross(n, e1)
            basis = np.stack([e1, e2], axis=1)  # (3, 2)
            poly2 = _polygon(np.zeros(2), basis.T @ g[:, flat])
            out.append(base + poly2 @ basis.T)
        return out


def _polygon(center: np.ndarray, gens: np.ndarray) -> np.ndarray:
    """The vertices of the 2-D zonotope ``center + sum [-1, 1] g_i``, counter-clockwise.

    Generators turned into the upper half-plane and sorted by angle (parallel ones merged)
    are the edges, doubled, of the lower chain from ``center - sum g_i``; their negatives
    close the polygon.
    """
    g = np.asarray(gens, dtype=float).T  # (n, 2)
    norms = np.linalg.norm(g, axis=1)
    g = g[norms > _RANK_TOL * max(float(norms.max(initial=0.0)), 1e-300)]
    if len(g) == 0:
        return center[None].copy()
    flip = (g[:, 1] < 0) | ((g[:, 1] == 0) & (g[:, 0] < 0))
    g[flip] *= -1
    ang = np.arctan2(g[:, 1], g[:, 0])
    order = np.argsort(ang, kind="stable")
    g, ang = g[order], ang[order]
    merged = [g[0]]
    last = ang[0]
    for gi, ai in zip(g[1:], ang[1:]):
        if abs(ai - last) <= _RANK_TOL:
            merged[-1] = merged[-1] + gi
        else:
            merged.append(gi)
            last = ai
    edges = 2.0 * np.array(merged)
    start = center - np.sum(g, axis=0)
    if len(edges) == 1:  # a segment
        return np.array([start, start + edges[0]])
    steps = np.concatenate([edges, -edges])[:-1]
    return start + np.concatenate([np.zeros((1, 2)), np.cumsum(steps, axis=0)])


def _unique_rows(x: np.ndarray, scale: float) -> np.ndarray:
    """Rows of x without near-duplicates (relative 1e-9 of ``scale``)."""
    q = np.round(x / max(scale, 1e-300) * 1e9)
    _, idx = np.unique(q, axis=0, return_index=True)
    return x[np.sort(idx)]


def capability(
    j: Any,
    lower: Any,
    upper: Any,
    offset: Any = None,
    *,
    components: Sequence[str] | None = None,
) -> Capability:
    """The available wrench set {j tau : lower <= tau <= upper} (a zonotope).

    Args:
        j: actuation matrix (m, n), or a batch (N, m, n) (``w = j @ tau``); finite.
        lower: lower bounds on tau, one for all or (n,) [N·m or N]; finite.
        upper: upper bounds on tau, one for all or (n,); finite, ``>= lower``.
        offset: the load already carried (m,) or (N, m) [N, N·m] (e.g. gravity on the
            end-effector): ``max_along`` and the radii are measured from it; default zero.
        components: the names of j's rows (``mech.wrench_components``), for the force and
            moment radii.

    Returns:
        The :class:`Capability`.

    Raises:
        ShapeError: bad shapes, NaN or infinite values in j or the offset.
        InputError: infinite bounds, ``lower > upper``, unknown components.

    Example::

        cap = pk.capability(j, -0.5, 0.5, components=mech.wrench_components)
        cap.force_radius            # [N]
        cap.max_along([0, -1, 0])   # the largest fy <= 0 it holds [N]
    """
    ja = as_float_array(j, "j")
    if ja.ndim not in (2, 3) or ja.shape[-2] < 1 or ja.shape[-1] < 1:
        raise ShapeError(f"expected j of shape (m, n) or (N, m, n), got {ja.shape}", key="j")
    if not np.all(np.isfinite(ja)):
        raise ShapeError("NaN or infinite values in j", key="j")
    batched = ja.ndim == 3
    jb = ja if batched else ja[None]
    big_n, m, n = jb.shape
    lo, hi = _bounds(lower, n, "lower"), _bounds(upper, n, "upper")
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        k = int(bad[0])
        raise InputError(
            f"lower bound {lo[k]:g} exceeds upper bound {hi[k]:g} of actuator {k}",
            key="lower",
            value=lo.tolist(),
        )
    comps = _components(components, m)
    if offset is None:
        off = np.zeros((big_n, m))
    else:
        off = as_float_array(offset, "offset")
        if off.shape not in ((m,), (big_n, m)) or (off.ndim == 2 and not batched):
            raise ShapeError(
                f"expected {m} values (or {big_n} rows of {m}), got shape {off.shape}", key="offset"
            )
        require_finite(off, "offset")
        off = np.broadcast_to(off, (big_n, m)).astype(float)
    center = jb @ ((lo + hi) / 2.0)
    gens = jb * ((hi - lo) / 2.0)[None, None, :]
    normals, spans = _normals(gens)
    # full-dimensional where the generators (not j: a zero-width actuator adds nothing) span
    sv = np.linalg.svd(gens, compute_uv=False)
    if n >= m:
        regular = (sv[:, 0] > 0) & (sv[:, m - 1] > _RANK_TOL * sv[:, 0])
    else:
        regular = np.zeros(big_n, bool)
    if not batched:
        return Capability(center[0], gens[0], off[0], comps, normals[0], spans[0], bool(regular[0]))
    return Capability(center, gens, off, comps, normals, spans, regular)
