"""Reading YAML with the line of every key, for messages located at ``file:line``.

:func:`read_yaml` reads with a safe loader whose mappings and lists remember their lines;
:func:`line_map` flattens those into dotted keys (``loops[0].frames[1]`` -> 14).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ..errors import MechanismFileError

__all__ = ["read_yaml", "line_map"]


class _LineDict(dict):
    """A mapping that remembers its own line and the line of each of its keys."""

    lines: dict
    line: int


class _LineList(list):
    """A list that remembers its own line and the line of each item."""

    lines: list
    line: int


class _LineLoader(yaml.SafeLoader):
    """A safe YAML loader that remembers the line of every mapping key and list item."""


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> dict:
    mapping = _LineDict(loader.construct_mapping(node, deep=True))
    mapping.lines = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if isinstance(key, (str, int, float)):
            mapping.lines[key] = key_node.start_mark.line + 1
    mapping.line = node.start_mark.line + 1
    return mapping


def _construct_sequence(loader: _LineLoader, node: yaml.SequenceNode) -> list:
    seq = _LineList(loader.construct_sequence(node, deep=True))
    seq.lines = [item.start_mark.line + 1 for item in node.value]
    seq.line = node.start_mark.line + 1
    return seq


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def read_yaml(path: str | Path) -> Any:
    """Read a YAML file, turning every failure into a :class:`MechanismFileError`.

    Mappings and lists come back as ``dict`` and ``list`` subclasses that remember their
    lines (read them with :func:`line_map`).

    Raises:
        MechanismFileError: no such file, a folder, unreadable text, or malformed YAML (with
            the line where the parser stopped).
    """
    path = Path(path)
    if not path.exists():
        raise MechanismFileError(path, "no such file")
    if path.is_dir():
        raise MechanismFileError(path, "is a folder, not a mechanism file")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MechanismFileError(path, f"cannot read: {exc}") from None
    try:
        return yaml.load(text, Loader=_LineLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        line = mark.line + 1 if mark is not None else None
        raise MechanismFileError(path, f"malformed YAML: {problem}", line) from None


def line_map(data: Any) -> dict[str, int]:
    """Dotted key -> line, for everything :func:`read_yaml` read (empty for plain data).

    A mapping's keys give ``a.b``, a list's items ``a[0]``; a mapping or list also maps its own
    key to the line where its value starts, unless the key's own line is known.
    """
    out: dict[str, int] = {}
    _collect(data, "", out)
    return out


def _collect(obj: Any, prefix: str, out: dict[str, int]) -> None:
    if isinstance(obj, _LineDict):
        if prefix:
            out.setdefault(prefix, obj.line)
        for key, value in obj.items():
            dotted = f"{prefix}.{key}" if prefix else str(key)
            if key in obj.lines:
                out[dotted] = obj.lines[key]
            _collect(value, dotted, out)
    elif isinstance(obj, _LineList):
        if prefix:
            out.setdefault(prefix, obj.line)
        for k, value in enumerate(obj):
            dotted = f"{prefix}[{k}]"
            out[dotted] = obj.lines[k]
            _collect(value, dotted, out)
