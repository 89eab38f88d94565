"""The paper's Fig. 4 at one pose: the efforts as lines in the null-space coefficient c.

For one redundant actuator (r = 1) every solution of ``j tau = w`` is
``tau(c) = tau_p + c tau_n`` (Choi, Seo & Lee, Eq. (3)); each ``|tau_i(c)|`` is a V of two
lines, and the min-max optimum is the lowest vertex of their upper envelope. The particular
solution, the null vector and the vertex search are those of the ``nullspace`` method
(:mod:`pkmtorque.distribution.nullspace`); this module adds the lines about the optimum and the
actuators that meet there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..distribution import validate
from ..distribution.nullspace import best_coefficient, particular_and_null
from ..errors import InputError, ShapeError, SingularityError

__all__ = ["CProfile", "c_profile"]


@dataclass
class CProfile:
    """The paper's Fig. 4 at one pose: tau(c) = tau_p + c tau_n for r = 1.

    ``tau_p`` solves the square system with the dropped actuator idle (Eq. (4), (10));
    ``tau_n`` spans the null space of j, scaled so that its dropped entry is 1: then ``c`` is
    the dropped actuator's effort [N·m or N]. The optimum is the vertex where the upper
    envelope max_i |tau_i(c)| is lowest (an intersection of two of the lines).

    Attributes:
        c: (K,) coefficients [N·m or N].
        tau: (K, n) efforts tau_p + c tau_n.
        tau_p: (n,) particular solution; tau_n: (n,) null vector.
        drop: index of the dropped actuator.
        c_star: the optimal coefficient; t_star: the optimal peak max_i |tau_i(c*)|.
        active: indices of the actuators whose |tau_i| meet at the vertex.
        tau_star: (n,) the optimal efforts.
    """

    c: np.ndarray
    tau: np.ndarray
    tau_p: np.ndarray
    tau_n: np.ndarray
    drop: int
    c_star: float
    t_star: float
    active: tuple[int, ...]

    @property
    def tau_star(self) -> np.ndarray:
        return self.tau_p + self.c_star * self.tau_n


def c_profile(
    j: Any, w: Any, *, drop: int | None = None, span: float | None = None, num: int = 401
) -> CProfile:
    """tau(c) lines and their optimal vertex at one pose (the paper's Fig. 4, r = 1 only).

    Args:
        j: (m, m + 1) actuation matrix.
        w: (m,) wrench [N, N·m].
        drop: the actuator set idle in the particular solution (default the last, as in the
            paper).
        span: half-width of the c range about c* [N·m or N] (default 2.5 t*).
        num: number of c values.

    Raises:
        ShapeError: j not (m, m + 1), or w not (m,).
        InputError: redundancy r != 1 (only r = 1 has a scalar c).
        SingularityError: the square sub-matrix without ``drop`` is singular (``kind
            "square"``), or j itself is rank-deficient (``kind "actuation"``).
    """
    j = np.asarray(j, dtype=float)
    w = np.asarray(w, dtype=float)
    if j.ndim != 2:
        raise ShapeError(f"expected an (m, n) matrix, got shape {j.shape}", key="j")
    m, n = j.shape
    if n - m != 1:
        raise InputError(
            f"c profile: redundancy r = n - m = {n - m}; only r = 1 has a scalar "
            "coefficient c (the paper's Fig. 4)"
        )
    if w.shape != (m,):
        raise ShapeError(f"expected {m} values, got shape {w.shape}", key="w")
    if not (np.all(np.isfinite(j)) and np.all(np.isfinite(w))):
        raise ShapeError("j, w: NaN or infinite values")
    d = n - 1 if drop is None else int(drop)
    if not 0 <= d < n:
        raise InputError(f"expected an actuator index in 0..{n - 1}, got {drop}", key="drop")
    p = validate(j, w, drop=d)
    try:
        tp, tn = particular_and_null(p)
    except SingularityError as exc:
        if exc.kind != "square":
            raise
        raise SingularityError(
            f"c profile: the square sub-matrix without actuator {d} is "
            "singular: no particular solution",
            "square",
            exc.sigma_min,
        ) from None
    c_star = float(best_coefficient(p, tp, tn)[0])
    tau_p, tau_n = tp[0], tn[0]
    vals = np.abs(tau_p + c_star * tau_n)
    t_star = float(vals.max())
    active = tuple(int(i) for i in np.flatnonzero(vals >= t_star * (1 - 1e-9)))
    half = 2.5 * t_star if span is None else float(span)
    if not half > 0:
        half = 1.0
    c = np.linspace(c_star - half, c_star + half, int(num))
    tau = tau_p[None] + c[:, None] * tau_n[None]
    return CProfile(c, tau, tau_p, tau_n, d, c_star, t_star, active)
