"""The exact engine (DAQP per configuration, polished and certified) and the tie-break.

Oracles, each formulated independently of the engine: HiGHS through ``scipy.optimize.linprog``
on the tau-space LP (the optimum), HiGHS's QP solver through ``highspy`` in tau
(``lp_oracle.qp_min_norm``: the minimum 2-norm point of the optimal set), and per-coordinate
LPs over the optimal set (its width: a single point or not). Checked on the bundled Stewart
and dual-arm study paths and on random problems with r = 2..6 (hypothesis).
"""

from __future__ import annotations

import os

import numpy as np
import pytest
import scipy.optimize
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.optimize import linprog

import pkmtorque as pk
from lp_oracle import lp_minmax, qp_min_norm
from pkmtorque import studies
from pkmtorque.distribution import _engine, distribute
from pkmtorque.errors import SingularityError

EXAMPLES = int(os.environ.get("PKMTORQUE_EXAMPLES", "150"))
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
_TIGHT = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


def face_width(j, w, t, s=None, lo=None, hi=None, rel=1e-12):
    """max_i (max - min of tau_i over the optimal set widened by rel), by 2n LPs."""
    m, n = j.shape
    s = np.ones(n) if s is None else s
    cap = t * s * (1 + rel)
    lo = -cap if lo is None else np.maximum(lo, -cap)
    hi = cap if hi is None else np.minimum(hi, cap)
    width = 0.0
    for i in range(n):
        ends = []
        for sign in (1.0, -1.0):
            c = np.zeros(n)
            c[i] = sign
            r = linprog(c, A_eq=j, b_eq=w, bounds=list(zip(lo, hi)), method="highs", options=_TIGHT)
            assert r.status == 0
            ends.append(sign * r.fun)
        width = max(width, ends[1] - ends[0])
    return width


def check_min_norm(j, w, d, s=None, lo=None, hi=None):
    """d.tau is the minimum-norm optimal point and ``unique`` is right (oracles above)."""
    t = float(d.lower_bound)
    for rel in (1e-12, 1e-11, 1e-10):  # HiGHS may call a set this thin empty: widen it
        x = qp_min_norm(j, w, t, s, lo, hi, rel=rel)
        if x is not None:
            break
    assert x is not None
    nx = np.linalg.norm(x)
    assert np.linalg.norm(d.tau) <= nx * (1 + 1e-7 + 1e4 * rel) + 1e-12 * t
    np.testing.assert_allclose(d.tau, x, rtol=0, atol=1e-5 * max(np.abs(x).max(), 1e-300))
    width = face_width(j, w, t, s, lo, hi) / max(t * (1 if s is None else s.max()), 1e-300)
    assert d.unique == (width < 1e-6), (d.unique, width)


# ------------------------------------------------------------------------ the bundled paths
@pytest.fixture(scope="module")
def study_paths():
    out = {}
    for name in ("stewart8", "dual_ur5"):
        mech = pk.load(name)
        spec = studies.study_spec(mech)
        path, _ = spec.build_path(mech)
        res = pk.track(mech, path.poses)
        w = np.broadcast_to(np.asarray(spec.wrench, float), (len(path.poses), len(spec.wrench)))
        out[name] = (np.asarray(res.j), np.ascontiguousarray(w))
    return out


@pytest.mark.parametrize("name", ["stewart8", "dual_ur5"])
def test_bundled_paths_need_no_scipy_and_are_certified(study_paths, monkeypatch, name):
    j, w = study_paths[name]

    def forbidden(*args, **kwargs):
        raise AssertionError("a per-configuration scipy call on a bundled path")

    monkeypatch.setattr(_engine, "linprog_solve", forbidden)
    monkeypatch.setattr(scipy.optimize, "linprog", forbidden)
    d = distribute(j, w)
    monkeypatch.undo()
    assert d.is_optimal(1e-9).all() and d.feasible.all()
    for k in range(0, len(j), 5):
        assert d.objective[k] == pytest.approx(lp_minmax(j[k], w[k]), rel=1e-9)


@pytest.mark.parametrize("name", ["stewart8", "dual_ur5"])
def test_bundled_paths_return_the_min_norm_point_and_say_whether_it_is_unique(study_paths, name):
    """The issue: on ~18 % of the stewart8 samples the torque was not the minimum-norm point
    of the optimal set although ``unique`` was True."""
    j, w = study_paths[name]
    d = distribute(j, w)
    for k in range(0, len(j), 4):
        check_min_norm(j[k], w[k], d[k])
    if name == "stewart8":  # symmetric legs: the optimal set is a segment everywhere
        assert not d.unique.any()
    else:
        assert 0 < d.unique.sum() < len(d)


# ----------------------------------------------------------------------- random problems
@st.composite
def faces(draw, bounded: bool):
    """r = 2..6, often degenerate (small integers, repeated columns): optimal faces."""
    m = draw(st.integers(2, 6))
    r = draw(st.integers(2, 6))
    n = m + r
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if draw(st.booleans()):
        j = rng.integers(-2, 3, size=(m, n)).astype(float)
        a, b = rng.choice(n, 2, replace=False)
        j[:, b] = j[:, a]
    else:
        j = rng.normal(size=(m, n))
    assume(np.linalg.matrix_rank(j) == m and np.linalg.cond(j) < 1e4)
    w = rng.normal(size=m)
    s = rng.uniform(0.5, 2.0, n) if draw(st.booleans()) else None
    lo = hi = None
    if bounded:
        t = distribute(j, w, weights=s).objective
        lo = -rng.uniform(0.3, 1.5, n) * t * (1 if s is None else s)
        hi = rng.uniform(0.3, 1.5, n) * t * (1 if s is None else s)
    return j, w, s, lo, hi


@SETTINGS
@given(faces(bounded=False))
def test_tie_break_and_uniqueness_on_random_faces(prob):
    j, w, s, lo, hi = prob
    d = distribute(j, w, weights=s)
    assert d.is_optimal(1e-9)
    check_min_norm(j, w, d, s)
    db = distribute(np.stack([j, j]), np.stack([w, w]), weights=s)
    np.testing.assert_allclose(db.tau[1], d.tau, rtol=0, atol=1e-9 * d.max_abs)


@settings(
    max_examples=max(1, EXAMPLES // 2), deadline=None, suppress_health_check=list(HealthCheck)
)
@given(faces(bounded=True))
def test_tie_break_and_uniqueness_with_binding_bounds(prob):
    j, w, s, lo, hi = prob
    d = distribute(j, w, weights=s, lower=lo, upper=hi)
    t = lp_minmax(j, w, lo, hi, s)
    if t is None:
        assert not d.feasible
        return
    assert d.feasible and d.is_optimal(1e-9)
    assert d.objective == pytest.approx(t, rel=1e-9)
    check_min_norm(j, w, d, s, lo, hi)


@SETTINGS
@given(st.integers(1, 6), st.integers(0, 6), st.integers(0, 2**32 - 1), st.booleans())
def test_dual_bound_is_a_lower_bound_for_any_multipliers(m, r, seed, bounded):
    """The certificate holds whatever y and mu are: it never rests on the solver."""
    n = m + r
    rng = np.random.default_rng(seed)
    j, w = rng.normal(size=(m, n)), rng.normal(size=m)
    s = rng.uniform(0.5, 2.0, n)
    lo = np.full(n, -np.inf)
    hi = np.full(n, np.inf)
    if bounded:
        lo, hi = -rng.uniform(0.5, 3, n), rng.uniform(0.5, 3, n)
    t = lp_minmax(j, w, lo, hi, s)
    assume(t is not None)
    y = rng.normal(size=(5, m))
    mu = rng.normal(size=(5, n)) if bounded else None
    lb = _engine.dual_bound_rows(
        np.broadcast_to(j, (5, m, n)), np.broadcast_to(w, (5, m)), y, mu, lo, hi, s
    )
    assert np.all(lb <= t * (1 + 1e-12))


# ------------------------------------------------------------------ fallback and polish
def test_daqp_failures_fall_back_to_highs_and_are_checked(monkeypatch):
    rng = np.random.default_rng(5)
    js, ws = rng.normal(size=(6, 6, 12)), rng.normal(size=(6, 6))
    ref = distribute(js, ws)
    real = _engine.daqp_loop

    def failing_lp(H, f, A, bu, bl, sense):
        X, L, F = real(H, f, A, bu, bl, sense)
        if H is None:
            F[::2] = -4  # "iteration limit" on every second configuration
        return X, L, F

    monkeypatch.setattr(_engine, "daqp_loop", failing_lp)
    d = distribute(js, ws)
    assert d.is_optimal(1e-9).all()
    np.testing.assert_allclose(d.objective, ref.objective, rtol=1e-9)


def test_a_wrong_solver_answer_is_caught(monkeypatch):
    """An 'optimal' answer whose point misses j tau = w is not believed."""
    rng = np.random.default_rng(6)
    js, ws = rng.normal(size=(4, 6, 9)), rng.normal(size=(4, 6))
    ref = distribute(js, ws)
    real = _engine.daqp_loop

    def lying(H, f, A, bu, bl, sense):
        X, L, F = real(H, f, A, bu, bl, sense)
        if H is None and A.shape[1] > 6:
            X[0] += 0.3  # claims optimal, is not even feasible
            L[0] = 0.0
        return X, L, F

    monkeypatch.setattr(_engine, "daqp_loop", lying)
    d = distribute(js, ws)
    assert d.is_optimal(1e-9).all() and d.feasible.all()
    np.testing.assert_allclose(d.tau, ref.tau, atol=1e-9 * ref.max_abs.max())


def test_answers_are_polished_to_rounding():
    """The working set solved again: objective and certificate agree to ~1e-15, not to the
    solver's tolerance."""
    rng = np.random.default_rng(8)
    js, ws = rng.normal(size=(50, 6, 12)), rng.normal(size=(50, 6))
    d = distribute(js, ws)
    assert np.all(np.abs(d.objective - d.lower_bound) <= 1e-13 * d.objective)
    assert np.all(d.residual <= 1e-14 * np.abs(js).max(axis=(1, 2)) * d.max_abs)


def test_symmetric_legs_give_a_segment_and_its_min_norm_point():
    j = np.array([[1.0, 1.0, 0.0, 1.0, 0.5], [0.0, 0.0, 1.0, 1.0, -1.0]])  # two equal columns
    w = np.array([2.0, 1.0])
    d = distribute(j, w)
    assert d.tau[0] == pytest.approx(d.tau[1], abs=1e-12)  # the symmetric split
    check_min_norm(j, w, d)


@pytest.mark.parametrize("shape", [(3, 5), (6, 8), (6, 12), (2, 6)])
@pytest.mark.parametrize("bounded", [False, True])
def test_single_lp_path_keeps_the_exact_rank_verdict(shape, bounded):
    """The lean single route screens the rank from its own factorisation: cond 1e10 is
    solved there or deferred, cond 1e13 is singular, as on the batched route."""
    m, n = shape
    rng = np.random.default_rng(9)

    def with_cond(c):
        u = np.linalg.qr(rng.normal(size=(m, m)))[0]
        v = np.linalg.qr(rng.normal(size=(n, n)))[0]
        return u @ np.diag(np.geomspace(1, 1 / c, m)) @ v[:m]

    w = rng.normal(size=m)

    def bounds(j):  # wide (not binding), on the bounded route all the same
        b = 10.0 * np.abs(np.linalg.pinv(j) @ w).max()
        return {"lower": np.full(n, -b), "upper": np.full(n, b)} if bounded else {}

    for c in (1.0, 1e4, 1e10):  # at 1e10 double precision leaves ~1e-6 of the optimum
        j = with_cond(c)
        d = distribute(j, w, **bounds(j))
        eps = 1e-5 if c > 1e8 else 1e-9
        assert d.feasible and d.is_optimal(eps)  # the certificate, from the data
        ref = lp_minmax(j, w)  # HiGHS itself may give up at cond 1e10
        assert ref is None or d.objective == pytest.approx(ref, rel=eps)
    j = with_cond(1e13)
    with pytest.raises(SingularityError) as exc:
        distribute(j, w, **bounds(j))
    assert exc.value.kind == "actuation"


def test_single_calls_in_threads_give_the_sequential_answers():
    """The lean single route refills per-thread LP arrays: threads switching every few
    microseconds mid-call get exactly the answers of one thread."""
    import sys
    import threading

    rng = np.random.default_rng(4)
    cases = []
    for k in range(120):
        m, n = ((6, 8), (3, 5), (6, 9))[k % 3]
        j, w = rng.normal(size=(m, n)), rng.normal(size=m)
        t = distribute(j, w).objective
        kw = {"lower": np.full(n, -1.3 * t), "upper": np.full(n, 0.9 * t)} if k % 2 else {}
        cases.append((j, w, kw))
    ref = [distribute(j, w, **kw) for j, w, kw in cases]
    got = [[None] * len(cases) for _ in range(4)]

    def run(slot):
        order = np.random.default_rng(slot).permutation(len(cases))
        for i in order:
            j, w, kw = cases[i]
            got[slot][i] = distribute(j, w, **kw)

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        threads = [threading.Thread(target=run, args=(k,)) for k in range(4)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
    finally:
        sys.setswitchinterval(interval)
    assert sum(d.feasible for d in ref) > len(ref) // 2  # the bounded half binds, mostly feasible
    for out in got:
        for a, b in zip(ref, out):
            assert np.array_equal(a.tau, b.tau) and a.feasible == b.feasible
            assert a.lower_bound == b.lower_bound or (a.lower_bound != a.lower_bound)


@pytest.mark.parametrize("shape", [(3, 5), (2, 4), (3, 6), (6, 8), (6, 12), (4, 7)])
def test_near_singular_j_is_solved_in_null_space_coordinates(shape, monkeypatch):
    """cond(j) = 1e10: DAQP cannot settle the LP with nearly dependent equality rows; the
    null-space formulation does (it used to come back 'infeasible' with tau = 0)."""
    m, n = shape
    rng = np.random.default_rng(21)
    js = []
    for _ in range(12):
        u = np.linalg.qr(rng.normal(size=(m, m)))[0]
        v = np.linalg.qr(rng.normal(size=(n, n)))[0]
        js.append(u @ np.diag(np.geomspace(1, 1e-10, m)) @ v[:m])
    js, ws = np.stack(js), rng.normal(size=(12, m))

    def forbidden(*args, **kwargs):
        raise AssertionError("HiGHS was needed")

    monkeypatch.setattr(_engine, "linprog_solve", forbidden)
    d = distribute(js, ws)
    assert d.feasible.all() and d.is_optimal(1e-5).all()
    assert np.all(d.residual <= 1e-9 * np.abs(js).max() * d.max_abs * n)


@pytest.mark.parametrize("bounded", [False, True])
@pytest.mark.parametrize("seed", range(6))
def test_moderately_ill_conditioned_j_gets_the_certified_optimum(seed, bounded):
    """cond(j) 1e5-1e7 with w = j tau0 (the review's cases): DAQP stopped 1-17 % above the
    optimum at points its tolerances took for optimal; uncertified answers are solved again
    (rescaled, in null-space coordinates, by HiGHS) until the certificate closes."""
    rng = np.random.default_rng(1000 + seed)
    worst = 0.0
    for _ in range(15):
        m, r = int(rng.integers(2, 6)), int(rng.integers(2, 4))
        n = m + r
        U, _ = np.linalg.qr(rng.normal(size=(m, m)))
        V, _ = np.linalg.qr(rng.normal(size=(n, n)))
        cond = 10 ** rng.uniform(5, 7)
        j = U @ np.diag(np.geomspace(1, 1 / cond, m)) @ V[:m]
        w = j @ rng.normal(size=n)
        lo = hi = None
        if bounded:
            t0 = lp_minmax(j, w)
            lo, hi = -rng.uniform(1.0, 2.0, n) * t0, rng.uniform(1.0, 2.0, n) * t0
        d = distribute(j, w, lower=lo, upper=hi)
        ref = lp_minmax(j, w, lo, hi)
        assert d.feasible and ref is not None
        worst = max(worst, d.objective / ref - 1)
        # certified to the precision cond(j) leaves (the dual bound loses about cond * eps)
        tol = max(1e-9, 1e-15 * cond)
        assert d.is_optimal(tol), (d.objective, d.lower_bound)
        # the batched route as well
        b = distribute(np.stack([j, j]), np.stack([w, w]), lower=lo, upper=hi)
        assert np.all(b.is_optimal(tol))
    assert worst <= 1e-7, worst
