"""Reading YAML with the line of every key, for messages located at ``file:line``.

:func:`read_yaml` reads with a safe loader whose mappings and lists remember their lines;
:func:`line_map` flattens those into dotted keys (``loops[0].frames[1]`` -> 14).

The reader refuses what a mechanism file never needs and a hostile one could abuse, each with
one located line: a key given twice in one mapping (YAML would keep the last one silently),
nesting deeper than :data:`MAX_DEPTH`, aliases that expand beyond :data:`MAX_NODES` nodes (a
"billion laughs" file), and scalars that their explicit tag cannot hold (``!!float abc``,
``!!bool maybe``, ``!!timestamp 2001-99-99``).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ..errors import MechanismFileError

__all__ = ["MAX_DEPTH", "MAX_NODES", "read_yaml", "line_map"]

#: the deepest nesting of mappings and lists accepted (mechanism files need fewer than 10)
MAX_DEPTH = 64
#: the most nodes a document may hold once its aliases are expanded
MAX_NODES = 100_000


class _LineDict(dict):
    """A mapping that remembers its own line and the line of each of its keys."""

    lines: dict
    line: int


class _LineList(list):
    """A list that remembers its own line and the line of each item."""

    lines: list
    line: int


class _Refused(yaml.MarkedYAMLError):
    """A document the reader refuses (``problem`` says why, at ``problem_mark``)."""

    def __init__(self, problem: str, mark: yaml.Mark | None):
        super().__init__(problem=problem, problem_mark=mark)


class _LineLoader(yaml.SafeLoader):
    """A safe YAML loader that remembers the line of every mapping key and list item, and
    refuses duplicate keys, deep nesting, alias bombs and scalars their tag cannot hold."""

    def __init__(self, stream: str):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):  # noqa: D102 - PyYAML's hook
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Refused(
                    f"nested deeper than {MAX_DEPTH} levels", self.peek_event().start_mark
                )
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def compose_document(self):  # noqa: D102 - PyYAML's hook
        node = super().compose_document()
        _check_expansion(node)
        return node

    def construct_object(self, node, deep=False):  # noqa: D102 - PyYAML's hook
        try:
            return super().construct_object(node, deep=deep)
        except yaml.YAMLError:
            raise
        except (ValueError, KeyError, TypeError, OverflowError):
            # a tagged scalar its type cannot hold: PyYAML raises bare Python errors
            text = node.value if isinstance(node, yaml.ScalarNode) else ""
            tag = node.tag.rsplit(":", 1)[-1]
            raise _Refused(f"'{text}' is not a valid !!{tag}", node.start_mark) from None


def _check_expansion(root: yaml.Node | None) -> None:
    """Refuse a document whose aliases expand beyond :data:`MAX_NODES` nodes, or refer to a
    node that holds them (a recursive structure), counted without expanding anything: each
    distinct node's expanded size is computed once and shared by its aliases."""
    if root is None:
        return
    size: dict[int, int] = {}
    open_: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:  # iterative post-order over the distinct nodes
        node, done = stack.pop()
        if id(node) in size:
            continue
        if done:
            open_.discard(id(node))
            size[id(node)] = 1 + sum(size[id(c)] for c in _children(node))
            if size[id(node)] > MAX_NODES:
                raise _Refused(
                    f"the aliases (*name) expand to more than {MAX_NODES} nodes",
                    node.start_mark,
                )
            continue
        open_.add(id(node))
        stack.append((node, True))
        for child in _children(node):
            if id(child) in open_:
                raise _Refused("an alias (*name) refers to a node that holds it", child.start_mark)
            if id(child) not in size:
                stack.append((child, False))


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> dict:
    loader.flatten_mapping(node)  # merge keys (<<: *base) as the SafeLoader does
    mapping = _LineDict()
    mapping.lines = {}
    first: dict[Any, int] = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        line = key_node.start_mark.line + 1
        try:
            hash(key)
        except TypeError:
            raise _Refused("a mapping key must be a plain value", key_node.start_mark) from None
        if key in first:
            raise _Refused(
                f"key '{key}' is given twice in one mapping (lines {first[key]} and {line})",
                key_node.start_mark,
            )
        first[key] = line
        mapping[key] = loader.construct_object(value_node, deep=True)
        if isinstance(key, (str, int, float)):
            mapping.lines[key] = line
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
        MechanismFileError: no such file, a folder, unreadable text, malformed YAML, a key
            given twice, nesting or alias expansion beyond the limits, or a scalar its tag
            cannot hold (with the line where the parser stopped).
    """
    path = Path(path)
    try:
        if not path.exists():
            raise MechanismFileError(path, "no such file")
        if path.is_dir():
            raise MechanismFileError(path, "is a folder, not a mechanism file")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        why = getattr(exc, "strerror", None) or exc
        raise MechanismFileError(path, f"cannot read: {why}") from None
    try:
        return yaml.load(text, Loader=_LineLoader)  # noqa: S506 - a SafeLoader subclass
    except _Refused as exc:
        line = exc.problem_mark.line + 1 if exc.problem_mark is not None else None
        raise MechanismFileError(path, f"refused YAML: {exc.problem}", line) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        line = mark.line + 1 if mark is not None else None
        raise MechanismFileError(path, f"malformed YAML: {problem}", line) from None
    except RecursionError:  # belt and braces: MAX_DEPTH stops the composer before this
        raise MechanismFileError(path, "refused YAML: nested too deeply") from None


def line_map(data: Any) -> dict[str, int]:
    """Dotted key -> line, for everything :func:`read_yaml` read (empty for plain data).

    A mapping's keys give ``a.b``, a list's items ``a[0]``; a mapping or list also maps its own
    key to the line where its value starts, unless the key's own line is known. An object
    reached twice (through a YAML alias) is mapped at its first place only.
    """
    out: dict[str, int] = {}
    seen: set[int] = set()
    stack: list[tuple[Any, str]] = [(data, "")]
    while stack:
        obj, prefix = stack.pop()
        if not isinstance(obj, (_LineDict, _LineList)) or id(obj) in seen:
            continue
        seen.add(id(obj))
        if prefix:
            out.setdefault(prefix, obj.line)
        if isinstance(obj, _LineDict):
            for key, value in obj.items():
                dotted = f"{prefix}.{key}" if prefix else str(key)
                if key in obj.lines:
                    out[dotted] = obj.lines[key]
                stack.append((value, dotted))
        else:
            for k, value in enumerate(obj):
                dotted = f"{prefix}[{k}]"
                out[dotted] = obj.lines[k]
                stack.append((value, dotted))
    return out
