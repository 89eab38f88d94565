"""The error hierarchy: structured fields, composed one-line messages, restating, pickling."""

from __future__ import annotations

import pickle

import pytest

import pkmtorque as pk
from pkmtorque.errors import format_choices


def test_message_is_composed_from_the_fields():
    e = pk.InputError("expected a number", key="pose", location="2rrr")
    assert str(e) == "2rrr: pose: expected a number"
    assert (e.detail, e.key, e.location) == ("expected a number", "pose", "2rrr")
    assert str(pk.InputError("plain")) == "plain"


def test_file_error_location_has_the_line():
    e = pk.MechanismFileError("m.yaml", "unknown key 'x'", 12, key="x")
    assert str(e) == "m.yaml:12: x: unknown key 'x'"
    assert (e.path, e.line, e.location) == ("m.yaml", 12, "m.yaml:12")


def test_name_not_found_carries_value_and_valid():
    e = pk.NameNotFound("joint", "G", ["A", "E", "C"], key="actuated[3]", location="m.yaml:9")
    assert str(e) == "m.yaml:9: actuated[3]: unknown joint 'G' (valid: A, E, C)"
    assert e.name == e.value == "G"
    assert e.valid == ["A", "E", "C"]
    assert isinstance(e, pk.InputError)


def test_restated_keeps_type_and_attributes():
    e = pk.SingularityError("j loses rank", "actuation", 1e-12, 7, key="poses", location="m")
    r = e.restated(key="--circle")
    assert type(r) is pk.SingularityError
    assert str(r) == "m: --circle: j loses rank"
    assert (r.kind, r.sigma_min, r.index) == ("actuation", 1e-12, 7)
    assert str(e) == "m: poses: j loses rank"  # the original is unchanged
    with pytest.raises(TypeError):
        e.restated(colour="red")


def test_newlines_never_split_the_line():
    e = pk.NameNotFound("frame", "a\nb", ["x"])
    assert "\n" not in str(e)


@pytest.mark.parametrize(
    "err",
    [
        pk.NameNotFound("frame", "f", ["a", "b"], key="loops[0]"),
        pk.MechanismFileError("m.yaml", "bad", 3, key="urdf"),
        pk.SingularityError("s", "task", 1e-9, 2),
        pk.BranchJumpError("jump", 4, 0.5),
        pk.AssemblyError("open", "D", 2.0),
        pk.InfeasibleError("no", 0.3, key="lower"),
        pk.KinematicsError("far", 1.0),
    ],
)
def test_errors_pickle_whole(err):
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is type(err)
    assert str(back) == str(err)
    assert back.__dict__ == err.__dict__


def test_format_choices_lists_few_and_closest_of_many():
    assert format_choices("x", ["a", "b"]) == "valid: a, b"
    many = [f"joint_{k}" for k in range(40)]
    assert format_choices("joint_3", many).startswith("closest: joint_3")
    assert format_choices("x", []) == "there are none"
