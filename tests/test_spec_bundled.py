"""The bundled mechanisms and bare names (spec/bundled.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

import pkmtorque as pk
from conftest import URDF
from pkmtorque.errors import MechanismFileError
from pkmtorque.spec.bundled import bundled_dir, bundled_names, resolve_path


def test_bundled_dir_is_the_urdf_folder():
    assert bundled_dir() == URDF.resolve()
    names = bundled_names()
    assert names == sorted(names)
    assert {"2rrr", "3rrr", "4rrr"} <= set(names)
    for name in names:
        assert (bundled_dir() / f"{name}.yaml").is_file()


def test_a_bare_name_resolves_to_its_yaml(tmp_path, monkeypatch):
    assert resolve_path("2rrr") == bundled_dir() / "2rrr.yaml"
    # an existing file of that name wins over the bundled one
    monkeypatch.chdir(tmp_path)
    (tmp_path / "2rrr").write_text("x")
    assert resolve_path("2rrr") == Path("2rrr")


def test_an_existing_path_is_returned_as_is():
    path = URDF / "3rrr.yaml"
    assert resolve_path(path) == path and resolve_path(str(path)) == path


def test_unknown_bare_name_lists_the_bundled_ones():
    with pytest.raises(MechanismFileError) as err:
        resolve_path("5rrr")
    e = err.value
    assert str(e) == (
        f"5rrr: no such file, nor a bundled mechanism (bundled: {', '.join(bundled_names())})"
    )
    assert e.value == "5rrr" and e.valid == bundled_names()


def test_a_missing_path_is_not_taken_for_a_name(tmp_path):
    with pytest.raises(MechanismFileError) as err:
        resolve_path(tmp_path / "2rrr")
    assert str(err.value) == f"{tmp_path / '2rrr'}: no such file"


def test_a_folder_names_the_files_it_holds(tmp_path):
    (tmp_path / "a.yaml").write_text("x")
    (tmp_path / "b.xml").write_text("x")
    with pytest.raises(MechanismFileError) as err:
        resolve_path(tmp_path)
    msg = str(err.value)
    assert "is a folder: give the mechanism's YAML or MJCF file (it holds a.yaml, b.xml)" in msg
    assert err.value.valid == ["a.yaml", "b.xml"]


@pytest.mark.parametrize("bad", ["", "  "])
def test_empty_names_list_the_bundled_ones(bad):
    with pytest.raises(MechanismFileError, match="empty file name") as err:
        resolve_path(bad)
    assert "2rrr" in str(err.value) and err.value.valid == bundled_names()


def test_not_a_path():
    with pytest.raises(MechanismFileError, match="expected a file path or a bundled name"):
        resolve_path(3)
    with pytest.raises(MechanismFileError, match="expected a file path or a bundled name"):
        pk.load(None)
