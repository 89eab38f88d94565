"""From a :class:`MechanismSpec` to a Pinocchio model: the spanning tree, declared frames, loops.

Also the seed of a spec as a configuration (:func:`config_from_mapping`); the conversions
between joint names and q that do not need a spec are in :mod:`pkmtorque.configuration`. Names that
only the model can check (frames, joints) raise errors located at the spec's key and line.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any
from xml.parsers import expat

import numpy as np
import pinocchio as pin

from .configuration import set_joint
from .errors import InputError, MechanismFileError, NameNotFound
from .loops import LoopConstraint, make_loop
from .spec.mjcf import build_mjcf_tree
from .spec.schema import FrameDecl, MechanismSpec

__all__ = [
    "build_model",
    "build_tree",
    "add_frames",
    "frame_id",
    "frame_names",
    "make_loops",
    "config_from_mapping",
]


def _check_xml(path: Path, xml: str | None = None) -> ET.Element:
    try:
        root = ET.parse(path).getroot() if xml is None else ET.fromstring(xml)
    except ET.ParseError as exc:
        line = exc.position[0] if getattr(exc, "position", None) else None
        problem = expat.ErrorString(exc.code)  # the parser's words, without its position
        raise MechanismFileError(path, f"malformed XML: {problem}", line) from None
    except OSError as exc:
        raise MechanismFileError(path, f"cannot read: {exc.strerror}") from None
    return root


def build_tree(path: str | Path, fmt: str = "urdf", xml: str | None = None) -> pin.Model:
    """Parse a URDF (or MJCF) spanning tree into a ``pin.Model``.

    Args:
        path: the file.
        fmt: ``"urdf"`` (or ``"mjcf"``).
        xml: the URDF text, when it is not the file's own (an expanded xacro file: ``path``
            then names it in messages).

    Raises:
        MechanismFileError: the file is missing or malformed (with the line when known).
    """
    path = Path(path)
    if xml is None and not path.exists():
        raise MechanismFileError(path, "no such file")
    root = _check_xml(path, xml)
    if fmt == "urdf":
        if root.tag != "robot":
            raise MechanismFileError(
                path, f"not a URDF: the root element is <{root.tag}>, expected <robot>"
            )
        for joint in root.iter("joint"):
            if joint.find("mimic") is not None:
                raise MechanismFileError(
                    path,
                    f"joint '{joint.get('name')}' is a mimic joint: not supported (model the "
                    "coupling as a loop, or make it an independent joint)",
                )
        try:
            return pin.buildModelFromUrdf(str(path)) if xml is None else pin.buildModelFromXML(xml)
        except (ValueError, RuntimeError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise MechanismFileError(path, f"invalid URDF: {first}") from None
    raise MechanismFileError(path, f"unknown model format '{fmt}' (valid: urdf, mjcf)")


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


def build_model(spec: MechanismSpec) -> tuple[pin.Model, list[LoopConstraint]]:
    """The spanning tree of a description (URDF or MJCF), its declared frames and its loops."""
    if spec.model_format == "mjcf":
        model = build_mjcf_tree(spec.model_file)
    else:
        xml = spec.xacro.xml if spec.xacro is not None else None
        model = build_tree(spec.model_file, spec.model_format, xml)
    add_frames(model, spec.frames, spec)
    return model, make_loops(model, spec)
