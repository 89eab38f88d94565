"""Actuator sizing (pkmtorque.design.sizing): ratings against the distributions they come
from, the smallest uniform rating against an LP oracle and against bounded distributions
just below and at it."""

from __future__ import annotations

import numpy as np
import pytest

import pkmtorque as pk
from lp_oracle import lp_minmax
from pkmtorque.design import size_actuators, sizing_from_efforts, uniform_rating
from pkmtorque.design.sizing import check_methods, effort_unit
from pkmtorque.errors import InputError, NameNotFound


@pytest.fixture(scope="module")
def path_j():
    mech = pk.load("2rrr")
    t = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    poses = np.c_[0.08 + 0.03 * np.cos(t), 0.25 + 0.03 * np.sin(t), 0 * t]
    return mech, pk.track(mech, poses).j


def test_ratings_are_the_peaks_and_rms_of_each_method(path_j):
    mech, j = path_j
    w = np.array([-1.0, -1.0, 0.0])
    sz = size_actuators(j, w, ["nonredundant", "minnorm", "minmax"], actuated=mech.actuated)
    for m in sz.methods:
        tau = np.asarray(pk.distribute(j, w, m).tau)
        assert np.allclose(sz.peak[m], np.abs(tau).max(axis=0))
        assert np.allclose(sz.rms[m], np.sqrt(np.mean(tau**2, axis=0)))
        assert sz.max_abs[m] == pytest.approx(np.abs(tau).max())
        assert sz.peak_sample[m] == int(np.argmax(np.abs(tau).max(axis=1)))
    assert sz.check() == []
    out = sz.to_dict()
    assert out["methods"]["minmax"]["peak"]["A"] == pytest.approx(sz.peak["minmax"][0])
    assert set(out["ratings"]) == set(mech.actuated)


def test_the_uniform_rating_is_the_smallest_that_holds_the_load(path_j):
    _, j = path_j
    w = np.array([-1.0, -1.0, 0.0])
    u = uniform_rating(j, w)
    assert u == pytest.approx(max(lp_minmax(jk, w) for jk in j), rel=1e-8)
    held = pk.distribute(j, w, lower=-u * (1 + 1e-9), upper=u * (1 + 1e-9))
    assert np.all(held.feasible)
    short = pk.distribute(j, w, lower=-u * (1 - 1e-6), upper=u * (1 - 1e-6))
    assert not np.all(short.feasible)
    sz = size_actuators(j, w, ["minnorm", "minmax"])
    assert sz.uniform_rating == pytest.approx(u)
    assert sz.max_abs["minnorm"] >= u  # the least peak of any method


def test_weighted_uniform_rating_is_the_smallest_common_scale(path_j):
    _, j = path_j
    w = np.array([0.5, -1.0, 0.02])
    s = np.array([2.0, 1.0, 0.5, 1.0])
    lam = uniform_rating(j, w, s)
    assert lam == pytest.approx(max(lp_minmax(jk, w, weights=s) for jk in j), rel=1e-8)
    held = pk.distribute(j, w, lower=-lam * s * (1 + 1e-9), upper=lam * s * (1 + 1e-9))
    assert np.all(held.feasible)
    assert not np.all(pk.distribute(j, w, lower=-lam * s * 0.999, upper=lam * s * 0.999).feasible)
    sz = size_actuators(j, w, "minmax", weights=s)
    assert sz.uniform_rating == pytest.approx(lam)
    assert np.allclose(sz.ratings, lam * s)
    assert sz.check() == []


def test_sizing_from_a_path_studys_efforts():
    tau = {"minmax": np.array([[1.0, -2.0], [3.0, 0.0]]), "minnorm": np.array([[1, 1], [1, -1.0]])}
    sz = sizing_from_efforts(tau, ("a", "b"), 3.0, skipped={"nonredundant": "why"})
    assert sz.peak["minmax"].tolist() == [3.0, 2.0]
    assert sz.rms["minnorm"].tolist() == [1.0, 1.0]
    assert sz.uniform_rating == 3.0 and sz.samples == 2
    assert sz.ratings.tolist() == [3.0, 3.0]
    assert sz.to_dict()["skipped"] == {"nonredundant": "why"}
    # minnorm would need only 1: a uniform rating of 3 is not the smallest -> the check says so
    assert any("below the smallest" in p for p in sz.check())


def test_square_methods_undefined_somewhere_are_skipped():
    j = np.array([[[1.0, 0.0, 1.0]], [[0.0, 1.0, 1.0]]])
    sz = size_actuators(j, [2.0], ["nonredundant", "minmax"])
    assert "nonredundant" in sz.skipped and "sample 1" in sz.skipped["nonredundant"]
    assert sz.max_abs["minmax"] == pytest.approx(1.0)


def test_errors_and_units():
    with pytest.raises(NameNotFound) as info:
        check_methods("minmax,best")
    assert info.value.key == "methods"
    for bad in ("", "minmax,,minnorm", "minmax,minmax", []):
        with pytest.raises(InputError) as info:
            check_methods(bad)
        assert info.value.key == "methods"
    with pytest.raises(InputError) as info:
        size_actuators(np.ones((2, 3)), [1.0, 1.0])
    assert info.value.key == "j"
    with pytest.raises(InputError) as info:
        uniform_rating(np.ones((2, 1, 2)), [1.0], [1.0, -1.0])
    assert info.value.key == "weights"
    assert effort_unit(pk.load("2rrr")) == "N·m"
    assert effort_unit(pk.load("stewart8")) == "N"
