"""pkmtorque.studies.spec: validation of a mechanism's study: mapping."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import pytest
import yaml

import pkmtorque as pk
from pkmtorque import studies
from pkmtorque.errors import InputError, MechanismFileError

ROOT = Path(__file__).resolve().parent.parent
URDF = ROOT / "urdf"


@pytest.fixture(scope="module")
def mech2():
    return pk.load("2rrr")


def with_study(mech, study):
    """A shallow copy of mech whose spec carries another ``study:`` mapping."""
    m = copy.copy(mech)
    m.spec = dataclasses.replace(mech.spec, study=study)
    return m


GOOD = {"circle": [0.075, 0.25, 0.01], "samples": 12, "wrench": [-1, -1, 0]}


def test_study_spec_defaults(mech2):
    s = studies.study_spec(with_study(mech2, GOOD))
    assert s.methods == studies.DEFAULT_METHODS and s.rate_reference == "minmax"
    assert s.paper == {} and s.hold == {} and s.name == "2-RRR"
    r = studies.run_case(with_study(mech2, GOOD))
    assert r.paper_rates == {} and r.rates["minmax"] == pytest.approx(100.0)


@pytest.mark.parametrize(
    "study, match",
    [
        (dict(GOOD, colour="red"), r"unknown key 'colour' \(valid: name, table, circle"),
        ({"samples": 3, "wrench": [-1, -1, 0]}, "exactly one of circle, waypoints, csv"),
        (dict(GOOD, waypoints=[[0, 0], [1, 1]]), "exactly one"),
        ({"circle": [0.075, 0.25, 0.01]}, "missing key 'wrench'"),
        (dict(GOOD, wrench=[1, 2]), "expected 3 values"),
        (dict(GOOD, circle=[0.1, 0.2]), r"expected \[cx, cy, r\]"),
        (dict(GOOD, circle="big"), "list of numbers"),
        (dict(GOOD, samples=1), "integer >= 2"),
        (dict(GOOD, methods=["minmax", "fastest"]), "unknown method 'fastest'"),
        (dict(GOOD, paper={"nullspace": 1.0}), "not one of the study's methods"),
        (dict(GOOD, paper={"minmax": -1}), "positive"),
        (dict(GOOD, rate_reference="weighted"), "not one of the study's methods"),
        (dict(GOOD, hold={"rx": 0.0}), "unknown task coordinate 'rx'"),
    ],
)
def test_study_spec_errors(mech2, study, match):
    with pytest.raises(InputError, match=match):
        studies.study_spec(with_study(mech2, study))


def test_study_error_names_file_and_line(tmp_path):
    text = (URDF / "2rrr.yaml").read_text()
    data = yaml.safe_load(text)
    data["urdf"] = str(URDF / "2rrr.urdf")
    data["study"] = {"circle": [0.075, 0.25, 0.01], "wrench": [-1, -1, 0], "smaples": 10}
    f = tmp_path / "m.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    mech = pk.load(f)
    with pytest.raises(MechanismFileError) as exc:
        studies.run_case(mech)
    msg = str(exc.value)
    assert str(f) in msg and "study.smaples" in msg and "samples" in msg
    assert exc.value.line is not None


def test_no_study(mech2):
    with pytest.raises(InputError, match="has no study"):
        studies.study_spec(with_study(mech2, None))


@pytest.mark.parametrize(
    "study, key, detail",
    [
        (dict(GOOD, methods=["fastest"]), "study.methods", "unknown method 'fastest' (valid: "),
        (dict(GOOD, methods="minmax,,minnorm"), "study.methods", "an empty method name"),
        (dict(GOOD, wrench=[1, "a", 0]), "study.wrench", "expected numbers, got 'a'"),
        (dict(GOOD, circle="big"), "study.circle", "expected a list of numbers, got 'big'"),
        (dict(GOOD, circle=None, waypoints=[[0, 0]]), "study.waypoints", "expected at least 2"),
        (dict(GOOD, hold={"rx": 0.0}), "study.hold", "unknown task coordinate 'rx' (valid: "),
    ],
)
def test_study_errors_are_restated_under_the_study_key(mech2, study, key, detail):
    study = {k: v for k, v in study.items() if v is not None}
    with pytest.raises(MechanismFileError) as exc:
        studies.study_spec(with_study(mech2, study))
    msg = str(exc.value)
    assert f"{key}: {detail}" in msg
    assert exc.value.path.endswith("2rrr.yaml")
    head = key.split(".")[1]
    assert f"{head}: {head}:" not in msg and "--" not in msg  # the inner key is not repeated
