"""Helpers of the spec tests: the bundled 2-RRR's YAML, edited and written beside its URDF,
and the check that loading it fails with one line holding given fragments."""

from __future__ import annotations

import shutil

import pytest
import yaml

import pkmtorque as pk
from conftest import URDF

#: the bundled 2-RRR's mechanism file, as a plain mapping
BASE = yaml.safe_load((URDF / "2rrr.yaml").read_text())


def write_2rrr(tmp_path, **changes):
    """The bundled 2-RRR's YAML with top-level keys changed (``None`` drops one), written as
    ``m.yaml`` beside a copy of its URDF; returns the YAML's path."""
    shutil.copy(URDF / "2rrr.urdf", tmp_path / "2rrr.urdf")
    spec = {**BASE, **changes}
    spec = {k: v for k, v in spec.items() if v is not None}
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def load_fails(path, exc, *fragments):
    """``pk.load(path)`` raises ``exc`` with a one-line message holding every fragment."""
    with pytest.raises(exc) as info:
        pk.load(path)
    msg = str(info.value)
    assert "\n" not in msg
    for f in fragments:
        assert f in msg, msg
    return info.value


def line_of(path, text: str) -> int:
    """The 1-based number of the first line of a file that holds ``text``."""
    for k, line in enumerate(path.read_text().splitlines(), start=1):
        if text in line:
            return k
    raise AssertionError(f"{text!r} not in {path}")
