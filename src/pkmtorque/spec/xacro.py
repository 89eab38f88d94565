"""Parametric mechanisms: a ``urdf:`` that names a xacro file, expanded with its arguments.

The mechanism file's ``urdf:`` may name a ``.xacro`` (``robot.urdf.xacro``) file. It is
expanded by the ``xacro`` package from PyPI (no ROS needed) into the URDF text the model is
built from (:func:`pkmtorque.model.build_model`); the file keeps the mechanism's name in
messages and meshes resolve from its folder. Its ``<xacro:arg name=... default=...>`` values
come from, in increasing priority, the defaults in the xacro file, ``args:`` in the mechanism
YAML, and the caller's ``args`` (``pk.load(..., args={...})``, ``--arg NAME=VALUE`` on the
command line)::

    urdf: 2rrr.urdf.xacro
    args: {l1: 0.2, l4: 0.2}     # override the xacro file's defaults

Substitutions resolve as ROS would resolve them, without ROS:

- ``$(arg NAME)``, ``${xacro.arg('NAME')}``: the argument's value (text);
- ``$(find PKG)``: the folder of package ``PKG``: a folder named ``PKG`` that holds the xacro
  file (the file's folder or one of its parents), else ``DIR/PKG`` for the folders ``DIR`` of
  ``ROS_PACKAGE_PATH`` (or ``DIR`` itself when it is named ``PKG``) and of example-robot-data
  (``cmeel.prefix/share``), else ROS's own index (``ament_index_python``) when installed;
- ``$(env VAR)``, ``$(optenv VAR default)``, ``$(dirname)``: as xacro does;
- ``<xacro:include filename="..."/>``: relative to the including file.

An argument the file does not declare is refused with the declared ones (a misspelt name
would otherwise silently leave the design at its default). The arguments' values are text,
as in xacro; numbers given in YAML or code are written at full precision (``repr``).

:func:`expand` is the expansion itself; :func:`spec_xacro` does it for a mechanism file,
with errors located at its ``args:`` lines.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import sys
import threading
import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError, MechanismFileError, MissingDependency, NameNotFound, PkmError

if TYPE_CHECKING:  # annotations only
    from .schema import MechanismSpec

__all__ = [
    "XACRO_SUFFIX",
    "XacroModel",
    "XacroWarning",
    "is_xacro",
    "arg_text",
    "parse_arg_items",
    "find_package",
    "expand",
    "spec_xacro",
]

#: the suffix of a xacro file (``robot.xacro``, ``robot.urdf.xacro``)
XACRO_SUFFIX = ".xacro"

# xacro keeps its state (arguments, file stack, includes) in module globals: one expansion
# at a time per process
_LOCK = threading.Lock()


class XacroWarning(UserWarning):
    """A warning xacro printed while expanding a file (re-issued as a Python warning)."""


@dataclass(frozen=True)
class XacroModel:
    """A xacro file expanded into URDF text.

    Attributes:
        path: the xacro file.
        xml: the URDF it expands to.
        args: every argument the file declares -> the value used (text).
        given: the arguments set by the mechanism file or the caller (the others took the
            file's defaults).
        includes: the other files the expansion read (``xacro:include``, ``load_yaml``).
        packages: package name -> the folder ``$(find PKG)`` resolved to.
    """

    path: Path
    xml: str
    args: dict[str, str] = field(default_factory=dict)
    given: tuple[str, ...] = ()
    includes: tuple[Path, ...] = ()
    packages: dict[str, Path] = field(default_factory=dict)


def is_xacro(path: str | Path) -> bool:
    """Whether ``path`` names a xacro file (by its suffix)."""
    return Path(path).name.lower().endswith(XACRO_SUFFIX)


def arg_text(value: Any, key: str = "args") -> str:
    """A xacro argument's value as text: strings as they are, booleans as ``true``/``false``,
    numbers at full precision.

    Raises:
        InputError: a value that is none of these, or a number that is not finite (``key``).
    """
    if isinstance(value, np.generic) and np.ndim(value) == 0:
        value = value.item()  # numpy scalars: plain Python (repr of np.float64 is not text)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        if any(c in value for c in "\r\n"):
            raise InputError(f"a line break in the value {value!r:.60}", key=key, value=value)
        return value
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise InputError(f"{value!r} is not finite", key=key, value=value)
        return repr(float(value))
    raise InputError(
        f"expected a number, a boolean or text, got {value!r:.60}", key=key, value=value
    )


def parse_arg_items(items: Iterable[str] | None) -> dict[str, str]:
    """``NAME=VALUE`` items (the command line's ``--arg``) -> name -> value.

    The value is everything after the first ``=`` (it may hold commas or spaces).

    Raises:
        InputError (key ``args``): an item without ``=`` or a name, or a name given twice.
    """
    out: dict[str, str] = {}
    for item in items or []:
        name, sep, value = str(item).partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(
                f"expected NAME=VALUE (e.g. l1=0.2), got '{item}'", key="args", value=item
            )
        if name in out:
            raise InputError(f"'{name}' is given twice", key="args", value=name)
        out[name] = arg_text(value.strip(), "args")
    return out


class _Recorder(dict):
    """The arguments handed to xacro, remembering every name the file declares: xacro asks
    ``name in args`` once per ``<xacro:arg>`` before it fills in the default."""

    def __init__(self, given: Mapping[str, str]):
        super().__init__(given)
        self.declared: list[str] = []

    def __contains__(self, name: object) -> bool:
        if isinstance(name, str) and name not in self.declared:
            self.declared.append(name)
        return super().__contains__(name)


def _package_dirs() -> list[Path]:
    """``ROS_PACKAGE_PATH``'s folders, then example-robot-data's ``cmeel.prefix/share``."""
    dirs = [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    dirs += [Path(e) / "cmeel.prefix" / "share" for e in sys.path if e]
    return [d for d in dict.fromkeys(dirs) if d.is_dir()]


def find_package(name: str, start: Path) -> Path | None:
    """The folder of package ``name`` for ``$(find name)`` (see the module docstring)."""
    start = start.resolve()
    for parent in (start, *start.parents):
        if parent.name == name:
            return parent
    for d in _package_dirs():
        if (d / name).is_dir():
            return d / name
        if d.name == name:
            return d
    return None


@contextlib.contextmanager
def _finder(xacro_mod: Any, start: Path, known: Mapping[str, Path], found: dict[str, Path]):
    """``$(find PKG)`` resolved by :func:`find_package` (``known`` first) while expanding."""
    import xacro.substitution_args as subst

    ros_find = subst._eval_find

    def find(pkg: str) -> str:
        folder = known.get(pkg) or find_package(pkg, start)
        if folder is None:
            try:
                folder = Path(ros_find(pkg))
            except Exception:  # no ROS index, or not in it
                raise xacro_mod.XacroException(
                    f"$(find {pkg}): no package '{pkg}' found (looked in the file's folders, "
                    "ROS_PACKAGE_PATH and example-robot-data); add the folder that holds it to "
                    "ROS_PACKAGE_PATH"
                ) from None
        found[pkg] = Path(folder)
        return str(folder)

    saved = (subst._eval_find, subst._eval_dict.get("find"))
    subst._eval_find = find
    subst._eval_dict["find"] = find
    try:
        yield
    finally:
        subst._eval_find, subst._eval_dict["find"] = saved


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def expand(
    path: str | Path,
    args: Mapping[str, Any] | None = None,
    *,
    packages: Mapping[str, str | Path] | None = None,
) -> XacroModel:
    """Expand a xacro file into URDF text.

    Args:
        path: the xacro file.
        args: argument name -> value (text, number or boolean) over the file's defaults.
        packages: package name -> folder for ``$(find PKG)``, tried before the search (a
            sweep's workers use it to find the packages shipped to them).

    Returns:
        The :class:`XacroModel`.

    Raises:
        MissingDependency: the ``xacro`` package is not installed.
        NameNotFound: an argument the file does not declare (key ``args``, the valid names
            the declared ones).
        MechanismFileError: the file is missing, malformed XML (with the line), or xacro
            refuses it (an undefined argument or property, an expression that fails, a
            missing include or package, ``xacro.fatal``).
    """
    try:
        import xacro
    except ImportError:
        raise MissingDependency(
            "a xacro model file needs the xacro package: pip install xacro"
        ) from None
    from xml.parsers import expat

    path = Path(path).absolute()
    if not path.is_file():
        raise MechanismFileError(path, "no such file" if not path.exists() else "not a file")
    given = {str(k): arg_text(v, f"args.{k}") for k, v in (args or {}).items()}
    known = {str(k): Path(v) for k, v in (packages or {}).items()}
    record = _Recorder(given)
    found: dict[str, Path] = {}
    printed = io.StringIO()
    with _LOCK, contextlib.redirect_stderr(printed), _finder(xacro, path.parent, known, found):
        xacro.all_includes = []
        try:
            doc = xacro.process_file(str(path), mappings=record, verbosity=0)
            text = doc.toprettyxml(indent="  ")
        except expat.ExpatError as exc:
            raise MechanismFileError(
                _current_file(xacro, path),
                f"malformed XML: {expat.ErrorString(exc.code)}",
                exc.lineno,
            ) from None
        except PkmError:
            raise
        except Exception as exc:  # xacro's own XacroException and what it lets through
            raise MechanismFileError(
                _current_file(xacro, path), f"xacro: {_one_line(str(exc) or repr(exc))}"
            ) from None
        includes = tuple(dict.fromkeys(Path(f).absolute() for f in xacro.all_includes))
    said = [line.strip() for line in printed.getvalue().splitlines() if line.strip()]
    if said:  # one warning per expansion (xacro follows a message with where it was)
        warnings.warn(f"{path}: xacro: {'; '.join(said)}", XacroWarning, stacklevel=2)
    unknown = [n for n in given if n not in record.declared]
    if unknown:
        raise NameNotFound(
            "xacro argument", unknown[0], record.declared, key="args", location=str(path)
        )
    return XacroModel(
        path=path,
        xml=text,
        args={n: str(record[n]) for n in record.declared if n in record},
        given=tuple(given),
        includes=tuple(p for p in includes if p != path),
        packages=found,
    )


def _current_file(xacro_mod: Any, default: Path) -> Path:
    """The file xacro was reading when it stopped (an included one, maybe)."""
    stack = getattr(xacro_mod, "filestack", None) or []
    return Path(stack[-1]) if stack and stack[-1] else default


# ---------------------------------------------------------------- in a mechanism file
def _yaml_args(spec: MechanismSpec, raw: Any) -> dict[str, str]:
    """The mechanism file's ``args:`` mapping, checked (errors at its lines)."""
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise spec.error("args", "expected a mapping argument -> value, e.g. {l1: 0.2}")
    out = {}
    for name, value in raw.items():
        key = f"args.{name}"
        try:
            out[str(name)] = arg_text(value, key)
        except InputError as exc:
            raise spec.error(key, exc.detail, value=value) from None
    return out


def spec_xacro(
    spec: MechanismSpec,
    raw: Any,
    overrides: Mapping[str, Any] | None = None,
    packages: Mapping[str, str | Path] | None = None,
) -> XacroModel | None:
    """Expand the xacro model file of a mechanism spec, or check that no arguments are given.

    Args:
        spec: the spec being built (``spec.model_file`` is the file ``urdf:`` names).
        raw: the file's ``args:`` value as read from YAML (``None`` when absent).
        overrides: the caller's arguments, over the file's (the API's ``args``).
        packages: package name -> folder for ``$(find PKG)`` (see :func:`expand`).

    Returns:
        The :class:`XacroModel`, or ``None`` when the model file is not a xacro file.

    Raises:
        MechanismFileError: ``args:`` malformed, or given for a model file that is not a xacro
            file; an argument in ``args:`` the xacro file does not declare (at its line).
        InputError / NameNotFound (key ``args``): the same for the caller's arguments.
    """
    in_file = _yaml_args(spec, raw)
    given = {str(k): arg_text(v, "args") for k, v in (overrides or {}).items()}
    if not is_xacro(spec.model_file):
        if raw is not None:
            raise spec.error(
                "args",
                f"arguments are for a xacro model file ({spec.model_format}: robot.urdf.xacro); "
                f"{spec.model_file.name} is not one",
            )
        if given:
            raise InputError(
                f"arguments are for a xacro model file; {spec.model_file.name} is not one",
                key="args",
                value=next(iter(given)),
                location=spec.location("urdf"),
            )
        return None
    try:
        return expand(spec.model_file, {**in_file, **given}, packages=packages)
    except NameNotFound as exc:
        if exc.name in in_file and exc.name not in given:
            raise spec.error(
                f"args.{exc.name}", exc.detail, value=exc.name, valid=exc.valid
            ) from None
        raise
