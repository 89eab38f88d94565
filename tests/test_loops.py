"""Loop residual Jacobians against central finite differences, planar and spatial.

Away from closure too: the Jacobian must be the exact derivative of the residual along
pin.integrate(q, h e_i), on trees with free-flyer, spherical and continuous joints.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pkmtorque.loops import LOOP_CLASSES

SPATIAL_URDF = """<?xml version="1.0"?>
<robot name="spatial">
  <link name="base"/>
  <link name="l1"/><link name="l2"/><link name="l3"/><link name="plat"/><link name="r1"/>
  <link name="r2"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0.2 0" rpy="0.3 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0.05" rpy="0 0.2 0"/><axis xyz="0 1 0"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.2 0.1 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="free" type="floating"><parent link="base"/><child link="plat"/>
    <origin xyz="0 0 0.5"/></joint>
  <joint name="s1" type="revolute"><parent link="base"/><child link="r1"/>
    <origin xyz="-0.2 0 0" rpy="0 0 0.5"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="s2" type="revolute"><parent link="r1"/><child link="r2"/>
    <origin xyz="0 0.3 0" rpy="0.2 0.4 0"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


def _model():
    model = pin.buildModelFromXML(SPATIAL_URDF)
    # an off-origin frame on the platform and one on the third link
    for name, parent, xyz, rpy in (
        ("pa", "plat", [0.1, -0.05, 0.02], [0.3, 0.1, -0.2]),
        ("pb", "l3", [0.05, 0.0, 0.1], [-0.4, 0.2, 0.9]),
        ("pc", "r2", [0.0, 0.2, 0.0], [0.1, 0.1, 0.1]),
    ):
        fid = model.getFrameId(parent)
        f = model.frames[fid]
        local = pin.SE3(pin.rpy.rpyToMatrix(np.array(rpy)), np.array(xyz))
        model.addFrame(
            pin.Frame(name, f.parentJoint, fid, f.placement * local, pin.FrameType.OP_FRAME)
        )
    return model


def _random_q(model, seed):
    """Moderate random configuration: relative rotations well away from pi, where log3 and
    its Jacobian are ill-conditioned and finite differences lose accuracy."""
    rng = np.random.default_rng(seed)
    q = pin.neutral(model)
    v = rng.uniform(-0.6, 0.6, model.nv)
    return pin.integrate(model, q, v)


_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def _frames(loop, model, data, q):
    """(R_a, p_a, R_b, p_b) and d = J_b - J_a at q, as the Mechanism hands them over."""
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    ma, mb = data.oMf[loop.fid_a], data.oMf[loop.fid_b]
    d = pin.getFrameJacobian(model, data, loop.fid_b, _LWA) - pin.getFrameJacobian(
        model, data, loop.fid_a, _LWA
    )
    return (ma.rotation, ma.translation, mb.rotation, mb.translation), d


def _residual(loop, model, data, q):
    return loop.residual(*_frames(loop, model, data, q)[0])


def _jacobian(loop, model, data, q):
    (ra, _, rb, _), d = _frames(loop, model, data, q)
    return loop.jacobian(ra, rb, d)


@pytest.mark.parametrize("kind", sorted(LOOP_CLASSES))
@pytest.mark.parametrize("pair", [("pa", "pb"), ("pb", "pc"), ("pc", "pa")])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_loop_jacobian_matches_finite_differences(kind, pair, seed):
    model = _model()
    data = model.createData()
    q = _random_q(model, seed)
    fids = tuple(model.getFrameId(n) for n in pair)
    loop = LOOP_CLASSES[kind]("L", pair, fids)
    jac = _jacobian(loop, model, data, q)
    h = 1e-6
    fd = np.zeros_like(jac)
    for i in range(model.nv):
        e = np.zeros(model.nv)
        e[i] = h
        rp = _residual(loop, model, data, pin.integrate(model, q, e))
        rm = _residual(loop, model, data, pin.integrate(model, q, -e))
        fd[:, i] = (rp - rm) / (2 * h)
    assert jac.shape == (loop.size, model.nv)
    # central differences: truncation O(h^2), rounding O(eps / h)
    np.testing.assert_allclose(jac, fd, atol=2e-8, rtol=0)
    assert np.abs(jac).max() > 0.05  # not a trivially zero Jacobian


def test_point_loop_jacobian_matches_pinocchio_rigid_constraint():
    """Cross-check with Pinocchio's own RigidConstraintModel (CONTACT_3D, LOCAL_WORLD_ALIGNED).

    calc() must run on the very data object held by the StdVec passed to
    getConstraintsJacobian (appending copies it); its 3D Jacobian in LOCAL_WORLD_ALIGNED
    is J_a - J_b, ours J_b - J_a.
    """
    model = _model()
    data = model.createData()
    q = _random_q(model, 7)
    fa, fb = model.getFrameId("pa"), model.getFrameId("pb")
    loop = LOOP_CLASSES["point"]("L", ("pa", "pb"), (fa, fb))
    ours = _jacobian(loop, model, data, q)
    fra, frb = model.frames[fa], model.frames[fb]
    cm = pin.RigidConstraintModel(
        pin.ContactType.CONTACT_3D,
        model,
        fra.parentJoint,
        fra.placement,
        frb.parentJoint,
        frb.placement,
        pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
    )
    models = pin.StdVec_RigidConstraintModel()
    models.append(cm)
    datas = pin.StdVec_RigidConstraintData()
    datas.append(cm.createData())
    pin.computeJointJacobians(model, data, q)
    models[0].calc(model, data, datas[0])
    theirs = pin.getConstraintsJacobian(model, data, models, datas)
    np.testing.assert_allclose(theirs, -ours, atol=1e-12)


@pytest.mark.parametrize("kind", sorted(LOOP_CLASSES))
def test_one_definition_serves_one_and_many_configurations(kind):
    """The same class evaluated on stacked frames (N, ...) gives, sample by sample, what it
    gives on one configuration's frames: the batched kinematics has no loop maths of its own."""
    model = _model()
    data = model.createData()
    fids = (model.getFrameId("pa"), model.getFrameId("pb"))
    loop = LOOP_CLASSES[kind]("L", ("pa", "pb"), fids)
    singles = [_frames(loop, model, data, _random_q(model, s)) for s in range(6)]
    stacked = [np.array([f[0][i] for f in singles]) for i in range(4)]
    d = np.array([f[1] for f in singles])
    res = loop.residual(*stacked)
    jac = loop.jacobian(stacked[0], stacked[2], d)
    assert res.shape == (6, loop.size) and jac.shape == (6, loop.size, model.nv)
    for k, (frames, dk) in enumerate(singles):
        np.testing.assert_allclose(res[k], loop.residual(*frames), atol=1e-15)
        np.testing.assert_allclose(jac[k], loop.jacobian(frames[0], frames[2], dk), atol=1e-15)


def test_frame_loop_residual_near_pi_matches_pinocchio():
    """log3 of a relative rotation a hair below pi: accurate (the axis from the symmetric part
    of R), as pin.log3 is."""
    loop = LOOP_CLASSES["frame"]("L", ("pa", "pb"), (1, 2))
    ra = pin.rpy.rpyToMatrix(0.2, -0.1, 0.3)
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    for gap in (1e-2, 1e-4, 1e-7):
        rb = ra @ pin.exp3((np.pi - gap) * axis)
        # stacked (the batched route's numpy log3, not pin.log3)
        ours = loop.residual(ra[None], np.zeros((1, 3)), rb[None], np.zeros((1, 3)))[0, 3:]
        np.testing.assert_allclose(ours, pin.log3(ra.T @ rb), atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(ours), np.pi - gap, atol=1e-12)
