"""Torque-distribution core: the result type, input validation, dispatch.

Notation (Choi, Seo & Lee, Eq. (1)): ``w = j @ tau`` with ``j`` the (m, n) actuation matrix,
``w`` the (m,) task wrench [N, N·m], ``tau`` the (n,) actuator efforts [N·m for revolute, N
for prismatic actuators]; ``r = n - m >= 0`` is the degree of redundancy. Every array may carry
a leading batch axis of N configurations.

A method is a function ``solve(problem: Problem) -> MethodResult`` with its record in
:mod:`pkmtorque.distribution.registry`; :func:`distribute` validates the inputs once,
dispatches and assembles the :class:`Distribution` (residual, peak, objective, bound violation
are computed here, from the returned ``tau``, identically for every method). A record's optional
``single`` fast path serves small unbatched calls without the validation and batching overhead.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pkmtorque.errors import InfeasibleError, InputError, NameNotFound, ShapeError

from .registry import METHODS, MethodRecord
from .registry import method as method_record

__all__ = [
    "Distribution",
    "MethodResult",
    "Problem",
    "distribute",
    "validate",
]

ArrayOrFloat = np.ndarray | float
ArrayOrBool = np.ndarray | bool

# Bound violations below this fraction of the torque scale are rounding, not infeasibility.
_FEASIBILITY_RTOL = 1e-9
# Largest max(weights) / min(weights). minmax is exact to 1e-9 up to ~1e6; beyond, its
# certificate (is_optimal) says whether 1e-9 was reached; beyond 1e12 answers can be far off.
_WEIGHT_RATIO = 1e12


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
        feasible: whether the bounds are met (always True without bounds).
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
            + ("" if self.feasible else f", INFEASIBLE (violation {self.violation:.3g})")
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


@dataclass(frozen=True, eq=False)
class Problem:
    """Validated inputs, always batched internally.

    Attributes:
        j: (N, m, n) actuation matrices (possibly a read-only broadcast view).
        w: (N, m) wrenches [N, N·m].
        batched: whether the caller passed a batch (results keep the batch axis).
        lower: (n,) lower bounds, -inf where unbounded, or ``None`` if no lower bound at all.
        upper: (n,) upper bounds, +inf where unbounded, or ``None``.
        weights: (n,) positive ratings, or ``None``.
        drop: actuator indices to drop for square-sub-matrix methods, or ``None``.
        actuated: actuator names, or ``None``.
        tol: relative tolerance.
    """

    j: np.ndarray
    w: np.ndarray
    batched: bool
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    weights: np.ndarray | None = None
    drop: tuple[int, ...] | None = None
    actuated: tuple[str, ...] | None = None
    tol: float = 1e-9

    @property
    def N(self) -> int:
        return self.j.shape[0]

    @property
    def m(self) -> int:
        return self.j.shape[1]

    @property
    def n(self) -> int:
        return self.j.shape[2]

    @property
    def r(self) -> int:
        return self.n - self.m

    @property
    def s(self) -> np.ndarray:
        """The weights, or ones."""
        return self.weights if self.weights is not None else np.ones(self.n)

    @property
    def has_bounds(self) -> bool:
        return self.lower is not None or self.upper is not None

    @property
    def lo(self) -> np.ndarray:
        """Lower bounds with -inf where unbounded."""
        return self.lower if self.lower is not None else np.full(self.n, -np.inf)

    @property
    def hi(self) -> np.ndarray:
        """Upper bounds with +inf where unbounded."""
        return self.upper if self.upper is not None else np.full(self.n, np.inf)

    def label(self, i: int) -> str:
        """How to name actuator ``i`` in a message: ``2 ('tau3')`` or ``2``."""
        if self.actuated is not None:
            return f"{i} ({self.actuated[i]!r})"
        return str(i)

    def at(self, k: int) -> str:
        """`` at sample k`` in a batch, else empty — for messages."""
        return f" at sample {k}" if self.batched else ""


@dataclass(frozen=True, eq=False)
class MethodResult:
    """What a method returns; :func:`distribute` derives the rest.

    Attributes:
        tau: (N, n) efforts [N·m or N].
        lower_bound: (N,) dual certificate, or ``None``.
        unique: (N,) bool, or ``None``.
        violation: (N,) smallest achievable bound violation where the method knows it better
            than the violation of ``tau`` itself (clipped infeasible samples), else ``None``.
    """

    tau: np.ndarray
    lower_bound: np.ndarray | None = None
    unique: np.ndarray | None = None
    violation: np.ndarray | None = None


# --------------------------------------------------------------------------------------------
# validation


def _array(x, what: str) -> np.ndarray:
    try:
        raw = np.asarray(x)
        if np.iscomplexobj(raw):  # float() would drop the imaginary part with a warning
            raise ShapeError(f"{what} is complex (dtype {raw.dtype}): {what} must be real")
        a = np.asarray(raw, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{what} must be a numeric array: {exc}") from None
    return a


def _check_finite(a: np.ndarray, what: str, allow_inf: bool = False) -> None:
    ok = ~np.isnan(a) if allow_inf else np.isfinite(a)
    if allow_inf and not ok.all():
        i = int(np.argmax(~ok.ravel()))
        raise ShapeError(f"{what} holds NaN at actuator {i} (+-inf are allowed)")
    if not ok.all():
        idx = tuple(int(i) for i in np.argwhere(~ok)[0])
        where = f"{what}[{', '.join(map(str, idx))}]" if idx else what
        raise ShapeError(f"{where} is {a[idx]}: {what} must be finite")


def _per_actuator(x, n: int, what: str, allow_inf: bool) -> np.ndarray:
    a = _array(x, what).copy()  # kept in the result: not the caller's array
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ShapeError(f"{what} must be a scalar or have shape ({n},), got shape {a.shape}")
    _check_finite(a, what, allow_inf=allow_inf)
    return a


def _names(actuated, n: int) -> tuple[str, ...] | None:
    if actuated is None:
        return None
    if isinstance(actuated, str):
        raise InputError("actuated must be a list of actuator names, not a single string")
    names = tuple(str(a) for a in actuated)
    if len(names) != n:
        raise ShapeError(f"actuated has {len(names)} names but j has n={n} actuator columns")
    if len(set(names)) != n:
        dup = next(a for a in names if names.count(a) > 1)
        raise InputError(f"actuated names must be unique: {dup!r} appears more than once")
    return names


def _drop(drop, n: int, r: int, names: tuple[str, ...] | None) -> tuple[int, ...]:
    items = [drop] if isinstance(drop, (str, int, np.integer)) else list(drop)
    out = []
    for d in items:
        if isinstance(d, str):
            if names is None:
                raise InputError(f"drop names actuator {d!r} but no `actuated` names were given")
            if d not in names:
                raise NameNotFound("actuator", d, names, where="drop")
            out.append(names.index(d))
        else:
            try:
                i = operator.index(d)
            except TypeError:
                raise InputError(f"drop entries must be indices or names, got {d!r}") from None
            if not -n <= i < n:
                raise InputError(f"drop index {i} is out of range for n={n} actuators")
            out.append(i % n)
    if len(out) != r:
        raise InputError(
            f"drop must name exactly r = n - m = {r} actuator(s) (the redundant ones), "
            f"got {len(out)}: {list(items)}"
        )
    if len(set(out)) != len(out):
        raise InputError(f"drop names an actuator twice: {list(items)}")
    return tuple(out)


def validate(
    j,
    w,
    *,
    lower=None,
    upper=None,
    weights=None,
    drop=None,
    actuated=None,
    tol: float = 1e-9,
) -> Problem:
    """Check and normalise the inputs of :func:`distribute`.

    Raises:
        ShapeError: wrong shapes, NaN or inf (bounds may be infinite), r = n - m < 0.
        InputError: lower > upper, non-positive weights, bad ``drop``/``actuated``/``tol``.
        NameNotFound: a ``drop`` name not in ``actuated``.
    """
    ja = _array(j, "j")
    if ja.ndim not in (2, 3):
        raise ShapeError(f"j must have shape (m, n) or (N, m, n), got shape {ja.shape}")
    m, n = ja.shape[-2:]
    if m == 0 or n == 0:
        raise ShapeError(f"j must have at least one row and one column, got shape {ja.shape}")
    if n < m:
        raise ShapeError(
            f"j has m={m} task rows but only n={n} actuator columns: redundancy r = n - m = "
            f"{n - m} < 0, so j tau = w cannot be solved for a general wrench"
        )
    _check_finite(ja, "j")
    wa = _array(w, "w")
    _check_finite(wa, "w")
    if wa.ndim == 0 or wa.shape[-1] != m or wa.ndim > 2:
        raise ShapeError(
            f"w must have shape ({m},) or (N, {m}) to match j of shape {ja.shape}, "
            f"got shape {wa.shape}"
        )
    if ja.ndim == 3 and wa.ndim == 2 and wa.shape[0] != ja.shape[0]:
        raise ShapeError(
            f"batched j has N={ja.shape[0]} configurations but w has {wa.shape[0]} rows "
            f"(shape {wa.shape})"
        )
    batched = ja.ndim == 3 or wa.ndim == 2
    if batched:
        N = ja.shape[0] if ja.ndim == 3 else wa.shape[0]
        ja = ja if ja.ndim == 3 else np.broadcast_to(ja, (N, m, n))
        wa = wa if wa.ndim == 2 else np.broadcast_to(wa, (N, m))
    else:
        ja = ja[None]
        wa = wa[None]

    names = _names(actuated, n)

    def label(i: int) -> str:
        return f"{i} ({names[i]!r})" if names is not None else str(i)

    lo = None if lower is None else _per_actuator(lower, n, "lower", allow_inf=True)
    hi = None if upper is None else _per_actuator(upper, n, "upper", allow_inf=True)
    if lo is not None and np.any(lo == np.inf):
        i = int(np.argmax(lo == np.inf))
        raise InputError(f"lower bound of actuator {label(i)} is +inf")
    if hi is not None and np.any(hi == -np.inf):
        i = int(np.argmax(hi == -np.inf))
        raise InputError(f"upper bound of actuator {label(i)} is -inf")
    if lo is not None and hi is not None and np.any(lo > hi):
        i = int(np.argmax(lo > hi))
        raise InputError(f"lower bound {lo[i]:g} > upper bound {hi[i]:g} for actuator {label(i)}")
    if lo is not None and np.all(lo == -np.inf):
        lo = None
    if hi is not None and np.all(hi == np.inf):
        hi = None

    s = None
    if weights is not None:
        s = _per_actuator(weights, n, "weights", allow_inf=False)
        if np.any(s <= 0):
            i = int(np.argmax(s <= 0))
            raise InputError(f"weights must be positive: actuator {label(i)} has {s[i]:g}")
        if s.max() > _WEIGHT_RATIO * (1 + 1e-9) * s.min():  # 1e12 itself passes
            lo_i, hi_i = int(np.argmin(s)), int(np.argmax(s))
            raise InputError(
                f"weights span too wide a range: actuator {label(hi_i)} has {s[hi_i]:g}, "
                f"actuator {label(lo_i)} {s[lo_i]:g} (ratio above {_WEIGHT_RATIO:g}, beyond "
                "which double precision cannot resolve the weighted peak); to keep an actuator "
                "idle use lower=upper=0 for it"
            )

    dr = None if drop is None else _drop(drop, n, n - m, names)

    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.floating)):
        raise InputError(f"tol must be a float, got {tol!r}")
    if not (math.isfinite(tol) and 0 < tol < 1):
        raise InputError(f"tol must be in (0, 1), got {tol!r}")

    return Problem(ja, wa, batched, lo, hi, s, dr, names, float(tol))


# --------------------------------------------------------------------------------------------
# dispatch and assembly


def _rowmax(x: np.ndarray) -> np.ndarray:
    """``x.max(axis=1, initial=0)`` for (N, k); a column loop is ~20x faster for small k."""
    N, k = x.shape
    if k == 0 or k > 32:
        return x.max(axis=1, initial=0.0)
    out = np.maximum(x[:, 0], 0.0)
    for i in range(1, k):
        np.maximum(out, x[:, i], out=out)
    return out


def _assemble(p: Problem, res: MethodResult, method: str) -> Distribution:
    tau = res.tau
    resid = _rowmax(np.abs(np.einsum("kij,kj->ki", p.j, tau) - p.w))
    absr = np.abs(tau)
    max_abs = _rowmax(absr)
    objective = _rowmax(absr / p.weights) if p.weights is not None else max_abs
    if p.has_bounds:
        viol = _rowmax(np.maximum(p.lo - tau, tau - p.hi))
        if res.violation is not None:
            viol = np.maximum(viol, res.violation)
        finite = np.concatenate([p.lo[np.isfinite(p.lo)], p.hi[np.isfinite(p.hi)]])
        scale = np.maximum(max_abs, np.max(np.abs(finite), initial=0.0))
        feasible = viol <= _FEASIBILITY_RTOL * np.maximum(scale, 1e-300)
        viol = np.where(feasible, 0.0, viol)
    else:
        viol = np.zeros(p.N)
        feasible = np.ones(p.N, bool)

    if p.batched:
        return Distribution(
            tau,
            method,
            max_abs,
            objective,
            resid,
            viol,
            feasible,
            res.lower_bound,
            res.unique,
            p.actuated,
            p.weights,
            p.lower,
            p.upper,
            p.tol,
        )
    lb = None if res.lower_bound is None else float(res.lower_bound[0])
    uq = None if res.unique is None else bool(res.unique[0])
    return Distribution(
        tau[0],
        method,
        float(max_abs[0]),
        float(objective[0]),
        float(resid[0]),
        float(viol[0]),
        bool(feasible[0]),
        lb,
        uq,
        p.actuated,
        p.weights,
        p.lower,
        p.upper,
        p.tol,
    )


def _raise_infeasible(p: Problem, d: Distribution, record: MethodRecord) -> None:
    feas = np.atleast_1d(d.feasible)
    if feas.all():
        return
    k = int(np.argmin(feas))
    viol = float(np.atleast_1d(d.violation)[k])
    if record.bounds:
        msg = (
            f"no torque distribution satisfies the bounds{p.at(k)}: the smallest achievable "
            f"violation is {viol:.6g} [N·m or N]"
        )
    else:
        msg = (
            f"the {d.method!r} distribution violates the bounds{p.at(k)} by {viol:.6g} "
            "[N·m or N]; this method ignores bounds, method='minmax' enforces them"
        )
    raise InfeasibleError(msg, viol)


def distribute(
    j,
    w,
    method: str = "minmax",
    *,
    lower=None,
    upper=None,
    weights=None,
    drop=None,
    actuated=None,
    tol: float = 1e-9,
    raise_infeasible: bool = False,
) -> Distribution:
    """Distribute a task wrench over the actuators: solve ``j @ tau = w`` for ``tau``.

    Args:
        j: actuation matrix (m, n), or a batch (N, m, n); n >= m.
        w: task wrench (m,) [N, N·m], or a batch (N, m); a single wrench is broadcast over a
            batch of ``j`` and a single ``j`` over a batch of wrenches.
        method: a name in :data:`METHODS`: ``"minmax"`` (exact minimum of the weighted peak,
            bounds enforced), ``"nullspace"`` (the paper's algorithm, r = 1), ``"nonredundant"``
            (square sub-matrix, dropped actuators idle), ``"minnorm"`` (pseudo-inverse),
            ``"weighted"`` (minimum weighted 2-norm).
        lower: lower bounds on tau, scalar or (n,) [N·m or N]; -inf for none.
        upper: upper bounds on tau, scalar or (n,); +inf for none. Only methods whose record
            has ``bounds`` (``minmax``) enforce them; the others report
            ``violation``/``feasible``.
        weights: (n,) positive actuator ratings [N·m or N]: ``minmax`` minimises
            ``max |tau_i| / weights_i``, ``weighted`` minimises ``sum (tau_i / weights_i)**2``.
        drop: for the methods whose record has ``square`` (``nonredundant``, ``nullspace``):
            the r actuators to drop (indices, or names from ``actuated``); default the last r.
        actuated: the n actuator names, used in messages and results.
        tol: relative tolerance of optimality and feasibility tests.
        raise_infeasible: raise :class:`InfeasibleError` instead of returning a result with
            ``feasible`` False.

    Returns:
        The :class:`Distribution`.

    Raises:
        ShapeError: bad shapes, NaN or inf, r < 0.
        InputError: inconsistent bounds, weights, ``drop`` or ``tol``.
        NameNotFound: unknown method or actuator name.
        SingularityError: j rank-deficient (``kind="actuation"``), or a required square
            sub-matrix singular (``kind="square"``); ``index`` names the batch sample.
        InfeasibleError: with ``raise_infeasible``, when the bounds cannot be met.
    """
    record = method_record(method)
    fast = record.single
    if (
        fast is not None
        and lower is None
        and upper is None
        and drop is None
        and type(j) is np.ndarray
        and type(w) is np.ndarray
        and j.ndim == 2
        and w.ndim == 1
        and j.dtype == np.float64
        and w.dtype == np.float64
        and type(tol) is float
        and 0 < tol < 1
    ):
        d = _single(fast, j, w, weights, actuated, tol, method)
        if d is not None:
            return d
    p = validate(
        j, w, lower=lower, upper=upper, weights=weights, drop=drop, actuated=actuated, tol=tol
    )
    if p.drop is not None and not record.square:
        users = [k for k, r in METHODS.items() if r.square]
        raise InputError(f"drop is used only by methods {users}, not {method!r}")
    d = _assemble(p, record.solve(p), method)
    if raise_infeasible:
        _raise_infeasible(p, d, record)
    return d


def _single(fast, j: np.ndarray, w: np.ndarray, weights, actuated, tol: float, method: str):
    """Lean path for one plain configuration: the method's ``single`` hook, or None."""
    m, n = j.shape
    if w.shape[0] != m or not 0 < m <= n:
        return None
    names = _names(actuated, n)
    s = None
    if weights is not None:
        s = np.asarray(weights)
        if s.dtype != np.float64:
            return None  # ints are fine but rare; complex, strings: the validation reports them
        if s.shape != (n,) or not (np.isfinite(s).all() and (s > 0).all()):
            return None  # the full validation reports it
        if s.max() > _WEIGHT_RATIO * (1 + 1e-9) * s.min():  # 1e12 itself passes
            return None
    out = fast(j, w, s, tol)
    if out is None:
        return None
    tau, lb, unique = out
    max_abs = max(map(abs, tau))
    objective = max(abs(x) / si for x, si in zip(tau, s.tolist())) if s is not None else max_abs
    resid = max(
        abs(sum(map(operator.mul, row, tau)) - wi) for row, wi in zip(j.tolist(), w.tolist())
    )
    return Distribution(
        np.array(tau),
        method,
        max_abs,
        objective,
        resid,
        0.0,
        True,
        lb,
        unique,
        names,
        s,
        None,
        None,
        tol,
    )


def actuator_list(p: Problem, idx: Sequence[int]) -> str:
    """Format actuator indices for a message: ``[0, 1 ('b'), ...]``."""
    return "[" + ", ".join(p.label(int(i)) for i in idx) + "]"
