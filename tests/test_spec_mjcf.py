"""MJCF (spec/mjcf.py): the 2-RRR against the URDF one, welds, sites, Pinocchio's
top-level-bodies pitfall and misread orientations, malformed files and every error path."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from pkmtorque.cli import main
from pkmtorque.errors import InputError, MechanismFileError, NameNotFound
from pkmtorque.spec.mjcf import build_mjcf_tree, read_mjcf

HERE = Path(__file__).resolve().parent
MJCF = HERE / "data" / "mjcf"


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------- MJCF
@pytest.fixture(scope="module")
def rrr2_urdf():
    return pk.load("2rrr")


@pytest.fixture(scope="module")
def rrr2_connect():
    return pk.load(MJCF / "2rrr_connect.xml", end_effector="tool", task="x,y,rz")


POSES = [[0.075, 0.25, 0.0], [0.08, 0.26, 0.1], [0.05, 0.22, -0.15], [0.1, 0.28, 0.05]]


def test_mjcf_2rrr_structure(rrr2_connect):
    mech = rrr2_connect
    assert mech.spec.model_format == "mjcf"
    assert (mech.mobility, mech.idle, mech.dof, mech.redundancy) == (3, 0, 3, 1)
    assert mech.analysis.constraint_rank == 2
    assert mech.actuated == ("A", "E", "B", "F")
    assert [(lp.name, lp.type) for lp in mech.loops] == [("D", "point")]
    # body2's point is computed at the reference configuration (joint refs): the forearm tip
    decl = {f.name: f for f in mech.spec.frames}
    assert decl["D_a"].parent == "bar" and decl["D_b"].parent == "fore_r"
    np.testing.assert_allclose(decl["D_a"].xyz, [0.15, 0, 0], atol=1e-15)
    np.testing.assert_allclose(decl["D_b"].xyz, [0.2, 0, 0], atol=1e-11)
    # the seed is qpos0 (the joints' ref values), where the loop is closed already
    qpos0 = mech.model.referenceConfigurations["qpos0"]
    np.testing.assert_array_equal(mech.q_seed, qpos0)
    assert mech.q_mapping(qpos0)["A"] == pytest.approx(0.6747384370054431, abs=1e-15)
    assert np.abs(mech.loop_residual(mech.q_seed)).max() < 1e-11


def test_mjcf_2rrr_j_equals_urdf_j(rrr2_connect, rrr2_urdf):
    for pose in POSES:
        q_urdf = rrr2_urdf.ik(pose)
        q = rrr2_connect.q_from_mapping(rrr2_urdf.q_mapping(q_urdf))
        np.testing.assert_allclose(rrr2_connect.pose(q), pose, atol=1e-10)
        np.testing.assert_allclose(
            rrr2_connect.actuation_matrix(q), rrr2_urdf.actuation_matrix(q_urdf), rtol=0, atol=1e-9
        )


def test_mjcf_weld_j_equals_urdf_j(rrr2_urdf):
    mech = pk.load(MJCF / "2rrr_weld.xml", end_effector="tool", task="x,y,rz")
    assert [(lp.name, lp.type) for lp in mech.loops] == [("D", "frame")]
    assert mech.nv == 6 and mech.analysis.constraint_rank == 3
    assert (mech.mobility, mech.idle, mech.dof) == (3, 0, 3)
    for pose in POSES:
        q_urdf = rrr2_urdf.ik(pose)
        q = mech.ik(pose, mech.q_from_mapping(rrr2_urdf.q_mapping(q_urdf)))
        np.testing.assert_allclose(
            mech.actuator_values(q), rrr2_urdf.actuator_values(q_urdf), atol=1e-9
        )
        np.testing.assert_allclose(
            mech.actuation_matrix(q), rrr2_urdf.actuation_matrix(q_urdf), rtol=0, atol=1e-9
        )


def test_mjcf_weld_relpose_default_is_qpos0(tmp_path):
    text = (MJCF / "2rrr_weld.xml").read_text().replace(' relpose="0.15 0 0 1 0 0 0"', "")
    (tmp_path / "w.xml").write_text(text)
    frames = {f.name: f for f in read_mjcf(tmp_path / "w.xml").frames}
    np.testing.assert_allclose(frames["D_a"].xyz, [0.15, 0, 0], atol=1e-11)
    np.testing.assert_allclose(frames["D_a"].rpy, [0, 0, 0], atol=1e-11)


def test_mjcf_site_connect(tmp_path, rrr2_connect):
    text = (
        (MJCF / "2rrr_connect.xml")
        .read_text()
        .replace(
            '<site name="tool" pos="0.075 0 0"/>',
            '<site name="tool" pos="0.075 0 0"/><site name="bar_end" pos="0.15 0 0"/>',
        )
        .replace(
            '<connect name="D" body1="bar" body2="fore_r" anchor="0.15 0 0"/>',
            '<connect site1="bar_end" site2="fore_r_tip"/>',
        )
    )
    (tmp_path / "s.xml").write_text(text)
    mech = pk.load(tmp_path / "s.xml", end_effector="tool", task="x,y,rz")
    assert [(lp.name, lp.frames) for lp in mech.loops] == [("connect1", ("bar_end", "fore_r_tip"))]
    q = rrr2_connect.q0
    np.testing.assert_allclose(
        mech.actuation_matrix(q), rrr2_connect.actuation_matrix(q), atol=1e-12
    )


def test_mjcf_cli_info(capsys):
    code, out, _ = _run(
        capsys,
        "info",
        MJCF / "2rrr_connect.xml",
        "--end-effector",
        "tool",
        "--task",
        "x,y,rz",
        "--json",
    )
    assert code == 0
    info = json.loads(out)
    assert (info["mobility"], info["dof"], info["redundancy"]) == (3, 3, 1)


def test_mjcf_two_top_level_bodies_refused():
    path = MJCF / "2rrr_two_roots.xml"
    raw = pin.buildModelFromMJCF(str(path))
    if raw.existFrame("arm_r"):
        pytest.skip("this Pinocchio keeps every top-level MJCF body; nothing to refuse")
    for call in (
        lambda: pk.load(path, end_effector="tool", task="x,y,rz"),
        lambda: build_mjcf_tree(path),
        lambda: read_mjcf(path),
    ):
        with pytest.raises(MechanismFileError) as err:
            call()
        msg = str(err.value)
        assert err.value.line == 29  # the second top-level body, arm_r
        assert "keeps only the first body under <worldbody>: 'arm_r' (line 29)" in msg
        assert "Wrap the top-level bodies in one jointless root body" in msg
        assert "\n" not in msg


@pytest.mark.parametrize(
    "text,fragment,line",
    [
        (
            "<mujoco>\n  <worldbody>\n    <body name='a'>\n  </worldbody>\n</mujoco>\n",
            "malformed XML: mismatched tag",
            4,
        ),
        ("<mujoco>\n  <worldbody\n</mujoco>\n", "malformed XML", 3),
        ("", "malformed XML: no element found", 1),
        ("<robot name='r'/>\n", "not an MJCF file: the root element is <robot>", 1),
        ("<mujoco/>\n", "no <worldbody>", 1),
    ],
)
def test_mjcf_malformed(tmp_path, text, fragment, line):
    path = tmp_path / "bad.xml"
    path.write_text(text)
    with pytest.raises(MechanismFileError) as err:
        pk.load(path)
    assert fragment in str(err.value)
    assert err.value.line == line


def _edit(tmp_path: Path, old: str, new: str) -> Path:
    text = (MJCF / "2rrr_connect.xml").read_text()
    assert old in text
    path = tmp_path / "edited.xml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize(
    "old,new,exc,fragment",
    [
        (
            'body2="fore_r"',
            'body2="fore_rr"',
            NameNotFound,
            "<connect> body2: unknown body 'fore_rr' (valid: world, base, arm_l",
        ),
        (
            '<motor joint="F"/>',
            '<motor joint="G"/>',
            NameNotFound,
            "<motor> joint: unknown joint 'G' (valid: A, E, C, B, F)",
        ),
        (
            '<motor joint="F"/>',
            '<motor tendon="t"/>',
            MechanismFileError,
            "<motor> acts through tendon 't': pkmtorque takes joint actuators",
        ),
        (
            '<motor joint="F"/>',
            '<position joint="A"/>',
            MechanismFileError,
            "joint 'A' is actuated twice",
        ),
        (
            '<connect name="D" body1="bar" body2="fore_r" anchor="0.15 0 0"/>',
            '<joint joint1="A" joint2="B"/>',
            MechanismFileError,
            "<equality><joint> is not supported",
        ),
        (
            'anchor="0.15 0 0"',
            'anchor="0.15 0"',
            MechanismFileError,
            "<connect> anchor: expected 3 finite numbers",
        ),
        ('body2="fore_r"', 'body2="bar"', MechanismFileError, "body1 and body2 are both 'bar'"),
        (
            '<connect name="D" body1="bar" body2="fore_r" anchor="0.15 0 0"/>',
            '<connect site1="tool" site2="tip"/>',
            NameNotFound,
            "<connect> site2: unknown site 'tip'",
        ),
    ],
)
def test_mjcf_errors(tmp_path, old, new, exc, fragment):
    path = _edit(tmp_path, old, new)
    with pytest.raises(exc) as err:
        pk.load(path, end_effector="tool", task="x,y,rz")
    assert fragment in str(err.value)
    assert str(err.value).startswith(f"{path}:")


def test_mjcf_errors_carry_the_element_as_key(tmp_path):
    path = _edit(tmp_path, 'body2="fore_r"', 'body2="fore_rr"')
    line = next(k for k, t in enumerate(path.read_text().splitlines(), 1) if "fore_rr" in t)
    with pytest.raises(NameNotFound) as err:
        read_mjcf(path)
    e = err.value
    assert (e.key, e.location, e.value) == ("<connect> body2", f"{path}:{line}", "fore_rr")
    assert "world" in e.valid and "fore_r" in e.valid
    path = _edit(tmp_path, 'anchor="0.15 0 0"', 'anchor="0.15 0"')
    with pytest.raises(MechanismFileError) as err:
        read_mjcf(path)
    e = err.value
    assert (e.key, e.line, e.value) == ("<connect> anchor", line, "0.15 0")
    assert str(e) == f"{path}:{line}: <connect> anchor: expected 3 finite numbers, got '0.15 0'"


def test_mjcf_no_actuators(tmp_path):
    text = (MJCF / "2rrr_connect.xml").read_text()
    start, end = text.index("<actuator>"), text.index("</actuator>") + len("</actuator>")
    path = tmp_path / "noact.xml"
    path.write_text(text[:start] + text[end:])
    with pytest.raises(MechanismFileError, match="no actuators"):
        pk.load(path)


def test_mjcf_inactive_equality_is_skipped(tmp_path):
    path = _edit(tmp_path, '<connect name="D"', '<connect active="false" name="D"')
    assert read_mjcf(path).loops == []


def test_mjcf_core_errors_name_the_element(tmp_path):
    path = _edit(
        tmp_path, '<joint name="F" ref="-1.79336191950672"/>', '<joint name="F" type="ball"/>'
    )
    with pytest.raises(
        InputError,
        match=r"edited\.xml:\d+: <motor joint=\"F\">: joint 'F' has 3 "
        "degrees of freedom",
    ):
        pk.load(path)


ORIENTATIONS = [
    'euler="10 20 30"',
    'quat="0.9 0.1 -0.3 0.2"',
    'axisangle="0.6 0 0.8 40"',
    'xyaxes="1 1 0 -1 1 0.5"',
    'zaxis="0.2 -0.3 1"',
    "",
]


@pytest.mark.parametrize("orientation", ORIENTATIONS)
@pytest.mark.parametrize(
    "compiler", ["", '<compiler angle="radian"/>', '<compiler eulerseq="zyx"/>']
)
def test_mjcf_root_sites_are_restored(tmp_path, orientation, compiler):
    """Pinocchio drops the sites of a jointless root body; they come back, placed as
    Pinocchio places the same site in a jointed body."""
    site = f'pos="0.1 -0.2 0.3" {orientation}'
    text = (
        f"<mujoco>{compiler}<worldbody><site name='s_world' pos='0.5 0 0' euler='0 0 0.3'/>"
        "<body name='root' pos='0.5 0 0' euler='0 0 0.3'>"
        f"<site name='s_root' {site}/><body name='link'><joint name='J'/>"
        f"<geom size='0.01' mass='1'/><site name='s_link' {site}/></body>"
        "</body></worldbody><actuator><motor joint='J'/></actuator></mujoco>"
    )
    path = tmp_path / "sites.xml"
    path.write_text(text)
    model = build_mjcf_tree(path)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    a = data.oMf[model.getFrameId("s_root")]
    b = data.oMf[model.getFrameId("s_link")]
    np.testing.assert_allclose(a.homogeneous, b.homogeneous, atol=1e-12)
    # a world site drawn where the root body is sits on the root body's frame
    np.testing.assert_allclose(
        data.oMf[model.getFrameId("s_world")].homogeneous,
        data.oMf[model.getFrameId("root")].homogeneous,
        atol=1e-12,
    )


@pytest.mark.parametrize(
    "extra,fragment",
    [
        ('<compiler eulerseq="XYZ"/>', 'eulerseq="XYZ">: Pinocchio'),
        ("", 'axisangle="1 2 3 40": Pinocchio'),
    ],
)
def test_mjcf_misread_orientations_refused(tmp_path, extra, fragment):
    """Pinocchio 4.1 reads extrinsic Euler sequences as intrinsic and does not normalise
    axisangle axes: such files are refused rather than built wrong."""
    ori = 'euler="10 20 30"' if extra else 'axisangle="1 2 3 40"'
    text = (
        f"<mujoco>{extra}\n<worldbody><body name='root'><body name='link' {ori}>"
        "<joint name='J'/><geom size='0.01' mass='1'/></body></body></worldbody>\n"
        "<actuator><motor joint='J'/></actuator></mujoco>"
    )
    path = tmp_path / "ori.xml"
    path.write_text(text)
    rot = pin.buildModelFromMJCF(str(path)).jointPlacements[1].rotation
    if not extra and np.allclose(rot.T @ rot, np.eye(3)):
        pytest.skip("this Pinocchio normalises axisangle axes")
    with pytest.raises(MechanismFileError, match=fragment) as err:
        build_mjcf_tree(path)
    assert err.value.line == (1 if extra else 2)


def test_mjcf_jointless_root_placement_is_applied(tmp_path):
    """Pinocchio 4.1 ignores a jointless root body's pos and orientation; they are applied."""
    inner = (
        "<geom size='0.01' mass='1'/><site name='s0' pos='0 0.1 0'/>"
        "<body name='link' pos='0.1 0 0'><joint name='J'/><geom size='0.01' mass='1'/>"
        "<site name='s1' pos='0.2 0 0'/></body>"
    )
    tail = "<actuator><motor joint='J'/></actuator></mujoco>"
    posed = tmp_path / "posed.xml"
    posed.write_text(
        "<mujoco><worldbody><body name='root' pos='0.5 0.2 0.1' euler='0 0 30'>"
        f"{inner}</body></worldbody>{tail}"
    )
    nested = tmp_path / "nested.xml"
    nested.write_text(
        "<mujoco><worldbody><body name='top'><body name='root' pos='0.5 0.2 0.1' "
        f"euler='0 0 30'>{inner}</body></body></worldbody>{tail}"
    )
    placements = []
    for path in (posed, nested):
        model = build_mjcf_tree(path)
        data = model.createData()
        pin.framesForwardKinematics(model, data, np.array([0.4]))
        placements.append(
            {
                n: data.oMf[model.getFrameId(n)].homogeneous
                for n in ("root", "s0", "J", "link", "s1")
            }
        )
    for name, m in placements[0].items():
        np.testing.assert_allclose(m, placements[1][name], atol=1e-12, err_msg=name)
    np.testing.assert_allclose(placements[0]["root"][:3, 3], [0.5, 0.2, 0.1], atol=1e-12)


# ---------------------------------------------------------------- ranges, keyframes, seeds
RANGES = """<mujoco model="ranges">
  <compiler angle="{angle}"/>
  <worldbody>
    <body name="root">
      <body name="a">
        <joint name="h" type="hinge" axis="0 0 1" ref="{ref}" range="{lo} {hi}" limited="true"/>
        <geom type="capsule" size="0.01" fromto="0 0 0 1 0 0"/>
        <body name="b" pos="1 0 0">
          <joint name="s" type="slide" axis="1 0 0" ref="0.2" range="-0.1 0.3" limited="true"/>
          <geom type="sphere" size="0.02"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


@pytest.mark.parametrize(
    "angle,ref,lo,hi,scale",
    [("radian", 0.5, -1, 1, 1.0), ("degree", 30, 20, 40, np.pi / 180), ("radian", 0, -2, 2, 1.0)],
)
def test_mjcf_ranges_are_the_files_whatever_ref_says(tmp_path, angle, ref, lo, hi, scale):
    """Pinocchio 4.1 shifts a range by -ref; the model keeps the file's range, in radians."""
    from pkmtorque.spec.mjcf import build_mjcf_tree

    path = tmp_path / "r.xml"
    path.write_text(RANGES.format(angle=angle, ref=ref, lo=lo, hi=hi))
    raw = pin.buildModelFromMJCF(str(path))
    model = build_mjcf_tree(path)
    h, s = model.joints[model.getJointId("h")].idx_q, model.joints[model.getJointId("s")].idx_q
    assert model.lowerPositionLimit[h] == pytest.approx(lo * scale, abs=1e-12)
    assert model.upperPositionLimit[h] == pytest.approx(hi * scale, abs=1e-12)
    assert (model.lowerPositionLimit[s], model.upperPositionLimit[s]) == pytest.approx((-0.1, 0.3))
    # what Pinocchio's parser alone gives (the slide's range shifted by -ref, and converted as
    # an angle under angle="degree"), and the configuration units it keeps
    assert raw.lowerPositionLimit[s] == pytest.approx(-0.1 * scale - 0.2)
    assert raw.referenceConfigurations["qpos0"][s] == pytest.approx(0.2)


@pytest.mark.parametrize("angle,scale", [("radian", 1.0), ("degree", np.pi / 180)])
def test_mjcf_ranges_from_defaults(tmp_path, angle, scale):
    from pkmtorque.spec.mjcf import build_mjcf_tree

    text = RANGES.format(angle=angle, ref=30 if scale < 1 else 0.5, lo=0, hi=0)
    text = text.replace(' range="0 0"', "").replace(' range="-0.1 0.3"', ' class="sl"')
    text = text.replace(
        "  <worldbody>",
        '  <default>\n    <joint range="20 40"/>\n'
        '    <default class="sl"><joint range="-0.1 0.3"/></default>\n  </default>\n'
        "  <worldbody>",
    )
    path = tmp_path / "d.xml"
    path.write_text(text)
    model = build_mjcf_tree(path)
    h, s = model.joints[model.getJointId("h")].idx_q, model.joints[model.getJointId("s")].idx_q
    assert model.lowerPositionLimit[h] == pytest.approx(20 * scale, abs=1e-12)
    assert model.upperPositionLimit[h] == pytest.approx(40 * scale, abs=1e-12)
    assert (model.lowerPositionLimit[s], model.upperPositionLimit[s]) == pytest.approx((-0.1, 0.3))


def test_mjcf_legal_poses_within_a_range_with_ref(tmp_path):
    # A's range [0.6, 0.8] holds its ref 0.6747; Pinocchio alone makes it [-0.075, 0.125]
    path = _edit(tmp_path, '<joint name="A" ref=', '<joint name="A" range="0.6 0.8" ref=')
    mech = pk.load(path, end_effector="tool", task="x,y,rz")
    lim = {x.name: x for x in mech.joint_limits}["A"]
    assert (lim.lower, lim.upper) == pytest.approx((0.6, 0.8))
    q = mech.ik([0.075, 0.25, 0.0])
    assert 0.6 <= mech.q_mapping(q)["A"] <= 0.8
    with pytest.raises(pk.KinematicsError, match=r"beyond its limits \[0.6, 0.8\] \(MJCF\)"):
        mech.ik([0.05, 0.3, 0.0])  # needs A = 0.935


def test_mjcf_default_pose_outside_a_range_is_refused(tmp_path):
    path = _edit(tmp_path, '<joint name="A" ref=', '<joint name="A" range="0 0.5" ref=')
    with pytest.raises(pk.InputError) as err:
        pk.load(path, end_effector="tool", task="x,y,rz")
    msg = str(err.value)
    assert err.value.key == "seed.A" and "(MJCF)" in msg and "URDF" not in msg
    assert "seed value 0.674738 of joint 'A' is beyond its limits [0, 0.5]" in msg


def _with_keyframes(tmp_path: Path) -> Path:
    text = (MJCF / "2rrr_connect.xml").read_text()
    keys = (
        "  <keyframe>\n"
        '    <key name="home" qpos="0.70 1.75 -2.45 2.45 -1.80"/>\n'
        '    <key name="wide" qpos="0.5 2.0 -2.3 2.6 -2.0"/>\n'
        "  </keyframe>\n</mujoco>"
    )
    path = tmp_path / "keys.xml"
    path.write_text(text.replace("</mujoco>", keys))
    return path


def test_mjcf_keyframe_as_seed(tmp_path, rrr2_connect):
    path = _with_keyframes(tmp_path)
    mech = pk.load(path, end_effector="tool", task="x,y,rz", seed={"keyframe": "home"})
    np.testing.assert_allclose(mech.q_seed, [0.70, 1.75, -2.45, 2.45, -1.80])
    assert np.abs(mech.loop_residual(mech.q0)).max() < 1e-10
    # the same working mode as the file's own pose: the same assembly
    np.testing.assert_allclose(mech.q0, rrr2_connect.q0, atol=0.05)
    # a joint value over the keyframe
    mech2 = pk.load(path, end_effector="tool", task="x,y,rz", seed={"keyframe": "home", "C": -2.4})
    assert mech2.q_seed[2] == pytest.approx(-2.4) and mech2.q_seed[0] == pytest.approx(0.70)
    # named in a pkmtorque YAML around the MJCF
    spec = tmp_path / "m.yaml"
    spec.write_text(
        "mjcf: keys.xml\nactuated: [A, E, B, F]\nseed: {keyframe: wide}\n"
        "frames: [{name: bar_end, parent: bar, xyz: [0.15, 0, 0]}]\n"
        "loops: [{name: D, frames: [bar_end, fore_r_tip]}]\n"
        "end_effector: {frame: tool, task: [x, y, rz]}\n"
    )
    mech3 = pk.load(spec)
    np.testing.assert_allclose(mech3.q_seed, [0.5, 2.0, -2.3, 2.6, -2.0])


def test_mjcf_unknown_keyframe(tmp_path):
    path = _with_keyframes(tmp_path)
    with pytest.raises(NameNotFound) as err:
        pk.load(path, end_effector="tool", task="x,y,rz", seed={"keyframe": "hom"})
    assert err.value.valid == ["home", "wide"] and err.value.key == "seed.keyframe"
    spec = tmp_path / "m.yaml"
    spec.write_text("mjcf: keys.xml\nactuated: [A, E, B, F]\nseed:\n  keyframe: nope\n")
    with pytest.raises(NameNotFound) as err:
        pk.load(spec)
    assert str(err.value).startswith(f"{spec}:4: seed.keyframe: unknown keyframe 'nope'")
    with pytest.raises(pk.InputError, match="the model has no keyframes"):
        pk.load("2rrr", seed={"keyframe": "home"})


def test_mjcf_keyframe_on_the_command_line(tmp_path, capsys):
    path = _with_keyframes(tmp_path)
    code, out, err = _run(
        capsys, "info", path, "--end-effector", "tool", "--task", "x,y,rz", "--keyframe", "wide"
    )
    assert code == 0 and "mobility" in out and err == ""
    code, out, err = _run(capsys, "info", path, "--keyframe", "nope")
    assert code == 2 and "unknown keyframe 'nope' (valid: home, wide)" in err
