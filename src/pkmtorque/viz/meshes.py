"""meshcat geometry for the URDF's visuals: primitives as they are; small STL / OBJ / DAE
files as they are (meshcat's own loaders read them); large or other mesh files read with
``trimesh``, their duplicate vertices merged and, above :data:`MAX_FACES` faces, simplified
(quadric decimation, with ``fast-simplification`` where it is installed), sent as float32
positions and normals with an index: a UR5 arm's meshes shrink from 6.7 MB of COLLADA text
to 1.6 MB (and the page holds each mesh once, however many links show it).
"""

from __future__ import annotations

import warnings

import numpy as np

from .transforms import RX90
from .visuals import Visual, VizWarning

__all__ = ["MAX_FACES", "SMALL_FILE", "visual_geometry", "load_mesh"]

#: faces kept of a large mesh (more are simplified away): enough for a robot link on screen
MAX_FACES = 12000
#: mesh files up to this size [bytes] are sent as they are
SMALL_FILE = 64 * 1024
#: crease angle [rad]: across sharper edges the normals are not averaged (flat shading there)
CREASE = np.radians(60)


def load_mesh(path, max_faces: int = MAX_FACES):
    """A mesh file as a merged, simplified ``trimesh.Trimesh``, its sharp edges split so that
    its vertex normals shade it.

    Args:
        path: the mesh file (any format trimesh reads).
        max_faces: the face count above which it is simplified (if fast-simplification is
            installed; else it is kept whole).
    """
    import trimesh

    mesh = trimesh.load(str(path), force="mesh")
    mesh.merge_vertices()
    if len(mesh.faces) > max_faces:
        try:
            mesh = mesh.simplify_quadric_decimation(face_count=max_faces)
        except ImportError:  # fast-simplification missing: send it whole
            pass
    # faces of no area shade nothing and leave their vertices without a normal
    mesh.update_faces(mesh.nondegenerate_faces())
    mesh.remove_unreferenced_vertices()
    return trimesh.graph.smooth_shade(mesh, angle=CREASE)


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
        if v.mesh.stat().st_size <= SMALL_FILE:
            if suffix == ".stl":
                return mg.StlMeshGeometry.from_file(str(v.mesh)), scale
            if suffix == ".obj":
                return mg.ObjMeshGeometry.from_file(str(v.mesh)), scale
            if suffix == ".dae":
                return mg.DaeMeshGeometry.from_file(str(v.mesh)), scale
        from .three import IndexedMesh

        mesh = load_mesh(v.mesh)
        if not len(mesh.faces):
            raise ValueError("no faces")
        return IndexedMesh(mesh.vertices, mesh.vertex_normals, mesh.faces), scale
    except Exception as exc:  # unreadable mesh file: draw the link as a skeleton
        warnings.warn(
            f"{v.mesh}: cannot read the mesh of link '{v.link}' "
            f"({type(exc).__name__}: {exc}); drawn without it",
            VizWarning,
            stacklevel=4,
        )
        return None, None
