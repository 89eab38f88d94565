"""3D views of a mechanism in `meshcat <https://github.com/meshcat-dev/meshcat-python>`_.

A :class:`Scene` draws a :class:`~pkmtorque.mechanism.Mechanism` at a configuration q (or
animates a path of them) into a ``meshcat.Visualizer``:

- the URDF's visual geometry where it has some (boxes, cylinders, spheres and STL / OBJ / DAE
  meshes), read with ``yourdfpy``;
- a skeleton for the links without visuals: joints as spheres, links as cylinders from their
  URDF parent to the next joints and to their child frames (loop frames, the end-effector,
  ...), the base and a floating platform as outlines, linear actuators as housing and rod;
- the loop closures as translucent green spheres at both frames of each loop, the
  end-effector frame as a red-green-blue triad;
- the actuated joints as larger spheres, drawn over everything, coloured by their share of
  the peak torque ``|tau_i| / max_k |tau_k|`` (blue 0 -> red 1) when torques are given,
  orange otherwise; the link each one drives (its joint's child link, meshes or skeleton)
  takes the same colour;
- the force part of the end-effector wrench as a magenta arrow from the end-effector
  origin, its longest one 0.3 x the mechanism's size.

The camera frames the bounding box of every frame origin and piece of geometry over the
configurations shown; a planar mechanism (every joint twist in one plane, or
``plane_normal``) is seen along its plane's normal. The whole mechanism is drawn shifted by
minus the box's centre (the node ``/meshcat/pkmtorque``), so that meshcat's orbit controls
turn about the mechanism.

Without a viewer a :class:`Scene` records the commands offline (no server, no port) and
:meth:`Scene.html` gives the static page, self-contained (the viewer's JavaScript inlined,
every mesh embedded): :func:`export_html` and :func:`export_path_html` write it, with an
overlay listing the actuator torques frame by frame. :func:`serve` starts the live meshcat
server on localhost instead and returns the :class:`LiveViewer` that owns it.

The rooms: ``colors`` (palette, torque colour map), ``visuals`` (URDF visuals, mesh files),
``meshes`` (their meshcat geometry), ``camera`` (plane normal, framing), ``drawing`` (what
is drawn where), ``scene`` (:class:`Scene`), ``recorder`` (the offline scene tree),
``page`` (page assembly from ``templates/``), ``html`` (the exports), ``server`` (the live
viewer), ``chromium`` (screenshots).

meshcat (and yourdfpy, trimesh) are imported inside the functions: ``import pkmtorque``
stays fast.
"""

from __future__ import annotations

from .camera import FOV, Camera, frame_camera, plane_normal
from .chromium import find_chromium, rendered_dom, screenshot
from .colors import share_colors, torque_shares
from .html import export_html, export_path_html, export_trajectory_html
from .scene import Scene
from .server import LiveViewer, serve
from .visuals import Visual, VizWarning, package_search_dirs, resolve_mesh, urdf_visuals

__all__ = [
    "Scene",
    "Camera",
    "Visual",
    "VizWarning",
    "LiveViewer",
    "FOV",
    "export_html",
    "export_path_html",
    "export_trajectory_html",
    "serve",
    "screenshot",
    "rendered_dom",
    "find_chromium",
    "urdf_visuals",
    "resolve_mesh",
    "package_search_dirs",
    "plane_normal",
    "frame_camera",
    "torque_shares",
    "share_colors",
]
