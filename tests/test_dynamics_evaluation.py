"""pkmtorque.dynamics.evaluation: the tree's quantities at N configurations, against Pinocchio
called directly."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from pkmtorque.dynamics import evaluation as ev


@pytest.fixture(scope="module")
def stewart():
    return pk.load("stewart8")


def _samples(mech, n, seed=0):
    rng = np.random.default_rng(seed)
    pose = mech.pose(mech.q0)
    poses = pose + 0.01 * rng.uniform(-1, 1, (n, len(pose)))
    q = pk.track(mech, poses).q
    return q, rng.normal(size=(n, mech.nv)), rng.normal(size=(n, mech.nv))


def test_gravity_vector_checks():
    np.testing.assert_array_equal(ev.gravity_vector([0, 0, -9.81]), [0, 0, -9.81])
    with pytest.raises(pk.ShapeError) as e:
        ev.gravity_vector([0, -9.81])
    assert e.value.key == "gravity"
    with pytest.raises(pk.ShapeError) as e:
        ev.gravity_vector([0, np.nan, 1], key="g")
    assert e.value.key == "g"
    with pytest.raises(pk.ShapeError):
        ev.gravity_vector("down")


def test_motion_array_shapes():
    assert ev.motion_array(None, 3, 2, "v").shape == (3, 2)
    assert ev.motion_array([1.0, 2.0], 1, 2, "v").shape == (1, 2)
    with pytest.raises(pk.ShapeError) as e:
        ev.motion_array([1.0, 2.0], 3, 2, "a")
    assert e.value.key == "a" and "(3, 2)" in str(e.value)
    with pytest.raises(pk.ShapeError):
        ev.motion_array([[np.inf, 0.0]], 1, 2, "v")


def test_generalized_forces_are_rnea_with_the_given_gravity(stewart):
    q, v, a = _samples(stewart, 20)
    g = np.array([0.3, -9.0, -2.0])
    before = stewart.model.gravity.linear.copy()
    h = ev.generalized_forces(stewart, q, v, a, g)
    np.testing.assert_array_equal(stewart.model.gravity.linear, before)  # restored
    model = pin.Model(stewart.model)
    model.gravity = pin.Motion(g, np.zeros(3))
    data = model.createData()
    for k in range(len(q)):
        np.testing.assert_allclose(h[k], pin.rnea(model, data, q[k], v[k], a[k]), atol=1e-10)


def test_gravity_is_restored_after_an_error(stewart):
    before = stewart.model.gravity.linear.copy()
    with pytest.raises(ValueError):  # Pinocchio refuses the wrong size
        ev.generalized_forces(
            stewart, np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)), [1, 2, 3]
        )
    np.testing.assert_array_equal(stewart.model.gravity.linear, before)


def test_mass_matrices_symmetric_and_consistent_with_rnea(stewart):
    q, _, a = _samples(stewart, 5, seed=1)
    m = ev.mass_matrices(stewart, q)
    np.testing.assert_allclose(m, np.swapaxes(m, 1, 2), atol=0)
    zero = np.zeros_like(a)
    ma = ev.generalized_forces(stewart, q, zero, a, np.zeros(3))
    np.testing.assert_allclose(np.einsum("nij,nj->ni", m, a), ma, atol=1e-9 * np.abs(ma).max())
    assert np.all(np.linalg.eigvalsh(m) > 0)  # every joint moves some mass


@pytest.mark.parametrize("n", [3, 40])
def test_jacobians_equal_pinocchio_per_sample(stewart, n):
    q, _, _ = _samples(stewart, n, seed=2)
    jc, je = ev.jacobians(stewart, q)
    for k in range(n):
        jc_k, je_k = stewart.jacobians(q[k])
        np.testing.assert_allclose(jc[k], jc_k, atol=1e-10)
        np.testing.assert_allclose(je[k], je_k, atol=1e-10)
