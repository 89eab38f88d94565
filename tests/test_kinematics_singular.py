"""Singularities between path samples are found, located and reported; regular paths have
none; near-singular samples are listed."""

from __future__ import annotations

import numpy as np
import pytest

import pkmtorque as pk
from conftest import DATA
from pkmtorque import studies


def _rz_path(n: int) -> np.ndarray:
    rz = np.linspace(-0.4, 0.41, n)  # rz = 0 falls between two samples
    return np.column_stack([0 * rz, 0 * rz, rz])


@pytest.fixture(scope="module")
def rpr4():
    return pk.load(DATA / "rpr4.yaml")


@pytest.mark.parametrize("n", [50, 1000])
def test_a_4rpr_path_through_its_actuation_singularity_is_caught(rpr4, n):
    poses = _rz_path(n)
    res = pk.track(rpr4, poses)
    assert not np.any(res.actuation.singular != "")  # no sample lands on it
    assert len(res.crossings) == 1
    cross = res.crossings[0]
    assert cross.kind == "actuation"
    a, b = cross.segment
    assert b == a + 1 and poses[a, 2] < 0 < poses[b, 2]
    rz = poses[a, 2] + (cross.parameter - a) * (poses[b, 2] - poses[a, 2])
    assert abs(rz) < 1e-6  # located: the singularity is at rz = 0
    assert cross.sigma < 1e-8 * float(np.max(res.actuation.sigma_min))
    nearest = a if cross.parameter - a < 0.5 else b
    assert nearest in res.near_singular
    with pytest.raises(pk.SingularityError, match=f"between samples {a} and {b}") as info:
        res.check_regular(rpr4.name)
    assert info.value.kind == "actuation" and info.value.index == a


def test_the_study_refuses_the_path_instead_of_reporting_a_huge_peak(rpr4):
    with pytest.raises(pk.SingularityError, match="actuation singularity between samples"):
        studies.run_path(rpr4, _rz_path(50), [0.0, 0.0, 1.0], methods=["minmax"])


def test_a_redundant_stewart_path_over_its_yaw_singularity_is_caught():
    """8 legs (r = 2): j loses rank at yaw pi/2 without any determinant to change sign; the
    dip of sigma_min between samples gives it away."""
    mech = pk.load("stewart8")
    poses = np.repeat(mech.pose(mech.q0)[None], 300, axis=0)
    poses[:, 5] = np.linspace(0.0, 2.5, 300)
    res = pk.track(mech, poses)
    assert [c.kind for c in res.crossings] == ["actuation"]
    yaw = np.interp(res.crossings[0].parameter, np.arange(300), poses[:, 5])
    assert abs(yaw - np.pi / 2) < 1e-6


@pytest.mark.parametrize("name", ["2rrr", "3rrr", "4rrr", "stewart8", "delta4", "dual_ur5"])
def test_the_bundled_study_paths_are_regular(name):
    mech = pk.load(name)
    path, _ = studies.study_spec(mech).build_path(mech)
    res = pk.track(mech, np.asarray(path.poses))
    assert res.crossings == ()
    assert res.near_singular.size == 0
    res.check_regular(mech.name)  # does not raise


def test_a_sample_on_the_singularity_is_flagged_and_named(rpr4):
    poses = np.column_stack([np.zeros(5), np.zeros(5), np.linspace(-0.2, 0.2, 5)])
    res = pk.track(rpr4, poses)
    assert list(res.actuation.singular) == ["", "", "actuation", "", ""]
    with pytest.raises(pk.SingularityError, match="at sample 2"):
        res.check_regular()
