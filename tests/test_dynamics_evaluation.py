"""pkmtorque.dynamics.evaluation: the tree's quantities at N configurations, against Pinocchio
called directly."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from conftest import DATA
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


@pytest.mark.parametrize("source", ["stewart8", "dual_ur5", DATA / "tilted_2rrr.yaml"])
def test_tree_terms_against_pinocchio_and_the_loop_jacobian(source):
    """Point, frame and revolute loops: the wrench rows are W (J_b - J_a), with the null
    space of the loop Jacobian."""
    mech = pk.load(source)
    q, v, a = _samples(mech, 7, seed=2)
    g = np.array([0.0, -1.0, -9.81])
    h, jc, je, _ = ev.tree_terms(mech, q, v, a, g)
    np.testing.assert_allclose(h, ev.generalized_forces(mech, q, v, a, g), atol=1e-10)
    assert ev.tree_terms(mech, q).h is None
    data = mech.model.createData()
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for k in range(len(q)):
        jc_k, je_k = mech.jacobians(q[k])
        np.testing.assert_allclose(je[k], je_k, atol=1e-12)
        pin.computeJointJacobians(mech.model, data, q[k])
        pin.updateFramePlacements(mech.model, data)
        row = 0
        for lp in mech.loops:
            frame = lp.type == "frame"  # a weld's rows: the relative twist, WORLD coordinates
            ref = pin.ReferenceFrame.WORLD if frame else lwa
            d = pin.getFrameJacobian(mech.model, data, lp.fid_b, ref) - pin.getFrameJacobian(
                mech.model, data, lp.fid_a, ref
            )
            if not frame:
                d = ev.wrench_rows(lp, data.oMf[lp.fid_a].rotation, data.oMf[lp.fid_b].rotation) @ d
            np.testing.assert_allclose(jc[k, row : row + lp.size], d, atol=1e-12)
            row += lp.size
        null = np.linalg.svd(jc_k)[2][mech.analysis.constraint_rank :].T
        assert np.abs(jc[k] @ null).max() < 1e-10
        assert np.linalg.matrix_rank(jc[k], 1e-9) == mech.analysis.constraint_rank
