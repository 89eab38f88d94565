"""Gepetto's robot.yaml (spec/gepetto.py): the vendored peer models (5-bar linkage,
Cassie-like leg) through the library and the CLI, and every error path of the reader."""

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

HERE = Path(__file__).resolve().parent
URDF_DIR = HERE.parent / "urdf"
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
            GOOD + "joint_name: [C]\njoint_type: [CARDAN]\n",
            "joint_type[0]: unknown joint conversion 'CARDAN' for joint 'C'",
            5,
        ),
        (
            GOOD + "joint_name: [C, B]\njoint_type: [SPHERICAL]\n",
            "joint_type: 1 joint_type entries for 2 joint_name entries",
            5,
        ),
        (GOOD + "joint_name: [C]\n", "'joint_name' without 'joint_type'", 4),
        (
            GOOD + "joint_name: [C, C]\njoint_type: [FIXED, fixed]\n",
            "joint_name[1]: joint 'C' is listed twice",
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


def test_gepetto_errors_carry_the_files_own_keys(gepetto_dir):
    path = _gepetto(gepetto_dir, GOOD.replace("'fore_r_tip'", "\n  'fore_r_tp'"), "keys.yaml")
    with pytest.raises(NameNotFound) as err:
        pk.load(path)
    assert (err.value.key, err.value.location) == ("closed_loop[0][1]", f"{path}:2")
    path = _gepetto(gepetto_dir, GOOD.replace("'3D'", "'4d'"), "keys.yaml")
    with pytest.raises(MechanismFileError) as err:
        pk.load(path)
    e = err.value
    assert (e.key, e.line, e.value, e.valid) == ("type[0]", 2, "4d", ["3d", "6d"])
    assert str(e) == f"{path}:2: type[0]: unknown constraint type '4d' (valid: 3d, 6d)"
    path = _gepetto(gepetto_dir, GOOD + "name_motor: [A]\n", "keys.yaml")
    with pytest.raises(MechanismFileError) as err:
        pk.load(path)
    assert (err.value.key, err.value.value) == ("name_motor", "name_motor")
    assert "name_mot" in err.value.valid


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
