"""From a :class:`MechanismSpec` to a Pinocchio model: the spanning tree, declared frames, loops.

Also the seed of a spec as a configuration (:func:`config_from_mapping`); the conversions
between joint names and q that do not need a spec are in :mod:`pkmtorque.configuration`. Names that
only the model can check (frames, joints) raise errors located at the spec's key and line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .configuration import joint_names, set_joint
from .errors import InputError, MechanismFileError, NameNotFound
from .loops import LoopConstraint, make_loop
from .model_edit import convert_joints, lock_joints
from .seeding import base_configuration
from .spec.compose import compose_urdf
from .spec.mjcf import build_mjcf_tree
from .spec.schema import FrameDecl, MechanismSpec
from .spec.urdf import check_urdf, read_urdf
from .spec.xmltree import parse_xml, quiet_stderr

__all__ = [
    "build_model",
    "build_tree",
    "add_frames",
    "frame_id",
    "frame_names",
    "make_loops",
    "config_from_mapping",
    "seed_configuration",
]


def _pin_urdf(source: str, where: Path, *, xml: bool = False) -> pin.Model:
    """Pinocchio's URDF parser, its standard error captured (urdfdom prints ``Error:``
    reports there before raising): its first report becomes the message."""
    with quiet_stderr() as captured:
        try:
            return pin.buildModelFromXML(source) if xml else pin.buildModelFromUrdf(source)
        except (ValueError, RuntimeError) as exc:
            error = exc
    detail = captured.first_error() or str(error).strip().splitlines()[0]
    raise MechanismFileError(where, f"invalid URDF (Pinocchio's parser): {detail}") from None


def build_tree(path: str | Path, fmt: str = "urdf", xml: str | None = None) -> pin.Model:
    """Parse a URDF (or MJCF) spanning tree into a ``pin.Model``.

    A URDF is checked as XML first (:func:`pkmtorque.spec.urdf.read_urdf`: one tree, names,
    numbers, axes), so that every fault is one line naming the culprit.

    Raises:
        MechanismFileError: the file is missing or malformed (with the line when known).
    """
    path = Path(path)
    if fmt == "mjcf":
        return build_mjcf_tree(path)
    if fmt != "urdf":
        raise MechanismFileError(path, f"unknown model format '{fmt}' (valid: urdf, mjcf)")
    read_urdf(path)
    return _pin_urdf(str(path), path)


def _spanning_tree(spec: MechanismSpec) -> tuple[pin.Model, dict[str, str]]:
    """The spec's tree as a model, and its mimic joints (joint -> the joint it follows)."""
    if spec.parts:
        comp = compose_urdf(spec)
        return _pin_urdf(comp.xml, spec.model_file, xml=True), comp.mimic_joints
    if spec.model_format == "mjcf":
        return build_mjcf_tree(spec.model_file), {}
    if spec.model_format != "urdf":
        raise MechanismFileError(
            spec.model_file, f"unknown model format '{spec.model_format}' (valid: urdf, mjcf)"
        )
    if spec.xacro is not None:  # an expanded xacro file: its text, named by the file
        tree = check_urdf(parse_xml(spec.model_file, text=spec.xacro.xml))
        return _pin_urdf(spec.xacro.xml, spec.model_file, xml=True), tree.mimic_joints
    tree = read_urdf(spec.model_file)
    return _pin_urdf(str(spec.model_file), spec.model_file), tree.mimic_joints


def _lock(model: pin.Model, spec: MechanismSpec, mimic: dict[str, str]) -> pin.Model:
    """Remove the ``locked`` joints; a mimic joint left unlocked is refused."""
    free = [m for m in mimic if m not in spec.locked]
    if free:
        joint = free[0]
        key = "urdf[0]" if spec.parts else "urdf"
        raise spec.error(
            key,
            f"joint '{joint}' is a mimic joint (it follows '{mimic[joint]}'): pkmtorque does "
            f"not couple joints; lock it (locked: {{{joint}: 0.0}}) or model the coupling as "
            "a loop",
            value=joint,
        )
    for name in spec.locked:
        if not model.existJointName(name):
            exc = NameNotFound("joint", name, joint_names(model), key=f"locked.{name}")
            raise spec.restate(exc, f"locked.{name}") from None
    try:
        return lock_joints(model, spec.locked)
    except InputError as exc:
        raise spec.error(exc.key or "locked", exc.detail) from None


def frame_names(model: pin.Model) -> list[str]:
    """Every frame a user may name: links, declared frames, fixed links; joints last."""
    primary, joints = [], []
    for f in model.frames:
        if f.name == "universe":
            continue
        (joints if f.type == pin.FrameType.JOINT else primary).append(f.name)
    return list(dict.fromkeys(primary + joints))


def frame_id(model: pin.Model, name: str, where: str = "", **fields) -> int:
    """The id of a frame by name (a link's BODY frame first), or NameNotFound (with the
    ``fields`` of :class:`~pkmtorque.errors.PkmError`: ``key=``, ``location=``)."""
    if not model.existFrame(name):
        raise NameNotFound("frame", name, frame_names(model), where, **fields)
    for ftype in (
        pin.FrameType.BODY,
        pin.FrameType.OP_FRAME,
        pin.FrameType.FIXED_JOINT,
        pin.FrameType.JOINT,
    ):
        if model.existFrame(name, ftype):
            return model.getFrameId(name, ftype)
    return model.getFrameId(name)


def add_frames(model: pin.Model, frames: list[FrameDecl], spec: MechanismSpec | None = None):
    """Add declared frames (fixed to a link or to another frame) as OP_FRAMEs.

    Raises:
        NameNotFound: an unknown parent, located at ``frames[k].parent`` of ``spec``.
        MechanismFileError: a frame name the model already has.
    """
    for k, fr in enumerate(frames):
        if model.existFrame(fr.name):
            raise (
                spec.error(f"frames[{k}].name", f"frame '{fr.name}' already exists in the model")
                if spec
                else MechanismFileError("<frames>", f"frame '{fr.name}' already exists")
            )
        try:
            pid = frame_id(model, fr.parent)
        except NameNotFound as exc:
            if spec is None:
                raise
            raise spec.restate(exc, f"frames[{k}].parent") from None
        parent = model.frames[pid]
        local = pin.SE3(pin.rpy.rpyToMatrix(*fr.rpy), np.array(fr.xyz, dtype=float))
        model.addFrame(
            pin.Frame(
                fr.name, parent.parentJoint, pid, parent.placement * local, pin.FrameType.OP_FRAME
            )
        )


def make_loops(model: pin.Model, spec: MechanismSpec) -> list[LoopConstraint]:
    """The loop constraints of a spec, with their frames resolved."""
    loops = []
    for k, lp in enumerate(spec.loops):
        fids = tuple(
            _loop_frame(model, spec, f"loops[{k}].frames[{i}]", f) for i, f in enumerate(lp.frames)
        )
        if model.frames[fids[0]].parentJoint == model.frames[fids[1]].parentJoint:
            raise spec.error(
                f"loops[{k}].frames",
                f"loop '{lp.name}': frames '{lp.frames[0]}' "
                f"and '{lp.frames[1]}' are on the same body, so the loop closes "
                "nothing",
            )
        loops.append(make_loop(lp.type, lp.name, lp.frames, fids))  # type: ignore[arg-type]
    return loops


def _loop_frame(model: pin.Model, spec: MechanismSpec, key: str, name: str) -> int:
    try:
        return frame_id(model, name)
    except NameNotFound as exc:
        raise spec.restate(exc, key) from None


def config_from_mapping(
    model: pin.Model,
    values: dict[str, Any],
    base: np.ndarray | None = None,
    spec: MechanismSpec | None = None,
) -> np.ndarray:
    """A configuration from joint name -> value (others from ``base``, else neutral).

    Raises:
        NameNotFound, MechanismFileError: an unknown joint or a bad value, located at
            ``seed.<joint>`` of ``spec`` when one is given.
    """
    q = pin.neutral(model) if base is None else np.array(base, dtype=float)
    for name, value in values.items():
        key = f"seed.{name}"
        try:
            set_joint(model, q, str(name), value, key=key)
        except NameNotFound as exc:
            raise (exc if spec is None else spec.restate(exc, key)) from None
        except InputError as exc:
            raise (exc if spec is None else spec.error(key, exc.detail)) from None
    return q


def seed_configuration(
    model: pin.Model, spec: MechanismSpec, override: dict[str, Any] | None = None
) -> np.ndarray:
    """The seed of a spec: its ``seed:`` values, then ``override``'s (from the API), over a
    base (an MJCF keyframe when one is named, else the file's ``qpos0``, else neutral).

    Raises:
        NameNotFound, MechanismFileError, InputError: an unknown joint or keyframe, a bad
            value, or a locked joint given a seed; located at ``seed.<joint>``.
    """
    if override is not None and not isinstance(override, dict):
        raise InputError(f"expected a mapping joint -> value, got {override!r:.60}", key="seed")
    override = dict(override or {})
    keyframe = override.pop("keyframe", None) or spec.keyframe
    for name in [*spec.seed, *override]:
        if name in spec.locked:
            raise InputError(
                f"joint '{name}' is locked (locked: {{{name}: {spec.locked[name]}}}): it takes "
                "no seed",
                key=f"seed.{name}",
                location=spec.location(f"seed.{name}") if name in spec.seed else spec.name,
            )
    try:
        base = base_configuration(model, keyframe)
    except InputError as exc:
        in_file = keyframe == spec.keyframe and spec.keyframe is not None
        raise (
            spec.restate(exc, "seed.keyframe") if in_file else exc.restated(location=spec.name)
        ) from None
    q = config_from_mapping(model, spec.seed, base, spec)
    try:
        return config_from_mapping(model, override, q)
    except InputError as exc:
        raise exc.restated(location=spec.name) from None


def build_model(spec: MechanismSpec) -> tuple[pin.Model, list[LoopConstraint]]:
    """The spanning tree of a description (one URDF, URDF parts composed, or MJCF), with
    Gepetto's joint conversions applied, the locked joints removed, the declared frames added,
    and its loops."""
    model, mimic = _spanning_tree(spec)
    model = convert_joints(model, spec.conversions)
    model = _lock(model, spec, mimic)
    add_frames(model, spec.frames, spec)
    return model, make_loops(model, spec)
