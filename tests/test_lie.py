"""The stacked rotation formulas against Pinocchio, one and many, near 0 and near pi."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pkmtorque import lie

ANGLES = [0.0, 1e-9, 1e-5, 1e-3, 0.05, 0.0999, 0.1001, 1.0, 3.0, np.pi - 1e-2, np.pi - 1e-6]


def _rotations(seed: int, angles=ANGLES):
    rng = np.random.default_rng(seed)
    axes = rng.normal(size=(len(angles), 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    ws = axes * np.array(angles)[:, None]
    return ws, np.array([pin.exp3(w) for w in ws])


@pytest.mark.parametrize("seed", range(3))
def test_log3_stacked_matches_pinocchio_and_round_trips(seed):
    ws, rs = _rotations(seed)
    out = lie.log3(rs)
    for w, r, o in zip(ws, rs, out):
        np.testing.assert_allclose(pin.exp3(o), r, atol=1e-13)
        np.testing.assert_allclose(o, pin.log3(r), atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(o), np.linalg.norm(w), atol=1e-12)
    assert lie.log3(rs, near_pi_nan=True)[-1, 0] != lie.log3(rs, near_pi_nan=True)[-1, 0]


@pytest.mark.parametrize("seed", range(3))
def test_jlog3_and_se3_v_stacked(seed):
    ws, rs = _rotations(seed, ANGLES[:-2])
    jl = lie.jlog3(ws)
    v = lie.se3_v(ws)
    vi = lie.se3_v(ws, inverse=True)
    lin = np.array([0.3, -0.2, 0.5])
    for w, r, a, b, c in zip(ws, rs, jl, v, vi):
        # Pinocchio's own Jlog3 loses digits near 0 (1e-10 at 1e-3 rad): compare loosely,
        # and exactly against the inverse of Jexp3 (the identity Jlog3 = Jexp3^-1)
        np.testing.assert_allclose(a, pin.Jlog3(r), atol=1e-9)
        np.testing.assert_allclose(a @ pin.Jexp3(w), np.eye(3), atol=1e-13)
        np.testing.assert_allclose(b @ lin, pin.exp6(pin.Motion(lin, w)).translation, atol=1e-14)
        np.testing.assert_allclose(c @ b, np.eye(3), atol=1e-13)


def test_rpy_and_rates_stacked():
    rng = np.random.default_rng(4)
    rpy = rng.uniform(-1.5, 1.5, (40, 3))
    rs = lie.rpy_to_matrix(rpy)
    np.testing.assert_allclose(rs, [pin.rpy.rpyToMatrix(x) for x in rpy], atol=1e-15)
    np.testing.assert_allclose(lie.matrix_to_rpy(rs), rpy, atol=1e-14)
    np.testing.assert_allclose(
        lie.rpy_rates_from_angular(rpy),
        [pin.rpy.computeRpyJacobianInverse(x, pin.ReferenceFrame.WORLD) for x in rpy],
        atol=1e-14,
    )


def test_quaternions_stacked():
    rng = np.random.default_rng(5)
    qt = rng.normal(size=(30, 4))
    qt /= np.linalg.norm(qt, axis=1, keepdims=True)
    mats = [pin.Quaternion(x[3], x[0], x[1], x[2]).toRotationMatrix() for x in qt]
    np.testing.assert_allclose(lie.quat_to_matrix(qt), mats, atol=1e-15)
    w = rng.normal(size=(30, 3))
    out = lie.quat_times_exp(qt, w)
    for a, b, wk in zip(qt, out, w):
        ref = pin.Quaternion(a[3], a[0], a[1], a[2]) * pin.Quaternion(pin.exp3(wk))
        np.testing.assert_allclose(
            pin.Quaternion(b[3], b[0], b[1], b[2]).toRotationMatrix(),
            ref.toRotationMatrix(),
            atol=1e-14,
        )


def test_skew_and_cross_rows():
    rng = np.random.default_rng(6)
    a, m = rng.normal(size=(5, 3)), rng.normal(size=(5, 3, 4))
    np.testing.assert_allclose(lie.skew(a) @ m, lie.cross_rows(a, m), atol=1e-15)
    np.testing.assert_allclose(lie.skew(a[0]) @ a[1], np.cross(a[0], a[1]), atol=1e-15)
