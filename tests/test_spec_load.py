"""Loading a mechanism file end to end (pk.load): the errors found once the model is built
(actuators, end-effector, task, assembly) give one line naming the file's key."""

from __future__ import annotations

import shutil

import yaml

import pkmtorque as pk
from conftest import URDF
from pkmtorque.cli import main
from spec_files import BASE, load_fails, write_2rrr


def test_unknown_actuated_joint(tmp_path):
    load_fails(
        write_2rrr(tmp_path, actuated=["A", "E", "B", "G"]),
        pk.NameNotFound,
        "joint 'G'",
        "valid: A, E, C, B, F",
    )


def test_unknown_end_effector_frame(tmp_path):
    load_fails(
        write_2rrr(tmp_path, end_effector={"frame": "tol", "task": ["x", "y", "rz"]}),
        pk.NameNotFound,
        "frame 'tol'",
        "tool",
    )


def test_seed_that_cannot_close_names_the_loop_and_gap(tmp_path):
    # a bar too long for the legs to reach: D stays open
    path = write_2rrr(tmp_path, frames=[{"name": "tool", "parent": "bar", "xyz": [0.075, 0, 0]}])
    old = (
        '<joint name="F" type="revolute">\n    <parent link="arm_r"/>\n'
        '    <child link="fore_r"/>\n    <origin xyz="0.2 0 0"'
    )
    urdf = (tmp_path / "2rrr.urdf").read_text().replace(old, old.replace("0.2 0 0", "2.2 0 0"))
    assert urdf != (URDF / "2rrr.urdf").read_text()
    (tmp_path / "2rrr.urdf").write_text(urdf)
    e = load_fails(path, pk.AssemblyError, "loop 'D'", "stays open by", " m")
    assert e.loop == "D" and e.residual > 0.5


def test_task_coordinate_the_mechanism_cannot_move(tmp_path):
    load_fails(
        write_2rrr(tmp_path, end_effector={"frame": "tool", "task": ["x", "z", "rz"]}),
        pk.MechanismFileError,
        "cannot move task coordinate 'z'",
        "x, y, rz",
    )


def test_task_count_differs_from_dof(tmp_path):
    load_fails(
        write_2rrr(tmp_path, end_effector={"frame": "tool", "task": ["x", "y"]}),
        pk.MechanismFileError,
        "2 task coordinates",
        "3 degrees of freedom",
    )


def test_floating_body_without_loop(tmp_path):
    urdf = (
        (URDF / "2rrr.urdf")
        .read_text()
        .replace(
            "</robot>",
            '  <link name="loose"/>\n  <joint name="loose_free" type="floating">\n'
            '    <parent link="base"/><child link="loose"/>\n  </joint>\n</robot>',
        )
    )
    (tmp_path / "2rrr.urdf").write_text(urdf)
    spec = dict(BASE)
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(spec))
    load_fails(tmp_path / "m.yaml", pk.MechanismFileError, "loose_free", "floating", "no loop")


def test_actuated_multi_dof_joint(tmp_path):
    urdf = (
        (URDF / "2rrr.urdf")
        .read_text()
        .replace(
            "</robot>",
            '  <link name="loose"/>\n  <joint name="loose_free" type="floating">\n'
            '    <parent link="base"/><child link="loose"/>\n  </joint>\n</robot>',
        )
    )
    (tmp_path / "2rrr.urdf").write_text(urdf)
    (tmp_path / "m.yaml").write_text(
        yaml.safe_dump({**BASE, "actuated": ["A", "E", "B", "loose_free"]})
    )
    load_fails(tmp_path / "m.yaml", pk.MechanismFileError, "'loose_free' has 6 degrees of freedom")


def test_cli_bad_input_exits_2_with_one_line(tmp_path, capsys):
    path = write_2rrr(tmp_path, actuated=["A", "E", "B", "G"])
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "joint 'G'" in err and "Traceback" not in err


def test_a_joint_both_actuated_and_cut(tmp_path):
    # the loop is cut at D; listing D as a motor is the classic slip
    load_fails(
        write_2rrr(tmp_path, actuated=["A", "E", "B", "D"]),
        pk.InputError,
        "'D' is where loop 'D' cuts the tree",
        "passive joint",
    )


def test_revolute_loop_nearly_opposed_at_the_seed(tmp_path):
    import yaml as _yaml

    shutil.copy(URDF / "2rrr.urdf", tmp_path / "2rrr.urdf")
    spec = {
        **BASE,
        "loops": [{"name": "D", "type": "revolute", "frames": ["bar_end", "flipped"]}],
        "frames": BASE["frames"]
        + [{"name": "flipped", "parent": "fore_r_tip", "rpy": [3.14159, 0, 0]}],
    }
    (tmp_path / "m.yaml").write_text(_yaml.safe_dump(spec))
    load_fails(tmp_path / "m.yaml", pk.AssemblyError, "nearly opposed", "flip one frame")
