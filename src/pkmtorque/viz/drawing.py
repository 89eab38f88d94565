"""What a :class:`~pkmtorque.viz.scene.Scene` draws: the URDF's visuals, a skeleton for the
links without any, the joints and actuators, the loop closures, the end-effector triad, the
wrench arrow and the floor.

Every object of the mechanism hangs under the node of its joint
(``pkmtorque/mech/NN_name``, :func:`node_paths`), placed in the joint's frame: posing the
mechanism (or animating it) moves only the joints' nodes. Sizes are fractions of the
mechanism's size (its bounding-box diagonal).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .camera import Camera
from .colors import (
    C_ACTUATOR,
    C_FLOOR,
    C_JOINT,
    C_LINK,
    C_LOOP,
    C_WRENCH,
    LOOP_OPACITY,
    TRIAD,
    hex_color,
)
from .meshes import visual_geometry
from .skeleton import is_prismatic, prismatic_strokes, skeleton_segments
from .transforms import align_y, homog
from .visuals import Visual

__all__ = [
    "R_JOINT",
    "R_ACTUATOR",
    "R_LINK",
    "R_LOOP",
    "MARKER_ORDER",
    "L_TRIAD",
    "L_ARROW",
    "node_paths",
    "sanitize",
    "marker_scale",
    "Drawn",
    "draw_mechanism",
    "draw_marker",
    "draw_floor",
    "draw_wrench_arrow",
    "wrench_transform",
    "nice",
    "unit",
]

#: sizes as fractions of the mechanism's size (its bounding-box diagonal)
R_JOINT = 0.018
R_ACTUATOR = 0.032
R_LINK = 0.008
#: smaller than an actuator's: one at a loop frame shows around it
R_LOOP = 0.024
#: three.js render order of the actuator markers (after everything else)
MARKER_ORDER = 10
L_TRIAD = 0.1
L_ARROW = 0.3

_BODY_LIKE = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT)


def sanitize(name: str) -> str:
    """A name usable in a meshcat path."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", str(name)) or "_"


def node_paths(model: pin.Model) -> list[str]:
    """Each joint's node, relative to the visualizer's root (``meshcat``)."""
    return [
        f"pkmtorque/mech/{jid:02d}_{sanitize(model.names[jid])}" for jid in range(model.njoints)
    ]


def unit(shortname: str) -> str:
    """N for a prismatic joint, N·m otherwise (from pinocchio's joint short name)."""
    prismatic = shortname.startswith("JointModelP") and not shortname.startswith("JointModelPlanar")
    return "N" if prismatic else "N·m"


def marker_scale(model: pin.Model, size: float) -> float:
    """The length the marker radii are fractions of [m]: the mechanism's size, less where
    its links are short (so that neighbouring joints' spheres do not merge).

    Args:
        model: the mechanism's model.
        size: the mechanism's size [m].
    """
    lengths = [
        float(np.linalg.norm(model.jointPlacements[k].translation)) for k in range(1, model.njoints)
    ]
    lengths += [
        float(np.linalg.norm(f.placement.translation)) for f in model.frames if f.type in _BODY_LIKE
    ]
    lengths = [x for x in lengths if x > 1e-3 * size]
    if not lengths:
        return size
    k = 0.3 * min(lengths) / (R_ACTUATOR * size)
    return size * float(np.clip(k, 0.5, 1.0))


def _cylinder(node, a: np.ndarray, b: np.ndarray, radius: float, material) -> None:
    """A cylinder from a to b (in the node's parent frame) [m]."""
    import meshcat.geometry as mg

    d = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
    node.set_object(mg.Cylinder(float(np.linalg.norm(d)), radius), material)
    node.set_transform(homog(align_y(d), (np.asarray(a) + np.asarray(b)) / 2))


@dataclass(frozen=True)
class Drawn:
    """The objects :func:`draw_mechanism` made that a scene colours by torque.

    Attributes:
        markers: each actuator's marker node (its sphere is ``MARKER/sphere``), in
            ``mech.actuated`` order.
        links: each actuator's driven link (the child link of its joint, with the links
            fixed to it): its visuals' or skeleton's nodes and their opacities.
    """

    markers: tuple[str, ...]
    links: tuple[tuple[tuple[str, float], ...], ...]


def draw_mechanism(
    vis, mech, visuals: dict[str, list[Visual]], size: float, configurations: np.ndarray
) -> Drawn:
    """Create every object of the mechanism once, sized on it.

    Args:
        vis: the ``meshcat.Visualizer`` (its root).
        mech: the mechanism.
        visuals: its URDF visuals by link.
        size: the mechanism's size [m].
        configurations: (N, nq) the configurations it is drawn at (the strokes of the
            linear actuators are sized on them).

    Returns:
        The markers and driven links of the actuators (:class:`Drawn`).
    """
    import meshcat.geometry as mg

    model, L = mech.model, size
    nodes = node_paths(model)
    has_visual = [False] * model.njoints
    # per joint, the nodes of its link's objects and their opacities
    parts: list[list[tuple[str, float]]] = [[] for _ in range(model.njoints)]
    # URDF visuals on the link frames
    for f in model.frames:
        if f.type != pin.FrameType.BODY or f.name not in visuals:
            continue
        for k, v in enumerate(visuals[f.name]):
            geom, intrinsic = visual_geometry(v)
            if geom is None:
                continue
            r, g, b, a = v.rgba
            mat = mg.MeshPhongMaterial(color=hex_color((r, g, b)), opacity=float(a))
            path = f"{nodes[f.parentJoint]}/visual_{sanitize(f.name)}_{k}"
            vis[path].set_object(geom, mat)
            vis[path].set_transform(f.placement.homogeneous @ v.origin @ intrinsic)
            has_visual[f.parentJoint] = True
            parts[f.parentJoint].append((path, float(a)))
    # skeleton for the joints whose links have no visuals
    K = marker_scale(model, L)
    r_link = R_LINK * math.sqrt(K * L)
    link_mat = mg.MeshPhongMaterial(color=hex_color(C_LINK))
    for jid in range(model.njoints):
        if has_visual[jid]:
            continue
        for n, (a, b) in enumerate(skeleton_segments(model, jid, L)):
            _cylinder(vis[f"{nodes[jid]}/link_{n}"], a, b, r_link, link_mat)
            parts[jid].append((f"{nodes[jid]}/link_{n}", 1.0))
    # linear actuators: a housing on the parent, a rod on the moving end
    strokes = prismatic_strokes(model, list(mech.actuator_joints), configurations, L)
    for k, st in strokes.items():
        jp = model.jointPlacements[k].homogeneous
        parent = nodes[model.parents[k]]
        h0, h1 = (jp[:3, :3] @ (st.axis * x) + jp[:3, 3] for x in st.housing)
        name = sanitize(model.names[k])
        _cylinder(vis[f"{parent}/housing_{name}"], h0, h1, 1.8 * r_link, link_mat)
        if st.rod > 0:
            _cylinder(vis[f"{nodes[k]}/rod"], np.zeros(3), -st.rod * st.axis, r_link, link_mat)
            parts[k].append((f"{nodes[k]}/rod", 1.0))
    # joints; the actuators on top of everything (a marker inside a mesh or a loop sphere
    # stays visible), a linear actuator's in the middle of its housing, not at its tip
    act = {jid: k for k, jid in enumerate(mech.actuator_joints)}
    joint_mat = mg.MeshPhongMaterial(color=hex_color(C_JOINT))
    act_paths = [""] * len(mech.actuator_joints)
    for jid in range(1, model.njoints):
        if jid not in act:
            vis[f"{nodes[jid]}/joint"].set_object(mg.Sphere(R_JOINT * K), joint_mat)
            continue
        path = f"{nodes[jid]}/actuator"
        if is_prismatic(model, jid):
            path = f"{nodes[model.parents[jid]]}/actuator_{sanitize(model.names[jid])}"
            jp = model.jointPlacements[jid].homogeneous
            st = strokes.get(jid)
            at = jp[:3, 3] + (jp[:3, :3] @ (st.axis * st.middle) if st is not None else 0.0)
            vis[path].set_transform(homog(None, at))
        draw_marker(vis[f"{path}/sphere"], R_ACTUATOR * K, C_ACTUATOR)
        act_paths[act[jid]] = path
    # loop closures
    for lp in mech.loops:
        for tag, fid in (("a", lp.fid_a), ("b", lp.fid_b)):
            f = model.frames[fid]
            node = vis[f"{nodes[f.parentJoint]}/loop_{sanitize(lp.name)}_{tag}"]
            node.set_object(
                mg.Sphere(R_LOOP * K),
                mg.MeshPhongMaterial(color=hex_color(C_LOOP), opacity=LOOP_OPACITY),
            )
            node.set_transform(f.placement.homogeneous)
    # end-effector triad
    if mech.ee_fid is not None:
        f = model.frames[mech.ee_fid]
        base = f"{nodes[f.parentJoint]}/end_effector"
        vis[base].set_transform(f.placement.homogeneous)
        ell = L_TRIAD * L
        for axis, color in enumerate(TRIAD):
            d = np.eye(3)[axis]
            node = vis[f"{base}/{'xyz'[axis]}"]
            node.set_object(
                mg.Cylinder(ell, 0.9 * r_link), mg.MeshPhongMaterial(color=hex_color(color))
            )
            node.set_transform(homog(align_y(d), d * ell / 2))
    return Drawn(tuple(act_paths), tuple(tuple(parts[j]) for j in mech.actuator_joints))


def draw_marker(node, radius: float, rgb) -> None:
    """An actuator's sphere, drawn over everything else (no depth test, last)."""
    import meshcat.geometry as mg

    from .three import OrderedMesh

    # transparent (though opaque) so that it is drawn after the translucent loop spheres
    mat = mg.MeshPhongMaterial(
        color=hex_color(rgb), transparent=True, opacity=1.0, side=0, depthTest=False
    )
    node.set_object(OrderedMesh(mg.Sphere(radius), mat, MARKER_ORDER))


def nice(x: float) -> float:
    """1, 2 or 5 times a power of ten, the largest not above x."""
    if x <= 0 or not math.isfinite(x):
        return 1.0
    e = math.floor(math.log10(x))
    for m in (5, 2, 1):
        if m * 10**e <= x:
            return m * 10**e
    return 10**e


def draw_floor(root, cam: Camera) -> None:
    """Grid lines on the floor of the bounding box, 1.5 x its size wide.

    Args:
        root: the scene's root node (shifted by minus the camera's target).
        cam: the camera framing the mechanism.
    """
    import meshcat.geometry as mg

    spacing = nice(cam.size / 5)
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
    root["floor"].set_object(
        mg.LineSegments(mg.PointsGeometry(pos), mg.LineBasicMaterial(color=C_FLOOR))
    )


def draw_wrench_arrow(root, size: float, scale: float) -> None:
    """The wrench arrow (``wrench/shaft`` and ``wrench/head``) along y, 0.3 x the size long.

    Args:
        root: the scene's root node.
        size: the mechanism's size [m].
        scale: the marker scale (:func:`marker_scale`) [m].
    """
    import meshcat.geometry as mg

    ell = L_ARROW * size
    r = 1.3 * R_LINK * math.sqrt(scale * size)
    mat = mg.MeshPhongMaterial(color=hex_color(C_WRENCH))
    shaft = root["wrench/shaft"]
    shaft.set_object(mg.Cylinder(0.78 * ell, r), mat)
    shaft.set_transform(homog(None, [0, 0.39 * ell, 0]))
    head = root["wrench/head"]
    head.set_object(mg.Cylinder(0.22 * ell, radiusTop=0.0, radiusBottom=3 * r), mat)
    head.set_transform(homog(None, [0, 0.89 * ell, 0]))


def wrench_transform(origin: np.ndarray, force: np.ndarray, fmax: float) -> np.ndarray:
    """The arrow's transform: at the end-effector origin, along the force, scaled by its
    share of the largest force shown.

    Args:
        origin: (3,) the end-effector origin [m].
        force: (3,) the force [N].
        fmax: the largest force's magnitude [N].
    """
    mag = float(np.linalg.norm(force))
    s = max(mag / fmax, 1e-6) if fmax > 0 else 1e-6
    t = homog(align_y(force) if mag > 0 else None, origin)
    t[:3, :3] *= s
    return t
