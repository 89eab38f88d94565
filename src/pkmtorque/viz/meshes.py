"""meshcat geometry for the URDF's visuals: primitives as they are, mesh files read by
meshcat's own loaders (STL, OBJ, DAE) or through ``trimesh`` (any other format)."""

from __future__ import annotations

import warnings

import numpy as np

from .transforms import RX90
from .visuals import Visual, VizWarning

__all__ = ["visual_geometry"]


def visual_geometry(v: Visual):
    """meshcat geometry of a URDF visual and its intrinsic transform (from the geometry's own
    frame to the visual's origin).

    Returns:
        ``(geometry, (4, 4) transform)``, or ``(None, None)`` for an unreadable mesh file.

    Warns:
        VizWarning: the mesh file cannot be read (the link is then drawn as a skeleton).
    """
    import meshcat.geometry as mg

    if v.kind == "box":
        return mg.Box([float(s) for s in v.size]), np.eye(4)
    if v.kind == "cylinder":
        return mg.Cylinder(float(v.size[1]), float(v.size[0])), RX90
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
        return mg.TriangularMeshGeometry(np.asarray(mesh.vertices), np.asarray(mesh.faces)), scale
    except Exception as exc:  # unreadable mesh file: draw the link as a skeleton
        warnings.warn(
            f"{v.mesh}: cannot read the mesh of link '{v.link}' "
            f"({type(exc).__name__}: {exc}); drawn without it",
            VizWarning,
            stacklevel=4,
        )
        return None, None
