"""Joints and configurations (joints.py): how each joint kind stores its value, the friendly
forms accepted when writing one, and q <-> joint-name mappings."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from conftest import URDF
from pkmtorque.configuration import (
    config_to_mapping,
    joint_id,
    joint_kind,
    joint_names,
    joint_value,
    set_joint,
    unit_blocks,
)
from pkmtorque.errors import InputError, MechanismFileError, NameNotFound
from pkmtorque.model import build_tree, config_from_mapping


@pytest.fixture(scope="module")
def model() -> pin.Model:
    """One joint of each kind, in a chain: r (revolute), c (continuous), f (free flyer),
    s (spherical), p (planar)."""
    m = pin.Model()
    parent = 0
    for name, jm in (
        ("r", pin.JointModelRZ()),
        ("c", pin.JointModelRUBZ()),
        ("f", pin.JointModelFreeFlyer()),
        ("s", pin.JointModelSpherical()),
        ("p", pin.JointModelPlanar()),
    ):
        parent = m.addJoint(parent, jm, pin.SE3.Identity(), name)
    return m


def test_joint_kinds(model):
    kinds = {model.names[j]: joint_kind(model.joints[j]) for j in range(1, model.njoints)}
    assert kinds == {"r": "scalar", "c": "angle", "f": "free", "s": "spherical", "p": "planar"}
    assert joint_names(model) == ["r", "c", "f", "s", "p"]


def test_unit_blocks_are_the_quaternions_and_pairs(model):
    blocks = dict(unit_blocks(model))
    assert set(blocks) == {"c", "f", "s", "p"}
    for name, width in (("c", 2), ("f", 4), ("s", 4), ("p", 2)):
        assert blocks[name].stop - blocks[name].start == width
    q = pin.neutral(model)
    for sl in blocks.values():
        assert np.linalg.norm(q[sl]) == pytest.approx(1.0)


def _at(model, name):
    jm = model.joints[joint_id(model, name)]
    return slice(jm.idx_q, jm.idx_q + jm.nq)


def test_set_joint_friendly_forms(model):
    q = pin.neutral(model)
    set_joint(model, q, "r", 0.4)
    set_joint(model, q, "c", 0.3)
    set_joint(model, q, "f", [1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    set_joint(model, q, "s", [0.0, 0.0, math.pi / 2])
    set_joint(model, q, "p", [0.5, -0.5, 0.25])
    assert q[_at(model, "r")] == pytest.approx([0.4])
    assert q[_at(model, "c")] == pytest.approx([math.cos(0.3), math.sin(0.3)])
    free = q[_at(model, "f")]
    assert free[:3] == pytest.approx([1.0, 2.0, 3.0])
    rot = pin.Quaternion(free[3:]).toRotationMatrix()
    np.testing.assert_allclose(rot, pin.rpy.rpyToMatrix(0.1, 0.2, 0.3), atol=1e-12)
    np.testing.assert_allclose(
        q[_at(model, "s")], [0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)], atol=1e-12
    )
    assert q[_at(model, "p")] == pytest.approx([0.5, -0.5, math.cos(0.25), math.sin(0.25)])
    assert joint_value(model, joint_id(model, "c"), q) == pytest.approx(0.3)


def test_raw_values_are_normalised(model):
    q = pin.neutral(model)
    set_joint(model, q, "s", [0.0, 0.0, 0.0, 2.0])
    assert q[_at(model, "s")] == pytest.approx([0, 0, 0, 1])
    set_joint(model, q, "c", [0.0, 3.0])
    assert joint_value(model, joint_id(model, "c"), q) == pytest.approx(math.pi / 2)


@pytest.mark.parametrize(
    "name,value,detail",
    [
        ("r", [0.1, 0.2], "joint 'r' takes 1 value, got 2"),
        ("c", [1.0, 2.0, 3.0], "joint 'c' takes one angle, got 3"),
        ("f", [0.0] * 5, "joint 'f' takes 7 values (x y z qx qy qz qw) or 6"),
        ("s", [0.0, 0.0, 0.0, 0.0], "joint 's': zero quaternion"),
        ("c", [0.0, 0.0], "joint 'c': zero pair"),
    ],
)
def test_bad_values(model, name, value, detail):
    with pytest.raises(InputError) as err:
        set_joint(model, pin.neutral(model), name, value, key=f"seed.{name}")
    assert not isinstance(err.value, MechanismFileError)  # no file: the parameter is named
    assert err.value.key == f"seed.{name}" and detail in err.value.detail


def test_unknown_joint_lists_the_joints(model):
    with pytest.raises(NameNotFound) as err:
        set_joint(model, pin.neutral(model), "x", 0.0)
    assert err.value.valid == ["r", "c", "f", "s", "p"]
    with pytest.raises(NameNotFound) as err:
        joint_id(model, "x", "actuated[0]")
    assert err.value.key == "actuated[0]"


def test_mapping_round_trip(model):
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
    values = config_to_mapping(model, q)
    assert set(values) == {"r", "c", "f", "s", "p"}
    assert isinstance(values["r"], float) and isinstance(values["c"], float)
    assert len(values["f"]) == 7 and len(values["s"]) == 4 and len(values["p"]) == 4
    np.testing.assert_allclose(config_from_mapping(model, values), q, atol=1e-12)


def test_urdf_joints_map_to_floats():
    model = build_tree(URDF / "2rrr.urdf")
    q = pin.neutral(model) + 0.1
    assert config_to_mapping(model, q) == pytest.approx({n: 0.1 for n in joint_names(model)})
