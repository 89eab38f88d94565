"""pkmtorque.viz.html and .page: the static pages, self-contained and written atomically."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import pkmtorque as pk
from conftest import URDF
from pkmtorque import viz
from pkmtorque.errors import InputError, PkmError, ShapeError
from pkmtorque.viz.page import fill, page_commands, split_commands, template
from viz_helpers import W2RRR, circle_path, torques


def test_html_is_self_contained_and_written_atomically(rrr2, tmp_path):
    q = rrr2.ik([0.075, 0.25, 0.0])
    out = tmp_path / "pose.html"
    got = viz.export_html(rrr2, q, out, tau=torques(rrr2, q, W2RRR), wrench=W2RRR)
    assert got == out and out.is_file()
    html = out.read_text(encoding="utf-8")
    assert "MeshCat.Viewer" in html and "pkm-overlay" in html and len(html) > 500_000
    assert not re.search(r"<script[^>]*\bsrc\s*=", html, re.I)
    assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", html, re.I)
    assert not re.search(r"""(fetch|import)\s*\(\s*["']https?:""", html, re.I)
    assert not re.search(r"url\(\s*[\"']?https?:", html, re.I)
    assert "__" + "DATA__" not in html and "__" + "COMMANDS__" not in html
    assert [p.name for p in tmp_path.iterdir()] == ["pose.html"]  # no temporary left
    assert out.stat().st_mode & 0o044  # readable by others (as the umask allows)
    # a failing export leaves the previous file as it was
    before = out.read_bytes()
    with pytest.raises(ShapeError):
        viz.export_html(rrr2, q, out, tau=[1.0])
    assert out.read_bytes() == before
    with pytest.raises(InputError, match="does not exist"):
        viz.export_html(rrr2, q, tmp_path / "missing" / "x.html")


def test_export_path_and_trajectory_html(rrr2, tmp_path):
    Q = circle_path(rrr2, 4)
    taus = [torques(rrr2, q, W2RRR) for q in Q]
    p1 = viz.export_path_html(rrr2, Q, tmp_path / "path.html", taus=taus, wrench=W2RRR)
    p2 = viz.export_trajectory_html(rrr2, Q, taus, W2RRR, tmp_path / "traj.html")
    for p in (p1, p2):
        html = p.read_text(encoding="utf-8")
        assert len(page_commands(html)) > 20
        assert '"taus"' in html
    plain = viz.export_trajectory_html(rrr2, Q, None, None, tmp_path / "plain.html")
    assert "pkm-overlay" not in plain.read_text(encoding="utf-8")


def test_templates_are_package_data_and_filled_once():
    page = template("page.html")
    assert "__VIEWER_JS__" in page and "__COMMANDS__" in page
    # a value holding a placeholder is not filled again
    assert fill("a __X__ b __Y__", X="__Y__", Y="y") == "a __Y__ b y"
    with pytest.raises(PkmError, match="__Z__"):
        fill("__Z__")


def overlay_data(html: str) -> dict:
    return json.loads(re.search(r"var D = (\{.*?\});\n", html).group(1).replace("<\\/", "</"))


def test_overlay_names_the_unit_and_every_actuator_whole(rrr2, tmp_path):
    q = rrr2.ik([0.075, 0.25, 0.0])
    page = viz.export_html(rrr2, q, tmp_path / "p.html", tau=torques(rrr2, q, W2RRR))
    data = overlay_data(page.read_text(encoding="utf-8"))
    assert data["title"] == "actuator torques [N·m]" and data["unit"] == "N·m"
    assert data["names"] == list(rrr2.actuated) and data["units"] == ["N·m"] * 4
    stewart = pk.load(URDF / "stewart8.yaml")
    html = viz.Scene(stewart).draw(tau=np.ones(8)).html()
    assert overlay_data(html)["title"] == "actuator torques [N]"
    # the overlay's script and style never cut a name
    assert "ellipsis" not in template("overlay.css") + template("overlay.js")


def test_page_replays_the_recorded_commands_exactly(rrr2):
    scene = viz.Scene(rrr2).animate(circle_path(rrr2, 3), taus=np.ones((3, 4)))
    assert page_commands(scene.html()) == scene.vis.window.commands()
    # the animation's keys in single precision (three.js keeps float32), the rest as it is
    anim = scene.vis.window.tree.animation
    assert b"\xca" in anim and b"\xcb" not in anim
    assert b"\xcb" in scene.vis.window.tree["meshcat"]["pkmtorque"].transform


def test_split_commands_keeps_each_blob_once():
    import umsgpack

    mesh = bytes(range(256)) * 8
    cmds = [umsgpack.packb({"a": i, "data": mesh, "n": "x"}) for i in range(3)]
    cmds.append(umsgpack.packb({"small": b"abc"}))
    table, parts = split_commands(cmds)
    assert table == [mesh]
    assert [b"".join(table[p] if isinstance(p, int) else p for p in ps) for ps in parts] == cmds
    assert parts[-1] == [cmds[-1]]


@pytest.fixture(scope="module")
def dual():
    return pk.load(URDF / "dual_ur5.yaml")


def test_dual_arm_meshes_are_sent_once(dual):
    scene = viz.Scene(dual).draw()
    commands = scene.vis.window.commands()
    table, parts = split_commands(commands)
    assert len(set(table)) == len(table)
    refs: dict[int, int] = {}
    for ps in parts:
        for p in ps:
            if isinstance(p, int):
                refs[p] = refs.get(p, 0) + 1
    # the two arms show the same seven meshes: every mesh blob is used twice, sent once
    assert len(refs) >= 7 and all(n == 2 for n in refs.values())


def test_dual_arm_pages_are_small(dual, tmp_path, capsys):
    from pkmtorque.cli import main

    still = tmp_path / "dual.html"
    assert main(["show", "dual_ur5", "--wrench=0,0,-20,0,0,0", "--html", str(still)]) == 0
    anim = tmp_path / "dual_traj.html"
    argv = ["trajectory", "dual_ur5", "--circle", "0,0,0.03", "--samples", "200"]
    argv += ["--wrench=0,0,-20,0,0,0", "--html", str(anim)]
    assert main(argv) == 0
    capsys.readouterr()
    # 18.7 MB and 20.3 MB before the meshes were shared, simplified and sent in binary
    assert still.stat().st_size < 6_000_000
    assert anim.stat().st_size < 8_000_000
    assert len(page_commands(anim.read_text(encoding="utf-8"))) > 50
