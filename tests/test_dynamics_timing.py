"""pkmtorque.dynamics.timing: timed paths. Finite-difference weights against polynomials, the
loops closed to machine precision (the drift against an independent finite difference of the
loop Jacobian), the task twist and its acceleration against the analytic derivatives of the
path, convergence, periodicity, and the track(times=...) hook."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import pkmtorque as pk
from conftest import DATA
from pkmtorque import dynamics
from pkmtorque.dynamics import timing


@pytest.fixture(scope="module")
def mechs():
    names = ("2rrr", "stewart8", "delta4", "dual_ur5")
    out = {name: pk.load(name) for name in names}
    out["tilted"] = pk.load(DATA / "tilted_2rrr.yaml")  # a revolute loop
    return out


def _circle(mech, n, period, r=0.01):
    """A circle of radius r in the first two task coordinates about the seed pose, swept
    once in ``period`` [s]: poses, times, and the analytic task velocity and acceleration."""
    k = np.arange(n)
    th = 2 * np.pi * k / n
    om = 2 * np.pi / period
    pose = mech.pose(mech.q0)
    poses = np.tile(pose, (n, 1))
    poses[:, 0] += r * (np.cos(th) - 1)
    poses[:, 1] += r * np.sin(th)
    vel = np.zeros_like(poses)
    acc = np.zeros_like(poses)
    vel[:, 0], vel[:, 1] = -r * om * np.sin(th), r * om * np.cos(th)
    acc[:, 0], acc[:, 1] = -r * om**2 * np.cos(th), -r * om**2 * np.sin(th)
    return poses, k * period / n, vel, acc


def _fd_rate(mech, f, q, v, h=1e-6):
    """d/dt f(q) along q(t) = q (+) t v, by central differences."""
    return (f(pin.integrate(mech.model, q, h * v)) - f(pin.integrate(mech.model, q, -h * v))) / (
        2 * h
    )


def test_fd_weights_are_exact_for_polynomials():
    rng = np.random.default_rng(0)
    x = np.sort(rng.uniform(-1, 1, (5, 6)), axis=1)
    w = timing.fd_weights(x, 2)
    coef = rng.normal(size=6)  # degree 5 < 6 nodes
    f = np.polyval(coef, x)
    np.testing.assert_allclose((w[..., 0] * f).sum(1), np.polyval(coef, 0.0), atol=1e-9)
    np.testing.assert_allclose((w[..., 1] * f).sum(1), np.polyval(np.polyder(coef), 0.0), atol=1e-8)
    np.testing.assert_allclose(
        (w[..., 2] * f).sum(1), np.polyval(np.polyder(coef, 2), 0.0), atol=1e-7
    )


def test_time_grid_periodicity(mechs):
    mech = mechs["2rrr"]
    poses, t, _, _ = _circle(mech, 40, 2.0)
    q = pk.track(mech, poses).q
    g = dynamics.time_grid(mech, q, t)
    assert g.periodic and g.period == pytest.approx(2.0) and not g.repeated_end
    np.testing.assert_allclose(g.weights().sum(), 2.0)
    # the closing sample repeated: periodic, not counted twice
    q2, t2 = np.vstack([q, q[:1]]), np.append(t, 2.0)
    g2 = dynamics.time_grid(mech, q2, t2)
    assert g2.repeated_end and g2.period == pytest.approx(2.0) and g2.weights()[-1] == 0.0
    np.testing.assert_allclose(g2.weights().sum(), 2.0)
    # half a circle does not close; uneven times do not count as periodic
    assert not dynamics.time_grid(mech, q[:20], t[:20]).periodic
    t3 = t.copy()
    t3[5] += 1e-3
    assert not dynamics.time_grid(mech, q, t3).periodic
    np.testing.assert_allclose(dynamics.time_grid(mech, q, t3).weights().sum(), t3[-1] - t3[0])
    # explicit period: forced open (0) or periodic; too short is refused
    assert not dynamics.time_grid(mech, q, t, 0).periodic
    assert dynamics.time_grid(mech, q[:20], t[:20], 3.0).period == 3.0
    with pytest.raises(pk.InputError) as e:
        dynamics.time_grid(mech, q, t, 1.0)
    assert e.value.key == "period"


def test_times_are_checked(mechs):
    mech = mechs["2rrr"]
    poses, t, _, _ = _circle(mech, 10, 1.0)
    for bad, cls in (
        (t[:5], pk.ShapeError),
        (np.r_[t[:5], t[4], t[6:]], pk.InputError),
        (np.r_[np.nan, t[1:]], pk.ShapeError),
    ):
        with pytest.raises(cls) as e:
            pk.track(mech, poses, times=bad)
        assert e.value.key == "times"
    with pytest.raises(pk.InputError) as e:
        pk.track(mech, poses, period=1.0)
    assert e.value.key == "period"


def test_a_crank_turning_round_closes(mechs):
    """A 1-DOF revolute angle that ends a whole turn away still closes the path."""
    mech = mechs["2rrr"]
    poses, t, _, _ = _circle(mech, 30, 1.0)
    q = pk.track(mech, poses).q
    q[15:, 0] += 2 * np.pi  # joint A wound once round from sample 15 on
    assert dynamics.time_grid(mech, q, t).periodic


@pytest.mark.parametrize("name", ["2rrr", "stewart8", "delta4", "dual_ur5", "tilted"])
def test_timed_circle_follows_the_path_and_keeps_the_loops_closed(mechs, name):
    mech = mechs[name]
    n, period = 120, 1.5
    poses, t, vel, acc = _circle(mech, n, period)
    path = pk.track(mech, poses, times=t)
    assert path.period == pytest.approx(period)
    np.testing.assert_array_equal(path.t, t)
    assert path.v.shape == path.a.shape == (n, mech.nv)
    scale_v, scale_a = np.abs(vel).max(), np.abs(acc).max()
    for k in range(0, n, 7):
        q, v, a = path.q[k], path.v[k], path.a[k]
        jc, je = mech.jacobians(q)
        assert np.abs(jc @ v).max() < 1e-12 * max(1, scale_v)
        # J_c a + dJ_c/dt v = 0, the drift by finite differences of J_c along v
        drift = _fd_rate(mech, mech.loop_jacobian, q, v) @ v
        assert np.abs(jc @ a + drift).max() < 1e-7 * scale_a
        # the task twist (planar x, y: the pose rates) and its acceleration
        np.testing.assert_allclose(je @ v, vel[k], atol=1e-9 * scale_v)
        twist_rate = je @ a + _fd_rate(mech, mech.task_jacobian, q, v) @ v
        np.testing.assert_allclose(twist_rate, acc[k], atol=1e-6 * scale_a)
    if mech.idle:  # no velocity or acceleration along the idle motions
        for k in range(0, n, 11):
            gi = mech.idle_motions(path.q[k])
            assert np.abs(gi.T @ path.v[k]).max() < 1e-10 * scale_v
            assert np.abs(gi.T @ path.a[k]).max() < 1e-9 * scale_a


def test_actuator_speeds_match_the_actuation_matrix(mechs):
    """qdot_act = j^T twist: the velocities are those of the statics' virtual work."""
    mech = mechs["stewart8"]
    poses, t, vel, _ = _circle(mech, 80, 1.0)
    path = pk.track(mech, poses, times=t)
    speeds = path.v[:, mech.actuator_dofs]
    np.testing.assert_allclose(
        speeds, np.einsum("nmi,nm->ni", path.j, vel), atol=1e-9 * np.abs(speeds).max()
    )


def test_differentiation_converges_at_sixth_order(mechs):
    mech = mechs["2rrr"]
    errs = []
    for n in (24, 48):
        poses, t, _, acc = _circle(mech, n, 1.0, r=0.02)
        path = pk.track(mech, poses, times=t)
        je = np.array([mech.task_jacobian(q) for q in path.q])
        jd = np.array([_fd_rate(mech, mech.task_jacobian, q, v) for q, v in zip(path.q, path.v)])
        rate = np.einsum("nij,nj->ni", je, path.a) + np.einsum("nij,nj->ni", jd, path.v)
        errs.append(np.abs(rate - acc).max() / np.abs(acc).max())
    assert errs[1] < errs[0] / 20  # 2^6 = 64 in theory


def test_open_path_of_polynomial_motion_is_exact_at_its_ends(mechs):
    mech = mechs["2rrr"]
    t = np.linspace(0.0, 0.5, 30)
    pose = mech.pose(mech.q0)
    poses = np.tile(pose, (30, 1))
    poses[:, 0] += 0.02 * t**3  # degree 3 < 7 stencil nodes: exact derivatives
    poses[:, 2] += 0.1 * t**2
    path = pk.track(mech, poses, times=t)
    assert path.period is None
    je = np.array([mech.task_jacobian(q) for q in path.q])
    twist = np.einsum("nij,nj->ni", je, path.v)
    want = np.column_stack([0.06 * t**2, 0 * t, 0.2 * t])
    # x(t) is not a polynomial in q: the configurations carry it to the stencil's order
    np.testing.assert_allclose(twist, want, atol=1e-6 * np.abs(want).max())
    assert np.abs(twist[0]).max() < 1e-7 and np.abs(twist[-1] - want[-1]).max() < 1e-6 * 0.2


def test_single_and_two_sample_paths(mechs):
    mech = mechs["2rrr"]
    pose = mech.pose(mech.q0)
    one = pk.track(mech, pose[None], times=[0.0])
    np.testing.assert_array_equal(one.v, 0.0)
    two = pk.track(mech, np.array([pose, pose + [0.001, 0, 0]]), times=[0.0, 0.1])
    je = mech.task_jacobian(two.q[0])
    # two samples: a first-order difference in the configurations (error of order the step)
    np.testing.assert_allclose(je @ two.v[0], [0.01, 0, 0], atol=1e-2 * 0.01)
    np.testing.assert_allclose(je @ two.a[0], 0.0, atol=1e-12)  # J_e a = the task acceleration, 0


def test_stencil_is_checked(mechs):
    mech = mechs["2rrr"]
    with pytest.raises(pk.InputError) as e:
        dynamics.timed_derivatives(mech, np.tile(mech.q0, (5, 1)), np.arange(5.0), stencil=2)
    assert e.value.key == "stencil"


@settings(max_examples=50, deadline=None)
@given(
    nodes=st.lists(st.floats(-1, 1), min_size=3, max_size=8, unique=True),
    coef=st.lists(st.floats(-10, 10), min_size=1, max_size=3),
)
def test_fd_weights_property(nodes, coef):
    """Any distinct nodes: exact derivatives of polynomials of degree below their number."""
    x = np.array(sorted(nodes))
    assume(np.min(np.diff(x)) > 0.05)
    c = np.array(coef)
    w = timing.fd_weights(x[None], 2)[0]
    f = np.polyval(c, x)
    for d in range(3):
        want = np.polyval(np.polyder(c, d), 0.0) if d < len(c) else 0.0
        assert abs(w[:, d] @ f - want) <= 1e-6 * (1 + np.abs(c).max())
