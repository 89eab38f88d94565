"""Minimum 2-norm distributions: the least-norm tau and its weighted variant, with bounds.

``minnorm``: the tau of least ``sum tau_i**2`` with ``j tau = w`` — without bounds the
pseudo-inverse ``tau = pinv(j) w`` (the paper's comparison method).

``weighted``: with ratings s (``weights``) the tau of least ``sum (tau_i / s_i)**2``. Without
bounds it is computed in the null-space split ``tau = a + N c`` (``a = pinv(j) w``, N an
orthonormal null-space basis, ``c = -pinv(S^-1 N) S^-1 a``): ``j tau = w`` then holds to the
accuracy of j itself whatever the spread of the weights (the weighted pseudo-inverse
``S pinv(j S) w`` misses w by ~1e-3 relative at a weight ratio of 1e12, where ``j S`` is
that ill-conditioned). Without weights it equals ``minnorm``.

With ``lower``/``upper`` both solve the box-constrained least-(weighted-)norm problem exactly
(a strictly convex QP per configuration, :func:`._leastnorm.least_norm`, only for the
configurations whose unbounded answer breaks a bound); where no solution of ``j tau = w`` meets
the bounds the answer is the least-violation point clipped into them, ``feasible`` False, as
for ``minmax``.
"""

from __future__ import annotations

import numpy as np

from . import _leastnorm
from ._linalg import check_actuation, regular
from .problem import MethodResult, Problem
from .registry import register_method

__all__ = ["minnorm", "weighted"]


def _split(p: Problem) -> tuple[np.ndarray, np.ndarray]:
    """``a = pinv(j) w`` (N, n) and an orthonormal null-space basis (N, n, r), one SVD."""
    u, sv, vt = np.linalg.svd(p.j)
    ok = regular(sv[:, -1], sv[:, 0])
    if not ok.all():
        check_actuation(p, np.where(ok, np.inf, 0.0))
    a = np.einsum("kji,kj->ki", vt[:, : p.m], np.einsum("kji,kj->ki", u, p.w) / sv)
    return a, np.swapaxes(vt[:, p.m :], 1, 2)


def _bounded(p: Problem, tau: np.ndarray, c: np.ndarray) -> MethodResult:
    """Re-solve with the bounds where the unbounded tau breaks them (c: the norm's scales)."""
    if not p.has_bounds:
        return MethodResult(tau)
    viol = np.maximum(p.lo - tau, tau - p.hi).max(axis=1)
    bad = np.flatnonzero(viol > 0)
    violation = np.zeros(p.N)
    if bad.size:
        o = _leastnorm.least_norm(p.j[bad], p.w[bad], c, p.lo, p.hi)
        tau = tau.copy()
        tau[bad] = o.tau
        violation[bad] = o.violation
    return MethodResult(tau, violation=violation)


@register_method(
    "minnorm",
    bounds=True,
    label="minimum-norm",
    color="#1f77b4",
    linestyle="--",
    description="the least 2-norm tau (pseudo-inverse, the paper's comparison); bounds enforced",
)
def minnorm(p: Problem) -> MethodResult:
    """tau of least sum tau_i**2 s.t. j tau = w (and the bounds) [N·m or N]."""
    if p.N == 0:
        return MethodResult(np.zeros((0, p.n)))
    a, _ = _split(p)
    return _bounded(p, a, np.ones(p.n))


@register_method(
    "weighted",
    bounds=True,
    parameters=("weights",),
    label="weighted minimum-norm",
    color="#2ca02c",
    linestyle="--",
    description="least weighted 2-norm, sum (tau_i / weights_i)**2; bounds enforced",
)
def weighted(p: Problem) -> MethodResult:
    """tau of least sum (tau_i / weights_i)**2 s.t. j tau = w (and the bounds) [N·m or N]."""
    if p.N == 0:
        return MethodResult(np.zeros((0, p.n)))
    a, null = _split(p)
    s = p.s
    if p.weights is None or p.r == 0:
        return _bounded(p, a, s)
    B = null / s[:, None]  # S^-1 N, (N, n, r): full column rank
    ub, sb, vbt = np.linalg.svd(B, full_matrices=False)
    c = -np.einsum("kji,kj->ki", vbt, np.einsum("kji,kj->ki", ub, a / s) / sb)
    return _bounded(p, a + np.einsum("kir,kr->ki", null, c), s)
