"""The walls of the house, checked on the source itself: no import cycle (function-level
imports count; type-only imports under ``if TYPE_CHECKING:`` do not run and do not count), no
module reading another object's private attributes, the distribution package free of
Pinocchio and of the mechanism, the core free of the faces, modules a newcomer can read."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src" / "pkmtorque"
FACES = ("pkmtorque.cli", "pkmtorque.viz", "pkmtorque.plots", "pkmtorque.studies")
FACES += ("pkmtorque.progress",)


def _modules() -> dict[str, Path]:
    out = {}
    for path in SRC.rglob("*.py"):
        parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_package(name: str) -> bool:
    return MODULES.get(name, Path()).name == "__init__.py"


def _type_checking_lines(tree: ast.AST) -> set[int]:
    lines = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for sub in node.body:
                for n in ast.walk(sub):
                    if hasattr(n, "lineno"):
                        lines.add(n.lineno)
    return lines


def _imports(name: str) -> set[str]:
    """The pkmtorque modules that importing ``name`` runs, directly."""
    path = MODULES[name]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    skip = _type_checking_lines(tree)
    package = name if _is_package(name) else name.rpartition(".")[0]
    targets: set[str] = set()
    for node in ast.walk(tree):
        if getattr(node, "lineno", None) in skip:
            continue
        if isinstance(node, ast.Import):
            targets.update(a.name for a in node.names if a.name.startswith("pkmtorque"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("pkmtorque"):
                continue
            for alias in node.names:
                sub = f"{mod}.{alias.name}"
                targets.add(sub if sub in MODULES else mod)
    out = set()
    for t in targets:
        while t not in MODULES and "." in t:
            t = t.rpartition(".")[0]
        # importing a.b.c runs the packages a.b and a first, unless they are the importer's
        # own ancestors (already being initialised when the importer runs)
        parts = t.split(".")
        for k in range(1, len(parts) + 1):
            head = ".".join(parts[:k])
            if head in MODULES and not (name == head or name.startswith(head + ".")):
                out.add(head)
    out.discard(name)
    return out


GRAPH = {name: _imports(name) for name in MODULES}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle():
    assert _cycles(GRAPH) == []


def _reach(start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for w in GRAPH.get(todo.pop(), ()):
            if w not in seen:
                seen.add(w)
                todo.append(w)
    return seen


def test_distribution_needs_neither_pinocchio_nor_the_mechanism():
    for name, path in MODULES.items():
        if not name.startswith("pkmtorque.distribution"):
            continue
        text = path.read_text(encoding="utf-8")
        assert "pinocchio" not in text.replace("no Pinocchio", ""), name
        reached = _reach(name)
        assert not {m for m in reached if not m.startswith("pkmtorque.distribution")} - {
            "pkmtorque.errors",
            "pkmtorque",
        }, (name, reached)


def test_the_core_never_imports_the_faces():
    core = [
        n
        for n in MODULES
        if not n.startswith(FACES) and n not in ("pkmtorque", "pkmtorque.__main__")
    ]
    for name in core:
        assert not any(m.startswith(FACES) for m in GRAPH[name]), name


def test_no_module_reads_another_objects_private_attributes():
    """``obj._name`` is allowed on ``self``/``cls`` and on the module's own classes' instances
    inside their methods only: here, anything but ``self._x``/``cls._x`` is flagged."""
    found = []
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        # other libraries' modules (argparse._SubParsersAction is their business)
        foreign = {
            (a.asname or a.name).split(".")[0]
            for n in ast.walk(tree)
            if isinstance(n, ast.Import)
            for a in n.names
            if not a.name.startswith("pkmtorque")
        }
        allowed = {"self", "cls"} | foreign
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Attribute)
                and node.attr.startswith("_")
                and not node.attr.startswith("__")
                and not (isinstance(node.value, ast.Name) and node.value.id in allowed)
            ):
                found.append(f"{name}:{node.lineno}: {ast.unparse(node)}")
    assert found == []


@pytest.mark.parametrize("name", sorted(MODULES))
def test_modules_a_newcomer_reads_in_one_sitting(name):
    lines = MODULES[name].read_text(encoding="utf-8").count("\n")
    assert lines <= 700, f"{name}: {lines} lines"


def test_every_package_is_installed():
    """A non-editable install ships exactly the packages pyproject.toml lists: every package
    of the source tree must be there (a missing one breaks only installed copies)."""
    import tomllib

    config = tomllib.loads((SRC.parent.parent / "pyproject.toml").read_text(encoding="utf-8"))
    listed = set(config["tool"]["setuptools"]["packages"]) - {"pkmtorque.models"}
    packages = {name for name in MODULES if _is_package(name)}
    assert packages == listed
