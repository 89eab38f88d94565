"""pkmtorque.distribution.registry: one record per method, read by the faces."""

from __future__ import annotations

import numpy as np
import pytest

from pkmtorque import distribution
from pkmtorque.distribution import (
    METHODS,
    MethodRecord,
    MethodResult,
    distribute,
    method,
    record_field,
    register,
)
from pkmtorque.errors import InputError, NameNotFound, SingularityError

BUILT_IN = ("minmax", "smooth", "minnorm", "weighted", "nonredundant", "nullspace")


def test_every_built_in_method_has_one_complete_record():
    assert set(BUILT_IN) <= set(METHODS)
    for name in BUILT_IN:
        rec = METHODS[name]
        assert isinstance(rec, MethodRecord) and rec.name == name and method(name) is rec
        assert rec.label and rec.label != name  # the paper's name, not the registry's
        assert rec.color is not None and rec.color.startswith("#")
        assert rec.linestyle in ("-", "--", ":", "-.")
        assert rec.description
    assert distribution.minmax is METHODS["minmax"].solve
    labels = [METHODS[n].label for n in BUILT_IN]
    assert len(set(labels)) == len(labels)
    colors = [METHODS[n].color for n in BUILT_IN]
    assert len(set(colors)) == len(colors)


def test_records_say_which_inputs_a_method_honours():
    assert {n for n, r in METHODS.items() if r.square} >= {"nonredundant", "nullspace"}
    honour = {"minmax", "smooth", "minnorm", "weighted"}
    assert {n for n, r in METHODS.items() if r.bounds} >= honour
    assert not METHODS["nonredundant"].bounds and not METHODS["nullspace"].bounds
    assert not METHODS["minnorm"].square and METHODS["smooth"].parameters == ("margin", "weights")
    weighted = {n for n, r in METHODS.items() if "weights" in r.parameters}
    assert weighted == {"minmax", "weighted", "nullspace", "smooth"}
    assert METHODS["minmax"].single is not None and METHODS["minnorm"].single is None
    j = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]])
    w = np.array([1.0, 1.0])
    for name, rec in METHODS.items():
        if rec.square:  # honours drop
            assert distribute(j, w, name, drop=0).residual < 1e-12
        else:
            with pytest.raises(InputError, match="drop is used only by methods"):
                distribute(j, w, name, drop=0)
    assert distribute(j, w, "nonredundant", drop=0).tau[0] == 0.0  # the dropped one idles
    # weights and margin only where the method reads them, never silently ignored
    for name, rec in METHODS.items():
        for param, value in (("weights", [1.0, 2.0, 3.0]), ("margin", 0.1)):
            if param in rec.parameters:
                distribute(j, w, name, **{param: value})
            else:
                with pytest.raises(InputError, match=f"{param} is a parameter of") as exc:
                    distribute(j, w, name, **{param: value})
                assert exc.value.key == param and name not in exc.value.valid


def test_square_methods_are_undefined_where_the_sub_matrix_is_singular():
    j = np.array([[1.0, 2.0, 0.0], [2.0, 4.0, 1.0]])  # columns 0, 1 parallel
    for name, rec in METHODS.items():
        if rec.square:
            with pytest.raises(SingularityError) as exc:
                distribute(j, [1.0, 0.0], name)
            assert exc.value.kind == "square"
        else:
            assert distribute(j, [1.0, 0.0], name).residual < 1e-12


def test_unknown_method_names_the_key_and_the_valid_ones():
    with pytest.raises(NameNotFound) as exc:
        method("fastest")
    e = exc.value
    assert e.key == "method" and e.value == "fastest" and e.valid == list(METHODS)
    assert str(e).startswith("method: unknown method 'fastest' (valid: minmax")
    with pytest.raises(InputError, match="must be a name"):
        method(3)


def test_register_a_record_and_refuse_a_second_solver_under_its_name():
    def solve(p):
        """Zero on the last r actuators."""
        tau = np.zeros((p.N, p.n))
        tau[:, : p.m] = np.linalg.solve(p.j[:, :, : p.m], p.w[..., None])[..., 0]
        return MethodResult(tau)

    rec = register(MethodRecord("test_record", solve))
    labels = record_field("label")
    try:
        assert rec.label == "test_record" and rec.color is None and rec.linestyle == "-"
        assert rec.description == "Zero on the last r actuators."
        assert labels["test_record"] == "test_record"  # the view follows the registry
        assert register(MethodRecord("test_record", solve)) is not None  # same solver: fine
        with pytest.raises(InputError, match="already registered"):
            register(MethodRecord("test_record", lambda p: None))
        d = distribute(np.array([[1.0, 0, 5], [0, 2.0, 5]]), [1.0, 1.0], "test_record")
        np.testing.assert_allclose(d.tau, [1.0, 0.5, 0.0])
    finally:
        del METHODS["test_record"]
    assert "test_record" not in labels


def test_record_field_views_are_live_and_read_only():
    colors = record_field("color")
    assert dict(colors) == {n: r.color for n, r in METHODS.items()}
    with pytest.raises(TypeError):
        colors["minmax"] = "#000000"  # type: ignore[index]
    with pytest.raises(InputError) as exc:
        record_field("colour")
    assert "color" in exc.value.valid


def test_a_record_refuses_what_is_not_a_method():
    with pytest.raises(InputError, match="non-empty name"):
        MethodRecord("", lambda p: None)
    with pytest.raises(InputError, match="solve must be callable"):
        MethodRecord("x", None)  # type: ignore[arg-type]
    rec = METHODS["minmax"]
    with pytest.raises(AttributeError):
        rec.label = "other"  # type: ignore[misc]
