"""The mechanism file format: a YAML sidecar next to a URDF spanning tree.

This module parses and validates the YAML into plain dataclasses (:class:`MechanismSpec`);
it knows nothing of Pinocchio. Names that need the model (frames, joints) are checked when the
model is built (:mod:`pkmtorque.model`), with the same one-line errors.

Every error names the file and, where the YAML parser knows it, the line::

    2rrr.yaml:14: end_effector.task: unknown task coordinate 'theta' (valid: x, y, z, rx, ry, rz)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .errors import InputError, MechanismFileError, NameNotFound, format_choices

__all__ = [
    "TASK_COORDINATES",
    "LOOP_TYPES",
    "FrameDecl",
    "LoopSpec",
    "EndEffectorSpec",
    "MechanismSpec",
    "read_yaml",
    "parse_spec",
    "load_spec",
    "parse_task",
]

#: Task coordinate names, in the order of the wrench components fx fy fz mx my mz.
TASK_COORDINATES = ("x", "y", "z", "rx", "ry", "rz")
#: Loop types and their number of scalar equations.
LOOP_TYPES = {"point": 3, "revolute": 5, "frame": 6}
TOP_KEYS = (
    "name",
    "urdf",
    "mjcf",
    "loops",
    "actuated",
    "end_effector",
    "seed",
    "frames",
    "limits",
    "study",
    "description",
)


@dataclass(frozen=True)
class FrameDecl:
    """A frame declared in the YAML, fixed to a URDF link.

    Attributes:
        name: frame name.
        parent: the link (or frame) it is fixed to.
        xyz: position in the parent [m].
        rpy: orientation in the parent, URDF roll-pitch-yaw [rad].
    """

    name: str
    parent: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class LoopSpec:
    """A loop closure: where the spanning tree was cut.

    Attributes:
        name: loop name (used in messages).
        type: ``point``, ``revolute`` or ``frame`` (see :data:`LOOP_TYPES`).
        frames: the two frames that must coincide.
    """

    name: str
    type: str
    frames: tuple[str, str]

    @property
    def size(self) -> int:
        return LOOP_TYPES[self.type]


@dataclass(frozen=True)
class EndEffectorSpec:
    """The end-effector frame and the task coordinates (order of j's rows and of a pose)."""

    frame: str
    task: tuple[str, ...]


@dataclass
class MechanismSpec:
    """A validated mechanism description, before any model is built.

    Attributes:
        name: human-readable name.
        path: the YAML file it came from (``None`` when built in code).
        model_file: the URDF (or MJCF) file of the spanning tree.
        model_format: ``"urdf"`` or ``"mjcf"``.
        loops: loop closures.
        actuated: actuated joint names, the order of tau and of j's columns.
        end_effector: end-effector and task, or ``None``.
        seed: joint name -> value (float, or list for multi-DOF joints) near the wanted
            assembly and working mode.
        frames: frames declared on links.
        limits: actuator name -> (lower, upper) bound [N·m] or [N].
        study: optional default path and load for reports (validated by ``studies``).
        description: free text.
        lines: dotted key -> line number in the file, for messages.
        key_names: pkmtorque key -> the foreign file's own key, for messages.
    """

    name: str
    model_file: Path
    loops: list[LoopSpec] = field(default_factory=list)
    actuated: list[str] = field(default_factory=list)
    end_effector: EndEffectorSpec | None = None
    seed: dict[str, Any] = field(default_factory=dict)
    frames: list[FrameDecl] = field(default_factory=list)
    limits: dict[str, tuple[float, float]] = field(default_factory=dict)
    study: dict[str, Any] | None = None
    description: str = ""
    path: Path | None = None
    model_format: str = "urdf"
    lines: dict[str, int] = field(default_factory=dict)
    key_names: dict[str, str] = field(default_factory=dict)

    def shown_key(self, key: str) -> str:
        """The name under which ``key`` appears in messages: pkmtorque's own key, or, for a
        file read from a foreign format, what that file calls it (``key_names``: e.g.
        ``loops[0].frames[1]`` -> ``closed_loop[0][1]`` in a Gepetto file)."""
        if key in self.key_names:
            return self.key_names[key]
        head, dot, tail = key.rpartition(".")
        if dot and head in self.key_names:
            return f"{self.key_names[head]}.{tail}"
        return key

    def line(self, key: str) -> int | None:
        """The line of ``key`` (dotted) in the file, or of its parent, when known."""
        line = self.lines.get(key)
        if line is None and "." in key:
            line = self.lines.get(key.rsplit(".", 1)[0])
        return line

    def location(self, key: str) -> str:
        """Where ``key`` is: ``"file:line"``, or the file when the line is unknown."""
        where = str(self.path) if self.path is not None else "<mechanism>"
        line = self.line(key)
        return f"{where}:{line}" if line is not None else where

    def error(self, key: str, message: str) -> MechanismFileError:
        """An error about ``key`` (dotted), located at its line when known."""
        where = self.path if self.path is not None else "<mechanism>"
        return MechanismFileError(where, message, self.line(key), key=self.shown_key(key))


class _LineLoader(yaml.SafeLoader):
    """A safe YAML loader that remembers the line of every mapping key and list item."""


def _construct_mapping(loader: _LineLoader, node: yaml.MappingNode) -> dict:
    mapping = loader.construct_mapping(node, deep=True)
    lines = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if isinstance(key, (str, int, float)):
            lines[key] = key_node.start_mark.line + 1
    mapping_with_lines = _LineDict(mapping)
    mapping_with_lines.lines = lines
    mapping_with_lines.line = node.start_mark.line + 1
    return mapping_with_lines


def _construct_sequence(loader: _LineLoader, node: yaml.SequenceNode) -> list:
    seq = _LineList(loader.construct_sequence(node, deep=True))
    seq.lines = [item.start_mark.line + 1 for item in node.value]
    seq.line = node.start_mark.line + 1
    return seq


class _LineDict(dict):
    lines: dict
    line: int


class _LineList(list):
    lines: list
    line: int


_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
_LineLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_sequence)


def read_yaml(path: str | Path) -> Any:
    """Read a YAML file, turning every failure into a :class:`MechanismFileError`.

    Mappings come back as dicts that remember their keys' line numbers.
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


def _lines_of(obj: Any, prefix: str, out: dict[str, int]) -> None:
    """Flatten the remembered line numbers into dotted keys."""
    if isinstance(obj, _LineDict):
        if prefix:
            out.setdefault(prefix, obj.line)
        for key, value in obj.items():
            dotted = f"{prefix}.{key}" if prefix else str(key)
            if key in obj.lines:
                out[dotted] = obj.lines[key]
            _lines_of(value, dotted, out)
    elif isinstance(obj, _LineList):
        if prefix:
            out.setdefault(prefix, obj.line)
        for k, value in enumerate(obj):
            dotted = f"{prefix}[{k}]"
            out[dotted] = obj.lines[k]
            _lines_of(value, dotted, out)


def parse_task(task: Any, where: str = "task") -> tuple[str, ...]:
    """Validate a list of task coordinate names (a subset of ``x y z rx ry rz``).

    Raises:
        InputError: naming the culprit, with ``key=where``.
    """
    if isinstance(task, str):
        task = [t.strip() for t in task.replace(",", " ").split()]
    if not isinstance(task, (list, tuple)) or not task:
        raise InputError(
            f"expected a list of task coordinates from {' '.join(TASK_COORDINATES)}", key=where
        )
    out = []
    for t in task:
        t = str(t)
        if t not in TASK_COORDINATES:
            raise NameNotFound("task coordinate", t, TASK_COORDINATES, key=where)
        if t in out:
            raise InputError(f"task coordinate '{t}' is given twice", key=where, value=t)
        out.append(t)
    return tuple(out)


def _float(spec: MechanismSpec, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise spec.error(key, f"expected a finite number, got {value!r}")
    return float(value)


def _vec3(spec: MechanismSpec, key: str, value: Any) -> tuple[float, float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise spec.error(key, f"expected three numbers [a, b, c], got {value!r}")
    return tuple(_float(spec, f"{key}[{k}]", v) for k, v in enumerate(value))  # type: ignore


def _name(spec: MechanismSpec, key: str, value: Any) -> str:
    if not isinstance(value, (str, int)) or isinstance(value, bool) or str(value) == "":
        raise spec.error(key, f"expected a name, got {value!r}")
    return str(value)


def parse_spec(data: Any, path: str | Path | None = None) -> MechanismSpec:
    """Validate a mechanism mapping (as read from YAML) into a :class:`MechanismSpec`.

    Args:
        data: the mapping.
        path: the file it came from; relative model paths resolve against its folder.

    Raises:
        MechanismFileError: naming the key, its line and what was expected.
    """
    path = Path(path) if path is not None else None
    lines: dict[str, int] = {}
    _lines_of(data, "", lines)
    probe = MechanismSpec(name="", model_file=Path(), path=path, lines=lines)
    if not isinstance(data, dict):
        raise probe.error("(top)", "expected a mapping with keys " + ", ".join(TOP_KEYS[:6]))
    for key in data:
        if key not in TOP_KEYS:
            raise probe.error(str(key), f"unknown key '{key}' ({format_choices(key, TOP_KEYS)})")
    base = path.parent if path is not None else Path.cwd()

    if "urdf" in data and "mjcf" in data:
        raise probe.error("mjcf", "give either 'urdf' or 'mjcf', not both")
    fmt = "mjcf" if "mjcf" in data else "urdf"
    if fmt not in data:
        raise probe.error("urdf", "missing: the spanning tree's file ('urdf: robot.urdf')")
    model_file = base / _name(probe, fmt, data[fmt])
    if not model_file.exists():
        raise probe.error(fmt, f"no such file: {model_file}")
    if model_file.is_dir():
        raise probe.error(fmt, f"{model_file} is a folder, not a {fmt.upper()} file")
    name = str(data.get("name") or (path.stem if path is not None else model_file.stem))
    spec = MechanismSpec(
        name=name,
        model_file=model_file,
        path=path,
        lines=lines,
        model_format=fmt,
        description=str(data.get("description") or ""),
    )

    raw_frames = data.get("frames") or []
    if not isinstance(raw_frames, list):
        raise spec.error("frames", "expected a list of {name, parent, xyz, rpy}")
    seen_frames: set[str] = set()
    for k, fr in enumerate(raw_frames):
        key = f"frames[{k}]"
        if not isinstance(fr, dict):
            raise spec.error(key, "expected a mapping {name, parent, xyz, rpy}")
        for sub in fr:
            if sub not in ("name", "parent", "xyz", "rpy"):
                raise spec.error(
                    f"{key}.{sub}", f"unknown key '{sub}' (valid: name, parent, xyz, rpy)"
                )
        for sub in ("name", "parent"):
            if sub not in fr:
                raise spec.error(key, f"missing '{sub}'")
        fname = _name(spec, f"{key}.name", fr["name"])
        if fname in seen_frames:
            raise spec.error(f"{key}.name", f"frame '{fname}' is declared twice")
        seen_frames.add(fname)
        spec.frames.append(
            FrameDecl(
                name=fname,
                parent=_name(spec, f"{key}.parent", fr["parent"]),
                xyz=_vec3(spec, f"{key}.xyz", fr.get("xyz", [0, 0, 0])),
                rpy=_vec3(spec, f"{key}.rpy", fr.get("rpy", [0, 0, 0])),
            )
        )

    raw_loops = data.get("loops") or []
    if not isinstance(raw_loops, list):
        raise spec.error("loops", "expected a list of {name, type, frames}")
    loop_names: set[str] = set()
    for k, lp in enumerate(raw_loops):
        key = f"loops[{k}]"
        if not isinstance(lp, dict):
            raise spec.error(key, "expected a mapping {name, type, frames}")
        for sub in lp:
            if sub not in ("name", "type", "frames"):
                raise spec.error(f"{key}.{sub}", f"unknown key '{sub}' (valid: name, type, frames)")
        lname = _name(spec, f"{key}.name", lp.get("name", f"loop{k + 1}"))
        if lname in loop_names:
            raise spec.error(f"{key}.name", f"loop '{lname}' is declared twice")
        loop_names.add(lname)
        ltype = str(lp.get("type", "point"))
        if ltype not in LOOP_TYPES:
            raise spec.error(
                f"{key}.type", f"unknown loop type '{ltype}' ({format_choices(ltype, LOOP_TYPES)})"
            )
        frames = lp.get("frames")
        if not isinstance(frames, list) or len(frames) != 2:
            raise spec.error(f"{key}.frames", "expected two frame names [a, b]")
        fa = _name(spec, f"{key}.frames[0]", frames[0])
        fb = _name(spec, f"{key}.frames[1]", frames[1])
        if fa == fb:
            raise spec.error(f"{key}.frames", f"both frames are '{fa}': a loop joins two frames")
        spec.loops.append(LoopSpec(name=lname, type=ltype, frames=(fa, fb)))

    act = data.get("actuated")
    if act is None:
        raise spec.error("actuated", "missing: the actuated joints, e.g. 'actuated: [A, B]'")
    if not isinstance(act, list) or not act:
        raise spec.error("actuated", "expected a non-empty list of joint names")
    for k, a in enumerate(act):
        a = _name(spec, f"actuated[{k}]", a)
        if a in spec.actuated:
            raise spec.error(f"actuated[{k}]", f"joint '{a}' is listed twice")
        spec.actuated.append(a)

    ee = data.get("end_effector")
    if ee is not None:
        if not isinstance(ee, dict):
            raise spec.error("end_effector", "expected a mapping {frame, task}")
        for sub in ee:
            if sub not in ("frame", "task"):
                raise spec.error(f"end_effector.{sub}", f"unknown key '{sub}' (valid: frame, task)")
        if "frame" not in ee or "task" not in ee:
            raise spec.error("end_effector", "needs both 'frame' and 'task'")
        try:
            task = parse_task(ee["task"], "end_effector.task")
        except InputError as exc:
            raise spec.error("end_effector.task", exc.detail) from None
        spec.end_effector = EndEffectorSpec(
            frame=_name(spec, "end_effector.frame", ee["frame"]), task=task
        )

    seed = data.get("seed") or {}
    if not isinstance(seed, dict):
        raise spec.error("seed", "expected a mapping joint -> value")
    for jname, value in seed.items():
        key = f"seed.{jname}"
        if isinstance(value, list):
            spec.seed[str(jname)] = [_float(spec, key, v) for v in value]
        else:
            spec.seed[str(jname)] = _float(spec, key, value)

    limits = data.get("limits") or {}
    if not isinstance(limits, dict):
        raise spec.error("limits", "expected a mapping actuator -> [lower, upper]")
    for aname, bounds in limits.items():
        key = f"limits.{aname}"
        if str(aname) not in spec.actuated:
            raise spec.error(
                key, f"'{aname}' is not an actuated joint ({format_choices(aname, spec.actuated)})"
            )
        if isinstance(bounds, (int, float)) and not isinstance(bounds, bool):
            b = _float(spec, key, bounds)
            if not b > 0:
                raise spec.error(
                    key,
                    f"a symmetric bound must be positive, got {b:g} (for one-sided or "
                    "asymmetric bounds give [lower, upper])",
                )
            lo, hi = -b, b
        elif isinstance(bounds, list) and len(bounds) == 2:
            lo, hi = (_float(spec, key, v) for v in bounds)
        else:
            raise spec.error(key, f"expected [lower, upper] or a symmetric bound, got {bounds!r}")
        if lo > hi:
            raise spec.error(key, f"lower bound {lo} exceeds upper bound {hi}")
        spec.limits[str(aname)] = (lo, hi)

    study = data.get("study")
    if study is not None and not isinstance(study, dict):
        raise spec.error("study", "expected a mapping (path, wrench, samples)")
    spec.study = dict(study) if study else None
    return spec


def load_spec(path: str | Path) -> MechanismSpec:
    """Read and validate a mechanism YAML file."""
    path = Path(path)
    return parse_spec(read_yaml(path), path)
