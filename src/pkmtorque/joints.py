"""Joints and configurations: a joint-name mapping <-> Pinocchio's configuration vector q.

The small conversions every face of the library shares (seeds of a mechanism file, JSON
output, the viewer): which joint stores its value how, one joint's value read or written in
the friendly forms (an angle for a continuous joint, roll-pitch-yaw for a rotation), and a
whole configuration as joint name -> value. Pinocchio only: no mechanism file, no spec.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import MechanismFileError, NameNotFound

__all__ = [
    "joint_names",
    "joint_id",
    "joint_kind",
    "unit_blocks",
    "joint_value",
    "set_joint",
    "config_to_mapping",
]


def joint_names(model: pin.Model) -> list[str]:
    """The model's joint names, without the universe."""
    return [n for n in model.names[1:]]


def joint_id(model: pin.Model, name: str, where: str = "") -> int:
    """The id of a joint by name, or NameNotFound."""
    if not model.existJointName(name):
        raise NameNotFound("joint", name, joint_names(model), where)
    return model.getJointId(name)


def joint_kind(jm) -> str:
    """How a joint stores its configuration: ``scalar`` (nq = nv = 1), ``angle`` (a continuous
    revolute's (cos, sin)), ``free`` (x y z qx qy qz qw), ``spherical`` (qx qy qz qw),
    ``planar`` (x y cos sin) or ``other``."""
    short = jm.shortname()
    if jm.nq == 1 and jm.nv == 1:
        return "scalar"
    if jm.nq == 2 and jm.nv == 1:
        return "angle"
    if short == "JointModelFreeFlyer":
        return "free"
    if short in ("JointModelSpherical",):
        return "spherical"
    if short == "JointModelPlanar":
        return "planar"
    return "other"


def unit_blocks(model: pin.Model) -> list[tuple[str, slice]]:
    """(joint name, slice of q) of every quaternion and (cos, sin) pair: unit norm expected."""
    out = []
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        i, kind = jm.idx_q, joint_kind(jm)
        sl = {
            "angle": slice(i, i + 2),
            "free": slice(i + 3, i + 7),
            "spherical": slice(i, i + 4),
            "planar": slice(i + 2, i + 4),
        }.get(kind)
        if sl is not None:
            out.append((model.names[jid], sl))
    return out


def joint_value(model: pin.Model, jid: int, q: np.ndarray) -> float:
    """The scalar value of a 1-DOF joint [rad or m] (an angle for (cos, sin) joints)."""
    jm = model.joints[jid]
    if joint_kind(jm) == "angle":
        return math.atan2(q[jm.idx_q + 1], q[jm.idx_q])
    return float(q[jm.idx_q])


_FRIENDLY = {
    "angle": "one angle",
    "free": "7 values (x y z qx qy qz qw) or 6 (x y z roll pitch yaw)",
    "spherical": "4 values (qx qy qz qw) or 3 (roll pitch yaw)",
    "planar": "3 values (x y angle) or 4 (x y cos sin)",
}


def set_joint(model: pin.Model, q: np.ndarray, name: str, value: Any) -> None:
    """Write one joint's value into q (in place), accepting the friendly forms.

    Args:
        model: the model.
        q: the configuration to write into, (nq,).
        name: the joint.
        value: a number [rad or m] for a 1-DOF joint, else the joint's values in one of the
            forms of :func:`joint_kind` (roll-pitch-yaw for a rotation [rad] is accepted).

    Raises:
        NameNotFound: unknown joint.
        MechanismFileError: a value of the wrong length, or a zero quaternion (at
            ``<seed>``: a caller that knows the file restates it there).
    """
    jid = joint_id(model, name)
    jm = model.joints[jid]
    kind = joint_kind(jm)
    vals = np.atleast_1d(np.asarray(value, dtype=float))
    i = jm.idx_q
    if kind == "angle" and vals.size == 1:
        q[i : i + 2] = math.cos(vals[0]), math.sin(vals[0])
    elif kind == "free" and vals.size == 6:
        q[i : i + 3] = vals[:3]
        q[i + 3 : i + 7] = pin.Quaternion(pin.rpy.rpyToMatrix(*vals[3:])).coeffs()
    elif kind == "spherical" and vals.size == 3:
        q[i : i + 4] = pin.Quaternion(pin.rpy.rpyToMatrix(*vals)).coeffs()
    elif kind == "planar" and vals.size == 3:
        q[i : i + 4] = vals[0], vals[1], math.cos(vals[2]), math.sin(vals[2])
    elif vals.size == jm.nq:
        q[i : i + jm.nq] = vals
    else:
        expected = _FRIENDLY.get(kind, f"{jm.nq} value{'s' if jm.nq > 1 else ''}")
        raise MechanismFileError(
            "<seed>", f"joint '{name}' takes {expected}, got {vals.size}", value=value
        )
    # normalise a quaternion or (cos, sin) pair given by hand
    for jname, sl in unit_blocks(model):
        if jname == name:
            norm = np.linalg.norm(q[sl])
            if norm < 1e-9:
                raise MechanismFileError(
                    "<seed>",
                    f"joint '{name}': zero {'quaternion' if sl.stop - sl.start == 4 else 'pair'}",
                )
            q[sl] = q[sl] / norm


def config_to_mapping(model: pin.Model, q: np.ndarray) -> dict[str, float | list[float]]:
    """Joint name -> value: a float for 1-DOF joints (an angle for continuous ones), else the
    joint's raw configuration values as a list (quaternions as x y z w)."""
    out: dict[str, float | list[float]] = {}
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        name = model.names[jid]
        if jm.nv == 1:
            out[name] = joint_value(model, jid, q)
        elif jm.nq > 0:
            out[name] = [float(v) for v in q[jm.idx_q : jm.idx_q + jm.nq]]
    return out
