"""pkmtorque.dynamics.duty: duty figures against closed forms, and the virtual-work identity
that makes the net work of every distribution the same."""

from __future__ import annotations

import numpy as np
import pytest

import pkmtorque as pk
from conftest import DATA
from pkmtorque import dynamics


def _grid(n, period):
    return dynamics.TimeGrid(np.arange(n) * period / n, period)


def test_duty_of_sine_torque_and_cosine_speed():
    n, period = 400, 2 * np.pi
    grid = _grid(n, period)
    t = grid.t
    tau = np.column_stack([np.sin(t), 2 * np.ones(n)])
    speed = np.column_stack([np.cos(t), np.sin(t)])
    d = dynamics.duty(tau, speed, grid, ["a", "b"])
    np.testing.assert_allclose(d.peak, [1, 2], atol=1e-4)
    np.testing.assert_allclose(d.rms, [1 / np.sqrt(2), 2], rtol=1e-12)
    np.testing.assert_allclose(d.peak_speed, [1, 1], atol=1e-4)
    np.testing.assert_allclose(d.peak_power, [0.5, 2], atol=1e-4)
    # ∫ max(sin t cos t, 0) dt = 1 (two lobes of sin(2t)/2); ∫ max(2 sin t, 0) dt = 4
    np.testing.assert_allclose(d.energy, [1, 4], rtol=1e-4)
    np.testing.assert_allclose(d.copper, [np.pi, 8 * np.pi], rtol=1e-12)
    np.testing.assert_allclose(d.net_work, [0, 0], atol=1e-12)
    assert d.periodic and d.duration == period and d.check() == []
    out = d.to_dict()
    assert out["max_abs"] == out["peak"] and set(out["rms"]) == {"a", "b"}
    assert out["total_energy"] == pytest.approx(5, rel=1e-4)


def test_open_path_uses_the_trapezoid_rule():
    grid = dynamics.TimeGrid(np.array([0.0, 1.0, 3.0]))
    np.testing.assert_allclose(grid.weights(), [0.5, 1.5, 1.0])
    d = dynamics.duty(np.array([[1.0], [1.0], [1.0]]), np.array([[1.0], [-1.0], [1.0]]), grid)
    assert d.duration == 3.0 and not d.periodic
    np.testing.assert_allclose(d.energy, [1.5])
    np.testing.assert_allclose(d.net_work, [0.0])
    np.testing.assert_allclose(d.rms, [1.0])
    assert d.actuated == ("a0",)


def test_shapes_are_checked():
    grid = _grid(4, 1.0)
    with pytest.raises(pk.ShapeError) as e:
        dynamics.duty(np.zeros((3, 2)), np.zeros((3, 2)), grid)
    assert e.value.key == "tau"
    with pytest.raises(pk.ShapeError) as e:
        dynamics.duty(np.zeros((4, 2)), np.zeros((4, 3)), grid)
    assert e.value.key == "speed"


def test_net_work_is_the_same_for_every_distribution():
    """tau . qdot_act == w_req . twist: the methods differ only in braking and in losses."""
    mech = pk.load(DATA / "vertical_2rrr.yaml")
    n, period = 180, 0.5
    th = 2 * np.pi * np.arange(n) / n
    pose = mech.pose(mech.q0)
    poses = np.tile(pose, (n, 1))
    poses[:, 0] += 0.02 * np.cos(th)
    poses[:, 1] += 0.02 * np.sin(th)
    path = pk.track(mech, poses, times=np.arange(n) * period / n)
    w = np.array([0.0, -1.0, 0.0])
    w_req = mech.required_wrench(path.q, path.v, path.a, w)
    grid = dynamics.TimeGrid(path.t, path.period)
    speed = path.v[:, mech.actuator_dofs]
    duties = {
        m: dynamics.duty(pk.distribute(path.j, w_req, m).tau, speed, grid, mech.actuated)
        for m in ("minnorm", "minmax")
    }
    nets = {m: d.net_work.sum() for m, d in duties.items()}
    je = np.array([mech.task_jacobian(q) for q in path.q])
    twist = np.einsum("nij,nj->ni", je, path.v)
    want = (grid.weights() * np.einsum("ni,ni->n", w_req, twist)).sum()
    for m, net in nets.items():
        assert net == pytest.approx(want, abs=1e-9 * duties[m].total_energy), m
        assert duties[m].check() == []
    # minimum norm minimises sum tau² at every sample, hence the copper-loss proxy
    assert duties["minnorm"].total_copper <= duties["minmax"].total_copper * (1 + 1e-12)
