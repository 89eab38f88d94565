"""Workspace maps (pkmtorque.design.workspace and .traverse): reachability against the 2-RRR's
closed-form workspace, the batched traversal against the sequential one, every number at a
point against a fresh per-point computation, the working mode, joint limits, JSON."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import yaml

import pkmtorque as pk
from conftest import URDF
from pkmtorque.design import capability, workspace
from pkmtorque.design.workspace import _efforts
from pkmtorque.errors import InputError, NameNotFound, ShapeError
from pkmtorque.kinematics import KinematicSystem

W = [-1.0, -1.0, 0.0]
B = 0.15  # actuator bound [N·m]: infeasible in part of the workspace


@pytest.fixture(scope="module")
def rrr():
    return pk.load("2rrr")


@pytest.fixture(scope="module")
def wide(rrr):
    """The 2-RRR over its whole workspace at rz = 0 and beyond, both routes."""
    grid = "x=-0.35:0.5:24,y=-0.45:0.45:26"
    kw = {"hold": "rz=0", "wrench": W, "lower": -B, "upper": B}
    return workspace(rrr, grid, **kw), workspace(rrr, grid, batched=False, **kw)


def _disc(poses, rz):
    """The 2-RRR's workspace in closed form: tip C within reach 0.4 m of A (0, 0) and tip D
    of B (0.15, 0), C and D at -+0.075 m from the tool point along the bar."""
    u = np.c_[np.cos(rz), np.sin(rz)] * 0.075
    c, d = poses[:, :2] - u, poses[:, :2] + u
    return np.hypot(c[:, 0], c[:, 1]), np.hypot(d[:, 0] - 0.15, d[:, 1])


def test_reachable_is_the_closed_form_workspace(wide):
    ws, _ = wide
    rc, rd = _disc(ws.poses, 0.0)
    inside = (rc < 0.4) & (rd < 0.4)
    assert ws.route == "batched"
    assert 0 < inside.sum() < len(ws)
    assert np.array_equal(ws.reachable, inside)
    assert not ws.singular.any()


def test_reachable_at_another_bar_angle(rrr):
    ws = workspace(rrr, {"x": (-0.35, 0.5, 30), "y": (-0.45, 0.45, 30)}, hold={"rz": 0.5})
    rc, rd = _disc(ws.poses, 0.5)
    assert np.array_equal(ws.reachable, (rc < 0.4) & (rd < 0.4))
    assert np.isnan(ws.max_abs).all()  # no wrench given
    assert np.isnan(ws.force_radius).all()  # no limits: an unbounded set


def test_batched_and_sequential_routes_agree(wide):
    ws, seq = wide
    assert seq.route == "sequential"
    assert np.array_equal(ws.reachable, seq.reachable)
    r = ws.reachable
    # the same configurations; around the centre of the disc (both legs folded) the two
    # fills may reach the lower half from opposite sides: joint angles 2 pi apart
    assert np.abs(np.angle(np.exp(1j * (ws.q[r] - seq.q[r])))).max() < 1e-8
    assert np.nanmax(np.abs(ws.max_abs - seq.max_abs)) < 1e-9
    assert np.nanmax(np.abs(ws.force_radius - seq.force_radius)) < 1e-8
    assert np.array_equal(np.isnan(ws.max_abs), np.isnan(seq.max_abs))


def test_every_point_against_a_fresh_computation(rrr, wide):
    ws, _ = wide
    assert ws.check() == []
    sys0 = KinematicSystem(rrr, "ik", target=rrr.pose(rrr.q0))
    sig0 = sys0.signature(sys0(rrr.q0)[1])
    rng = np.random.default_rng(0)
    reach = np.flatnonzero(ws.reachable)
    for k in rng.choice(reach, 25, replace=False):
        q = ws.q[k]
        # Pinocchio: the loops closed, the pose reached, the seed's working mode
        assert np.abs(rrr.loop_residual(q)).max() < 1e-9
        assert np.allclose(rrr.pose(q), ws.poses[k], atol=1e-9)
        _, a = sys0(q)
        assert sys0.signature(a) == sig0
        # the elbows bend as at the seed (the working mode itself: a flip of both keeps the
        # determinant's sign)
        for elbow in ("E", "F"):
            iq = rrr.model.joints[rrr.model.getJointId(elbow)].idx_q
            assert np.sign(np.sin(q[iq])) == np.sign(np.sin(rrr.q0[iq]))
        # the same configuration by continuation from the seed along a fine straight line
        # (the workspace is a disc: the line stays in it)
        line = rrr.pose(rrr.q0) + np.linspace(0, 1, 400)[:, None] * (ws.poses[k] - rrr.pose(rrr.q0))
        if np.min(np.hypot(line[:, 0] - 0.075, line[:, 1])) > 0.03:
            assert np.abs(np.angle(np.exp(1j * (rrr.ik_path(line)[-1] - q)))).max() < 1e-8
        j = rrr.actuation_matrix(q)
        assert np.allclose(ws.j[k], j, atol=1e-9)
        d = pk.distribute(j, np.array(W), lower=-B, upper=B)
        if d.feasible:
            assert ws.max_abs[k] == pytest.approx(d.max_abs, rel=1e-9)
            cap = capability(j, -B, B, W, components=rrr.wrench_components)
            assert ws.force_radius[k] == pytest.approx(cap.force_radius, rel=1e-9)
        else:
            assert np.isnan(ws.max_abs[k]) and not ws.feasible[k]
            assert np.isnan(ws.force_radius[k])


def test_infeasible_points_are_where_the_minmax_peak_exceeds_the_bounds(rrr, wide):
    ws, _ = wide
    reg = ws.regular
    free = workspace(rrr, "x=-0.35:0.5:24,y=-0.45:0.45:26", hold="rz=0", wrench=W)
    assert np.array_equal(free.reachable, ws.reachable)
    assert np.array_equal(reg & ~ws.feasible, reg & (free.max_abs > B * (1 + 1e-12)))
    assert (reg & ~ws.feasible).any() and (reg & ws.feasible).any()
    assert ws.summary()["infeasible"] == int((reg & ~ws.feasible).sum())


def test_json_has_exactly_the_documented_fields(wide):
    ws, _ = wide
    out = ws.to_dict()
    assert set(out) == {"task", "points"}
    assert out["task"] == ["x", "y", "rz"]
    assert len(out["points"]) == len(ws)
    for p in out["points"]:
        assert set(p) == {"pose", "reachable", "singular", "sigma_min", "max_abs", "force_radius"}
        if not p["reachable"]:
            assert p["sigma_min"] is None and p["max_abs"] is None and p["force_radius"] is None
        else:
            assert isinstance(p["sigma_min"], float)


def test_summary_extremes(wide):
    ws, _ = wide
    s = ws.summary()
    k = int(np.nanargmin(ws.max_abs))
    assert s["max_abs_min"] == {"value": float(ws.max_abs[k]), "pose": ws.poses[k].tolist()}
    assert s["reachable"] == int(ws.reachable.sum())


def test_position_limits_bound_the_reachable_region(tmp_path, rrr):
    # a copy of the 2-RRR whose motor A turns only within [0.3, 1.2] rad
    shutil.copy(URDF / "2rrr.urdf", tmp_path / "2rrr.urdf")
    text = (tmp_path / "2rrr.urdf").read_text()
    head, _, tail = text.partition('<joint name="A"')
    tail = tail.replace(
        'lower="-6.283185307179586" upper="6.283185307179586"', 'lower="0.3" upper="1.2"', 1
    )
    (tmp_path / "2rrr.urdf").write_text(head + '<joint name="A"' + tail)
    spec = yaml.safe_load((URDF / "2rrr.yaml").read_text())
    spec.pop("study", None)
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(spec))
    mech = pk.load(tmp_path / "m.yaml")
    grid = "x=-0.35:0.5:24,y=-0.45:0.45:24"
    ws = workspace(mech, grid, hold="rz=0")
    seq = workspace(mech, grid, hold="rz=0", batched=False)
    full = workspace(rrr, grid, hold="rz=0")
    assert np.array_equal(ws.reachable, seq.reachable)
    assert ws.reachable.sum() < full.reachable.sum()
    a = mech.model.joints[mech.model.getJointId("A")].idx_q
    inside = full.reachable & (full.q[:, a] >= 0.3) & (full.q[:, a] <= 1.2)
    # everything reached respects the limits, and the region is the part of the full one
    # within them that hangs together with the seed
    assert np.all((ws.q[ws.reachable, a] >= 0.3 - 1e-9) & (ws.q[ws.reachable, a] <= 1.2 + 1e-9))
    assert np.all(inside[ws.reachable])
    assert ws.reachable.sum() >= 0.9 * inside.sum()


def test_one_dimensional_grid_and_an_unreachable_grid(rrr):
    ws = workspace(rrr, {"y": (0.0, 0.5, 26)}, hold={"x": 0.075, "rz": 0.0}, wrench=W)
    assert ws.grid.shape == (26,)
    assert np.array_equal(ws.reachable, ws.poses[:, 1] < 0.4)
    far = workspace(rrr, {"x": (1.0, 1.2, 4), "y": (1.0, 1.2, 4)}, hold={"rz": 0.0})
    assert not far.reachable.any() and far.start is None
    assert far.to_dict()["points"][0]["reachable"] is False


def test_spatial_mechanisms_both_routes():
    for name, wrench, half in (
        ("delta4", [0.0, 0.0, -10.0], 0.05),
        ("stewart8", [0, 0, -100, 0, 0, 0], 0.1),
    ):
        mech = pk.load(name)
        p = mech.pose(mech.q0)
        grid = {"x": (p[0] - half, p[0] + half, 4), "y": (p[1] - half, p[1] + half, 3)}
        a = workspace(mech, grid, wrench=wrench)
        b = workspace(mech, grid, wrench=wrench, batched=False)
        assert a.route == "batched" and b.route == "sequential"
        assert a.reachable.all() and b.reachable.all()
        assert np.abs(a.q - b.q).max() < 1e-8
        assert np.nanmax(np.abs(a.max_abs - b.max_abs) / np.nanmax(b.max_abs)) < 1e-8
        assert a.check() == []


def test_square_submatrix_methods_fall_back_point_by_point():
    j = np.array([[[1.0, 0.0, 1.0]], [[0.0, 1.0, 1.0]]])  # m = 1: the first column drops
    tau, peak, feas = _efforts(
        j, np.array([2.0]), "nonredundant", np.full(3, -np.inf), np.full(3, np.inf), ["a", "b", "c"]
    )
    assert np.allclose(tau[0], [2.0, 0.0, 0.0]) and np.isnan(tau[1]).all()
    assert peak[0] == 2.0 and feas.tolist() == [True, False]


def test_input_errors(rrr):
    grid = {"x": (0.0, 0.1, 2), "y": (0.2, 0.3, 2)}
    cases = [
        ({"grid": {"z": (0, 1, 2)}}, NameNotFound, "grid"),
        ({"grid": grid, "hold": {"x": 0}}, InputError, "hold.x"),
        ({"grid": grid, "method": "best"}, NameNotFound, "method"),
        ({"grid": grid, "wrench": [1, 2]}, ShapeError, "wrench"),
        ({"grid": grid, "wrench": [1, 2, np.nan]}, ShapeError, "wrench"),
        ({"grid": grid, "lower": [0, 0]}, ShapeError, "lower"),
        ({"grid": grid, "lower": 1, "upper": 0}, InputError, "lower"),
    ]
    for kw, cls, key in cases:
        with pytest.raises(cls) as info:
            workspace(rrr, **kw)
        assert info.value.key == key, str(info.value)


def test_results_pickle_whole(rrr):
    """A sweep's workers send results back: they pickle, arrays and all."""
    import pickle

    from pkmtorque.design import layouts

    ws = workspace(rrr, {"x": (0.05, 0.1, 3), "y": (0.2, 0.3, 3)}, hold={"rz": 0.0}, wrench=W)
    back = pickle.loads(pickle.dumps(ws))
    assert back.to_dict() == ws.to_dict() and back.grid.shape == (3, 3)
    st = layouts(
        rrr,
        "A,E,B,F,C",
        4,
        grid={"x": (0.05, 0.1, 3), "y": (0.2, 0.3, 3)},
        hold={"rz": 0.0},
        wrench=W,
    )
    assert pickle.loads(pickle.dumps(st)).to_dict() == st.to_dict()
    cap = capability(ws.j[4], -1, 1, W, components=rrr.wrench_components)
    assert pickle.loads(pickle.dumps(cap)).force_radius == cap.force_radius


def test_a_path_method_is_refused_on_a_grid():
    from pkmtorque.distribution import METHODS
    from pkmtorque.errors import InputError

    mech = pk.load("2rrr")
    grid = {"x": (0.0, 0.15, 4), "y": (0.2, 0.3, 4)}
    with pytest.raises(InputError, match="distributes along a path") as exc:
        pk.workspace(mech, grid, hold={"rz": 0.0}, wrench=[-1, -1, 0], method="smooth")
    assert exc.value.key == "method" and "minmax" in exc.value.valid
    assert [k for k, r in METHODS.items() if r.along_path] == ["smooth"]
