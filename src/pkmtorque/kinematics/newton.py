"""Damped Newton on the configuration manifold, with minimum-norm steps.

``dq = -A^+ F`` by truncated SVD, so the redundant equations of a planar mechanism's point
loops and idle motions need no special care; steps are applied with ``pin.integrate`` (never
``q + dq``: free-flyer, spherical and continuous joints live on Lie groups) and a backtracking
line search on ``max |F|``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = ["NewtonResult", "newton", "min_norm_step"]

#: F(q) and A = dF/dq (in the tangent space) for a configuration q
System = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


def min_norm_step(a: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``-pinv(a) f`` by truncated SVD (relative tolerance 1e-10)."""
    return -np.linalg.lstsq(a, f, rcond=1e-10)[0]


@dataclass
class NewtonResult:
    """Where Newton stopped.

    Attributes:
        q: the last configuration (the best one reached).
        error: ``max |F(q)|`` there [m, rad].
        iterations: Newton steps taken.
        converged: whether ``error`` fell below the tolerance.
    """

    q: np.ndarray
    error: float
    iterations: int
    converged: bool


def newton(
    system: System,
    q: np.ndarray,
    model: pin.Model,
    tol: float = 1e-10,
    max_iter: int = 50,
    step: Callable[[np.ndarray, np.ndarray], np.ndarray] = min_norm_step,
) -> NewtonResult:
    """Damped Newton: minimum-norm steps (``step(a, f)``, default :func:`min_norm_step`),
    backtracking on max |F|.

    The system is left evaluated at the returned q (callers reuse its Jacobians).
    """
    f, a = system(q)
    err = float(np.abs(f).max()) if f.size else 0.0
    for it in range(max_iter):
        if err < tol:
            return NewtonResult(q, err, it, True)
        dq = step(a, f)
        if not np.all(np.isfinite(dq)):
            return NewtonResult(q, err, it, False)  # a target beyond floating point
        t = 1.0
        while True:
            qn = pin.integrate(model, q, t * dq)
            fn, an = system(qn)
            errn = float(np.abs(fn).max())
            if errn < err or t < 1e-4:
                break
            t *= 0.5
        if not errn < err:
            system(q)  # stalled: leave the system evaluated at the best q
            return NewtonResult(q, err, it, False)
        q, f, a, err = qn, fn, an, errn
    return NewtonResult(q, err, max_iter, err < tol)
