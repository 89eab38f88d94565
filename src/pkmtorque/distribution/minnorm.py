"""Minimum 2-norm distributions: the pseudo-inverse and its weighted variant.

``minnorm``: ``tau = pinv(j) w`` minimises ``sum tau_i**2`` (the paper's comparison method).

``weighted``: with ratings s (``weights``) it minimises ``sum (tau_i / s_i)**2``, i.e. the
weighted pseudo-inverse ``tau = W j^T (j W j^T)^-1 w`` with ``W = diag(s**2)``. It is computed
as ``tau = S pinv(j S) w`` (S = diag(s)), the same solution without forming the normal matrix
``j W j^T`` (whose condition number is the square of that of ``j S``). Without weights it
equals ``minnorm``.

Both use a batched SVD, which also gives the exact actuation-rank test.
"""

from __future__ import annotations

import numpy as np

from ._linalg import check_actuation, regular
from .problem import MethodResult, Problem
from .registry import register_method

__all__ = ["minnorm", "weighted"]


def _pinv_solve(p: Problem, js: np.ndarray) -> np.ndarray:
    """pinv(js) w per sample, with the rank test done on j itself."""
    u, sv, vt = np.linalg.svd(js, full_matrices=False)
    ok = regular(sv[:, -1], sv[:, 0])
    if not ok.all():
        check_actuation(p, np.where(ok, np.inf, 0.0))
    return np.einsum("kji,kj->ki", vt, np.einsum("kji,kj->ki", u, p.w) / sv)


@register_method(
    "minnorm",
    label="minimum-norm",
    color="#1f77b4",
    linestyle="--",
    description="pseudo-inverse: the minimum 2-norm tau (the paper's comparison)",
)
def minnorm(p: Problem) -> MethodResult:
    """tau = pinv(j) w, the least-squares-norm solution [N·m or N]."""
    if p.N == 0:
        return MethodResult(np.zeros((0, p.n)))
    return MethodResult(_pinv_solve(p, p.j))


@register_method(
    "weighted",
    label="weighted minimum-norm",
    color="#2ca02c",
    linestyle="--",
    description="minimum weighted 2-norm, sum (tau_i / weights_i)**2",
)
def weighted(p: Problem) -> MethodResult:
    """tau minimising sum (tau_i / weights_i)**2 s.t. j tau = w [N·m or N]."""
    if p.N == 0:
        return MethodResult(np.zeros((0, p.n)))
    s = p.s
    return MethodResult(_pinv_solve(p, p.j * s) * s)
