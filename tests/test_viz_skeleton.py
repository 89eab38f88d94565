"""pkmtorque.viz.skeleton: links drawn from their real parents, base and platform as
outlines (never an X from the world origin), linear actuators as housing and rod."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from conftest import URDF
from pkmtorque import viz
from pkmtorque.viz.skeleton import outline, prismatic_strokes, skeleton_segments
from viz_helpers import geometry, node_matrix, scene_objects

FLOATING_URDF = """<?xml version="1.0"?>
<robot name="floating">
  <link name="base"/>
  <link name="mount"/>
  <link name="arm"/>
  <link name="platform"/>
  <joint name="to_mount" type="fixed">
    <parent link="base"/><child link="mount"/><origin xyz="0.3 0 0"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="mount"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="float" type="floating">
    <parent link="base"/><child link="platform"/><origin xyz="0 0 0.6"/>
  </joint>
</robot>
"""


@pytest.fixture(scope="module")
def stewart():
    return pk.load(URDF / "stewart8.yaml")


@pytest.fixture(scope="module")
def bare_stewart(tmp_path_factory):
    """The Stewart platform's URDF without its visuals: everything as a skeleton."""
    text = (URDF / "stewart8.urdf").read_text(encoding="utf-8")
    out = tmp_path_factory.mktemp("stewart") / "stewart8.urdf"
    out.write_text(re.sub(r"<visual>.*?</visual>", "", text, flags=re.S), encoding="utf-8")
    return out


def segments_of(objs: dict, node: str) -> list[float]:
    return [geometry(o)["height"] for p, o in objs.items() if p.startswith(f"{node}/link_")]


def test_a_link_hangs_from_its_urdf_parent_and_a_free_flyer_is_no_link(tmp_path):
    urdf = tmp_path / "f.urdf"
    urdf.write_text(FLOATING_URDF)
    model = pin.buildModelFromUrdf(str(urdf))
    segs = skeleton_segments(model, 0, 1.0)
    # from the base to the mount, from the mount up to j1; nothing up to the platform
    assert len(segs) == 2
    ends = sorted((tuple(np.round(a, 9)), tuple(np.round(b, 9))) for a, b in segs)
    assert ends == [((0.0, 0.0, 0.0), (0.3, 0.0, 0.0)), ((0.3, 0.0, 0.0), (0.3, 0.0, 0.1))]


def test_outline_goes_round_the_points():
    ang = np.deg2rad([0, 200, 90, 290, 45])
    pts = np.column_stack([np.cos(ang), np.sin(ang), np.zeros(5)])
    segs = outline(pts, 1e-9)
    assert len(segs) == 5
    # neighbours in angle, one way round: no diagonal crosses the polygon
    steps = [(np.arctan2(b[1], b[0]) - np.arctan2(a[1], a[0])) % (2 * np.pi) for a, b in segs]
    assert sum(steps) == pytest.approx(2 * np.pi) or sum(steps) == pytest.approx(8 * np.pi)
    line = outline(np.array([[0.0, 0, 0], [2.0, 0, 0], [1.0, 0, 0]]), 1e-9)
    assert sorted(float(np.linalg.norm(b - a)) for a, b in line) == [1.0, 1.0]


def test_stewart_base_and_platform_are_outlines_not_an_x(stewart, bare_stewart):
    scene = viz.Scene(stewart, urdf=bare_stewart).draw()
    objs = scene_objects(scene)
    root = "meshcat/pkmtorque/mech"
    model = stewart.model
    base = [p for p in objs if p.startswith(f"{root}/00_universe/link_")]
    assert len(base) == 8  # the octagon through the eight universal joints
    anchors = [
        np.asarray(model.jointPlacements[k].translation)
        for k in range(1, model.njoints)
        if model.parents[k] == 0 and model.joints[k].shortname() == "JointModelRX"
    ]
    for p in base:
        t = node_matrix(scene, p)
        h = geometry(objs[p])["height"]
        ends = [t[:3, 3] + s * h / 2 * t[:3, 1] for s in (-1, 1)]
        for e in ends:  # each end an anchor, none at the world origin
            assert min(np.linalg.norm(e - a) for a in anchors) < 1e-9
    plat = next(k for k in range(model.njoints) if model.names[k] == "platform_joint")
    node = f"{root}/{plat:02d}_platform_joint"
    assert len(segments_of(objs, node)) == 8  # the platform's octagon, not a star


def test_stewart_legs_are_housing_and_rod(stewart, bare_stewart):
    q = stewart.q0
    scene = viz.Scene(stewart, urdf=bare_stewart).draw(q)
    objs = scene_objects(scene)
    model = stewart.model
    strokes = prismatic_strokes(model, list(stewart.actuator_joints), q[None], scene.size)
    assert len(strokes) == 8
    for k, st in strokes.items():
        pin.forwardKinematics(model, stewart.data, q)
        tip = stewart.data.oMi[k].translation
        start = stewart.data.oMi[model.parents[k]].act(model.jointPlacements[k]).translation
        leg = float(np.linalg.norm(tip - start))
        assert st.rod == pytest.approx(leg) and st.housing == pytest.approx((0.0, leg / 2))
        name = f"{k:02d}_{model.names[k]}"
        rod = next(o for p, o in objs.items() if p.endswith(f"/{name}/rod"))
        housing = next(o for p, o in objs.items() if p.endswith(f"/housing_{model.names[k]}"))
        assert geometry(rod)["height"] == pytest.approx(leg)
        assert geometry(housing)["height"] == pytest.approx(leg / 2)
        assert geometry(housing)["radiusTop"] > geometry(rod)["radiusTop"]


def test_a_stroke_through_zero_is_a_rail():
    model = pin.buildModelFromXML(
        """<robot name="s"><link name="b"/><link name="c"/>
        <joint name="s" type="prismatic"><parent link="b"/><child link="c"/>
        <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        </robot>"""
    )
    st = prismatic_strokes(model, [1], np.array([[-0.2], [0.5]]), 1.0)[1]
    assert st.rod == 0 and st.housing == pytest.approx((-0.2, 0.5))
    assert np.allclose(st.axis, [1, 0, 0])
    assert prismatic_strokes(model, [1], np.zeros((1, 1)), 1.0) == {}
