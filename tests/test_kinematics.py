"""Assembly, IK, path IK (continuation without silent branch jumps), FK."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pkmtorque as pk
from pkmtorque.kinematics import KinematicSystem, newton


def _mode(mech, q):
    v = mech.q_mapping(q)
    return int(np.sign(np.sin(v["E"]))), int(np.sign(np.sin(v["F"])))


def test_ik_reaches_pose_to_1e_10(rrr2):
    target = np.array([0.09, 0.27, 0.2])
    q = rrr2.ik(target)
    assert np.abs(rrr2.pose(q) - target).max() < 1e-10
    assert np.abs(rrr2.loop_residual(q)).max() < 1e-10


def test_unreachable_pose_raises_with_residual(rrr2):
    with pytest.raises(pk.KinematicsError, match="unreachable") as info:
        rrr2.ik([1.0, 2.0, 0.0])
    assert info.value.residual > 1.0  # the distance still to go [m, rad]


def test_pose_shape_errors(rrr2):
    with pytest.raises(pk.ShapeError, match="expected 3 values"):
        rrr2.ik([0.1, 0.2])
    with pytest.raises(pk.ShapeError, match="NaN"):
        rrr2.ik([0.1, np.nan, 0.0])
    with pytest.raises(pk.ShapeError, match="per sample"):
        rrr2.ik_path(np.zeros((4, 2)))


@settings(max_examples=60, deadline=None)
@given(st.floats(-0.1, 0.25), st.floats(0.0, 0.4), st.floats(-1.5, 1.5))
def test_ik_never_changes_working_mode_silently(x, y, rz):
    """Plain Newton from the seed lands in another working mode for about one target in ten
    over this box; ours keeps the seed's mode or says why it cannot."""
    mech = _rrr2()
    try:
        q = mech.ik([x, y, rz])
    except pk.BranchJumpError:
        return
    except pk.KinematicsError:
        return
    assert _mode(mech, q) == _mode(mech, mech.q0)
    assert np.abs(mech.pose(q) - [x, y, rz]).max() < 1e-9


_CACHE = {}


def _rrr2():
    if "m" not in _CACHE:
        _CACHE["m"] = pk.load("2rrr")
    return _CACHE["m"]


def test_plain_newton_does_jump_where_ours_does_not(rrr2):
    """The property above is not vacuous: plain Newton changes mode at these targets."""
    rng = np.random.default_rng(0)
    jumps = 0
    for _ in range(200):
        target = np.array([rng.uniform(-0.1, 0.25), rng.uniform(0.0, 0.4), rng.uniform(-1.5, 1.5)])
        res = newton(KinematicSystem(rrr2, "ik", target=target), rrr2.q0, rrr2.model, max_iter=100)
        if res.converged and _mode(rrr2, res.q) != _mode(rrr2, rrr2.q0):
            jumps += 1
            try:
                assert _mode(rrr2, rrr2.ik(target)) == _mode(rrr2, rrr2.q0)
            except pk.KinematicsError:
                pass
    assert jumps >= 5


def test_ik_path_reports_a_branch_jump_with_its_sample(rrr2):
    # from the seed's mode the straight way to the last pose meets a leg stretched out (a
    # singularity of the working mode): sample 2 of this path is where it would jump
    # (at a fold the nearest solution either fails to converge, "unreachable in this working
    # mode", or converges on the other branch, a jump: both are reported, never taken)
    p0 = rrr2.pose(rrr2.q0)
    poses = np.array([p0, p0, [0.1079, 0.3393, -1.0636]])
    with pytest.raises(pk.KinematicsError, match="sample 2") as info:
        rrr2.ik_path(poses)
    if isinstance(info.value, pk.BranchJumpError):
        assert info.value.index == 2


def test_mode_flip_is_reported_as_a_branch_jump(rrr2, monkeypatch):
    """The reporting path on its own: from sample 3 on, the determinant's sign after every step
    differs from the one before it (as when a path crosses a singularity): BranchJumpError
    naming sample 3, after the step was halved to the limit."""
    import pkmtorque.kinematics.continuation as kin

    state = {"index": None, "calls": 0}
    real_sig, real_continue = KinematicSystem.signature, kin.continue_to

    def flipping(self, a):
        state["calls"] += 1
        sig = real_sig(self, a)
        # odd calls: before the step; even calls: after it
        flip = state["index"] == 3 and state["calls"] % 2 == 0
        return tuple(-s for s in sig) if flip else sig

    def tracking(system, q, x_from, x_to, index, depth=0):
        state["index"] = index
        state["calls"] = 0 if depth == 0 else state["calls"]
        return real_continue(system, q, x_from, x_to, index, depth)

    monkeypatch.setattr(KinematicSystem, "signature", flipping)
    monkeypatch.setattr(kin, "continue_to", tracking)
    n = 8
    t = 2 * np.pi * np.arange(n) / n
    poses = np.column_stack([0.075 + 0.01 * np.cos(t), 0.25 + 0.01 * np.sin(t), np.zeros(n)])
    with pytest.raises(pk.BranchJumpError, match="sample 3.*another working mode") as info:
        rrr2.ik_path(poses)
    assert info.value.index == 3


def test_urdf_joint_limits_are_respected():
    """The 8-UPS legs stroke 0.4 to 1 m: a platform 5 m up is refused, naming the leg."""
    mech = pk.load("stewart8")
    p0 = mech.pose(mech.q0)
    with pytest.raises(pk.KinematicsError, match=r"joint 'P\d' = .* beyond its limits \[0.4, 1\]"):
        mech.ik(p0 + [0, 0, 4.4, 0, 0, 0])
    path = np.array([p0 + [0, 0, dz, 0, 0, 0] for dz in np.linspace(0, 0.6, 7)])
    with pytest.raises(pk.KinematicsError, match="at sample [4-6]"):
        mech.ik_path(path)
    from pkmtorque.kinematics import track

    with pytest.raises(pk.KinematicsError, match="beyond its limits"):
        track(mech, path)


@pytest.mark.parametrize(
    "call",
    [
        lambda m: m.ik("abc"),
        lambda m: m.ik(m.pose(m.q0), q0="x"),
        lambda m: m.fk("abcd"),
        lambda m: m.actuation_matrix("x"),
        lambda m: m.ik_path([[0, 0.25, 0], [0, 0.25]]),
        lambda m: m.fk({"A": "abc", "E": 1.0, "B": 2.0}),
        lambda m: m.fk({"A": 1.0}),
        lambda m: pk.track(m, np.zeros((0, 3))),
        lambda m: pk.load(None),
        lambda m: pk.load("2rrr", task=3),
    ],
)
def test_garbage_input_is_a_pkm_error(rrr2, call):
    with pytest.raises(pk.PkmError):
        call(rrr2)


def test_track_of_one_pose_on_either_route(rrr2):
    p = rrr2.pose(rrr2.q0)
    for batched in (True, False):
        res = pk.track(rrr2, p, batched=batched)
        assert res.q.shape == (1, rrr2.nq) and res.j.shape == (1, 3, 4)


def test_ik_never_lands_in_another_working_mode_across_the_workspace():
    """Far targets from the seed: a double elbow flip (both legs) keeps the sign of the whole
    system's determinant; the per-leg block signs tell it apart, so IK reaches the target in
    the seed's working mode or says it cannot (it used to land in another mode at about one
    reachable target in six of this sample)."""
    mech = _rrr2()
    rng = np.random.default_rng(0)
    reached = 0
    for _ in range(120):
        target = [rng.uniform(-0.35, 0.45), rng.uniform(-0.35, 0.45), 0.0]
        try:
            q = mech.ik(target)
        except pk.KinematicsError:
            continue
        reached += 1
        assert _mode(mech, q) == _mode(mech, mech.q0)
    assert reached > 60
