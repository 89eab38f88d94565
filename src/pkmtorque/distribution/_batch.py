"""Shared parts of the engine (:mod:`._engine`, :mod:`._leastnorm`): per-configuration
answers (:class:`Solved`), normalisation of a batch, the dual bound and the primal check.

Every configuration is normalised before a solver sees it (rows of j to unit norm, a scale
``sigma`` of the optimum from the data), so that the solvers' absolute tolerances act on O(1)
numbers whatever the scale of j, w and the bounds; every answer is then checked in the
caller's units (:func:`primal_ok`, :func:`dual_bound_rows`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._solvers import BIG

__all__ = [
    "Solved",
    "unit_rows",
    "t_scale",
    "bound_scale",
    "effort_scale",
    "forced_effort",
    "closes",
    "ratio",
    "dual_bound_rows",
    "chunks",
    "primal_ok",
    "CHUNK",
    "FEAS",
    "ACTIVE",
    "SUPPORT",
]

CHUNK = 2048  # configurations per vectorised build (bounds the memory of the matrices)
ACTIVE = 1e-9  # relative distance within which a constraint counts as active
FEAS = 1e-9  # relative primal tolerance of the checks
SUPPORT = 1e-6  # a working-set multiplier below this share of their sum counts as not binding


@dataclass(eq=False)
class Solved:
    """Per-configuration answers of the engine (batch axis first).

    Attributes:
        tau: (K, n) efforts [N·m or N], clipped into the bounds where infeasible.
        lower_bound: (K,) dual bound on the optimal weighted peak (NaN where infeasible).
        unique: (K,) whether the optimal set is a single point.
        violation: (K,) the smallest achievable bound violation where infeasible, else 0.
        feasible: (K,) whether some tau meets j tau = w and the bounds.
        checked: (K,) whether the answer passed the independent checks.
    """

    tau: np.ndarray
    lower_bound: np.ndarray
    unique: np.ndarray
    violation: np.ndarray
    feasible: np.ndarray
    checked: np.ndarray

    @classmethod
    def empty(cls, K: int, n: int) -> Solved:
        return cls(
            np.zeros((K, n)),
            np.full(K, np.nan),
            np.zeros(K, bool),
            np.zeros(K),
            np.ones(K, bool),
            np.zeros(K, bool),
        )

    def take(self, rows) -> Solved:
        """The configurations ``rows`` as a new :class:`Solved`."""
        return Solved(*(getattr(self, f)[rows] for f in Solved.__dataclass_fields__))

    def put(self, rows, other: Solved) -> None:
        for name in ("tau", "lower_bound", "unique", "violation", "feasible", "checked"):
            getattr(self, name)[rows] = getattr(other, name)


# --------------------------------------------------------------------------------------------
# helpers


def unit_rows(j: np.ndarray, w: np.ndarray):
    """j and w with the rows of j scaled to unit norm, and the norms (K, m)."""
    rho = np.sqrt(np.einsum("kij,kij->ki", j, j))
    rho = np.where(rho > 0, rho, 1.0)
    return j / rho[..., None], w / rho, rho


def t_scale(A: np.ndarray, b: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """``|b|^2 / ||A^T b||_1``, a lower bound of ``min ||x||_inf`` s.t. ``A x = b`` (K,)."""
    g = np.abs(np.einsum("kij,ki->kj", A, b)).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (b * b).sum(axis=1) / g
    return np.where((t > 0) & np.isfinite(t), t, fallback)


def forced_effort(lo: np.ndarray, hi: np.ndarray, c) -> np.ndarray:
    """``max_i`` of the effort the bounds force on tau_i (``lower_i > 0`` or ``upper_i < 0``)
    over c_i: a lower bound of the weighted peak of every feasible tau, 0 where none (K,)."""
    f = np.maximum(np.where(lo > 0, lo, 0.0), np.where(hi < 0, -hi, 0.0))
    return (f / c).max(axis=1)


def bound_scale(lo: np.ndarray, hi: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Where w = 0, a scale of the optimum from the bounds (K,): the largest effort / c they
    force (:func:`forced_effort`), else the largest finite |bound| / c, else 1."""
    b = np.maximum(np.where(np.isfinite(lo), np.abs(lo), 0), np.where(np.isfinite(hi), hi, 0))
    b = np.maximum(b, np.where(np.isfinite(hi), -hi, 0)) / c
    f, m = forced_effort(lo, hi, c), b.max(axis=1)
    return np.where(f > 0, f, np.where(m > 0, m, 1.0))


def effort_scale(A: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray, c) -> np.ndarray:
    """The scale of a bounded problem's efforts / c (K,): the larger of two lower bounds of
    its optimum, :func:`t_scale`'s from the unit-row equations ``A x = b`` and the effort the
    bounds force (:func:`forced_effort`); the bounds' scale where w = 0. Bounds that force
    efforts far beyond the wrench's (a preload of 1e9 against a load of 1) would otherwise
    leave the LP's numbers spanning both magnitudes, where DAQP's absolute tolerances called
    feasible problems infeasible."""
    return np.maximum(t_scale(A, b, bound_scale(lo, hi, c)), forced_effort(lo, hi, c))


def ratio(x: np.ndarray, d: np.ndarray, fill: float) -> np.ndarray:
    """x / d clamped to [-BIG, BIG], ``fill`` where x is infinite (no bound)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        r = np.clip(x / d, -BIG, BIG)
    return np.where(np.isfinite(x), r, fill)


def dual_bound_rows(j, w, y, mu, lo, hi, s) -> np.ndarray:
    """Weak-duality lower bounds on the optimal weighted peak, batch axis first.

    For any y (m,) and mu (n,) every feasible tau has ``w.y = tau.(j^T y - mu) + tau.mu <=
    t ||S (j^T y - mu)||_1 + h(mu)`` with ``h_i = upper_i mu_i`` (mu_i > 0) or ``lower_i mu_i``
    (mu_i < 0); so ``t >= (w.y - h(mu)) / ||S (j^T y - mu)||_1``, from the data alone.

    Args:
        j: (K, m, n); w: (K, m); y: (K, m); mu: (K, n) or None; lo, hi: (n,) or (K, n) with
            +-inf; s: (n,) weights.

    Returns:
        (K,) bounds >= 0.
    """
    lam = np.einsum("kij,ki->kj", j, y)
    num = (w * y).sum(axis=1)
    if mu is not None:
        lo, hi = np.broadcast_to(lo, mu.shape), np.broadcast_to(hi, mu.shape)
        mu = np.where(((mu > 0) & ~np.isfinite(hi)) | ((mu < 0) & ~np.isfinite(lo)), 0.0, mu)
        with np.errstate(invalid="ignore"):
            h = np.where(mu > 0, hi * mu, np.where(mu < 0, lo * mu, 0.0)).sum(axis=1)
        free = ~(mu != 0).any(axis=1)
        num = np.where(free, np.abs(num), num - h)
        lam = lam - mu
    else:
        num = np.abs(num)
    den = (np.abs(lam) * s).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        lb = np.where(den > 0, num / den, 0.0)
    return np.maximum(np.nan_to_num(lb, nan=0.0, posinf=0.0, neginf=0.0), 0.0)


def closes(obj: np.ndarray, lb: np.ndarray, tol: float) -> np.ndarray:
    """Where the certificate closes: the dual bound within ``tol`` (relative) below the
    objective, and not above it (a lower bound above an attained objective is broken, not a
    proof); ``obj == 0`` needs none (K,)."""
    return ((obj - lb <= tol * obj) & (lb - obj <= tol * obj)) | (obj == 0)


def chunks(K: int):
    for a in range(0, K, CHUNK):
        yield slice(a, min(K, a + CHUNK))


def primal_ok(j, w, tau, lo, hi) -> np.ndarray:
    """Whether each tau (K, n) meets ``j tau = w`` and the bounds to rounding (K,)."""
    with np.errstate(invalid="ignore", over="ignore"):
        res = np.abs(np.einsum("kij,kj->ki", j, tau) - w).max(axis=1)
        scale = (np.einsum("kij,kj->ki", np.abs(j), np.abs(tau)) + np.abs(w)).max(axis=1)
        peak = np.abs(tau).max(axis=1)
        viol = np.maximum(lo - tau, tau - hi).max(axis=1)
        return (res <= FEAS * scale) & ((viol <= FEAS * peak) | (viol <= 0))
