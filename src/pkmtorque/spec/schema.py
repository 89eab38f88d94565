"""The mechanism description as plain dataclasses: what every file format is read into.

A :class:`MechanismSpec` knows nothing of Pinocchio. It remembers the file it came from and
the line of each of its keys, so that every module that checks a part of it (the validators
here, the model builder, the mechanism) raises one-line errors located at ``file:line``::

    2rrr.yaml:14: end_effector.task: unknown task coordinate 'theta' (valid: x, y, z, rx, ry, rz)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import InputError, MechanismFileError, PkmError, format_choices

if TYPE_CHECKING:  # annotations only
    from .xacro import XacroModel

__all__ = [
    "TASK_COORDINATES",
    "LOOP_TYPES",
    "FrameDecl",
    "LoopSpec",
    "EndEffectorSpec",
    "UrdfPart",
    "MechanismSpec",
    "parse_task",
    "parse_tasks",
    "check_name",
]

#: Task coordinate names, in the order of the wrench components fx fy fz mx my mz.
TASK_COORDINATES = ("x", "y", "z", "rx", "ry", "rz")
#: Loop types and their number of scalar equations.
LOOP_TYPES = {"point": 3, "revolute": 5, "frame": 6}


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
        """The number of scalar equations of the loop."""
        return LOOP_TYPES[self.type]


@dataclass(frozen=True)
class EndEffectorSpec:
    """An end-effector frame and its task coordinates (order of j's rows and of a pose)."""

    frame: str
    task: tuple[str, ...]


@dataclass(frozen=True)
class UrdfPart:
    """One URDF of a mechanism composed of several (``urdf:`` as a list of parts).

    Attributes:
        file: the URDF file (resolved: a path, or a ``package://`` URL found on disk).
        source: the file as written (a path or a ``package://`` URL), for messages.
        prefix: prepended to every link and joint name of the part.
        parent: the link (of an earlier part, prefixed name) it is fixed to; ``None``: the
            world.
        xyz: position of the part's root link in the parent [m].
        rpy: its orientation there, URDF roll-pitch-yaw [rad].
    """

    file: Path
    source: str
    prefix: str = ""
    parent: str | None = None
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass
class MechanismSpec:
    """A validated mechanism description, before any model is built.

    Attributes:
        name: human-readable name.
        path: the YAML file it came from (``None`` when built in code).
        model_file: the URDF (or MJCF) file of the spanning tree.
        model_format: ``"urdf"`` or ``"mjcf"``.
        parts: the URDFs of a composed mechanism (``model_file`` is then the first one's);
            empty for one file.
        loops: loop closures.
        actuated: actuated joint names, the order of tau and of j's columns.
        end_effectors: the end-effector frames and their tasks (none, one or several; j's
            rows follow them in order).
        seed: joint name -> value (float, or list for multi-DOF joints) near the wanted
            assembly and working mode.
        keyframe: an MJCF keyframe the seed starts from (``seed: {keyframe: NAME}``).
        locked: joint name -> value: joints removed from the model at that value.
        conversions: joint name -> a Gepetto conversion (``SPHERICAL``, ``UJOINT_XY``, ...,
            ``FIXED``; see :mod:`pkmtorque.model_edit`).
        rank_tol: relative tolerance on singular values for ranks (``None``: the default).
        frames: frames declared on links.
        limits: actuator name -> (lower, upper) bound [N·m] or [N].
        study: optional default path and load for reports (validated by ``studies``).
        gravity: the world gravity (gx, gy, gz) [m/s²] of the dynamics, or ``None`` for the
            default (0, 0, -9.81).
        description: free text.
        xacro: the expansion of a xacro model file (its URDF text and arguments), ``None``
            when ``model_file`` is a plain URDF or MJCF (:mod:`.xacro`).
        lines: dotted key -> line number in the file, for messages.
        key_names: pkmtorque key -> the foreign file's own key, for messages.
    """

    name: str
    model_file: Path
    loops: list[LoopSpec] = field(default_factory=list)
    actuated: list[str] = field(default_factory=list)
    end_effectors: tuple[EndEffectorSpec, ...] = ()
    seed: dict[str, Any] = field(default_factory=dict)
    keyframe: str | None = None
    locked: dict[str, Any] = field(default_factory=dict)
    conversions: dict[str, str] = field(default_factory=dict)
    rank_tol: float | None = None
    parts: tuple[UrdfPart, ...] = ()
    frames: list[FrameDecl] = field(default_factory=list)
    limits: dict[str, tuple[float, float]] = field(default_factory=dict)
    study: dict[str, Any] | None = None
    gravity: tuple[float, float, float] | None = None
    description: str = ""
    path: Path | None = None
    model_format: str = "urdf"
    xacro: XacroModel | None = None
    lines: dict[str, int] = field(default_factory=dict)
    key_names: dict[str, str] = field(default_factory=dict)

    @property
    def end_effector(self) -> EndEffectorSpec | None:
        """The first end-effector, or ``None``."""
        return self.end_effectors[0] if self.end_effectors else None

    @property
    def format_name(self) -> str:
        """The spanning tree's format as messages name it: ``URDF`` or ``MJCF``."""
        return self.model_format.upper()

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

    def line_of(self, key: str) -> int | None:
        """The line of ``key`` (dotted) in the file, else of its parent key, else ``None``."""
        line = self.lines.get(key)
        if line is None and "." in key:
            line = self.lines.get(key.rsplit(".", 1)[0])
        return line

    def location(self, key: str) -> str:
        """Where ``key`` is: ``"path:line"``, or ``"path"`` when the line is unknown
        (``"<mechanism>"`` stands for the path of a spec built in code)."""
        line = self.line_of(key)
        return f"{self._file}:{line}" if line is not None else str(self._file)

    def error(self, key: str, message: str, **fields: Any) -> MechanismFileError:
        """An error about ``key`` (dotted), located at its line when known.

        Args:
            key: the dotted key concerned, as pkmtorque names it.
            message: what is wrong with it.
            **fields: ``value=`` and ``valid=`` for the error's structured fields.
        """
        return MechanismFileError(
            self._file, message, self.line_of(key), key=self.shown_key(key), **fields
        )

    def restate(self, err: PkmError, key: str) -> PkmError:
        """An error raised without a place (e.g. an unknown frame), restated at ``key`` of
        this file; a :class:`MechanismFileError` becomes one about this file and line."""
        if isinstance(err, MechanismFileError):
            return self.error(key, err.detail, value=err.value, valid=err.valid)
        return err.restated(key=self.shown_key(key), location=self.location(key))

    @property
    def _file(self) -> Path | str:
        return self.path if self.path is not None else "<mechanism>"


def check_name(name: Any, key: str, what: str = "name") -> str:
    """A non-empty name without control characters (a newline would split a message line).

    Raises:
        InputError: naming ``key``.
    """
    if isinstance(name, bool) or not isinstance(name, (str, int)) or str(name).strip() == "":
        raise InputError(f"expected a {what}, got {name!r:.60}", key=key, value=name)
    name = str(name)
    if any(ord(c) < 32 or ord(c) == 127 for c in name):
        raise InputError(
            f"{what} {name!r:.60} holds a control character (newline, tab, ...)",
            key=key,
            value=name,
        )
    return name


def parse_tasks(
    frames: Any, task: Any, frame_key: str = "end_effector", task_key: str = "task"
) -> tuple[EndEffectorSpec, ...]:
    """End-effectors given in code or on a command line: frames and their task coordinates.

    Args:
        frames: one frame name, or a list of them.
        task: the task coordinates: for one frame a list or a string (``"x,y,rz"``); for
            several, one block per frame (a list of lists, or a string with the blocks
            separated by ``;``: ``"x,y,z;x,y,z"``), or a single block that every frame
            takes.
        frame_key, task_key: the keys messages name.

    Raises:
        InputError: a bad frame name, a bad or duplicated coordinate, or a number of task
            blocks that is neither one nor the number of frames.
    """
    names = [frames] if isinstance(frames, str) else frames
    if not isinstance(names, (list, tuple)) or not names:
        raise InputError(
            f"expected a frame name or a list of them, got {frames!r:.60}", key=frame_key
        )
    names = [check_name(f, frame_key, "frame name") for f in names]
    if len(set(names)) != len(names):
        twice = next(f for f in names if names.count(f) > 1)
        raise InputError(f"frame '{twice}' is given twice", key=frame_key, value=twice)
    if isinstance(task, str):
        blocks: list[Any] = [b for b in task.split(";")]
    elif (
        isinstance(task, (list, tuple)) and task and all(isinstance(b, (list, tuple)) for b in task)
    ):
        blocks = list(task)
    else:
        blocks = [task]
    if len(blocks) == 1:
        blocks = blocks * len(names)
    if len(blocks) != len(names):
        raise InputError(
            f"{len(blocks)} task blocks for {len(names)} frames ({', '.join(names)}): give "
            "one block per frame, separated by ';' (e.g. \"x,y,z;x,y,z\"), or one for all",
            key=task_key,
        )
    return tuple(
        EndEffectorSpec(frame=f, task=parse_task(b, task_key)) for f, b in zip(names, blocks)
    )


def parse_task(task: Any, where: str = "task") -> tuple[str, ...]:
    """Validate a list of task coordinate names (a subset of ``x y z rx ry rz``).

    Args:
        task: a list of names, or one string of names separated by spaces or commas.
        where: the key the task was given under (the error's ``key``).

    Raises:
        InputError: naming the culprit, with ``key=where`` (callers restate it at their own
            place, e.g. a file's line).
    """
    if isinstance(task, str):
        task = [t.strip() for t in task.replace(",", " ").split()]
    if not isinstance(task, (list, tuple)) or not task:
        raise InputError(
            f"expected a list of task coordinates from {' '.join(TASK_COORDINATES)}",
            key=where or None,
            value=task,
            valid=TASK_COORDINATES,
        )
    out = []
    for t in task:
        t = str(t)
        if t not in TASK_COORDINATES:
            raise InputError(
                f"unknown task coordinate '{t}' ({format_choices(t, TASK_COORDINATES)})",
                key=where or None,
                value=t,
                valid=TASK_COORDINATES,
            )
        if t in out:
            raise InputError(f"task coordinate '{t}' is given twice", key=where or None, value=t)
        out.append(t)
    return tuple(out)
