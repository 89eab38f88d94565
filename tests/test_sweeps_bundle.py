"""The mechanism shipped as text (sweeps/bundle.py): everything a worker needs, nothing of the
user's disk; rebuilt elsewhere it is the same mechanism."""

from __future__ import annotations

import pickle
import shutil

import numpy as np
import pytest

import pkmtorque as pk
from conftest import DATA, URDF
from pkmtorque.errors import InputError
from pkmtorque.spec import read_any
from pkmtorque.sweeps import MechanismBundle

XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'


def test_the_bundled_2rrr_param_ships_two_texts():
    mech = pk.load("2rrr_param")
    b = MechanismBundle.from_spec(mech.spec)
    assert b.entry == "2rrr_param.yaml"
    assert dict(b.files) == {
        "2rrr_param.yaml": (URDF / "2rrr_param.yaml").read_text(),
        "2rrr.urdf.xacro": (URDF / "2rrr.urdf.xacro").read_text(),
    }
    assert b.packages == () and len(b.digest) == 64 and b.size > 1000
    assert str(URDF) not in repr(b.files)  # no path of the user's disk inside


def test_rebuilt_after_the_originals_are_gone(tmp_path):
    """Copy the files, bundle them, delete them: the bundle still builds the mechanism, the
    same as the original with the same arguments."""
    for f in ("2rrr_param.yaml", "2rrr.urdf.xacro"):
        shutil.copy(URDF / f, tmp_path / f)
    spec = read_any(tmp_path / "2rrr_param.yaml")
    bundle = pickle.loads(pickle.dumps(MechanismBundle.from_spec(spec)))
    shutil.rmtree(tmp_path)
    args = {"l1": 0.21, "b": 0.16}
    rebuilt = bundle.load(args)
    assert not str(rebuilt.spec.path).startswith(str(tmp_path))
    assert bundle.folder() == rebuilt.spec.path.parent  # written once per process
    ref = pk.load("2rrr_param", args=args)
    pose = [0.07, 0.26, 0.05]
    assert np.allclose(
        rebuilt.actuation_matrix(rebuilt.ik(pose)), ref.actuation_matrix(ref.ik(pose))
    )
    assert rebuilt.spec.xacro.args == ref.spec.xacro.args


def test_includes_and_packages_travel_with_it(tmp_path, monkeypatch):
    """A xacro file under a package that includes a file of another package (found on
    ROS_PACKAGE_PATH): both files and both package folders are shipped, and found again
    where the bundle is rebuilt, with no ROS_PACKAGE_PATH there."""
    share = tmp_path / "share" / "macros" / "urdf"
    share.mkdir(parents=True)
    (share / "len.xacro").write_text(
        f'<robot {XACRO_NS}><xacro:property name="extra" value="0.05"/></robot>'
    )
    robot = tmp_path / "ws" / "mypkg"
    robot.mkdir(parents=True)
    text = (URDF / "2rrr.urdf.xacro").read_text()
    text = text.replace(
        '<xacro:property name="rho"',
        '<xacro:include filename="$(find macros)/urdf/len.xacro"/>\n'
        '  <xacro:include filename="$(find mypkg)/inc.xacro"/>\n  <xacro:property name="rho"',
    )
    text = text.replace('x="$(arg b)"/>', "x=\"${float(xacro.arg('b')) + extra + offset}\"/>")
    (robot / "robot.urdf.xacro").write_text(text)
    (robot / "inc.xacro").write_text(
        f'<robot {XACRO_NS}><xacro:property name="offset" value="-0.05"/></robot>'
    )
    yaml_text = (
        (URDF / "2rrr_param.yaml").read_text().replace("2rrr.urdf.xacro", "robot.urdf.xacro")
    )
    (robot / "m.yaml").write_text(yaml_text)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "share"))
    spec = read_any(robot / "m.yaml")
    assert set(spec.xacro.packages) == {"macros", "mypkg"}
    bundle = MechanismBundle.from_spec(spec)
    assert sorted(f for f, _ in bundle.files) == [
        "share/macros/urdf/len.xacro",
        "ws/mypkg/inc.xacro",
        "ws/mypkg/m.yaml",
        "ws/mypkg/robot.urdf.xacro",
    ]
    assert dict(bundle.packages) == {"macros": "share/macros", "mypkg": "ws/mypkg"}
    monkeypatch.delenv("ROS_PACKAGE_PATH")
    shutil.rmtree(tmp_path)
    rebuilt = bundle.load({"b": 0.17})
    b_joint = rebuilt.model.jointPlacements[rebuilt.model.getJointId("B")]
    assert np.isclose(b_joint.translation[0], 0.17)  # 0.17 + 0.05 - 0.05
    assert rebuilt.spec.xacro.packages["macros"].is_relative_to(bundle.folder())


def test_a_mechanism_built_in_code_cannot_be_shipped():
    spec = read_any(URDF / "2rrr_param.yaml")
    spec.path = None
    with pytest.raises(InputError, match="load it from a file"):
        MechanismBundle.from_spec(spec)


def test_paths_outside_the_bundle_are_refused():
    bad = MechanismBundle("x", "../m.yaml", (("../m.yaml", "a"),), digest="d" * 64)
    with pytest.raises(InputError, match="outside the bundle"):
        bad.folder()


def test_a_gepetto_or_plain_urdf_mechanism_is_shipped_too():
    b = MechanismBundle.from_spec(read_any(DATA / "rpr4.yaml"))
    assert sorted(f for f, _ in b.files) == ["rpr4.urdf", "rpr4.yaml"]
    m = b.load()
    assert m.name == "planar 4-RPR" and m.mobility == 3
