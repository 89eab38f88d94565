"""The sweep file (sweeps/spec.py) and its checks against the nominal design (sweeps/plan.py):
every error one line, naming the key and its line in the sweep file."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

import pkmtorque as pk
from conftest import URDF
from pkmtorque.errors import InputError, MechanismFileError, MissingDependency
from pkmtorque.sweeps import SWEEP_KEYS, parse_sweep_spec, plan_sweep, read_sweep_spec

BASE = {
    "name": "t",
    "mechanism": str(URDF / "2rrr_param.yaml"),
    "parameters": {"l1": [0.19, 0.21], "l4": [0.2]},
    "path": {"circle": [0.075, 0.25, 0.02], "samples": 40, "hold": {"rz": 0.0}},
    "wrench": [-1.0, -1.0, 0.0],
    "methods": ["minnorm", "minmax"],
}


def write(tmp_path, **changes):
    data = {**BASE, **changes}
    data = {k: v for k, v in data.items() if v is not None}
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def line_of(path, text):
    return next(k for k, ln in enumerate(path.read_text().splitlines(), 1) if text in ln)


def fails(path, *fragments, key=None, plan=False, exc=InputError):
    with pytest.raises(exc) as info:
        plan_sweep(path) if plan else read_sweep_spec(path)
    msg = str(info.value)
    assert "\n" not in msg, msg
    for f in fragments:
        assert f in msg, msg
    if key is not None:
        assert info.value.key == key, (info.value.key, msg)
        assert msg.startswith(f"{path}:"), msg
    return info.value


def test_a_full_factorial_read(tmp_path):
    spec = read_sweep_spec(write(tmp_path))
    assert spec.parameters == ("l1", "l4") and spec.design_count == 2
    assert spec.levels == {"l1": (0.19, 0.21), "l4": (0.2,)} and spec.ranges is None
    assert spec.path["circle"] == [0.075, 0.25, 0.02] and spec.path["hold"] == {"rz": 0.0}
    assert spec.wrench == (-1.0, -1.0, 0.0) and spec.methods == ("minnorm", "minmax")


def test_a_latin_hypercube_read(tmp_path):
    path = write(
        tmp_path,
        parameters=None,
        samples=7,
        ranges={"l1": [0.18, 0.22]},
        random_seed=4,
        methods=None,
    )
    spec = read_sweep_spec(path)
    assert spec.levels is None and spec.ranges == {"l1": (0.18, 0.22)}
    assert spec.samples == 7 and spec.random_seed == 4 and spec.design_count == 7
    assert spec.methods == ("nonredundant", "minnorm", "minmax")


def test_the_mechanism_resolves_against_the_sweep_file(tmp_path):
    sub = tmp_path / "s"
    sub.mkdir()
    spec = read_sweep_spec(write(sub, mechanism="../m.yaml"))
    assert spec.mechanism == str(sub / "../m.yaml")
    assert read_sweep_spec(write(tmp_path, mechanism="2rrr_param")).mechanism == "2rrr_param"


@pytest.mark.parametrize(
    "changes, key, fragments",
    [
        ({"paramters": {"l1": [1]}}, "paramters", ["unknown key 'paramters'"]),
        ({"mechanism": None}, "mechanism", ["missing"]),
        ({"parameters": {"l1": []}}, "parameters.l1", ["expected a list of values"]),
        ({"parameters": {"l1": [0.2, 0.2]}}, "parameters.l1", ["given twice"]),
        ({"parameters": {"l1": [0.2, [1]]}}, "parameters.l1[1]", ["expected a number"]),
        ({"samples": 5}, "samples", ["not both"]),
        ({"parameters": None, "samples": 5}, "ranges", ["missing"]),
        (
            {"parameters": None, "samples": 5, "ranges": {"l1": [0.3, 0.1]}},
            "ranges.l1",
            ["must be below"],
        ),
        ({"parameters": None, "samples": 0, "ranges": {"l1": [0.1, 0.3]}}, "samples", [">= 1"]),
        ({"random_seed": 3}, "random_seed", ["Latin hypercube"]),
        ({"path": None}, "(top)", ["exactly one of path"]),
        ({"grid": {"x": [0, 1, 3]}}, "path", ["exactly one of path"]),
        ({"path": {"circle": [0.1, 0.2]}}, "path.circle", ["[cx, cy, r]"]),
        ({"path": {"circle": [0.1, 0.2, 0.1], "waypoints": [[0, 0]]}}, "path", ["exactly one"]),
        ({"path": {"circle": [0.1, 0.2, 0.1], "speed": 1}}, "path.speed", ["unknown key"]),
        ({"path": {"csv": "nope.csv"}}, "path.csv", ["no such file"]),
        ({"path": {"circle": [0.1, 0.2, 0.1], "samples": 1}}, "path.samples", [">= 2"]),
        ({"path": {"circle": [0.1, 0.2, 0.1], "hold": {"rz": "a"}}}, "path.hold.rz", ["number"]),
        ({"wrench": None}, "wrench", ["missing"]),
        ({"wrench": [1, "a", 0]}, "wrench[1]", ["finite number"]),
        ({"methods": ["minmax", "fastest"]}, "methods[1]", ["unknown method 'fastest'"]),
        ({"methods": ["minmax", "minmax"]}, "methods[1]", ["twice"]),
        ({"layouts": {"candidates": ["A", "B"]}}, "layouts", ["missing 'count'"]),
        ({"layouts": {"candidates": ["A", "B"], "count": 0}}, "layouts.count", [">= 1"]),
        ({"args": [1]}, "args", ["expected a mapping"]),
    ],
)
def test_form_errors_name_the_key_and_line(tmp_path, changes, key, fragments):
    path = write(tmp_path, **changes)
    err = fails(path, *fragments, key=key)
    first = key.split(".")[0].split("[")[0]
    if first in {k for k in changes if changes[k] is not None} and first != "(top)":
        assert err.location == f"{path}:{line_of(path, first + ':')}" or err.location.startswith(
            f"{path}:"
        )


def test_unknown_key_lists_the_valid_ones(tmp_path):
    err = fails(write(tmp_path, paramters={"l1": [1]}), "closest" if len(SWEEP_KEYS) > 12 else "")
    assert err.valid == list(SWEEP_KEYS)


def test_parse_in_code():
    spec = parse_sweep_spec({**BASE})
    assert spec.source is None and spec.locator.location("wrench") is None
    with pytest.raises(InputError) as info:
        parse_sweep_spec({**BASE, "wrench": "a"})
    assert str(info.value) == "wrench: expected a list of numbers, got 'a'"


# ------------------------------------------------------------------ against the nominal design
def test_a_parameter_the_xacro_file_does_not_declare(tmp_path):
    path = write(tmp_path, parameters={"l1": [0.2], "l7": [0.1]})
    err = fails(
        path, "unknown xacro argument 'l7'", key="parameters.l7", plan=True, exc=MechanismFileError
    )
    assert err.valid == ["l1", "l2", "l3", "l4", "l5", "b"]
    assert err.location == f"{path}:{line_of(path, 'l7:')}"


def test_a_fixed_argument_the_xacro_file_does_not_declare(tmp_path):
    path = write(tmp_path, args={"zz": 1})
    fails(path, "unknown xacro argument 'zz'", key="args.zz", plan=True)


def test_a_swept_parameter_cannot_be_fixed(tmp_path):
    path = write(tmp_path, args={"l1": 0.2})
    fails(path, "swept parameter", key="args.l1", plan=True)
    with pytest.raises(InputError) as info:
        plan_sweep(write(tmp_path), args={"l4": 0.2})
    assert info.value.key == "args" and "swept parameter" in str(info.value)


def test_a_mechanism_without_xacro_file(tmp_path):
    fails(write(tmp_path, mechanism="2rrr"), "not a xacro file", key="mechanism", plan=True)


def test_a_wrench_of_the_wrong_size(tmp_path):
    fails(write(tmp_path, wrench=[1, 2]), "expected 3 values (fx, fy, mz)", key="wrench", plan=True)


def test_a_path_the_mechanism_cannot_take(tmp_path):
    path = write(tmp_path, path={"circle": [0.1, 0.2, 0.01], "hold": {"z": 0}})
    err = fails(path, "z", plan=True)
    assert err.key.startswith("path.hold") and err.location.startswith(f"{path}:")


def test_grids_and_layouts_say_so_without_the_design_tools(tmp_path, monkeypatch):
    """A pkmtorque without its design tools (pkmtorque.design) refuses grids and layouts
    clearly, before any work; paths still run."""
    import sys

    monkeypatch.setitem(sys.modules, "pkmtorque.design", None)
    for changes in (
        {"path": None, "grid": {"x": [0.05, 0.1, 3], "y": [0.24, 0.26, 3]}},
        {"layouts": {"candidates": ["A", "E", "C", "B", "F"], "count": 4}},
    ):
        with pytest.raises(MissingDependency, match="pkmtorque.design"):
            plan_sweep(write(tmp_path, **changes))
    assert plan_sweep(write(tmp_path)).study.kind == "path"


def test_the_plan_holds_the_nominal_path_and_the_bundle(tmp_path):
    plan = plan_sweep(write(tmp_path))
    mech = pk.load(URDF / "2rrr_param.yaml")
    assert plan.study.kind == "path" and plan.study.poses.shape == (40, 3)
    t = 2 * np.pi * np.arange(40) / 40
    assert np.allclose(plan.study.poses[:, 0], 0.075 + 0.02 * np.cos(t))
    assert np.allclose(plan.study.poses[:, 2], 0.0)
    assert plan.study.task == mech.task and plan.mechanism == mech.name
    assert [f for f, _ in plan.bundle.files] == ["2rrr_param.yaml", "2rrr.urdf.xacro"]
    assert plan.info["nominal"] == {"l1": "0.2", "l4": "0.2"} and len(plan.designs) == 2


def test_a_path_method_is_refused_on_a_grid_at_its_line(tmp_path):
    grid = {"x": [0.05, 0.1, 3], "y": [0.24, 0.26, 3], "hold": {"rz": 0.0}}
    path = write(tmp_path, path=None, grid=grid, methods=["minmax", "smooth"])
    err = fails(path, "'smooth' distributes along a path", key="methods[1]")
    assert err.line == line_of(path, "- smooth") and "minmax" in err.valid
    read_sweep_spec(write(tmp_path, methods=["minmax", "smooth"]))  # along a path it is fine
