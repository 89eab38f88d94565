"""pkmtorque.viz.meshes: small mesh files sent as they are, large ones simplified and sent
as float32 arrays with normals."""

from __future__ import annotations

import numpy as np
import pytest

from pkmtorque import viz
from pkmtorque.viz.meshes import MAX_FACES, SMALL_FILE, load_mesh, visual_geometry
from viz_helpers import FIVEBAR_URDF


def ur5_mesh(name: str):
    for share in viz.package_search_dirs():
        path = share / "example-robot-data/robots/ur_description/meshes/ur5/visual" / name
        if path.is_file():
            return path
    pytest.skip("example-robot-data is not installed")


def test_a_large_mesh_is_simplified_with_normals():
    import trimesh

    path = ur5_mesh("upperarm.dae")
    assert path.stat().st_size > SMALL_FILE
    full = trimesh.load(str(path), force="mesh")
    mesh = load_mesh(path)
    assert len(full.faces) > 2 * MAX_FACES and len(mesh.faces) <= MAX_FACES
    # the same part: its bounding box kept to a millimetre
    assert np.allclose(mesh.bounds, full.bounds, atol=1e-3)
    v = viz.Visual("upper_arm", "mesh", np.eye(4), (1.0, 1.0, 1.0), mesh=path)
    geom, scale = visual_geometry(v)
    data = geom.lower({})
    attrs = data["data"]["attributes"]
    assert data["type"] == "BufferGeometry" and set(attrs) == {"position", "normal"}
    assert attrs["position"]["type"] == "Float32Array" and np.allclose(scale, np.eye(4))
    normals = np.frombuffer(attrs["normal"]["array"].data, np.float32).reshape(-1, 3)
    assert np.allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-4)


def test_a_small_mesh_file_is_sent_as_it_is():
    path = FIVEBAR_URDF.parent / "rod.stl"
    assert path.stat().st_size <= SMALL_FILE
    v = viz.Visual("rod", "mesh", np.eye(4), (0.001, 0.001, 0.001), mesh=path)
    geom, scale = visual_geometry(v)
    data = geom.lower({})
    assert data["format"] == "stl" and data["data"].data == path.read_bytes()
    assert np.allclose(np.diag(scale), [0.001, 0.001, 0.001, 1])
