"""pkmtorque.studies.path_input: make_path from a circle, waypoints or a CSV file."""

from __future__ import annotations

import numpy as np
import pytest

import pkmtorque as pk
from pkmtorque import paths, studies
from pkmtorque.errors import InputError


@pytest.fixture(scope="module")
def mech2():
    return pk.load("2rrr")


def test_make_path_kinds(mech2, tmp_path):
    with pytest.raises(InputError, match="exactly one"):
        studies.make_path(mech2)
    with pytest.raises(InputError, match="exactly one"):
        studies.make_path(mech2, circle=[0, 0, 1], csv="x.csv")
    p, info = studies.make_path(
        mech2, waypoints=[[0.07, 0.24], [0.08, 0.26]], samples=5, hold=["rz=0.01"]
    )
    assert p.poses.shape == (5, 3) and np.all(p.poses[:, 2] == 0.01)
    assert info["kind"] == "waypoints" and info["hold"] == {"rz": 0.01}
    f = tmp_path / "p.csv"
    paths.write_csv(f, p.poses, mech2.task)
    q, info = studies.make_path(mech2, csv=f)
    np.testing.assert_array_equal(q.poses, p.poses)
    with pytest.raises(InputError, match="samples"):
        studies.make_path(mech2, csv=f, samples=3)
    # held coordinates default to the seed pose
    c, info = studies.make_path(mech2, circle=[0.075, 0.25, 0.01], samples=4)
    assert np.all(c.poses[:, 2] == mech2.pose(mech2.q0)[2])


# ---------------------------------------------------------------------- study: validation
GOOD = {"circle": [0.075, 0.25, 0.01], "samples": 12, "wrench": [-1, -1, 0]}


def test_make_path_refuses_a_hold_the_path_overrides(rrr2):
    with pytest.raises(InputError, match="the circle moves x and y; hold only rz"):
        studies.make_path(rrr2, circle=[0.075, 0.25, 0.03], hold={"y": 0.2})
    with pytest.raises(InputError, match="full-pose waypoints give x, y, rz"):
        studies.make_path(rrr2, waypoints=[[0.07, 0.25, 0.0], [0.09, 0.26, 0.1]], hold=["rz=0.3"])
    path, info = studies.make_path(
        rrr2, waypoints=[[0.07, 0.25], [0.09, 0.26]], samples=5, hold=["rz=0.3"]
    )
    assert np.all(path.column("rz") == 0.3) and info["hold"] == {"rz": 0.3}


def test_a_period_times_a_circle():
    mech = pk.load("2rrr")
    path, info = studies.make_path(mech, circle=[0.075, 0.25, 0.02], samples=8, period=2.0)
    np.testing.assert_array_equal(path.times, np.arange(8) * 2.0 / 8)  # t = k T / N
    assert info["period"] == 2.0 and "t in [0, 1.75] s" in info["description"]
    untimed, info = studies.make_path(mech, circle=[0.075, 0.25, 0.02], samples=8)
    assert untimed.times is None and "period" not in info


@pytest.mark.parametrize("period", [0.0, -1.0, float("nan")])
def test_a_period_must_be_positive(period):
    with pytest.raises(pk.InputError) as e:
        studies.make_path(pk.load("2rrr"), circle=[0.075, 0.25, 0.02], samples=8, period=period)
    assert e.value.key == "period"


def test_a_period_is_for_circles_only(tmp_path):
    mech = pk.load("2rrr")
    with pytest.raises(pk.InputError) as e:
        studies.make_path(mech, waypoints=[[0.07, 0.25], [0.08, 0.25]], samples=5, period=1.0)
    assert e.value.key == "period" and "t column" in e.value.detail
