"""Bounds for every method (issue 10, item 3; issue 15).

``minnorm`` and ``weighted`` solve the box-constrained least-(weighted-)norm problem: checked
against HiGHS's / cvxopt's QP (``lp_oracle.qp_box_norm``), feasible exactly where an LP oracle
finds a solution, the least violation otherwise. The methods with one solution per
configuration (``nonredundant``, ``nullspace``) cannot honour bounds: they return that solution
and say plainly that it breaks them (``bounds_enforced`` False, the message names the methods
that do), never "no torques hold this wrench".
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import pkmtorque as pk
from lp_oracle import lp_min_violation, qp_box_norm
from pkmtorque.cli import main
from pkmtorque.distribution import METHODS, distribute
from pkmtorque.errors import InfeasibleError

SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=list(HealthCheck))


@st.composite
def boxed(draw):
    m = draw(st.integers(1, 6))
    r = draw(st.integers(0, 5))
    n = m + r
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    j = rng.normal(size=(m, n))
    assume(np.linalg.cond(j) < 1e4)
    w = rng.normal(size=m) * 10.0 ** rng.uniform(-3, 3)
    scale = np.abs(np.linalg.pinv(j) @ w).max()
    lo = -rng.uniform(0.1, 1.5, n) * scale
    hi = rng.uniform(0.1, 1.5, n) * scale
    lo[rng.random(n) < 0.2] = -np.inf
    s = rng.uniform(0.2, 5.0, n) if draw(st.booleans()) else None
    return j, w, lo, hi, s


@SETTINGS
@given(boxed(), st.sampled_from(["minnorm", "weighted"]))
def test_least_norm_with_bounds_is_the_box_qp_optimum(prob, method):
    j, w, lo, hi, s = prob
    kw = {"weights": s} if method == "weighted" else {}
    d = distribute(j, w, method, lower=lo, upper=hi, **kw)
    c = s if (method == "weighted" and s is not None) else None
    v = lp_min_violation(j, w, lo, hi)
    peak = max(np.abs(d.tau).max(), 1e-300)
    assert d.bounds_enforced is True
    if v > 1e-7 * peak:
        assert not d.feasible and d.violation == pytest.approx(v, rel=1e-6, abs=1e-12 * peak)
        assert np.all(d.tau >= lo) and np.all(d.tau <= hi)
        return
    if v > 1e-11 * peak:
        return  # borderline
    assert d.feasible
    assert np.all(d.tau >= lo) and np.all(d.tau <= hi)
    assert d.residual <= 1e-12 * (np.abs(j) @ np.abs(d.tau) + np.abs(w)).max()
    x = qp_box_norm(j, w, lo, hi, c)
    assume(x is not None)
    cc = np.ones(j.shape[1]) if c is None else c
    obj, ref = np.sum((d.tau / cc) ** 2), np.sum((x / cc) ** 2)
    assert obj <= ref * (1 + 1e-7) + 1e-24
    np.testing.assert_allclose(d.tau, x, rtol=0, atol=1e-5 * np.abs(x).max())


def test_least_norm_keeps_the_pseudo_inverse_where_the_bounds_do_not_bind():
    rng = np.random.default_rng(1)
    j, w = rng.normal(size=(3, 5)), rng.normal(size=3)
    free = np.linalg.pinv(j) @ w
    d = distribute(j, w, "minnorm", lower=-10 * np.abs(free).max(), upper=10 * np.abs(free).max())
    np.testing.assert_allclose(d.tau, free, atol=1e-14)
    assert d.feasible and d.bounds_enforced


def test_minnorm_holds_what_minmax_holds_inside_the_limits():
    """Issue 15: minnorm with limits said no torques hold the wrench where min-max did."""
    rng = np.random.default_rng(2)
    for _ in range(20):
        j, w = rng.normal(size=(3, 4)), rng.normal(size=3)
        mm = distribute(j, w)
        cap = 1.05 * mm.max_abs  # min-max fits, the pseudo-inverse does not (mostly)
        for method in ("minnorm", "weighted", "smooth"):
            d = distribute(j, w, method, lower=-cap, upper=cap)
            assert d.feasible and np.all(np.abs(d.tau) <= cap)


@pytest.mark.parametrize("method", ["nonredundant", "nullspace"])
def test_methods_with_one_solution_say_that_they_break_the_bounds(method):
    j = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])
    w = np.array([1.0, 2.0])
    free = distribute(j, w, method)
    cap = 0.5 * free.max_abs
    d = distribute(j, w, method, lower=-cap, upper=cap)
    assert d.bounds_enforced is False and METHODS[method].bounds is False
    np.testing.assert_allclose(d.tau, free.tau)  # its own solution, untouched
    assert not d.feasible and d.violation == pytest.approx(free.max_abs - cap)
    assert "does not enforce them" in d.summary()
    assert d.to_dict()["bounds_enforced"] is False
    with pytest.raises(InfeasibleError) as exc:
        distribute(j, w, method, lower=-cap, upper=cap, raise_infeasible=True)
    msg = str(exc.value)
    assert "does not enforce bounds" in msg and "'minmax'" in msg and "'minnorm'" in msg
    assert "no torque distribution satisfies" not in msg
    ok = distribute(j, w, method, lower=-2 * free.max_abs, upper=2 * free.max_abs)
    assert ok.feasible and ok.bounds_enforced is False


def test_every_method_reports_whether_it_enforced_the_bounds():
    j, w = np.array([[1.0, 0.5, 1.0], [0.0, 1.0, 1.0]]), np.array([1.0, 2.0])
    for name, rec in METHODS.items():
        assert distribute(j, w, name).bounds_enforced is None
        assert distribute(j, w, name, lower=-10.0, upper=10.0).bounds_enforced is rec.bounds


# --------------------------------------------------------------------------- the CLI face
def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_minnorm_with_limits_holds_a_load_minmax_holds(capsys):
    mech = pk.load("2rrr")
    j = mech.actuation_matrix(mech.q0)
    w = np.array([-1.0, -1.0, 0.0])
    mm, mn = distribute(j, w), distribute(j, w, "minnorm")
    assert mn.max_abs > mm.max_abs * 1.01  # the limits below bind for minnorm
    cap = f"{0.5 * (mm.max_abs + mn.max_abs):.6f}"
    for method in ("minmax", "minnorm", "weighted", "smooth"):
        code, out, err = _run(
            capsys, "distribute", "2rrr", "--wrench", "-1,-1,0", "--method", method,
            "--limits", cap, "--json",
        )  # fmt: skip
        assert code == 0, err
        data = json.loads(out)
        assert data["feasible"] is True and np.abs(data["tau"]).max() <= float(cap) * (1 + 1e-12)
        np.testing.assert_allclose(j @ data["tau"], w, atol=1e-12)


def test_cli_says_plainly_that_nonredundant_ignores_the_limits(capsys):
    mech = pk.load("2rrr")
    nr = distribute(mech.actuation_matrix(mech.q0), [-1.0, -1.0, 0.0], "nonredundant")
    cap = f"{0.5 * nr.max_abs:.6f}"
    code, out, err = _run(
        capsys, "distribute", "2rrr", "--wrench", "-1,-1,0", "--method", "nonredundant",
        "--limits", cap,
    )  # fmt: skip
    assert code == 1 and err.count("\n") == 1
    assert "nonredundant torques break the limits" in err and "ignores limits" in err
    # the hint is honest: it names a bounded method only where that one holds the wrench
    held = distribute(
        mech.actuation_matrix(mech.q0), [-1.0, -1.0, 0.0], lower=-float(cap), upper=float(cap)
    )
    assert ("--method minmax holds" in err) == bool(held.feasible)


def test_weighted_least_norm_from_a_stalled_qp_settles_its_multipliers():
    # weights spread 2.9e5 and a box 3.6e-6 wide: DAQP's scaled QP gave up, and the point on
    # the active set of its (empty) answer was feasible but 1.3 % above the optimum (tau_1
    # held at its lower bound with a multiplier of the wrong sign); the exact active set now
    # settles it from there (review case)
    j = np.array(
        [
            [0.6158633147275088, -0.008683186453810183, -0.21936379827633015, 1.4977988038188623,
             1.4862183254807748],
            [-0.29497435236038766, -1.3745001914494015, -1.3076910541397906, 1.9123872201915153,
             -0.4469564305839751],
            [-0.33089523115763514, -1.735006438765245, 0.32893595576471074, -0.263974779283355,
             1.5440977787699086],
        ]
    )  # fmt: skip
    w = np.array([108.54829716215453, 39.49439897646268, 38.08937668092247])
    lo = np.array([-1155.8095642260546, 1021.5774520725591, -6524.8550762162495, -np.inf,
                   1405.4490838812585])  # fmt: skip
    hi = np.array([np.inf, np.inf, 6524.8550762162495, np.inf, 1405.4490874484695])
    s = np.array([0.4918052999184927, 0.0010603108261612061, 0.0011940180599031164,
                  138.80034590292357, 304.17040155311616])  # fmt: skip
    best = qp_box_norm(j, w, lo, hi, s)
    for jj, ww in ((j, w), (j[None], w[None])):
        d = distribute(jj, ww, "weighted", lower=lo, upper=hi, weights=s)
        tau = np.reshape(d.tau, -1)
        assert np.all(d.feasible)
        assert ((tau / s) ** 2).sum() == pytest.approx(((best / s) ** 2).sum(), rel=1e-8)
        np.testing.assert_allclose(tau, best, rtol=0, atol=1e-6 * np.abs(best).max())
