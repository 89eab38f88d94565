"""3D views of a mechanism in `meshcat <https://github.com/meshcat-dev/meshcat-python>`_.

A :class:`Scene` draws a :class:`~pkmtorque.mechanism.Mechanism` at a configuration q (or
animates a path of them) into a ``meshcat.Visualizer``:

- the URDF's visual geometry where it has some (boxes, cylinders, spheres and STL / OBJ / DAE
  meshes), read with ``yourdfpy``;
- a skeleton for the links without visuals: joints as spheres, links as cylinders from their
  joint to the next joints and to their child frames (loop frames, the end-effector, ...);
- the loop closures as translucent green spheres at both frames of each loop, the
  end-effector frame as a red-green-blue triad;
- the actuated joints as larger spheres coloured by their share of the peak torque
  ``|tau_i| / max_k |tau_k|`` (blue 0 -> red 1) when torques are given, orange otherwise;
- the force part of the end-effector wrench as a magenta arrow from the end-effector
  origin, its longest one 0.3 x the mechanism's size.

The camera frames the bounding box of every frame origin and piece of geometry over the
configurations shown; a planar mechanism (every joint twist in one plane, or
``plane_normal``) is seen along its plane's normal. The whole mechanism is drawn shifted by
minus the box's centre (the node ``/meshcat/pkmtorque``), so that meshcat's orbit controls
turn about the mechanism.

Without a viewer a :class:`Scene` records the commands offline (no server, no port) and
:meth:`Scene.html` gives meshcat's static page, self-contained (the viewer's JavaScript
inlined, every mesh embedded): :func:`export_html` and :func:`export_path_html` write it,
with an overlay listing the actuator torques frame by frame. :func:`serve` starts the live
meshcat server on localhost instead.

Why ``yourdfpy`` and not ``pin.buildGeomFromUrdf``: the scene only needs each visual's
link, origin, shape, colour and mesh file name, which yourdfpy parses without loading any
mesh (pinocchio's GeometryModel builds collision structures of every mesh through coal,
slow for big meshes, and fails as a whole on the first missing file). Resolving the mesh
paths ourselves gives every visual its own clear message, the ``package:///x.stl``
(URDF-folder) form and the example-robot-data share folder, and the link frames are
pinocchio's own (``model`` has one BODY frame per URDF link), so geometry and kinematics
agree by construction.

meshcat (and yourdfpy) are imported inside the functions: ``import pkmtorque`` stays fast.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import InputError, MechanismFileError, MissingDependency, PkmError, ShapeError

__all__ = [
    "Scene",
    "Camera",
    "Visual",
    "VizWarning",
    "export_html",
    "export_path_html",
    "export_trajectory_html",
    "serve",
    "stop",
    "screenshot",
    "find_chromium",
    "urdf_visuals",
    "resolve_mesh",
    "package_search_dirs",
    "plane_normal",
    "torque_shares",
    "share_colors",
]

#: vertical field of view of the camera the scenes set [deg] (meshcat's own is 75)
FOV = 40.0

_C_JOINT = (0.22, 0.22, 0.25)
_C_LINK = (0.55, 0.57, 0.62)
_C_ACTUATOR = (1.0, 0.55, 0.0)
_C_LOOP = (0.1, 0.78, 0.25)
_C_WRENCH = (0.85, 0.05, 0.8)
_C_DEFAULT_VISUAL = (0.7, 0.7, 0.72, 1.0)
_BLUE = np.array([0.13, 0.33, 1.0])
_RED = np.array([0.95, 0.08, 0.08])
_LOOP_OPACITY = 0.55
#: colour steps of the actuators in an animation (their share rounded to 1 / _LEVELS)
_LEVELS = 16

#: sizes as fractions of the mechanism's size (its bounding-box diagonal)
_R_JOINT = 0.018
_R_ACTUATOR = 0.032
_R_LINK = 0.008
_R_LOOP = 0.042
_L_TRIAD = 0.1
_L_ARROW = 0.3

_BODY_LIKE = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT)


class VizWarning(UserWarning):
    """A piece of geometry could not be drawn (e.g. a missing mesh): drawn as a skeleton."""


# ---------------------------------------------------------------------------- colours
def torque_shares(tau: Any) -> np.ndarray:
    """Each actuator's share of the peak torque, ``|tau_i| / max_k |tau_k|``.

    Args:
        tau: (n,) torques [N·m or N], or (N, n) for N frames (each row on its own peak).

    Returns:
        Shares in [0, 1], same shape (zeros where every torque is zero).

    Raises:
        ShapeError: NaN or infinite torques.
    """
    t = np.abs(np.asarray(tau, dtype=float))
    if not np.all(np.isfinite(t)):
        raise ShapeError("torques hold NaN or infinite values")
    peak = t.max(axis=-1, keepdims=True) if t.size else np.zeros(t.shape[:-1] + (1,))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(peak > 0, t / np.where(peak > 0, peak, 1.0), 0.0)


def share_colors(shares: Any) -> np.ndarray:
    """The blue -> red colour map: share 0 blue, 1 red (linear in RGB).

    Args:
        shares: values in [0, 1] (clipped), any shape.

    Returns:
        RGB in [0, 1], shape ``shares.shape + (3,)``.
    """
    s = np.clip(np.asarray(shares, dtype=float), 0.0, 1.0)[..., None]
    return (1.0 - s) * _BLUE + s * _RED


def _hex(rgb: Sequence[float]) -> int:
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgb[:3])
    return (r << 16) | (g << 8) | b


def _css(rgb: Sequence[float]) -> str:
    return f"#{_hex(rgb):06x}"


# ---------------------------------------------------------------------------- URDF visuals
@dataclass(frozen=True)
class Visual:
    """One URDF ``<visual>`` element.

    Attributes:
        link: the link it belongs to.
        kind: ``"box"``, ``"cylinder"``, ``"sphere"`` or ``"mesh"``.
        origin: (4, 4) placement in the link frame [m].
        size: box (x, y, z) [m]; cylinder (radius, length) [m]; sphere (radius,) [m];
            mesh (sx, sy, sz) scale factors.
        rgba: colour and opacity in [0, 1].
        mesh: the resolved mesh file (meshes only).
    """

    link: str
    kind: str
    origin: np.ndarray
    size: tuple[float, ...]
    rgba: tuple[float, float, float, float] = _C_DEFAULT_VISUAL
    mesh: Path | None = None


def _example_robot_data_share() -> list[Path]:
    """``<site-packages>/cmeel.prefix/share`` folders (example-robot-data's meshes)."""
    out: list[Path] = []
    for entry in sys.path:
        if not entry:
            continue
        cand = Path(entry) / "cmeel.prefix" / "share"
        if cand.is_dir() and cand not in out:
            out.append(cand)
    return out


def package_search_dirs(package_dirs: Iterable[str | Path] = ()) -> list[Path]:
    """Folders searched for ``package://NAME/...``: the given ones, ``ROS_PACKAGE_PATH``,
    then example-robot-data's share folder.

    Args:
        package_dirs: extra folders, each holding packages (``DIR/NAME/...``) or being one
            (``DIR`` named ``NAME``).
    """
    dirs = [Path(p) for p in package_dirs]
    for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if p:
            dirs.append(Path(p))
    dirs.extend(_example_robot_data_share())
    return list(dict.fromkeys(dirs))


def resolve_mesh(
    filename: str, urdf_path: str | Path, package_dirs: Iterable[str | Path] = ()
) -> Path:
    """The file a URDF mesh ``filename`` names.

    - ``package:///x.stl`` (empty package name): relative to the URDF's folder;
    - ``package://NAME/x.stl``: ``DIR/NAME/x.stl`` for each folder of
      :func:`package_search_dirs` (or ``DIR/x.stl`` where ``DIR`` is named ``NAME``), then the
      URDF's folder and its parents (a package laid out around its URDF);
    - ``file://`` URLs and absolute paths as they are; relative paths from the URDF's folder.

    Args:
        filename: the ``filename`` attribute of ``<mesh>``.
        urdf_path: the URDF file.
        package_dirs: extra package folders.

    Returns:
        An existing file.

    Raises:
        MechanismFileError: no such file (the message lists where it looked).
    """
    urdf_path = Path(urdf_path)
    base = urdf_path.resolve().parent
    tried: list[Path] = []
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        if rest.startswith("/"):
            tried.append(base / rest.lstrip("/"))
        else:
            name, _, sub = rest.partition("/")
            for d in package_search_dirs(package_dirs):
                tried.append(d / name / sub)
                if d.name == name:
                    tried.append(d / sub)
            for parent in [base, *base.parents]:
                if parent.name == name:
                    tried.append(parent / sub)
            tried.append(base / sub)
    elif filename.startswith("file://"):
        tried.append(Path(filename[len("file://") :]))
    else:
        p = Path(filename)
        tried.append(p if p.is_absolute() else base / p)
    for cand in tried:
        if cand.is_file():
            return cand
    uniq = list(dict.fromkeys(tried))
    where = ", ".join(str(t) for t in uniq[:6])
    more = f" (and {len(uniq) - 6} more)" if len(uniq) > 6 else ""
    raise MechanismFileError(
        urdf_path,
        f"mesh '{filename}' not found (looked for: {where}"
        f"{more}); give its package folder with --package-dir "
        "(package_dirs=...)",
    )


def urdf_visuals(
    urdf_path: str | Path, package_dirs: Iterable[str | Path] = (), *, strict: bool = False
) -> dict[str, list[Visual]]:
    """The visual elements of a URDF, by link, mesh files resolved.

    Args:
        urdf_path: the URDF file.
        package_dirs: folders for ``package://NAME/...`` (see :func:`resolve_mesh`).
        strict: raise on a missing mesh instead of warning and leaving it out.

    Returns:
        Link name -> its visuals (links without any are absent).

    Raises:
        MechanismFileError: the URDF cannot be parsed; a missing mesh when ``strict``.
        MissingDependency: yourdfpy is not installed.

    Warns:
        VizWarning: a mesh file is missing (that visual is left out; a link left without
            visuals is drawn as a skeleton).
    """
    try:
        import yourdfpy
    except ImportError:
        raise MissingDependency(
            "reading URDF visuals needs yourdfpy: pip install yourdfpy"
        ) from None
    urdf_path = Path(urdf_path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            urdf = yourdfpy.URDF.load(
                str(urdf_path),
                build_scene_graph=False,
                load_meshes=False,
                load_collision_meshes=False,
            )
    except Exception as exc:  # yourdfpy raises many kinds; all mean "cannot read it"
        raise MechanismFileError(
            urdf_path,
            f"cannot read the URDF's visuals: {str(exc).splitlines()[0] if str(exc) else exc!r}",
        ) from None
    named = {m.name: m for m in (urdf.robot.materials or []) if m.name}
    out: dict[str, list[Visual]] = {}
    for link in urdf.robot.links:
        for vis in link.visuals or []:
            v = _visual(link.name, vis, named, urdf_path, package_dirs, strict)
            if v is not None:
                out.setdefault(link.name, []).append(v)
    return out


def _rgba(material, named) -> tuple[float, float, float, float]:
    if material is None:
        return _C_DEFAULT_VISUAL
    color = getattr(material, "color", None)
    if color is None and material.name in named:
        color = getattr(named[material.name], "color", None)
    if color is None or getattr(color, "rgba", None) is None:
        return _C_DEFAULT_VISUAL
    r, g, b, a = (float(x) for x in np.asarray(color.rgba, dtype=float).ravel()[:4])
    return (r, g, b, a)


def _visual(link: str, vis, named, urdf_path: Path, package_dirs, strict: bool) -> Visual | None:
    origin = np.eye(4) if vis.origin is None else np.asarray(vis.origin, dtype=float)
    geom = vis.geometry
    rgba = _rgba(vis.material, named)
    if geom is None:
        return None
    if geom.box is not None:
        return Visual(link, "box", origin, tuple(float(s) for s in geom.box.size), rgba)
    if geom.cylinder is not None:
        return Visual(
            link,
            "cylinder",
            origin,
            (float(geom.cylinder.radius), float(geom.cylinder.length)),
            rgba,
        )
    if geom.sphere is not None:
        return Visual(link, "sphere", origin, (float(geom.sphere.radius),), rgba)
    if geom.mesh is not None:
        scale = geom.mesh.scale
        if scale is None:
            sc = (1.0, 1.0, 1.0)
        else:
            arr = np.atleast_1d(np.asarray(scale, dtype=float)).ravel()
            sc = tuple(float(x) for x in (np.repeat(arr, 3) if arr.size == 1 else arr[:3]))
        try:
            path = resolve_mesh(geom.mesh.filename, urdf_path, package_dirs)
        except MechanismFileError as exc:
            if strict:
                raise
            warnings.warn(f"{exc} -- link '{link}' is drawn without it", VizWarning, stacklevel=4)
            return None
        return Visual(link, "mesh", origin, sc, rgba, path)
    return None


_BOUNDS_CACHE: dict[Path, np.ndarray | None] = {}


def _mesh_bounds(path: Path) -> np.ndarray | None:
    """(2, 3) min / max of a mesh file's vertices (file units), or None if unreadable."""
    if path in _BOUNDS_CACHE:
        return _BOUNDS_CACHE[path]
    out: np.ndarray | None = None
    try:
        suffix = path.suffix.lower()
        if suffix == ".stl":
            raw = path.read_bytes()
            n = int.from_bytes(raw[80:84], "little") if len(raw) >= 84 else -1
            if n >= 0 and len(raw) == 84 + 50 * n:
                rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
                v = np.frombuffer(raw, rec, count=n, offset=84)["v"].reshape(-1, 3)
            else:
                text = raw.decode("ascii", "ignore")
                v = np.array(re.findall(r"vertex\s+(\S+)\s+(\S+)\s+(\S+)", text), dtype=float)
        elif suffix == ".obj":
            rows = [
                ln.split()[1:4]
                for ln in path.read_text(errors="ignore").splitlines()
                if ln.startswith("v ")
            ]
            v = np.array(rows, dtype=float)
        else:
            import trimesh

            mesh = trimesh.load(str(path), force="mesh", process=False)
            v = np.asarray(mesh.bounds, dtype=float)
        v = np.asarray(v, dtype=float).reshape(-1, 3)
        v = v[np.all(np.isfinite(v), axis=1)]
        if v.size:
            out = np.vstack([v.min(axis=0), v.max(axis=0)])
    except Exception:  # bounds are a nicety for framing: never fail on them
        out = None
    _BOUNDS_CACHE[path] = out
    return out


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


def _visual_corners(v: Visual) -> np.ndarray | None:
    """(8, 3) corners of a visual's bounding box in its own (origin) frame [m]."""
    if v.kind == "box":
        h = np.asarray(v.size) / 2
        return _box_corners(-h, h)
    if v.kind == "cylinder":
        r, length = v.size
        h = np.array([r, r, length / 2])
        return _box_corners(-h, h)
    if v.kind == "sphere":
        h = np.full(3, v.size[0])
        return _box_corners(-h, h)
    if v.mesh is not None:
        b = _mesh_bounds(v.mesh)
        if b is None:
            return None
        return _box_corners(b[0], b[1]) * np.asarray(v.size)
    return None


# ---------------------------------------------------------------------------- geometry helpers
def _align_y(d: np.ndarray) -> np.ndarray:
    """A rotation taking the y axis onto the unit vector d."""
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


def _homog(rot: np.ndarray | None = None, trans: Sequence[float] | None = None) -> np.ndarray:
    t = np.eye(4)
    if rot is not None:
        t[:3, :3] = rot
    if trans is not None:
        t[:3, 3] = trans
    return t


_RX90 = _homog(np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]))  # meshcat y axis -> URDF z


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


def _screen_up(n: np.ndarray) -> np.ndarray:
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
    up = _screen_up(n)
    right = np.cross(up, n)
    for axis in range(3):
        if abs(right[axis]) > 1e-6:
            return n if right[axis] > 0 else -n
    return n


# ---------------------------------------------------------------------------- the camera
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
    up = _screen_up(n)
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


# ---------------------------------------------------------------------------- offline viewer
class _Recorder:
    """A stand-in for meshcat's ViewerWindow that keeps the scene tree in this process, as
    meshcat's server does, so that the static page needs no server."""

    web_url = None
    server_proc = None

    def __init__(self):
        from meshcat.servers.tree import SceneTree

        self.tree = SceneTree()

    def send(self, command) -> None:
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        cmd = data["type"]
        path = [p for p in data.get("path", "").split("/") if p]
        packed = umsgpack.packb(data)
        if cmd == "set_transform":
            find_node(self.tree, path).transform = packed
        elif cmd == "set_object":
            node = find_node(self.tree, path)
            node.object = packed
            node.properties = []
        elif cmd == "set_property":
            find_node(self.tree, path).properties.append(packed)
        elif cmd == "set_animation":
            find_node(self.tree, path).animation = packed
        elif cmd == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                if path[-1] in parent:
                    del parent[path[-1]]
            else:
                self.tree = SceneTree()

    def get_scene(self) -> str:
        from meshcat.servers.tree import walk

        commands, animations = [], []
        for node in walk(self.tree):
            if node.object is not None:
                commands.append(create_command(node.object))
            commands.extend(create_command(p) for p in node.properties)
            if node.transform is not None:
                commands.append(create_command(node.transform))
            if node.animation is not None:
                animations.append(create_command(node.animation))
        # the animations last, once every object they bind to exists (meshcat's server
        # sends them in tree order, the root's first)
        commands.extend(animations)
        return _PAGE.format(mainminjs=_viewer_js(), commands="".join(commands))

    def open(self):  # pragma: no cover - nothing to open
        return self

    def close(self) -> None:
        pass


def _viewer_js() -> str:
    """meshcat's viewer, the JavaScript its static pages inline."""
    import meshcat

    return (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(
        encoding="utf-8"
    )


def create_command(data: bytes) -> str:
    """One packed command as JavaScript for the page, as meshcat's server writes it (here
    without importing the server, tornado and zmq)."""
    import base64

    return (
        '\nfetch("data:application/octet-binary;base64,{}")\n'
        "    .then(res => res.arrayBuffer())\n"
        "    .then(buffer => viewer.handle_command_bytearray(new Uint8Array(buffer)));\n"
    ).format(base64.b64encode(data).decode("utf-8"))


_PAGE = """<!DOCTYPE html>
<html>
    <head> <meta charset=utf-8> <title>MeshCat</title> </head>
    <body>
        <div id="meshcat-pane">
        </div>
        <script>
            {mainminjs}
        </script>
        <script>
            var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
            {commands}
        </script>
         <style>
            body {{margin: 0; }}
            #meshcat-pane {{
                width: 100vw;
                height: 100vh;
                overflow: hidden;
            }}
        </style>
        <script id="embedded-json"></script>
    </body>
</html>
"""

_OVERLAY = """
<div id="pkm-overlay" style="position:absolute;left:10px;bottom:10px;z-index:10;
 background:rgba(255,255,255,0.88);color:#222;font:12px/1.35 sans-serif;padding:8px 10px;
 border-radius:6px;box-shadow:0 1px 4px rgba(0,0,0,0.25);width:220px"></div>
<script>
(function () {
  var D = __DATA__;
  var box = document.getElementById("pkm-overlay");
  function el(tag, style, text) {
    var e = document.createElement(tag);
    if (style) e.style.cssText = style;
    if (text !== undefined) e.textContent = text;
    return e;
  }
  box.appendChild(el("div", "font-weight:bold;margin-bottom:3px", D.title));
  var bars = [], vals = [];
  for (var i = 0; i < D.names.length; i++) {
    var row = el("div", "display:flex;align-items:center;gap:6px;margin:2px 0");
    row.appendChild(el("span", "min-width:28px;overflow:hidden;text-overflow:ellipsis;" +
                       "white-space:nowrap;max-width:60px", D.names[i]));
    var track = el("span", "flex:1;height:10px;background:#e3e3e3;border-radius:2px;" +
                   "position:relative");
    var bar = el("span", "position:absolute;left:0;top:0;bottom:0;border-radius:2px");
    track.appendChild(bar);
    row.appendChild(track);
    var val = el("span", "min-width:84px;text-align:right;font-family:monospace;" +
                 "font-size:11px");
    row.appendChild(val);
    box.appendChild(row);
    bars.push(bar);
    vals.push(val);
  }
  var peak = el("div", "margin-top:3px");
  box.appendChild(peak);
  var legend = el("div", "display:flex;align-items:center;gap:4px;margin-top:4px;" +
                  "font-size:11px;color:#444");
  legend.appendChild(el("span", "", "0"));
  legend.appendChild(el("span", "flex:1;height:8px;background:linear-gradient(to right," +
                        D.blue + "," + D.red + ")"));
  legend.appendChild(el("span", "", "1 = max |tau|"));
  box.appendChild(legend);
  var extra = el("div", "margin-top:3px;color:#444");
  box.appendChild(extra);
  var last = -1;
  function show(k) {
    for (var i = 0; i < D.names.length; i++) {
      var t = D.taus[k][i];
      bars[i].style.width = (D.scale > 0 ? 100 * Math.abs(t) / D.scale : 0) + "%";
      bars[i].style.background = D.colors[k][i];
      vals[i].textContent = (t >= 0 ? "+" : "") + t.toPrecision(3) + " " + D.units[i];
    }
    peak.textContent = "max |tau| = " + D.peaks[k].toPrecision(4) +
      (D.taus.length > 1 ? "   frame " + (k + 1) + "/" + D.taus.length : "");
    extra.textContent = D.wrench[Math.min(k, D.wrench.length - 1)] || "";
    last = k;
  }
  show(0);
  if (D.taus.length > 1) {
    var tick = function () {
      var t = 0;
      try {
        var acts = viewer.animator.actions || [];
        for (var j = 0; j < acts.length; j++) t = Math.max(t, acts[j].time);
      } catch (e) { t = 0; }
      var k = Math.min(D.taus.length - 1, Math.max(0, Math.floor(t * D.fps + 1e-6)));
      if (k !== last) show(k);
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }
})();
</script>
"""


_SEEK = """
<script>
(function () {
  // page.html#frame=K: pause the animation at frame K (0-based)
  var m = /(?:^#|&)frame=(\\d+)/.exec(location.hash);
  if (!m) return;
  var k = parseInt(m[1], 10), fps = __FPS__, tries = 0;
  function go() {
    var a = viewer.animator;
    if (a && a.actions && a.actions.length) {
      a.pause();
      a.seek((k + 0.5) / fps);
      return;
    }
    if (tries++ < 1200) requestAnimationFrame(go);
  }
  requestAnimationFrame(go);
})();
</script>
"""


def _import_meshcat():
    """meshcat, without the deprecation warning its server module gives on import."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            import meshcat
    except ImportError:
        raise MissingDependency("the 3D viewer needs meshcat: pip install meshcat") from None
    return meshcat


def _new_visualizer(viewer=None):
    meshcat = _import_meshcat()
    if viewer is not None:
        return viewer
    return meshcat.Visualizer(window=_Recorder())


def _unit(shortname: str) -> str:
    """N for a prismatic joint, N·m otherwise (from pinocchio's joint short name)."""
    prismatic = shortname.startswith("JointModelP") and not shortname.startswith("JointModelPlanar")
    return "N" if prismatic else "N·m"


def _sanitize(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", str(name)) or "_"


# ---------------------------------------------------------------------------- the scene
class Scene:
    """A mechanism drawn in a meshcat viewer.

    Args:
        mech: the mechanism.
        viewer: a ``meshcat.Visualizer`` (e.g. one connected to a live server); default: an
            offline recorder whose static page :meth:`html` gives.
        package_dirs: folders for ``package://NAME/...`` meshes.
        plane_normal: the normal of the plane the mechanism moves in (viewed along it);
            default: detected from the joint twists, a three-quarter view if not planar.
        strict_meshes: raise :class:`~pkmtorque.errors.MechanismFileError` on a missing mesh
            instead of warning (:class:`VizWarning`) and drawing that link as a skeleton.
        aspect: width / height of the view the camera is framed for.
        fill: fraction of the view's half-width or half-height the mechanism fills.
        fov: the camera's vertical field of view [deg].
        urdf: the URDF whose visuals to draw (default: the mechanism's own model file; for a
            mechanism built in code).

    Raises:
        MissingDependency: meshcat (or yourdfpy) is not installed.
        MechanismFileError: unreadable URDF; a missing mesh with ``strict_meshes``.
    """

    def __init__(
        self,
        mech,
        viewer=None,
        *,
        package_dirs: Iterable[str | Path] = (),
        plane_normal: Sequence[float] | None = None,
        strict_meshes: bool = False,
        aspect: float = 4 / 3,
        fill: float = 0.8,
        fov: float = FOV,
        urdf: str | Path | None = None,
    ):
        self.mech = mech
        self.model = mech.model
        self.data = self.model.createData()
        self.vis = _new_visualizer(viewer)
        self.root = self.vis["pkmtorque"]
        self.aspect = float(aspect)
        self.fill = float(fill)
        self.fov = float(fov)
        self.camera: Camera | None = None
        self._normal = None
        if plane_normal is not None:
            n = np.asarray(plane_normal, dtype=float).ravel()
            if n.shape != (3,) or not np.all(np.isfinite(n)) or np.linalg.norm(n) == 0:
                raise InputError(
                    f"plane_normal: expected 3 finite numbers, not all zero, got {list(n)}"
                )
            self._normal = n / np.linalg.norm(n)
        self._visuals: dict[str, list[Visual]] = {}
        spec = getattr(mech, "spec", None)
        model_file = getattr(spec, "model_file", None) if spec is not None else None
        fmt = getattr(spec, "model_format", "urdf") if spec is not None else "urdf"
        if urdf is not None:
            if not Path(urdf).is_file():
                raise InputError(f"{urdf}: no such URDF file")
            model_file, fmt = Path(urdf), "urdf"
        if model_file is not None and fmt == "urdf" and Path(model_file).is_file():
            self._visuals = urdf_visuals(model_file, package_dirs, strict=strict_meshes)
        self._built = False
        self._size = 1.0
        self._act_paths: list[str] = []
        self._levels = False
        self._anim_fps: float | None = None
        self._overlay: dict[str, Any] | None = None
        self._has_wrench = False
        self._wrench_scale = 0.0
        self._units = [_unit(self.model.joints[j].shortname()) for j in mech.actuator_joints]
        self._style()

    # ---------------------------------------------------------------- kinematics
    def _placements(self, q: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return (
            [m.homogeneous.copy() for m in self.data.oMi],
            [m.homogeneous.copy() for m in self.data.oMf],
        )

    def _configs(self, Q: Any) -> np.ndarray:
        Q = np.asarray(Q, dtype=float)
        if Q.ndim == 1:
            Q = Q[None]
        if Q.ndim != 2 or Q.shape[1] != self.model.nq or not len(Q):
            raise ShapeError(
                f"expected configurations of shape (N, {self.model.nq}), got {Q.shape}"
            )
        if not np.all(np.isfinite(Q)):
            raise ShapeError("configurations hold NaN or infinite values")
        return Q

    def _forces(self, wrench: Any, n_frames: int) -> np.ndarray | None:
        """(N, 3) force parts of the wrench [N] (world axes), or None."""
        if wrench is None:
            return None
        comps = tuple(self.mech.wrench_components)
        w = np.asarray(wrench, dtype=float)
        if w.ndim == 1:
            w = np.broadcast_to(w, (n_frames, w.size))
        if w.ndim != 2 or w.shape != (n_frames, len(comps)):
            raise ShapeError(
                f"wrench: expected {len(comps)} values ({', '.join(comps)}) or "
                f"({n_frames}, {len(comps)}), got shape {np.shape(wrench)}"
            )
        if not np.all(np.isfinite(w)):
            raise ShapeError("wrench holds NaN or infinite values")
        f = np.zeros((n_frames, 3))
        for k, c in enumerate(comps):
            if c in ("fx", "fy", "fz"):
                f[:, "xyz".index(c[1])] = w[:, k]
        return f

    def _torques(self, tau: Any, n_frames: int) -> np.ndarray | None:
        if tau is None:
            return None
        n = len(self.mech.actuated)
        t = np.asarray(tau, dtype=float)
        if t.ndim == 1:
            t = np.broadcast_to(t, (n_frames, t.size))
        if t.ndim != 2 or t.shape != (n_frames, n):
            raise ShapeError(
                f"tau: expected {n} values ({', '.join(self.mech.actuated)}) or "
                f"({n_frames}, {n}), got shape {np.shape(tau)}"
            )
        if not np.all(np.isfinite(t)):
            raise ShapeError("tau holds NaN or infinite values")
        return np.array(t)

    def _points(self, Q: np.ndarray) -> np.ndarray:
        """Every frame origin and visual bounding-box corner over the configurations [m]."""
        model = self.model
        corners = []
        for f in model.frames:
            for v in self._visuals.get(f.name, []) if f.type == pin.FrameType.BODY else []:
                c = _visual_corners(v)
                if c is not None:
                    corners.append((model.getFrameId(f.name, pin.FrameType.BODY), v.origin, c))
        pts = []
        for q in Q:
            omi, omf = self._placements(q)
            pts.append(np.array([m[:3, 3] for m in omi[1:]] + [m[:3, 3] for m in omf]))
            for fid, origin, c in corners:
                t = omf[fid] @ origin
                pts.append(c @ t[:3, :3].T + t[:3, 3])
        return np.vstack(pts)

    # ---------------------------------------------------------------- scene set-up
    def _style(self) -> None:
        vis = self.vis
        vis["/Background"].set_property("top_color", [0.99, 0.99, 1.0])
        vis["/Background"].set_property("bottom_color", [0.80, 0.84, 0.90])

    def frame(self, Q: Any, *, wrench: Any = None, overlay: bool = False) -> Camera:
        """Point the camera at the mechanism over configurations (without drawing it).

        Frames every joint and frame origin, the visuals' bounding boxes, the markers, the
        end-effector triad and the wrench arrow.

        Args:
            Q: (nq,) or (N, nq) configurations.
            wrench: the wrench drawn with them (its arrow is framed too).
            overlay: keep the left 30 % of the view free for the torque overlay.

        Returns:
            The :class:`Camera` (also in :attr:`camera`).
        """
        import meshcat.geometry as mg
        import meshcat.transformations as tf

        Q = self._configs(Q)
        forces = self._forces(wrench, len(Q))
        pts = self._points(Q)
        size = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))) or 0.1
        if not self._built:
            self._size = size
        L = self._size
        extra = []
        fmax = float(np.linalg.norm(forces, axis=1).max()) if forces is not None else 0.0
        if self.mech.ee_fid is not None:
            for k, q in enumerate(Q):
                _, omf = self._placements(q)
                m = omf[self.mech.ee_fid]
                extra.extend(m[:3, 3] + _L_TRIAD * L * m[:3, :3].T)
                if fmax > 0:
                    extra.append(m[:3, 3] + _L_ARROW * L * forces[k] / fmax)
        if extra:
            pts = np.vstack([pts, extra])
        normal = self._normal
        if normal is None:
            normal = plane_normal(self.mech, Q)
        cam = frame_camera(
            pts,
            normal,
            aspect=self.aspect,
            fill=self.fill,
            fov=self.fov,
            reserve_left=0.3 if overlay else 0.0,
            margin=_R_LOOP * L,
        )
        self.camera = cam
        vis = self.vis
        self.root.set_transform(tf.translation_matrix(-cam.target))
        far = cam.distance + 20 * cam.size
        vis["/Cameras/default/rotated"].set_object(
            mg.PerspectiveCamera(fov=cam.fov, aspect=cam.aspect, near=cam.distance / 100, far=far)
        )
        vis["/Cameras/default/rotated/<object>"].set_property("position", cam.meshcat_position())
        vis["/Axes"].set_property("visible", False)
        # meshcat's grid is 20 m wide, lying through the origin: a floor of our own instead,
        # sized on the mechanism, under it (none for a planar view, it would cross it)
        vis["/Grid"].set_property("visible", False)
        if not cam.planar:
            self._floor(cam)
        return cam

    def _floor(self, cam: Camera) -> None:
        """Grid lines on the floor of the bounding box, 1.5 x its size wide."""
        import meshcat.geometry as mg

        spacing = _nice(cam.size / 5)
        half = spacing * max(1, math.ceil(0.75 * cam.size / spacing))
        cx, cy = np.round(cam.centre[:2] / spacing) * spacing
        z = float(cam.bbox[0][2])
        ticks = np.arange(-half, half + spacing / 2, spacing)
        seg = []
        for t in ticks:
            seg += [
                [cx + t, cy - half, z],
                [cx + t, cy + half, z],
                [cx - half, cy + t, z],
                [cx + half, cy + t, z],
            ]
        pos = np.asarray(seg, dtype=np.float32).T
        self.root["floor"].set_object(
            mg.LineSegments(mg.PointsGeometry(pos), mg.LineBasicMaterial(color=0x8A8F99))
        )

    def _build(self) -> None:
        """Create every object once, sized on the mechanism (:attr:`_size`)."""
        import meshcat.geometry as mg

        model, mech, L = self.model, self.mech, self._size
        nodes = self._node_paths()
        has_visual = [False] * model.njoints
        # URDF visuals on the link frames
        for f in model.frames:
            if f.type != pin.FrameType.BODY or f.name not in self._visuals:
                continue
            for k, v in enumerate(self._visuals[f.name]):
                geom, intrinsic = self._geometry(v)
                if geom is None:
                    continue
                r, g, b, a = v.rgba
                mat = mg.MeshPhongMaterial(color=_hex((r, g, b)), opacity=float(a))
                node = self.vis[f"{nodes[f.parentJoint]}/visual_{_sanitize(f.name)}_{k}"]
                node.set_object(geom, mat)
                node.set_transform(f.placement.homogeneous @ v.origin @ intrinsic)
                has_visual[f.parentJoint] = True
        # skeleton for the joints whose links have no visuals
        K = self._marker_scale()
        r_link = _R_LINK * math.sqrt(K * L)
        link_mat = mg.MeshPhongMaterial(color=_hex(_C_LINK))
        for jid in range(model.njoints):
            if has_visual[jid]:
                continue
            ends = [
                np.asarray(model.jointPlacements[k].translation)
                for k in range(1, model.njoints)
                if model.parents[k] == jid
            ]
            ends += [
                np.asarray(f.placement.translation)
                for f in model.frames
                if f.parentJoint == jid and f.type in _BODY_LIKE
            ]
            seen: list[np.ndarray] = []
            for p in ends:
                if np.linalg.norm(p) < 1e-6 * L or any(
                    np.linalg.norm(p - s) < 1e-6 * L for s in seen
                ):
                    continue
                seen.append(p)
                node = self.vis[f"{nodes[jid]}/link_{len(seen) - 1}"]
                node.set_object(mg.Cylinder(float(np.linalg.norm(p)), r_link), link_mat)
                node.set_transform(_homog(_align_y(p), p / 2))
        # joints
        act = {jid: k for k, jid in enumerate(mech.actuator_joints)}
        joint_mat = mg.MeshPhongMaterial(color=_hex(_C_JOINT))
        self._act_paths = [""] * len(mech.actuator_joints)
        for jid in range(1, model.njoints):
            if jid in act:
                path = f"{nodes[jid]}/actuator"
                self.vis[f"{path}/sphere"].set_object(
                    mg.Sphere(_R_ACTUATOR * K), mg.MeshPhongMaterial(color=_hex(_C_ACTUATOR))
                )
                self._act_paths[act[jid]] = path
            else:
                self.vis[f"{nodes[jid]}/joint"].set_object(mg.Sphere(_R_JOINT * K), joint_mat)
        # loop closures
        for lp in mech.loops:
            for tag, fid in (("a", lp.fid_a), ("b", lp.fid_b)):
                f = model.frames[fid]
                node = self.vis[f"{nodes[f.parentJoint]}/loop_{_sanitize(lp.name)}_{tag}"]
                node.set_object(
                    mg.Sphere(_R_LOOP * K),
                    mg.MeshPhongMaterial(color=_hex(_C_LOOP), opacity=_LOOP_OPACITY),
                )
                node.set_transform(f.placement.homogeneous)
        # end-effector triad
        if mech.ee_fid is not None:
            f = model.frames[mech.ee_fid]
            base = f"{nodes[f.parentJoint]}/end_effector"
            self.vis[base].set_transform(f.placement.homogeneous)
            ell = _L_TRIAD * L
            triad = ((0.9, 0.1, 0.1), (0.1, 0.75, 0.1), (0.1, 0.2, 0.95))
            for axis, color in enumerate(triad):
                d = np.eye(3)[axis]
                node = self.vis[f"{base}/{'xyz'[axis]}"]
                node.set_object(
                    mg.Cylinder(ell, 0.9 * r_link), mg.MeshPhongMaterial(color=_hex(color))
                )
                node.set_transform(_homog(_align_y(d), d * ell / 2))
        self._built = True

    def _marker_scale(self) -> float:
        """The length the marker radii are fractions of [m]: the mechanism's size, less
        where its links are short (so that neighbouring joints' spheres do not merge)."""
        L = self._size
        model = self.model
        lengths = [
            float(np.linalg.norm(model.jointPlacements[k].translation))
            for k in range(1, model.njoints)
        ]
        lengths += [
            float(np.linalg.norm(f.placement.translation))
            for f in model.frames
            if f.type in _BODY_LIKE
        ]
        lengths = [x for x in lengths if x > 1e-3 * L]
        if not lengths:
            return L
        k = 0.3 * min(lengths) / (_R_ACTUATOR * L)
        return L * float(np.clip(k, 0.5, 1.0))

    def _ensure_wrench_arrow(self) -> None:
        import meshcat.geometry as mg

        if self._has_wrench:
            return
        ell = _L_ARROW * self._size
        r = 1.3 * _R_LINK * math.sqrt(self._marker_scale() * self._size)
        mat = mg.MeshPhongMaterial(color=_hex(_C_WRENCH))
        shaft = self.root["wrench/shaft"]
        shaft.set_object(mg.Cylinder(0.78 * ell, r), mat)
        shaft.set_transform(_homog(None, [0, 0.39 * ell, 0]))
        head = self.root["wrench/head"]
        head.set_object(mg.Cylinder(0.22 * ell, radiusTop=0.0, radiusBottom=3 * r), mat)
        head.set_transform(_homog(None, [0, 0.89 * ell, 0]))
        self._has_wrench = True

    def _wrench_transform(self, omf: list[np.ndarray], f: np.ndarray, fmax: float) -> np.ndarray:
        p = omf[self.mech.ee_fid][:3, 3]
        mag = float(np.linalg.norm(f))
        s = max(mag / fmax, 1e-6) if fmax > 0 else 1e-6
        t = _homog(_align_y(f) if mag > 0 else None, p)
        t[:3, :3] *= s
        return t

    def _geometry(self, v: Visual):
        """meshcat geometry and intrinsic transform of a URDF visual (None if unreadable)."""
        import meshcat.geometry as mg

        if v.kind == "box":
            return mg.Box([float(s) for s in v.size]), np.eye(4)
        if v.kind == "cylinder":
            return mg.Cylinder(float(v.size[1]), float(v.size[0])), _RX90
        if v.kind == "sphere":
            return mg.Sphere(float(v.size[0])), np.eye(4)
        scale = np.diag([*v.size, 1.0])
        try:
            suffix = v.mesh.suffix.lower()
            if suffix == ".stl":
                return mg.StlMeshGeometry.from_file(str(v.mesh)), scale
            if suffix == ".obj":
                return mg.ObjMeshGeometry.from_file(str(v.mesh)), scale
            if suffix == ".dae":
                return mg.DaeMeshGeometry.from_file(str(v.mesh)), scale
            import trimesh

            mesh = trimesh.load(str(v.mesh), force="mesh")
            return mg.TriangularMeshGeometry(
                np.asarray(mesh.vertices), np.asarray(mesh.faces)
            ), scale
        except Exception as exc:  # unreadable mesh file: draw the link as a skeleton
            warnings.warn(
                f"{v.mesh}: cannot read the mesh of link '{v.link}' "
                f"({type(exc).__name__}: {exc}); drawn without it",
                VizWarning,
                stacklevel=4,
            )
            return None, None

    def _node_paths(self) -> list[str]:
        return [
            f"pkmtorque/mech/{jid:02d}_{_sanitize(self.model.names[jid])}"
            for jid in range(self.model.njoints)
        ]

    # ---------------------------------------------------------------- drawing
    def draw(self, q: Any = None, tau: Any = None, wrench: Any = None) -> Scene:
        """Draw the mechanism at one configuration.

        The first call sizes the markers on the mechanism and frames the camera; later ones
        (a live viewer) only move it.

        Args:
            q: (nq,) configuration (default: the seed q0).
            tau: (n_actuated,) actuator torques [N·m or N]: colours the actuators.
            wrench: end-effector wrench in the task's components (``mech.wrench_components``,
                e.g. fx, fy, mz) [N, N·m]: its force is drawn as an arrow.

        Returns:
            The scene itself.
        """
        q = self._configs(self.mech.q0 if q is None else q)
        taus = self._torques(tau, 1)
        forces = self._forces(wrench, 1)
        if forces is not None and self.mech.ee_fid is None:
            raise InputError("wrench: the mechanism has no end-effector to apply it to")
        if not self._built:
            self.frame(q, wrench=wrench, overlay=taus is not None)
            self._build()
        self._pose(q[0])
        if taus is not None:
            self._color_actuators(share_colors(torque_shares(taus[0])))
        if forces is not None:
            self._ensure_wrench_arrow()
            fmax = float(np.linalg.norm(forces[0]))
            _, omf = self._placements(q[0])
            self.root["wrench"].set_transform(self._wrench_transform(omf, forces[0], fmax))
        self._overlay = self._overlay_data(taus, wrench, 1, fps=1)
        return self

    def _pose(self, q: np.ndarray) -> None:
        omi, _ = self._placements(q)
        for jid, path in enumerate(self._node_paths()):
            if jid:
                self.vis[path].set_transform(omi[jid])

    def _color_actuators(self, colors: np.ndarray) -> None:
        for path, c in zip(self._act_paths, colors, strict=True):
            self.vis[f"{path}/sphere"].set_property(
                "color", [float(c[0]), float(c[1]), float(c[2]), 1.0]
            )

    def _level_spheres(self) -> None:
        """Per actuator, one sphere per colour level (an animation shows one at a time: the
        nodes stay put, which a material animation of a replaced object would not)."""
        import meshcat.geometry as mg

        if self._levels:
            return
        r = _R_ACTUATOR * self._marker_scale()
        for path in self._act_paths:
            self.vis[f"{path}/sphere"].set_property("visible", False)
            for k, c in enumerate(share_colors(np.linspace(0, 1, _LEVELS + 1))):
                self.vis[f"{path}/level_{k:02d}"].set_object(
                    mg.Sphere(r), mg.MeshPhongMaterial(color=_hex(c))
                )
        self._levels = True

    def animate(
        self, Q: Any, taus: Any = None, wrench: Any = None, fps: float = 30, loop: bool = True
    ) -> Scene:
        """Animate a path: a meshcat animation, one frame per configuration.

        Args:
            Q: (N, nq) configurations.
            taus: (N, n_actuated) torques along the path [N·m or N] (or one (n,) row): the
                actuator colours change frame by frame.
            wrench: (m,) or (N, m) end-effector wrench [N, N·m].
            fps: frames per second.
            loop: play it over and over (else once).

        Returns:
            The scene itself.
        """
        from meshcat.animation import Animation

        if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
            raise InputError(f"fps: expected a positive number, got {fps}")
        Q = self._configs(Q)
        n = len(Q)
        tau_all = self._torques(taus, n)
        forces = self._forces(wrench, n)
        if forces is not None and self.mech.ee_fid is None:
            raise InputError("wrench: the mechanism has no end-effector to apply it to")
        self.frame(Q, wrench=wrench, overlay=tau_all is not None)
        if not self._built:
            self._build()
        self._pose(Q[0])
        levels = None
        if tau_all is not None:
            levels = np.rint(torque_shares(tau_all) * _LEVELS).astype(int)
            self._level_spheres()
            for path, lv in zip(self._act_paths, levels[0], strict=True):
                for k in range(_LEVELS + 1):
                    self.vis[f"{path}/level_{k:02d}"].set_property("visible", bool(k == lv))
        fmax = float(np.linalg.norm(forces, axis=1).max()) if forces is not None else 0.0
        if forces is not None:
            self._ensure_wrench_arrow()
            _, omf = self._placements(Q[0])
            self.root["wrench"].set_transform(self._wrench_transform(omf, forces[0], fmax))
        anim = Animation(default_framerate=fps)
        paths = self._node_paths()
        # frame N repeats frame N - 1, so that every frame lasts 1 / fps, the last one too
        # (a step track would otherwise show it for an instant before looping)
        for k in range(n + 1):
            q = Q[min(k, n - 1)]
            omi, omf = self._placements(q)
            kk = min(k, n - 1)
            with anim.at_frame(self.vis, k) as frame:
                for jid in range(1, self.model.njoints):
                    frame[paths[jid]].set_transform(omi[jid])
                if levels is not None:
                    for path, lv in zip(self._act_paths, levels[kk], strict=True):
                        for m in range(_LEVELS + 1):
                            frame[f"{path}/level_{m:02d}"].set_property(
                                "visible", "boolean", bool(m == lv)
                            )
                if forces is not None:
                    t = self._wrench_transform(omf, forces[kk], fmax)
                    s = float(np.linalg.norm(t[:3, 0]))
                    r = t.copy()
                    r[:3, :3] /= s
                    frame["pkmtorque/wrench"].set_transform(r)
                    frame["pkmtorque/wrench"].set_property("scale", "vector3", [s, s, s])
        self.vis.set_animation(anim, play=True, repetitions=10**6 if loop else 1)
        self._anim_fps = float(fps)
        self._overlay = self._overlay_data(tau_all, wrench, n, fps=fps)
        return self

    def _overlay_data(
        self, taus: np.ndarray | None, wrench: Any, n: int, fps: float
    ) -> dict[str, Any] | None:
        if taus is None:
            return None
        shares = torque_shares(taus)
        colors = share_colors(shares)
        peaks = np.abs(taus).max(axis=1)
        w_text: list[str] = []
        if wrench is not None:
            w = np.asarray(wrench, dtype=float)
            rows = np.broadcast_to(w, (n, w.shape[-1])) if w.ndim == 1 else w
            comps = self.mech.wrench_components
            w_text = [
                "wrench " + ", ".join(f"{c} = {v:.4g}" for c, v in zip(comps, row, strict=True))
                for row in (rows[:1] if w.ndim == 1 else rows)
            ]
        return {
            "title": "actuator torques",
            "names": list(self.mech.actuated),
            "units": self._units,
            "taus": taus.tolist(),
            "colors": [[_css(c) for c in row] for row in colors],
            "peaks": peaks.tolist(),
            "scale": float(peaks.max()) if peaks.size else 0.0,
            "fps": float(fps),
            "wrench": w_text,
            "blue": _css(_BLUE),
            "red": _css(_RED),
        }

    # ---------------------------------------------------------------- output
    def html(self) -> str:
        """meshcat's static page of the scene (self-contained), with the torque overlay.

        An animated page opened as ``page.html#frame=K`` shows frame K (0-based), paused.
        """
        page = self.vis.static_html()
        overlay = ""
        if self._overlay is not None:
            data = json.dumps(self._overlay).replace("</", "<\\/")
            overlay = _OVERLAY.replace("__DATA__", data)
        if self._anim_fps is not None:
            overlay += _SEEK.replace("__FPS__", repr(float(self._anim_fps)))
        if not overlay:
            return page
        at = page.rfind("</body>")
        return page[:at] + overlay + page[at:] if at >= 0 else page + overlay

    def save_html(self, path: str | Path) -> Path:
        """Write :meth:`html` to a file, whole or not at all.

        Raises:
            InputError: the folder does not exist or cannot be written.
        """
        from .fileio import write_atomic

        return write_atomic(path, self.html())

    @property
    def url(self) -> str | None:
        """The live viewer's URL (None for an offline scene)."""
        return getattr(self.vis.window, "web_url", None)


def _nice(x: float) -> float:
    """1, 2 or 5 times a power of ten, the largest not above x."""
    if x <= 0 or not math.isfinite(x):
        return 1.0
    e = math.floor(math.log10(x))
    for m in (5, 2, 1):
        if m * 10**e <= x:
            return m * 10**e
    return 10**e


# ---------------------------------------------------------------------------- exports
def export_html(
    mech, q: Any, path: str | Path, tau: Any = None, wrench: Any = None, **scene_kw: Any
) -> Path:
    """Write the static page of the mechanism at one configuration.

    The page opens offline (meshcat's JavaScript and every mesh are inlined) and is written
    whole or not at all.

    Args:
        mech: the mechanism.
        q: (nq,) configuration, or None for the seed q0.
        path: the HTML file to write.
        tau: (n_actuated,) actuator torques [N·m or N], shown as colours and an overlay.
        wrench: end-effector wrench in ``mech.wrench_components`` [N, N·m].
        **scene_kw: passed to :class:`Scene` (package_dirs, plane_normal, ...).

    Returns:
        The path written.
    """
    scene = Scene(mech, **scene_kw)
    scene.draw(q, tau=tau, wrench=wrench)
    return scene.save_html(path)


def export_path_html(
    mech,
    Q: Any,
    path: str | Path,
    taus: Any = None,
    wrench: Any = None,
    fps: float = 30,
    **scene_kw: Any,
) -> Path:
    """Write the static page of an animated path.

    Args:
        mech: the mechanism.
        Q: (N, nq) configurations, e.g. from ``mech.ik_path(poses)``.
        path: the HTML file to write.
        taus: (N, n_actuated) torques along the path [N·m or N] (colours and overlay,
            frame by frame).
        wrench: (m,) or (N, m) end-effector wrench [N, N·m].
        fps: frames per second.
        **scene_kw: passed to :class:`Scene`.

    Returns:
        The path written.
    """
    scene = Scene(mech, **scene_kw)
    scene.animate(Q, taus=taus, wrench=wrench, fps=fps)
    return scene.save_html(path)


def export_trajectory_html(
    mech, Q: Any, taus: Any, wrench: Any, path: str | Path, *, fps: float = 30, **scene_kw: Any
) -> Path:
    """The ``trajectory --html FILE`` page: :func:`export_path_html` with its arguments in
    the order the trajectory command has them.

    Args:
        mech: the mechanism.
        Q: (N, nq) configurations along the trajectory.
        taus: (N, n_actuated) torques [N·m or N], or None.
        wrench: (m,) or (N, m) end-effector wrench [N, N·m], or None.
        path: the HTML file to write (whole or not at all).
        fps: frames per second of the animation.
        **scene_kw: passed to :class:`Scene`.

    Returns:
        The path written.
    """
    return export_path_html(mech, Q, path, taus=taus, wrench=wrench, fps=fps, **scene_kw)


# ---------------------------------------------------------------------------- live viewer
_LIVE: dict[str, Scene] = {}


def serve(
    mech,
    q: Any = None,
    tau: Any = None,
    wrench: Any = None,
    *,
    Q: Any = None,
    taus: Any = None,
    fps: float = 30,
    zmq_url: str | None = None,
    **scene_kw: Any,
) -> str:
    """Start meshcat's live server on localhost, draw the mechanism, return the page URL.

    The server is a child process listening on 127.0.0.1 (ZeroMQ from 6000, HTTP from
    7000); it lives until :func:`stop` or the end of this Python process.

    Args:
        mech: the mechanism.
        q: (nq,) configuration (default q0), when no path ``Q`` is given.
        tau: (n_actuated,) torques [N·m or N] for ``q``.
        wrench: end-effector wrench [N, N·m].
        Q: (N, nq) configurations to animate instead.
        taus: (N, n_actuated) torques along ``Q``.
        fps: frames per second of the animation.
        zmq_url: an already running meshcat server to draw into (none is started).
        **scene_kw: passed to :class:`Scene`.

    Returns:
        The viewer's URL, e.g. ``http://127.0.0.1:7000/static/``.

    Raises:
        PkmError: the server could not be started.
    """
    meshcat = _import_meshcat()
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            vis = meshcat.Visualizer(zmq_url=zmq_url)
    except Exception as exc:
        raise PkmError(f"could not start the meshcat server: {exc}") from None
    try:
        scene = Scene(mech, vis, **scene_kw)
        if Q is not None:
            scene.animate(Q, taus=taus, wrench=wrench, fps=fps)
        else:
            scene.draw(q, tau=tau, wrench=wrench)
    except BaseException:
        _stop_window(vis.window)
        raise
    url = vis.url()
    _LIVE[url] = scene
    return url


def _stop_window(window) -> None:
    proc = getattr(window, "server_proc", None)
    with contextlib.suppress(Exception):
        window.zmq_socket.close(linger=0)
    if proc is not None and proc.poll() is None:
        proc.kill()
        with contextlib.suppress(Exception):
            proc.wait(timeout=10)


def stop(url: str | None = None) -> None:
    """Stop a live server :func:`serve` started (all of them without ``url``)."""
    for key in [url] if url is not None else list(_LIVE):
        scene = _LIVE.pop(key, None)
        if scene is not None:
            _stop_window(scene.vis.window)


# ---------------------------------------------------------------------------- screenshots
_CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """A Chromium (or Chrome) executable: ``$PKMTORQUE_CHROMIUM``, then the PATH."""
    env = os.environ.get("PKMTORQUE_CHROMIUM")
    if env:
        return env if Path(env).is_file() else shutil.which(env)
    for name in _CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def screenshot(
    html: str | Path,
    png: str | Path,
    *,
    size: tuple[int, int] = (800, 600),
    budget_ms: int = 6000,
    browser: str | None = None,
    timeout: float = 120,
    fragment: str = "",
) -> Path:
    """Render a page in headless Chromium (software WebGL) and save a PNG.

    Args:
        html: the page file.
        png: the PNG to write.
        size: window (width, height) [px].
        budget_ms: virtual time given to the page before the shot [ms].
        browser: the Chromium executable (default :func:`find_chromium`).
        timeout: wall-clock limit [s].
        fragment: URL fragment, e.g. ``frame=3`` (an animated page shows that frame).

    Returns:
        The PNG path.

    Raises:
        MissingDependency: no Chromium found.
        PkmError: Chromium failed or wrote no image.
    """
    exe = browser or find_chromium()
    if exe is None:
        raise MissingDependency(
            "no Chromium found for screenshots: install it (Debian: "
            "apt-get install chromium) or set PKMTORQUE_CHROMIUM"
        )
    html = Path(html).resolve()
    if not html.is_file():
        raise InputError(f"{html}: no such file")
    png = Path(png).resolve()
    with contextlib.suppress(FileNotFoundError):
        png.unlink()
    with tempfile.TemporaryDirectory(prefix="pkm-chromium-") as profile:
        cmd = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-gl=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--no-first-run",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            f"--virtual-time-budget={int(budget_ms)}",
            f"--window-size={int(size[0])},{int(size[1])}",
            f"--screenshot={png}",
            html.as_uri() + (f"#{fragment}" if fragment else ""),
        ]
        try:
            res = subprocess.run(
                cmd, stdin=subprocess.DEVNULL, capture_output=True, timeout=timeout, check=False
            )
        except subprocess.TimeoutExpired:
            raise PkmError(f"Chromium took more than {timeout:g} s on {html}") from None
        except OSError as exc:
            raise MissingDependency(f"cannot run Chromium '{exe}': {exc.strerror}") from None
    if not png.is_file():
        tail = res.stderr.decode(errors="replace").strip().splitlines()[-1:] or ["no output"]
        raise PkmError(f"Chromium wrote no screenshot of {html} (exit {res.returncode}: {tail[0]})")
    return png
