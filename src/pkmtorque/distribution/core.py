"""Torque distribution: :func:`distribute` validates the inputs once, dispatches to the
method's solver (its record in :mod:`.registry`) and assembles the :class:`Distribution`
(residual, peak, objective and bound violation are computed here, from the returned ``tau``,
identically for every method). A record's optional ``single`` fast path serves small unbatched
calls without the validation and batching overhead.
"""

from __future__ import annotations

import math
import operator

import numpy as np

from pkmtorque.errors import InfeasibleError, InputError

from .problem import DATA_RANGE, WEIGHT_RATIO, MethodResult, Problem, actuator_names, validate
from .registry import METHODS, Infeasible, MethodRecord
from .registry import method as method_record
from .result import Distribution

__all__ = ["distribute"]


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


def _assemble(p: Problem, res: MethodResult, record: MethodRecord) -> Distribution:
    """The result with its self-checks, computed here from tau alike for every method.

    Feasibility is judged relative to the data's own scale, never absolutely: ``j tau = w``
    must hold to ``tol`` of ``||j||_F sqrt(n) max |tau| + max |w|`` (which bounds every row's
    ``|j_i| |tau| + |w_i|``, the scale of a backward-stable solve's error) and the bounds to
    ``tol`` of ``max |tau|``.
    """
    tau = res.tau
    absr = np.abs(tau)
    resid = _rowmax(np.abs(np.einsum("kij,kj->ki", p.j, tau) - p.w))
    max_abs = _rowmax(absr)
    with np.errstate(over="ignore"):  # an infinite scale only where the data are beyond range
        scale = np.sqrt(np.einsum("kij,kij->k", p.j, p.j) * p.n) * max_abs + _rowmax(np.abs(p.w))
    objective = _rowmax(absr / p.weights) if p.weights is not None else max_abs
    with np.errstate(invalid="ignore"):  # a residual below the smallest normal number is
        # rounding in subnormal arithmetic (a wrench of 1e-320 N), whatever its relative size
        feasible = resid <= np.maximum(p.tol * scale, np.finfo(float).tiny)
    if p.has_bounds:
        viol = _rowmax(np.maximum(p.lo - tau, tau - p.hi))
        if res.violation is not None:
            viol = np.maximum(viol, res.violation)
        with np.errstate(invalid="ignore"):
            feasible &= (viol == 0) | (viol <= p.tol * max_abs)
        viol = np.where(feasible, 0.0, viol)
    else:
        viol = np.zeros(p.N)
    enforced = record.bounds if p.has_bounds else None
    fields = (max_abs, objective, resid, viol, feasible, res.lower_bound, res.unique)
    if not p.batched:
        fields = tuple(
            None if x is None else (bool(x[0]) if x.dtype == bool else float(x[0])) for x in fields
        )
        tau = tau[0]
    return Distribution(
        tau,
        record.name,
        *fields,
        p.actuated,
        p.weights,
        p.lower,
        p.upper,
        p.tol,
        bounds_enforced=enforced,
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
    elif p.has_bounds and viol > 0:
        msg = (
            f"the {d.method!r} torques violate the bounds{p.at(k)} by {viol:.6g} [N·m or N]; "
            f"this method does not enforce bounds, {bounded_methods()} do"
        )
    else:
        res = float(np.atleast_1d(d.residual)[k])
        msg = (
            f"the {d.method!r} torques miss j tau = w{p.at(k)} by {res:.3g} [N, N·m]: j is "
            "too ill-conditioned for this method"
        )
    raise InfeasibleError(msg, viol)


def bounded_methods() -> str:
    """The methods that enforce bounds, for messages: ``'minmax', 'minnorm', ...``."""
    return ", ".join(repr(k) for k, r in METHODS.items() if r.bounds)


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
    margin: float | None = None,
    tol: float = 1e-9,
    raise_infeasible: bool = False,
) -> Distribution:
    """Distribute a task wrench over the actuators: solve ``j @ tau = w`` for ``tau``.

    Args:
        j: actuation matrix (m, n), or a batch (N, m, n); n >= m.
        w: task wrench (m,) [N, N·m], or a batch (N, m); a single wrench is broadcast over a
            batch of ``j`` and a single ``j`` over a batch of wrenches.
        method: a name in :data:`METHODS`: ``"minmax"`` (exact minimum of the weighted peak),
            ``"smooth"`` (for paths: the least-norm torques within ``1 + margin`` of the
            path's min-max peak), ``"minnorm"`` (least 2-norm), ``"weighted"`` (least
            weighted 2-norm), ``"nullspace"`` (the paper's algorithm, r = 1),
            ``"nonredundant"`` (square sub-matrix, dropped actuators idle).
        lower: lower bounds on tau, scalar or (n,) [N·m or N]; -inf for none.
        upper: upper bounds on tau, scalar or (n,); +inf for none. The methods whose record
            has ``bounds`` (minmax, smooth, minnorm, weighted) keep tau within them
            (``feasible`` False only where no solution of ``j tau = w`` meets them); the
            others (nonredundant, nullspace: one solution per configuration) return that
            solution and report whether it meets them (``feasible``, ``violation``,
            ``bounds_enforced`` False).
        weights: (n,) positive actuator ratings [N·m or N]: ``minmax`` minimises
            ``max |tau_i| / weights_i``, ``weighted`` minimises ``sum (tau_i / weights_i)**2``.
        drop: for the methods whose record has ``square`` (``nonredundant``, ``nullspace``):
            the r actuators to drop (indices, or names from ``actuated``); default the last r.
        actuated: the n actuator names, used in messages and results.
        margin: ``smooth`` only: the allowed relative excess over the min-max peak (default
            0.02).
        tol: relative tolerance of optimality and feasibility tests.
        raise_infeasible: raise :class:`InfeasibleError` instead of returning a result with
            ``feasible`` False.

    Returns:
        The :class:`Distribution`.

    Raises:
        ShapeError: bad shapes, NaN or inf, r < 0.
        InputError: inconsistent bounds, weights, ``drop``, ``margin`` or ``tol``; a
            parameter the method does not take.
        NameNotFound: unknown method or actuator name.
        SingularityError: j rank-deficient (``kind="actuation"``), or a required square
            sub-matrix singular (``kind="square"``); ``index`` names the batch sample.
        InfeasibleError: with ``raise_infeasible``, when the bounds cannot be met.
    """
    record = method_record(method)
    checked = (
        () if margin is None and weights is None else (("margin", margin), ("weights", weights))
    )
    for name, value in checked:
        if value is not None and name not in record.parameters:
            users = [k for k, r in METHODS.items() if name in r.parameters]
            raise InputError(
                f"{name} is a parameter of {', '.join(map(repr, users))} only, not of {method!r}",
                key=name,
                valid=users,
            )
    fast = record.single
    if (
        fast is not None
        and drop is None
        and margin is None
        and type(j) is np.ndarray
        and type(w) is np.ndarray
        and j.ndim == 2
        and w.ndim == 1
        and j.dtype == np.float64
        and w.dtype == np.float64
        and type(tol) is float
        and 0 < tol < 1
    ):
        d = _single(fast, j, w, lower, upper, weights, actuated, tol, method)
        if d is not None and (d.feasible or not raise_infeasible):  # (the full route raises)
            return d
    p = validate(
        j,
        w,
        lower=lower,
        upper=upper,
        weights=weights,
        drop=drop,
        actuated=actuated,
        margin=margin,
        tol=tol,
    )
    if p.drop is not None and not record.square:
        users = [k for k, r in METHODS.items() if r.square]
        raise InputError(f"drop is used only by methods {users}, not {method!r}", key="drop")
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):  # data near the range
        # of double precision: every answer is checked below, a warning would say nothing more
        d = _assemble(p, record.solve(p), record)
    if raise_infeasible:
        _raise_infeasible(p, d, record)
    return d


_NO_BOUND: dict = {}  # (n, fill) -> a read-only array of +-inf for an absent bound


def _plain_bound(b, n: int, fill: float) -> np.ndarray | None:
    """A bound the single path can take as it is: None -> +-inf (a shared read-only array:
    it is never stored in the result), a float64 (n,) array -> a copy; anything else -> None
    (the full validation handles it)."""
    if b is None:
        out = _NO_BOUND.get((n, fill))
        if out is None:
            out = _NO_BOUND[(n, fill)] = np.full(n, fill)
            out.flags.writeable = False
        return out
    if type(b) is np.ndarray and b.dtype == np.float64 and b.shape == (n,):
        return b.copy()
    return None


def _single(fast, j, w, lower, upper, weights, actuated, tol: float, method: str):
    """Lean path for one plain configuration: the method's ``single`` hook, or None.

    The hook returns ``(tau, lower_bound, unique)`` for a certified optimum, or
    :class:`~.registry.Infeasible` (the clipped least-violation efforts and the
    violation) where no efforts meet the bounds; the checks here are the full route's.

    Reductions of these short vectors run on Python lists (numpy's per-call overhead costs
    more than the work here); the magnitudes of j and w are scanned once, for the range test
    and for the residual's scale.
    """
    m, n = j.shape
    if w.shape[0] != m or not 0 < m <= n:
        return None
    wl = w.tolist()
    small = m * n <= 16  # Python floats beat numpy's per-call overhead at this size
    jl = j.ravel().tolist() if small else None
    wmax = max(map(abs, wl))
    jmax = max(map(abs, jl)) if small else float(np.abs(j).max())
    if wmax > DATA_RANGE or jmax > DATA_RANGE:
        return None  # the validation refuses it
    lo, hi = None, None
    if lower is not None or upper is not None:
        lo, hi = _plain_bound(lower, n, -np.inf), _plain_bound(upper, n, np.inf)
        if lo is None or hi is None:
            return None
        inf = math.inf
        ll, hl = lo.tolist(), hi.tolist()  # plain comparisons: cheaper than numpy's here
        lmax, hmin = max(ll), min(hl)
        if not (all(map(operator.le, ll, hl)) and lmax < inf and hmin > -inf):
            return None  # NaN, lower > upper, a bound of the wrong infinity: validation reports
        has_lo, has_hi = lmax > -inf, hmin < inf
        if not (has_lo or has_hi):
            lo = hi = None
    names = None if actuated is None else actuator_names(actuated, n)
    s = None
    if weights is not None:
        s = np.asarray(weights)
        if s.dtype != np.float64:
            return None  # ints are fine but rare; complex, strings: the validation reports them
        if s.shape != (n,) or not (np.isfinite(s).all() and (s > 0).all()):
            return None  # the full validation reports it
        if s.max() > WEIGHT_RATIO * (1 + 1e-9) * s.min():  # 1e12 itself passes
            return None
        s = s.copy()
    out = fast(j, w, s, lo, hi, tol)
    if out is None:
        return None
    infeasible = type(out) is Infeasible  # no efforts meet the bounds: the least violation
    if infeasible:
        tau, viol = out
        lb, unique = math.nan, False
    else:
        tau, lb, unique = out
        viol = 0.0
    max_abs = max(map(abs, tau))
    objective = max(abs(x) / si for x, si in zip(tau, s.tolist())) if s is not None else max_abs
    t = np.array(tau)
    resid = scale = 0.0
    if small:
        p = list(map(operator.mul, jl, list(tau) * m))  # j_ik tau_k, row by row
        k = 0
        for wi in wl:
            q = p[k : k + n]
            k += n
            x = abs(sum(q) - wi)
            if not x <= resid:  # NaN propagates
                resid = x
            x = sum(map(abs, q)) + abs(wi)
            if x > scale:
                scale = x
    else:  # a bound of each row's |j_i| |tau| + |w_i|, as in _assemble
        r = j @ t
        r -= w
        resid = max(map(abs, r.tolist()))
        scale = jmax * n * max_abs + wmax
    if infeasible:
        if not viol > tol * max_abs:
            return None  # infeasible only within the caller's tolerance: the full route
    elif not resid <= tol * scale:
        return None  # the full route judges it
    bounded = lo is not None
    return Distribution(
        t,
        method,
        max_abs,
        objective,
        resid,
        viol,
        not infeasible,
        lb,
        unique,
        names,
        s,
        lo if bounded and has_lo else None,
        hi if bounded and has_hi else None,
        tol,
        bounds_enforced=True if bounded else None,
    )
