"""three.js objects that meshcat-python has no class for: a mesh drawn in a given order, an
indexed triangle mesh with its normals, and an animation track that steps instead of
blending.

This module imports meshcat at its top: the others import it inside the functions that
need it, so that ``import pkmtorque.viz`` stays free of meshcat.
"""

from __future__ import annotations

import warnings

import numpy as np
import umsgpack

with warnings.catch_warnings():  # meshcat's server module warns on import
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat.geometry as mg
    from meshcat.animation import AnimationTrack

__all__ = ["OrderedMesh", "IndexedMesh", "StepTrack", "INTERPOLATE_DISCRETE", "step_tracks"]

#: three.js's InterpolateDiscrete: a track holds each key's value until the next key
INTERPOLATE_DISCRETE = 2300


class OrderedMesh(mg.Mesh):
    """A mesh with a three.js ``renderOrder`` (drawn after the lower orders).

    Args:
        geometry: meshcat geometry.
        material: meshcat material.
        order: the render order (three.js's default is 0).
    """

    def __init__(self, geometry, material, order: int):
        super().__init__(geometry, material)
        self.order = int(order)

    def lower(self):
        data = super().lower()
        data["object"]["renderOrder"] = self.order
        return data


def _typed(array: np.ndarray, item_size: int) -> dict:
    codes = {np.float32: ("Float32Array", 0x17), np.uint32: ("Uint32Array", 0x16)}
    name, code = codes[array.dtype.type]
    return {
        "itemSize": item_size,
        "type": name,
        "array": umsgpack.Ext(code, np.ascontiguousarray(array).tobytes()),
        "normalized": False,
    }


class IndexedMesh(mg.Geometry):
    """An indexed triangle mesh with vertex normals (three.js ``BufferGeometry``), float32
    positions and normals.

    Args:
        vertices: (V, 3) positions [m].
        normals: (V, 3) unit normals.
        faces: (F, 3) vertex indices.
    """

    def __init__(self, vertices: np.ndarray, normals: np.ndarray, faces: np.ndarray):
        super().__init__()
        self.vertices = np.asarray(vertices, dtype=np.float32).reshape(-1, 3)
        self.normals = np.asarray(normals, dtype=np.float32).reshape(-1, 3)
        self.faces = np.asarray(faces, dtype=np.uint32).reshape(-1, 3)

    def lower(self, object_data):
        return {
            "uuid": self.uuid,
            "type": "BufferGeometry",
            "data": {
                "attributes": {
                    "position": _typed(self.vertices, 3),
                    "normal": _typed(self.normals, 3),
                },
                "index": _typed(self.faces.ravel(), 1),
            },
        }


class StepTrack(AnimationTrack):
    """An animation track whose value jumps at each key (three.js InterpolateDiscrete)."""

    __slots__ = ()

    def lower(self):
        data = super().lower()
        data["interpolation"] = INTERPOLATE_DISCRETE
        return data


def step_tracks(animation, jstype: str) -> None:
    """Make every track of a type (e.g. ``"color"``) in a meshcat Animation a
    :class:`StepTrack`."""
    for clip in animation.clips.values():
        for name, track in list(clip.tracks.items()):
            if track.jstype == jstype and not isinstance(track, StepTrack):
                clip.tracks[name] = StepTrack(track.name, track.jstype, track.frames, track.values)
