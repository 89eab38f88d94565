"""Several end-effectors (task.py's TaskMap of several blocks, through the mechanism, the
file format and the CLI): poses concatenate, j's rows follow each frame's wrench components in
order; dependent task rows are refused at load, naming them."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import pkmtorque as pk
from conftest import PEERS, fd_actuation
from pkmtorque.cli import main
from spec_files import load_fails, write_2rrr

POSES = [[0.075, 0.25, 0.0], [0.08, 0.26, 0.1], [0.05, 0.22, -0.15]]


@pytest.fixture(scope="module")
def two_frames():
    """The 2-RRR's tool position and the right forearm's angle: two frames, three rows."""
    return pk.load("2rrr", end_effector=["tool", "fore_r"], task="x,y;rz")


def test_labels_rows_and_structure(two_frames):
    m = two_frames
    assert m.end_effectors == ("tool", "fore_r") and m.end_effector == "tool"
    assert m.task == ("tool.x", "tool.y", "fore_r.rz")
    assert m.wrench_components == ("tool.fx", "tool.fy", "fore_r.mz")
    assert (m.mobility, m.idle, m.dof, m.redundancy) == (3, 0, 3, 1)
    assert m.describe()["end_effectors"] == ["tool", "fore_r"]


def test_poses_concatenate(two_frames, rrr2):
    q = rrr2.ik([0.08, 0.26, 0.1])
    tool = rrr2.pose(q)[:2]
    rz = np.arctan2(*rrr2.frame_placement(q, "fore_r").rotation[[1, 0], 0])
    np.testing.assert_allclose(two_frames.pose(q), [*tool, rz], atol=1e-12)


@pytest.mark.parametrize("pose", POSES)
def test_j_matches_finite_differences(two_frames, rrr2, pose):
    """ik on the concatenated pose, j against central differences of that ik."""
    m = two_frames
    q_ref = rrr2.ik(pose)
    target = m.pose(q_ref)
    q = m.ik(target)
    np.testing.assert_allclose(m.pose(q), target, atol=1e-10)
    j = m.actuation_matrix(q)
    np.testing.assert_allclose(j, fd_actuation(m, target, q), atol=1e-6 * np.abs(j).max())


def test_rows_follow_the_frames_in_order():
    a = pk.load("2rrr", end_effector=["tool", "fore_r"], task=[["x", "y"], ["rz"]])
    b = pk.load("2rrr", end_effector=["fore_r", "tool"], task="rz;x,y")
    np.testing.assert_allclose(
        a.actuation_matrix(a.q0), b.actuation_matrix(b.q0)[[1, 2, 0]], atol=1e-12
    )


def test_a_biped_standing_on_both_feet():
    """Gepetto's two-legged Digit: both feet 6-D, 12 motors. Each foot's wrench is held by
    its own leg's motors: j is block diagonal (a row order or a motor order that were wrong
    would break it), and virtual work holds on every loop-closing velocity."""
    mech = pk.load(
        PEERS / "digit_like_2legs" / "robot.yaml",
        end_effector="foot,foot_left".split(","),
        task="x,y,z,rx,ry,rz",
    )
    assert (mech.mobility, mech.idle, mech.dof, mech.redundancy) == (12, 0, 12, 0)
    assert mech.task[:2] == ("foot.x", "foot.y") and mech.task[6] == "foot_left.x"
    j = mech.actuation_matrix(mech.q0)
    left = np.array([a.endswith("_left") for a in mech.actuated])
    assert np.abs(j[:6][:, left]).max() < 1e-9 * np.abs(j).max()
    assert np.abs(j[6:][:, ~left]).max() < 1e-9 * np.abs(j).max()
    assert np.abs(j[:6][:, ~left]).max() > 1e-3 and np.abs(j[6:][:, left]).max() > 1e-3
    g = mech.null_space(mech.q0)
    rng = np.random.default_rng(0)
    v = g @ rng.normal(size=g.shape[1])
    tau = rng.normal(size=mech.n_actuated)
    twist = mech.task_jacobian(mech.q0) @ v
    assert (j @ tau) @ twist == pytest.approx(tau @ v[mech.actuator_dofs], rel=1e-9)


def test_yaml_list_of_end_effectors(tmp_path, two_frames):
    path = write_2rrr(
        tmp_path,
        end_effector=[{"frame": "tool", "task": ["x", "y"]}, {"frame": "fore_r", "task": ["rz"]}],
    )
    mech = pk.load(path)
    assert mech.task == two_frames.task
    np.testing.assert_allclose(
        mech.actuation_matrix(mech.q0), two_frames.actuation_matrix(two_frames.q0), atol=1e-12
    )


def test_yaml_errors_are_located_at_the_item(tmp_path):
    path = write_2rrr(
        tmp_path,
        end_effector=[{"frame": "tool", "task": ["x", "y"]}, {"frame": "fore_rr", "task": ["rz"]}],
    )
    e = load_fails(path, pk.NameNotFound, "end_effector[1].frame", "unknown frame 'fore_rr'")
    assert e.location.startswith(f"{path}:")
    # the bar's angle twice: the two rows are one
    path = write_2rrr(
        tmp_path,
        end_effector=[{"frame": "tool", "task": ["x", "rz"]}, {"frame": "bar_end", "task": ["rz"]}],
    )
    e = load_fails(path, pk.InputError, "depend on the others", "rank 2 for 3 coordinates")
    assert e.key in ("end_effector[0].task", "end_effector[1].task")
    assert ("'tool.rz'" in e.detail) != ("'bar_end.rz'" in e.detail)


def test_dependent_rows_are_refused_naming_them(rrr2):
    """The left forearm's frame moves with A alone: x, y and rz of it cannot be three
    independent task rows (before, `info` accepted it and j came out singular)."""
    with pytest.raises(pk.InputError) as err:
        pk.load("2rrr", end_effector="fore_l", task="x,y,rz")
    e = err.value
    assert e.key == "task" and "'x' depend on the others" in e.detail
    assert "rank 2 for 3 coordinates" in e.detail


def test_api_task_blocks_are_checked():
    with pytest.raises(pk.InputError, match="2 task blocks for 3 frames") as err:
        pk.load("2rrr", end_effector=["tool", "fore_r", "bar"], task="x;y")
    assert err.value.key == "task"
    with pytest.raises(pk.InputError, match="frame 'tool' is given twice"):
        pk.load("2rrr", end_effector=["tool", "tool"], task="x,y;rz")
    with pytest.raises(pk.InputError, match="control character") as err:
        pk.load("2rrr", end_effector="to\nol", task="x,y,rz")
    assert "\n" not in str(err.value) and err.value.key == "end_effector"


def test_cli_several_end_effectors(capsys):
    code = main(["jacobian", "2rrr", "--end-effector", "tool,fore_r", "--task", "x,y;rz", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    assert data["task"] == ["tool.x", "tool.y", "fore_r.rz"]
    assert data["wrench"] == ["tool.fx", "tool.fy", "fore_r.mz"]
    assert set(data["pose"]) == set(data["task"])
    code = main(["info", "2rrr", "--end-effector", "tool,fore_r", "--task", "x;y;rz"])
    out, err = capsys.readouterr()
    assert code == 2 and "3 task blocks for 2 frames" in err and err.count("\n") == 1
    code = main(["info", "2rrr", "--end-effector", "tool,", "--task", "x,y;rz"])
    out, err = capsys.readouterr()
    assert code == 2 and "--end-effector: empty frame name" in err


def test_gepetto_file_with_several_end_effectors_warns_nothing():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mech = pk.load(
            PEERS / "battobot_6d" / "robot.yaml",
            end_effector=["foot_left", "foot_right"],
            task="x,y,z,rx,ry,rz",
        )
    assert mech.dof == 12 and len(mech.task) == 12
