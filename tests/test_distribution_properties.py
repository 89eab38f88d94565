"""Property-based tests of the exact min-max distribution against HiGHS (scipy.linprog).

Matrices come from hypothesis in two flavours: generic (normal entries from a drawn seed) and
degenerate (small integers, so repeated columns, zero entries and ties are common — the cases
where the optimal set is a face and the tie-break matters). Both are filtered to a condition
number below 1e4, where a 1e-9 relative agreement with an LP solver is meaningful.
"""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

from lp_oracle import lp_min_violation, lp_minmax, lp_minmax_weighted, qp_min_norm
from pkmtorque.distribution import distribute
from pkmtorque.errors import SingularityError

# PKMTORQUE_EXAMPLES=2000 for a thorough run; the default keeps the suite to a few seconds
EXAMPLES = int(os.environ.get("PKMTORQUE_EXAMPLES", "150"))
SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


@st.composite
def problems(draw, bounded: bool, r_max: int = 4, degenerate: bool | None = None):
    m = draw(st.integers(2, 6))
    r = draw(st.integers(1, r_max))
    n = m + r
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if degenerate is None:
        degenerate = draw(st.booleans())
    if degenerate:
        j = rng.integers(-2, 3, size=(m, n)).astype(float)
        if draw(st.booleans()):  # symmetric legs, or two actuators along one line
            a, b = rng.choice(n, 2, replace=False)
            j[:, b] = j[:, a] * draw(st.sampled_from([1.0, -1.0, 0.3, -2.7]))
    else:
        j = rng.normal(size=(m, n))
    assume(np.linalg.matrix_rank(j) == m and np.linalg.cond(j) < 1e4)
    w = rng.normal(size=m) * 10.0 ** rng.uniform(-2, 2)
    s = rng.uniform(0.3, 3.0, n) if draw(st.booleans()) else np.ones(n)
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    if bounded:
        scale = np.abs(np.linalg.pinv(j) @ w).max() + 1e-3
        centre = rng.normal(size=n) * scale * 0.5
        lo = centre - rng.uniform(0.1, 2.0, n) * scale
        hi = centre + rng.uniform(0.1, 2.0, n) * scale
        lo[rng.random(n) < 0.2] = -np.inf  # some one-sided bounds
    return j, w, lo, hi, s


def _check_optimal(j, w, lo, hi, s, d, t):
    scale = 1.0 + np.abs(w).max() + np.abs(j).max() * np.abs(d.tau).max()
    assert d.feasible
    assert abs(d.objective - t) <= 1e-9 * max(t, 1e-12), (d.objective, t)
    assert abs(d.lower_bound - t) <= 1e-9 * max(t, 1e-12), (d.lower_bound, t)
    assert d.residual <= 1e-9 * scale
    assert np.all(d.tau >= lo) and np.all(d.tau <= hi)
    assert np.all(np.abs(d.tau) <= t * s * (1 + 1e-9) + 1e-300)


@SETTINGS
@given(problems(bounded=False))
def test_minmax_equals_linprog_unbounded(prob):
    j, w, lo, hi, s = prob
    d = distribute(j, w, weights=s)
    _check_optimal(j, w, lo, hi, s, d, lp_minmax(j, w, lo, hi, s))
    assert d.is_optimal(1e-9)


@SETTINGS
@given(problems(bounded=True))
def test_minmax_equals_linprog_with_asymmetric_bounds(prob):
    j, w, lo, hi, s = prob
    d = distribute(j, w, lower=lo, upper=hi, weights=s)
    t = lp_minmax(j, w, lo, hi, s)
    if t is None:  # infeasible: the smallest violation, inside the bounds
        v = lp_min_violation(j, w, lo, hi)
        assert not d.feasible
        assert abs(d.violation - v) <= 1e-8 * max(1.0, v)
        assert np.all(d.tau >= lo) and np.all(d.tau <= hi)
    else:
        _check_optimal(j, w, lo, hi, s, d, t)


@SETTINGS
@given(
    st.integers(1, 5),
    st.integers(1, 3),
    st.integers(0, 2**32 - 1),
    st.sampled_from([1e2, 1e4, 1e6]),
    st.booleans(),
)
def test_minmax_is_exact_for_very_unequal_weights(m, r, seed, ratio, bounded):
    """Weights spanning up to 1e6 (1e4 with bounds): still the LP optimum to 1e-9 relative.
    A rounding allowance relative to max|a_i|/s_i instead of t* grew like 1/min(s)."""
    if bounded and ratio > 1e4:
        ratio = 1e4
    n = m + r
    rng = np.random.default_rng(seed)
    j = rng.normal(size=(m, n))
    assume(np.linalg.cond(j) < 1e3)
    w = rng.normal(size=m)
    s = ratio ** rng.uniform(-0.5, 0.5, n)
    s[rng.integers(n)] = ratio**0.5
    s[(rng.integers(n - 1) + 1 + np.argmax(s)) % n] = ratio**-0.5
    lo = hi = None
    if bounded:
        lo, hi = -rng.uniform(0.5, 3.0, n) * s, rng.uniform(0.5, 3.0, n) * s
    d = distribute(j, w, weights=s, lower=lo, upper=hi)
    t = lp_minmax_weighted(j, w, s, lo, hi)
    if t is None:
        assert not d.feasible
        return
    assert d.feasible
    assert abs(d.objective - t) <= 1e-9 * t, (d.objective, t)
    assert d.is_optimal(1e-9)


@pytest.mark.parametrize("s", [[1, 1e-4, 1], [1, 1e-6, 1], [1e6, 1e-6, 1], [1e-6, 1e6, 1]])
@pytest.mark.parametrize("batched", [False, True])
def test_reported_unequal_weights_cases(s, batched):
    j, w = np.array([[1.0, 2.0, 3.0], [0.0, 1.0, 1.0]]), np.array([1.0, 2.0])
    t = lp_minmax_weighted(j, w, s)
    d = distribute(np.stack([j, j]) if batched else j, w, weights=s)
    for obj in np.atleast_1d(d.objective):
        assert abs(obj - t) <= 1e-9 * t
    assert np.all(d.is_optimal(1e-9))


@settings(
    max_examples=max(1, EXAMPLES // 2), deadline=None, suppress_health_check=list(HealthCheck)
)
@given(problems(bounded=False, r_max=3, degenerate=True))
def test_tie_break_is_the_min_norm_point_of_the_optimal_set(prob):
    j, w, lo, hi, s = prob
    d = distribute(j, w, weights=s)
    t = lp_minmax(j, w, lo, hi, s)
    n = j.shape[1]
    cap = t * s * (1 + 1e-10)
    cons = [
        {"type": "eq", "fun": lambda x: j @ x - w, "jac": lambda x: j},
        {
            "type": "ineq",
            "fun": lambda x: np.r_[cap - x, cap + x],
            "jac": lambda x: np.r_[-np.eye(n), np.eye(n)],
        },
    ]
    qp = minimize(
        lambda x: x @ x,
        d.tau,
        jac=lambda x: 2 * x,
        constraints=cons,
        method="SLSQP",
        options={"ftol": 1e-16, "maxiter": 1000},
    )
    assume(qp.success)
    # no optimal point has a smaller 2-norm (up to the QP solver's accuracy)
    assert d.tau @ d.tau <= qp.x @ qp.x + 1e-7 * max(1.0, qp.x @ qp.x)
    np.testing.assert_allclose(d.tau, qp.x, atol=1e-5 * max(1.0, t))
    if d.unique:  # a unique optimum cannot move: the QP from far away lands on it
        far = d.tau + np.linalg.svd(j)[2][-1] * 10 * max(1.0, t)
        qp2 = minimize(
            lambda x: (x - far) @ (x - far),
            d.tau,
            jac=lambda x: 2 * (x - far),
            constraints=cons,
            method="SLSQP",
            options={"ftol": 1e-16, "maxiter": 1000},
        )
        if qp2.success:
            np.testing.assert_allclose(qp2.x, d.tau, atol=1e-5 * max(1.0, t))


@SETTINGS
@given(problems(bounded=False, r_max=1))
def test_nullspace_reaches_the_minmax_value(prob):
    j, w, lo, hi, s = prob
    try:
        d = distribute(j, w, "nullspace", weights=s)
    except SingularityError as exc:  # the paper's limitation; minmax still works
        assert exc.kind == "square"
        assert np.linalg.cond(j[:, :-1]) > 1e11
        return
    ref = distribute(j, w, weights=s)
    assert abs(d.objective - ref.objective) <= 1e-9 * max(ref.objective, 1e-12)


@settings(
    max_examples=max(1, EXAMPLES // 4), deadline=None, suppress_health_check=list(HealthCheck)
)
@given(st.lists(problems(bounded=False, r_max=2), min_size=2, max_size=5), st.booleans())
def test_batched_equals_per_configuration(probs, bounded):
    shapes = {p[0].shape for p in probs}
    assume(len(shapes) == 1)
    js = np.stack([p[0] for p in probs])
    ws = np.stack([p[1] for p in probs])
    s = probs[0][4]
    n = js.shape[2]
    lo, hi = (-np.full(n, 3.0), np.full(n, 2.0)) if bounded else (None, None)
    db = distribute(js, ws, weights=s, lower=lo, upper=hi)
    for k in range(len(probs)):
        d1 = distribute(js[k], ws[k], weights=s, lower=lo, upper=hi)
        np.testing.assert_allclose(db.tau[k], d1.tau, atol=1e-9 * max(1.0, d1.max_abs))
        assert db.feasible[k] == d1.feasible


@SETTINGS
@given(st.integers(2, 3), st.integers(0, 2**32 - 1), st.booleans(), st.booleans())
def test_single_r1_with_bounds_equals_the_batched_route(m, seed, weighted, parallel):
    # the single call's closed form on the segment the bounds allow (its end-point
    # certificate from the data) against the batched route and the LP oracle
    rng = np.random.default_rng(seed)
    n = m + 1
    j = rng.normal(size=(m, n))
    if parallel:  # two actuators along one line: facets with a zero denominator
        a, b = rng.choice(n, 2, replace=False)
        j[:, b] = j[:, a] * rng.choice([0.3, -2.7])
    assume(np.linalg.cond(j) < 1e4)
    w = rng.normal(size=m)
    s = rng.uniform(0.3, 3.0, n) if weighted else None
    t0 = lp_minmax(j, w, np.full(n, -np.inf), np.full(n, np.inf), np.ones(n) if s is None else s)
    lo = rng.uniform(-1.5, 0.3, n) * t0  # binding on most draws, infeasible on some
    hi = lo + rng.uniform(0.2, 3.0, n) * t0
    lo[rng.random(n) < 0.3] = -np.inf  # one-sided bounds: segments open on one side
    hi[rng.random(n) < 0.3] = np.inf
    d1 = distribute(j, w, lower=lo, upper=hi, weights=s)
    db = distribute(j[None], w[None], lower=lo, upper=hi, weights=s)
    assert d1.feasible == db.feasible[0]
    t = lp_minmax(j, w, lo, hi, np.ones(n) if s is None else s)
    assert d1.feasible == (t is not None)
    if not d1.feasible:
        v = lp_min_violation(j, w, lo, hi)
        assert abs(d1.violation - v) <= 1e-8 * max(1.0, v)
        return
    _check_optimal(j, w, lo, hi, np.ones(n) if s is None else s, d1, t)
    np.testing.assert_allclose(d1.tau, db.tau[0], atol=1e-9 * max(1.0, d1.max_abs))
    assert d1.unique == db.unique[0]


@SETTINGS
@given(st.integers(2, 6), st.integers(1, 3), st.integers(0, 2**32 - 1), st.booleans())
def test_single_infeasible_calls_equal_the_batched_route(m, r, seed, one_sided):
    # a single call whose bounds admit no solution takes the lean least-violation LP
    # (microseconds, not the batched route's milliseconds): the same verdict, violation,
    # efforts and fields as the batched route, the violation the oracle's
    from pkmtorque.errors import InfeasibleError

    rng = np.random.default_rng(seed)
    n = m + r
    j = rng.normal(size=(m, n))
    assume(np.linalg.cond(j) < 1e3)
    w = rng.normal(size=m)
    t0 = distribute(j, w).objective
    lo = np.full(n, -rng.uniform(0.2, 0.9) * t0)
    hi = np.full(n, rng.uniform(0.2, 0.9) * t0)
    if one_sided:
        hi[rng.random(n) < 0.4] = np.inf
    d1 = distribute(j, w, lower=lo, upper=hi)
    db = distribute(j[None], w[None], lower=lo, upper=hi)
    assert d1.feasible == db.feasible[0]
    if d1.feasible:
        return
    v = lp_min_violation(j, w, lo, hi)
    assert abs(d1.violation - v) <= 1e-8 * max(1.0, v)
    # (r = 1: both exact closed forms where m is 2 or 3; otherwise an LP on either route, or
    # the LP against the batched r = 1 closed form: rounding of DAQP's 1e-11 tolerances)
    assert abs(d1.violation - db.violation[0]) <= 1e-10 * max(1.0, v)
    assert np.all(d1.tau >= lo) and np.all(d1.tau <= hi)
    # the efforts: a least-violation point (clipped), as the batched route's
    viol_of = np.maximum(np.maximum(lo - d1.tau, d1.tau - hi), 0).max()
    assert viol_of == 0.0 and d1.residual > 0
    assert np.isnan(d1.lower_bound) and d1.unique is False and d1.bounds_enforced is True
    assert d1.max_abs == pytest.approx(np.abs(d1.tau).max())
    with pytest.raises(InfeasibleError, match="smallest achievable violation"):
        distribute(j, w, lower=lo, upper=hi, raise_infeasible=True)


def test_parallel_columns_give_a_true_certificate():
    # columns 0 and 1 parallel (1 / 0.3 apart): the zonotope facet they span has a zero
    # denominator and a rounding numerator; its quotient (inf) once became the "lower bound"
    # 1.8e308 of the batched route, which certified anything
    j = np.array(
        [
            [-0.01634797280164873, -0.05449324267216243, -0.7527654475494662, -2.2029943025532854],
            [0.6194052200429291, 2.0646840668097637, 1.0532708428608393, 2.328620959304359],
            [-0.3012261643104811, -1.0040872143682704, -1.02573385732244, 0.7311681936509822],
        ]
    )
    w = np.array([0.3249331096842568, -0.18598838639724263, 0.7347154940420287])
    lo, hi = np.full(4, -np.inf), np.full(4, np.inf)
    t = lp_minmax(j, w, lo, hi, np.ones(4))
    for kw in ({}, {"lower": -2.0 * t, "upper": 2.0 * t}):
        d1, db = distribute(j, w, **kw), distribute(j[None], w[None], **kw)[0]
        for d in (d1, db):
            assert abs(d.objective - t) <= 1e-9 * t
            assert abs(d.lower_bound - t) <= 1e-9 * t, d.lower_bound
        assert d1.unique == db.unique


# found by a review: the r = 1 closed forms where b has entries at rounding level (parallel or
# zero columns) or the weights spread; each against the LP oracle, single and batched
_REVIEW_CASES = [
    # an exactly zero entry of b at rounding level (columns 1, 2 parallel): its bound once
    # set c ~ 1e16 and a single call called an infeasible problem feasible
    ([[1, 0.1, -0.27], [0.2, 0.3, -0.81]], [1, 0.5], None, [-np.inf] * 3, [0.5, np.inf, np.inf]),
    # facets dropped by a floor scaled by max(s) ||j||^m: a crash (single), a wrong refusal
    ([[1, 0, 1], [0, 1, 1]], [1, -1], [1e-5, 1e-5, 1], [-np.inf, -np.inf, -5], [np.inf] * 3),
    ([[1e-6, 1, -1], [0, 1, 1]], [0, 1], None, [-1, -np.inf, -np.inf], [np.inf] * 3),
    # ... and a wrong tau certified as the only optimum
    ([[0, 1, 0], [0, 0, 1]], [1, 2], [1e5, 1, 1], [-5, -np.inf, -np.inf], [3, np.inf, np.inf]),
    ([[1, 1, 2], [0, 1, 2]], [1, 0], [1e-3, 1e3, 1e3], [-np.inf, -np.inf, -5], [np.inf, np.inf, 5]),
    ([[1, 0, 1], [0, 1, 1]], [1, -1], [1e-6, 1e-6, 1], [-np.inf] * 3, [np.inf] * 3),
    # a zero column with weights spread 500 (cond 1500): near-flat lines of slope 1e-17 put
    # the minimum-norm point at tau_0 = 2.3e5 instead of 0
    (
        [
            [0.0, -0.8977603289754029, -0.27225811184788345, -0.10687156391014246],
            [0.0, -0.9806726203969757, -0.9736053059103188, 0.5667638434177877],
            [0.0, 1.2674866114270573, 0.4147576376782547, 0.11667699988781602],
        ],
        [1.3659577035315549, -1.201711867835604, -0.1625928639018817],
        [2.2324400566875875, 0.00492412170752366, 0.9807885048315994, 0.00438363515900908],
        [-5.0, -np.inf, -np.inf, -np.inf],
        [3.0, np.inf, np.inf, np.inf],
    ),
]


@pytest.mark.parametrize("j, w, s, lo, hi", _REVIEW_CASES)
@pytest.mark.parametrize("bounded", [True, False])
@pytest.mark.parametrize("batched", [True, False])
def test_r1_closed_forms_on_degenerate_columns(j, w, s, lo, hi, bounded, batched):
    j, w = np.array(j, float), np.array(w, float)
    n = j.shape[1]
    s = None if s is None else np.array(s, float)
    ss = np.ones(n) if s is None else s
    lo, hi = (np.array(lo, float), np.array(hi, float)) if bounded else (None, None)
    L = np.full(n, -np.inf) if lo is None else lo
    H = np.full(n, np.inf) if hi is None else hi
    d = distribute(
        j[None] if batched else j, w[None] if batched else w, lower=lo, upper=hi, weights=s
    )
    d = d[0] if batched else d
    t = lp_minmax(j, w, L, H, ss)
    if t is None:
        assert not d.feasible
        assert abs(d.violation - lp_min_violation(j, w, L, H)) <= 1e-8
        return
    assert d.feasible and abs(d.objective - t) <= 1e-9 * t, (d.objective, t)
    # a valid bound, closed to 1e-9 (1e-7 where the weights spread 1e6: the README's limit)
    gap = 1e-9 if ss.max() / ss.min() < 1e5 else 1e-7
    assert t * (1 - gap) <= d.lower_bound <= t * (1 + 1e-9), (d.lower_bound, t)
    assert np.abs(j @ d.tau - w).max() <= 1e-12 * max(1.0, np.abs(w).max(), d.max_abs)
    assert np.all(d.tau >= L) and np.all(d.tau <= H)
    # the minimum-norm point of the optimal set, by the QP oracle (HiGHS, or cvxopt)
    ref = qp_min_norm(j, w, t, ss, L, H)
    assert ref is not None
    assert np.abs(d.tau - ref).max() <= 1e-6 * max(1.0, np.abs(ref).max()), (d.tau, ref)
