"""The URDF's visual geometry, read with ``yourdfpy``, and where its mesh files are.

Why ``yourdfpy`` and not ``pin.buildGeomFromUrdf``: the scene only needs each visual's
link, origin, shape, colour and mesh file name, which yourdfpy parses without loading any
mesh (pinocchio's GeometryModel builds collision structures of every mesh through coal,
slow for big meshes, and fails as a whole on the first missing file). Resolving the mesh
paths here gives every visual its own clear message, the ``package:///x.stl``
(URDF-folder) form and the example-robot-data share folder, and the link frames are
pinocchio's own (``model`` has one BODY frame per URDF link), so geometry and kinematics
agree by construction.
"""

from __future__ import annotations

import io
import re
import warnings
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, MechanismFileError, MissingDependency
from ..spec import packages
from .colors import C_DEFAULT_VISUAL

__all__ = [
    "Visual",
    "VizWarning",
    "urdf_visuals",
    "resolve_mesh",
    "package_search_dirs",
    "mesh_bounds",
    "visual_corners",
]


class VizWarning(UserWarning):
    """A piece of geometry could not be drawn (e.g. a missing mesh): drawn as a skeleton.

    Attributes:
        error: the :class:`~pkmtorque.errors.PkmError` behind it, or ``None``.
        consequence: what was done instead (``"link 'rod' is drawn without it"``).
    """

    def __init__(self, message: str, error: Exception | None = None, consequence: str = ""):
        super().__init__(message)
        self.error, self.consequence = error, consequence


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
    rgba: tuple[float, float, float, float] = C_DEFAULT_VISUAL
    mesh: Path | None = None


def package_search_dirs(package_dirs: Iterable[str | Path] = ()) -> list[Path]:
    """Folders searched for ``package://NAME/...`` (:func:`pkmtorque.spec.packages.search_dirs`:
    the given ones, ``ROS_PACKAGE_PATH``, then example-robot-data's share folder).

    Args:
        package_dirs: extra folders, each holding packages (``DIR/NAME/...``) or being one
            (``DIR`` named ``NAME``).
    """
    return packages.search_dirs(package_dirs)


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
        InputError: no such file (key ``package_dirs``; the message lists where it looked).
    """
    urdf_path = Path(urdf_path)
    base = urdf_path.resolve().parent
    if filename.startswith("package://"):
        tried = packages.candidates(filename, base, package_dirs)
    elif filename.startswith("file://"):
        tried = [Path(filename[len("file://") :])]
    else:
        p = Path(filename)
        tried = [p if p.is_absolute() else base / p]
    for cand in tried:
        if cand.is_file():
            return cand
    uniq = list(dict.fromkeys(tried))
    where = ", ".join(str(t) for t in uniq[:6])
    more = f" (and {len(uniq) - 6} more)" if len(uniq) > 6 else ""
    raise InputError(
        f"mesh '{filename}' not found (looked for: {where}{more}); give the folder that "
        "holds its package",
        key="package_dirs",
        location=str(urdf_path),
    )


def urdf_visuals(
    urdf_path: str | Path,
    package_dirs: Iterable[str | Path] = (),
    *,
    strict: bool = False,
    xml: str | None = None,
) -> dict[str, list[Visual]]:
    """The visual elements of a URDF, by link, mesh files resolved.

    Args:
        urdf_path: the URDF file.
        package_dirs: folders for ``package://NAME/...`` (see :func:`resolve_mesh`).
        strict: raise on a missing mesh instead of warning and leaving it out.
        xml: the URDF text when it is not the file's own (an expanded xacro file, whose
            meshes resolve from ``urdf_path``'s folder).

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
                str(urdf_path) if xml is None else io.StringIO(xml),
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
        return C_DEFAULT_VISUAL
    color = getattr(material, "color", None)
    if color is None and material.name in named:
        color = getattr(named[material.name], "color", None)
    if color is None or getattr(color, "rgba", None) is None:
        return C_DEFAULT_VISUAL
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
        except InputError as exc:
            if strict:
                raise
            then = f"link '{link}' is drawn without it"
            warnings.warn(VizWarning(f"{exc} -- {then}", exc, then), stacklevel=4)
            return None
        return Visual(link, "mesh", origin, sc, rgba, path)
    return None


def mesh_bounds(path: Path) -> np.ndarray | None:
    """(2, 3) min / max of a mesh file's vertices (file units), or None if unreadable."""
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
    return out


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array(
        [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )


def visual_corners(v: Visual) -> np.ndarray | None:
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
        b = mesh_bounds(v.mesh)
        if b is None:
            return None
        return _box_corners(b[0], b[1]) * np.asarray(v.size)
    return None
