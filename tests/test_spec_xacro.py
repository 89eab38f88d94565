"""Parametric mechanisms (spec/xacro.py): a ``urdf:`` naming a xacro file, expanded with the
``xacro`` package, its arguments from ``args:``, the API's ``args`` and ``--arg``."""

from __future__ import annotations

import shutil
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pinocchio as pin
import pytest
import yaml

import pkmtorque as pk
from conftest import URDF
from pkmtorque.cli import main
from pkmtorque.errors import InputError, MechanismFileError, NameNotFound
from pkmtorque.spec import read_any
from pkmtorque.spec.xacro import (
    XacroWarning,
    arg_text,
    expand,
    find_package,
    is_xacro,
    parse_arg_items,
)

PARAM = URDF / "2rrr_param.yaml"
XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'


def _copy_param(tmp_path, **changes):
    """The bundled parametric 2-RRR's YAML (keys changed, ``None`` drops one) beside a copy
    of its xacro file; returns the YAML's path."""
    shutil.copy(URDF / "2rrr.urdf.xacro", tmp_path / "2rrr.urdf.xacro")
    spec = {**yaml.safe_load(PARAM.read_text()), **changes}
    spec = {k: v for k, v in spec.items() if v is not None}
    path = tmp_path / "p.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


# ------------------------------------------------------------------ the bundled 2-RRR
def test_defaults_are_the_bundled_2rrr_exactly(rrr2):
    """The xacro file at its defaults is the hand-generated 2rrr.urdf: same joints, placements
    and inertias, same j at every pose."""
    mech = pk.load("2rrr_param")
    assert mech.spec.xacro is not None and mech.spec.model_file.name == "2rrr.urdf.xacro"
    a, b = rrr2.model, mech.model
    assert list(a.names) == list(b.names)
    for k in range(a.njoints):
        assert np.allclose(a.jointPlacements[k].homogeneous, b.jointPlacements[k].homogeneous)
        assert np.allclose(a.inertias[k].toDynamicParameters(), b.inertias[k].toDynamicParameters())
    assert (mech.mobility, mech.dof, mech.redundancy) == (rrr2.mobility, rrr2.dof, 1)
    for pose in ([0.08, 0.26, 0.1], [0.075, 0.25, 0.0], [0.05, 0.28, -0.1]):
        qa, qb = rrr2.ik(pose), mech.ik(pose)
        assert np.allclose(qa, qb, atol=1e-12)
        assert np.allclose(rrr2.actuation_matrix(qa), mech.actuation_matrix(qb), atol=1e-12)


def test_lengths_move_the_joints_as_a_hand_computation_says():
    """l1 and b place E and B where plane geometry puts them, at the seed's angles."""
    mech = pk.load("2rrr_param", args={"l1": 0.25, "b": 0.17, "l3": 0.12})
    q = mech.q0
    pin.forwardKinematics(mech.model, mech.data, q)
    a = q[mech.model.joints[mech.model.getJointId("A")].idx_q]
    e = mech.data.oMi[mech.model.getJointId("E")].translation
    assert np.allclose(e[:2], [0.25 * np.cos(a), 0.25 * np.sin(a)], atol=1e-12)
    assert np.allclose(mech.data.oMi[mech.model.getJointId("B")].translation, [0.17, 0, 0])
    # the tool sits at the middle of the 0.12 m bar
    tool = mech.frame_placement(q, "tool").translation
    c = mech.data.oMi[mech.model.getJointId("C")].translation
    assert np.isclose(np.linalg.norm(tool - c), 0.06, atol=1e-12)


def test_the_seed_assembles_another_design_in_the_same_working_mode():
    base = pk.load("2rrr_param")
    other = pk.load("2rrr_param", args={"l1": 0.21, "l4": 0.19})
    assert np.abs(other.loop_residual(other.q0)).max() < 1e-9
    # the same working mode: every joint near the nominal one, legs still crossed
    assert np.abs(other.q0 - base.q0).max() < 0.2


def test_a_design_that_cannot_close_its_loop_is_an_assembly_error():
    with pytest.raises(pk.AssemblyError) as info:
        pk.load("2rrr_param", args={"l3": 1.0})  # the bar longer than the legs reach
    assert "\n" not in str(info.value) and "cannot close" in str(info.value)


# ------------------------------------------------------------------ where values come from
def test_priority_defaults_then_yaml_then_caller(tmp_path):
    path = _copy_param(tmp_path, args={"l1": 0.21, "b": 0.16})
    spec = read_any(path, {"l1": 0.23})
    assert spec.xacro.args == {
        "l1": "0.23",
        "l2": "0.2",
        "l3": "0.15",
        "l4": "0.2",
        "l5": "0.2",
        "b": "0.16",
    }
    assert set(spec.xacro.given) == {"l1", "b"}
    assert '<cylinder length="0.23" radius="0.004"/>' in spec.xacro.xml


def test_values_written_at_full_precision():
    assert arg_text(0.1 + 0.2) == "0.30000000000000004"
    assert float(arg_text(np.float64(1) / 3)) == 1 / 3
    assert arg_text(True) == "true" and arg_text(3) == "3" and arg_text("a b") == "a b"
    for bad in (float("nan"), float("inf"), [1, 2], None, "a\nb"):
        with pytest.raises(InputError) as info:
            arg_text(bad, "args.l1")
        assert info.value.key == "args.l1"


def test_unknown_argument_in_the_yaml_at_its_line(tmp_path):
    path = _copy_param(tmp_path, args={"l1": 0.2, "l9": 0.3})
    with pytest.raises(MechanismFileError) as info:
        pk.load(path)
    e = info.value
    assert e.key == "args.l9" and e.line is not None and e.path == str(path)
    assert "unknown xacro argument 'l9' (valid: l1, l2, l3, l4, l5, b)" in str(e)
    assert e.valid == ["l1", "l2", "l3", "l4", "l5", "b"]


def test_unknown_argument_from_the_caller():
    with pytest.raises(NameNotFound) as info:
        pk.load("2rrr_param", args={"L1": 0.2})
    e = info.value
    assert e.key == "args" and e.name == "L1" and "l1" in e.valid
    assert str(e).startswith(str(URDF / "2rrr.urdf.xacro"))


def test_args_for_a_plain_urdf_are_refused(tmp_path):
    shutil.copy(URDF / "2rrr.urdf", tmp_path / "2rrr.urdf")
    spec = {**yaml.safe_load((URDF / "2rrr.yaml").read_text()), "args": {"l1": 0.2}}
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(spec))
    with pytest.raises(MechanismFileError) as info:
        pk.load(path)
    assert info.value.key == "args" and "not one" in str(info.value)
    with pytest.raises(InputError) as info:
        pk.load("2rrr", args={"l1": 0.2})
    assert info.value.key == "args" and "2rrr.urdf is not one" in str(info.value)
    with pytest.raises(InputError) as info:
        read_any(URDF / "delta4.yaml", {"l1": 0.2})
    assert info.value.key == "args"


def test_malformed_args_mapping(tmp_path):
    for bad, what in (([0.2], "expected a mapping"), ({"l1": [1, 2]}, "expected a number")):
        path = _copy_param(tmp_path, args=bad)
        with pytest.raises(MechanismFileError) as info:
            pk.load(path)
        assert what in str(info.value) and info.value.line is not None


def test_a_xacro_file_alone_is_refused():
    with pytest.raises(MechanismFileError) as info:
        pk.load(URDF / "2rrr.urdf.xacro")
    assert "YAML sidecar" in str(info.value)


def test_is_xacro():
    assert is_xacro("a/robot.urdf.xacro") and is_xacro("r.XACRO")
    assert not is_xacro("robot.urdf") and not is_xacro("xacro.yaml")


# ------------------------------------------------------------------ xacro's own features
def _write(folder, name, body):
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f'<?xml version="1.0"?>\n<robot name="r" {XACRO_NS}>\n{body}\n</robot>\n')
    return path


ROD = """<link name="a"/><link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/>
<origin xyz="${L} 0 0"/><axis xyz="0 0 1"/>
<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"""


def test_include_and_find_in_an_enclosing_package(tmp_path):
    """``$(find mypkg)`` is the enclosing folder named mypkg; includes are recorded."""
    _write(
        tmp_path / "mypkg" / "urdf",
        "props.xacro",
        '<xacro:property name="L" value="${2 * float(xacro.arg(\'l\'))}"/>',
    )
    main_file = _write(
        tmp_path / "mypkg" / "urdf",
        "robot.urdf.xacro",
        '<xacro:arg name="l" default="0.1"/>'
        '<xacro:include filename="$(find mypkg)/urdf/props.xacro"/>' + ROD,
    )
    out = expand(main_file, {"l": 0.3})
    assert '<origin xyz="0.6 0 0"/>' in out.xml
    assert out.includes == ((tmp_path / "mypkg" / "urdf" / "props.xacro").absolute(),)
    assert out.packages == {"mypkg": (tmp_path / "mypkg").resolve()}


def test_find_on_ros_package_path(tmp_path, monkeypatch):
    _write(tmp_path / "share" / "other" / "x", "p.xacro", '<xacro:property name="L" value="7"/>')
    main_file = _write(
        tmp_path / "ws", "r.xacro", '<xacro:include filename="$(find other)/x/p.xacro"/>' + ROD
    )
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "share"))
    assert find_package("other", main_file.parent) == tmp_path / "share" / "other"
    assert '<origin xyz="7 0 0"/>' in expand(main_file).xml
    # a folder given for the package comes first (what a sweep's workers use)
    alt = _write(tmp_path / "alt" / "x", "p.xacro", '<xacro:property name="L" value="9"/>')
    out = expand(main_file, packages={"other": alt.parent.parent})
    assert '<origin xyz="9 0 0"/>' in out.xml


def test_a_missing_package_says_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    path = _write(tmp_path, "r.xacro", '<xacro:include filename="$(find nopkg)/a.xacro"/>')
    with pytest.raises(MechanismFileError) as info:
        expand(path)
    msg = str(info.value)
    assert "\n" not in msg and "no package 'nopkg'" in msg and "ROS_PACKAGE_PATH" in msg


def test_xacro_errors_are_one_line_and_name_the_file(tmp_path):
    cases = {
        "undef.xacro": ('<link name="$(arg nope)"/>', "Undefined substitution argument nope"),
        "expr.xacro": ('<link name="${1/0}"/>', "division by zero"),
        "fatal.xacro": ("${xacro.fatal('l must be positive')}", "l must be positive"),
        "incl.xacro": ('<xacro:include filename="gone.xacro"/>', "gone.xacro"),
    }
    for name, (body, fragment) in cases.items():
        with pytest.raises(MechanismFileError) as info:
            expand(_write(tmp_path, name, body))
        msg = str(info.value)
        assert "\n" not in msg and fragment in msg and name in msg, msg


def test_malformed_xml_with_its_line(tmp_path):
    path = tmp_path / "bad.xacro"
    path.write_text(f'<robot {XACRO_NS}>\n<link name="a">\n</robot>\n')
    with pytest.raises(MechanismFileError) as info:
        expand(path)
    assert info.value.line == 3 and "mismatched tag" in str(info.value)


def test_what_xacro_prints_becomes_a_warning(tmp_path, capfd):
    body = "${xacro.warning('about to be deprecated')}<link name='a'/>"
    path = _write(tmp_path, "w.xacro", body)
    with pytest.warns(XacroWarning, match="about to be deprecated"):
        expand(path)
    assert capfd.readouterr().err == ""


def test_expansions_in_threads_do_not_mix(tmp_path):
    """xacro keeps its state in globals: concurrent expansions each get their own values."""
    path = _write(
        tmp_path,
        "t.xacro",
        '<xacro:arg name="l" default="1"/><xacro:property name="L" value="$(arg l)"/>' + ROD,
    )
    values = [str(k) for k in range(16)]
    barrier = threading.Barrier(4)

    def one(v):
        if int(v) < 4:
            barrier.wait()
        return expand(path, {"l": v}).xml

    with ThreadPoolExecutor(4) as pool:
        outs = list(pool.map(one, values))
    for v, xml in zip(values, outs):
        assert f'<origin xyz="{v} 0 0"/>' in xml


def test_parse_arg_items():
    assert parse_arg_items(["l1=0.2", "name = a=b", "xyz=0 0,1"]) == {
        "l1": "0.2",
        "name": "a=b",
        "xyz": "0 0,1",
    }
    for bad in (["l1"], ["=3"], ["a=1", "a=2"]):
        with pytest.raises(InputError) as info:
            parse_arg_items(bad)
        assert info.value.key == "args"


def test_viewer_draws_the_expanded_lengths():
    from pkmtorque.viz.visuals import urdf_visuals

    mech = pk.load("2rrr_param", args={"l1": 0.25})
    vis = urdf_visuals(mech.spec.model_file, xml=mech.spec.xacro.xml)
    assert vis["arm_l"][0].size == (0.004, 0.25) and vis["fore_l"][0].size == (0.004, 0.2)


# ------------------------------------------------------------------ --arg on the command line
def test_cli_arg_on_every_mechanism_command(capsys):
    import json

    assert main(["info", "2rrr_param", "--arg", "l1=0.21", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["args"]["l1"] == "0.21"
    assert main(["info", "2rrr_param", "--arg", "l1=0.21"]) == 0
    assert "xacro args     l1 = 0.21, l2 = 0.2," in capsys.readouterr().out
    assert main(["jacobian", "2rrr_param", "--arg", "l1=0.21", "--arg", "l4=0.19"]) == 0
    out = capsys.readouterr().out
    assert "sigma_min" in out


def test_cli_arg_changes_the_result(capsys):
    import json

    main(["jacobian", "2rrr_param", "--pose", "0.08,0.26,0.1", "--json"])
    nominal = json.loads(capsys.readouterr().out)
    main(["jacobian", "2rrr_param", "--pose", "0.08,0.26,0.1", "--arg", "l1=0.22", "--json"])
    other = json.loads(capsys.readouterr().out)
    m = pk.load("2rrr_param", args={"l1": 0.22})
    assert np.allclose(other["j"], m.actuation_matrix(m.ik([0.08, 0.26, 0.1])), atol=1e-12)
    assert not np.allclose(other["j"], nominal["j"])


@pytest.mark.parametrize(
    "argv, fragment",
    [
        (["info", "2rrr_param", "--arg", "l9=1"], "--arg: unknown xacro argument 'l9'"),
        (["info", "2rrr_param", "--arg", "l1"], "--arg: expected NAME=VALUE"),
        (["info", "2rrr", "--arg", "l1=0.2"], "--arg: arguments are for a xacro model file"),
    ],
)
def test_cli_arg_errors(argv, fragment, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1


def test_cli_arg_that_breaks_the_design_exits_1(capsys):
    assert main(["info", "2rrr_param", "--arg", "l3=1.0"]) == 1
    assert "cannot close the loops" in capsys.readouterr().err
    assert main(["info", "2rrr_param", "--arg", "l1=-0.2"]) == 2
    assert "must be positive" in capsys.readouterr().err
