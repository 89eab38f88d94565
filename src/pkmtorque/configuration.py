"""Joints and configurations: Pinocchio's q vector <-> ``{joint: value}`` mappings.

Seeds in a mechanism file, JSON output and the viewer all speak in joint names and friendly
values (an angle for a continuous joint, roll-pitch-yaw for a spherical one); Pinocchio speaks
in configuration vectors on its Lie groups (``(cos, sin)`` pairs, unit quaternions). This module
converts between the two and checks configurations: shape, finiteness, unit norms, and the
URDF position limits of 1-DOF joints. Pinocchio only: no mechanism file, no spec (a spec's
seed becomes a configuration in :func:`pkmtorque.model.config_from_mapping`, which places
errors at the file's lines).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import (
    InputError,
    KinematicsError,
    NameNotFound,
    ShapeError,
    as_float_array,
    require_finite,
)

__all__ = [
    "joint_names",
    "joint_id",
    "joint_value",
    "joint_kind",
    "unit_blocks",
    "set_joint",
    "config_to_mapping",
    "position_limits",
    "check_configuration",
    "check_position_limits",
    "JointLimit",
    "UNLIMITED",
]


def joint_names(model: pin.Model) -> list[str]:
    """The model's joint names, without the universe."""
    return list(model.names[1:])


def joint_id(model: pin.Model, name: str, where: str = "", **fields: Any) -> int:
    """The id of a joint by name, or NameNotFound (with the ``fields`` of
    :class:`~pkmtorque.errors.PkmError`: ``key=``, ``location=``)."""
    if not model.existJointName(name):
        raise NameNotFound("joint", name, joint_names(model), where, **fields)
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


def set_joint(
    model: pin.Model, q: np.ndarray, name: str, value: Any, *, key: str | None = None
) -> None:
    """Write one joint's value into q (in place), accepting the friendly forms.

    Args:
        model: the model.
        q: the configuration to write into.
        name: the joint.
        value: its value: one number per 1-DOF joint (an angle for a continuous joint), a
            quaternion (x y z w) or roll-pitch-yaw for a spherical joint, ``[x, y, z, qx, qy,
            qz, qw]`` or ``[x, y, z, roll, pitch, yaw]`` for a floating one.
        key: what the value is called in messages (``seed.A``).

    Raises:
        NameNotFound: unknown joint.
        InputError: a value of the wrong length, or a zero quaternion.
    """
    jid = joint_id(model, name, key=key)
    jm = model.joints[jid]
    kind = joint_kind(jm)
    try:
        vals = np.atleast_1d(as_float_array(value, key or name)).ravel()
    except InputError:
        raise InputError(f"joint '{name}' takes numbers, got {value!r}", key=key) from None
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
        raise InputError(f"joint '{name}' takes {expected}, got {vals.size}", key=key)
    # normalise a quaternion or (cos, sin) pair given by hand
    for jname, sl in unit_blocks(model):
        if jname == name:
            norm = np.linalg.norm(q[sl])
            if norm < 1e-9:
                what = "quaternion" if sl.stop - sl.start == 4 else "pair"
                raise InputError(f"joint '{name}': zero {what}", key=key)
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


def check_configuration(
    model: pin.Model, q: Any, blocks: list[tuple[str, slice]] | None = None
) -> np.ndarray:
    """Validate configurations: shape (nq,) or (N, nq), finite, unit quaternions and unit
    (cos, sin) pairs (to 1e-6: Pinocchio assumes them normalised).

    Args:
        blocks: the model's :func:`unit_blocks` (computed when not given).

    Raises:
        ShapeError: naming the joint and the sample.
    """
    q = as_float_array(q, "configuration")
    if q.shape[-1:] != (model.nq,) or q.ndim not in (1, 2):
        raise ShapeError(
            f"expected a configuration of {model.nq} values (or an (N, {model.nq}) array), "
            f"got shape {q.shape}",
            key="configuration",
        )
    require_finite(q, "configuration")
    for name, sl in unit_blocks(model) if blocks is None else blocks:
        norm = np.atleast_1d(np.linalg.norm(q[..., sl], axis=-1))
        bad = np.flatnonzero(np.abs(norm - 1.0) > 1e-6)
        if bad.size:
            k = int(bad[0])
            what = "quaternion" if sl.stop - sl.start == 4 else "(cos, sin) pair"
            at = f" at sample {k}" if q.ndim == 2 else ""
            raise ShapeError(
                f"the {what} of joint '{name}' has norm {norm[k]:.6g}{at}, not 1",
                key="configuration",
            )
    return q


@dataclass(frozen=True)
class JointLimit:
    """The position limits of a 1-DOF joint.

    Attributes:
        name: the joint.
        iq: its index in q.
        lower, upper: the limits [rad or m].
    """

    name: str
    iq: int
    lower: float
    upper: float


#: a bound beyond this magnitude means none (Pinocchio's default is the largest double)
UNLIMITED = 1e10


def position_limits(model: pin.Model) -> list[JointLimit]:
    """The position limits of the model's 1-DOF joints; a pair with lower >= upper (as some
    exporters write for unlimited joints) means none, and so does a bound beyond
    :data:`UNLIMITED` (Pinocchio's default for a joint without limits is the largest double)."""
    out = []
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        if jm.nq != 1 or jm.nv != 1:
            continue
        lo, hi = model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q]
        lo = float(lo) if abs(lo) < UNLIMITED else -np.inf
        hi = float(hi) if abs(hi) < UNLIMITED else np.inf
        if lo < hi and (np.isfinite(lo) or np.isfinite(hi)):
            out.append(JointLimit(model.names[jid], jm.idx_q, lo, hi))
    return out


def check_position_limits(
    limits: list[JointLimit],
    q: np.ndarray,
    what: str = "pose",
    location: str | None = None,
    source: str = "URDF",
) -> None:
    """Raise where a configuration (or (N, nq) batch) leaves a joint's position limits.

    Args:
        source: where the limits come from, for the message (``URDF``, ``MJCF``).

    Raises:
        KinematicsError: naming the joint, the value, the limits and the sample.
    """
    qs = np.atleast_2d(q)
    for lim in limits:
        col = qs[:, lim.iq]
        out = np.flatnonzero((col < lim.lower - 1e-9) | (col > lim.upper + 1e-9))
        if out.size:
            k = int(out[0])
            at = f" at sample {k}" if np.ndim(q) == 2 else ""
            gap = max(lim.lower - col[k], col[k] - lim.upper)
            raise KinematicsError(
                f"the {what}{at} needs joint '{lim.name}' = {col[k]:.6g}, "
                f"beyond its limits [{lim.lower:.6g}, {lim.upper:.6g}] ({source})",
                residual=float(gap),
                location=location,
            )
