"""pkmtorque.viz.camera: the plane of a planar mechanism and the framing of the view."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from pkmtorque import viz
from pkmtorque.errors import InputError
from viz_helpers import DATA


def test_plane_normals(rrr2):
    assert np.allclose(viz.plane_normal(rrr2), [0, 0, 1])
    tilted = pk.load(DATA / "tilted_2rrr.yaml")
    n = viz.plane_normal(tilted)
    z = pin.rpy.rpyToMatrix(0.4, -0.3, 0.7)[:, 2]
    assert abs(abs(n @ z) - 1) < 1e-9
    assert viz.plane_normal(pk.load(DATA / "arm6_platform.yaml")) is None


def test_camera_frames_the_2rrr(rrr2):
    q = rrr2.ik([0.075, 0.25, 0.0])
    scene = viz.Scene(rrr2)
    cam = scene.frame(q)
    assert cam.planar and np.allclose(cam.normal, [0, 0, 1]) and np.allclose(cam.up, [0, 1, 0])
    assert np.allclose(cam.right, [1, 0, 0])
    pin.framesForwardKinematics(rrr2.model, rrr2.data, q)
    origins = np.array([m.translation for m in rrr2.data.oMf])
    ndc = scene.camera.project(origins)
    # the whole mechanism in view, within the fill, and filling a good part of it
    assert np.all(np.abs(ndc) <= 0.8 + 1e-9)
    assert np.abs(ndc[:, 1]).max() > 0.55
    assert cam.bbox[0][1] < 0 < 0.25 < cam.bbox[1][1]
    # the base at the bottom, the bar at the top, A left of B
    a, b = scene.camera.project([[0, 0, 0], [0.15, 0, 0]])
    top = scene.camera.project(rrr2.frame_placement(q, "tool").translation)[0]
    assert a[0] < b[0] and top[1] > a[1]
    # with the torque overlay the left 30 % stays free
    cam2 = viz.Scene(rrr2).frame(q, overlay=True)
    ndc2 = cam2.project(origins)
    assert ndc2[:, 0].min() >= -1 + 2 * 0.3 - 1e-9 and np.abs(ndc2).max() <= 1


def test_camera_three_quarter_view_and_normal_override():
    arm = pk.load(DATA / "arm6_platform.yaml")
    cam = viz.Scene(arm).frame(arm.q0)
    assert not cam.planar
    ndc = cam.project(cam.points)
    assert np.all(np.abs(ndc) <= 1) and np.abs(ndc).max() > 0.5
    assert cam.up[2] > 0.5 and cam.normal[2] > 0  # seen from above, z up
    cam2 = viz.Scene(arm, plane_normal=[0, -1, 0]).frame(arm.q0)
    assert np.allclose(cam2.normal, [0, -1, 0]) and np.allclose(cam2.up, [0, 0, 1])


def test_frame_camera_checks_its_arguments():
    pts = np.array([[0.0, 0, 0], [1.0, 1.0, 0]])
    for kw in ({"fill": 0}, {"aspect": 0}, {"reserve_left": 0.9}):
        with pytest.raises(InputError):
            viz.frame_camera(pts, None, **kw)
    cam = viz.frame_camera(pts, np.array([0.0, 0, 1]), fill=0.5)
    assert np.abs(cam.project(pts)).max() == pytest.approx(0.5, abs=1e-9)
