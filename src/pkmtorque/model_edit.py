"""Edits of a spanning tree's Pinocchio model: Gepetto's joint conversions, locked joints.

**Joint conversions** are those of Gepetto's ``completeRobotLoader``
(example-parallel-robots, ``loader_tools.py``), applied to the URDF's joints named in a
``robot.yaml``'s ``joint_name`` / ``joint_type``:

- ``SPHERICAL``: the joint becomes a spherical joint at the same placement (its axis is
  dropped);
- ``UJOINT_AB`` (``A``, ``B`` two of ``X Y Z``, e.g. ``UJOINT_XY``, ``UJOINT_ZY``): a
  universal joint, two revolute joints about the joint frame's axes ``A`` then ``B``, named
  ``<joint>_A`` and ``<joint>_B`` (the joint's own name disappears; the body and the frames it
  carried move to ``<joint>_B``);
- ``FIXED``: the joint is locked at zero (its frames stay, as fixed frames).

Unconverted joints keep their URDF limits (Gepetto's loader drops every limit; pkmtorque keeps
the file's). **Locked joints** (``locked: {joint: value}`` in a mechanism file) are removed
with Pinocchio's reduced model (``pin.buildReducedModel``) at the given values.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pinocchio as pin

from .configuration import set_joint

__all__ = ["convert_joints", "lock_joints"]

_AXIS_JOINT = {"X": pin.JointModelRX, "Y": pin.JointModelRY, "Z": pin.JointModelRZ}


def convert_joints(model: pin.Model, conversions: Mapping[str, str]) -> pin.Model:
    """A copy of ``model`` with joints converted as Gepetto's loader converts them.

    Args:
        model: the URDF's model.
        conversions: joint name -> a word of :data:`pkmtorque.spec.gepetto.CONVERSIONS`;
            every name must be a joint of the model (the spec reader warns about the others
            and drops them).

    Returns:
        The converted model (the same object when there is nothing to convert).
    """
    if not conversions:
        return model
    new = pin.Model()
    new.name = model.name
    renamed: dict[int, int] = {0: 0}  # old joint id -> new id of the joint carrying its body
    locked: list[str] = []
    for jid in range(1, model.njoints):
        name = model.names[jid]
        parent = renamed[model.parents[jid]]
        place = model.jointPlacements[jid]
        word = conversions.get(name)
        if word == "SPHERICAL":
            nid = new.addJoint(parent, pin.JointModelSpherical(), place, name)
        elif word is not None and word.startswith("UJOINT_"):
            a, b = word[-2], word[-1]
            first = new.addJoint(parent, _AXIS_JOINT[a](), place, f"{name}_{a}")
            nid = new.addJoint(first, _AXIS_JOINT[b](), pin.SE3.Identity(), f"{name}_{b}")
        else:
            nid = new.addJoint(parent, model.joints[jid], place, name)
            _copy_limits(model, jid, new, nid)
            if word == "FIXED":
                locked.append(name)
        new.appendBodyToJoint(nid, model.inertias[jid], pin.SE3.Identity())
        renamed[jid] = nid
    _copy_frames(model, new, renamed, conversions)
    if locked:
        new = lock_joints(new, {name: 0.0 for name in locked})
    return new


def _copy_limits(old: pin.Model, jid: int, new: pin.Model, nid: int) -> None:
    jo, jn = old.joints[jid], new.joints[nid]
    qo, qn = slice(jo.idx_q, jo.idx_q + jo.nq), slice(jn.idx_q, jn.idx_q + jn.nq)
    vo, vn = slice(jo.idx_v, jo.idx_v + jo.nv), slice(jn.idx_v, jn.idx_v + jn.nv)
    for attr, so, sn in (
        ("lowerPositionLimit", qo, qn),
        ("upperPositionLimit", qo, qn),
        ("lowerVelocityLimit", vo, vn),
        ("upperVelocityLimit", vo, vn),
        ("lowerEffortLimit", vo, vn),
        ("upperEffortLimit", vo, vn),
    ):
        if hasattr(old, attr):
            values = np.array(getattr(new, attr))
            values[sn] = np.asarray(getattr(old, attr))[so]
            setattr(new, attr, values)


def _copy_frames(
    old: pin.Model, new: pin.Model, renamed: dict[int, int], conversions: Mapping[str, str]
) -> None:
    """Every frame of ``old`` but the universe, on its joint's new id; a universal joint's
    own joint frame becomes the joint frames of its two revolute joints."""
    fids = {0: 0}
    for k in range(1, len(old.frames)):
        f = old.frames[k]
        word = conversions.get(f.name)
        if f.type == pin.FrameType.JOINT and word is not None and word.startswith("UJOINT_"):
            a, b = word[-2], word[-1]
            jb = new.getJointId(f"{f.name}_{b}")
            for axis, jid in ((a, new.parents[jb]), (b, jb)):
                new.addFrame(
                    pin.Frame(f"{f.name}_{axis}", jid, 0, pin.SE3.Identity(), f.type), False
                )
            fids[k] = new.getFrameId(f"{f.name}_{b}")
            continue
        parent = fids.get(f.parentFrame, 0)
        frame = pin.Frame(f.name, renamed[f.parentJoint], parent, f.placement, f.type, f.inertia)
        fids[k] = new.addFrame(frame, False)


def lock_joints(model: pin.Model, values: Mapping[str, Any], *, key: str = "locked") -> pin.Model:
    """The reduced model without the joints of ``values``, fixed at those values.

    Args:
        model: the model.
        values: joint name -> value in the friendly forms of
            :func:`~pkmtorque.configuration.set_joint` (an angle for a continuous joint).
        key: the key messages name (``locked``).

    Raises:
        NameNotFound: an unknown joint. InputError: a value the joint cannot take.
    """
    if not values:
        return model
    q = pin.neutral(model)
    ids = []
    for name, value in values.items():
        set_joint(model, q, str(name), value, key=f"{key}.{name}")
        ids.append(model.getJointId(str(name)))
    return pin.buildReducedModel(model, sorted(ids), q)
