"""Where the view looks from: the plane a planar mechanism moves in, and a camera framing a
set of points (the mechanism over the configurations shown)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import InputError

__all__ = ["FOV", "Camera", "frame_camera", "plane_normal", "screen_up"]

#: vertical field of view of the camera the scenes set [deg] (meshcat's own is 75)
FOV = 40.0


def plane_normal(mech, configurations: Any = None, tol: float = 1e-6) -> np.ndarray | None:
    """The normal of the plane a mechanism moves in, or None if it is not planar.

    Planar: at every configuration given, every joint's twist (world frame, at the world
    origin) has its angular velocity along one direction n and its linear velocity
    perpendicular to it.

    Args:
        mech: the mechanism.
        configurations: (nq,) or (N, nq) configurations (default: the seed q0).
        tol: relative tolerance.

    Returns:
        A unit normal (sign: see :class:`Camera`), or None.
    """
    model = mech.model
    if model.nv == 0:
        return None
    Q = np.atleast_2d(mech.q0 if configurations is None else np.asarray(configurations, float))
    data = model.createData()
    lin, ang = [], []
    for q in Q:
        pin.computeJointJacobians(model, data, q)
        jac = np.asarray(data.J)
        lin.append(jac[:3].T)
        ang.append(jac[3:].T)
    lin_a = np.vstack(lin)
    ang_a = np.vstack(ang)
    scale = max(float(np.abs(ang_a).max()), float(np.abs(lin_a).max()), 1.0)
    if np.abs(ang_a).max() > tol:
        # every rotation about one direction n ...
        _, s, vt = np.linalg.svd(ang_a, full_matrices=False)
        if s.size > 1 and s[1] > tol * s[0]:
            return None
        n = vt[0]
    else:
        # only translations: they must span at most a plane
        _, s, vt = np.linalg.svd(lin_a, full_matrices=True)
        if s.size >= 3 and s[2] > tol * s[0]:
            return None
        n = vt[-1]
    # ... and no velocity along n (at the world origin; then at every point)
    if np.abs(lin_a @ n).max() > tol * scale:
        return None
    return _orient_normal(n)


def screen_up(n: np.ndarray) -> np.ndarray:
    """The unit screen-up vector for a view along n: world z, or y when n is vertical."""
    z = np.array([0.0, 0.0, 1.0])
    if abs(float(n @ z)) > 0.999:
        up = np.array([0.0, 1.0, 0.0])
    else:
        up = z
    up = up - (up @ n) * n
    return up / np.linalg.norm(up)


def _orient_normal(n: np.ndarray) -> np.ndarray:
    """Pick the side to look from: right = up x n points along +x (else +y)."""
    n = np.asarray(n, dtype=float) / np.linalg.norm(n)
    up = screen_up(n)
    right = np.cross(up, n)
    for axis in range(3):
        if abs(right[axis]) > 1e-6:
            return n if right[axis] > 0 else -n
    return n


@dataclass
class Camera:
    """Where the view looks from, in the mechanism's coordinates [m].

    The camera sits at ``target + distance * normal``, looks at ``target`` with ``up``
    pointing up on screen and ``right = up x normal`` to the right; a perspective camera of
    ``fov`` degrees (vertical) and width / height ``aspect``. For a planar mechanism
    ``normal`` is its plane's normal, on the side that shows +x (else +y) to the right.

    Attributes:
        target: the point looked at [m]: the centre of the bounding box, or left of it when
            part of the view is kept free for an overlay.
        normal: unit vector from the target to the camera.
        up: unit screen-up vector.
        right: unit screen-right vector.
        distance: from target to camera [m].
        fov: vertical field of view [deg].
        aspect: width / height of the view it was framed for.
        planar: whether the mechanism was found (or said to be) planar.
        bbox: (2, 3) min and max corners of what it frames [m].
        size: the mechanism's size, the bounding-box diagonal [m].
        points: (N, 3) the points it frames [m].
        centre: the centre of the bounding box [m].
    """

    target: np.ndarray
    normal: np.ndarray
    up: np.ndarray
    right: np.ndarray
    distance: float
    fov: float
    aspect: float
    planar: bool
    bbox: np.ndarray
    size: float
    points: np.ndarray = field(repr=False, default_factory=lambda: np.zeros((0, 3)))
    centre: np.ndarray | None = None

    def __post_init__(self):
        if self.centre is None:
            self.centre = (self.bbox[0] + self.bbox[1]) / 2

    @property
    def position(self) -> np.ndarray:
        """The camera's position [m]."""
        return self.target + self.distance * self.normal

    def project(self, points: Any) -> np.ndarray:
        """Normalised device coordinates of world points: (N, 2), the view is [-1, 1]^2.

        Args:
            points: (N, 3) or (3,) points [m].
        """
        p = np.atleast_2d(np.asarray(points, dtype=float)) - self.target
        depth = self.distance - p @ self.normal
        t = math.tan(math.radians(self.fov) / 2)
        x = (p @ self.right) / (depth * t * self.aspect)
        y = (p @ self.up) / (depth * t)
        return np.column_stack([x, y])

    def meshcat_position(self) -> list[float]:
        """The camera's offset from the target in meshcat's camera node (y up)."""
        off = self.distance * self.normal
        if abs(float(self.normal[2])) > 0.999:
            # looking along meshcat's vertical: the orbit controls are at their pole;
            # a tiny offset towards -up decides which way is up on screen
            off = off - 1e-3 * self.distance * self.up
        return [float(off[0]), float(off[2]), float(-off[1])]


def frame_camera(
    points: np.ndarray,
    normal: np.ndarray | None,
    *,
    aspect: float = 4 / 3,
    fill: float = 0.8,
    fov: float = FOV,
    reserve_left: float = 0.0,
    margin: float = 0.0,
) -> Camera:
    """Frame points: look at their centre from far enough that they fill ``fill`` of the
    view's half-width or half-height, whichever binds.

    Args:
        points: (N, 3) points to show [m].
        normal: unit viewing direction (camera side), or None for a three-quarter view.
        aspect: width / height of the view.
        fill: fraction of the view the points may fill, in (0, 1].
        fov: vertical field of view [deg].
        reserve_left: fraction of the view's width kept free on the left (for an overlay);
            the points are framed in the rest, the camera looking left of their centre.
        margin: room kept around every point, e.g. the radius of its marker [m].

    Raises:
        InputError: fill, aspect or reserve_left out of range.
    """
    if not 0 < fill <= 1:
        raise InputError(f"fill: expected a fraction in (0, 1], got {fill}")
    if not aspect > 0:
        raise InputError(f"aspect: expected a positive width / height, got {aspect}")
    if not 0 <= reserve_left < 0.8:
        raise InputError(f"reserve_left: expected a fraction in [0, 0.8), got {reserve_left}")
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if not len(pts):
        pts = np.zeros((1, 3))
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    size = float(np.linalg.norm(hi - lo))
    if size < 1e-9:
        size = 0.1
        margin = max(margin, 0.05)
    planar = normal is not None
    # a three-quarter view from the front (+x), a little to the left (+y) and above
    n = np.array([1.0, 0.6, 0.5]) if normal is None else np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    up = screen_up(n)
    right = np.cross(up, n)
    basis = np.column_stack([right, up, n])
    local = pts @ basis
    c = basis @ ((local.min(axis=0) + local.max(axis=0)) / 2)
    t = math.tan(math.radians(fov) / 2)
    f = float(reserve_left)
    m = float(margin)

    def distance_for(centre):
        x, y, z = ((pts - centre) @ basis).T
        need = (
            np.maximum(
                (np.abs(x) + m) / (t * aspect * fill * (1 - f)), (np.abs(y) + m) / (t * fill)
            )
            + z
        )
        return float(max(need.max(), z.max() + m + 0.02 * size, 1e-3)), x, y, z

    # perspective makes the near side look bigger: centre the projected extents instead
    for _ in range(3):
        d, x, y, z = distance_for(c)
        nx = x / ((d - z) * t * aspect)
        ny = y / ((d - z) * t)
        c = (
            c
            + right * (nx.max() + nx.min()) / 2 * d * t * aspect
            + up * (ny.max() + ny.min()) / 2 * d * t
        )
    distance = distance_for(c)[0]
    # the centre at x = f in normalised device coordinates: the middle of the free part
    target = c - f * distance * t * aspect * right
    return Camera(
        target, n, up, right, distance, fov, aspect, planar, np.vstack([lo, hi]), size, pts, c
    )
