"""Seeds and tolerances (seeding.py, the mechanism's construction): ``pk.load(seed=)``, seeds
and assembled configurations inside the position limits (wrapped by 2 pi where that lands
inside, held at a limit where the loops close so, refused otherwise), unlimited revolute
joints kept within pi of their seed, and the rank tolerance with its near-idle report."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import pkmtorque as pk
from conftest import PEERS
from pkmtorque import kinematics
from pkmtorque.cli import main
from pkmtorque.configuration import JointLimit
from pkmtorque.seeding import first_violation, wrap_into_limits, wrap_near
from spec_files import BASE, line_of, load_fails, write_2rrr

TWO_PI = 2 * math.pi


def _limit(tmp_path, joint: str, lower: float, upper: float, **changes):
    """The 2-RRR with one joint's URDF limits changed."""
    path = write_2rrr(tmp_path, **changes)
    urdf = tmp_path / "2rrr.urdf"
    text = urdf.read_text()
    at = text.index(f'<joint name="{joint}"')
    lim = text.index("<limit", at)
    end = text.index("/>", lim)
    text = (
        text[:lim]
        + f'<limit lower="{lower}" upper="{upper}" effort="10" velocity="10"'
        + text[end:]
    )
    urdf.write_text(text)
    return path


def test_load_takes_a_seed_over_the_files(rrr2):
    mech = pk.load("2rrr", seed={"A": 0.7})
    assert mech.q_mapping(mech.q_seed)["A"] == pytest.approx(0.7)
    assert mech.q_mapping(mech.q_seed)["E"] == pytest.approx(BASE["seed"]["E"])
    # the same working mode: the same assembly, to the closure tolerance
    np.testing.assert_allclose(mech.pose(mech.q0), rrr2.pose(rrr2.q0), atol=0.02)
    with pytest.raises(pk.NameNotFound) as err:
        pk.load("2rrr", seed={"Q": 0.1})
    assert err.value.key == "seed.Q" and err.value.location == rrr2.name
    with pytest.raises(pk.InputError, match="expected a mapping joint -> value"):
        pk.load("2rrr", seed=[0.1])


def test_seed_outside_the_limits_is_refused_at_its_line(tmp_path):
    path = _limit(tmp_path, "A", -0.5, 0.5)
    e = load_fails(path, pk.InputError, "seed.A", "seed value 0.67", "of joint 'A'", "(URDF)")
    assert e.line == line_of(path, "  A:")
    assert "[-0.5, 0.5]" in e.detail


def test_seed_wrapped_by_two_pi_where_that_lands_inside(tmp_path, rrr2):
    path = _limit(tmp_path, "A", 0.0, 1.0, seed={**BASE["seed"], "A": BASE["seed"]["A"] + TWO_PI})
    mech = pk.load(path)
    assert mech.q_mapping(mech.q_seed)["A"] == pytest.approx(BASE["seed"]["A"])
    np.testing.assert_allclose(mech.q0, rrr2.q0, atol=1e-9)


def test_loops_closing_only_beyond_a_limit_are_an_error(tmp_path):
    # C must reach about -2.47 to close the loop; the seed's C = 0 is inside [-0.1, 0.1], and
    # the other joints may move by 0.05 only
    seed = {**BASE["seed"], "C": 0.0}
    path = _limit(tmp_path, "C", -0.1, 0.1, seed=seed)
    for joint in ("A", "E", "B", "F"):
        text = (tmp_path / "2rrr.urdf").read_text()
        at = text.index(f'<joint name="{joint}"')
        lim, end = text.index("<limit", at), text.index("/>", text.index("<limit", at))
        v = seed[joint]
        text = (
            text[:lim]
            + f'<limit lower="{v - 0.05}" upper="{v + 0.05}" effort="10" velocity="10"'
            + text[end:]
        )
        (tmp_path / "2rrr.urdf").write_text(text)
    with pytest.raises(pk.AssemblyError) as err:
        pk.load(path)
    msg = str(err.value)
    found = re.search(r"the loops close from the seed only with joint '(\w)' = (\S+), beyond", msg)
    assert found and "(URDF): move the seed (seed: {" in msg, msg
    mech_limits = {"C": (-0.1, 0.1), **{j: (seed[j] - 0.05, seed[j] + 0.05) for j in "AEBF"}}
    lo, hi = mech_limits[found.group(1)]
    assert not lo <= float(found.group(2).rstrip(",")) <= hi


def test_assembly_held_at_a_limit_when_the_plain_one_passes_it():
    """Battobot's plain assembly from neutral puts motor_ankle2_left at 0.794, beyond its URDF
    limit 0.5236; holding it there closes the loops inside the limits."""
    mech = pk.load(PEERS / "battobot_6d" / "robot.yaml")
    plain = kinematics.assemble(mech, mech.q_seed)
    limits = list(mech.joint_limits)
    bad = first_violation(plain, limits)
    assert bad is not None and bad.name == "motor_ankle2_left"
    assert plain[bad.iq] == pytest.approx(0.794, abs=1e-3)
    assert first_violation(mech.q0, limits) is None
    assert np.abs(mech.loop_residual(mech.q0)).max() < 1e-9
    assert mech.q0[bad.iq] == pytest.approx(bad.upper)


def test_unlimited_revolute_joints_stay_within_pi_of_their_seed():
    """Talos-like leg: the plain assembly leaves motor_shin at -20.14 rad (three turns)."""
    mech = pk.load(PEERS / "talos_like" / "robot.yaml")
    plain = kinematics.assemble(mech, mech.q_seed)
    iq = mech.model.joints[mech.model.getJointId("motor_shin")].idx_q
    assert plain[iq] == pytest.approx(-20.14, abs=0.01)
    assert -math.pi < mech.q0[iq] - mech.q_seed[iq] <= math.pi
    assert (mech.q0[iq] - plain[iq]) / TWO_PI == pytest.approx(
        round((mech.q0[iq] - plain[iq]) / TWO_PI)
    )
    # the same physical configuration
    for f in ("closedloop1_A", "foot"):
        a, b = mech.frame_placement(mech.q0, f), mech.frame_placement(plain, f)
        np.testing.assert_allclose(a.homogeneous, b.homogeneous, atol=1e-9)


def test_wrapping_helpers():
    q = np.array([7.0, -7.0, 0.3])
    np.testing.assert_allclose(
        wrap_near(q, np.zeros(3), [("a", 0), ("b", 1)]), [7 - TWO_PI, -7 + TWO_PI, 0.3]
    )
    # (center - pi, center + pi]: pi stays, -pi goes to pi
    np.testing.assert_allclose(wrap_near(np.array([-math.pi]), np.zeros(1), [("a", 0)]), [math.pi])
    lim = [JointLimit("a", 0, 0.0, 1.0), JointLimit("b", 1, -0.5, 0.5)]
    out = wrap_into_limits(np.array([0.5 + TWO_PI, 3.0, 0.0]), lim, {0, 1})
    np.testing.assert_allclose(out[:2], [0.5, 3.0])  # b: no multiple of 2 pi lands inside
    assert first_violation(out, lim) == lim[1]
    assert wrap_into_limits(np.array([0.5 + TWO_PI]), lim[:1], set())[0] == 0.5 + TWO_PI


def test_rank_tol_and_the_near_idle_report():
    """Disney's leg: a motion moves the foot and the motors by 7.7e-5 only (a CAD rod's
    spin). At the default tolerance it is a degree of freedom (under-actuated); the message
    gives its size and the tolerance that counts it idle."""
    path = PEERS / "disney_like" / "robot.yaml"
    with pytest.raises(pk.InputError) as err:
        pk.load(path, end_effector="foot", task="x,y,z,rx,ry,rz")
    e = err.value
    assert e.key == "name_mot" and "6 actuators for 7 degrees of freedom" in e.detail
    size = float(e.detail.split("only by ")[1].split(" ")[0])
    assert 1e-5 < size < 1e-3 and "with rank_tol above" in e.detail
    mech = pk.load(path, end_effector="foot", task="x,y,z,rx,ry,rz", rank_tol=10 * size)
    assert (mech.mobility, mech.idle, mech.dof, mech.rank_tol) == (9, 3, 6, 10 * size)
    assert mech.analysis.near_idle == ()
    with pytest.raises(pk.InputError, match=r"relative tolerance in \(0, 0.1\]") as err:
        pk.load("2rrr", rank_tol=0.5)
    assert err.value.key == "rank_tol"


def test_rank_tol_in_the_file_and_on_the_command_line(tmp_path, capsys):
    path = write_2rrr(tmp_path, rank_tol=1e-6)
    assert pk.load(path).rank_tol == 1e-6
    assert pk.load(path, rank_tol=1e-7).rank_tol == 1e-7
    assert main(["info", str(path), "--rank-tol", "1e-5", "--json"]) == 0
    assert '"rank_tol": 1e-05' in capsys.readouterr().out
    assert main(["info", "2rrr", "--rank-tol", "2"]) == 2
    assert "--rank-tol: " in capsys.readouterr().err  # the option, named by the CLI


def test_seed_on_the_command_line(capsys):
    assert main(["jacobian", "2rrr", "--seed-joint", "A=0.7", "--json"]) == 0
    out = capsys.readouterr().out
    assert '"A": 0.7' not in out  # the assembled seed moves A a little, but it is there
    assert main(["info", "2rrr", "--seed-joint", "A"]) == 2
    assert "--seed-joint: expected JOINT=VALUE" in capsys.readouterr().err
    assert main(["info", "2rrr", "--seed-joint", "Q=1"]) == 2
    assert "unknown joint 'Q'" in capsys.readouterr().err


def test_near_idle_sizes_from_the_analysis():
    """A motion that moves the task by 1e-5 (relative) and no actuator: not idle at the
    default tolerance but reported with its size; idle with rank_tol above it."""
    from pkmtorque.structure import analyse

    jc = np.zeros((0, 3))
    je = np.array([[1.0, 0.0, 0.0], [0.0, 1e-5, 0.0]])
    an = analyse(jc, je, np.array([2]), 1e-9)
    assert (an.mobility, an.idle, an.dof) == (3, 0, 3)
    assert an.near_idle == pytest.approx((1e-5,))
    an = analyse(jc, je, np.array([2]), 1e-4)
    assert (an.idle, an.dof, an.near_idle) == (1, 2, ())
