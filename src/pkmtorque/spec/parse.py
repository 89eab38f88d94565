"""The pkmtorque mechanism file: a YAML sidecar next to a URDF (or MJCF) spanning tree.

:func:`load_spec` reads and validates one into a :class:`~.schema.MechanismSpec`; the
top-level checks and the spanning tree's file are here, each section's validator in
:mod:`.sections`. Every error names the file and, where the YAML parser knows it, the line.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import format_choices
from . import sections
from .compose import parse_parts
from .packages import path_kind
from .schema import MechanismSpec
from .xacro import spec_xacro
from .yaml_io import line_map, read_yaml

__all__ = ["TOP_KEYS", "MODEL_FORMATS", "parse_spec", "load_spec"]

#: the top-level keys of a pkmtorque mechanism file
TOP_KEYS = (
    "name",
    "urdf",
    "mjcf",
    "loops",
    "actuated",
    "end_effector",
    "seed",
    "locked",
    "frames",
    "limits",
    "rank_tol",
    "study",
    "gravity",
    "description",
    "args",
)
#: the keys that name the spanning tree's file, which is its format
MODEL_FORMATS = ("urdf", "mjcf")


def parse_spec(
    data: Any,
    path: str | Path | None = None,
    args: Mapping[str, Any] | None = None,
    packages: Mapping[str, str | Path] | None = None,
) -> MechanismSpec:
    """Validate a mechanism mapping (as read from YAML) into a :class:`MechanismSpec`.

    Args:
        data: the mapping.
        path: the file it came from; relative model paths resolve against its folder.
        args: xacro arguments over the file's ``args:`` (the model file must be a xacro
            file, :mod:`.xacro`).
        packages: package name -> folder for a xacro file's ``$(find PKG)``.

    Raises:
        MechanismFileError: naming the key, its line and what was expected.
    """
    path = Path(path) if path is not None else None
    lines = line_map(data)
    probe = MechanismSpec(name="", model_file=Path(), path=path, lines=lines)
    _check_top(probe, data)
    base = path.parent if path is not None else Path.cwd()
    parts = ()
    if isinstance(data.get("urdf"), list):
        if "mjcf" in data:
            raise probe.error("mjcf", "give either 'urdf' or 'mjcf', not both")
        parts = parse_parts(probe, data["urdf"], base)
        fmt, model_file = "urdf", parts[0].file
    else:
        fmt, model_file = _model_file(probe, data, base)
    name = str(data.get("name") or (path.stem if path is not None else model_file.stem))
    spec = MechanismSpec(
        name=name,
        model_file=model_file,
        path=path,
        lines=lines,
        model_format=fmt,
        parts=parts,
        description=str(data.get("description") or ""),
    )
    spec.xacro = spec_xacro(spec, data.get("args"), args, packages)
    spec.frames = sections.parse_frames(spec, data.get("frames"))
    spec.loops = sections.parse_loops(spec, data.get("loops"))
    spec.actuated = sections.parse_actuated(spec, data.get("actuated"))
    spec.end_effectors = sections.parse_end_effector(spec, data.get("end_effector"))
    spec.seed, spec.keyframe = sections.parse_seed(spec, data.get("seed"))
    spec.locked = sections.parse_locked(spec, data.get("locked"))
    spec.rank_tol = sections.parse_rank_tol(spec, data.get("rank_tol"))
    spec.limits = sections.parse_limits(spec, data.get("limits"), spec.actuated)
    spec.study = sections.parse_study(spec, data.get("study"))
    spec.gravity = sections.parse_gravity(spec, data.get("gravity"))
    return spec


def load_spec(path: str | Path, args: Mapping[str, Any] | None = None) -> MechanismSpec:
    """Read and validate a pkmtorque mechanism YAML file (``args``: xacro arguments)."""
    path = Path(path)
    return parse_spec(read_yaml(path), path, args)


def _check_top(probe: MechanismSpec, data: Any) -> None:
    """A mapping whose keys are all :data:`TOP_KEYS`."""
    if not isinstance(data, dict):
        raise probe.error("(top)", "expected a mapping with keys " + ", ".join(TOP_KEYS[:6]))
    for key in data:
        if key not in TOP_KEYS:
            raise probe.error(
                str(key),
                f"unknown key '{key}' ({format_choices(key, TOP_KEYS)})",
                value=key,
                valid=TOP_KEYS,
            )


def _model_file(probe: MechanismSpec, data: dict, base: Path) -> tuple[str, Path]:
    """The spanning tree's format and existing file (``urdf:`` or ``mjcf:``, one of them)."""
    if all(k in data for k in MODEL_FORMATS):
        raise probe.error("mjcf", "give either 'urdf' or 'mjcf', not both")
    fmt = "mjcf" if "mjcf" in data else "urdf"
    if fmt not in data:
        raise probe.error("urdf", "missing: the spanning tree's file ('urdf: robot.urdf')")
    model_file = base / sections.as_name(probe, fmt, data[fmt])
    kind = path_kind(model_file)
    if kind == "missing":
        raise probe.error(fmt, f"no such file: {model_file}", value=str(model_file))
    if kind == "folder":
        raise probe.error(fmt, f"{model_file} is a folder, not a {fmt.upper()} file")
    if kind != "file":
        raise probe.error(fmt, f"cannot use {str(model_file)[:80]!r}: {kind}", value=data[fmt])
    return fmt, model_file
