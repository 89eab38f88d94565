"""The batched path route gives the sequential route's numbers, and steps aside where it must."""

from __future__ import annotations

import numpy as np
import pytest

import pkmtorque as pk
from conftest import DATA
from pkmtorque.kinematics import BatchKinematics, KinematicSystem, track


def _circle(mech, n, amp, spin=0.0):
    t = 2 * np.pi * np.arange(n) / n
    p0 = mech.pose(mech.q0)
    d = np.zeros((n, len(mech.task)))
    d[:, 0], d[:, 1] = amp * np.cos(t) - amp, amp * np.sin(t)
    if len(mech.task) > 2:
        d[:, 2] = spin * np.sin(t)
    return p0 + d


@pytest.mark.parametrize(
    "path,amp,spin",
    [
        ("2rrr", 0.03, 0.0),
        ("2rrr", 0.02, 0.3),
        (DATA / "tilted_2rrr.yaml", 0.01, 0.1),
        ("3rrr", 0.05, 0.0),
        ("4rrr", 0.02, 0.1),
    ],
)
def test_batched_equals_sequential(path, amp, spin):
    mech = pk.load(path)
    poses = _circle(mech, 600, amp, spin)
    fast = track(mech, poses, batched=True)
    slow = track(mech, poses, batched=False)
    assert mech.batch.supported
    np.testing.assert_allclose(fast.q, slow.q, atol=1e-9)
    scale = np.abs(slow.j).max()
    np.testing.assert_allclose(fast.j, slow.j, atol=1e-9 * scale)
    np.testing.assert_allclose(fast.actuation.sigma_min, slow.actuation.sigma_min, rtol=1e-8)
    np.testing.assert_allclose(fast.actuation.sigma_task, slow.actuation.sigma_task, rtol=1e-8)
    assert list(fast.actuation.singular) == list(slow.actuation.singular)
    # every sample really is a closed, on-target configuration per Pinocchio
    for k in range(0, len(poses), 50):
        assert np.abs(mech.loop_residual(fast.q[k])).max() < 1e-9
        assert np.abs(mech.pose(fast.q[k]) - poses[k]).max() < 1e-9


def test_batch_system_matches_pinocchio_system():
    mech = pk.load(DATA / "tilted_2rrr.yaml")
    bk = BatchKinematics(mech.model, mech.loops, mech.task_map)
    rng = np.random.default_rng(0)
    import pinocchio as pin

    qs = np.array(
        [pin.integrate(mech.model, mech.q0, rng.uniform(-0.3, 0.3, mech.nv)) for _ in range(5)]
    )
    targets = np.array([mech.pose(mech.q0)] * 5) + 0.01
    ev = bk.evaluate(qs, targets)
    f, a, je = ev.f, ev.a, ev.je
    for k in range(5):
        fk, ak = KinematicSystem(mech, "ik", target=targets[k])(qs[k])
        np.testing.assert_allclose(f[k], fk, atol=1e-13)
        np.testing.assert_allclose(a[k], ak, atol=1e-12)
        np.testing.assert_allclose(je[k], mech.task_jacobian(qs[k]), atol=1e-13)


def test_unsupported_joints_take_the_sequential_route():
    mech = pk.load(DATA / "planar_bar_2rrr.yaml")  # the bar on a URDF planar joint
    bk = BatchKinematics(mech.model, mech.loops, mech.task_map)
    assert not bk.supported and "bar_free" in bk.reason
    poses = _circle(mech, 150, 0.02)
    res = track(mech, poses)  # automatic: sequential, same numbers as ik_path
    np.testing.assert_allclose(res.q, mech.ik_path(poses), atol=1e-12)
    # same mechanism, same j as the bundled 2-RRR (the bar's tree joint differs)
    ref = pk.load("2rrr")
    np.testing.assert_allclose(res.j[::30], track(ref, poses[::30]).j, atol=1e-8)


@pytest.mark.parametrize("path", [DATA / "arm6_platform.yaml", "stewart8"])
def test_free_flyer_batched_equals_sequential(path):
    """Free-flyer joints, frame loops and full 3-D rotation tasks on the batched route."""
    mech = pk.load(path)
    n = 300
    t = 2 * np.pi * np.arange(n) / n
    p0 = mech.pose(mech.q0)
    poses = p0 + np.column_stack(
        [
            0.02 * np.cos(t) - 0.02,
            0.02 * np.sin(t),
            0.01 * np.sin(t),
            0.05 * np.sin(t),
            0.03 * np.cos(t) - 0.03,
            0.1 * np.sin(t),
        ]
    )
    fast = track(mech, poses, batched=True)
    assert mech.batch.supported
    slow = track(mech, poses, batched=False)
    np.testing.assert_allclose(fast.q, slow.q, atol=1e-9)
    np.testing.assert_allclose(fast.j, slow.j, atol=1e-9 * np.abs(slow.j).max())
    # and the batched actuation(Q) on given configurations
    act = mech.actuation(slow.q)
    np.testing.assert_allclose(act.j, slow.j, atol=1e-9 * np.abs(slow.j).max())


def test_square_and_svd_routes_agree():
    for path in ("2rrr", "4rrr", "stewart8", DATA / "tilted_2rrr.yaml"):
        mech = pk.load(path)
        poses = _circle(mech, 40, 0.01)
        res = track(mech, poses, batched=False)
        jc = np.array([mech.loop_jacobian(q) for q in res.q])
        je = np.array([mech.task_jacobian(q) for q in res.q])
        sq = mech.actuation_from_jacobians(jc, je, route="square")
        sv = mech.actuation_from_jacobians(jc, je, route="svd")
        np.testing.assert_allclose(sq.j, sv.j, atol=1e-10 * np.abs(sv.j).max())
        np.testing.assert_allclose(sq.sigma_min, sv.sigma_min, rtol=1e-8)
        np.testing.assert_allclose(sq.sigma_task, sv.sigma_task, rtol=1e-8)


def test_a_path_the_batch_cannot_trust_falls_back(monkeypatch):
    """If the vectorised Newton fails its checks, the sequential route answers."""
    mech = pk.load("2rrr")
    poses = _circle(mech, 300, 0.03)
    import pkmtorque.kinematics.continuation as kin

    monkeypatch.setattr(kin, "CORRECTION_RATIO", -1.0)  # every correction now looks too big
    with pytest.raises(pk.KinematicsError):
        # the sequential route uses the same ratio: it too refuses, and says so
        track(mech, poses, batched=True)


def test_a_failing_path_names_its_own_sample_not_a_coarse_one():
    mech = pk.load("2rrr")
    p0 = mech.pose(mech.q0)
    poses = np.array([p0 + [0.0, 0.35 * k / 299, 0.0] for k in range(300)])  # leaves upwards
    with pytest.raises(pk.KinematicsError) as info:
        track(mech, poses, batched=True)
    # the workspace ends near y = 0.4 - 0.25 above the seed: well past coarse sample 1
    k = int(str(info.value).split("sample ")[1].split()[0])
    assert 100 < k < 300
    np.testing.assert_allclose(mech.pose(mech.ik(poses[k - 5])), poses[k - 5], atol=1e-9)


def test_square_route_near_an_actuation_singularity():
    """The non-redundant 2-RRR (motors A, B, F) loses actuation near rz = -0.7881 at
    (0.03, 0.25): both routes must give the same tiny sigma_min of j there (the square route
    takes it from an SVD of j, not from j j^T, which would lose half the digits)."""
    from pkmtorque.mechanism import Mechanism

    base = pk.load("2rrr")
    m2 = Mechanism(base.model, base.loops, ["A", "B", "F"], "tool", ("x", "y", "rz"), base.q0)
    q = m2.ik_path(
        np.column_stack(
            [np.full(50, 0.03), np.full(50, 0.25), np.linspace(-0.7, -0.7881110854334559, 50)]
        )
    )[-1]
    jc, je = m2.jacobians(q)
    sq = m2.actuation_from_jacobians(jc[None], je[None], route="square")
    sv = m2.actuation_from_jacobians(jc[None], je[None], route="svd")
    assert sv.sigma_min[0] < 1e-6  # within a hair of the singularity
    np.testing.assert_allclose(sq.sigma_min, sv.sigma_min, rtol=1e-6)
    assert sq.singular[0] == sv.singular[0]
