"""pkmtorque.viz.scene: a Scene's inputs checked, and the animation it records."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import umsgpack

import pkmtorque as pk
from pkmtorque import viz
from pkmtorque.errors import InputError, ShapeError
from pkmtorque.viz.three import INTERPOLATE_DISCRETE
from viz_helpers import W2RRR, circle_path, torques


def test_import_pkmtorque_does_not_import_meshcat():
    code = (
        "import sys, pkmtorque, pkmtorque.viz; "
        "print('meshcat' in sys.modules, 'yourdfpy' in sys.modules, 'trimesh' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.split()
    assert out == ["False", "False", "False"]


def test_bad_inputs(rrr2):
    scene = viz.Scene(rrr2)
    with pytest.raises(ShapeError, match="tau"):
        scene.draw(tau=[1.0, 2.0])
    with pytest.raises(ShapeError, match="wrench"):
        scene.draw(wrench=[1.0])
    with pytest.raises(ShapeError):
        scene.draw(np.zeros(3))
    with pytest.raises(InputError, match="plane_normal"):
        viz.Scene(rrr2, plane_normal=[0, 0, 0])
    with pytest.raises(InputError, match="fps"):
        viz.Scene(rrr2).animate(np.array([rrr2.q0] * 2), fps=0)


def test_animation_tracks(rrr2):
    Q = circle_path(rrr2, 6)
    taus = np.array([torques(rrr2, q, W2RRR) for q in Q])
    scene = viz.Scene(rrr2).animate(Q, taus=taus, wrench=W2RRR, fps=10)
    anim = umsgpack.unpackb(scene.vis.window.tree.animation)
    assert anim["type"] == "set_animation"
    clips = {a["path"]: a["clip"] for a in anim["animations"]}
    joint = "/meshcat/pkmtorque/mech/01_A"
    keys = clips[joint]["tracks"][0]["keys"]
    assert len(keys) == len(Q) + 1 and clips[joint]["fps"] == 10
    # the colours of each actuator and of its link: its share's, frame by frame, held
    shares = viz.torque_shares(taus)
    k_b = list(rrr2.actuated).index("B")
    marker = f"/meshcat/{scene.actuator_paths[k_b]}/sphere/<object>"
    link = "/meshcat/pkmtorque/mech/04_B/visual_arm_r_0/<object>"
    for path in (marker, link):
        (track,) = clips[path]["tracks"]
        assert track["name"] == ".material.color" and track["type"] == "color"
        assert track["interpolation"] == INTERPOLATE_DISCRETE
        got = [key["value"] for key in track["keys"]]
        want = viz.share_colors(shares[:, k_b])
        assert np.allclose(got, np.vstack([want, want[-1:]]), atol=1e-3)
    colored = [p for p in clips if p.endswith("/<object>")]
    assert len(colored) == 4 + 4  # four markers, the four arms they drive
    assert "/meshcat/pkmtorque/wrench" in clips


def test_a_composed_mechanism_is_drawn_from_its_parts_visuals():
    """dual_panda is composed in its YAML from two Panda URDFs (prefixed) and a box: every
    part's visuals are found, under the prefixed link names."""
    mech = pk.load("dual_panda")
    links = viz.Scene(mech).visual_links
    assert any(name.startswith("l_panda_") for name in links)
    assert any(name.startswith("r_panda_") for name in links)
