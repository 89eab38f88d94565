"""Mechanisms composed of several URDFs (spec/compose.py, spec/packages.py) and locked joints
(model_edit.lock_joints through the model builder): names prefixed, parts placed, package://
URLs found, mimic joints refused unless locked, the bundled dual_panda."""

from __future__ import annotations

import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest
import yaml

import pkmtorque as pk
from conftest import URDF, fd_actuation
from pkmtorque.spec import compose_urdf, read_any
from pkmtorque.spec.packages import resolve_package
from spec_files import BASE, line_of, load_fails

PANDA = "package://example-robot-data/robots/panda_description/urdf/panda.urdf"


def _write(tmp_path, data: dict):
    shutil.copy(URDF / "2rrr.urdf", tmp_path / "2rrr.urdf")
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _two_2rrr(tmp_path, **second):
    """Two 2-RRRs side by side: the first as bundled, the second prefixed and moved."""
    parts = [{"file": "2rrr.urdf"}, {"file": "2rrr.urdf", "prefix": "b_", **second}]
    data = {**BASE, "urdf": parts}
    return _write(tmp_path, data)


def test_parts_are_prefixed_and_placed(tmp_path, rrr2):
    xyz, rpy = [0.5, -0.2, 0.1], [0.1, -0.2, 0.3]
    path = _two_2rrr(tmp_path, xyz=xyz, rpy=rpy)
    mech = pk.load(path)
    model = mech.model
    assert model.nq == 2 * rrr2.nq
    assert model.existJointName("A") and model.existJointName("b_A")
    assert model.existFrame("b_bar_end") and model.existFrame("b_weld")
    # the second 2-RRR has no loop and no actuator: its 5 joints are idle
    assert (mech.mobility, mech.idle, mech.dof) == (rrr2.mobility + 5, 5, rrr2.dof)
    # every frame of the second sits at xyz/rpy times the original's placement
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    names = rrr2.model.names[1:]
    q1, q2 = (
        np.array([q[model.joints[model.getJointId(p + n)].idx_q] for n in names])
        for p in ("", "b_")
    )
    place = pin.SE3(pin.rpy.rpyToMatrix(*rpy), np.array(xyz))
    for frame in ("bar_end", "fore_r_tip", "arm_l"):
        a = mech.frame_placement(q, "b_" + frame)
        b = place * rrr2.frame_placement(q2, frame)
        np.testing.assert_allclose(a.homogeneous, b.homogeneous, atol=1e-12)
        np.testing.assert_allclose(
            mech.frame_placement(q, frame).homogeneous,
            rrr2.frame_placement(q1, frame).homogeneous,
            atol=1e-12,
        )


def test_a_part_fixed_to_a_link_of_an_earlier_part(tmp_path, rrr2):
    path = _two_2rrr(tmp_path, parent="bar", xyz=[0.075, 0, 0.01])
    mech = pk.load(path)
    q = pin.neutral(mech.model)
    a = mech.frame_placement(q, "b_base")
    b = mech.frame_placement(q, "bar") * pin.SE3(np.eye(3), np.array([0.075, 0, 0.01]))
    np.testing.assert_allclose(a.homogeneous, b.homogeneous, atol=1e-12)
    path = _two_2rrr(tmp_path, parent="barr")
    e = load_fails(
        path, pk.MechanismFileError, "urdf[1].parent", "'barr' is not a link of an earlier part"
    )
    assert e.line == line_of(path, "parent: barr") and "bar" in e.valid


def test_names_two_parts_share_are_refused(tmp_path):
    path = _write(
        tmp_path, {**BASE, "urdf": [{"file": "2rrr.urdf"}, {"file": "2rrr.urdf", "prefix": "x"}]}
    )
    assert pk.load(path).model.existJointName("xA")
    path = _write(tmp_path, {**BASE, "urdf": ["2rrr.urdf", {"file": "2rrr.urdf", "prefix": ""}]})
    load_fails(
        path, pk.MechanismFileError, "urdf[1].prefix", "prefix '' is used by an earlier part"
    )


def test_merged_urdf_is_xml_with_absolute_meshes(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "m.stl").write_text("solid m\nendsolid m\n")
    text = (
        (URDF / "2rrr.urdf")
        .read_text()
        .replace(
            "</link>",
            '<visual><geometry><mesh filename="meshes/m.stl"/></geometry></visual></link>',
            1,
        )
    )
    (tmp_path / "r.urdf").write_text(text)
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump({**BASE, "urdf": [{"file": "r.urdf", "prefix": "p_"}]}))
    comp = compose_urdf(read_any(path))
    root = ET.fromstring(comp.xml)
    meshes = [m.get("filename") for m in root.iter("mesh")]
    assert meshes == [str((tmp_path / "meshes" / "m.stl").resolve())]
    assert {el.get("name") for el in root.findall("link")} >= {"world", "p_base", "p_bar"}
    weld = next(j for j in root.findall("joint") if j.get("name") == "p_weld")
    assert (weld.find("parent").get("link"), weld.find("child").get("link")) == ("world", "p_base")


def test_package_urls_resolve_like_the_viewers(tmp_path, monkeypatch):
    pkg = tmp_path / "ros" / "my_robot" / "urdf"
    pkg.mkdir(parents=True)
    shutil.copy(URDF / "2rrr.urdf", pkg / "r.urdf")
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    assert resolve_package("package://my_robot/urdf/r.urdf", tmp_path) == pkg / "r.urdf"
    path = _write(tmp_path, {**BASE, "urdf": [{"file": "package://my_robot/urdf/r.urdf"}]})
    assert pk.load(path).nq == 5
    # example-robot-data's own data, installed with its wheel
    found = resolve_package(PANDA, tmp_path)
    assert found is not None and found.name == "panda.urdf"


def test_an_unlocked_mimic_joint_is_named_with_the_fix(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(
        yaml.safe_dump(
            {"urdf": [{"file": PANDA}], "actuated": ["panda_joint1"], "locked": {}},
            sort_keys=False,
        )
    )
    e = load_fails(path, pk.MechanismFileError, "joint 'panda_finger_joint2' is a mimic joint")
    assert "(it follows 'panda_finger_joint1')" in e.detail
    assert "locked: {panda_finger_joint2: 0.0}" in e.detail and e.key == "urdf[0]"


def test_mimic_joints_of_a_single_urdf_can_be_locked(tmp_path):
    text = (URDF / "2rrr.urdf").read_text()
    at = text.index('<joint name="F"')
    end = text.index("</joint>", at)
    (tmp_path / "2rrr.urdf").write_text(text[:end] + '<mimic joint="E"/>' + text[end:])
    data = {**BASE, "actuated": ["A", "E", "B"], "locked": {"F": -1.79336191950672}}
    data["seed"] = {k: v for k, v in BASE["seed"].items() if k != "F"}
    data["end_effector"] = {"frame": "tool", "task": ["x", "y"]}
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    mech = pk.load(path)
    assert not mech.model.existJointName("F") and mech.nq == 4
    assert (mech.mobility, mech.dof, mech.redundancy) == (2, 2, 1)


def test_locked_joints(tmp_path, rrr2):
    data = {**BASE, "actuated": ["A", "B", "F"], "locked": {"E": 1.79}}
    data["seed"] = {k: v for k, v in BASE["seed"].items() if k != "E"}
    data["end_effector"] = {"frame": "tool", "task": ["x", "y"]}
    mech = pk.load(_write(tmp_path, data))
    assert not mech.model.existJointName("E") and mech.nq == rrr2.nq - 1
    assert (mech.mobility, mech.dof) == (2, 2)
    # the locked value is applied: the left forearm sits at E = 1.79 for every A
    q = mech.q0
    ref = rrr2.q_from_mapping({**rrr2.q_mapping(rrr2.q0), "A": mech.q_mapping(q)["A"], "E": 1.79})
    np.testing.assert_allclose(
        mech.frame_placement(q, "fore_l").homogeneous,
        rrr2.frame_placement(ref, "fore_l").homogeneous,
        atol=1e-12,
    )
    assert mech.describe()["locked"] == {"E": 1.79}


@pytest.mark.parametrize(
    "changes,exc,fragments",
    [
        ({"locked": {"Q": 0.0}}, pk.NameNotFound, ("locked.Q", "unknown joint 'Q'")),
        ({"locked": {"E": [0.1, 0.2]}}, pk.MechanismFileError, ("locked.E", "takes 1 value")),
        (
            {"locked": {"E": 0.1}, "seed": {"A": 0.67}},
            pk.MechanismFileError,
            ("actuated[1]", "joint 'E' is locked"),
        ),
    ],
)
def test_locked_errors(tmp_path, changes, exc, fragments):
    load_fails(_write(tmp_path, {**BASE, **changes}), exc, *fragments)


def test_a_locked_joint_takes_no_seed(tmp_path):
    data = {**BASE, "actuated": ["A", "B", "F"], "locked": {"E": 1.79}}
    e = load_fails(_write(tmp_path, data), pk.InputError, "seed.E", "joint 'E' is locked")
    assert e.location.endswith(f":{line_of(tmp_path / 'm.yaml', '  E:')}")


@pytest.fixture(scope="module")
def dual_panda():
    return pk.load("dual_panda")


def test_dual_panda_structure(dual_panda):
    m = dual_panda
    assert (m.nv, m.mobility, m.idle, m.dof, m.redundancy) == (18, 6, 0, 6, 6)
    assert m.spec.parts[0].source == PANDA and m.spec.parts[0].prefix == "l_"
    for side in "lr":
        assert not m.model.existJointName(f"{side}_panda_joint3")
        assert not m.model.existJointName(f"{side}_panda_finger_joint2")
    m.check_joint_limits(m.q0, "assembled seed")
    assert np.abs(m.loop_residual(m.q0)).max() < 1e-10


def test_dual_panda_j_matches_finite_differences(dual_panda):
    """Positions of the box: central differences of ik for the force rows."""
    m = dual_panda
    pose = m.pose(m.q0) + np.array([0.01, -0.02, 0.01, 0.0, 0.0, 0.0])
    q = m.ik(pose)
    j = m.actuation_matrix(q)
    fd = fd_actuation(m, pose, q)
    np.testing.assert_allclose(j[:3], fd[:3], atol=1e-6 * np.abs(j).max())


def test_dual_panda_symmetric_seed_shares_the_load(dual_panda):
    m = dual_panda
    j = m.actuation_matrix(m.q0)
    d = pk.distribute(j, [0, 0, -20.0, 0, 0, 0])
    np.testing.assert_allclose(np.abs(d.tau[:6]), np.abs(d.tau[6:]), atol=1e-9)
    np.testing.assert_allclose(j @ d.tau, [0, 0, -20.0, 0, 0, 0], atol=1e-9)


def test_a_redundant_arm_left_free_is_told_to_lock_a_joint(tmp_path, dual_panda):
    data = yaml.safe_load((URDF / "dual_panda.yaml").read_text())
    shutil.copy(URDF / "dual_panda_box.urdf", tmp_path)
    del data["locked"]["l_panda_joint3"]
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    e = load_fails(path, pk.MechanismFileError, "6 task coordinates", "7 degrees of freedom")
    assert "self-motion" in e.detail and "locked: {l_panda_joint" in e.detail
