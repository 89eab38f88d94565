"""The box-constrained least-norm problem of one configuration, by a primal active-set method
with exact linear algebra: the engine's fallback where DAQP's scaled QP falls short.

``min sum (tau_i / c_i)^2`` s.t. ``j tau = w``, ``lo <= tau <= hi``. With column scales c
(the weights) spread over many orders of magnitude no single scaling of the QP suits a
solver with absolute tolerances; here every step is solved in the caller's units instead: the
coordinates in the working set are held at their bounds, the others solve the
equality-constrained problem in the null-space split of their columns (``tau_F = a + N z``,
``a = pinv(j_F) rhs``, ``z`` the least-squares coefficient of the scaled null basis), which
holds ``j tau = w`` to the accuracy of j itself. The iteration is the textbook one (Nocedal &
Wright, Numerical Optimization, Algorithm 16.3): from a feasible point (the least-violation
point), step towards the working-set optimum until a bound blocks (it joins the set), and at a
working-set optimum drop the bound whose multiplier has the wrong sign, until none has.
"""

from __future__ import annotations

import numpy as np

__all__ = ["box_least_norm"]

_ACTIVE = 1e-9  # relative distance within which a coordinate is at its bound


def _free_optimum(j, w, c, fixed, tau):
    """The least-norm tau with the coordinates ``fixed`` held at ``tau``; None if the free
    columns cannot meet ``j tau = w`` (they can where tau itself does)."""
    free = np.flatnonzero(~fixed)
    out = tau.copy()
    rhs = w - j[:, fixed] @ tau[fixed]
    if free.size == 0:
        return out if np.abs(rhs).max() <= 1e-12 * max(1.0, np.abs(w).max()) else None
    u, sv, vt = np.linalg.svd(j[:, free])
    rank = int((sv > 1e-12 * sv[0]).sum()) if sv.size and sv[0] > 0 else 0
    a = vt[:rank].T @ ((u[:, :rank].T @ rhs) / sv[:rank])
    if np.abs(j[:, free] @ a - rhs).max() > 1e-9 * (np.abs(rhs).max() + np.abs(w).max()):
        return None
    null = vt[rank:].T
    cf = c[free]
    if null.shape[1]:
        a = a - null @ np.linalg.lstsq(null / cf[:, None], a / cf, rcond=None)[0]
    out[free] = a
    return out


def box_least_norm(j, w, c, lo, hi, start, max_iter: int | None = None):
    """Primal active-set solve of one box-constrained least-norm problem.

    Args:
        j: (m, n) full row rank; w: (m,); c: (n,) positive scales; lo, hi: (n,) bounds with
            +-inf; start: (n,) a feasible point (``j start = w`` and the bounds, to rounding).

    Returns:
        tau (n,), or None when the iteration did not settle (or the start is unusable).
    """
    m, n = j.shape
    tau = np.clip(start, lo, hi)
    scale = max(float(np.abs(tau).max()), 1e-300)
    d = _ACTIVE * scale
    at_lo, at_hi = tau <= lo + d, tau >= hi - d
    fixed = at_lo | at_hi
    tau = np.where(at_lo, lo, np.where(at_hi, hi, tau))
    for _ in range(max_iter or 8 * n + 8):
        target = _free_optimum(j, w, c, fixed, tau)
        if target is None:  # release one fixed coordinate (the largest scaled gradient)
            if not fixed.any():
                return None
            k = np.flatnonzero(fixed)[np.argmax(np.abs(tau[fixed] / c[fixed]))]
            fixed[k] = at_lo[k] = at_hi[k] = False
            continue
        p = target - tau
        if np.abs(p).max() <= 1e-13 * scale:
            # a working-set optimum: multipliers mu = tau / c^2 - j^T y, y from the free ones
            g = tau / (c * c)
            gs = float(np.abs(g).max()) or 1.0
            free = ~fixed
            y = np.linalg.lstsq(j[:, free].T, g[free] / gs, rcond=None)[0]
            mu = g / gs - j.T @ y
            wrong = np.where(at_lo, -mu, np.where(at_hi, mu, 0.0))  # > 0: pulls off the bound
            k = int(np.argmax(wrong))
            if wrong[k] <= 1e-12 * max(1.0, float(np.abs(mu).max())):
                return tau
            fixed[k] = at_lo[k] = at_hi[k] = False
            continue
        free = ~fixed
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(p > 0, (hi - tau) / p, np.where(p < 0, (lo - tau) / p, np.inf))
        room = np.where(free, np.maximum(room, 0.0), np.inf)
        k = int(np.argmin(room))
        alpha = min(1.0, float(room[k]))
        tau = tau + alpha * p
        if alpha < 1.0:  # the blocking bound joins the working set
            if p[k] > 0:
                tau[k], at_hi[k] = hi[k], True
            else:
                tau[k], at_lo[k] = lo[k], True
            fixed[k] = True
    return None
