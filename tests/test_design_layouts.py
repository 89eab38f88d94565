"""Actuation layouts (pkmtorque.design.layouts): every layout against a mechanism built with
those actuators (path IK and distribution from scratch) and against the reciprocal-screw j;
singular layouts flagged; candidates checked."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

import pkmtorque as pk
from lp_oracle import lp_minmax
from pkmtorque import screw, studies
from pkmtorque.design.layouts import layouts
from pkmtorque.errors import InputError, NameNotFound
from pkmtorque.mechanism import Mechanism

W = [-1.0, -1.0, 0.0]
JOINTS = ("A", "E", "C", "B", "F")


@pytest.fixture(scope="module")
def rrr():
    return pk.load("2rrr")


@pytest.fixture(scope="module")
def circle(rrr):
    path, _ = studies.make_path(rrr, circle=[0.28, 0.29, 0.01], samples=120, hold={"rz": 0.0})
    return path


@pytest.fixture(scope="module")
def four(rrr, circle):
    return layouts(
        rrr, JOINTS, 4, poses=circle, wrench=W, methods=["nonredundant", "minnorm", "minmax"]
    )


def _driven(mech, actuated) -> Mechanism:
    """The same mechanism with other joints driven, built from its description."""
    return Mechanism.from_spec(dataclasses.replace(mech.spec, actuated=list(actuated)))


def test_every_layout_against_a_mechanism_driving_those_joints(rrr, circle, four):
    assert [lay.actuated for lay in four.layouts] != []
    assert sorted(lay.actuated for lay in four.layouts) == sorted(itertools.combinations(JOINTS, 4))
    for lay in four.layouts:
        mech = _driven(rrr, lay.actuated)
        path = pk.track(mech, circle.poses)
        for method in ("nonredundant", "minnorm", "minmax"):
            d = pk.distribute(path.j, W, method)
            tau = np.asarray(d.tau)
            assert lay.sizing.max_abs[method] == pytest.approx(np.abs(tau).max(), rel=1e-8)
            assert np.allclose(lay.sizing.peak[method], np.abs(tau).max(axis=0), rtol=1e-8)
            assert np.allclose(lay.sizing.rms[method], np.sqrt((tau**2).mean(axis=0)), rtol=1e-8)
        assert lay.max_abs == pytest.approx(lay.sizing.max_abs["minmax"])
        assert lay.sigma_min == pytest.approx(path.actuation.sigma_min.min(), rel=1e-8)
    assert four.check() == []
    peaks = [lay.max_abs for lay in four.layouts]
    assert peaks == sorted(peaks)


def test_the_paper_layout_matches_the_path_study(rrr, circle, four):
    st = studies.run_path(rrr, circle, W, ["minmax"])
    paper = next(lay for lay in four.layouts if lay.actuated == ("A", "E", "B", "F"))
    assert paper.max_abs == pytest.approx(st.max_abs["minmax"], rel=1e-9)


def test_layout_j_is_the_reciprocal_screw_j(rrr, circle):
    q = pk.track(rrr, circle.poses[:5]).q
    for combo in (("A", "E", "C", "B"), ("E", "C", "B", "F")):
        mech = _driven(rrr, combo)
        st = layouts(rrr, combo, 4, poses=circle.poses[:5], wrench=W)
        j_ref = np.array([screw.reciprocal_jacobian(mech, qk) for qk in q])
        t = np.array([pk.distribute(jk, W).max_abs for jk in j_ref])
        assert st.layouts[0].max_abs == pytest.approx(t.max(), rel=1e-9)


def _q(mech, pose):
    """The configuration at a pose by continuation from the seed along a fine line."""
    x0 = mech.pose(mech.q0)
    return mech.ik_path(x0 + np.linspace(0, 1, 200)[:, None] * (np.asarray(pose) - x0))[-1]


def _det(mech, combo, pose):
    """det of the 3 x 3 j of the layout ``combo`` at a pose (all joints' columns at once)."""
    q = _q(mech, pose)
    every = mech.actuation_solver(np.arange(mech.nv))(*(x[None] for x in mech.jacobians(q)))
    dofs = [mech.model.joints[mech.model.getJointId(c)].idx_v for c in combo]
    return float(np.linalg.det(every.j[0][:, dofs]))


def test_singular_layouts_are_flagged_and_last(rrr, circle):
    from scipy.optimize import brentq

    # driving A, E and B is singular on a curve of the workspace: find a pose on it
    combo = ("A", "E", "B")
    xs = np.linspace(0.0, 0.3, 13)
    dets = [_det(rrr, combo, [x, 0.1, 0.0]) for x in xs]
    k = next(i for i in range(12) if dets[i] * dets[i + 1] < 0)
    x0 = brentq(lambda x: _det(rrr, combo, [x, 0.1, 0.0]), xs[k], xs[k + 1], xtol=1e-15)
    poses = np.array([[xs[k], 0.1, 0.0], [x0, 0.1, 0.0], [xs[k + 1], 0.1, 0.0]])
    st = layouts(rrr, JOINTS, 3, poses=poses, wrench=W, methods="minmax")
    assert len(st.layouts) == 10
    sing = [lay for lay in st.layouts if lay.singular]
    assert [lay.actuated for lay in sing] == [combo]
    lay = sing[0]
    assert st.layouts[-1] is lay  # last
    assert lay.max_abs is None and lay.sizing is None and lay.singular_samples == 1
    # the mechanism driving these joints says so too
    mech = _driven(rrr, combo)
    assert mech.actuation(_q(mech, poses[1])).singular == "actuation"
    assert mech.actuation(_q(mech, poses[0])).singular == ""
    for lay in st.layouts[:-1]:  # non-redundant: j square, the unique efforts
        j = pk.track(_driven(rrr, lay.actuated), poses).j
        tau = np.linalg.solve(j, np.broadcast_to(W, (len(j), 3))[..., None])[..., 0]
        assert lay.max_abs == pytest.approx(np.abs(tau).max(), rel=1e-8)
    assert st.to_dict()["layouts"][-1]["max_abs"] is None
    assert st.check() == []


def test_weights_give_the_smallest_common_scale(rrr, circle):
    s = np.array([1.0, 0.5, 2.0, 1.0])
    st = layouts(rrr, ("A", "E", "B", "F"), 4, poses=circle.poses[::10], wrench=W, weights=s)
    lay = st.layouts[0]
    j = pk.track(rrr, circle.poses[::10]).j
    ref = max(lp_minmax(jk, np.array(W), weights=s) for jk in j)
    assert lay.sizing.uniform_rating == pytest.approx(ref, rel=1e-7)
    assert np.allclose(lay.sizing.ratings, ref * s, rtol=1e-7)


def test_a_grid_region(rrr):
    from pkmtorque.design import workspace

    grid = {"x": (0.05, 0.1, 6), "y": (0.22, 0.28, 5)}
    st = layouts(rrr, JOINTS, 4, grid=grid, hold={"rz": 0.0}, wrench=W)
    assert st.region["kind"] == "grid" and st.samples == 30
    for lay in st.layouts:
        ws = workspace(_driven(rrr, lay.actuated), grid, hold={"rz": 0.0}, wrench=W)
        assert lay.max_abs == pytest.approx(np.nanmax(ws.max_abs), rel=1e-9)


def test_candidates_and_count_are_checked(rrr, circle):
    p = circle.poses[:3]
    with pytest.raises(NameNotFound) as info:
        layouts(rrr, "A,E,X,B", 3, poses=p, wrench=W)
    assert info.value.key == "candidates" and info.value.valid == list(JOINTS)
    for cands, count, key in [
        ("A,E,A,B", 3, "candidates"),
        ("A,E,B", 2, "count"),
        ("A,E,B", 4, "count"),
        ("A,E,B", 3.0, "count"),
    ]:
        with pytest.raises(InputError) as info:
            layouts(rrr, cands, count, poses=p, wrench=W)
        assert info.value.key == key
    with pytest.raises(InputError) as info:
        layouts(rrr, JOINTS, 4, wrench=W)
    assert info.value.key == "path"
    with pytest.raises(NameNotFound) as info:
        layouts(rrr, JOINTS, 4, poses=p, wrench=W, methods="best")
    assert info.value.key == "methods"


def test_multi_dof_and_idle_joints_are_refused():
    stewart = pk.load("stewart8")
    free = next(
        stewart.model.names[k]
        for k in range(1, stewart.model.njoints)
        if stewart.model.joints[k].nv == 6
    )
    with pytest.raises(InputError) as info:
        layouts(stewart, [free], 1, poses=[stewart.pose(stewart.q0)], wrench=[0] * 6)
    assert info.value.key == "candidates" and free in str(info.value)
    assert free not in info.value.valid
    delta = pk.load("delta4")
    idle = delta.idle_motions()
    spin = next(
        delta.model.names[k]
        for k in range(1, delta.model.njoints)
        if delta.model.joints[k].nv == 1 and np.abs(idle[delta.model.joints[k].idx_v]).max() > 1e-6
    )
    with pytest.raises(InputError) as info:
        layouts(
            delta, [spin, *delta.actuated[:3]], 3, poses=[delta.pose(delta.q0)], wrench=[0, 0, -1]
        )
    assert "idle motion" in str(info.value)


def test_a_path_method_is_refused_on_a_grid_of_layouts():
    mech = pk.load("2rrr")
    grid = {"x": (0.05, 0.1, 3), "y": (0.24, 0.26, 3)}
    with pytest.raises(InputError, match="distributes along a path") as exc:
        layouts(mech, ["A", "E", "C", "B", "F"], 4, grid=grid, hold={"rz": 0.0},
                wrench=[-1, -1, 0], methods=["minmax", "smooth"])  # fmt: skip
    assert exc.value.key == "methods"
