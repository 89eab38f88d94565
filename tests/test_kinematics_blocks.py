"""The block solver gives the dense minimum-norm solution, on random sparse patterns and on
the bundled mechanisms' systems."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pkmtorque as pk
from pkmtorque.kinematics.blocks import BlockSolver, small_solve


def _dense(a, b):
    return (np.linalg.pinv(a) @ b[..., None])[..., 0]


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 7), st.integers(0, 4), st.integers(0, 2**31 - 1), st.floats(0.05, 0.6))
def test_random_patterns_match_the_dense_least_norm_solution(r, extra, seed, density):
    rng = np.random.default_rng(seed)
    c = r + extra
    pattern = rng.random((r, c)) < density
    pattern[np.arange(r), rng.permutation(c)[:r]] = True  # structurally full row rank
    solver = BlockSolver(pattern)
    assert solver.usable
    a = np.where(pattern, rng.normal(size=(3, r, c)), 0.0)
    b = rng.normal(size=(3, r))
    if np.min(np.linalg.svd(a, compute_uv=False)[:, -1]) < 1e-3:
        return  # numerically near-singular draws say nothing about the decomposition
    np.testing.assert_allclose(solver.solve(a, b), _dense(a, b), atol=1e-8)


def test_structurally_singular_patterns_are_not_usable():
    pattern = np.array([[1, 0, 0], [1, 0, 0]], dtype=bool)  # two rows, one column
    assert not BlockSolver(pattern).usable
    assert not BlockSolver(np.zeros((0, 3), bool)).usable


def test_columns_no_row_involves_stay_zero():
    pattern = np.array([[1, 0, 0], [0, 1, 0]], dtype=bool)
    a = np.array([[[2.0, 0, 0], [0, 4.0, 0]]])
    x = BlockSolver(pattern).solve(a, np.array([[2.0, 8.0]]))
    np.testing.assert_allclose(x, [[1.0, 2.0, 0.0]])


@pytest.mark.parametrize("r", [1, 2, 3, 4, 6])
def test_small_solve(r):
    rng = np.random.default_rng(r)
    m = rng.normal(size=(50, r, r)) + 3 * np.eye(r)
    b = rng.normal(size=(50, r, 2))
    np.testing.assert_allclose(small_solve(m, b), np.linalg.solve(m, b), atol=1e-12)
    m[7] = 0.0
    with pytest.raises(np.linalg.LinAlgError):
        small_solve(m, b)


@pytest.mark.parametrize("name", ["2rrr", "3rrr", "4rrr", "stewart8", "delta4", "dual_ur5"])
def test_bundled_systems_solve_block_by_block(name):
    mech = pk.load(name)
    assert mech.system_solver is not None
    rows = mech.system_rows
    rng = np.random.default_rng(1)
    import pinocchio as pin

    qs = [pin.integrate(mech.model, mech.q0, 0.05 * rng.normal(size=mech.nv)) for _ in range(4)]
    a = np.array([np.vstack(mech.jacobians(q))[rows] for q in qs])
    b = rng.normal(size=(4, rows.size))
    np.testing.assert_allclose(mech.system_solver.solve(a, b), _dense(a, b), atol=1e-10)
    sizes = [blk.cols.size for blk in mech.system_solver.blocks]
    assert max(sizes) < mech.nv or mech.nv <= 6  # the structure was used


@pytest.mark.parametrize("name", ["2rrr", "4rrr", "stewart8", "dual_ur5"])
def test_transposed_block_solve_and_the_balance_of_generalised_forces(name):
    """A^T y = h block by block equals the dense solve, and its task entries are B^T h with
    B = A^+ [0; I], the velocity map whose actuated rows make j."""
    import pinocchio as pin

    mech = pk.load(name)
    rows, solver = mech.system_rows, mech.system_solver
    rng = np.random.default_rng(2)
    qs = [pin.integrate(mech.model, mech.q0, 0.03 * rng.normal(size=mech.nv)) for _ in range(5)]
    jc = np.array([mech.jacobians(q)[0] for q in qs]).reshape(5, mech.nc, mech.nv)
    je = np.array([mech.jacobians(q)[1] for q in qs])
    a = np.concatenate([jc, je], axis=1)[:, rows]
    h = rng.normal(size=(5, mech.nv))
    y = solver.solve_transposed(a, h)
    dense = np.linalg.solve(np.swapaxes(a, 1, 2), h[..., None])[..., 0]
    np.testing.assert_allclose(y, dense, atol=1e-10)
    act = mech.actuation_solver(mech.actuator_dofs)
    b, ok = act.velocity_map(jc, je)
    assert ok.all()
    np.testing.assert_allclose(
        act.balance(jc, je, h), (np.swapaxes(b, 1, 2) @ h[..., None])[..., 0], atol=1e-10
    )


@settings(max_examples=150, deadline=None)
@given(st.integers(1, 8), st.integers(0, 2**31 - 1), st.floats(0.05, 0.5), st.integers(1, 2))
def test_random_square_patterns_solve_transposed_as_dense(r, seed, density, k):
    """Stages of scattered (non-contiguous) rows and columns, coupled to the stages solved
    before them only: the transposed block solve equals the dense one."""
    rng = np.random.default_rng(seed)
    pattern = rng.random((r, r)) < density
    pattern[rng.permutation(r), rng.permutation(r)] = True  # structurally nonsingular
    solver = BlockSolver(pattern)
    assert solver.square
    a = np.where(pattern, rng.normal(size=(4, r, r)), 0.0)
    if np.min(np.linalg.svd(a, compute_uv=False)[:, -1]) < 1e-3:
        return  # numerically near-singular draws say nothing about the decomposition
    b = rng.normal(size=(4, r, k))
    dense = np.linalg.solve(np.swapaxes(a, 1, 2), b)
    np.testing.assert_allclose(solver.solve_transposed(a, b), dense, atol=1e-8)
    np.testing.assert_allclose(solver.solve_transposed(a, b[..., 0]), dense[..., 0], atol=1e-8)
    np.testing.assert_allclose(solver.solve(a, b), np.linalg.solve(a, b), atol=1e-8)


@pytest.mark.parametrize("name", ["2rrr", "stewart8", "dual_ur5"])
def test_balance_of_the_stacked_system_from_the_batched_kinematics(name):
    """``Mechanism.batch_system`` is [J_c; J_e] as Pinocchio has them, and the balance on it
    equals the balance on the two Jacobians (which copies them)."""
    import pinocchio as pin

    mech = pk.load(name)
    rng = np.random.default_rng(3)
    qs = np.array(
        [pin.integrate(mech.model, mech.q0, 0.03 * rng.normal(size=mech.nv)) for _ in range(6)]
    )
    system = mech.batch_system(qs)
    dense = np.array([np.vstack(mech.jacobians(q)) for q in qs])
    np.testing.assert_allclose(system, dense, atol=1e-12)
    jc, je = mech.batch_jacobians(qs)
    np.testing.assert_array_equal(np.concatenate([jc, je], axis=1), system)
    act = mech.actuation_solver(mech.actuator_dofs)
    h = rng.normal(size=(6, mech.nv))
    np.testing.assert_allclose(act.balance_system(system, h), act.balance(jc, je, h), rtol=1e-13)


@pytest.mark.parametrize("name", ["2rrr", "4rrr", "stewart8", "dual_ur5"])
def test_det_signs_are_each_blocks_own_determinant_sign(name):
    # grouped by block size (one gather per size): the same signs as block by block
    mech = pk.load(name)
    solver = mech.system_solver
    rng = np.random.default_rng(3)
    a = rng.normal(size=(20, mech.system_rows.size, mech.nv))
    expected = np.stack(
        [np.sign(np.linalg.det(a[:, b.rows[:, None], b.cols[None, :]])) for b in solver.blocks],
        axis=1,
    )
    np.testing.assert_array_equal(solver.det_signs(a), expected)


@pytest.mark.parametrize(
    "name", ["2rrr", "4rrr", "stewart8", "delta4", "dual_ur5", "tests/data/tilted_2rrr.yaml"]
)
def test_the_ik_newton_step_is_the_minimum_norm_step(name):
    # one LU solve on the independent rows where they are square, the truncated SVD
    # elsewhere: the same step either way, and the SVD's where the system is (nearly) singular
    import pinocchio as pin

    from pkmtorque.kinematics import KinematicSystem, min_norm_step

    mech = pk.load(name)
    system = KinematicSystem(mech, "ik", target=mech.pose(mech.q0) + 0.01)
    rng = np.random.default_rng(2)
    rows = mech.system_rows
    for _ in range(4):
        q = pin.integrate(mech.model, mech.q0, 0.05 * rng.normal(size=mech.nv))
        f, a = system(q)
        np.testing.assert_allclose(system.step(a, f), min_norm_step(a, f), rtol=1e-9, atol=1e-12)
    f, a = system(mech.q0)
    others = np.setdiff1d(np.arange(f.size), rows)
    if others.size:  # a residual on a row the LU leaves out: every row's least squares
        g = f.copy()
        g[others] = 1e-3
        np.testing.assert_allclose(system.step(a, g), min_norm_step(a, g), rtol=1e-9)
    if rows.size == mech.nv:
        # the smallest singular value of the square rows set to 1e-13 and to 3e-11 of the
        # largest: inside the SVD's truncation (1e-10), where the LU's pivots can still look
        # healthy (the LU step would be 1e10-1e13 times too long)
        u, sv, vt = np.linalg.svd(a[rows])
        for ratio in (1e-13, 3e-11):
            a2 = a.copy()
            a2[rows] = (u * np.r_[sv[:-1], ratio * sv[0]]) @ vt
            np.testing.assert_allclose(
                system.step(a2, f), min_norm_step(a2, f), rtol=1e-7, atol=1e-10
            )
