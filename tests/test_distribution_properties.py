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


def _same_infeasible_answer(j, w, lo, hi, s=None):
    """A single call and the batched route on one configuration whose bounds admit no
    solution: the same verdict, violation (the oracle's), efforts and fields."""
    from pkmtorque.errors import InfeasibleError

    d1 = distribute(j, w, lower=lo, upper=hi, weights=s)
    db = distribute(j[None], w[None], lower=lo, upper=hi, weights=s)
    assert d1.feasible == db.feasible[0]
    if d1.feasible:
        return False
    v = lp_min_violation(j, w, lo, hi)
    scale = max(np.abs(d1.tau).max(), np.abs(w).max())
    assert abs(d1.violation - v) <= 1e-8 * max(scale, v)
    # the same closed form (r = 1) or the same LP (r >= 2): rounding apart, the same answer
    assert abs(d1.violation - db.violation[0]) <= 1e-12 * max(scale, v)
    np.testing.assert_allclose(d1.tau, db.tau[0], rtol=0, atol=1e-9 * scale)
    assert d1.residual == pytest.approx(db.residual[0], rel=1e-9, abs=1e-12 * scale)
    assert np.all(d1.tau >= lo) and np.all(d1.tau <= hi) and d1.residual > 0
    assert np.isnan(d1.lower_bound) and d1.unique is False and d1.bounds_enforced is True
    assert d1.max_abs == pytest.approx(np.abs(d1.tau).max())
    with pytest.raises(InfeasibleError, match="smallest achievable violation"):
        distribute(j, w, lower=lo, upper=hi, weights=s, raise_infeasible=True)
    return True


@SETTINGS
@given(
    st.integers(2, 6), st.integers(1, 3), st.integers(0, 2**32 - 1), st.booleans(), st.booleans()
)
def test_single_infeasible_calls_equal_the_batched_route(m, r, seed, one_sided, weighted):
    # a single call whose bounds admit no solution takes the batched route's least violation
    # for that configuration alone (microseconds, not the whole route's milliseconds)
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
    if rng.random() < 0.3:  # a bound that forces an effort (the scale of the bounds' own)
        k = int(rng.integers(n))
        lo[k], hi[k] = sorted(rng.choice([-1, 1]) * t0 * 10.0 ** rng.uniform(0, 8, 2))
    _same_infeasible_answer(j, w, lo, hi, rng.uniform(0.5, 2.0, n) if weighted else None)


def test_single_infeasible_regressions():
    # review cases: r = 1, m = 4 with a segment of least-violation points (an LP vertex
    # once stood for the batched route's minimum-norm point); a nearly feasible 4 x 5 whose
    # violation an LP of its own scaling put 43 % too high
    j = np.array(
        [
            [1.094280437804871, -0.8446410736533954, 1.0193834109819917, 0.3058150232945975,
             1.4764811870351167],
            [0.8403016829737332, -1.0913915575043316, -0.7037117982447385, -0.21111353947342154,
             1.1077639915807491],
            [-1.234757517174128, 2.028443064083306, 0.590041952014086, 0.1770125856042258,
             2.520660110918757],
            [-0.3739709697266912, 0.416012551983842, -1.323485475542392, -0.3970456426627176,
             2.933994069475712],
        ]
    )  # fmt: skip
    w = np.array([58.64347125127126, 57.153066066808755, -25.135957171981246, 25.264595167517367])
    lo = np.array([-161.28607314992422, -50.13983155432993, -36.652089831137154,
                   -142.93091616057586, -151.57052246209733])  # fmt: skip
    hi = np.array([108.48645890712967, 54.857046255743214, 226.17642298698516,
                   192.4987078353419, 133.53327531444194])  # fmt: skip
    assert _same_infeasible_answer(j, w, lo, hi)
    j = np.array(
        [
            [0.18410768851100467, -0.2476234435681636, 0.07322781327226037, 0.4651894856451023,
             0.21820106480921012],
            [0.13579745916728345, -0.1422068222034937, 0.020907987705770716, 0.2594528406732743,
             0.116576164382187],
            [-0.2012197009209445, 0.2946706610210238, -0.09927750521583256, -0.5557837768256463,
             -0.2665143500589255],
            [0.034144856332814694, -0.006639698738009625, -0.016934218605358684,
             0.010232119934400596, -0.005081163311979126],
        ]
    )  # fmt: skip
    w = np.array([-1.2164033056128634, -0.7280616702597115, 1.4218837789533125,
                  -0.07664458355683579])  # fmt: skip
    lo = np.array([-np.inf, -0.3035793865362802, 2.732447008908325, -3.538211162918551, -np.inf])
    hi = np.array([0.19274100171293213, -0.3035793831345726, 2.732447012310032,
                   -3.5382111595168437, 0.544386608188517])  # fmt: skip
    for tol in (1e-9, 1e-12):
        d = distribute(j, w, lower=lo, upper=hi, tol=tol)
        assert not d.feasible
        assert d.violation == pytest.approx(lp_min_violation(j, w, lo, hi), rel=1e-4)
    assert _same_infeasible_answer(j, w, lo, hi)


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


@SETTINGS
@given(st.integers(2, 4), st.integers(1, 3), st.integers(0, 2**32 - 1), st.floats(2.0, 14.0))
def test_bounds_forcing_efforts_far_beyond_the_wrench(m, r, seed, log_f):
    # a bound that keeps an effort at 1e2-1e14 against a wrench of 1 (a preload): scaled by
    # the wrench alone, the LP's numbers spanned both magnitudes and DAQP called 12 % of
    # these feasible problems infeasible, on every route; now scaled by the larger of the two
    rng = np.random.default_rng(seed)
    n = m + r
    j, w = rng.normal(size=(m, n)), rng.normal(size=m)
    assume(np.linalg.cond(j) < 1e3)
    f = 10.0**log_f
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    k = int(rng.integers(n))
    hi[k] = -f
    lo[(k + 1) % n] = f * rng.uniform(0.5, 2.0)
    t = lp_minmax(j, w, lo, hi)
    d1 = distribute(j, w, lower=lo, upper=hi)
    db = distribute(j[None], w[None], lower=lo, upper=hi)
    assert d1.feasible == db.feasible[0] == (t is not None)
    if t is not None:
        assert d1.objective == pytest.approx(t, rel=1e-7)
        assert db.objective[0] == pytest.approx(t, rel=1e-7)
        assert distribute(j, w, "minnorm", lower=lo, upper=hi).feasible
    else:
        _same_infeasible_answer(j, w, lo, hi)
