"""Smooth min-max for paths: min-max's actuator rating within a margin, continuous torques.

Min-max torques jump along a path wherever the optimal vertex switches (the optimum is a
vertex of a polytope that moves with the configuration): on the 4-RRR study circle by about
twice the peak between neighbouring samples. What a designer sizes an actuator by is the
*path's* peak, so for a batch of N configurations (a path) ``method="smooth"``:

1. computes the path's min-max peak ``T* = max_k t*_k`` (the largest per-sample optimum of
   the weighted peak, bounds included; :mod:`.minmax`);
2. at every sample takes the least 2-norm tau with ``j tau = w``,
   ``|tau_i| / s_i <= (1 + margin) T*`` and the bounds (a strictly convex QP,
   :func:`._leastnorm.least_norm`, only where the unconstrained least-norm tau breaks that box).

So the peak over the path is within ``1 + margin`` of min-max's (the actuators min-max would
need still suffice), every sample's 2-norm is at most min-max's (min-max's own tau is in the
box; hence a lower RMS), and the torques are continuous along a continuous path for
``margin > 0`` (the least-norm point of a box-cut affine set with non-empty interior moves
continuously with the data). ``margin`` is relative, default 0.02. On a single configuration
T* is its own optimum. Samples where the bounds admit no solution keep min-max's
least-violation answer (``feasible`` False).
"""

from __future__ import annotations

import numpy as np

from . import _leastnorm
from .minmax import minmax
from .problem import MethodResult, Problem
from .registry import register_method

__all__ = ["smooth", "DEFAULT_MARGIN"]

DEFAULT_MARGIN = 0.02


@register_method(
    "smooth",
    bounds=True,
    parameters=("margin", "weights"),
    along_path=True,
    label="smooth min-max",
    color="#9467bd",
    linestyle="-",
    description=(
        "for paths: the least-norm tau within (1 + margin) of the path's min-max peak "
        "(continuous torques); bounds enforced"
    ),
)
def smooth(p: Problem) -> MethodResult:
    """Least-norm tau within ``1 + margin`` of the path's min-max peak [N·m or N]."""
    if p.N == 0:
        return MethodResult(np.zeros((0, p.n)))
    margin = DEFAULT_MARGIN if p.margin is None else p.margin
    mm = minmax(p)
    s = p.s
    obj = (np.abs(mm.tau) / s).max(axis=1)
    ok = np.ones(p.N, bool) if mm.violation is None else mm.violation == 0
    if not ok.any():
        return mm
    cap = (1.0 + margin) * float(obj[ok].max()) * s
    lo, hi = np.maximum(p.lo, -cap), np.minimum(p.hi, cap)
    tau = mm.tau.copy()
    k = np.flatnonzero(ok)
    u, sv, vt = np.linalg.svd(p.j[k])  # j has full row rank: minmax checked it
    a = np.einsum("kji,kj->ki", vt[:, : p.m], np.einsum("kji,kj->ki", u, p.w[k]) / sv)
    inside = np.all((a >= lo) & (a <= hi), axis=1)
    tau[k[inside]] = a[inside]
    out = k[~inside]
    if out.size:
        o = _leastnorm.least_norm(p.j[out], p.w[out], np.ones(p.n), lo, hi)
        good = o.checked & o.feasible  # otherwise min-max's own tau (inside the box) stays
        tau[out[good]] = o.tau[good]
    return MethodResult(tau, violation=mm.violation)
