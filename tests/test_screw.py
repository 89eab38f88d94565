"""Screw theory: Table I and reciprocal screws agree with the numerical j; check()."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pkmtorque as pk
from pkmtorque import screw


@pytest.mark.parametrize("name", ["2rrr", "3rrr", "4rrr"])
def test_reciprocal_screw_j_equals_numerical_j(name):
    mech = pk.load(name)
    res = screw.check(mech, "reciprocal", samples=15)
    assert res.skipped == 0 and len(res.errors) == 15
    assert res.max_rel_error < 1e-9


def test_legs_of_the_2rrr(rrr2):
    legs = screw.legs(rrr2)
    names = [[rrr2.model.names[j] for j in leg.joints] for leg in legs]
    assert names == [["A", "E", "C"], ["B", "F"]]
    assert legs[1].loop.name == "D"


def test_table_1_singular_arm_raises():
    theta = np.array([1.0, 0.0, 0.3, 2.0, -1.0, 0.5])  # theta2 = 0: p1 = p2 = 0 (Fig. 2 a)
    with pytest.raises(pk.SingularityError, match="moment arm"):
        screw.choi_2rrr_jacobian(theta)


def test_user_function_is_checked_and_a_wrong_one_is_caught(rrr2):
    good = screw.check(rrr2, lambda q: screw.choi_2rrr_from_q(rrr2, q), samples=5)
    assert good.max_rel_error < 1e-12

    def wrong(q):  # a sign slip in one column, as happens with the tabulated alpha_2
        j = screw.choi_2rrr_from_q(rrr2, q)
        j[:, 1] *= -1
        return j

    bad = screw.check(rrr2, wrong, samples=5)
    assert bad.max_rel_error > 0.1
    with pytest.raises(pk.InputError, match="shape"):
        screw.check(rrr2, lambda q: np.zeros((2, 2)), samples=2)
    with pytest.raises(pk.NameNotFound, match="valid: reciprocal, choi2rrr"):
        screw.check(rrr2, "plucker")


def test_not_serial_legs_is_a_clear_error(rrr2):
    from pkmtorque.mechanism import Mechanism

    # an end-effector at the left forearm's tip, driven by A and E (the bar and the right arm
    # then swing idle about C): loop D touches neither it nor its body
    model = pin.Model(rrr2.model)
    c = model.getJointId("C")
    model.addFrame(
        pin.Frame("fore_l_tip", model.parents[c], 0, model.jointPlacements[c], pin.OP_FRAME)
    )
    m = Mechanism(model, rrr2.loops, ["A", "E"], "fore_l_tip", ("x", "y"), rrr2.q0, name="arm")
    assert (m.dof, m.idle) == (2, 1)
    with pytest.raises(pk.InputError, match="neither on the end-effector body"):
        screw.reciprocal_jacobian(m, m.q0)
