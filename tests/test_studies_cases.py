"""pkmtorque.studies.cases: the paper's three case studies, their values and JSON."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pkmtorque as pk
from pkmtorque import screw, studies
from pkmtorque.errors import InputError

RTOL = 1e-12


def test_reproduce_runs_the_three_cases(cases):
    assert [c.name for c in cases] == ["2-RRR", "3-RRR", "4-RRR"]
    assert [c.key for c in cases] == ["2rrr", "3rrr", "4rrr"]
    assert [c.table for c in cases] == ["II", "III", "III"]
    for c in cases:
        assert c.study.samples == 360
        assert c.study.check() == []
        assert c.unit == "N·mm" and c.scale == 1000.0


@pytest.mark.parametrize("k", [0, 1, 2])
def test_orderings_on_every_case(cases, k):
    st = cases[k].study
    mm = st.max_abs["minmax"]
    assert mm <= st.max_abs["minnorm"] * (1 + RTOL)
    if "nonredundant" in st.max_abs:
        assert mm <= st.max_abs["nonredundant"] * (1 + RTOL)
    # and sample by sample
    per = {m: np.abs(t).max(axis=1) for m, t in st.tau.items()}
    for m, p in per.items():
        assert np.all(per["minmax"] <= p * (1 + RTOL) + 1e-300), m


@pytest.mark.parametrize("k", [0, 1, 2])
def test_torques_balance_the_wrench(cases, k):
    st = cases[k].study
    for m, tau in st.tau.items():
        w = np.einsum("kij,kj->ki", st.j, tau)
        np.testing.assert_allclose(w, np.broadcast_to(st.wrench, w.shape), atol=1e-9, err_msg=m)
    assert np.all(st.tau["nonredundant"][:, -1] == 0.0)  # the last actuator idles


def test_paper_values_and_rates(cases):
    c2, c3, c4 = cases
    assert c2.paper == {"nonredundant": 216.9, "minnorm": 70.48, "minmax": 64.01}
    assert c3.paper == {"minnorm": 400.9, "minmax": 368.7}
    assert c4.paper == {"minnorm": 186.6, "minmax": 164.7}
    # the rates of Tables II and III follow from the paper's values
    assert round(c2.paper_rates["nonredundant"]) == 339
    assert round(c2.paper_rates["minnorm"]) == 110
    assert round(c3.paper_rates["minmax"], 1) == 92.0
    assert round(c4.paper_rates["minmax"], 1) == 88.3
    assert c2.rate_reference == "minmax" and c3.rate_reference == "minnorm"
    assert c2.rates["minmax"] == pytest.approx(100.0)
    assert c3.rates["minnorm"] == pytest.approx(100.0)
    for c in cases:
        for m, v in c.ours().items():
            assert v == pytest.approx(c.study.max_abs[m] * 1e3)


def test_documented_numbers(cases):
    """The values the YAML comments and the module docstring quote [N·mm]."""
    got = {c.name: {m: round(v, 1) for m, v in c.ours().items()} for c in cases}
    assert got["2-RRR"] == {"nonredundant": 213.8, "minnorm": 77.9, "minmax": 73.5}
    assert got["3-RRR"]["minnorm"] == 337.1 and got["3-RRR"]["minmax"] == 274.1
    assert got["4-RRR"]["minnorm"] == 123.4 and got["4-RRR"]["minmax"] == 115.7


def test_study_paths_stay_regular(cases):
    """The chosen circles stay at least half the seed's distance to singularities."""
    for c in cases:
        mech = pk.load(c.key)
        a0 = mech.actuation(mech.q0)
        assert c.study.sigma_min.min() >= 0.5 * a0.sigma_min
        assert c.study.sigma_task.min() >= 0.5 * a0.sigma_task


def test_to_json_schema(cases):
    out = cases.to_json()
    json.dumps(out)  # plain JSON
    assert list(out) == ["cases"]
    names = [c["name"] for c in out["cases"]]
    assert names == ["2-RRR", "3-RRR", "4-RRR"]
    for case, c in zip(out["cases"], cases):
        for key in ("max_abs", "paper", "rates", "path", "wrench"):
            assert key in case
        assert set(case["max_abs"]) <= {"nonredundant", "minnorm", "minmax"}
        assert {"minnorm", "minmax"} <= set(case["max_abs"])
        assert 0 < case["max_abs"]["minmax"] < 1  # SI: N·m, not N·mm
        assert case["max_abs"] == c.study.max_abs
        assert case["path"]["kind"] == "circle" and len(case["path"]["center"]) == 2
        assert case["path"]["samples"] == 360
        assert len(case["wrench"]) == len(c.study.task)
        assert case["units"] == {"max_abs": "N·m", "paper": "N·mm", "rates": "%"}


@pytest.mark.parametrize("name", ["3rrr", "4rrr"])
def test_j_matches_reciprocal_screws_along_study_path(cases, name):
    c = next(c for c in cases if c.key == name)
    mech = pk.load(name)
    res = screw.check(mech, "reciprocal", poses=c.study.poses[::8])
    assert res.skipped == 0
    assert res.max_rel_error < 1e-8


def test_2rrr_j_matches_table_i_along_study_path(cases):
    mech = pk.load("2rrr")
    res = screw.check(mech, "choi2rrr", poses=cases[0].study.poses[::12])
    assert res.skipped == 0 and res.max_rel_error < 1e-8


def test_reproduce_bad_names():
    with pytest.raises(InputError):
        studies.reproduce([])
    with pytest.raises(pk.MechanismFileError, match="bundled"):
        studies.reproduce(["9rrr"])
