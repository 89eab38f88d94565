"""The pkmtorque YAML (spec/parse.py, spec/sections.py): each section's errors name the key,
its line and what was expected, as one line and as structured fields."""

from __future__ import annotations

from pathlib import Path

import pytest

import pkmtorque as pk
from conftest import URDF
from pkmtorque.errors import MechanismFileError
from pkmtorque.spec import LOOP_TYPES, TASK_COORDINATES, load_spec, parse_spec
from pkmtorque.spec.parse import TOP_KEYS
from spec_files import BASE, line_of, load_fails, write_2rrr


def test_missing_urdf_named(tmp_path):
    load_fails(write_2rrr(tmp_path, urdf="missing.urdf"), pk.MechanismFileError, "missing.urdf")


def test_unknown_task_word_with_line(tmp_path):
    e = load_fails(
        write_2rrr(tmp_path, end_effector={"frame": "tool", "task": ["x", "y", "theta"]}),
        pk.MechanismFileError,
        "theta",
        "valid: x, y, z, rx, ry, rz",
    )
    assert e.line is not None


def test_unknown_top_level_key(tmp_path):
    path = write_2rrr(tmp_path)
    path.write_text(path.read_text() + "actuators: [A]\n")
    load_fails(path, pk.MechanismFileError, "unknown key 'actuators'", "actuated")


def test_limits_on_unactuated_joint(tmp_path):
    load_fails(
        write_2rrr(tmp_path, limits={"C": [-1, 1]}), pk.MechanismFileError, "'C' is not an actuated"
    )


def test_limits_lower_above_upper(tmp_path):
    load_fails(write_2rrr(tmp_path, limits={"A": [1, -1]}), pk.MechanismFileError, "exceeds")


def test_duplicate_actuator(tmp_path):
    load_fails(write_2rrr(tmp_path, actuated=["A", "A", "B", "F"]), pk.MechanismFileError, "twice")


def test_bad_loop_type(tmp_path):
    loops = [{"name": "D", "type": "spherical", "frames": ["bar_end", "fore_r_tip"]}]
    load_fails(
        write_2rrr(tmp_path, loops=loops),
        pk.MechanismFileError,
        "spherical",
        "valid: point, revolute, frame",
    )


def test_negative_symmetric_limit_and_urdf_folder(tmp_path):
    load_fails(write_2rrr(tmp_path, limits={"A": -0.05}), pk.MechanismFileError, "must be positive")
    (tmp_path / "sub").mkdir()
    load_fails(write_2rrr(tmp_path, urdf="sub"), pk.MechanismFileError, "urdf:", "is a folder")


def test_the_bundled_2rrr_parses_whole():
    spec = load_spec(URDF / "2rrr.yaml")
    assert spec.path == URDF / "2rrr.yaml" and spec.model_file == URDF / "2rrr.urdf"
    assert spec.model_format == "urdf" and spec.name == BASE.get("name", "2rrr")
    assert spec.actuated == list(BASE["actuated"])
    assert [(lp.name, lp.type, list(lp.frames)) for lp in spec.loops] == [
        (lp["name"], lp.get("type", "point"), lp["frames"]) for lp in BASE["loops"]
    ]
    assert [f.name for f in spec.frames] == [f["name"] for f in BASE["frames"]]
    assert spec.end_effector.frame == BASE["end_effector"]["frame"]
    assert list(spec.end_effector.task) == BASE["end_effector"]["task"]
    assert spec.lines["actuated"] == line_of(spec.path, "actuated:")


def _parse_fails(tmp_path, **changes) -> MechanismFileError:
    path = write_2rrr(tmp_path, **changes)
    with pytest.raises(MechanismFileError) as err:
        load_spec(path)
    e = err.value
    assert e.path == str(path) and "\n" not in str(e)
    # the message is composed from the fields alone
    where = f"{path}:{e.line}" if e.line is not None else str(path)
    assert e.location == where and str(e) == f"{where}: {e.key}: {e.detail}"
    return e


def test_unknown_top_level_key_fields(tmp_path):
    path = write_2rrr(tmp_path)
    path.write_text(path.read_text() + "actuators: [A]\n")
    with pytest.raises(MechanismFileError) as err:
        load_spec(path)
    e = err.value
    assert (e.key, e.value, e.valid) == ("actuators", "actuators", list(TOP_KEYS))
    assert e.line == line_of(path, "actuators:")


@pytest.mark.parametrize(
    "changes,key,detail",
    [
        ({"frames": "tool"}, "frames", "expected a list of {name, parent, xyz, rpy}"),
        ({"frames": [{"name": "t"}]}, "frames[0]", "missing 'parent'"),
        ({"frames": [{"name": "t", "parent": "bar", "size": 1}]}, "frames[0].size", "unknown key"),
        ({"frames": [{"name": "t", "parent": "bar", "xyz": [0, 1]}]}, "frames[0].xyz", "three"),
        (
            {"frames": [{"name": "t", "parent": "bar", "rpy": [0, "a", 0]}]},
            "frames[0].rpy[1]",
            "expected a finite number, got 'a'",
        ),
        (
            {"frames": [{"name": "t", "parent": "bar"}, {"name": "t", "parent": "arm_l"}]},
            "frames[1].name",
            "frame 't' is declared twice",
        ),
        ({"loops": {"D": 1}}, "loops", "expected a list of {name, type, frames}"),
        ({"loops": [{"frames": ["a"]}]}, "loops[0].frames", "expected two frame names"),
        ({"loops": [{"frames": ["a", "a"]}]}, "loops[0].frames", "both frames are 'a'"),
        (
            {"loops": [{"name": "D", "frames": ["a", "b"]}, {"name": "D", "frames": ["c", "d"]}]},
            "loops[1].name",
            "loop 'D' is declared twice",
        ),
        ({"actuated": None}, "actuated", "missing: the actuated joints"),
        ({"actuated": []}, "actuated", "expected a non-empty list of joint names"),
        ({"actuated": ["A", True]}, "actuated[1]", "expected a name, got True"),
        ({"end_effector": "tool"}, "end_effector", "expected a mapping {frame, task} or a list"),
        ({"end_effector": ["tool"]}, "end_effector[0]", "expected a mapping {frame, task}"),
        (
            {"end_effector": [{"frame": "tool", "task": ["x"]}, {"frame": "tool", "task": ["y"]}]},
            "end_effector[1].frame",
            "frame 'tool' is listed twice",
        ),
        ({"locked": [1]}, "locked", "expected a mapping joint -> value"),
        ({"locked": {"C": "a"}}, "locked.C", "expected a finite number, got 'a'"),
        ({"rank_tol": 0.5}, "rank_tol", "expected a relative tolerance in (0, 0.1]"),
        ({"rank_tol": "big"}, "rank_tol", "expected a finite number"),
        ({"seed": {"A": 10**400}}, "seed.A", "expected a finite number, got 1000"),
        ({"seed": {"keyframe": [1]}}, "seed.keyframe", "expected a name"),
        ({"urdf": []}, "urdf", "expected a file, or a non-empty list of parts"),
        ({"urdf": [{"prefix": "a_"}]}, "urdf[0]", "missing 'file'"),
        ({"urdf": [{"file": "2rrr.urdf", "size": 1}]}, "urdf[0].size", "unknown key 'size'"),
        ({"urdf": [{"file": "nope.urdf"}]}, "urdf[0].file", "no such file"),
        (
            {"urdf": [{"file": "package://nopkg/x.urdf"}]},
            "urdf[0].file",
            "'package://nopkg/x.urdf' not found",
        ),
        (
            {
                "urdf": [
                    {"file": "2rrr.urdf", "prefix": "a_"},
                    {"file": "2rrr.urdf", "prefix": "a_"},
                ]
            },
            "urdf[1].prefix",
            "prefix 'a_' is used by an earlier part",
        ),
        ({"urdf": [{"file": "2rrr.urdf", "xyz": [0, 0]}]}, "urdf[0].xyz", "three numbers"),
        ({"end_effector": {"frame": "tool"}}, "end_effector", "needs both 'frame' and 'task'"),
        (
            {"end_effector": {"frame": "tool", "task": ["x", "x"]}},
            "end_effector.task",
            "task coordinate 'x' is given twice",
        ),
        ({"seed": [0.1]}, "seed", "expected a mapping joint -> value"),
        ({"seed": {"A": "up"}}, "seed.A", "expected a finite number, got 'up'"),
        ({"seed": {"A": float("nan")}}, "seed.A", "expected a finite number"),
        ({"limits": [1, 2]}, "limits", "expected a mapping actuator -> [lower, upper]"),
        ({"limits": {"A": [1, 2, 3]}}, "limits.A", "expected [lower, upper] or a symmetric"),
        ({"study": "circle"}, "study", "expected a mapping (path, wrench, samples)"),
    ],
)
def test_section_errors_name_the_key_and_its_line(tmp_path, changes, key, detail):
    e = _parse_fails(tmp_path, **changes)
    assert e.key == key and detail in e.detail
    # a missing key has no line; any other is located at its own line
    assert (e.line is None) == detail.startswith("missing:")


def test_both_model_files_and_none(tmp_path):
    e = _parse_fails(tmp_path, mjcf="robot.xml")
    assert e.key == "mjcf" and "give either 'urdf' or 'mjcf', not both" in e.detail
    e = _parse_fails(tmp_path, urdf=None)
    assert e.key == "urdf" and e.line is None and "missing: the spanning tree's file" in e.detail


def test_unknown_loop_type_and_task_word_carry_value_and_valid(tmp_path):
    loops = [{"name": "D", "type": "spherical", "frames": ["bar_end", "fore_r_tip"]}]
    e = _parse_fails(tmp_path, loops=loops)
    assert (e.key, e.value, e.valid) == ("loops[0].type", "spherical", list(LOOP_TYPES))
    e = _parse_fails(tmp_path, end_effector={"frame": "tool", "task": ["x", "y", "theta"]})
    assert (e.key, e.value, e.valid) == ("end_effector.task", "theta", list(TASK_COORDINATES))
    assert e.detail == "unknown task coordinate 'theta' (valid: x, y, z, rx, ry, rz)"


def test_limits_forms(tmp_path):
    spec = load_spec(write_2rrr(tmp_path, limits={"A": 0.5, "E": [-0.1, 0.2]}))
    assert spec.limits == {"A": (-0.5, 0.5), "E": (-0.1, 0.2)}
    e = _parse_fails(tmp_path, limits={"G": 1})
    assert (e.key, e.value, e.valid) == ("limits.G", "G", list(BASE["actuated"]))


def test_a_mapping_without_a_file_is_located_at_mechanism():
    with pytest.raises(MechanismFileError) as err:
        parse_spec(["not", "a", "mapping"])
    e = err.value
    assert e.location == "<mechanism>" and e.key == "(top)"
    assert str(e).startswith("<mechanism>: (top): expected a mapping with keys name, urdf")
    spec = parse_spec({**BASE, "urdf": str(URDF / "2rrr.urdf")})
    assert spec.path is None and spec.name == BASE.get("name", "2rrr")
    assert spec.location("actuated") == "<mechanism>"


def test_relative_model_file_resolves_beside_the_yaml(tmp_path):
    sub = tmp_path / "sub"
    sub.mkdir()
    path = write_2rrr(sub)
    assert load_spec(path).model_file == Path(sub / "2rrr.urdf")
    assert pk.load(path).n_actuated == len(BASE["actuated"])


@pytest.mark.parametrize(
    "value,key,detail",
    [
        ([0, -9.81], "gravity", "expected three numbers"),
        ("down", "gravity", "expected three numbers"),
        ([0, "g", 0], "gravity[1]", "expected a finite number, got 'g'"),
    ],
)
def test_gravity_errors_name_the_key_and_its_line(tmp_path, value, key, detail):
    e = _parse_fails(tmp_path, gravity=value)
    assert e.key == key and detail in e.detail and e.line is not None


def test_gravity_key(tmp_path):
    assert "gravity" in TOP_KEYS
    spec = load_spec(write_2rrr(tmp_path, gravity=[0.0, -9.81, 0.0]))
    assert spec.gravity == (0.0, -9.81, 0.0)
    assert load_spec(write_2rrr(tmp_path)).gravity is None  # the default, [0, 0, -9.81]
    mech = pk.load(write_2rrr(tmp_path, gravity=[1.0, 0.0, 0.0]))
    assert list(mech.gravity) == [1.0, 0.0, 0.0]
    assert list(pk.load(write_2rrr(tmp_path)).gravity) == [0.0, 0.0, -9.81]
