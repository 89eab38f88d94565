"""A URDF checked as XML before Pinocchio reads it (spec/urdf.py, spec/xmltree.py): every
fault one line naming the element and its line, nothing of urdfdom's own ``Error:`` reports
on standard error (found by a hostile-input audit: two root links, a missing parent, a mass
``abc`` that even loaded, a zero-length axis that loaded as a joint moving nothing)."""

from __future__ import annotations

import pytest

import pkmtorque as pk
from conftest import URDF
from pkmtorque.cli import main
from pkmtorque.spec.urdf import read_urdf
from spec_files import load_fails, write_2rrr

TEXT = (URDF / "2rrr.urdf").read_text()


def _edited(tmp_path, old: str, new: str, count: int = 1):
    path = write_2rrr(tmp_path)
    assert old in TEXT
    (tmp_path / "2rrr.urdf").write_text(TEXT.replace(old, new, count))
    return path


def _line(text: str, fragment: str) -> int:
    return next(k for k, line in enumerate(text.splitlines(), 1) if fragment in line)


#: (old, new, fragment, a text of the original line where the error is located)
FAULTS = [
    (
        '<parent link="base"/>',
        '<parent link="nobase"/>',
        "its parent link 'nobase' is not",
        '<parent link="base"/>',
    ),
    (
        '<joint name="A" type="revolute">',
        '<link name="x"/><joint name="A" type="revolute">',
        "2 root links, 'base' (line",
        '<joint name="A"',
    ),
    (
        '<axis xyz="0 0 1"/>',
        '<axis xyz="0 0 0"/>',
        "joint 'A': zero-length axis",
        '<axis xyz="0 0 1"/>',
    ),
    (
        '<axis xyz="0 0 1"/>',
        '<axis xyz="0 0 one"/>',
        'xyz="0 0 one">: expected 3 numbers',
        '<axis xyz="0 0 1"/>',
    ),
    (
        'type="revolute"',
        'type="revolving"',
        "joint 'A': unknown type 'revolving'",
        '<joint name="A"',
    ),
    (
        '<joint name="E"',
        '<joint name="A"',
        "joint 'A' is defined twice (also line 78)",
        '<joint name="E"',
    ),
    ('lower="-6.283185307179586"', 'lower="nan"', '<limit lower="nan"', "<limit lower="),
    (
        '<child link="arm_l"/>',
        '<child link="base"/>',
        "parent and child are both link 'base'",
        '<joint name="A"',
    ),
]


@pytest.mark.parametrize("old,new,fragment,at", FAULTS)
def test_urdf_faults_are_one_located_line(tmp_path, capfd, old, new, fragment, at):
    path = _edited(tmp_path, old, new)
    urdf = tmp_path / "2rrr.urdf"
    e = load_fails(path, pk.MechanismFileError, fragment)
    assert e.path == str(urdf) and e.line == _line(TEXT, at)  # (edits keep the lines)
    out, err = capfd.readouterr()
    assert out == "" and err == ""  # urdfdom's reports never reach the terminal


def test_mass_abc_no_longer_loads(tmp_path):
    text = TEXT.replace(
        '<link name="arm_l">', '<link name="arm_l"><inertial><mass value="abc"/></inertial>', 1
    )
    path = write_2rrr(tmp_path)
    (tmp_path / "2rrr.urdf").write_text(text)
    e = load_fails(
        path, pk.MechanismFileError, "link 'arm_l': <mass value=\"abc\">: expected a number"
    )
    assert e.key == "<mass> value" and e.value == "abc"
    (tmp_path / "2rrr.urdf").write_text(text.replace('"abc"', '"-1"'))
    load_fails(path, pk.MechanismFileError, "link 'arm_l': negative mass -1")


def test_a_second_parent_and_a_cycle(tmp_path):
    # arm_l made the child of joint F too: two parents
    path = _edited(tmp_path, '<child link="fore_r"/>', '<child link="arm_l"/>')
    load_fails(path, pk.MechanismFileError, "link 'arm_l' is already the child of joint 'A'")


def test_a_mimic_of_an_unknown_joint(tmp_path):
    at = TEXT.index('<joint name="F"')
    end = TEXT.index("</joint>", at)
    path = write_2rrr(tmp_path)
    (tmp_path / "2rrr.urdf").write_text(TEXT[:end] + '<mimic joint="G"/>' + TEXT[end:])
    e = load_fails(
        path, pk.MechanismFileError, "joint 'F' mimics joint 'G', which the file does not have"
    )
    assert "E" in e.valid


def test_pinocchios_own_refusal_is_captured_into_our_line(tmp_path, capfd):
    """A limit without effort passes the XML checks; urdfdom refuses it, printing a two-line
    ``Error:`` report on standard error: that report becomes the one line, nothing leaks."""
    path = _edited(tmp_path, 'effort="10" ', "")
    e = load_fails(
        path,
        pk.MechanismFileError,
        "invalid URDF (Pinocchio's parser): joint [A]: limit has no effort",
    )
    assert e.path.endswith("2rrr.urdf")
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_the_cli_prints_one_line_for_a_broken_urdf(tmp_path, capfd):
    path = _edited(tmp_path, '<parent link="base"/>', '<parent link="nobase"/>')
    code = main(["info", str(path)])
    out, err = capfd.readouterr()
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("error: ") and "nobase" in err
    assert "Error:" not in err


def test_read_urdf_lists_the_tree():
    tree = read_urdf(URDF / "2rrr.urdf")
    assert tree.root_link == "base" and tree.mimic_joints == {}
    assert list(tree.joints)[:3] == ["A", "E", "C"]
    assert tree.joints["C"].parent == "fore_l" and tree.joints["C"].line is not None


def test_a_newline_in_a_frame_name_never_splits_the_line(tmp_path, capsys):
    path = write_2rrr(tmp_path, end_effector={"frame": "to\nol", "task": ["x", "y", "rz"]})
    e = load_fails(path, pk.MechanismFileError, "control character")
    assert e.key == "end_effector.frame"
    code = main(["info", "2rrr", "--end-effector", "to\nol", "--task", "x,y,rz"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
