"""Edits of a Pinocchio model (model_edit.py): Gepetto's joint conversions, checked by forward
kinematics against the joints they stand for, and locked joints."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pkmtorque.model_edit import convert_joints, lock_joints

URDF = """<robot name="chain">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="2.5" effort="3" velocity="4"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0.1" rpy="0.2 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="l2"/><child link="tip"/><origin xyz="0.2 0.05 0"/>
  </joint>
</robot>
"""


@pytest.fixture(scope="module")
def chain():
    return pin.buildModelFromXML(URDF)


def _tip(model, q):
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId("tip")]


def _rot(axis: str, angle: float) -> np.ndarray:
    return pin.AngleAxis(angle, np.eye(3)["XYZ".index(axis)]).matrix()


def _expected(chain, a1, rot):
    """tip = j1 placement * Rz(a1) * j2 placement * rot * tip offset."""
    data = chain.createData()
    q = pin.neutral(chain)
    q[0] = a1
    pin.forwardKinematics(chain, data, q)
    j2 = data.oMi[1] * chain.jointPlacements[2]
    return j2 * pin.SE3(rot, np.zeros(3)) * chain.frames[chain.getFrameId("tip")].placement


def test_spherical(chain):
    m = convert_joints(chain, {"j2": "SPHERICAL"})
    assert m.joints[m.getJointId("j2")].shortname() == "JointModelSpherical"
    assert (m.nq, m.nv) == (5, 4)
    rot = pin.rpy.rpyToMatrix(0.3, -0.4, 0.5)
    q = np.concatenate([[0.7], pin.Quaternion(rot).coeffs()])
    np.testing.assert_allclose(
        _tip(m, q).homogeneous, _expected(chain, 0.7, rot).homogeneous, atol=1e-12
    )


@pytest.mark.parametrize("word", ["UJOINT_ZX", "UJOINT_XY", "UJOINT_YZ"])
def test_universal(chain, word):
    a, b = word[-2], word[-1]
    m = convert_joints(chain, {"j2": word})
    assert not m.existJointName("j2")
    ja, jb = m.getJointId(f"j2_{a}"), m.getJointId(f"j2_{b}")
    assert m.parents[jb] == ja and m.joints[ja].shortname() == f"JointModelR{a}"
    assert m.frames[m.getFrameId("tip")].parentJoint == jb
    assert m.existFrame(f"j2_{a}") and m.existFrame(f"j2_{b}")
    q = np.array([0.7, 0.3, -0.8])
    np.testing.assert_allclose(
        _tip(m, q).homogeneous,
        _expected(chain, 0.7, _rot(a, 0.3) @ _rot(b, -0.8)).homogeneous,
        atol=1e-12,
    )


def test_fixed_and_the_limits_kept(chain):
    m = convert_joints(chain, {"j2": "FIXED"})
    assert not m.existJointName("j2") and m.existFrame("j2") and m.nq == 1
    np.testing.assert_allclose(
        _tip(m, np.array([0.7])).homogeneous,
        _expected(chain, 0.7, np.eye(3)).homogeneous,
        atol=1e-12,
    )
    s = convert_joints(chain, {"j2": "SPHERICAL"})
    assert (s.lowerPositionLimit[0], s.upperPositionLimit[0]) == (-1.5, 2.5)
    assert s.upperEffortLimit[0] == 3 and s.upperVelocityLimit[0] == 4


def test_nothing_to_convert_is_the_same_model(chain):
    assert convert_joints(chain, {}) is chain


def test_lock_joints(chain):
    m = lock_joints(chain, {"j1": 0.4})
    assert not m.existJointName("j1") and m.nq == 1
    q = np.array([0.25])
    ref = np.array([0.4, 0.25])
    np.testing.assert_allclose(_tip(m, q).homogeneous, _tip(chain, ref).homogeneous, atol=1e-12)
    assert lock_joints(chain, {}) is chain
