"""Readers of mechanism files: pkmtorque YAML, Gepetto ``robot.yaml``, MJCF.

:func:`read_any` looks at a file and returns a :class:`~pkmtorque.description.MechanismSpec`.
"""

from __future__ import annotations

from pathlib import Path

from ..description import MechanismSpec, parse_spec, read_yaml
from ..errors import MechanismFileError

__all__ = ["read_any", "resolve_path", "bundled_dir", "bundled_names"]


def read_any(path: str | Path) -> MechanismSpec:
    """Read a mechanism file of any supported kind.

    - ``*.yaml`` / ``*.yml`` with ``closed_loop`` and ``name_mot``: Gepetto's convention
      (its URDF beside it, ``robot.urdf`` or the one ``urdf:`` names).
    - other ``*.yaml`` / ``*.yml``: the pkmtorque format.
    - ``*.xml`` / ``*.mjcf``: MJCF with ``equality`` constraints.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".xml", ".mjcf"):
        from .mjcf import read_mjcf

        return read_mjcf(path)
    if suffix in (".urdf",):
        raise MechanismFileError(
            path,
            "a URDF alone has no loops or actuators: give the YAML "
            "sidecar that names it (urdf: robot.urdf)",
        )
    if suffix not in (".yaml", ".yml"):
        raise MechanismFileError(
            path, f"unknown file kind '{suffix or '(none)'}' (valid: .yaml, .yml, .xml)"
        )
    data = read_yaml(path)
    if isinstance(data, dict) and "closed_loop" in data:
        from .gepetto import parse_gepetto

        return parse_gepetto(data, path)
    return parse_spec(data, path)


def bundled_dir() -> Path:
    """The folder of the bundled mechanisms (``urdf/`` in the source tree)."""
    from .. import models

    return Path(models.__file__).resolve().parent


def bundled_names() -> list[str]:
    return sorted(p.stem for p in bundled_dir().glob("*.yaml"))


def resolve_path(path: str | Path) -> Path:
    """A file path, or a bundled mechanism's YAML for a bare name like ``2rrr``."""
    if not isinstance(path, (str, Path)):
        raise MechanismFileError(repr(path), "expected a file path or a bundled name")
    if str(path).strip() == "":
        raise MechanismFileError(
            "''",
            "empty file name: give a mechanism file or a bundled name "
            f"({', '.join(bundled_names())})",
        )
    p = Path(path)
    if p.is_dir():
        found = sorted(x.name for x in p.glob("*.yaml")) + sorted(x.name for x in p.glob("*.xml"))
        hint = f" (it holds {', '.join(found[:6])})" if found else ""
        raise MechanismFileError(p, f"is a folder: give the mechanism's YAML or MJCF file{hint}")
    if p.exists():
        return p
    if p.suffix == "" and p.parent == Path("."):
        cand = bundled_dir() / f"{p.name}.yaml"
        if cand.exists():
            return cand
        raise MechanismFileError(
            p, f"no such file, nor a bundled mechanism (bundled: {', '.join(bundled_names())})"
        )
    raise MechanismFileError(p, "no such file")
