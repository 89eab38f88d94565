"""Gepetto's whole example-parallel-robots collection (vendored, BSD-3) against Gepetto's own
loader: every robot whose loops Gepetto's loader closes loads here with the same nv,
constraint rank and mobility, its joints named as Gepetto's loader names them; the rank is
also checked with Pinocchio's own constraint models, independently of pkmtorque's loops.

The reference (``gepetto_reference.json``) was measured by ``tools/gepetto_reference.py``,
which runs Gepetto's ``completeRobotLoader`` and ``closedLoopMountProximal``; see the README
beside it."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from conftest import PEERS

REFERENCE = json.loads((PEERS / "gepetto_reference.json").read_text())["robots"]
CLOSED = sorted(name for name, r in REFERENCE.items() if r.get("closed"))
VENDORED = [name for name in CLOSED if (PEERS / name / "robot.yaml").is_file()]


def _load(name: str, **kw) -> pk.Mechanism:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", pk.PkmWarning)  # disney_robot's ignored names
        return pk.load(PEERS / name / "robot.yaml", **kw)


@pytest.fixture(scope="module")
def robots():
    return {name: _load(name) for name in VENDORED}


def test_every_robot_gepetto_closes_is_vendored():
    assert VENDORED == CLOSED and len(CLOSED) == 15


@pytest.mark.parametrize("name", VENDORED)
def test_same_structure_as_gepettos_loader(robots, name):
    ref, mech = REFERENCE[name], robots[name]
    assert mech.nv == ref["nv"]
    assert mech.analysis.constraint_rank == ref["constraint_rank"]
    assert mech.mobility == ref["mobility"]
    assert np.abs(mech.loop_residual(mech.q0)).max() < 1e-9


@pytest.mark.parametrize("name", VENDORED)
def test_joints_named_as_gepettos_loader_names_them(robots, name):
    """The same joints, but where Gepetto's loader merged three concurrent massless revolute
    joints ``X_rev0``, ``X_rev1``, ``X_rev2`` into one spherical joint ``X_rev2`` (its
    ``simplifyModel``): pkmtorque keeps the URDF's three (same mobility, see above)."""
    ours, theirs = set(robots[name].model.names[1:]), set(REFERENCE[name]["joints"])
    assert theirs <= ours
    extra = ours - theirs
    assert all(n.endswith(("_rev0", "_rev1")) for n in extra), sorted(extra)
    assert {n[: -len("_rev0")] + "_rev2" for n in extra} <= theirs


@pytest.mark.parametrize("name", VENDORED)
def test_rank_by_pinocchios_constraint_models(robots, name):
    """The loop Jacobian's rank and closure at q0 seen by Pinocchio's RigidConstraintModel
    (the model Gepetto's loader builds its constraints with), not by pkmtorque's loops."""
    mech = robots[name]
    model, data = mech.model, mech.model.createData()
    cms = []
    for lp in mech.loops:
        fa, fb = model.frames[lp.fid_a], model.frames[lp.fid_b]
        kind = pin.ContactType.CONTACT_3D if lp.type == "point" else pin.ContactType.CONTACT_6D
        cms.append(
            pin.RigidConstraintModel(
                kind,
                model,
                fa.parentJoint,
                fa.placement,
                fb.parentJoint,
                fb.placement,
                pin.ReferenceFrame.LOCAL,
            )
        )
    cds = [cm.createData() for cm in cms]
    pin.computeJointJacobians(model, data, mech.q0)
    jac, res = [], []
    for cm, cd in zip(cms, cds):
        cm.calc(model, data, cd)
        jac.append(pin.getConstraintJacobian(model, data, cm, cd))
        res.append(
            cd.c1Mc2.translation if cm.type == pin.ContactType.CONTACT_3D else pin.log6(cd.c1Mc2).np
        )
    s = np.linalg.svd(np.vstack(jac), compute_uv=False)
    assert int(np.sum(s > 1e-9 * max(1.0, s[0]))) == mech.analysis.constraint_rank
    assert np.abs(np.concatenate(res)).max() < 1e-8


@pytest.mark.parametrize("name", VENDORED)
def test_assembled_seed_inside_the_limits_and_near_it(robots, name):
    mech = robots[name]
    mech.check_joint_limits(mech.q0, "assembled seed")  # raises if not
    limited = {lim.iq for lim in mech.joint_limits}
    for jid in range(1, mech.model.njoints):
        jm = mech.model.joints[jid]
        if (
            jm.shortname() in ("JointModelRX", "JointModelRY", "JointModelRZ")
            and jm.idx_q not in limited
        ):
            d = mech.q0[jm.idx_q] - mech.q_seed[jm.idx_q]
            assert -np.pi < d <= np.pi, mech.model.names[jid]


def test_kangaroo_is_refused_like_gepettos_mount_fails():
    assert not REFERENCE["kangaroo_like"]["closed"]
    with pytest.raises(pk.AssemblyError, match="cannot close the loops from the seed") as err:
        _load("kangaroo_like")
    assert err.value.loop and err.value.residual > 1e-3


def test_conversions_of_battobot_and_digit(robots):
    """SPHERICAL and UJOINT_ZY / UJOINT_YZ (battobot), UJOINT_XY (digit), FIXED (digit 6D)."""
    m = robots["battobot_6d"].model
    sph = m.joints[m.getJointId("left_spherical_foot_1")]
    assert sph.shortname() == "JointModelSpherical"
    a, b = m.getJointId("left_spherical_ankle_1_Z"), m.getJointId("left_spherical_ankle_1_Y")
    assert (m.joints[a].shortname(), m.joints[b].shortname()) == ("JointModelRZ", "JointModelRY")
    assert m.parents[b] == a and not m.existJointName("left_spherical_ankle_1")
    a = m.getJointId("free_knee_left_Y")
    assert m.joints[m.getJointId("free_knee_left_Z")].shortname() == "JointModelRZ"
    assert m.joints[a].shortname() == "JointModelRY"
    d = robots["digit_like_2legs"].model
    assert d.joints[d.getJointId("spherical_free_knee_X")].shortname() == "JointModelRX"
    fixed = robots["digit_like_2legs_6D"].model
    name = "foot_part_toe_b_1/2_2_rev2"
    assert not fixed.existJointName(name) and fixed.existFrame(name)


def test_names_the_urdf_lacks_warn_as_gepetto_ignores_them():
    with pytest.warns(pk.PkmWarning, match=r"joint_name: 1 joint the URDF does not have") as rec:
        mech = pk.load(PEERS / "disney_robot" / "robot.yaml")
    message = str(rec[0].message)
    assert "robot.yaml:" in message and "\n" not in message
    assert mech.mobility == REFERENCE["disney_robot"]["mobility"]
