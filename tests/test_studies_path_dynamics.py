"""pkmtorque.studies.path_dynamics and run_path with gravity and times: the loads along a
study's path, the duty figures and loop forces per method, the static peaks beside."""

from __future__ import annotations

import numpy as np
import pytest

import pkmtorque as pk
from conftest import DATA
from pkmtorque import dynamics, paths, studies
from pkmtorque.studies.path_dynamics import method_loads, path_loads


@pytest.fixture(scope="module")
def vertical():
    return pk.load(DATA / "vertical_2rrr.yaml")


@pytest.fixture(scope="module")
def timed_study(vertical):
    path, info = studies.make_path(vertical, circle=[0.075, 0.25, 0.02], samples=90, period=0.5)
    st = studies.run_path(
        vertical, path, [0.0, -1.0, 0.0], "minnorm,minmax", info=info, gravity=vertical.gravity
    )
    return path, st


def test_statics_is_the_paper_s(vertical):
    path, info = studies.make_path(vertical, circle=[0.075, 0.25, 0.02], samples=30)
    st = studies.run_path(vertical, path, [0.0, -1.0, 0.0], info=info)
    assert not st.dynamic and not st.timed and st.loads.gravity is None
    assert st.loop_forces == {} and st.duty == {} and st.static_max_abs == {}
    np.testing.assert_array_equal(st.required, np.tile([0.0, -1.0, 0.0], (30, 1)))
    d = st.to_dict()
    assert d["gravity"] is None and d["timed"] is False and "duty" not in d


def test_gravity_normal_to_the_plane_does_not_weigh():
    mech = pk.load("2rrr")
    q = pk.track(mech, paths.circle([0.075, 0.25], 0.02, 20, mech.task).poses).q
    _, loads = path_loads(mech, q, None, np.array([-1.0, -1.0, 0.0]), gravity=mech.gravity)
    assert not loads.weighs and not loads.dynamic
    np.testing.assert_array_equal(loads.required, np.tile([-1.0, -1.0, 0.0], (20, 1)))


def test_weights_in_statics(vertical):
    path, info = studies.make_path(vertical, circle=[0.075, 0.25, 0.02], samples=40)
    w = [0.0, -1.0, 0.0]
    st = studies.run_path(vertical, path, w, "minmax", info=info, gravity=vertical.gravity)
    assert st.dynamic and not st.timed and st.loads.weighs
    np.testing.assert_allclose(st.required, vertical.required_wrench(st.q, wrench=w), atol=1e-14)
    np.testing.assert_allclose(
        np.einsum("nmi,ni->nm", st.j, st.tau["minmax"]), st.required, atol=1e-12
    )
    assert set(st.loop_forces) == {"minmax"} and st.duty == {}  # no times: no duty figures


def test_timed_study_distributes_the_required_wrench(vertical, timed_study):
    path, st = timed_study
    assert st.timed and st.loads.grid.period == pytest.approx(0.5)
    np.testing.assert_array_equal(path.times, np.arange(90) * 0.5 / 90)
    ld = st.loads
    np.testing.assert_allclose(
        ld.required,
        vertical.required_wrench(st.q, ld.v, ld.a, [0.0, -1.0, 0.0]),
        atol=1e-12,
    )
    for m in ("minnorm", "minmax"):
        np.testing.assert_allclose(
            np.einsum("nmi,ni->nm", st.j, st.tau[m]), ld.required, atol=1e-12
        )
        assert st.loop_forces[m].check() == [] and st.duty[m].check() == []
        np.testing.assert_allclose(st.duty[m].peak, st.peaks[m], rtol=1e-12)
    assert st.check() == []
    # static peaks beside the dynamic ones: gravity only
    static = studies.run_path(
        vertical, st.poses, [0.0, -1.0, 0.0], "minnorm,minmax", gravity=vertical.gravity
    )
    for m, v in static.max_abs.items():
        assert st.static_max_abs[m] == pytest.approx(v, rel=1e-9)
        assert st.max_abs[m] != pytest.approx(v, rel=1e-3)  # inertia counts at 0.5 s
    np.testing.assert_allclose(ld.speed, ld.v[:, vertical.actuator_dofs])


def test_to_dict_has_duty_and_loop_forces(timed_study):
    _, st = timed_study
    d = st.to_dict()
    assert d["timed"] and d["period"] == pytest.approx(0.5) and d["gravity"] == [0, -9.81, 0]
    for m in ("minnorm", "minmax"):
        duty = d["duty"][m]
        for key in ("max_abs", "rms", "energy", "peak_speed", "peak_power", "copper"):
            assert set(duty[key]) == {"A", "E", "B", "F"}
        assert d["loop_forces"][m]["D"]["force"] > 0
    assert set(d["static_max_abs"]) == {"minnorm", "minmax"}


def test_method_loads_matches_the_dynamics(vertical, timed_study):
    _, st = timed_study
    forces, duty = method_loads(vertical, st.q, st.loads, st.wrench, st.tau["minmax"])
    ref = dynamics.internal_forces(
        vertical, st.q, st.tau["minmax"], st.loads.v, st.loads.a, st.wrench, vertical.gravity
    )
    np.testing.assert_allclose(forces.force, ref.force, atol=1e-12)
    np.testing.assert_allclose(duty.energy, st.duty["minmax"].energy, rtol=1e-12)


def test_csv_times_make_a_timed_study(vertical, tmp_path):
    path = paths.circle([0.075, 0.25], 0.02, 60, vertical.task, hold={"rz": 0.0})
    f = tmp_path / "timed.csv"
    paths.write_csv(f, path.poses, path.task, np.arange(60) * 0.01)
    p2, info = studies.make_path(vertical, csv=f)
    st = studies.run_path(vertical, p2, [0.0, 0.0, 0.0], "minmax", info=info)
    assert st.timed and st.loads.grid.period == pytest.approx(0.6)  # the circle closes
    with pytest.raises(pk.InputError) as e:
        studies.run_path(vertical, path.poses, [0, 0, 0], period=1.0)
    assert e.value.key == "period"
