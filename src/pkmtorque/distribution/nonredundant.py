"""The non-redundant baseline: drop r actuators and solve the square system.

This is the paper's reference case (Choi, Seo & Lee, Eq. (4), (9)-(10)): the dropped actuators
(default the last r, or ``drop``) produce no effort and the m kept ones balance the wrench
alone. It fails where the kept square sub-matrix is singular (``SingularityError``,
``kind="square"``) — the limitation that ``minmax`` does not share.
"""

from __future__ import annotations

import numpy as np

from ._linalg import check_actuation, drop_keep, solve_square
from .problem import MethodResult, Problem
from .registry import register_method

__all__ = ["nonredundant"]


@register_method(
    "nonredundant",
    square=True,
    label="non-redundant",
    color="#7f7f7f",
    linestyle=":",
    description="drop r actuators (default the last) and solve the square system",
)
def nonredundant(p: Problem) -> MethodResult:
    """tau[keep] = j[:, keep]^-1 w, tau[drop] = 0 [N·m or N]."""
    check_actuation(p)
    drop, keep = drop_keep(p)
    tau = np.zeros((p.N, p.n))
    tau[:, list(keep)] = solve_square(p, keep, drop)
    return MethodResult(tau)
