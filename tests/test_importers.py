"""Importers: Gepetto's robot.yaml (the peer models and the error paths) and MJCF (the 2-RRR
against the URDF one, welds, sites, Pinocchio's top-level-bodies pitfall, malformed files)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pkmtorque as pk
from pkmtorque.cli import main
from pkmtorque.errors import InputError, MechanismFileError, NameNotFound
from pkmtorque.spec import read_any
from pkmtorque.spec.gepetto import parse_gepetto
from pkmtorque.spec.mjcf import build_mjcf_tree, read_mjcf

HERE = Path(__file__).resolve().parent
URDF_DIR = HERE.parent / "urdf"
MJCF = HERE / "data" / "mjcf"
PEERS = HERE / "data" / "example-parallel-robots"  # vendored, BSD-3 (see its LICENSE)
FIVEBAR = PEERS / "5bar_linkage" / "robot.yaml"
CASSIE = PEERS / "cassie_like" / "robot.yaml"


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


# ---------------------------------------------------------------- Gepetto: the peer models
def test_5bar_without_end_effector():
    mech = pk.load(FIVEBAR)
    assert mech.nv == 6 and mech.nq == 6
    assert mech.analysis.constraint_rank == 3  # a planar 6D closure: 3 independent equations
    assert mech.mobility == 3
    assert mech.idle is None and mech.dof is None and mech.end_effector is None
    assert mech.actuated == ("mot1", "mot2")
    assert [(lp.name, lp.type, lp.frames) for lp in mech.loops] == [
        ("closure1", "frame", ("closedloop1_A", "closedloop1_B"))
    ]
    assert mech.name == "5bar_linkage"


def test_5bar_effector_y_z():
    mech = pk.load(FIVEBAR, end_effector="effector", task="y,z")
    assert (mech.mobility, mech.idle, mech.dof, mech.redundancy) == (3, 1, 2, 0)
    assert mech.analysis.constraint_rank == 3
    j = mech.actuation_matrix(mech.q0)
    assert j.shape == (2, 2) and np.all(np.isfinite(j))
    # the idle motion is the spin of the cut pair: it moves only the two closure joints
    idle = mech.idle_motions()[:, 0]
    moving = {mech.model.names[int(k) + 1] for k in np.flatnonzero(np.abs(idle) > 1e-9)}
    assert moving == {"closedloop1_A", "closedloop1_B"}
    # the effector moves in the world y-z plane
    g = mech.null_space(mech.q0)
    assert np.abs(mech.ee_jacobian(mech.q0)[0] @ g).max() < 1e-12


def test_5bar_neutral_is_open_and_assembles_from_it():
    mech = pk.load(FIVEBAR)
    # at the URDF's neutral configuration both legs hang straight down, their tips 0.3 m apart
    open_neutral = mech.loop_residual(pin.neutral(mech.model))
    assert np.linalg.norm(open_neutral[:3]) == pytest.approx(0.3, abs=1e-9)
    assert np.abs(mech.loop_residual(mech.q0)).max() < 1e-10
    # the assembly from it is the symmetric, elbows-out mode
    q = mech.q_mapping(mech.q0)
    assert q["mot1"] == pytest.approx(-q["mot2"], abs=1e-9)
    assert q["free1"] == pytest.approx(-q["free2"], abs=1e-9)


def test_5bar_j_matches_finite_differences():
    from conftest import fd_actuation

    mech = pk.load(FIVEBAR, end_effector="effector", task="y,z")
    pose = mech.pose(mech.q0) + [0.01, 0.03]
    q = mech.ik(pose)
    j = mech.actuation_matrix(q)
    np.testing.assert_allclose(j, fd_actuation(mech, pose, q), atol=1e-6 * np.abs(j).max())


def test_cassie_mobility_and_rank():
    mech = pk.load(CASSIE)
    assert mech.nv == 19
    assert mech.analysis.constraint_rank == 12
    assert mech.mobility == 7
    assert mech.idle is None
    assert len(mech.actuated) == 5 and [lp.type for lp in mech.loops] == ["frame", "frame"]
    assert np.abs(mech.loop_residual(mech.q0)).max() < 1e-10


def test_cassie_foot_has_5_dof_and_2_idle_rod_spins():
    with pytest.raises(
        InputError,
        match=r"5 degrees of freedom at 'foot' "
        r"\(mobility 7, idle 2\)",
    ):
        pk.load(CASSIE, end_effector="foot", task="x,y,z,rx,ry,rz")
    mech = pk.load(CASSIE, end_effector="foot", task="x,y,z,ry,rz")
    assert (mech.mobility, mech.idle, mech.dof, mech.redundancy) == (7, 2, 5, 0)
    # each idle motion spins one rod (moves only its six spherical-end joints)
    basis = mech.idle_motions()
    rods = {"planta": [], "hachil": []}
    for k, name in enumerate(mech.model.names[1:]):
        for rod in rods:
            if rod in name:
                rods[rod].append(mech.model.joints[k + 1].idx_v)
    outside = np.setdiff1d(np.arange(mech.nv), rods["planta"] + rods["hachil"])
    assert np.abs(basis[outside]).max() < 1e-9
    assert mech.actuation_matrix(mech.q0).shape == (5, 5)


def test_cli_info_json_5bar(capsys):
    code, out, err = _run(capsys, "info", FIVEBAR, "--json")
    assert code == 0 and err == ""
    info = json.loads(out)
    assert (info["nv"], info["constraint_rank"], info["mobility"]) == (6, 3, 3)
    assert info["idle"] is None and info["dof"] is None


def test_cli_info_json_5bar_with_end_effector(capsys):
    code, out, _ = _run(
        capsys, "info", FIVEBAR, "--end-effector", "effector", "--task", "y,z", "--json"
    )
    assert code == 0
    info = json.loads(out)
    assert (info["mobility"], info["idle"], info["dof"]) == (3, 1, 2)
    assert info["end_effector"] == "effector" and info["task"] == ["y", "z"]


def test_cli_jacobian_json_5bar(capsys):
    code, out, _ = _run(
        capsys, "jacobian", FIVEBAR, "--end-effector", "effector", "--task", "y,z", "--json"
    )
    assert code == 0
    data = json.loads(out)
    assert np.array(data["j"]).shape == (2, 2)
    assert data["wrench"] == ["fy", "fz"]


# ---------------------------------------------------------------- Gepetto: error paths
@pytest.fixture(scope="module")
def gepetto_dir(tmp_path_factory) -> Path:
    """A folder with the bundled 2-RRR's URDF as robot.urdf."""
    folder = tmp_path_factory.mktemp("gepetto")
    shutil.copy(URDF_DIR / "2rrr.urdf", folder / "robot.urdf")
    return folder


def _gepetto(folder: Path, text: str, name: str = "robot.yaml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


GOOD = "closed_loop: [['bar_end', 'fore_r_tip']]\ntype: ['3D']\nname_mot: ['A', 'E', 'B', 'F']\n"


def test_gepetto_good_file(gepetto_dir):
    spec = read_any(_gepetto(gepetto_dir, GOOD))
    assert spec.model_file == gepetto_dir / "robot.urdf" and spec.model_format == "urdf"
    assert [(lp.name, lp.type, lp.frames) for lp in spec.loops] == [
        ("closure1", "point", ("bar_end", "fore_r_tip"))
    ]
    assert spec.actuated == ["A", "E", "B", "F"]
    assert spec.end_effector is None and spec.seed == {}
    mech = pk.Mechanism.from_spec(spec)
    assert mech.nv == 5 and mech.idle is None


def test_gepetto_matches_the_pkmtorque_yaml(gepetto_dir):
    """The same 2-RRR as a Gepetto file (with a seed given to the loader) gives the same j."""
    spec = read_any(_gepetto(gepetto_dir, GOOD))
    ref = pk.load("2rrr")
    spec.seed = dict(ref.spec.seed)
    mech = pk.Mechanism.from_spec(spec, end_effector="bar", task="x,y,rz")
    twin = pk.load(
        _gepetto(
            gepetto_dir,
            yaml.safe_dump(
                {
                    "urdf": "robot.urdf",
                    "actuated": ["A", "E", "B", "F"],
                    "seed": ref.spec.seed,
                    "loops": [{"name": "D", "type": "point", "frames": ["bar_end", "fore_r_tip"]}],
                    "end_effector": {"frame": "bar", "task": ["x", "y", "rz"]},
                }
            ),
            "twin.yaml",
        )
    )
    np.testing.assert_allclose(
        mech.actuation_matrix(mech.q0), twin.actuation_matrix(twin.q0), atol=1e-12
    )


def test_gepetto_urdf_key(gepetto_dir):
    shutil.copy(URDF_DIR / "2rrr.urdf", gepetto_dir / "other.urdf")
    spec = read_any(_gepetto(gepetto_dir, GOOD + "urdf: other.urdf\n", "other.yaml"))
    assert spec.model_file == gepetto_dir / "other.urdf"


def test_gepetto_type_words_any_case(gepetto_dir):
    text = "closed_loop: [[bar_end, fore_r_tip], [bar, fore_r]]\ntype: [3d, 6D]\nname_mot: [A, B]\n"
    spec = read_any(_gepetto(gepetto_dir, text))
    assert [lp.type for lp in spec.loops] == ["point", "frame"]
    assert [lp.name for lp in spec.loops] == ["closure1", "closure2"]


@pytest.mark.parametrize(
    "text,fragment,line",
    [
        (GOOD.replace("['3D']", "['3D', '6d']"), "type: 2 types for 1 closed_loop pair", 2),
        (GOOD.replace("['3D']", "[]"), "type: 0 types for 1 closed_loop pair", 2),
        (GOOD.replace("'3D'", "'4d'"), "type[0]: unknown constraint type '4d' (valid: 3d, 6d)", 2),
        (GOOD.replace("'3D'", "3"), "type[0]: unknown constraint type 3 (valid: 3d, 6d)", 2),
        (GOOD.replace("type: ['3D']\n", ""), "missing 'type'", 1),
        (GOOD.replace("name_mot: ['A', 'E', 'B', 'F']\n", ""), "missing 'name_mot'", None),
        (GOOD.replace("'E', 'B'", "'E', 'E'"), "name_mot[2]: joint 'E' is listed twice", 3),
        (GOOD.replace("['A', 'E', 'B', 'F']", "[]"), "name_mot: expected at least one", 3),
        (
            GOOD.replace("[['bar_end', 'fore_r_tip']]", "[['bar_end']]"),
            "closed_loop[0]: expected a pair of frame names",
            1,
        ),
        (GOOD.replace("'fore_r_tip'", "'bar_end'"), "both frames are 'bar_end'", 1),
        (
            GOOD.replace("[['bar_end', 'fore_r_tip']]", "bar_end"),
            "closed_loop: expected a list of frame-name pairs",
            1,
        ),
        (
            GOOD + "joint_name: [C]\njoint_type: [SPHERICAL]\n",
            "joint_name: Gepetto's joint conversions",
            4,
        ),
        (GOOD + "name_motor: [A]\n", "unknown key 'name_motor'", 4),
        (GOOD + "urdf: missing.urdf\n", "urdf: no such file", 4),
    ],
)
def test_gepetto_file_errors(gepetto_dir, text, fragment, line):
    path = _gepetto(gepetto_dir, text, "bad.yaml")
    with pytest.raises(MechanismFileError) as err:
        pk.load(path)
    assert fragment in str(err.value)
    assert err.value.line == line
    assert "\n" not in str(err.value)


def test_gepetto_missing_urdf(tmp_path):
    path = _gepetto(tmp_path, GOOD)
    with pytest.raises(
        MechanismFileError,
        match=r"no such file: .*robot\.urdf \(Gepetto's "
        r"convention: robot\.urdf beside robot\.yaml",
    ):
        pk.load(path)


def test_gepetto_unknown_frame_lists_close_names(gepetto_dir):
    path = _gepetto(gepetto_dir, GOOD.replace("'fore_r_tip'", "\n  'fore_r_tp'"), "frame.yaml")
    with pytest.raises(NameNotFound) as err:
        pk.load(path)
    exc = err.value
    assert exc.kind == "frame" and exc.name == "fore_r_tp" and "fore_r_tip" in exc.valid
    msg = str(exc)
    assert msg.startswith(f"{path}:2: closed_loop[0][1]: unknown frame 'fore_r_tp' (closest: ")
    assert "fore_r_tip" in msg.split("closest:")[1]


def test_gepetto_unknown_motor_joint(gepetto_dir):
    path = _gepetto(
        gepetto_dir,
        "closed_loop: [[bar_end, fore_r_tip]]\ntype: [3d]\nname_mot:\n  - A\n  - motE\n",
        "motor.yaml",
    )
    with pytest.raises(NameNotFound) as err:
        pk.load(path)
    assert err.value.kind == "joint" and err.value.name == "motE"
    assert str(err.value).startswith(f"{path}:5: name_mot[1]: unknown joint 'motE' (valid: A, ")


def test_gepetto_end_effector_errors_say_which(gepetto_dir):
    path = _gepetto(gepetto_dir, GOOD, "ee.yaml")
    with pytest.raises(NameNotFound, match="unknown frame 'toool'"):
        pk.load(path, end_effector="toool", task="x,y,rz")
    with pytest.raises(InputError, match="without task coordinates"):
        pk.load(path, end_effector="bar")


_WORDS = st.one_of(
    st.sampled_from(["3d", "6d"]).flatmap(
        lambda w: st.tuples(*[st.sampled_from([c.lower(), c.upper()]) for c in w]).map("".join)
    ),
    st.sampled_from(["3d ", " 6D", "4d", "", "point", "frame", "3", "6dd"]),
    st.integers(-1, 7),
    st.none(),
    st.lists(st.just("3d"), max_size=2),
)
_NAMES = st.one_of(
    st.sampled_from(["bar_end", "fore_r_tip", "bar", "fore_r", "A"]),
    st.text(max_size=6),
    st.integers(0, 3),
    st.none(),
)
_PAIRS = st.one_of(st.lists(_NAMES, min_size=0, max_size=3), _NAMES)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    pairs=st.one_of(st.lists(_PAIRS, max_size=4), _NAMES),
    types=st.one_of(st.lists(_WORDS, max_size=4), _WORDS),
    motors=st.one_of(st.lists(_NAMES, max_size=4), _NAMES),
    drop=st.sampled_from([None, "type", "name_mot"]),
)
def test_gepetto_parser_property(gepetto_dir, pairs, types, motors, drop):
    """Any such mapping gives a spec with one loop per pair, or a MechanismFileError."""
    data = {"closed_loop": pairs, "type": types, "name_mot": motors}
    if drop:
        del data[drop]
    try:
        spec = parse_gepetto(data, gepetto_dir / "robot.yaml")
    except MechanismFileError as exc:
        assert "\n" not in str(exc)
        return
    assert len(spec.loops) == len(pairs) == len(types)
    for lp, word in zip(spec.loops, types):
        assert lp.type == {"3d": "point", "6d": "frame"}[word.strip().lower()]
        assert lp.frames[0] != lp.frames[1]
    assert len(spec.actuated) == len(motors) == len(set(spec.actuated)) > 0


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    cases=st.lists(st.sampled_from(["3d", "6d"]), min_size=1, max_size=3).flatmap(
        lambda ws: st.tuples(
            st.just(ws), st.lists(st.booleans(), min_size=2 * len(ws), max_size=2 * len(ws))
        )
    ),
    extra=st.integers(-1, 1),
)
def test_gepetto_yaml_property(gepetto_dir, cases, extra):
    """Through the YAML reader: random casing and random length mismatches."""
    words, upper = cases
    typed = [
        "".join(c.upper() if u else c for c, u in zip(w, upper[2 * k : 2 * k + 2]))
        for k, w in enumerate(words)
    ]
    n_types = max(0, len(words) + extra)
    text = yaml.safe_dump(
        {
            "closed_loop": [["bar_end", "fore_r_tip"]] * len(words),
            "type": (typed * 2)[:n_types],
            "name_mot": ["A", "B"],
        }
    )
    path = _gepetto(gepetto_dir, text, "prop.yaml")
    try:
        spec = read_any(path)
    except MechanismFileError as exc:
        assert extra != 0 and "closed_loop pair" in str(exc) and exc.line is not None
        return
    assert extra == 0
    assert [lp.type for lp in spec.loops] == [{"3d": "point", "6d": "frame"}[w] for w in words]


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
    # the seed is qpos0, where the loop is closed already
    seed = mech.q_from_mapping(mech.spec.seed)
    assert np.abs(mech.loop_residual(seed)).max() < 1e-11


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
        match=r"edited\.xml:\d+: <actuator>: joint 'F' has 3 "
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
