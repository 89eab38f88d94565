"""pkmtorque.viz.drawing: the skeleton, the joints and actuators, the loops, the triad and
the wrench arrow, as recorded in the offline scene tree."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from conftest import URDF
from pkmtorque import viz
from pkmtorque.viz.drawing import MARKER_ORDER
from viz_helpers import (
    W2RRR,
    geometry,
    load_bare,
    marker_positions,
    node_matrix,
    node_properties,
    scene_objects,
)


@pytest.fixture(scope="module")
def bare(tmp_path_factory):
    return load_bare(tmp_path_factory.mktemp("bare"))


def test_skeleton_for_a_urdf_without_visuals(bare):
    scene = viz.Scene(bare).draw()
    objs = scene_objects(scene)
    root = "meshcat/pkmtorque/mech"
    assert not any("/visual_" in p for p in objs)
    # links: the base bar A-B, each arm to its elbow, each forearm to its tip frame
    lengths = {p: geometry(o)["height"] for p, o in objs.items() if "/link_" in p}
    assert sorted(np.round(list(lengths.values()), 9)) == [0.1, 0.15, 0.15, 0.15, 0.15]
    assert f"{root}/00_universe/link_0" in objs
    # joints as spheres, the actuated ones larger, the loop at both frames, the triad
    assert {f"{root}/02_qa2/joint", f"{root}/04_qb2/joint"} <= set(objs)
    act = [p for p in objs if p.endswith("/actuator/sphere")]
    assert len(act) == 2
    r_act = geometry(objs[act[0]])["radius"]
    assert r_act > geometry(objs[f"{root}/02_qa2/joint"])["radius"]
    loops = [p for p in objs if "/loop_P_" in p]
    assert len(loops) == 2
    assert sum(p.split("/")[-1] in "xyz" and "/end_effector/" in p for p in objs) == 3
    # the joint nodes sit at the joints' world placements
    pin.forwardKinematics(bare.model, bare.data, bare.q0)
    for jid in range(1, bare.model.njoints):
        name = f"{root}/{jid:02d}_{bare.model.names[jid]}"
        assert np.allclose(node_matrix(scene, name), bare.data.oMi[jid].homogeneous)


def test_actuator_colours_and_wrench_arrow(rrr2):
    q = rrr2.ik([0.075, 0.25, 0.0])
    tau = np.array([0.5, -1.0, 0.25, 0.0])
    scene = viz.Scene(rrr2).draw(q, tau=tau, wrench=W2RRR)
    want = viz.share_colors(viz.torque_shares(tau))
    assert len(scene.actuator_paths) == 4
    for path, c in zip(scene.actuator_paths, want, strict=True):
        got = node_properties(scene, f"meshcat/{path}/sphere")["color"]
        assert np.allclose(got[:3], c)
    # the arrow: from the tool, along the force, 0.3 x the mechanism's size
    t = node_matrix(scene, "meshcat/pkmtorque/wrench")
    tool = rrr2.frame_placement(q, "tool").translation
    assert np.allclose(t[:3, 3], tool)
    assert np.allclose(t[:3, 1] / np.linalg.norm(t[:3, 1]), W2RRR[:3] / np.linalg.norm(W2RRR))
    objs = scene_objects(scene)
    shaft = geometry(objs["meshcat/pkmtorque/wrench/shaft"])["height"]
    head = geometry(objs["meshcat/pkmtorque/wrench/head"])["height"]
    assert shaft + head == pytest.approx(0.3 * scene.size)


def test_actuator_markers_are_outside_the_loop_spheres_and_on_top():
    stewart = pk.load(URDF / "stewart8.yaml")
    q = stewart.q0
    scene = viz.Scene(stewart).draw(q, tau=np.arange(8.0))
    objs = scene_objects(scene)
    markers = marker_positions(scene, q)
    r_act = geometry(objs[f"meshcat/{scene.actuator_paths[0]}/sphere"])["radius"]
    loops = [o for p, o in objs.items() if "/loop_" in p]
    r_loop = geometry(loops[0])["radius"]
    assert len(loops) == 16 and r_loop < r_act
    tips = np.array(
        [stewart.frame_placement(q, f).translation for lp in stewart.loops for f in lp.frames]
    )
    # a linear actuator's marker in the middle of its leg, far from the spherical joint
    for m in markers:
        assert np.linalg.norm(tips - m, axis=1).min() > r_loop + r_act
    for path in scene.actuator_paths:
        obj = objs[f"meshcat/{path}/sphere"]["object"]
        mat = obj["materials"][0]
        assert mat["depthTest"] is False and mat["transparent"] is True
        assert obj["object"]["renderOrder"] == MARKER_ORDER
    # revolute actuators keep their marker at the joint
    rrr2 = pk.load(URDF / "2rrr.yaml")
    s2 = viz.Scene(rrr2).draw()
    pin.forwardKinematics(rrr2.model, rrr2.data, rrr2.q0)
    want = [rrr2.data.oMi[j].translation for j in rrr2.actuator_joints]
    assert np.allclose(marker_positions(s2, rrr2.q0), want)


def test_torques_colour_the_links_the_actuators_drive(rrr2, tmp_path):
    q = rrr2.ik([0.075, 0.25, 0.0])
    tau = np.array([0.5, -1.0, 0.25, 0.0])
    scene = viz.Scene(rrr2).draw(q, tau=tau)
    want = dict(zip(rrr2.actuated, viz.share_colors(viz.torque_shares(tau)), strict=True))
    root = "meshcat/pkmtorque/mech"
    for joint, link in (("01_A", "arm_l"), ("02_E", "fore_l"), ("04_B", "arm_r")):
        got = node_properties(scene, f"{root}/{joint}/visual_{link}_0")["color"]
        assert np.allclose(got, [*want[joint[3:]], 1.0])
    # the bar and the base are driven by no actuator: they keep their URDF colours
    assert not node_properties(scene, f"{root}/03_C/visual_bar_0")
    assert "color" not in node_properties(scene, f"{root}/00_universe/visual_base_0")
    # without visuals, the skeleton of the driven link takes the colour
    bare = load_bare(tmp_path)
    s2 = viz.Scene(bare).draw(tau=[1.0, 0.0])
    red, blue = viz.share_colors([1.0, 0.0])
    assert np.allclose(node_properties(s2, f"{root}/01_qa1/link_0")["color"][:3], red)
    assert np.allclose(node_properties(s2, f"{root}/03_qb1/link_0")["color"][:3], blue)
    assert not node_properties(s2, f"{root}/02_qa2/link_0")
