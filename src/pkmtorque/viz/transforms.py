"""Small rigid-transform helpers for placing meshcat objects (4 x 4 homogeneous matrices)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["align_y", "homog", "RX90"]


def align_y(d: np.ndarray) -> np.ndarray:
    """A rotation taking the y axis onto the unit vector d (meshcat's cylinders lie along y)."""
    y = np.array([0.0, 1.0, 0.0])
    d = np.asarray(d, dtype=float)
    n = np.linalg.norm(d)
    if n == 0:
        return np.eye(3)
    d = d / n
    c = float(y @ d)
    if c < -1 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    k = np.cross(y, d)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + kx + kx @ kx / (1 + c)


def homog(rot: np.ndarray | None = None, trans: Sequence[float] | None = None) -> np.ndarray:
    """The 4 x 4 transform of a rotation (default identity) and a translation [m]."""
    t = np.eye(4)
    if rot is not None:
        t[:3, :3] = rot
    if trans is not None:
        t[:3, 3] = trans
    return t


#: meshcat's cylinder axis (y) onto the URDF's (z)
RX90 = homog(np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]))
