"""The dynamics against Pinocchio's constrained forward dynamics (tests/dynamics_oracle.py).

Along timed circles, with gravity and a wrench on the end-effector, the torques that
``pk.distribute`` gives for ``mech.required_wrench(q, v, a, w)`` drive the tree with its
loops as rigid constraints (``pin.constraintDynamics``) to the planned accelerations (and,
for idle motions, to the accelerations the dynamics impose), and Pinocchio's contact forces
are the loop forces of :func:`pkmtorque.dynamics.internal_forces`. As the period grows the
required wrench tends to the static one."""

from __future__ import annotations

import numpy as np
import pytest

import pkmtorque as pk
from conftest import DATA
from dynamics_oracle import ConstrainedDynamics, generalised_efforts
from pkmtorque import dynamics

CASES = {
    # mechanism, circle radius [m], period [s], wrench the end-effector exerts [N, N·m]
    "vertical_2rrr": (DATA / "vertical_2rrr.yaml", 0.02, 0.4, [0.5, -1.0, 0.01]),
    "stewart8": ("stewart8", 0.05, 1.0, [10.0, 0.0, -100.0, 1.0, 2.0, 0.0]),
    "dual_ur5": ("dual_ur5", 0.05, 2.0, [0.0, 5.0, -49.05, 0.0, 0.5, 0.0]),
    "delta4": ("delta4", 0.05, 0.5, [0.0, 0.0, -5.0]),  # 4 idle motions
}


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    name = request.param
    source, radius, period, wrench = CASES[name]
    mech = pk.load(source)
    n = 90
    th = 2 * np.pi * np.arange(n) / n
    poses = np.tile(mech.pose(mech.q0), (n, 1))
    poses[:, 0] += radius * (np.cos(th) - 1)
    poses[:, 1] += radius * np.sin(th)
    path = pk.track(mech, poses, times=np.arange(n) * period / n)
    return name, mech, path, np.array(wrench)


@pytest.mark.parametrize("method", ["minmax", "minnorm"])
def test_forward_dynamics_reproduces_the_planned_accelerations(case, method):
    name, mech, path, w = case
    assert np.any(mech.gravity)
    w_req = mech.required_wrench(path.q, path.v, path.a, w)
    tau = pk.distribute(path.j, w_req, method).tau
    planned = dynamics.dynamic_acceleration(mech, path.q, path.v, path.a)
    if mech.idle == 0:
        np.testing.assert_array_equal(planned, path.a)
    oracle = ConstrainedDynamics(mech, mech.gravity)
    scale = max(1.0, np.abs(planned).max())
    for k in range(0, len(path.q), 9):
        got = oracle.acceleration(
            path.q[k], path.v[k], generalised_efforts(mech, path.q[k], tau[k], w)
        )
        assert np.abs(got - planned[k]).max() <= 1e-6 * scale, (name, k)
    # the motion is really dynamic: inertia changes the wrench
    static = mech.required_wrench(path.q, wrench=w)
    assert np.abs(w_req - static).max() > 1e-3 * np.abs(static).max()


def test_the_wrong_torques_give_other_accelerations(case):
    """The oracle can fail: the static torques do not produce the planned motion."""
    name, mech, path, w = case
    tau = pk.distribute(path.j, mech.required_wrench(path.q, wrench=w)).tau
    oracle = ConstrainedDynamics(mech, mech.gravity)
    k = 10
    got = oracle.acceleration(path.q[k], path.v[k], generalised_efforts(mech, path.q[k], tau[k], w))
    planned = dynamics.dynamic_acceleration(mech, path.q[k], path.v[k], path.a[k])
    assert np.abs(got - planned).max() > 1e-3 * np.abs(planned).max()


def test_loop_forces_are_pinocchio_s_contact_forces(case):
    """Pinocchio's contact force of each loop is our force on frame b's body, seen from
    frame a with the opposite sign (the force on frame a's body), in frame a's axes."""
    name, mech, path, w = case
    w_req = mech.required_wrench(path.q, path.v, path.a, w)
    tau = pk.distribute(path.j, w_req).tau
    lf = dynamics.internal_forces(mech, path.q, tau, path.v, path.a, w)
    assert lf.check() == []
    oracle = ConstrainedDynamics(mech, mech.gravity)
    scale = max(1.0, np.abs(lf.force).max(), np.abs(lf.moment).max())
    for k in (0, 33, 71):
        oracle.acceleration(path.q[k], path.v[k], generalised_efforts(mech, path.q[k], tau[k], w))
        lam = oracle.forces()
        row = 0
        for i, lp in enumerate(mech.loops):
            ra = mech.frame_placement(path.q[k], lp.fid_a).rotation
            f = -ra.T @ lf.force[k, i]
            if lp.type == "frame":
                f = np.concatenate([f, -ra.T @ lf.moment[k, i]])
            got = lam[row : row + len(f)]
            row += len(f)
            if not lf.determinate:  # planar: only the in-plane components are determined
                got, f = got[:2], f[:2]
            assert np.abs(got - f).max() <= 1e-6 * scale, (name, k, lp.name)


def test_statics_recovered_as_the_period_grows():
    mech = pk.load(DATA / "vertical_2rrr.yaml")
    n = 72
    th = 2 * np.pi * np.arange(n) / n
    poses = np.tile(mech.pose(mech.q0), (n, 1))
    poses[:, 0] += 0.02 * (np.cos(th) - 1)
    poses[:, 1] += 0.02 * np.sin(th)
    q = pk.track(mech, poses).q
    w = np.array([0.5, -1.0, 0.0])
    static = mech.required_wrench(q, wrench=w)
    gaps = []
    for period in (0.5, 5.0, 50.0):
        path = pk.track(mech, poses, times=np.arange(n) * period / n)
        gaps.append(np.abs(mech.required_wrench(path.q, path.v, path.a, w) - static).max())
    # inertial terms scale with 1/T²: a hundredfold per tenfold period
    assert gaps[0] > 1e-3
    assert gaps[1] == pytest.approx(gaps[0] / 100, rel=0.02)
    assert gaps[2] == pytest.approx(gaps[1] / 100, rel=0.02)
    # and without gravity the required wrench tends to the wrench itself
    slow = pk.track(mech, poses, times=np.arange(n) * 1e4 / n)
    got = mech.required_wrench(slow.q, slow.v, slow.a, w, gravity=[0, 0, 0])
    np.testing.assert_allclose(got, np.tile(w, (n, 1)), atol=1e-9)


def test_the_loop_rows_span_pinocchio_s_constraints(case):
    """Our loops' wrench rows and Pinocchio's constraint Jacobian: the same constraints."""
    name, mech, path, _ = case
    oracle = ConstrainedDynamics(mech, mech.gravity)
    jc = dynamics.tree_terms(mech, path.q[::30]).jc
    for k, q in enumerate(path.q[::30]):
        theirs = oracle.constraint_jacobian(q)
        null = np.linalg.svd(theirs)[2][mech.analysis.constraint_rank :].T
        assert np.abs(jc[k] @ null).max() < 1e-9 * max(1.0, np.abs(jc[k]).max()), name
        assert np.linalg.matrix_rank(theirs, 1e-9) == mech.analysis.constraint_rank
