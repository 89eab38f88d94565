"""Hostile-input fuzz of ``distribute`` (issue 15) and the audit's regressions.

Random shapes (r = 0..6), scales of j, w and the bounds from 1e-12 to 1e12, weights up to the
1e12 ratio, one-sided, fixed and infeasible bounds, degenerate j (repeated or zero columns,
integer entries, rank deficiency), every method, batched or not. Whatever happens:

* nothing but a :class:`PkmError` is ever raised;
* a feasible result satisfies ``j tau = w`` and the bounds to a tolerance relative to the
  data's own scale;
* min-max is certified optimal against an LP oracle (HiGHS on the problem rescaled to unit
  magnitude, so that the oracle's absolute tolerances do not decide), and infeasibility
  agrees with the oracle's.
"""

from __future__ import annotations

import os
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lp_oracle import lp_min_violation, lp_minmax
from pkmtorque.distribution import METHODS, distribute
from pkmtorque.errors import PkmError

EXAMPLES = int(os.environ.get("PKMTORQUE_EXAMPLES", "150"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=list(HealthCheck),
)


@st.composite
def hostile(draw):
    m = draw(st.integers(1, 6))
    r = draw(st.integers(0, 6))
    n = m + r
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["normal", "integer", "repeated", "zero column", "deficient"]))
    j = rng.normal(size=(m, n))
    if kind == "integer":
        j = rng.integers(-2, 3, size=(m, n)).astype(float)
    elif kind == "repeated" and n > 1:
        a, b = rng.choice(n, 2, replace=False)
        j[:, b] = j[:, a] * draw(st.sampled_from([1.0, -1.0, 2.0]))
    elif kind == "zero column" and r > 0:
        j[:, rng.integers(n)] = 0.0
    elif kind == "deficient" and m > 1:
        j[-1] = j[0] * 0.5
    js = 10.0 ** draw(st.floats(-12, 12))
    ws = 10.0 ** draw(st.floats(-12, 12))
    j = j * js
    w = rng.normal(size=m) * ws if draw(st.booleans()) or m > 3 else np.zeros(m)
    weights = None
    if draw(st.booleans()):
        weights = 10.0 ** rng.uniform(-6, 6, n)
    lower = upper = None
    if draw(st.booleans()):
        tscale = ws / js  # the order of tau
        c = rng.normal(size=n) * tscale
        lower = c - rng.uniform(0.05, 3.0, n) * tscale
        upper = c + rng.uniform(0.05, 3.0, n) * tscale
        lower[rng.random(n) < 0.25] = -np.inf
        upper[rng.random(n) < 0.25] = np.inf
        if draw(st.booleans()):
            k = rng.integers(n)
            lower[k] = upper[k] = 0.0 if draw(st.booleans()) else c[k]
    method = draw(st.sampled_from(sorted(METHODS)))
    batch = draw(st.integers(0, 4))  # 0: unbatched
    return j, w, lower, upper, weights, method, batch, rng


def _unit(j, w, lower, upper):
    """The same problem at unit magnitude for the LP oracle (HiGHS's tolerances are
    absolute): j / a, w / b, bounds / t with t = b / a the scale of tau (or, for w = 0, the
    largest finite bound)."""
    a = float(np.abs(j).max()) or 1.0
    b = float(np.abs(w).max())
    fin = [np.abs(x[np.isfinite(x)]) for x in (lower, upper) if x is not None]
    big = max([float(f.max()) for f in fin if f.size] or [0.0])
    t = b / a if b > 0 else (big or 1.0)
    lo = None if lower is None else lower / t
    hi = None if upper is None else upper / t
    return j / a, w / (a * t), lo, hi, t


def _check_feasible(j, w, tau, lower, upper, tol=1e-8):
    resid = np.abs(j @ tau - w).max()
    # the scale of a backward-stable solution's residual, max|j| ||tau||_1 + max|w|: not a
    # row's own |j_i| |tau| (a row may hold only efforts at rounding level, 1e-18 beside a
    # peak of 5e-3 that the bounds force on a column absent from it)
    scale = np.abs(j).max() * np.abs(tau).sum() + np.abs(w).max()
    assert resid <= tol * scale, (resid, scale)
    peak = np.abs(tau).max()
    if lower is not None:
        assert np.all(tau >= lower - tol * peak)
    if upper is not None:
        assert np.all(tau <= upper + tol * peak)


@FUZZ
@given(hostile())
def test_distribute_survives_hostile_input(prob):
    j, w, lower, upper, weights, method, batch, rng = prob
    m, n = j.shape
    if batch:
        J = np.stack([j * rng.uniform(0.9, 1.1, j.shape) for _ in range(batch)])
        W = np.stack([w * rng.uniform(0.5, 1.5) for _ in range(batch)])
    else:
        J, W = j[None], w[None]
    try:
        d = distribute(
            J if batch else j, W if batch else w, method, lower=lower, upper=upper, weights=weights
        )
    except PkmError:
        return  # a clear refusal (singular j, a method that needs r = 1, ...) is fine
    taus = np.atleast_2d(d.tau)
    feas = np.atleast_1d(d.feasible)
    for k in range(len(J)):
        if feas[k]:
            _check_feasible(J[k], W[k], taus[k], lower, upper)
    if not METHODS[method].bounds or np.linalg.cond(j) > 1e8:
        return
    s = np.ones(n) if weights is None else weights
    viols = np.atleast_1d(d.violation)
    for k in range(len(J)):
        jk, wk, lo, hi, t = _unit(J[k], W[k], lower, upper)
        inf = np.full(n, np.inf)
        v = lp_min_violation(jk, wk, -inf if lo is None else lo, inf if hi is None else hi)
        peak = max(1.0, float(np.abs(taus[k]).max()) / t)
        if v > 1e-6 * peak:  # clearly infeasible: said so, with the smallest violation
            assert not feas[k]
            assert abs(viols[k] / t - v) <= 1e-6 * max(1.0, v), (viols[k] / t, v)
            continue
        if v > 1e-10:
            continue  # borderline
        assert feas[k], (method, k)
        if method != "minmax" or s.max() / s.min() > 1e6:
            continue
        x = s.max() / s  # the oracle in x = tau s_max / s: one scale for HiGHS's tolerances
        ref = lp_minmax(jk / x, wk, None if lo is None else lo * x, None if hi is None else hi * x)
        if ref is None:
            continue  # HiGHS gives up where the weights spread (its tolerances are absolute)
        obj = float(np.atleast_1d(d.objective)[k]) / t * s.max()
        assert abs(obj - ref) <= 1e-7 * max(ref, 1e-300), (obj, ref)
        if np.linalg.cond(jk / x) < 1e6:
            assert np.atleast_1d(d.is_optimal(1e-9))[k]


# ------------------------------------------------------------------------ audit regressions
def test_zero_wrench_with_bounds_that_force_large_efforts_is_feasible():
    # found by the fuzz: w = 0, bounds of 1e10 that keep tau_3, tau_4 away from zero, weights
    # spread 1e8; the least-violation LP, scaled by |pinv(j) w| = 0, stalled in DAQP and its
    # unsolved point read as a violation of 1.2e10
    j = np.array([[-2.0, 2.0, 2.0, 0.0, -1.0]])
    lo = np.array([-1.97135347e09, -2.33799048e10, -4.06922311e10, -np.inf, -2.65518959e10])
    hi = np.array([2.75778383e10, 1.04994195e10, -1.17142145e10, -4.23337196e09, 2.24652750e10])
    s = np.array([3.48914373e-06, 3.24930464e02, 7.22942756e-01, 2.33230258e01, 2.79829417e-03])
    x = s.max() / s
    ref = lp_minmax(j / x, np.zeros(1), lo * x, hi * x)
    for method in ("minmax", "minnorm", "weighted", "smooth"):
        kw = {} if method == "minnorm" else {"weights": s}
        d = distribute(j, [0.0], method, lower=lo, upper=hi, **kw)
        assert d.feasible, method
        _check_feasible(j, np.zeros(1), d.tau, lo, hi)
    d = distribute(j, [0.0], lower=lo, upper=hi, weights=s)
    assert abs(d.objective - ref / s.max()) <= 1e-9 * d.objective


def test_tiny_wrench_against_a_zero_bound_is_infeasible():
    """Issue 15: feasible=True with j tau missing w when w is tiny and a bound is 0."""
    d = distribute(np.eye(2), [1e-10, 1e-10], lower=[-1, 0], upper=[1, 0])
    assert not d.feasible and d.violation == pytest.approx(1e-10, rel=1e-9)
    for method in ("minnorm", "weighted", "smooth"):
        assert not distribute(
            np.eye(2), [1e-10, 1e-10], method, lower=[-1, 0], upper=[1, 0]
        ).feasible


@pytest.mark.parametrize("scale", [1e-12, 1e-9, 1e-3, 1e3, 1e9, 1e12])
def test_bounded_results_hold_w_at_any_scale_of_j(scale):
    """Issue 15: a well-conditioned 6x10 j scaled by 1e-9 with bounds missed w by 57 %."""
    rng = np.random.default_rng(7)
    j, w = rng.normal(size=(6, 10)), rng.normal(size=6)
    t = distribute(j, w).objective
    lo, hi = np.full(10, -0.97 * t), np.full(10, 1.2 * t)
    lo[:3] = -0.9 * t  # binding
    ref = distribute(j, w, lower=lo, upper=hi)
    assert ref.feasible
    for method in ("minmax", "smooth", "minnorm", "weighted"):
        d = distribute(j * scale, w, method, lower=lo / scale, upper=hi / scale)
        assert d.feasible, method
        _check_feasible(j * scale, w, d.tau, lo / scale, hi / scale, tol=1e-12)
    d = distribute(j * scale, w, lower=lo / scale, upper=hi / scale)
    assert d.objective * scale == pytest.approx(ref.objective, rel=1e-12)
    assert d.is_optimal(1e-9)


@pytest.mark.parametrize("scale", [1e-12, 1e-9, 1e-6, 1e6, 1e9, 1e12])
def test_minmax_is_invariant_under_scaling_j_and_w(scale):
    """Issue 15: an unbounded 6x12 problem gave 0.4909 (certified), 0.7737 after j * 1e-9."""
    rng = np.random.default_rng(11)
    for _ in range(5):
        j, w = rng.normal(size=(6, 12)), rng.normal(size=6)
        ref = distribute(j, w)
        for jj, ww, f in ((j * scale, w, 1 / scale), (j, w * scale, scale)):
            d = distribute(jj, ww)
            assert d.objective == pytest.approx(ref.objective * f, rel=1e-12)
            np.testing.assert_allclose(d.tau, ref.tau * f, rtol=0, atol=1e-12 * ref.max_abs * f)
            assert d.is_optimal(1e-9) and d.unique == ref.unique
        assert ref.objective == pytest.approx(lp_minmax(j, w), rel=1e-9)


def _exact_weighted(j, w, s):
    """The weighted least-norm tau ``S^2 j^T (j S^2 j^T)^-1 w`` in exact rational arithmetic."""
    m, n = j.shape
    J = [[Fraction(x) for x in row] for row in j.tolist()]
    S2 = [Fraction(x) ** 2 for x in s.tolist()]
    M = [
        [sum(J[a][k] * S2[k] * J[b][k] for k in range(n)) for b in range(m)] + [Fraction(wa)]
        for a, wa in enumerate(w.tolist())
    ]
    for c in range(m):  # Gauss-Jordan
        p = next(r for r in range(c, m) if M[r][c] != 0)
        M[c], M[p] = M[p], M[c]
        for r in range(m):
            if r != c and M[r][c] != 0:
                f = M[r][c] / M[c][c]
                M[r] = [a - f * b for a, b in zip(M[r], M[c])]
    y = [M[i][m] / M[i][i] for i in range(m)]
    return np.array([float(S2[k] * sum(J[a][k] * y[a] for a in range(m))) for k in range(n)])


def test_weighted_holds_w_at_a_weight_ratio_of_1e12():
    """Issue 15: weighted with a weight ratio of 1e12 missed w by 7.7e-4 relative."""
    rng = np.random.default_rng(3)
    for _ in range(12):
        j, w = rng.normal(size=(6, 8)), rng.normal(size=6)
        s = 10.0 ** rng.uniform(-6, 6, 8)
        s[0], s[1] = 1e-6, 1e6
        d = distribute(j, w, "weighted", weights=s)
        assert d.feasible
        assert np.abs(j @ d.tau - w).max() <= 1e-13 * (np.abs(j) @ np.abs(d.tau)).max()
        # and it is the weighted least-norm point (exact rational oracle), in x = tau / s
        t = _exact_weighted(j, w, s)
        np.testing.assert_allclose(d.tau / s, t / s, rtol=0, atol=1e-8 * np.abs(t / s).max())


def test_a_subnormal_wrench_is_held_and_data_beyond_range_refused(capsys):
    import pkmtorque as pk
    from pkmtorque.cli import main
    from pkmtorque.errors import InputError

    mech = pk.load("2rrr")
    j = mech.actuation_matrix(mech.q0)
    for method in METHODS:
        d = distribute(j, [1e-320, 0.0, 0.0], method)
        assert d.feasible and d.violation == 0, method  # rounding, not a broken bound
    assert main(["distribute", "2rrr", "--wrench", "1e-320,0,0"]) == 0
    capsys.readouterr()
    with pytest.raises(InputError, match="beyond") as exc:
        distribute(j * 1e300, [1e-300, 0.0, 0.0])
    assert exc.value.key == "j"
    with pytest.raises(InputError, match="rescale the units") as exc:
        distribute(j * 1e-190, [1e150, 0.0, 0.0])
    assert exc.value.key == "w"


def test_the_range_check_holds_on_every_route(capsys):
    from pkmtorque.cli import main
    from pkmtorque.errors import InputError

    j = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])
    for w in (np.array([1e250, 0.0]), [1e250, 0.0], np.array([[1e250, 0.0]] * 3)):
        for method in ("minmax", "minnorm"):
            jj = np.stack([j] * 3) if np.ndim(w) == 2 else j
            with pytest.raises(InputError, match="beyond") as exc:
                distribute(jj, w, method)
            assert exc.value.key == "w"
    for extra in ([], ["--method", "minnorm"]):
        assert main(["distribute", "2rrr", "--wrench", "1e250,0,0", *extra]) == 2
        err = capsys.readouterr().err
        assert err.startswith("error: --wrench:") and err.count("\n") == 1, err


def test_an_effort_forced_by_its_bound_on_a_column_of_zeros():
    # found by the fuzz on CI: w = 0, column 0 of j is zero and its upper bound < 0 forces
    # tau_0 = -0.0046; tau_1 = 1e-18 is rounding beside that peak, not a missed j tau = w
    j = np.array([[0.0, 8.21618144]])
    lo = np.array([-np.inf, -0.15863668])
    hi = np.array([-0.00460198, 0.25766572])
    for J, W in ((j, [0.0]), (np.stack([j, 1.03 * j]), np.zeros((2, 1)))):
        d = distribute(J, W, "minmax", lower=lo, upper=hi)
        assert np.all(d.feasible) and np.allclose(d.objective, 0.00460198, rtol=1e-12)
        Js = J if J.ndim == 3 else J[None]
        for jk, tau in zip(Js, np.atleast_2d(d.tau)):
            _check_feasible(jk, np.zeros(1), tau, lo, hi)


def test_zero_wrench_with_a_bound_pinned_at_zero_is_the_zero_torque():
    # found by the fuzz on CI: w = 0, one effort pinned to [0, 0], no bound forcing effort;
    # the LP was scaled by the bounds alone and its rounding (5e-17) judged against a peak of
    # zero, so min-max called tau = 0 infeasible
    j = np.array([[-2.0, 2.0, 1.0, 2.0]])
    lo = np.array([-1.15276794, 0.0, -np.inf, -np.inf])
    hi = np.array([3.50648361, 0.0, 1.89264259, 0.38188913])
    for method in ("minmax", "minnorm", "weighted", "smooth"):
        for J, W in ((j, [0.0]), (np.stack([j, 1.05 * j]), np.zeros((2, 1)))):
            d = distribute(J, W, method, lower=lo, upper=hi)
            assert np.all(d.feasible) and np.all(np.asarray(d.tau) == 0), method
    d = distribute(j, [0.0], "minmax", lower=lo, upper=hi)
    assert d.unique and d.lower_bound == 0 and d.is_optimal(1e-12)
