"""The inputs of a torque distribution, validated once: :class:`Problem`, and what a method
returns: :class:`MethodResult`.

Notation (Choi, Seo & Lee, Eq. (1)): ``w = j @ tau`` with ``j`` the (m, n) actuation matrix,
``w`` the (m,) task wrench [N, N·m], ``tau`` the (n,) actuator efforts [N·m for revolute, N
for prismatic actuators]; ``r = n - m >= 0`` is the degree of redundancy. Every array may carry
a leading batch axis of N configurations.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pkmtorque.errors import InputError, NameNotFound, ShapeError

__all__ = [
    "Problem",
    "MethodResult",
    "validate",
    "actuator_list",
    "actuator_names",
    "WEIGHT_RATIO",
    "DATA_RANGE",
]

# Largest max(weights) / min(weights). minmax is exact to 1e-9 up to ~1e6; beyond, its
# certificate (is_optimal) says whether 1e-9 was reached; beyond 1e12 answers can be far off.
WEIGHT_RATIO = 1e12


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
        margin: ``smooth``'s relative margin over the min-max peak, or ``None`` (default).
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
    margin: float | None = None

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
            raise ShapeError(
                f"{what} is complex (dtype {raw.dtype}): {what} must be real", key=what
            )
        a = np.asarray(raw, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{what} must be a numeric array: {exc}", key=what) from None
    return a


#: magnitudes beyond which products of the data over- or underflow in double precision
DATA_RANGE = 1e200


def _check_range(a: np.ndarray, what: str) -> None:
    """Refuse entries of magnitude above :data:`DATA_RANGE` (SI units never need them; the
    norms and products of the solvers would overflow)."""
    big = np.abs(a).max(initial=0.0)
    if big > DATA_RANGE:
        raise InputError(
            f"{what} has an entry of magnitude {big:.3g}, beyond {DATA_RANGE:g}: rescale the "
            "units (the products of the solvers would overflow)",
            key=what,
            value=float(big),
        )


def _check_finite(a: np.ndarray, what: str, allow_inf: bool = False) -> None:
    ok = ~np.isnan(a) if allow_inf else np.isfinite(a)
    if allow_inf and not ok.all():
        i = int(np.argmax(~ok.ravel()))
        raise ShapeError(f"{what} holds NaN at actuator {i} (+-inf are allowed)", key=what)
    if not ok.all():
        idx = tuple(int(i) for i in np.argwhere(~ok)[0])
        where = f"{what}[{', '.join(map(str, idx))}]" if idx else what
        raise ShapeError(f"{where} is {a[idx]}: {what} must be finite", key=what)


def _per_actuator(x, n: int, what: str, allow_inf: bool) -> np.ndarray:
    a = _array(x, what).copy()  # kept in the result: not the caller's array
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ShapeError(
            f"{what} must be a scalar or have shape ({n},), got shape {a.shape}", key=what
        )
    _check_finite(a, what, allow_inf=allow_inf)
    return a


def actuator_names(actuated, n: int) -> tuple[str, ...] | None:
    if actuated is None:
        return None
    if isinstance(actuated, str):
        raise InputError(
            "actuated must be a list of actuator names, not a single string", key="actuated"
        )
    names = tuple(str(a) for a in actuated)
    if len(names) != n:
        raise ShapeError(
            f"actuated has {len(names)} names but j has n={n} actuator columns", key="actuated"
        )
    if len(set(names)) != n:
        dup = next(a for a in names if names.count(a) > 1)
        raise InputError(
            f"actuated names must be unique: {dup!r} appears more than once", key="actuated"
        )
    return names


def _drop(drop, n: int, r: int, names: tuple[str, ...] | None) -> tuple[int, ...]:
    items = [drop] if isinstance(drop, (str, int, np.integer)) else list(drop)
    out = []
    for d in items:
        if isinstance(d, str):
            if names is None:
                raise InputError(
                    f"drop names actuator {d!r} but no `actuated` names were given", key="drop"
                )
            if d not in names:
                raise NameNotFound("actuator", d, names, where="drop")
            out.append(names.index(d))
        else:
            try:
                i = operator.index(d)
            except TypeError:
                raise InputError(
                    f"drop entries must be indices or names, got {d!r}", key="drop"
                ) from None
            if not -n <= i < n:
                raise InputError(f"drop index {i} is out of range for n={n} actuators", key="drop")
            out.append(i % n)
    if len(out) != r:
        raise InputError(
            f"drop must name exactly r = n - m = {r} actuator(s) (the redundant ones), "
            f"got {len(out)}: {list(items)}",
            key="drop",
        )
    if len(set(out)) != len(out):
        raise InputError(f"drop names an actuator twice: {list(items)}", key="drop")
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
    margin=None,
    tol: float = 1e-9,
) -> Problem:
    """Check and normalise the inputs of :func:`distribute`.

    Raises:
        ShapeError: wrong shapes, NaN or inf (bounds may be infinite), r = n - m < 0.
        InputError: lower > upper, non-positive weights, bad ``drop``/``actuated``/``margin``/
            ``tol``.
        NameNotFound: a ``drop`` name not in ``actuated``.
    """
    ja = _array(j, "j")
    if ja.ndim not in (2, 3):
        raise ShapeError(f"j must have shape (m, n) or (N, m, n), got shape {ja.shape}", key="j")
    m, n = ja.shape[-2:]
    if m == 0 or n == 0:
        raise ShapeError(
            f"j must have at least one row and one column, got shape {ja.shape}", key="j"
        )
    if n < m:
        raise ShapeError(
            f"j has m={m} task rows but only n={n} actuator columns: redundancy r = n - m = "
            f"{n - m} < 0, so j tau = w cannot be solved for a general wrench",
            key="j",
        )
    _check_finite(ja, "j")
    wa = _array(w, "w")
    _check_finite(wa, "w")
    _check_range(ja, "j")
    _check_range(wa, "w")
    if wa.ndim == 0 or wa.shape[-1] != m or wa.ndim > 2:
        raise ShapeError(
            f"w must have shape ({m},) or (N, {m}) to match j of shape {ja.shape}, "
            f"got shape {wa.shape}",
            key="w",
        )
    if ja.ndim == 3 and wa.ndim == 2 and wa.shape[0] != ja.shape[0]:
        raise ShapeError(
            f"batched j has N={ja.shape[0]} configurations but w has {wa.shape[0]} rows "
            f"(shape {wa.shape})",
            key="w",
        )
    batched = ja.ndim == 3 or wa.ndim == 2
    if batched:
        N = ja.shape[0] if ja.ndim == 3 else wa.shape[0]
        ja = ja if ja.ndim == 3 else np.broadcast_to(ja, (N, m, n))
        wa = wa if wa.ndim == 2 else np.broadcast_to(wa, (N, m))
    else:
        ja = ja[None]
        wa = wa[None]

    names = actuator_names(actuated, n)

    def label(i: int) -> str:
        return f"{i} ({names[i]!r})" if names is not None else str(i)

    lo = None if lower is None else _per_actuator(lower, n, "lower", allow_inf=True)
    hi = None if upper is None else _per_actuator(upper, n, "upper", allow_inf=True)
    if lo is not None and np.any(lo == np.inf):
        i = int(np.argmax(lo == np.inf))
        raise InputError(f"lower bound of actuator {label(i)} is +inf", key="lower")
    if hi is not None and np.any(hi == -np.inf):
        i = int(np.argmax(hi == -np.inf))
        raise InputError(f"upper bound of actuator {label(i)} is -inf", key="upper")
    if lo is not None and hi is not None and np.any(lo > hi):
        i = int(np.argmax(lo > hi))
        raise InputError(
            f"lower bound {lo[i]:g} > upper bound {hi[i]:g} for actuator {label(i)}", key="lower"
        )
    if lo is not None and np.all(lo == -np.inf):
        lo = None
    if hi is not None and np.all(hi == np.inf):
        hi = None

    s = None
    if weights is not None:
        s = _per_actuator(weights, n, "weights", allow_inf=False)
        if np.any(s <= 0):
            i = int(np.argmax(s <= 0))
            raise InputError(
                f"weights must be positive: actuator {label(i)} has {s[i]:g}", key="weights"
            )
        if s.max() > WEIGHT_RATIO * (1 + 1e-9) * s.min():  # 1e12 itself passes
            lo_i, hi_i = int(np.argmin(s)), int(np.argmax(s))
            raise InputError(
                f"weights span too wide a range: actuator {label(hi_i)} has {s[hi_i]:g}, "
                f"actuator {label(lo_i)} {s[lo_i]:g} (ratio above {WEIGHT_RATIO:g}, beyond "
                "which double precision cannot resolve the weighted peak); to keep an actuator "
                "idle use lower=upper=0 for it",
                key="weights",
            )

    dr = None if drop is None else _drop(drop, n, n - m, names)

    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.floating)):
        raise InputError(f"tol must be a float, got {tol!r}", key="tol")
    if not (math.isfinite(tol) and 0 < tol < 1):
        raise InputError(f"tol must be in (0, 1), got {tol!r}", key="tol")

    mg = None
    if margin is not None:
        if isinstance(margin, bool) or not isinstance(margin, (int, float, np.floating)):
            raise InputError(f"margin must be a number, got {margin!r}", key="margin")
        if not (math.isfinite(margin) and 0 <= margin <= 10):
            raise InputError(
                f"margin must be a relative excess in [0, 10], got {margin!r}",
                key="margin",
                value=margin,
            )
        mg = float(margin)

    return Problem(ja, wa, batched, lo, hi, s, dr, names, float(tol), mg)


def actuator_list(p: Problem, idx: Sequence[int]) -> str:
    """Format actuator indices for a message: ``[0, 1 ('b'), ...]``."""
    return "[" + ", ".join(p.label(int(i)) for i in idx) + "]"
