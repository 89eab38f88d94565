"""pkmtorque.dynamics.inverse: the required wrench, idle accelerations and loop forces.

Checked against an independent formula (null space of J_c by scipy, per sample), the virtual
power identity, the statics it reduces to, and the idle-motion conditions."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pkmtorque as pk
from conftest import DATA
from pkmtorque import dynamics


@pytest.fixture(scope="module")
def mechs():
    return {name: pk.load(name) for name in ("2rrr", "stewart8", "delta4", "dual_ur5")}


@pytest.fixture(scope="module")
def vertical():
    return pk.load(DATA / "vertical_2rrr.yaml")


def _state(mech, n, seed=0, scale=0.01):
    """n configurations near the seed with loop-consistent random v and a."""
    rng = np.random.default_rng(seed)
    pose = mech.pose(mech.q0)
    q = pk.track(mech, pose + scale * rng.uniform(-1, 1, (n, len(pose)))).q
    v = np.empty((n, mech.nv))
    a = np.empty((n, mech.nv))
    for k in range(n):
        g = scipy.linalg.null_space(mech.loop_jacobian(q[k]), rcond=1e-9)
        v[k] = g @ rng.normal(size=g.shape[1])
        a[k] = g @ rng.normal(size=g.shape[1])  # (the drift term does not matter here)
    return q, v, a


def _direct(mech, q, v, a, w, g):
    """w + (J_e G)^-T G^T (M a + b), G an orthonormal null-space basis of J_c by scipy."""
    model = pin.Model(mech.model)
    model.gravity = pin.Motion(np.asarray(g, float), np.zeros(3))
    data = model.createData()
    h = pin.rnea(model, data, q, v, a)
    gb = scipy.linalg.null_space(mech.loop_jacobian(q), rcond=1e-9)
    jeg = mech.task_jacobian(q) @ gb
    return w + np.linalg.solve(jeg.T, gb.T @ h)


@pytest.mark.parametrize("name", ["2rrr", "stewart8", "dual_ur5"])
def test_required_wrench_matches_the_direct_formula(mechs, name):
    mech = mechs[name]
    q, v, a = _state(mech, 20, seed=1)
    w = np.random.default_rng(2).normal(size=len(mech.task))
    g = [0.5, -3.0, -9.81]
    got = mech.required_wrench(q, v, a, w, g)
    assert got.shape == (20, len(mech.task))
    for k in range(20):
        want = _direct(mech, q[k], v[k], a[k], w, g)
        np.testing.assert_allclose(got[k], want, atol=1e-9 * max(1.0, np.abs(want).max()))
    one = mech.required_wrench(q[3], v[3], a[3], w, g)  # single configuration
    assert one.shape == (len(mech.task),)
    np.testing.assert_allclose(one, got[3], atol=1e-9 * np.abs(got[3]).max())


@pytest.mark.parametrize("name", ["2rrr", "stewart8", "delta4", "dual_ur5"])
def test_virtual_power_of_the_required_wrench(mechs, name):
    """For every loop-consistent velocity u: (w_req - w) . J_e u == (M a' + b) . u."""
    mech = mechs[name]
    q, v, a = _state(mech, 4, seed=3)
    rng = np.random.default_rng(4)
    for k in range(4):
        w_req = mech.required_wrench(q[k], v[k], a[k])
        acc = dynamics.dynamic_acceleration(mech, q[k], v[k], a[k])
        h = pin.rnea(mech.model, mech.model.createData(), q[k], v[k], acc)
        g = scipy.linalg.null_space(mech.loop_jacobian(q[k]), rcond=1e-9)
        u = g @ rng.normal(size=g.shape[1])
        lhs = w_req @ (mech.task_jacobian(q[k]) @ u)
        assert abs(lhs - h @ u) <= 1e-9 * max(1.0, abs(h @ u), np.abs(h).max())


def test_statics_returns_the_wrench_unchanged(mechs):
    mech = mechs["dual_ur5"]
    q, _, _ = _state(mech, 5)
    w = [1.0, -2.0, 3.0, 0.1, -0.2, 0.3]
    out = mech.required_wrench(q, wrench=w, gravity=[0, 0, 0])
    np.testing.assert_array_equal(out, np.tile(w, (5, 1)))
    np.testing.assert_array_equal(mech.required_wrench(q[0], gravity=np.zeros(3)), np.zeros(6))


def test_the_default_gravity_is_the_mechanism_s(mechs, vertical):
    mech = mechs["stewart8"]
    np.testing.assert_array_equal(mech.gravity, [0, 0, -9.81])
    q = mech.q0
    np.testing.assert_array_equal(
        mech.required_wrench(q), mech.required_wrench(q, gravity=[0, 0, -9.81])
    )
    np.testing.assert_array_equal(vertical.gravity, [0, -9.81, 0])  # the file's gravity:
    w = vertical.required_wrench(vertical.q0)
    assert w[1] > 0.1  # the links' weight: the actuators push up (+y) [N]
    # gravity along -z, out of the plane: no load on the planar task
    np.testing.assert_allclose(vertical.required_wrench(vertical.q0, gravity=[0, 0, -9.81]), 0)


def test_gravity_setter(vertical):
    m = pk.load(DATA / "vertical_2rrr.yaml")
    m.gravity = [0.0, 0.0, 0.0]
    np.testing.assert_array_equal(m.model.gravity.linear, 0.0)
    np.testing.assert_array_equal(m.required_wrench(m.q0), 0.0)
    with pytest.raises(pk.ShapeError) as e:
        m.gravity = [1.0, 2.0]
    assert e.value.key == "gravity"


def test_static_weight_scales_with_gravity(mechs):
    mech = mechs["delta4"]
    q, _, _ = _state(mech, 3)
    g = np.array([0.0, 0.0, -9.81])
    np.testing.assert_allclose(
        mech.required_wrench(q, gravity=2 * g), 2 * mech.required_wrench(q, gravity=g), rtol=1e-12
    )


def test_idle_accelerations_are_what_the_dynamics_impose(mechs):
    mech = mechs["delta4"]
    assert mech.idle == 4
    q, v, a = _state(mech, 6, seed=5)
    acc = dynamics.dynamic_acceleration(mech, q, v, a)
    for k in range(6):
        gi = mech.idle_motions(q[k])
        # a' - a moves only along the idle motions ...
        d = acc[k] - a[k]
        np.testing.assert_allclose(gi @ (gi.T @ d), d, atol=1e-9 * max(1.0, np.abs(d).max()))
        # ... and leaves no generalised force along them
        h = pin.rnea(mech.model, mech.model.createData(), q[k], v[k], acc[k])
        assert np.abs(gi.T @ h).max() <= 1e-9 * np.abs(h).max()
    # the required wrench does not depend on the idle part of a
    rng = np.random.default_rng(6)
    a2 = a + np.array([mech.idle_motions(qk) @ rng.normal(size=4) for qk in q])
    w1 = mech.required_wrench(q, v, a)
    np.testing.assert_allclose(mech.required_wrench(q, v, a2), w1, atol=1e-9 * np.abs(w1).max())
    # no idle motions: the acceleration is returned as given
    m2 = mechs["stewart8"]
    q2, v2, a2 = _state(m2, 2)
    np.testing.assert_array_equal(dynamics.dynamic_acceleration(m2, q2, v2, a2), a2)


def test_input_errors_name_the_parameter(mechs):
    mech = mechs["2rrr"]
    q = mech.q0
    for kwargs, key in (
        ({"v": np.zeros(3)}, "v"),
        ({"a": np.ones((2, 5))}, "a"),
        ({"wrench": [1.0, 2.0]}, "wrench"),
        ({"wrench": [1.0, np.nan, 0.0]}, "wrench"),
        ({"gravity": [0.0, 1.0]}, "gravity"),
    ):
        with pytest.raises(pk.ShapeError) as e:
            mech.required_wrench(q, **kwargs)
        assert e.value.key == key, kwargs
    with pytest.raises(pk.ShapeError):
        mech.required_wrench(np.zeros(3))
    bare = pk.load(DATA / "vertical_2rrr.yaml")
    with pytest.raises(pk.ShapeError) as e:
        dynamics.internal_forces(bare, bare.q0, [1.0, 2.0])
    assert e.value.key == "tau"


def test_internal_forces_hold_the_motion_only_with_consistent_torques(mechs):
    mech = mechs["stewart8"]
    q, v, a = _state(mech, 8, seed=7)
    j = mech.actuation_matrix(q)
    w = np.array([0.0, 0.0, -50.0, 0.0, 0.0, 0.0])
    w_req = mech.required_wrench(q, v, a, w)
    tau = pk.distribute(j, w_req, "minnorm").tau
    lf = dynamics.internal_forces(mech, q, tau, v, a, w)
    assert lf.force.shape == (8, 8, 3) and lf.moment.shape == (8, 8, 3)
    assert lf.determinate and lf.check() == [] and lf.residual.max() < 1e-10
    np.testing.assert_array_equal(lf.moment, 0.0)  # point loops transmit no moment
    bad = dynamics.internal_forces(mech, q, tau + 1.0, v, a, w)
    assert bad.residual.min() > 1e-6 and bad.check()
    peaks = lf.peaks()
    assert set(peaks) == {lp.name for lp in mech.loops}
    assert all(p["force"] > 0 for p in peaks.values())


def test_internal_forces_balance_the_platform_statically(mechs):
    """Statics of the Stewart platform alone: its weight plus the load equals the pull of
    the legs, sum over loops of the forces on the platform (frame a of each loop)."""
    mech = mechs["stewart8"]
    q = mech.q0
    w = np.array([10.0, -20.0, -30.0, 0.0, 0.0, 0.0])
    tau = pk.distribute(mech.actuation_matrix(q), mech.required_wrench(q, wrench=w), "minmax").tau
    lf = dynamics.internal_forces(mech, q, tau, wrench=w)
    ff = [jid for jid in range(1, mech.model.njoints) if mech.model.joints[jid].nv == 6]
    assert len(ff) == 1
    # every loop's frame a sits on the platform (the floating joint's body)
    assert all(mech.model.frames[lp.fid_a].parentJoint == ff[0] for lp in mech.loops)
    platform_mass = mech.model.inertias[ff[0]].mass
    pulls = -lf.force[0].sum(axis=0)  # forces on frame a's body
    np.testing.assert_allclose(
        pulls + platform_mass * mech.gravity - w[:3], 0, atol=1e-8 * np.abs(w).max()
    )


def test_frame_loops_transmit_moments(mechs):
    mech = mechs["dual_ur5"]
    q = mech.q0
    tau = pk.distribute(mech.actuation_matrix(q), mech.required_wrench(q), "minmax").tau
    lf = dynamics.internal_forces(mech, q, tau)
    assert lf.check() == []
    assert np.abs(lf.moment).max() > 0.1  # welds carry moments [N·m]


@settings(
    max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    g=st.lists(st.floats(-20, 20), min_size=3, max_size=3),
    w=st.lists(st.floats(-100, 100), min_size=6, max_size=6),
    seed=st.integers(0, 2**16),
)
def test_required_wrench_properties(mechs, g, w, seed):
    """For any gravity, wrench and loop-consistent motion: affine in the wrench, linear in
    the gravity at rest, and the virtual power of the inertial part is that of M a' + b."""
    mech = mechs["dual_ur5"]
    rng = np.random.default_rng(seed)
    q = mech.q0
    gb = scipy.linalg.null_space(mech.loop_jacobian(q), rcond=1e-9)
    v, a = gb @ rng.normal(size=gb.shape[1]), gb @ rng.normal(size=gb.shape[1])
    w = np.array(w)
    base = mech.required_wrench(q, v, a, None, g)
    np.testing.assert_allclose(
        mech.required_wrench(q, v, a, w, g), base + w, atol=1e-9 * (1 + np.abs(w).max())
    )
    rest = mech.required_wrench(q, gravity=g)
    np.testing.assert_allclose(
        mech.required_wrench(q, gravity=2 * np.array(g)),
        2 * rest,
        atol=1e-9 * (1 + np.abs(rest).max()),
    )
    model = pin.Model(mech.model)
    model.gravity = pin.Motion(np.array(g), np.zeros(3))
    h = pin.rnea(model, model.createData(), q, v, a)
    u = gb @ rng.normal(size=gb.shape[1])
    assert abs(base @ (mech.task_jacobian(q) @ u) - h @ u) <= 1e-9 * (
        1 + np.abs(h).max() * np.abs(u).max()
    )


def test_a_revolute_loop_transmits_no_moment_about_its_axis():
    """The tilted 2-RRR closes by a revolute loop. Planar, its loop equations are dependent:
    the moments across the joint (out of the plane) are statically indeterminate, reported
    as zero; none is ever reported about the joint's axis."""
    mech = pk.load(DATA / "tilted_2rrr.yaml")
    assert mech.loops[0].type == "revolute"
    q, v, a = _state(mech, 5, seed=8)
    tau = pk.distribute(
        mech.actuation_matrix(q), mech.required_wrench(q, v, a, [1.0, -2.0, 0.1])
    ).tau
    lf = dynamics.internal_forces(mech, q, tau, v, a, [1.0, -2.0, 0.1])
    assert lf.check() == [] and lf.residual.max() < 1e-10
    for k in range(5):
        zb = mech.frame_placement(q[k], mech.loops[0].fid_b).rotation[:, 2]
        m = lf.moment[k, 0]
        assert abs(m @ zb) <= 1e-9 * max(1.0, np.linalg.norm(m))
    assert not lf.determinate
    assert np.abs(lf.force).max() > 0.1
