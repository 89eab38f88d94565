"""pkmtorque.viz.chromium: what headless Chromium renders of the pages."""

from __future__ import annotations

import json
import re
from html import unescape

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from conftest import URDF, write_mechanism
from pkmtorque import viz
from viz_helpers import (
    BARE_SPEC,
    BARE_URDF,
    W2RRR,
    changed,
    circle_path,
    colourful,
    empty_page,
    load_fivebar,
    marker_positions,
    pixel,
    shot,
    torques,
)


@pytest.fixture(scope="module")
def chromium():
    exe = viz.find_chromium()
    if exe is None:
        pytest.skip(
            "Chromium not found: install it with `bash .ci/browser.sh` (Debian: "
            "apt-get install chromium) or set PKMTORQUE_CHROMIUM"
        )
    return exe


@pytest.mark.browser
def test_browser_pose_shows_the_mechanism(rrr2, tmp_path, chromium):
    q = rrr2.ik([0.075, 0.25, 0.0])
    tau = torques(rrr2, q, W2RRR)
    page = viz.export_html(rrr2, q, tmp_path / "pose.html", tau=tau, wrench=W2RRR)
    img = shot(page, chromium)
    empty = shot(empty_page(rrr2, q, tmp_path / "empty.html", overlay=True), chromium)
    assert img.shape == (600, 800, 3)
    assert colourful(empty) < 0.001 and colourful(img) > 0.01
    assert changed(img, empty) > 0.01
    # the actuators at their projected places, coloured by their share of the peak torque
    cam = viz.Scene(rrr2).frame(q, overlay=True)
    shares = viz.torque_shares(tau)
    hi, lo = int(np.argmax(shares)), int(np.argmin(shares))
    pin.forwardKinematics(rrr2.model, rrr2.data, q)
    for k, want in ((hi, "red"), (lo, "blue")):
        x, y = pixel(cam, rrr2.data.oMi[rrr2.actuator_joints[k]].translation)
        r, g, b = img[y - 1 : y + 2, x - 1 : x + 2].reshape(-1, 3).mean(axis=0)
        assert (r > 150 and b < 110) if want == "red" else (b > 150 and r < 110), (
            rrr2.actuated[k],
            want,
            (r, g, b),
        )


@pytest.mark.browser
def test_browser_path_shows_the_mechanism(rrr2, tmp_path, chromium):
    Q = circle_path(rrr2, 8)
    taus = np.array([torques(rrr2, q, W2RRR) for q in Q])
    page = viz.export_path_html(rrr2, Q, tmp_path / "path.html", taus=taus, wrench=W2RRR)
    img = shot(page, chromium, fragment="frame=3")
    empty = viz.Scene(rrr2)
    empty.frame(Q, overlay=True)
    (tmp_path / "empty.html").write_text(empty.html(), encoding="utf-8")
    blank = shot(tmp_path / "empty.html", chromium)
    assert colourful(blank) < 0.001 and colourful(img) > 0.01
    assert changed(img, blank) > 0.01


@pytest.mark.browser
def test_browser_animation_changes_the_actuator_colours(rrr2, tmp_path, chromium):
    Q = np.array([rrr2.q0] * 2)
    taus = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])  # A, then F, the peak
    page = viz.export_path_html(rrr2, Q, tmp_path / "alt.html", taus=taus, fps=2)
    cam = viz.Scene(rrr2).frame(Q, overlay=True)
    pin.forwardKinematics(rrr2.model, rrr2.data, rrr2.q0)
    where = {
        a: pixel(cam, rrr2.data.oMi[rrr2.actuator_joints[k]].translation)
        for k, a in enumerate(rrr2.actuated)
    }
    for frame, peak in ((0, "A"), (1, "F")):
        img = shot(page, chromium, 2000, fragment=f"frame={frame}")  # paused at that frame
        red = {a for a, (x, y) in where.items() if img[y, x, 0] > 150 and img[y, x, 2] < 110}
        blue = {a for a, (x, y) in where.items() if img[y, x, 2] > 150 and img[y, x, 0] < 110}
        assert red == {peak} and blue == set(rrr2.actuated) - {peak}, (frame, red, blue)


@pytest.mark.browser
def test_browser_meshes_render(tmp_path, chromium):
    mech, urdf = load_fivebar()
    scene = viz.Scene(mech, urdf=urdf).draw()
    (tmp_path / "5bar.html").write_text(scene.html(), encoding="utf-8")
    img = shot(tmp_path / "5bar.html", chromium)
    blank = shot(empty_page(mech, mech.q0, tmp_path / "empty.html"), chromium)
    assert changed(img, blank) > 0.05


def test_screenshot_without_chromium_says_so(tmp_path, monkeypatch, rrr2):
    from pkmtorque.viz import chromium as chromium_module

    page = viz.export_html(rrr2, None, tmp_path / "p.html")
    monkeypatch.setenv("PKMTORQUE_CHROMIUM", str(tmp_path / "no-such-browser"))
    monkeypatch.setattr(chromium_module, "CHROMIUM_NAMES", ())
    assert viz.find_chromium() is None
    with pytest.raises(pk.MissingDependency, match="apt-get install chromium"):
        viz.screenshot(page, tmp_path / "p.png")


@pytest.mark.browser
def test_browser_stewart_markers_show_their_colours(tmp_path, chromium):
    """The linear actuators' markers are seen, not hidden in the spherical joints or the
    leg meshes: P1 at the peak red, P5 idle blue."""
    stewart = pk.load(URDF / "stewart8.yaml")
    q = stewart.q0
    tau = np.array([1.0, 0.5, 0.5, 0.5, 0.0, 0.5, 0.5, 0.5])
    scene = viz.Scene(stewart).draw(q, tau=tau)
    page = tmp_path / "stewart.html"
    page.write_text(scene.html(), encoding="utf-8")
    img = shot(page, chromium)
    where = [pixel(scene.camera, m) for m in marker_positions(scene, q)]
    for k, want in ((0, "red"), (4, "blue")):
        x, y = where[k]
        r, g, b = img[y - 1 : y + 2, x - 1 : x + 2].reshape(-1, 3).mean(axis=0)
        assert (r > 150 and b < 110) if want == "red" else (b > 150 and r < 110), (k, (r, g, b))


LONG = {"qa1": "l_panda_shoulder_joint_left_arm_1", "qb1": "r_panda_shoulder_joint_right_arm_1"}

MEASURE = """<script>
setTimeout(function () {
  var names = [].map.call(document.querySelectorAll("#pkm-overlay .pkm-name"), function (e) {
    return {text: e.textContent,
            clipped: e.scrollWidth > e.clientWidth + 1 || e.scrollHeight > e.clientHeight + 1};
  });
  var peak = document.getElementById("pkm-peak"), frame = document.getElementById("pkm-frame");
  var box = document.getElementById("pkm-overlay").getBoundingClientRect();
  document.body.setAttribute("data-check", JSON.stringify({
    names: names, peak: peak.textContent, frame: frame.textContent,
    peak_top: peak.getBoundingClientRect().top, frame_top: frame.getBoundingClientRect().top,
    right: box.right, width: innerWidth}));
}, 1500);
</script>
"""


@pytest.mark.browser
def test_browser_legend_keeps_whole_names_and_separates_peak_and_frame(tmp_path, chromium):
    text, spec = BARE_URDF, dict(BARE_SPEC)
    for short, long in LONG.items():
        text = text.replace(f'"{short}"', f'"{long}"')
    spec["actuated"] = [LONG.get(a, a) for a in spec["actuated"]]
    spec["seed"] = {LONG.get(k, k): v for k, v in spec["seed"].items()}
    mech = pk.load(write_mechanism(tmp_path, text, spec, "long"))
    Q = np.array([mech.q0] * 3)
    taus = np.array([[1.0, -2.0], [3.0, 0.5], [0.0, 1.0]])
    page = viz.export_path_html(mech, Q, tmp_path / "long.html", taus=taus, fps=2)
    html = page.read_text(encoding="utf-8")
    page.write_text(html.replace("</body>", MEASURE + "</body>"), encoding="utf-8")
    dom = viz.rendered_dom(page, browser=chromium, budget_ms=3000, fragment="frame=1")
    got = json.loads(unescape(re.search(r'data-check="([^"]*)"', dom).group(1)))
    assert [n["text"] for n in got["names"]] == list(LONG.values())  # never cut
    assert not any(n["clipped"] for n in got["names"])
    assert got["peak"] == "max |tau| = 3.000 N·m"  # frame 2 (index 1): peak 3
    assert got["frame"] == "frame 2 / 3"
    assert got["frame_top"] > got["peak_top"]  # on a line of its own
    assert got["right"] <= got["width"]


@pytest.mark.browser
def test_browser_links_take_their_actuators_colours(rrr2, tmp_path, chromium):
    q = rrr2.ik([0.075, 0.25, 0.0])
    tau = np.array([1.0, 0.0, 0.0, 0.0])  # A at the peak, the others idle
    page = viz.export_html(rrr2, q, tmp_path / "links.html", tau=tau)
    img = shot(page, chromium)
    cam = viz.Scene(rrr2).frame(q, overlay=True)
    pin.forwardKinematics(rrr2.model, rrr2.data, q)
    at = {rrr2.model.names[j]: rrr2.data.oMi[j].translation for j in range(1, rrr2.model.njoints)}
    for a, b, want in (("A", "E", "red"), ("B", "F", "blue")):  # arm_l (A), arm_r (B)
        x, y = pixel(cam, (at[a] + at[b]) / 2)
        r, g, bl = img[y - 1 : y + 2, x - 1 : x + 2].reshape(-1, 3).mean(axis=0)
        assert (r > 150 and bl < 110) if want == "red" else (bl > 150 and r < 110), (a, (r, g, bl))


@pytest.mark.browser
def test_browser_simplified_meshes_render_tinted(tmp_path, chromium):
    """The dual arm's meshes, simplified and sent once for both arms, render on both, in
    their actuators' colours."""
    dual = pk.load(URDF / "dual_ur5.yaml")
    tau = np.linspace(0.0, 1.0, 12)
    page = viz.export_html(dual, None, tmp_path / "dual.html", tau=tau)
    img = shot(page, chromium, budget_ms=6000)
    blank = shot(empty_page(dual, dual.q0, tmp_path / "empty.html", overlay=True), chromium)
    assert changed(img, blank) > 0.05
    red = (img[..., 0] > 150) & (img[..., 2] < 110)
    blue = (img[..., 2] > 150) & (img[..., 0] < 110)
    assert red.mean() > 0.01 and blue.mean() > 0.005
