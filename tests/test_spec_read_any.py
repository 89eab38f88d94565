"""Reading any mechanism file (spec/__init__.py: read_any): the reader chosen by suffix and
content, and the files it refuses."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import pkmtorque as pk
from conftest import URDF
from pkmtorque.errors import MechanismFileError
from pkmtorque.spec import read_any
from spec_files import load_fails

MJCF = Path(__file__).resolve().parent / "data" / "mjcf"


def test_a_urdf_alone_is_refused_with_a_hint():
    load_fails(URDF / "2rrr.urdf", pk.MechanismFileError, "YAML sidecar")


def test_each_kind_goes_to_its_reader(tmp_path):
    assert read_any(URDF / "2rrr.yaml").description != "Gepetto closed-loop robot.yaml"
    assert read_any(MJCF / "2rrr_connect.xml").model_format == "mjcf"
    shutil.copy(URDF / "2rrr.urdf", tmp_path / "robot.urdf")
    gepetto = tmp_path / "robot.yml"
    gepetto.write_text("closed_loop: [[bar_end, fore_r_tip]]\ntype: [3d]\nname_mot: [A, B]\n")
    spec = read_any(gepetto)
    assert spec.description == "Gepetto closed-loop robot.yaml" and spec.actuated == ["A", "B"]
    shutil.copy(URDF / "2rrr.yaml", tmp_path / "upper.YAML")
    shutil.copy(URDF / "2rrr.urdf", tmp_path / "2rrr.urdf")
    assert read_any(tmp_path / "upper.YAML").actuated == read_any(URDF / "2rrr.yaml").actuated


def test_unknown_suffix_lists_the_kinds(tmp_path):
    path = tmp_path / "m.txt"
    path.write_text("x")
    with pytest.raises(MechanismFileError) as err:
        read_any(path)
    e = err.value
    assert str(e) == f"{path}: unknown file kind '.txt' (valid: .yaml, .yml, .xml)"
    assert e.value == ".txt" and ".xml" in e.valid
    with pytest.raises(MechanismFileError, match="unknown file kind '\\(none\\)'"):
        read_any(tmp_path / "noext")


def test_urdf_alone_error_is_located_at_the_file():
    e = load_fails(URDF / "2rrr.urdf", pk.MechanismFileError, "no loops or actuators")
    assert e.location == str(URDF / "2rrr.urdf") and e.line is None
