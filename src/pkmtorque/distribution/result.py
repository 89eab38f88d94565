"""The result of a torque distribution: :class:`Distribution`, with its self-checks.

Like qpsolvers' ``Solution``, every result carries what is needed to trust it: the residual
of ``j tau = w``, the bound violation, and for ``minmax`` a dual certificate (a provable lower
bound on the optimum) from which :meth:`Distribution.is_optimal` decides optimality.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Distribution", "ArrayOrFloat", "ArrayOrBool"]

ArrayOrFloat = np.ndarray | float
ArrayOrBool = np.ndarray | bool


@dataclass(eq=False, slots=True)
class Distribution:
    """A torque distribution and its diagnostics.

    Array attributes have a leading batch axis of length N when the call was batched, and are
    plain floats/bools otherwise.

    Attributes:
        tau: actuator efforts, (n,) or (N, n) [N·m or N]. For an infeasible ``minmax`` sample
            (``feasible`` False) it is the minimum-violation solution of ``j tau = w`` clipped
            into the bounds, so it respects the bounds but not ``j tau = w``.
        method: the registry name of the method used.
        max_abs: peak effort ``max_i |tau_i|`` [N·m or N].
        objective: the weighted peak ``max_i |tau_i| / weights_i`` (equals ``max_abs`` without
            weights) — the quantity ``minmax`` minimises.
        residual: ``max_i |(j tau - w)_i|`` [N, N·m].
        violation: the bound violation ``max_i max(lower_i - tau_i, tau_i - upper_i, 0)`` of the
            method's solution of ``j tau = w``; for infeasible ``minmax`` samples the smallest
            achievable one (before clipping). Exactly 0 where ``feasible``.
        feasible: whether ``j tau = w`` holds to ``tol`` relative to the data's scale
            (``||j||_F sqrt(n) max |tau| + max |w|``) and the bounds to ``tol`` relative to
            ``max |tau|``: never an absolute tolerance. For a method that enforces bounds
            (``bounds_enforced``) False means that no solution meets them; for one that does
            not, that its own does not.
        lower_bound: ``minmax`` only: a dual certificate, a provable lower bound on the optimal
            weighted peak computed from the problem data and a dual vector alone; it equals
            ``objective`` at the optimum. NaN for infeasible samples. ``None`` for other methods.
        unique: ``minmax`` only: whether the optimal set was a single point before the minimum
            2-norm tie-break (within tolerance). ``None`` for other methods.
        actuated: actuator names, when given.
        weights: the weights (ratings) used, or ``None``.
        lower: the lower bounds (n,), or ``None``.
        upper: the upper bounds (n,), or ``None``.
        tol: the tolerance of the call.
        bounds_enforced: ``None`` without bounds; True when the method keeps tau within them
            (minmax, smooth, minnorm, weighted); False when it only reports them
            (nonredundant, nullspace: one solution per configuration, returned as it is).
    """

    tau: np.ndarray
    method: str
    max_abs: ArrayOrFloat
    objective: ArrayOrFloat
    residual: ArrayOrFloat
    violation: ArrayOrFloat
    feasible: ArrayOrBool
    lower_bound: ArrayOrFloat | None = None
    unique: ArrayOrBool | None = None
    actuated: tuple[str, ...] | None = None
    weights: np.ndarray | None = field(default=None, repr=False)
    lower: np.ndarray | None = field(default=None, repr=False)
    upper: np.ndarray | None = field(default=None, repr=False)
    tol: float = field(default=1e-9, repr=False)
    bounds_enforced: bool | None = field(default=None, repr=False)

    @property
    def batched(self) -> bool:
        """Whether this holds a batch of configurations."""
        return np.ndim(self.tau) == 2

    @property
    def gap(self) -> ArrayOrFloat | None:
        """``objective - lower_bound`` (the optimality gap), or ``None`` without certificate."""
        if self.lower_bound is None:
            return None
        return self.objective - self.lower_bound

    def is_optimal(self, eps: float = 1e-9) -> ArrayOrBool:
        """Whether the result is certified min-max optimal to relative tolerance ``eps``.

        True where the sample is feasible and ``objective - lower_bound <= eps * objective``.
        Methods without a certificate (all but ``minmax``) are never certified: False.

        Args:
            eps: relative optimality tolerance.
        """
        if self.lower_bound is None:
            return np.zeros(len(self), bool) if self.batched else False
        with np.errstate(invalid="ignore"):
            ok = np.logical_and(
                self.feasible,
                np.asarray(self.objective) - self.lower_bound
                <= eps * np.maximum(self.objective, np.finfo(float).tiny),
            )
        return ok if self.batched else bool(ok)

    def __len__(self) -> int:
        if not self.batched:
            raise TypeError("an unbatched Distribution has no len()")
        return int(np.shape(self.tau)[0])

    def __getitem__(self, k: int) -> Distribution:
        """The k-th configuration of a batch, as an unbatched Distribution."""
        if not self.batched:
            raise TypeError("an unbatched Distribution cannot be indexed")
        k = operator.index(k)

        def pick(x):
            if x is None:
                return None
            v = np.asarray(x)[k]
            return v.item() if v.ndim == 0 else v

        return Distribution(
            tau=np.asarray(self.tau)[k],
            method=self.method,
            max_abs=pick(self.max_abs),
            objective=pick(self.objective),
            residual=pick(self.residual),
            violation=pick(self.violation),
            feasible=pick(self.feasible),
            lower_bound=pick(self.lower_bound),
            unique=pick(self.unique),
            actuated=self.actuated,
            weights=self.weights,
            lower=self.lower,
            upper=self.upper,
            tol=self.tol,
            bounds_enforced=self.bounds_enforced,
        )

    def to_dict(self) -> dict:
        """Plain-Python view (lists, floats, bools) for JSON output."""

        def plain(x):
            if x is None:
                return None
            return np.asarray(x).tolist()

        return {
            "method": self.method,
            "actuated": list(self.actuated) if self.actuated is not None else None,
            "tau": plain(self.tau),
            "max_abs": plain(self.max_abs),
            "objective": plain(self.objective),
            "lower_bound": plain(self.lower_bound),
            "unique": plain(self.unique),
            "feasible": plain(self.feasible),
            "violation": plain(self.violation),
            "residual": plain(self.residual),
            "bounds_enforced": self.bounds_enforced,
        }

    def summary(self) -> str:
        """A short human-readable report (one line per actuator when unbatched)."""
        n = np.shape(self.tau)[-1]
        names = self.actuated or tuple(f"tau[{i}]" for i in range(n))
        if self.batched:
            N = len(self)
            if N == 0:
                return f"Distribution '{self.method}': empty batch"
            feas = np.asarray(self.feasible)
            k = int(np.argmax(self.max_abs))
            lines = [
                f"Distribution '{self.method}' over {N} configurations:",
                f"  peak |tau| {np.max(self.max_abs):.6g} at sample {k}"
                f" (actuator {names[int(np.argmax(np.abs(self.tau[k])))]})",
                f"  feasible {int(feas.sum())}/{N}, max residual {np.max(self.residual):.3g}",
            ]
            if self.lower_bound is not None:
                lines.append(
                    f"  certified optimal {int(np.sum(self.is_optimal()))}/{N},"
                    f" non-unique optimum at {int(np.sum(~np.asarray(self.unique)))} samples"
                )
            return "\n".join(lines)
        head = (
            f"Distribution '{self.method}': peak |tau| {self.max_abs:.6g}"
            + (f", weighted peak {self.objective:.6g}" if self.weights is not None else "")
            + (
                ""
                if self.feasible
                else f", OUTSIDE THE BOUNDS (violation {self.violation:.3g}; "
                "this method does not enforce them)"
                if self.bounds_enforced is False and self.violation > 0
                else f", INFEASIBLE (violation {self.violation:.3g}, residual {self.residual:.3g})"
            )
        )
        lines = [head]
        width = max(len(s) for s in names)
        for i, (name, t) in enumerate(zip(names, np.asarray(self.tau))):
            extra = ""
            if self.weights is not None:
                extra = f"   ({abs(t) / self.weights[i]:.3f} of rating)"
            lines.append(f"  {name:<{width}} {t: .6g}{extra}")
        tail = f"  residual {self.residual:.3g}"
        if self.lower_bound is not None:
            tail += f", lower bound {self.lower_bound:.6g}, unique {self.unique}"
        lines.append(tail)
        return "\n".join(lines)

    def __repr__(self) -> str:
        if self.batched:
            return (
                f"Distribution(method={self.method!r}, N={len(self)}, n={np.shape(self.tau)[1]},"
                f" peak={np.max(self.max_abs, initial=0.0):.6g},"
                f" feasible={int(np.sum(self.feasible))}/{len(self)})"
            )
        tau = np.array2string(np.asarray(self.tau), precision=6, separator=", ")
        extra = ""
        if self.lower_bound is not None:
            extra = f", lower_bound={self.lower_bound:.6g}, unique={self.unique}"
        return (
            f"Distribution(method={self.method!r}, tau={tau}, max_abs={self.max_abs:.6g},"
            f" objective={self.objective:.6g}, feasible={self.feasible},"
            f" violation={self.violation:.3g}, residual={self.residual:.3g}{extra})"
        )
