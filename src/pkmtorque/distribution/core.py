"""Torque distribution: :func:`distribute` validates the inputs once, dispatches to the
method's solver (its record in :mod:`.registry`) and assembles the :class:`Distribution`
(residual, peak, objective and bound violation are computed here, from the returned ``tau``,
identically for every method). A record's optional ``single`` fast path serves small unbatched
calls without the validation and batching overhead.
"""

from __future__ import annotations

import operator

import numpy as np

from pkmtorque.errors import InfeasibleError, InputError

from .problem import WEIGHT_RATIO, MethodResult, Problem, actuator_names, validate
from .registry import METHODS, MethodRecord
from .registry import method as method_record
from .result import Distribution

__all__ = ["distribute"]

# Bound violations below this fraction of the torque scale are rounding, not infeasibility.
_FEASIBILITY_RTOL = 1e-9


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
    names = actuator_names(actuated, n)
    s = None
    if weights is not None:
        s = np.asarray(weights)
        if s.dtype != np.float64:
            return None  # ints are fine but rare; complex, strings: the validation reports them
        if s.shape != (n,) or not (np.isfinite(s).all() and (s > 0).all()):
            return None  # the full validation reports it
        if s.max() > WEIGHT_RATIO * (1 + 1e-9) * s.min():  # 1e12 itself passes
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
