"""The dynamics oracle of the tests: Pinocchio's constrained forward dynamics.

Built here from the mechanism's model and loop frames alone (not from pkmtorque.dynamics):
every point loop is a ``CONTACT_3D`` between its two frames, every frame loop a ``CONTACT_6D``,
and ``pin.constraintDynamics`` gives the acceleration and the contact forces of the tree under
given joint efforts. Note: ``pin.getConstraintsJacobian`` and ``constraintDynamics`` read and
write the data objects *inside* the ``StdVec_RigidConstraintData`` passed to them.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

LOCAL = pin.ReferenceFrame.LOCAL
TYPES = {"point": pin.ContactType.CONTACT_3D, "frame": pin.ContactType.CONTACT_6D}


class ConstrainedDynamics:
    """Forward dynamics of a mechanism's tree with its loops as rigid constraints."""

    def __init__(self, mech, gravity):
        self.mech = mech
        self.model = pin.Model(mech.model)  # a copy: its own gravity
        self.model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
        self.data = self.model.createData()
        self.models = pin.StdVec_RigidConstraintModel()
        for lp in mech.loops:
            fa, fb = self.model.frames[lp.fid_a], self.model.frames[lp.fid_b]
            cm = pin.RigidConstraintModel(
                TYPES[lp.type],
                self.model,
                fa.parentJoint,
                fa.placement,
                fb.parentJoint,
                fb.placement,
                LOCAL,
            )
            self.models.append(cm)
        self.datas = pin.StdVec_RigidConstraintData()
        for cm in self.models:
            self.datas.append(cm.createData())
        pin.initConstraintDynamics(self.model, self.data, self.models, self.datas)
        self.settings = pin.ProximalSettings(1e-14, 1e-10, 200)

    def acceleration(self, q, v, tau_full):
        """The tree acceleration (nv,) under generalised efforts tau_full (nv,)."""
        return np.array(
            pin.constraintDynamics(
                self.model, self.data, q, v, tau_full, self.models, self.datas, self.settings
            )
        )

    def forces(self):
        """The contact forces of the last call, stacked (nc,), in each constraint's frame."""
        return np.array(self.data.lambda_c)

    def constraint_jacobian(self, q):
        """Pinocchio's own constraint Jacobian at q (the contact placements updated first by
        each constraint's ``calc``: the Jacobian reads them from the data in the StdVec)."""
        pin.computeJointJacobians(self.model, self.data, q)
        for cm, cd in zip(self.models, self.datas):
            cm.calc(self.model, self.data, cd)
        return pin.getConstraintsJacobian(self.model, self.data, self.models, self.datas)


def generalised_efforts(mech, q, tau, wrench):
    """S^T tau - J_e^T w (nv,): the actuators' efforts and the reaction of the environment
    on the end-effector (it exerts w on the environment)."""
    out = np.zeros(mech.nv)
    out[mech.actuator_dofs] = tau
    return out - mech.task_jacobian(q).T @ np.asarray(wrench, dtype=float)
