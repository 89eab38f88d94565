"""The bundled mechanisms (``2rrr``, ``3rrr``, ...) and the resolution of a bare name to one."""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from ..errors import MechanismFileError
from .packages import path_kind

__all__ = ["bundled_dir", "bundled_names", "resolve_path"]


def bundled_dir() -> Path:
    """The folder of the bundled mechanisms (``urdf/`` in the source tree, installed as the
    data package ``pkmtorque.models``)."""
    return Path(str(files("pkmtorque.models"))).resolve()


def bundled_names() -> list[str]:
    """The names of the bundled mechanisms, sorted (each is ``<name>.yaml`` there)."""
    return sorted(p.stem for p in bundled_dir().glob("*.yaml"))


def resolve_path(path: str | Path) -> Path:
    """A file path, or a bundled mechanism's YAML for a bare name like ``2rrr``.

    Raises:
        MechanismFileError: not a path, an empty name, a folder (naming the mechanism files
            it holds), or neither an existing file nor a bundled name (listing those).
    """
    if not isinstance(path, (str, Path)):
        raise MechanismFileError(repr(path), "expected a file path or a bundled name")
    if str(path).strip() == "":
        raise MechanismFileError(
            "''",
            "empty file name: give a mechanism file or a bundled name "
            f"({', '.join(bundled_names())})",
            valid=bundled_names(),
        )
    p = Path(path)
    kind = path_kind(p)
    if kind.startswith("unusable"):
        raise MechanismFileError(str(p)[:200] + ("..." if len(str(p)) > 200 else ""), kind)
    if kind == "folder":
        found = sorted(x.name for x in p.glob("*.yaml")) + sorted(x.name for x in p.glob("*.xml"))
        hint = f" (it holds {', '.join(found[:6])})" if found else ""
        raise MechanismFileError(
            p, f"is a folder: give the mechanism's YAML or MJCF file{hint}", valid=found
        )
    if kind == "file":
        return p
    if p.suffix == "" and p.parent == Path("."):
        cand = bundled_dir() / f"{p.name}.yaml"
        if cand.exists():
            return cand
        raise MechanismFileError(
            p,
            f"no such file, nor a bundled mechanism (bundled: {', '.join(bundled_names())})",
            value=p.name,
            valid=bundled_names(),
        )
    raise MechanismFileError(p, "no such file")
