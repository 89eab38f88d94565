"""Torque distribution: behaviour, errors, the paper's limitation, batching, tie-break.

Oracles are independent of the code under test: ``scipy.optimize.linprog`` (HiGHS) on the
tau-space LP for the optimal value, SLSQP on the optimal face for the minimum-norm tie-break,
and closed forms (pinv, weighted pinv) for the 2-norm methods.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from scipy.optimize import minimize

from lp_oracle import lp_min_violation, lp_minmax
from pkmtorque.distribution import METHODS, Distribution, _engine, distribute, register_method
from pkmtorque.distribution.problem import MethodResult
from pkmtorque.errors import (
    InfeasibleError,
    InputError,
    NameNotFound,
    PkmError,
    ShapeError,
    SingularityError,
)

RNG = np.random.default_rng(20240611)


# ------------------------------------------------------------------------------------ oracles
def qp_min_norm_on_face(j, w, t, weights=None, lower=None, upper=None):
    """SLSQP: min ||tau||^2 s.t. j tau = w, |tau_i| <= t s_i (1 + 1e-9), bounds."""
    n = j.shape[1]
    s = np.ones(n) if weights is None else np.asarray(weights, float)
    cap = t * (1 + 1e-9) * s
    cons = [
        {"type": "eq", "fun": lambda x: j @ x - w, "jac": lambda x: j},
        {
            "type": "ineq",
            "fun": lambda x: np.r_[cap - x, cap + x],
            "jac": lambda x: np.r_[-np.eye(n), np.eye(n)],
        },
    ]
    if lower is not None:
        cons.append(
            {
                "type": "ineq",
                "fun": lambda x: np.r_[x - lower, upper - x],
                "jac": lambda x: np.r_[np.eye(n), -np.eye(n)],
            }
        )
    res = minimize(
        lambda x: x @ x,
        np.linalg.pinv(j) @ w,
        jac=lambda x: 2 * x,
        constraints=cons,
        method="SLSQP",
        options={"ftol": 1e-15, "maxiter": 500},
    )
    return res.x


def well_conditioned(m, n, rng=RNG, cond=1e3):
    while True:
        j = rng.normal(size=(m, n))
        if np.linalg.cond(j) < cond:
            return j


# ------------------------------------------------------------------------------- API, registry
def test_registry_lists_the_methods_and_each_returns_a_distribution():
    assert {"minmax", "minnorm", "weighted", "nonredundant", "nullspace"} <= set(METHODS)
    j, w = well_conditioned(3, 4), RNG.normal(size=3)
    for name in METHODS:
        d = distribute(j, w, name)
        assert isinstance(d, Distribution) and d.method == name
        assert d.tau.shape == (4,)
        assert d.residual < 1e-12 * (1 + np.abs(w).max())
        assert d.max_abs == pytest.approx(np.abs(d.tau).max())


def test_unknown_method_lists_the_registry():
    with pytest.raises(NameNotFound) as exc:
        distribute(np.eye(2, 3), [1.0, 2.0], "min-max")
    assert exc.value.kind == "method" and exc.value.name == "min-max"
    assert set(exc.value.valid) == set(METHODS)
    assert "min-max" in str(exc.value) and "minmax" in str(exc.value)


def test_register_method_adds_a_method_in_one_place():
    @register_method("test_zero_last")
    def _zero_last(p):
        tau = np.zeros((p.N, p.n))
        tau[:, : p.m] = np.linalg.solve(p.j[:, :, : p.m], p.w[..., None])[..., 0]
        return MethodResult(tau)

    try:
        d = distribute(np.array([[1.0, 0, 5], [0, 2.0, 5]]), [1.0, 1.0], "test_zero_last")
        np.testing.assert_allclose(d.tau, [1.0, 0.5, 0.0])
        assert "test_zero_last" in str(
            pytest.raises(NameNotFound, distribute, np.eye(2, 3), [1.0, 1.0], "nope").value
        )
    finally:
        del METHODS["test_zero_last"]


def test_minmax_beats_every_other_method_and_matches_linprog():
    for _ in range(20):
        m = int(RNG.integers(2, 6))
        n = m + int(RNG.integers(1, 4))
        j, w = well_conditioned(m, n), RNG.normal(size=m)
        d = distribute(j, w)
        assert d.max_abs == pytest.approx(lp_minmax(j, w), rel=1e-9)
        assert d.is_optimal(1e-9) and d.lower_bound == pytest.approx(d.max_abs, rel=1e-9)
        for other in ("minnorm", "weighted", "nonredundant"):
            assert distribute(j, w, other).max_abs >= d.max_abs * (1 - 1e-12)


def test_minnorm_and_weighted_closed_forms():
    j, w = well_conditioned(3, 5), RNG.normal(size=3)
    s = RNG.uniform(0.5, 3.0, 5)
    np.testing.assert_allclose(distribute(j, w, "minnorm").tau, np.linalg.pinv(j) @ w, atol=1e-12)
    W = np.diag(s**2)
    expect = W @ j.T @ np.linalg.solve(j @ W @ j.T, w)
    d = distribute(j, w, "weighted", weights=s)
    np.testing.assert_allclose(d.tau, expect, atol=1e-12)
    assert d.objective == pytest.approx(np.max(np.abs(expect) / s))
    # without weights it is the pseudo-inverse
    np.testing.assert_allclose(distribute(j, w, "weighted").tau, np.linalg.pinv(j) @ w, atol=1e-12)


def test_weighted_minmax_minimises_the_rated_peak():
    j, w = well_conditioned(3, 4), RNG.normal(size=3)
    s = np.array([1.0, 2.0, 0.5, 1.5])
    d = distribute(j, w, weights=s)
    assert d.objective == pytest.approx(lp_minmax(j, w, weights=s), rel=1e-9)
    assert d.objective == pytest.approx(np.max(np.abs(d.tau) / s))
    assert d.is_optimal()


def test_nonredundant_drops_the_last_or_the_named_actuators():
    j, w = well_conditioned(3, 5), RNG.normal(size=3)
    d = distribute(j, w, "nonredundant")
    assert np.all(d.tau[3:] == 0) and d.residual < 1e-12
    names = ["a", "b", "c", "d", "e"]
    d = distribute(j, w, "nonredundant", drop=["a", "c"], actuated=names)
    assert d.tau[0] == 0 and d.tau[2] == 0 and d.residual < 1e-12
    np.testing.assert_allclose(d.tau, distribute(j, w, "nonredundant", drop=[0, 2]).tau)
    assert d.actuated == tuple(names)


def test_nullspace_is_the_paper_algorithm_and_reaches_the_minmax_value():
    for _ in range(30):
        m = int(RNG.integers(2, 6))
        j, w = well_conditioned(m, m + 1), RNG.normal(size=m)
        d = distribute(j, w, "nullspace")
        assert d.max_abs == pytest.approx(distribute(j, w).max_abs, rel=1e-9)
        assert d.residual < 1e-10 and d.lower_bound is None and d.unique is None


def test_nullspace_needs_r_equal_one():
    with pytest.raises(InputError, match=r"r = 2"):
        distribute(well_conditioned(3, 5), RNG.normal(size=3), "nullspace")


# ------------------------------------------------------------------ the paper's limitation
SINGULAR_SQUARE = np.array([[1.0, 0.0, 1.0, 0.2], [0.0, 1.0, 1.0, -0.5], [0.0, 0.0, 0.0, 1.0]])


def test_singular_square_submatrix_breaks_the_paper_methods_not_minmax():
    j, w = SINGULAR_SQUARE, np.array([1.0, -2.0, 0.5])
    assert np.linalg.matrix_rank(j) == 3 and np.linalg.matrix_rank(j[:, :3]) == 2
    for method in ("nonredundant", "nullspace"):
        with pytest.raises(SingularityError) as exc:
            distribute(j, w, method)
        assert exc.value.kind == "square" and exc.value.index is None
        assert "square sub-matrix" in str(exc.value) and "minmax" in str(exc.value)
        assert exc.value.sigma_min < 1e-12
    d = distribute(j, w)
    assert d.max_abs == pytest.approx(lp_minmax(j, w), rel=1e-9) and d.residual < 1e-12
    # another drop avoids the singular sub-matrix; nullspace then agrees with minmax
    assert distribute(j, w, "nullspace", drop=2).max_abs == pytest.approx(d.max_abs, rel=1e-9)


def test_singular_square_submatrix_in_a_batch_names_the_sample():
    js = np.stack([well_conditioned(3, 4) for _ in range(5)])
    js[3] = SINGULAR_SQUARE
    w = np.array([1.0, -2.0, 0.5])
    for method in ("nonredundant", "nullspace"):
        with pytest.raises(SingularityError, match="at sample 3") as exc:
            distribute(js, w, method)
        assert exc.value.index == 3 and exc.value.kind == "square"
    d = distribute(js, w)
    assert d.max_abs[3] == pytest.approx(lp_minmax(SINGULAR_SQUARE, w), rel=1e-9)


# ------------------------------------------------------------------------- input validation
@pytest.mark.parametrize(
    "j, w, match",
    [
        (np.ones(3), np.ones(3), r"j must have shape \(m, n\) or \(N, m, n\)"),
        (np.ones((2, 2, 3, 4)), np.ones(3), "j must have shape"),
        (np.ones((3, 4)), np.ones(2), r"w must have shape \(3,\) or \(N, 3\)"),
        (np.ones((5, 3, 4)), np.ones((4, 3)), "N=5 configurations but w has 4 rows"),
        (np.ones((4, 3)), np.ones(4), r"redundancy r = n - m = -1 < 0"),
        (np.ones((0, 4)), np.ones(0), "at least one row"),
        ([[1, 2], [3, "x"]], [1, 2], "numeric"),
    ],
)
def test_bad_shapes(j, w, match):
    with pytest.raises(ShapeError, match=match):
        distribute(j, w)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_values_are_named(bad):
    j, w = well_conditioned(3, 4), np.ones(3)
    jb = j.copy()
    jb[1, 2] = bad
    with pytest.raises(ShapeError, match=r"j\[1, 2\] is (nan|inf|-inf)"):
        distribute(jb, w)
    wb = w.copy()
    wb[2] = bad
    with pytest.raises(ShapeError, match=r"w\[2\] is"):
        distribute(j, wb)
    js = np.stack([j, j])
    js[1, 0, 3] = bad
    with pytest.raises(ShapeError, match=r"j\[1, 0, 3\]"):
        distribute(js, w)
    with pytest.raises(ShapeError, match=r"lower holds NaN at actuator 0 \(\+-inf are allowed\)"):
        distribute(j, w, lower=[np.nan, 0, 0, 0])
    with pytest.raises(ShapeError, match=r"upper holds NaN at actuator 2 \(\+-inf are allowed\)"):
        distribute(j, w, upper=[1, 1, np.nan, 1])


@pytest.mark.filterwarnings("error")  # no ComplexWarning either
def test_complex_input_is_rejected_naming_the_array():
    j, w = np.array([[1.0, 2.0, 3.0], [0.0, 1.0, 1.0]]), np.array([1.0, 2.0])
    for kw, name in (
        ({"j": j + 1j}, "j"),
        ({"j": (j + 0j).tolist()}, "j"),
        ({"w": w + 0j}, "w"),
        ({"weights": [1.0, 1j, 1.0]}, "weights"),
        ({"lower": np.zeros(3, complex) - 5}, "lower"),
    ):
        args = {"j": j, "w": w, **kw}
        with pytest.raises(ShapeError, match=rf"^{name}: {name} is complex .*must be real$") as e:
            distribute(args.pop("j"), args.pop("w"), **args)
        assert e.value.key == name


def test_bounds_and_weights_are_checked_per_actuator():
    j, w = well_conditioned(3, 4), np.ones(3)
    names = ["hip", "knee", "elbow", "wrist"]
    with pytest.raises(
        InputError, match=r"lower bound 2 > upper bound 1 for actuator 2 \('elbow'\)"
    ):
        distribute(j, w, lower=[0, 0, 2, 0], upper=1, actuated=names)
    with pytest.raises(InputError, match=r"actuator 1\b"):
        distribute(j, w, lower=[0, 3, 0, 0], upper=[1, 2, 1, 1])
    with pytest.raises(InputError, match=r"weights must be positive: actuator 3 \('wrist'\) has 0"):
        distribute(j, w, weights=[1, 1, 1, 0], actuated=names)
    with pytest.raises(ShapeError, match=r"weights must be a scalar or have shape \(4,\)"):
        distribute(j, w, weights=[1, 1, 1])
    with pytest.raises(ShapeError, match=r"upper must be a scalar or have shape \(4,\)"):
        distribute(j, w, upper=[1, 1])
    with pytest.raises(InputError, match="lower bound of actuator 0 is \\+inf"):
        distribute(j, w, lower=[np.inf, 0, 0, 0])


def test_drop_and_actuated_are_checked():
    j, w = well_conditioned(3, 5), np.ones(3)
    names = ["a", "b", "c", "d", "e"]
    with pytest.raises(NameNotFound) as exc:
        distribute(j, w, "nonredundant", drop=["a", "zz"], actuated=names)
    assert exc.value.kind == "actuator" and exc.value.valid == names and "'zz'" in str(exc.value)
    with pytest.raises(InputError, match="exactly r = n - m = 2"):
        distribute(j, w, "nonredundant", drop=[1])
    with pytest.raises(InputError, match="no `actuated` names"):
        distribute(j, w, "nonredundant", drop=["a", "b"])
    with pytest.raises(InputError, match="twice"):
        distribute(j, w, "nonredundant", drop=[1, 1])
    with pytest.raises(InputError, match="out of range"):
        distribute(j, w, "nonredundant", drop=[1, 7])
    with pytest.raises(InputError, match="drop is used only by methods"):
        distribute(j, w, "minmax", drop=[3, 4])
    with pytest.raises(ShapeError, match="actuated has 4 names but j has n=5"):
        distribute(j, w, actuated=names[:4])
    with pytest.raises(InputError, match="unique"):
        distribute(j, w, actuated=["a", "a", "b", "c", "d"])
    with pytest.raises(InputError, match="tol"):
        distribute(j, w, tol=0.0)


def test_rank_deficient_j_is_an_actuation_singularity():
    j = np.array([[1.0, 2.0, 3.0, 4.0], [2.0, 4.0, 6.0, 8.0], [0.0, 1.0, 0.0, 1.0]])
    for method in METHODS:
        with pytest.raises(SingularityError) as exc:
            distribute(j, [1.0, 2.0, 0.0], method)
        assert exc.value.kind == "actuation" and exc.value.index is None
        assert "rank-deficient" in str(exc.value)
    js = np.stack([well_conditioned(3, 4), well_conditioned(3, 4), j, j])
    for method in ("minmax", "minnorm", "nonredundant"):
        with pytest.raises(SingularityError, match="at sample 2") as exc:
            distribute(js, [1.0, 2.0, 0.0], method)
        assert exc.value.index == 2 and exc.value.sigma_min < 1e-12


@pytest.mark.parametrize("shape", [(2, 3), (3, 4), (1, 3), (1, 1), (2, 2), (4, 5), (2, 5), (6, 8)])
@pytest.mark.parametrize("as_list", [False, True])
def test_all_zero_j_is_an_actuation_singularity(shape, as_list):
    """smin = smax = 0 passes ``smin >= 1e-12 smax``: every rank test must still catch it."""
    m, n = shape
    j, w = np.zeros(shape), np.arange(1.0, m + 1)
    if as_list:
        j, w = j.tolist(), w.tolist()
    for method in METHODS:
        if method == "nullspace" and n != m + 1:
            continue
        with pytest.raises(SingularityError, match="all zero") as exc:
            distribute(j, w, method)
        assert exc.value.kind == "actuation" and exc.value.index is None
    good = well_conditioned(m, n, rng=np.random.default_rng(0))  # RNG draws stay as they were
    js = np.stack([good, np.zeros(shape), good])
    for method in ("minmax", "minnorm", "weighted", "nonredundant"):
        with pytest.raises(SingularityError, match="at sample 1") as exc:
            distribute(js, np.arange(1.0, m + 1), method)
        assert exc.value.kind == "actuation" and exc.value.index == 1


@pytest.mark.parametrize("shape", [(3, 4), (2, 3), (6, 8), (4, 7)])
def test_rank_threshold_is_the_exact_one(shape):
    """cond 1e10 is solved, cond 1e13 is singular, batched (cheap screen) or not."""
    m, n = shape
    rng = np.random.default_rng(7)

    def with_cond(c):
        u = np.linalg.qr(rng.normal(size=(m, m)))[0]
        v = np.linalg.qr(rng.normal(size=(n, n)))[0]
        return u @ np.diag(np.geomspace(1, 1 / c, m)) @ v[:m]

    w = rng.normal(size=m)
    for c, ok in ((1e10, True), (1e13, False)):
        js = np.stack([with_cond(10), with_cond(c), with_cond(10)])
        for jj in (js, js[1]):
            if ok:
                d = distribute(jj, w)
                assert np.all(np.asarray(d.residual) < 1e-5)
            else:
                with pytest.raises(SingularityError) as exc:
                    distribute(jj, w)
                assert exc.value.kind == "actuation"
                assert exc.value.index == (1 if jj.ndim == 3 else None)


def test_all_errors_are_pkm_errors_and_never_assertions():
    with pytest.raises(PkmError):
        distribute(np.ones((3, 4)), np.ones(3))  # rank 1
    with pytest.raises(PkmError):
        distribute(np.eye(3, 4), np.ones(3), lower=1, upper=0)


# ----------------------------------------------------------------------------------- bounds
def test_asymmetric_bounds_match_linprog_and_are_respected():
    for _ in range(25):
        m = int(RNG.integers(2, 5))
        n = m + int(RNG.integers(1, 4))
        j, w = well_conditioned(m, n), RNG.normal(size=m)
        free = distribute(j, w)
        lo = -np.abs(free.tau) * RNG.uniform(0.3, 1.2, n) - 0.05
        hi = np.abs(free.tau) * RNG.uniform(0.6, 1.5, n) + 0.05
        best = lp_minmax(j, w, lo, hi)
        d = distribute(j, w, lower=lo, upper=hi)
        if best is None:
            assert not d.feasible and d.violation > 0
            continue
        assert d.feasible and d.violation == 0
        assert d.max_abs == pytest.approx(best, rel=1e-9)
        assert np.all(d.tau >= lo) and np.all(d.tau <= hi)
        assert d.lower_bound == pytest.approx(best, rel=1e-9) and d.residual < 1e-10


def test_one_sided_and_scalar_bounds():
    j, w = well_conditioned(3, 4), np.array([1.0, -1.0, 0.5])
    d = distribute(j, w, lower=[-np.inf, 0.0, -np.inf, -np.inf])
    assert d.tau[1] >= 0 and d.max_abs == pytest.approx(
        lp_minmax(j, w, lower=[-np.inf, 0, -np.inf, -np.inf]), rel=1e-9
    )
    d = distribute(j, w, lower=-0.4, upper=np.inf)
    assert np.all(d.tau >= -0.4) or not d.feasible


def test_infeasible_bounds_give_the_smallest_violation_inside_the_bounds():
    j = np.array([[1.0, 1.0, 1.0, 0.0], [0.0, 1.0, -1.0, 1.0], [1.0, 0.0, 0.5, 2.0]])
    w = np.array([10.0, 1.0, 2.0])
    lo, hi = -np.ones(4), np.array([1.0, 2.0, 1.5, 1.0])
    d = distribute(j, w, lower=lo, upper=hi, actuated=list("abcd"))
    assert not d.feasible
    assert d.violation == pytest.approx(lp_min_violation(j, w, lo, hi), rel=1e-9)
    assert np.all(d.tau >= lo) and np.all(d.tau <= hi)  # never outside the bounds
    assert d.residual > 0 and np.isnan(d.lower_bound) and not d.is_optimal()
    with pytest.raises(InfeasibleError, match="smallest achievable violation") as exc:
        distribute(j, w, lower=lo, upper=hi, raise_infeasible=True)
    assert exc.value.violation == pytest.approx(d.violation)
    # batched: only the infeasible sample is flagged, and raise names it
    js = np.stack([j, j])
    ws = np.stack([np.array([1.0, 0.2, 0.5]), w])
    db = distribute(js, ws, lower=lo, upper=hi)
    assert db.feasible.tolist() == [True, False]
    with pytest.raises(InfeasibleError, match="at sample 1"):
        distribute(js, ws, lower=lo, upper=hi, raise_infeasible=True)


def test_methods_that_ignore_bounds_report_them():
    j, w = well_conditioned(3, 4), np.array([3.0, -2.0, 1.0])
    cap = 0.5 * distribute(j, w, "nonredundant").max_abs
    d = distribute(j, w, "nonredundant", lower=-cap, upper=cap)
    assert not d.feasible and d.violation > 0 and d.residual < 1e-12
    assert d.bounds_enforced is False and "does not enforce" in d.summary()
    with pytest.raises(InfeasibleError, match="does not enforce bounds, 'minmax'"):
        distribute(j, w, "nonredundant", lower=-cap, upper=cap, raise_infeasible=True)


def test_square_j_has_one_solution():
    j, w = well_conditioned(3, 3), RNG.normal(size=3)
    d = distribute(j, w)
    np.testing.assert_allclose(d.tau, np.linalg.solve(j, w), atol=1e-12)
    assert d.unique and d.is_optimal()
    cap = 0.5 * d.max_abs
    d = distribute(j, w, lower=-cap, upper=cap)
    assert not d.feasible and np.all(np.abs(d.tau) <= cap)


# --------------------------------------------------------------------------- tie-break, unique
def solve(j, w, batched, **kw):
    """distribute on one configuration, directly or as a batch of one."""
    if batched:
        return distribute(np.asarray(j)[None], np.asarray(w)[None], **kw)[0]
    return distribute(j, w, **kw)


@pytest.mark.parametrize("batched", [False, True])
def test_identical_columns_give_the_symmetric_min_norm_optimum(batched):
    """Symmetric legs: two identical columns. The optimal set is a segment."""
    seen = set()
    for _ in range(40):
        c, rest = RNG.normal(size=3), RNG.normal(size=(3, 2))
        j = np.column_stack([c, c, rest])
        if np.linalg.matrix_rank(j) < 3:
            continue
        w = RNG.normal(size=3)
        d = solve(j, w, batched)
        seen.add(d.unique)
        t = lp_minmax(j, w)
        assert d.max_abs == pytest.approx(t, rel=1e-9)
        assert d.tau[0] == pytest.approx(d.tau[1], abs=1e-9 * t)  # symmetric split
        x = qp_min_norm_on_face(j, w, t)
        np.testing.assert_allclose(d.tau, x, atol=1e-6 * max(1, t))
        # a segment exactly when the shared legs are below the peak
        assert d.unique == bool(abs(d.tau[0]) >= t * (1 - 1e-6))
    assert seen == {True, False}  # both cases were exercised


@pytest.mark.parametrize("batched", [False, True])
def test_segment_optimum_reports_non_unique_and_min_norm(batched):
    # actuator 2 cannot be relieved (its column is outside the null space) and dominates
    j = np.array([[1.0, 1.0, 0.0, 0.3], [0.0, 1.0, 0.0, -1.0], [0.0, 0.0, 1.0, 0.0]])
    w = np.array([0.3, 0.1, 5.0])
    d = solve(j, w, batched)
    assert d.max_abs == pytest.approx(5.0) and not d.unique
    np.testing.assert_allclose(d.tau, qp_min_norm_on_face(j, w, 5.0), atol=1e-6)
    np.testing.assert_allclose(
        d.tau[[0, 1, 3]], np.linalg.pinv(j) @ w @ np.eye(4)[:, [0, 1, 3]], atol=1e-9
    )
    assert solve(well_conditioned(3, 4), w, batched).unique
    # the same with a fifth actuator (r = 2, general path) and with m = 4 (Householder path)
    j5 = np.column_stack([j, [0.2, 0.7, 0.0]])
    d5 = solve(j5, w, batched)
    assert d5.max_abs == pytest.approx(5.0) and not d5.unique
    j4 = np.block([[j, np.zeros((3, 1))], [np.zeros((1, 4)), np.ones((1, 1))]])
    d4 = solve(j4, np.r_[w, 1.0], batched)
    assert d4.max_abs == pytest.approx(5.0) and not d4.unique


@pytest.mark.parametrize("batched", [False, True])
def test_degenerate_r2_uses_the_exact_face_solver(batched):
    c = RNG.normal(size=3)
    j = np.column_stack([c, c, RNG.normal(size=(3, 3))])
    w = RNG.normal(size=3)
    d = solve(j, w, batched)
    t = lp_minmax(j, w)
    assert d.max_abs == pytest.approx(t, rel=1e-9) and d.is_optimal()
    np.testing.assert_allclose(d.tau, qp_min_norm_on_face(j, w, t), atol=1e-6 * max(1, t))


# -------------------------------------------------------------------------------- batching
@pytest.mark.parametrize("m, n", [(2, 3), (3, 4), (4, 5), (3, 5), (6, 8), (3, 6), (4, 8)])
def test_batched_equals_per_configuration(m, n):
    N = 12
    js = np.stack([well_conditioned(m, n) for _ in range(N)])
    ws = RNG.normal(size=(N, m))
    s = RNG.uniform(0.5, 2.0, n)
    # smooth is a path method: its cap is the whole batch's min-max peak, by design
    methods = [k for k in METHODS if (k != "nullspace" or n == m + 1) and k != "smooth"]
    for method in methods:
        for kw in ({}, {"weights": s}) if "weights" in METHODS[method].parameters else ({},):
            db = distribute(js, ws, method, **kw)
            assert db.tau.shape == (N, n) and len(db) == N
            for k in range(N):
                d1 = distribute(js[k], ws[k], method, **kw)
                np.testing.assert_allclose(db.tau[k], d1.tau, rtol=1e-10, atol=1e-11)
                assert db[k].max_abs == pytest.approx(d1.max_abs, rel=1e-10)
                if method == "minmax":
                    assert db.unique[k] == d1.unique
                    assert db.lower_bound[k] == pytest.approx(d1.lower_bound, rel=1e-10)


def test_batched_with_bounds_equals_per_configuration():
    N, m, n = 10, 3, 5
    js = np.stack([well_conditioned(m, n) for _ in range(N)])
    ws = RNG.normal(size=(N, m))
    lo, hi = -RNG.uniform(0.2, 1.0, n), RNG.uniform(0.2, 1.0, n)
    db = distribute(js, ws, lower=lo, upper=hi)
    for k in range(N):
        d1 = distribute(js[k], ws[k], lower=lo, upper=hi)
        np.testing.assert_allclose(db.tau[k], d1.tau, atol=1e-10)
        assert db.feasible[k] == d1.feasible


def test_broadcasting_and_empty_batches():
    j, w = well_conditioned(3, 4), RNG.normal(size=3)
    ws = RNG.normal(size=(4, 3))
    d = distribute(j, ws)
    assert d.tau.shape == (4, 4)
    np.testing.assert_allclose(d.tau[2], distribute(j, ws[2]).tau, atol=1e-12)
    d = distribute(np.stack([j, 2 * j]), w)
    np.testing.assert_allclose(d.tau[1], 0.5 * d.tau[0], atol=1e-12)
    for method in METHODS:
        e = distribute(np.zeros((0, 3, 4)), w, method)
        assert e.tau.shape == (0, 4) and np.shape(e.max_abs) == (0,)


@pytest.mark.parametrize("m, n", [(3, 4), (5, 6), (4, 6), (3, 6), (6, 12)])
@pytest.mark.parametrize("layout", ["C", "F", "transposed"])
def test_inputs_are_never_modified(m, n, layout):
    """Factorisations work in place on copies, whatever the memory layout of j and w."""
    base = np.stack([well_conditioned(m, n) for _ in range(3)])
    ws = RNG.normal(size=(3, m))
    if layout == "F":
        js, ws = np.asfortranarray(base), np.asfortranarray(ws)
    elif layout == "transposed":
        js, ws = np.ascontiguousarray(base.transpose(2, 1, 0)).transpose(2, 1, 0), ws.T.copy().T
    else:
        js = base.copy()
    lo, hi = -np.full(n, 2.0), np.full(n, 1.5)
    for method in [k for k in METHODS if k != "nullspace" or n == m + 1]:
        for kw in ({}, {"lower": lo, "upper": hi}):
            for jj, ww in ((js, ws), (js[0], ws[0]), (js[:1], ws[:1])):
                before = (jj.copy(), ww.copy())
                distribute(jj, ww, method, **kw)
                np.testing.assert_array_equal(jj, before[0])
                np.testing.assert_array_equal(ww, before[1])
    np.testing.assert_array_equal(lo, -2.0)


def test_zero_wrench_gives_zero_torques():
    j = well_conditioned(3, 4)
    d = distribute(j, np.zeros(3))
    assert np.all(d.tau == 0) and d.lower_bound == 0 and d.unique and d.is_optimal()


@pytest.mark.parametrize("m, n", [(2, 3), (3, 4), (5, 6), (4, 6), (6, 8), (3, 6), (4, 8)])
def test_fast_paths_are_certified_without_the_general_solver(monkeypatch, m, n):
    """Generic inputs never need a fallback: each closed form (r <= 2) is exact on its own,
    and the engine (r >= 3) never needs HiGHS (either would otherwise hide a broken route)."""

    def forbidden(*args, **kwargs):
        raise AssertionError("a fallback solver was called")

    monkeypatch.setattr(_engine, "linprog_solve", forbidden)
    if n - m <= 2:
        monkeypatch.setattr(_engine, "minmax", forbidden)
    N = 40
    js = np.stack([well_conditioned(m, n) for _ in range(N)])
    ws = RNG.normal(size=(N, m))
    s = RNG.uniform(0.5, 2.0, n)
    for kw in ({}, {"weights": s}, {"lower": -100.0, "upper": 100.0}):
        d = distribute(js, ws, **kw)
        assert d.is_optimal(1e-9).all() and d.unique.all()
        d1 = distribute(js[0], ws[0], **kw)
        assert d1.is_optimal(1e-9) and d1.unique
    if n == m + 1:  # r = 1: binding and infeasible bounds are closed form too
        free = distribute(js, ws)
        cap = 0.9 * free.max_abs.min()
        d = distribute(js, ws, lower=-cap, upper=2 * cap)
        ok = d.feasible
        assert ok.any() and d.is_optimal(1e-9)[ok].all()
        assert np.all(d.tau >= -cap) and np.all(d.tau <= 2 * cap)
        for k in np.flatnonzero(ok)[:5]:
            assert d.max_abs[k] == pytest.approx(
                lp_minmax(js[k], ws[k], np.full(n, -cap), np.full(n, 2 * cap)), rel=1e-9
            )


def test_general_solver_agrees_with_the_closed_forms():
    """The exact engine (DAQP per configuration) and the vectorised closed forms agree."""
    for _ in range(10):
        m = int(RNG.integers(2, 5))
        n = m + int(RNG.integers(1, 3))
        j, w = well_conditioned(m, n), RNG.normal(size=m)
        s = RNG.uniform(0.5, 2, n)
        d = distribute(j, w, weights=s)
        inf = np.full(n, np.inf)
        o = _engine.minmax(j[None], w[None], s, -inf, inf, 1e-9)
        np.testing.assert_allclose(o.tau[0], d.tau, atol=1e-8 * max(1, d.max_abs))
        assert o.lower_bound[0] == pytest.approx(d.lower_bound, rel=1e-9)
        assert o.unique[0] == d.unique and o.checked[0]


# ---------------------------------------------------------------------------- result helpers
def test_distribution_helpers():
    js = np.stack([well_conditioned(3, 4) for _ in range(3)])
    d = distribute(js, RNG.normal(size=3), actuated=["a", "b", "c", "d"])
    assert d.batched and len(d) == 3 and d.is_optimal().tolist() == [True] * 3
    one = d[1]
    assert not one.batched and isinstance(one.max_abs, float) and isinstance(one.unique, bool)
    assert one.actuated == ("a", "b", "c", "d")
    json.dumps(d.to_dict())
    json.dumps(one.to_dict())
    assert "minmax" in repr(d) and "N=3" in repr(d)
    assert "lower_bound" in repr(one)
    assert "a " in one.summary() and "3 configurations" in d.summary()
    with pytest.raises(TypeError):
        len(one)
    assert distribute(js[0], np.ones(3), "minnorm").is_optimal() is False


def test_distribution_package_imports_only_numpy_scipy_and_errors():
    code = textwrap.dedent(
        """
        import sys
        import pkmtorque
        before = set(sys.modules)
        import pkmtorque.distribution
        new = set(sys.modules) - before
        bad = [m for m in new if m.startswith("pkmtorque")
               and not (m.startswith("pkmtorque.distribution") or m == "pkmtorque.errors")]
        bad += [m for m in new if m.split(".")[0] in ("pinocchio", "pin", "meshcat")]
        print(",".join(sorted(bad)))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


# ------------------------------------------------------------------------- extreme magnitudes
@pytest.mark.parametrize("shape", [(2, 3), (3, 4), (2, 4), (1, 3), (4, 5), (3, 6), (2, 2), (1, 1)])
@pytest.mark.parametrize("scale", [1e-155, 1e-110, 1e-100, 1e55, 1e80, 1e100, 1e150, 1e155])
def test_extreme_scales_of_j_give_the_scaled_answer(shape, scale):
    """Minors of m entries overflow or underflow beyond ~1e±100: the data are scaled by powers
    of two first, so tau(j * e, w) = tau(j, w) / e, never a NaN reported feasible."""
    m, n = shape
    rng = np.random.default_rng(11)
    j, w = well_conditioned(m, n, rng=rng), rng.normal(size=m)
    s = rng.uniform(0.5, 2.0, n)
    for kw in ({}, {"weights": s}):
        ref = distribute(j, w, **kw)
        for jj in (j * scale, np.stack([j * scale, j])):
            d = distribute(jj, w, **kw)
            tau = d.tau if jj.ndim == 2 else d.tau[0]
            assert np.all(np.isfinite(tau))
            np.testing.assert_allclose(tau * scale, ref.tau, rtol=1e-9, atol=1e-12)
            assert np.all(d.feasible) and np.all(d.is_optimal(1e-9))
    # bounds scale with tau
    cap = 0.9 * ref.max_abs / scale
    d = distribute(j * scale, w, lower=-cap, upper=cap)
    dr = distribute(j, w, lower=-0.9 * ref.max_abs, upper=0.9 * ref.max_abs)
    assert d.feasible == dr.feasible
    assert np.all(np.abs(d.tau) <= cap)
    np.testing.assert_allclose(d.tau * scale, dr.tau, rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("scale", [1e-150, 1e-100, 1e100, 1e150])
@pytest.mark.parametrize("shape", [(2, 3), (3, 4), (2, 4), (5, 6)])
def test_extreme_scales_of_w_and_weights(shape, scale):
    m, n = shape
    rng = np.random.default_rng(12)
    j, w = well_conditioned(m, n, rng=rng), rng.normal(size=m)
    s = rng.uniform(0.5, 2.0, n)
    ref = distribute(j, w, weights=s)
    for jj in (j, np.stack([j, j])):
        d = distribute(jj, w * scale, weights=s)
        np.testing.assert_allclose(np.atleast_2d(d.tau)[0] / scale, ref.tau, rtol=1e-9)
        assert np.all(d.is_optimal(1e-9))
        d = distribute(jj, w, weights=s * scale)  # the minimiser does not depend on it
        np.testing.assert_allclose(np.atleast_2d(d.tau)[0], ref.tau, rtol=1e-9)
        assert np.all(d.is_optimal(1e-9))


def test_weights_beyond_double_precision_are_an_input_error():
    j, w = np.array([[1.0, 2.0, 3.0], [0.0, 1.0, 1.0]]), np.array([1.0, 2.0])
    for s in ([1e160, 1e-160, 1.0], [1.0, 1.0, 1e-13]):
        for method in ("minmax", "weighted"):
            with pytest.raises(InputError, match="weights span too wide a range"):
                distribute(j, w, method, weights=s)
    d = distribute(j, w, weights=[1e6, 1e-6, 1.0])  # 1e12 is accepted, and exact here
    assert d.objective == pytest.approx(lp_minmax(j, w, weights=[1e6, 1e-6, 1.0]), rel=1e-8)
