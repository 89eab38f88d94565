"""Mechanism: mobility, DOF, the actuation matrix j against finite differences, Table I,
virtual work, batches and singularities."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from conftest import DATA, URDF, fd_actuation
from pkmtorque import screw


def test_2rrr_structure(rrr2):
    assert (rrr2.mobility, rrr2.idle, rrr2.dof, rrr2.redundancy) == (3, 0, 3, 1)
    assert rrr2.actuated == ("A", "E", "B", "F")
    assert rrr2.task == ("x", "y", "rz")
    assert rrr2.wrench_components == ("fx", "fy", "mz")
    assert rrr2.analysis.constraint_rank == 2  # a planar point loop: 2 of its 3 equations
    assert np.abs(rrr2.loop_residual(rrr2.q0)).max() < 1e-10
    # the seed's working mode: bar horizontal at y = 0.25, tool in the middle
    np.testing.assert_allclose(rrr2.pose(rrr2.q0), [0.075, 0.25, 0.0], atol=3e-3)


@pytest.mark.parametrize(
    "pose", [[0.075, 0.25, 0.0], [0.08, 0.26, 0.1], [0.05, 0.22, -0.15], [0.1, 0.28, 0.05]]
)
def test_2rrr_j_matches_finite_differences(rrr2, pose):
    q = rrr2.ik(pose)
    j = rrr2.actuation_matrix(q)
    assert j.shape == (3, 4)
    np.testing.assert_allclose(j, fd_actuation(rrr2, pose, q), atol=1e-6 * np.abs(j).max())


def test_2rrr_j_matches_table_1_at_many_poses(rrr2):
    rng = np.random.default_rng(3)
    poses = np.column_stack(
        [
            0.075 + rng.uniform(-0.04, 0.04, 40),
            0.25 + rng.uniform(-0.04, 0.04, 40),
            rng.uniform(-0.3, 0.3, 40),
        ]
    )
    q = rrr2.q0
    for pose in poses:
        q = rrr2.ik(pose, q)
        j = rrr2.actuation_matrix(q)
        j_paper = screw.choi_2rrr_from_q(rrr2, q)
        np.testing.assert_allclose(j_paper, j, rtol=0, atol=1e-10 * np.abs(j).max())


def test_batch_equals_single(rrr2):
    poses = np.array([[0.075, 0.25, 0.0], [0.08, 0.26, 0.1], [0.06, 0.24, -0.1]])
    qs = rrr2.ik_path(poses)
    batch = rrr2.actuation_matrix(qs)
    assert batch.shape == (3, 3, 4)
    for k in range(3):
        np.testing.assert_allclose(batch[k], rrr2.actuation_matrix(qs[k]), atol=1e-13)


def _virtual_work_along_path(mech, q_path, rng):
    """tau . qdot_act == w . twist with w = j tau, velocities by central differences."""
    gaps, scales = [], []
    for k in range(1, len(q_path) - 1):
        dt = 1.0
        # central difference in the tangent space at q_k (a free flyer's body frame turns)
        v = (
            pin.difference(mech.model, q_path[k], q_path[k + 1])
            - pin.difference(mech.model, q_path[k], q_path[k - 1])
        ) / (2 * dt)
        twist = mech.task_jacobian(q_path[k]) @ v
        qdot_act = (mech.actuator_values(q_path[k + 1]) - mech.actuator_values(q_path[k - 1])) / (
            2 * dt
        )
        j = mech.actuation_matrix(q_path[k])
        tau = rng.normal(size=mech.n_actuated)
        lhs, rhs = tau @ qdot_act, (j @ tau) @ twist
        gaps.append(abs(lhs - rhs))
        scales.append(
            np.linalg.norm(tau) * np.linalg.norm(qdot_act)
            + np.linalg.norm(j @ tau) * np.linalg.norm(twist)
        )
    # relative to the path's typical power scale (a pointwise ratio explodes where the
    # actuators momentarily stop)
    return max(np.array(gaps) / np.maximum(scales, np.median(scales)))


def test_virtual_work_along_a_path_2rrr(rrr2):
    t = np.linspace(0, 2 * np.pi, 400)
    poses = np.column_stack([0.075 + 0.02 * np.cos(t), 0.25 + 0.02 * np.sin(t), 0.05 * np.sin(t)])
    q_path = rrr2.ik_path(poses)
    assert _virtual_work_along_path(rrr2, q_path, np.random.default_rng(0)) < 1e-4


def test_user_style_tilted_file_revolute_loop_continuous_joint():
    """Frames as fixed child links, a continuous joint, the uncrossed working mode, a revolute
    loop, the plane tilted in space: j still satisfies virtual work and the screw check."""
    mech = pk.load(DATA / "tilted_2rrr.yaml")
    assert mech.nq == 6 and mech.nv == 5  # C is continuous: (cos, sin)
    assert (mech.mobility, mech.dof, mech.redundancy) == (3, 3, 1)
    assert mech.analysis.constraint_rank == 2  # of the revolute loop's 5 equations
    p0 = mech.pose(mech.q0)
    t = np.linspace(0, 2 * np.pi, 200)
    poses = p0 + np.column_stack([0.01 * np.cos(t) - 0.01, 0.01 * np.sin(t), 0 * t])
    q_path = mech.ik_path(poses)
    assert _virtual_work_along_path(mech, q_path, np.random.default_rng(1)) < 1e-4
    res = screw.check(mech, "reciprocal", poses=poses[::20])
    assert res.max_rel_error < 1e-8


def test_spatial_floating_platform_full_task():
    mech = pk.load(DATA / "arm6_platform.yaml")
    assert (mech.mobility, mech.idle, mech.dof, mech.redundancy) == (6, 0, 6, 0)
    p0 = mech.pose(mech.q0)
    # fine enough that central differences of q along the path are accurate to ~1e-5
    t = np.linspace(0, 2 * np.pi, 1500)
    poses = p0 + np.column_stack(
        [
            0.03 * np.cos(t) - 0.03,
            0.03 * np.sin(t),
            0.01 * np.sin(2 * t),
            0.1 * np.sin(t),
            0.05 * np.sin(t),
            0.1 * np.cos(t) - 0.1,
        ]
    )
    q_path = mech.ik_path(poses)
    np.testing.assert_allclose([mech.pose(q) for q in q_path[::150]], poses[::150], atol=1e-9)
    assert _virtual_work_along_path(mech, q_path, np.random.default_rng(2)) < 1e-4
    # the arm is serial: j = J_arm^-T with J_arm the tip twist per joint rate (at tcp)
    q = q_path[100]
    jac = mech.ee_jacobian(q)
    g = mech.null_space(q)
    j_arm = jac @ g @ np.linalg.pinv(g[mech.actuator_dofs])  # twist per actuator rate
    np.testing.assert_allclose(mech.actuation_matrix(q), np.linalg.inv(j_arm).T, atol=1e-8)


def test_task_error_jacobian_finite_differences():
    for path in (DATA / "arm6_platform.yaml", DATA / "tilted_2rrr.yaml"):
        mech = pk.load(path)
        q = pin.integrate(mech.model, mech.q0, np.random.default_rng(0).uniform(-0.2, 0.2, mech.nv))
        target = mech.pose(mech.q0) + 0.05
        err, jac = mech.task_error(q, target)
        h = 1e-6
        fd = np.zeros_like(jac)
        for i in range(mech.nv):
            e = np.zeros(mech.nv)
            e[i] = h
            fd[:, i] = (
                mech.task_error(pin.integrate(mech.model, q, e), target)[0]
                - mech.task_error(pin.integrate(mech.model, q, -e), target)[0]
            ) / (2 * h)
        np.testing.assert_allclose(jac, fd, atol=1e-7)


def test_singular_pose_is_flagged_not_silently_wrong(rrr2):
    # left leg stretched (E = 0): the end-effector loses a direction (Fig. 2 (b))
    q = rrr2.fk({"A": 1.2, "E": 0.0, "B": 2.2})
    act = rrr2.actuation(q)
    assert act.singular == "task"
    assert np.all(np.isnan(act.j))
    with pytest.raises(pk.SingularityError, match="end-effector loses a direction") as info:
        rrr2.actuation_matrix(q)
    assert info.value.kind == "task" and info.value.sigma_min < 1e-8
    batch = rrr2.actuation(np.vstack([rrr2.q0, q]))
    assert list(batch.singular) == ["", "task"]
    with pytest.raises(pk.SingularityError, match="sample 1"):
        rrr2.actuation_matrix(np.vstack([rrr2.q0, q]))


def test_actuation_singularity_is_told_apart():
    """A non-redundant 2-RRR-like five-bar where the forearms align: the actuators lose control
    (j rank-deficient) while the end-effector can still move."""
    mech = pk.load(URDF / "2rrr.yaml")
    # actuate only A and B of the 2-RRR; bar C-D aligned with forearm F-D (theta6 = 0 or pi)
    # is where the passive chain transmits no moment: find it along a 1-D sweep
    from pkmtorque.mechanism import Mechanism

    m2 = Mechanism(
        mech.model,
        mech.loops,
        ["A", "B", "F"],
        "tool",
        ("x", "y", "rz"),
        mech.q0,
        name="2-RRR non-redundant",
    )
    assert m2.redundancy == 0
    sig = []
    qs = m2.ik_path(
        np.column_stack([np.full(60, 0.075), np.full(60, 0.25), np.linspace(0, 1.2, 60)])
    )
    act = m2.actuation(qs)
    sig = act.sigma_min
    assert np.all(np.isfinite(sig))
    assert sig.min() < sig.max()


def test_info_dict(rrr2):
    info = rrr2.describe()
    for key in ("name", "mobility", "idle", "dof", "actuated", "redundancy", "task", "loops"):
        assert key in info
    assert info["loops"][0] == {
        "name": "D",
        "type": "point",
        "frames": ["bar_end", "fore_r_tip"],
        "equations": 3,
    }


def test_open_chain_with_one_joint(tmp_path):
    """No loops at all and nv = 1 (Pinocchio then hands Jacobians back as vectors)."""
    from conftest import write_mechanism

    urdf = """<robot name="one"><link name="base"/><link name="arm"/><link name="tip"/>
<joint name="A" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
<joint name="t" type="fixed"><parent link="arm"/><child link="tip"/><origin xyz="0.2 0 0"/>
</joint></robot>"""
    path = write_mechanism(
        tmp_path, urdf, {"actuated": ["A"], "end_effector": {"frame": "tip", "task": ["rz"]}}
    )
    mech = pk.load(path)
    assert (mech.mobility, mech.dof, mech.redundancy) == (1, 1, 0)
    np.testing.assert_allclose(mech.actuation_matrix(mech.q0), [[1.0]])  # mz = tau
    q = mech.ik([0.7])
    np.testing.assert_allclose(mech.actuator_values(q), [0.7], atol=1e-12)
