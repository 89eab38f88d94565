"""The description's dataclasses (spec/schema.py): task coordinates, and how a spec names and
locates its keys in errors (shown_key, line_of, location, error, restate)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pkmtorque.errors import InputError, MechanismFileError, NameNotFound
from pkmtorque.spec.schema import (
    LOOP_TYPES,
    TASK_COORDINATES,
    LoopSpec,
    MechanismSpec,
    parse_task,
)


@pytest.mark.parametrize(
    "given,expected",
    [
        (["x", "y", "rz"], ("x", "y", "rz")),
        ("x,y,rz", ("x", "y", "rz")),
        ("y z", ("y", "z")),
        (" rx , ry ", ("rx", "ry")),
        (("rz", "x"), ("rz", "x")),
    ],
)
def test_parse_task_forms(given, expected):
    assert parse_task(given) == expected


def test_parse_task_unknown_word_is_a_structured_input_error():
    with pytest.raises(InputError) as err:
        parse_task(["x", "theta"], "end_effector.task")
    e = err.value
    assert not isinstance(e, ValueError)
    assert (e.key, e.value, e.valid) == ("end_effector.task", "theta", list(TASK_COORDINATES))
    assert e.detail == "unknown task coordinate 'theta' (valid: x, y, z, rx, ry, rz)"
    assert str(e) == f"end_effector.task: {e.detail}"


@pytest.mark.parametrize(
    "given,detail",
    [
        ([], "expected a list of task coordinates from x y z rx ry rz"),
        ("", "expected a list of task coordinates from x y z rx ry rz"),
        (3, "expected a list of task coordinates from x y z rx ry rz"),
        (["x", "x"], "task coordinate 'x' is given twice"),
    ],
)
def test_parse_task_errors(given, detail):
    with pytest.raises(InputError) as err:
        parse_task(given)
    assert err.value.detail == detail and err.value.key == "task"
    assert str(err.value) == f"task: {detail}"


def test_parse_task_without_a_key():
    with pytest.raises(InputError) as err:
        parse_task(["q"], "")
    assert err.value.key is None and str(err.value).startswith("unknown task coordinate 'q'")


def test_loop_size_is_its_equation_count():
    assert LOOP_TYPES == {"point": 3, "revolute": 5, "frame": 6}
    for ltype, n in LOOP_TYPES.items():
        assert LoopSpec("D", ltype, ("a", "b")).size == n


def _spec(**kw) -> MechanismSpec:
    return MechanismSpec(name="m", model_file=Path("m.urdf"), **kw)


def test_line_of_falls_back_to_the_parent_key():
    spec = _spec(path=Path("m.yaml"), lines={"seed": 7, "loops[0].frames": 12})
    assert spec.line_of("seed") == 7
    assert spec.line_of("seed.A") == 7
    assert spec.line_of("loops[0].frames") == 12
    assert spec.line_of("loops[0].frames[1]") is None  # not a dotted child
    assert spec.line_of("actuated") is None


def test_location_and_error():
    spec = _spec(path=Path("m.yaml"), lines={"seed.A": 9})
    assert spec.location("seed.A") == "m.yaml:9"
    assert spec.location("limits") == "m.yaml"
    e = spec.error("seed.A", "expected a finite number, got 'up'", value="up")
    assert isinstance(e, MechanismFileError)
    assert (e.path, e.line, e.key, e.location, e.value) == ("m.yaml", 9, "seed.A", "m.yaml:9", "up")
    assert str(e) == "m.yaml:9: seed.A: expected a finite number, got 'up'"
    assert str(spec.error("limits", "bad")) == "m.yaml: limits: bad"


def test_a_spec_built_in_code_is_located_at_mechanism():
    spec = _spec()
    assert spec.location("actuated") == "<mechanism>"
    assert str(spec.error("actuated", "bad")) == "<mechanism>: actuated: bad"


def test_foreign_keys_are_shown_as_the_file_names_them():
    spec = _spec(
        path=Path("robot.yaml"),
        lines={"loops[0].frames[1]": 2},
        key_names={"loops[0].frames[1]": "closed_loop[0][1]", "loops[0]": "closed_loop[0]"},
    )
    assert spec.shown_key("loops[0].frames[1]") == "closed_loop[0][1]"
    assert spec.shown_key("loops[0].type") == "closed_loop[0].type"
    assert spec.shown_key("actuated[0]") == "actuated[0]"
    e = spec.error("loops[0].frames[1]", "bad")
    assert str(e) == "robot.yaml:2: closed_loop[0][1]: bad" and e.key == "closed_loop[0][1]"


def test_restate_places_an_error_at_a_key():
    spec = _spec(path=Path("m.yaml"), lines={"loops[0].frames[0]": 5, "seed.A": 8})
    found = NameNotFound("frame", "bar_endd", ["bar_end", "bar"])
    e = spec.restate(found, "loops[0].frames[0]")
    assert type(e) is NameNotFound and (e.kind, e.name) == ("frame", "bar_endd")
    assert (e.key, e.location, e.valid) == ("loops[0].frames[0]", "m.yaml:5", ["bar_end", "bar"])
    assert str(e) == "m.yaml:5: loops[0].frames[0]: unknown frame 'bar_endd' (valid: bar_end, bar)"
    assert found.key is None and found.location is None  # the original is left as it was
    # a file error about no file in particular becomes one about this file and line
    e = spec.restate(MechanismFileError("<seed>", "joint 'A' takes 1 value, got 2"), "seed.A")
    assert (e.path, e.line, e.key) == ("m.yaml", 8, "seed.A")
    assert str(e) == "m.yaml:8: seed.A: joint 'A' takes 1 value, got 2"
