"""Rotation and rigid-motion formulas on stacked arrays: one definition for one and for N.

Every function takes arrays with any number of leading axes (``(3, 3)`` for one rotation,
``(N, 3, 3)`` for N) and returns the same leading axes, so that a loop closure, the task error
and the batched kinematics of a path are written once and evaluated either on Pinocchio's
placements at one configuration or on the placements of N configurations at once.

Conventions are Pinocchio's: quaternions are stored ``(x, y, z, w)``; ``log3``/``Jlog3`` are
``pin.log3``/``pin.Jlog3``; URDF roll-pitch-yaw is ``R = Rz(yaw) Ry(pitch) Rx(roll)``. For a
single argument (no leading axis) the functions that Pinocchio provides call it (numpy's
per-operation overhead would dominate such tiny arrays); the tests hold the numpy forms to
Pinocchio's.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

__all__ = [
    "skew",
    "cross",
    "cross_rows",
    "log3",
    "jlog3",
    "se3_v",
    "quat_to_matrix",
    "quat_times_exp",
    "rpy_to_matrix",
    "matrix_to_rpy",
    "rpy_rates_from_angular",
    "swap",
]

#: rotations within this angle [rad] of pi have an ill-conditioned ``log3``: batched callers
#: then take a sequential route (``log3(..., near_pi_nan=True)`` marks them with NaN)
NEAR_PI = 1e-3


def swap(a: np.ndarray) -> np.ndarray:
    """The transpose of the last two axes (``R^T`` for stacked rotations)."""
    return np.swapaxes(a, -1, -2)


def skew(w: np.ndarray) -> np.ndarray:
    """(..., 3) -> (..., 3, 3) cross-product matrices: ``skew(w) @ v == cross(w, v)``."""
    w = np.asarray(w, dtype=float)
    k = np.zeros(w.shape[:-1] + (3, 3))
    k[..., 0, 1], k[..., 0, 2], k[..., 1, 2] = -w[..., 2], w[..., 1], -w[..., 0]
    k[..., 1, 0], k[..., 2, 0], k[..., 2, 1] = w[..., 2], -w[..., 1], w[..., 0]
    return k


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a x b`` for (..., 3) vectors, by components (numpy's cross costs several times more
    on small stacked arrays)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def cross_rows(a: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``skew(a) @ m`` for (..., 3) vectors and (..., 3, k) matrices (column-wise a x m)."""
    a = a[..., :, None]
    out = np.empty(np.broadcast_shapes(a.shape, m.shape))
    out[..., 0, :] = a[..., 1, :] * m[..., 2, :] - a[..., 2, :] * m[..., 1, :]
    out[..., 1, :] = a[..., 2, :] * m[..., 0, :] - a[..., 0, :] * m[..., 2, :]
    out[..., 2, :] = a[..., 0, :] * m[..., 1, :] - a[..., 1, :] * m[..., 0, :]
    return out


def _series(
    theta: np.ndarray,
    exact: Callable[[np.ndarray], np.ndarray],
    small: Callable[[np.ndarray], np.ndarray],
    cut: float = 1e-4,
) -> np.ndarray:
    """``exact(theta)`` away from 0, its series ``small(theta)`` near 0 (no division by ~0)."""
    safe = np.where(theta < cut, 1.0, theta)
    return np.where(theta < cut, small(theta), exact(safe))


def log3(r: np.ndarray, near_pi_nan: bool = False) -> np.ndarray:
    """(..., 3, 3) rotations -> (..., 3) rotation vectors (``pin.log3``).

    Near pi the vector comes from the symmetric part of R (the axis up to its sign, which the
    skew part fixes), so the result stays accurate there; with ``near_pi_nan`` rotations within
    :data:`NEAR_PI` of pi are NaN instead, for callers that must not trust them.
    """
    r = np.asarray(r, dtype=float)
    if r.ndim == 2 and not near_pi_nan:
        return pin.log3(r)
    vee = np.stack(
        [r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]],
        axis=-1,
    )
    # atan2 of (sin, cos) keeps the angle accurate near 0 and pi, where arccos loses digits
    cos = (np.trace(r, axis1=-2, axis2=-1) - 1.0) / 2.0
    theta = np.arctan2(np.linalg.norm(vee, axis=-1) / 2.0, cos)
    f = _series(theta, lambda t: t / (2.0 * np.sin(np.minimum(t, np.pi - 1e-12))), _half)
    out = f[..., None] * vee
    near = theta > np.pi - NEAR_PI
    if np.any(near):
        if near_pi_nan:
            out = np.where(near[..., None], np.nan, out)
        else:
            with np.errstate(invalid="ignore", divide="ignore"):  # (the far samples' lanes)
                out = np.where(near[..., None], _log3_near_pi(r, theta, vee), out)
    return out


def _half(t: np.ndarray) -> np.ndarray:
    return 0.5 + t * t / 12.0


def _log3_near_pi(r: np.ndarray, theta: np.ndarray, vee: np.ndarray) -> np.ndarray:
    """log3 from the symmetric part, ``B = (R + R^T)/2 - cos(t) I = (1 - cos t) a a^T``: the
    column of B with the largest diagonal entry gives the axis a up to its sign, and the skew
    part ``2 sin(t) a`` the sign."""
    c = np.cos(theta)[..., None, None]
    b = (r + swap(r)) / 2.0 - c * np.eye(3)
    diag = np.diagonal(b, axis1=-2, axis2=-1)
    k = np.argmax(diag, axis=-1)
    col = np.take_along_axis(b, k[..., None, None], axis=-1)[..., 0]  # B[:, k]
    axis = col / np.linalg.norm(col, axis=-1, keepdims=True)
    sign = np.where(np.sum(axis * vee, axis=-1) < 0, -1.0, 1.0)
    return (sign * theta)[..., None] * axis


def _cot_coefficient(t: np.ndarray) -> np.ndarray:
    """``(1 - (t/2) cot(t/2)) / t^2``, the K^2 coefficient of Jlog3 and of V^-1.

    The closed form cancels about ``log10(12 / t^2)`` digits for small t: below 0.1 the
    series (to t^6, error below 1e-16) takes over.
    """
    return _series(
        t,
        lambda t: (1.0 - 0.5 * t / np.tan(0.5 * t)) / t**2,
        lambda t: 1.0 / 12.0 + t**2 / 720.0 + t**4 / 30240.0 + t**6 / 1209600.0,
        cut=0.1,
    )


def jlog3(w: np.ndarray) -> np.ndarray:
    """``pin.Jlog3`` at ``R = exp3(w)``: ``I + K/2 + c(t) K^2`` with ``K = skew(w)``."""
    w = np.asarray(w, dtype=float)
    if w.ndim == 1:
        return pin.Jlog3(pin.exp3(w))
    k = skew(w)
    c = _cot_coefficient(np.linalg.norm(w, axis=-1))
    return np.eye(3) + 0.5 * k + c[..., None, None] * (k @ k)


def se3_v(w: np.ndarray, inverse: bool = False) -> np.ndarray:
    """The SE(3) exponential's V(w) (translation part ``V v``), or its inverse."""
    w = np.asarray(w, dtype=float)
    t = np.linalg.norm(w, axis=-1)
    k = skew(w)
    kk = k @ k
    if inverse:
        return np.eye(3) - 0.5 * k + _cot_coefficient(t)[..., None, None] * kk
    # (1 - cos t) / t^2 = 2 sin^2(t/2) / t^2 has no cancellation; (t - sin t) / t^3 has
    a = _series(t, lambda t: 2.0 * (np.sin(0.5 * t) / t) ** 2, lambda t: 0.5 - t * t / 24.0)
    b = _series(
        t,
        lambda t: (t - np.sin(t)) / t**3,
        lambda t: 1.0 / 6.0 - t**2 / 120.0 + t**4 / 5040.0 - t**6 / 362880.0,
        cut=0.1,
    )
    return np.eye(3) + a[..., None, None] * k + b[..., None, None] * kk


def quat_to_matrix(qt: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions (x, y, z, w) -> (..., 3, 3) rotations."""
    qt = np.asarray(qt, dtype=float)
    x, y, z, w = qt[..., 0], qt[..., 1], qt[..., 2], qt[..., 3]
    r = np.empty(qt.shape[:-1] + (3, 3))
    r[..., 0, 0] = 1 - 2 * (y * y + z * z)
    r[..., 0, 1] = 2 * (x * y - z * w)
    r[..., 0, 2] = 2 * (x * z + y * w)
    r[..., 1, 0] = 2 * (x * y + z * w)
    r[..., 1, 1] = 1 - 2 * (x * x + z * z)
    r[..., 1, 2] = 2 * (y * z - x * w)
    r[..., 2, 0] = 2 * (x * z - y * w)
    r[..., 2, 1] = 2 * (y * z + x * w)
    r[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def quat_times_exp(qt: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``q * exp(w)`` for (..., 4) quaternions and (..., 3) local rotation vectors, normalised."""
    t = np.linalg.norm(w, axis=-1)
    s = _series(t, lambda t: np.sin(t / 2.0) / t, lambda t: 0.5 - t * t / 48.0)
    d = np.concatenate([s[..., None] * w, np.cos(t / 2.0)[..., None]], axis=-1)
    x1, y1, z1, w1 = np.moveaxis(qt, -1, 0)
    x2, y2, z2, w2 = np.moveaxis(d, -1, 0)
    out = np.stack(
        [
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        ],
        axis=-1,
    )
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def rpy_to_matrix(rpy: np.ndarray) -> np.ndarray:
    """(..., 3) URDF roll-pitch-yaw -> ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    rpy = np.asarray(rpy, dtype=float)
    if rpy.ndim == 1:
        return pin.rpy.rpyToMatrix(rpy)
    cr, sr = np.cos(rpy[..., 0]), np.sin(rpy[..., 0])
    cp, sp = np.cos(rpy[..., 1]), np.sin(rpy[..., 1])
    cy, sy = np.cos(rpy[..., 2]), np.sin(rpy[..., 2])
    r = np.empty(rpy.shape[:-1] + (3, 3))
    r[..., 0, 0], r[..., 0, 1], r[..., 0, 2] = (
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
    )
    r[..., 1, 0], r[..., 1, 1], r[..., 1, 2] = (
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
    )
    r[..., 2, 0], r[..., 2, 1], r[..., 2, 2] = -sp, cp * sr, cp * cr
    return r


def matrix_to_rpy(r: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotations -> (..., 3) URDF roll-pitch-yaw, pitch in [-pi/2, pi/2]
    (``pin.rpy.matrixToRpy``)."""
    r = np.asarray(r, dtype=float)
    if r.ndim == 2:
        return pin.rpy.matrixToRpy(r)
    out = np.empty(r.shape[:-2] + (3,))
    out[..., 2] = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    out[..., 1] = np.arctan2(-r[..., 2, 0], np.hypot(r[..., 0, 0], r[..., 1, 0]))
    out[..., 0] = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    return out


def rpy_rates_from_angular(rpy: np.ndarray) -> np.ndarray:
    """(..., 3) roll-pitch-yaw -> (..., 3, 3) ``E^-1`` with ``d(rpy)/dt = E^-1 omega`` for the
    world angular velocity omega (``pin.rpy.computeRpyJacobianInverse(rpy, WORLD)``)."""
    rpy = np.asarray(rpy, dtype=float)
    if rpy.ndim == 1:
        return pin.rpy.computeRpyJacobianInverse(rpy, pin.ReferenceFrame.WORLD)
    cp, sp = np.cos(rpy[..., 1]), np.sin(rpy[..., 1])
    cy, sy = np.cos(rpy[..., 2]), np.sin(rpy[..., 2])
    e = np.zeros(rpy.shape[:-1] + (3, 3))
    e[..., 0, 0], e[..., 0, 1] = cy / cp, sy / cp
    e[..., 1, 0], e[..., 1, 1] = -sy, cy
    e[..., 2, 0], e[..., 2, 1], e[..., 2, 2] = cy * sp / cp, sy * sp / cp, 1.0
    return e
