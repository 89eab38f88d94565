"""The file formats: every kind of mechanism file, read into one :class:`MechanismSpec`.

- :mod:`.schema`: the dataclasses (:class:`MechanismSpec`, loops, frames, end-effector) and
  the task coordinates; a spec locates its own errors at ``file:line``.
- :mod:`.yaml_io`: the safe YAML reader that remembers the line of every key.
- :mod:`.parse` and :mod:`.sections`: the pkmtorque YAML, validated section by section.
- :mod:`.gepetto`: Gepetto's ``robot.yaml`` (example-parallel-robots).
- :mod:`.mjcf`: MJCF with ``<equality>`` loop closures (parsed through Pinocchio).
- :mod:`.bundled`: the bundled mechanisms and bare names such as ``2rrr``.
- :mod:`.urdf`: a URDF checked as XML before Pinocchio reads it; :mod:`.compose`: several
  URDFs composed into one (``urdf:`` as a list of parts), :mod:`.packages`: ``package://``
  URLs; :mod:`.xmltree`: XML with lines, native parsers' standard error captured.
- :mod:`.xacro`: a ``urdf:`` that names a xacro file, expanded with its arguments.

:func:`read_any` looks at a file and picks the reader. Nothing here builds a mechanism:
:mod:`pkmtorque.model` turns a spec into a Pinocchio model.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import InputError, MechanismFileError
from .bundled import bundled_dir, bundled_names, resolve_path
from .compose import Composition, compose_urdf
from .gepetto import parse_gepetto
from .mjcf import build_mjcf_tree, read_mjcf
from .parse import load_spec, parse_spec
from .schema import (
    LOOP_TYPES,
    TASK_COORDINATES,
    EndEffectorSpec,
    FrameDecl,
    LoopSpec,
    MechanismSpec,
    UrdfPart,
    parse_task,
)
from .urdf import UrdfTree, read_urdf
from .xacro import XacroModel, is_xacro
from .yaml_io import line_map, read_yaml

__all__ = [
    "read_any",
    "MechanismSpec",
    "LoopSpec",
    "FrameDecl",
    "EndEffectorSpec",
    "UrdfPart",
    "TASK_COORDINATES",
    "LOOP_TYPES",
    "parse_task",
    "read_yaml",
    "line_map",
    "parse_spec",
    "load_spec",
    "parse_gepetto",
    "read_mjcf",
    "build_mjcf_tree",
    "bundled_dir",
    "bundled_names",
    "resolve_path",
    "compose_urdf",
    "Composition",
    "read_urdf",
    "UrdfTree",
    "XacroModel",
    "is_xacro",
]

#: file suffixes read as YAML (pkmtorque's format, or Gepetto's) and as MJCF
YAML_SUFFIXES = (".yaml", ".yml")
MJCF_SUFFIXES = (".xml", ".mjcf")


def read_any(
    path: str | Path,
    args: Mapping[str, Any] | None = None,
    packages: Mapping[str, str | Path] | None = None,
) -> MechanismSpec:
    """Read a mechanism file of any supported kind.

    - ``*.yaml`` / ``*.yml`` with ``closed_loop``: Gepetto's convention (its URDF beside it,
      ``robot.urdf`` or the one ``urdf:`` names).
    - other ``*.yaml`` / ``*.yml``: the pkmtorque format (its ``urdf:`` may be a xacro file).
    - ``*.xml`` / ``*.mjcf``: MJCF with ``equality`` constraints.

    Args:
        path: the file.
        args: xacro arguments (name -> value) over the file's ``args:``: only for a pkmtorque
            YAML whose ``urdf:`` is a xacro file (:mod:`.xacro`).
        packages: package name -> folder for the xacro file's ``$(find PKG)``.

    Raises:
        MechanismFileError: a URDF or xacro file alone (it has no loops or actuators), an
            unknown suffix, or whatever the chosen reader refuses.
        InputError: ``args`` for a file that takes none (key ``args``).
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if args and suffix not in YAML_SUFFIXES:
        raise InputError(
            "arguments are for a mechanism YAML whose urdf: is a xacro file",
            key="args",
            location=str(path),
        )
    if suffix in MJCF_SUFFIXES:
        return read_mjcf(path)
    if is_xacro(path):
        raise MechanismFileError(
            path,
            "a xacro file alone has no loops or actuators: give the YAML sidecar that "
            "names it (urdf: robot.urdf.xacro)",
        )
    if suffix == ".urdf":
        raise MechanismFileError(
            path,
            "a URDF alone has no loops or actuators: give the YAML "
            "sidecar that names it (urdf: robot.urdf)",
        )
    if suffix not in YAML_SUFFIXES:
        raise MechanismFileError(
            path,
            f"unknown file kind '{suffix or '(none)'}' (valid: .yaml, .yml, .xml)",
            value=suffix,
            valid=[*YAML_SUFFIXES, *MJCF_SUFFIXES],
        )
    data = read_yaml(path)
    if isinstance(data, dict) and "closed_loop" in data:
        if args:
            raise InputError(
                "arguments are for a pkmtorque YAML whose urdf: is a xacro file, not for "
                "Gepetto's robot.yaml",
                key="args",
                location=str(path),
            )
        return parse_gepetto(data, path)
    return parse_spec(data, path, args, packages)
