"""The paper's algorithm (Choi, Seo & Lee, Sec. 2 and 3.3), as published, for r = 1.

``tau(c) = tau_p + c tau_n`` (Eq. (3)) with

* ``tau_p`` the particular solution of the square system with the redundant actuator dropped
  (Eq. (4), (9), (10)); default the last one, or ``drop``;
* ``tau_n`` the null-space solution of ``j tau_n = 0`` (Eq. (5), (11)) from the row echelon
  form: Gauss-Jordan elimination with partial pivoting on j, the free variable set to 1;
* ``c`` by vertex search: the objective ``max_i |tau_i(c)|`` (``/ weights_i`` when given) is
  piecewise linear in c, so its minimum is at a vertex — a crossing ``tau_i(c) = ±tau_k(c)``
  or a zero ``tau_i(c) = 0`` (Fig. 4); all are evaluated and the best is taken (ties: the
  smallest 2-norm).

Its limitation (Sec. 5): where the square sub-matrix is singular there is no particular
solution, and this raises ``SingularityError(kind="square")``. ``minmax`` gives the same optimal
value wherever both apply and has no such limitation.
"""

from __future__ import annotations

import numpy as np

from pkmtorque.errors import InputError

from ._linalg import check_actuation, drop_keep, solve_square
from .problem import MethodResult, Problem
from .registry import METHODS, register_method

__all__ = ["nullspace", "particular_and_null", "best_coefficient", "rref_null_vector"]


def rref_null_vector(j: np.ndarray, order: list[int]) -> np.ndarray:
    """Null vector of each (m, m+1) j by Gauss-Jordan elimination, free variable = 1.

    Args:
        j: (N, m, m + 1); the first m columns of ``j[:, :, order]`` must be regular.
        order: column order; the last one is the free variable.

    Returns:
        (N, m + 1) with ``j @ x = 0`` and ``x[order[-1]] = 1``.
    """
    A = j[:, :, order].astype(float, copy=True)
    N, m, n = A.shape
    rows = np.arange(N)
    for k in range(m):
        piv = k + np.argmax(np.abs(A[:, k:, k]), axis=1)  # partial pivoting
        top = A[rows, k].copy()
        A[rows, k] = A[rows, piv]
        A[rows, piv] = top
        A[:, k] /= A[:, k, k][:, None]
        fac = A[:, :, k].copy()
        fac[:, k] = 0.0
        A -= fac[:, :, None] * A[:, k][:, None, :]
    x = np.empty((N, n))
    x[:, np.asarray(order[:m])] = -A[:, :, m]
    x[:, order[m]] = 1.0
    return x


def particular_and_null(p: Problem) -> tuple[np.ndarray, np.ndarray]:
    """The two parts of ``tau(c) = tau_p + c tau_n`` (Eq. (3)), per sample.

    Args:
        p: the validated problem, r = 1.

    Returns:
        ``tau_p`` (N, n): the particular solution, zero at the dropped actuator (Eq. (4),
        (10)) [N·m or N]; ``tau_n`` (N, n): the null vector, 1 at the dropped actuator
        (Eq. (5), (11)), so that ``c`` is the dropped actuator's effort.

    Raises:
        SingularityError: j rank-deficient (``kind="actuation"``) or the square sub-matrix
            without the dropped actuator singular (``kind="square"``).
    """
    check_actuation(p)
    drop, keep = drop_keep(p)
    tp = np.zeros((p.N, p.n))
    tp[:, list(keep)] = solve_square(p, keep, drop)
    tn = rref_null_vector(p.j, list(keep) + list(drop))
    return tp, tn


def best_coefficient(p: Problem, tp: np.ndarray, tn: np.ndarray) -> np.ndarray:
    """The vertex search: the c minimising ``max_i |tp_i + c tn_i| / weights_i``, per sample.

    The objective is piecewise linear and convex in c, so its minimum is at a vertex: a
    crossing ``tau_i(c) = +-tau_k(c)`` or a zero ``tau_i(c) = 0`` (Fig. 4). Every one is
    evaluated and the best taken; ties go to the smallest 2-norm of tau.

    Args:
        p: the problem (its weights, if any).
        tp, tn: (N, n) from :func:`particular_and_null`.

    Returns:
        (N,) the optimal coefficients [N·m or N].
    """
    s = p.s
    al, be = tp / s, tn / s  # |tau_i(c)| / s_i = |al_i + be_i c|
    iu, ku = np.triu_indices(p.n, 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cands = np.concatenate(
            [
                (al[:, ku] - al[:, iu]) / (be[:, iu] - be[:, ku]),  # tau_i = +tau_k
                (-al[:, ku] - al[:, iu]) / (be[:, iu] + be[:, ku]),  # tau_i = -tau_k
                -al / be,  # tau_i = 0
            ],
            axis=1,
        )
    cands = np.where(np.isfinite(cands), cands, np.nan)
    taus = tp[:, None, :] + cands[:, :, None] * tn[:, None, :]  # (N, C, n)
    obj = np.nanmax(np.abs(taus) / s, axis=2, initial=-np.inf)
    obj = np.where(np.isnan(cands) | ~np.isfinite(obj), np.inf, obj)
    best = obj.min(axis=1, keepdims=True)
    norm = np.where(obj <= best * (1 + 1e-12), np.einsum("kci,kci->kc", taus, taus), np.inf)
    pick = np.argmin(np.where(np.isfinite(norm), norm, np.inf), axis=1)
    return cands[np.arange(len(cands)), pick]


@register_method(
    "nullspace",
    square=True,
    parameters=("weights",),
    label="null-space (r = 1)",
    color="#ff7f0e",
    linestyle="-.",
    description="the paper's particular + null-space solution, vertex search (r = 1)",
)
def nullspace(p: Problem) -> MethodResult:
    """The paper's particular + null-space solution with vertex search over c."""
    if p.r != 1:
        any_r = [k for k, rec in METHODS.items() if not rec.square]
        raise InputError(
            f"'nullspace' (Choi, Seo & Lee) handles one redundant actuator, r = 1; j is "
            f"{p.m} x {p.n} (r = {p.r}); {', '.join(any_r)} handle any r",
            key="method",
            valid=any_r,
        )
    if p.N == 0:
        return MethodResult(np.zeros((0, p.n)))
    tp, tn = particular_and_null(p)
    c = best_coefficient(p, tp, tn)
    return MethodResult(tp + c[:, None] * tn)
