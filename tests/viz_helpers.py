"""Shared by the viewer's tests (tests/test_viz_*.py): small mechanisms, the recorded scene
tree read back, and pictures taken in headless Chromium."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import umsgpack

import pkmtorque as pk
from conftest import PEERS, write_mechanism
from pkmtorque import viz
from pkmtorque.mechanism import Mechanism

FIVEBAR_URDF = PEERS / "5bar_linkage" / "robot.urdf"
FIVEBAR_YAML = PEERS / "5bar_linkage" / "robot.yaml"
DATA = Path(__file__).resolve().parent / "data"

BARE_URDF = """<?xml version="1.0"?>
<robot name="fivebar">
  <link name="base"/>
  <link name="a1"/>
  <link name="a2"/>
  <link name="b1"/>
  <link name="b2"/>
  <joint name="qa1" type="revolute">
    <parent link="base"/><child link="a1"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.3" upper="6.3" effort="1" velocity="1"/>
  </joint>
  <joint name="qa2" type="revolute">
    <parent link="a1"/><child link="a2"/><origin xyz="0.15 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.3" upper="6.3" effort="1" velocity="1"/>
  </joint>
  <joint name="qb1" type="revolute">
    <parent link="base"/><child link="b1"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.3" upper="6.3" effort="1" velocity="1"/>
  </joint>
  <joint name="qb2" type="revolute">
    <parent link="b1"/><child link="b2"/><origin xyz="0.15 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.3" upper="6.3" effort="1" velocity="1"/>
  </joint>
</robot>
"""

BARE_SPEC = {
    "name": "bare five-bar",
    "frames": [
        {"name": "tip_a", "parent": "a2", "xyz": [0.15, 0, 0]},
        {"name": "tip_b", "parent": "b2", "xyz": [0.15, 0, 0]},
    ],
    "loops": [{"name": "P", "type": "point", "frames": ["tip_a", "tip_b"]}],
    "actuated": ["qa1", "qb1"],
    "end_effector": {"frame": "tip_a", "task": ["x", "y"]},
    "seed": {"qa1": 1.9, "qa2": -1.3, "qb1": 1.2, "qb2": 1.3},
}

#: a wrench on the 2-RRR's tool (fx, fy, mz) [N, N]
W2RRR = np.array([-1.0, -1.0, 0.0])


# ---------------------------------------------------------------------------- mechanisms
def load_bare(folder: Path):
    """The five-bar without any visual (drawn as a skeleton)."""
    return pk.load(write_mechanism(folder, BARE_URDF, BARE_SPEC, "fivebar"))


def load_fivebar():
    """The peer 5-bar with its STL meshes: through the Gepetto importer where it exists,
    else its spanning tree built by hand (the scene then reads the URDF it is given)."""
    try:
        return pk.load(FIVEBAR_YAML), None
    except Exception:  # the importer is being written beside this module
        model = pin.buildModelFromUrdf(str(FIVEBAR_URDF))
        return Mechanism(model, [], ["mot1", "mot2"], name="5bar"), FIVEBAR_URDF


def circle_path(mech, n: int = 8) -> np.ndarray:
    ang = np.linspace(0, 2 * np.pi, n, endpoint=False)
    poses = np.column_stack([0.075 + 0.02 * np.cos(ang), 0.25 + 0.02 * np.sin(ang), np.zeros(n)])
    return mech.ik_path(poses)


def torques(mech, q, w):
    """Min-max torques when the distribution is there, else the least-norm ones."""
    j = mech.actuation_matrix(q)
    try:
        from pkmtorque.distribution import distribute

        return np.asarray(distribute(j, w, "minmax").tau, dtype=float)
    except ImportError:
        return np.linalg.pinv(j) @ w


# ---------------------------------------------------------------------------- scene tree
def scene_objects(scene: viz.Scene) -> dict[str, dict]:
    """Path -> decoded set_object command of every object the offline scene holds."""
    out: dict[str, dict] = {}

    def walk(node, path):
        if node.object is not None:
            out["/".join(path)] = umsgpack.unpackb(node.object)
        for key, child in node.items():
            walk(child, path + [key])

    walk(scene.vis.window.tree, [])
    return out


def scene_node(scene: viz.Scene, path: str):
    node = scene.vis.window.tree
    for part in path.strip("/").split("/"):
        node = node[part]
    return node


def node_matrix(scene: viz.Scene, path: str) -> np.ndarray:
    data = umsgpack.unpackb(scene_node(scene, path).transform)
    return np.array(data["matrix"]).reshape(4, 4).T


def node_properties(scene: viz.Scene, path: str) -> dict:
    return {
        p["property"]: p["value"]
        for p in (umsgpack.unpackb(b) for b in scene_node(scene, path).properties)
    }


def geometry(obj: dict) -> dict:
    return (obj["object"].get("geometries") or [{}])[0]


# ---------------------------------------------------------------------------- pictures
def shot(html: Path, chromium: str, budget_ms: int = 4000, fragment: str = "") -> np.ndarray:
    from PIL import Image

    png = viz.screenshot(
        html,
        html.with_name(f"{html.stem}{fragment}.png"),
        browser=chromium,
        budget_ms=budget_ms,
        fragment=fragment,
    )
    with Image.open(png) as im:
        return np.asarray(im.convert("RGB"), dtype=int)


def changed(a: np.ndarray, b: np.ndarray, threshold: int = 40) -> float:
    """Fraction of pixels whose largest channel difference exceeds the threshold."""
    return float((np.abs(a - b).max(axis=2) > threshold).mean())


def pixel(cam: viz.Camera, point, size=(800, 600)) -> tuple[int, int]:
    x, y = cam.project(point)[0]
    return int(round((x + 1) / 2 * size[0])), int(round((1 - y) / 2 * size[1]))


def empty_page(mech, q, path: Path, overlay: bool = False) -> Path:
    """The same scene, camera and background, without the mechanism."""
    scene = viz.Scene(mech)
    scene.frame(q, overlay=overlay)
    path.write_text(scene.html(), encoding="utf-8")
    return path


def colourful(img: np.ndarray) -> float:
    """Fraction of saturated pixels (the background, a pale grey-blue gradient, and the
    black-and-white controls bar have none)."""
    return float(((img.max(axis=2) - img.min(axis=2)) > 80).mean())


def marker_positions(scene: viz.Scene, q) -> np.ndarray:
    """(n, 3) world positions of the actuators' markers [m], read back from the scene tree:
    the joint node's placement at q, then the marker node's own transform if it has one."""
    mech = scene.mech
    pin.forwardKinematics(mech.model, mech.data, q)
    out = []
    for path in scene.actuator_paths:
        joint_node = path.split("/")[2]
        jid = int(joint_node.split("_")[0])
        t = mech.data.oMi[jid].homogeneous
        if scene_node(scene, f"meshcat/{path}").transform is not None:
            t = t @ node_matrix(scene, f"meshcat/{path}")
        out.append(t[:3, 3])
    return np.array(out)
