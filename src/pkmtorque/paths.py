"""End-effector paths: circles, polylines through waypoints, and CSV files of poses.

A path is a :class:`Path`: an (N, m) array of poses in the task order of a mechanism (positions
[m], angles [rad]; see :attr:`pkmtorque.Mechanism.task`), optional times (N,) [s], and how it
was made. Every generator validates its input and raises :class:`~pkmtorque.InputError` (or a
subclass) naming the culprit. This module needs only numpy::

    from pkmtorque import paths
    hold = paths.hold_values(mech.task, mech.pose(mech.q0), ["rz=0"])
    path = paths.circle([0.1, 0.1], 0.02, 72, mech.task, hold=hold)
    q = mech.ik_path(path.poses)

The CSV format (:func:`read_csv`, :func:`write_csv`): a header row naming the task coordinates
in any order, optionally a time column ``t`` or ``time`` [s] (strictly increasing), then one
pose per row; blank lines and lines starting with ``#`` are ignored, and a header cell may carry
a unit in brackets, converted to SI on reading (``x [mm]``, ``rz [deg]``; :data:`CSV_UNITS`;
any other unit is refused)::

    t,x,y,rz
    0.0,0.1,0.1,0.0
    0.01,0.1002,0.1,0.0
"""

from __future__ import annotations

import math
import os
import pathlib
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import InputError, NameNotFound, ShapeError, as_float_array, require_finite
from .fileio import write_atomic
from .spec.schema import TASK_COORDINATES, parse_task

__all__ = [
    "Path",
    "PATH_KINDS",
    "TIME_COLUMNS",
    "circle",
    "waypoints",
    "read_csv",
    "write_csv",
    "hold_values",
    "parse_hold",
    "CSV_UNITS",
    "MAX_CSV_BYTES",
    "check_times",
]

#: the ways a :class:`Path` can be made
PATH_KINDS = ("circle", "waypoints", "csv")
#: accepted names of the time column of a CSV file
TIME_COLUMNS = ("t", "time")


def _task(task: Any, where: str) -> tuple[str, ...]:
    try:
        return parse_task(task, where)
    except ValueError as exc:
        raise InputError(str(exc)) from None


def _is_angle(name: str) -> bool:
    return name.startswith("r")


def _unit(name: str) -> str:
    return "rad" if _is_angle(name) else "m"


def _wrap(d: np.ndarray) -> np.ndarray:
    """Angle differences into [-pi, pi)."""
    return (d + np.pi) % (2 * np.pi) - np.pi


def _finite(value: Any, key: str) -> float:
    """A finite float, or an InputError whose ``key`` is the parameter (``radius``,
    ``hold.rz``)."""
    if isinstance(value, bool):
        raise InputError(f"expected a finite number, got {value!r}", key=key, value=value)
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"expected a finite number, got {value!r}", key=key, value=value) from None
    if not math.isfinite(v):
        raise InputError(f"expected a finite number, got {v}", key=key, value=value)
    return v


def _samples(samples: Any, minimum: int) -> int:
    if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)):
        if isinstance(samples, (float, np.floating)) and float(samples).is_integer():
            samples = int(samples)
        else:
            raise InputError(
                f"expected an integer >= {minimum}, got {samples!r}", key="samples", value=samples
            )
    if samples < minimum:
        raise InputError(
            f"expected an integer >= {minimum}, got {samples}", key="samples", value=samples
        )
    return int(samples)


def _fmt(v: float) -> str:
    """6 significant digits, floating-point dust (|v| < 1e-12 m or rad) shown as 0."""
    v = float(v)
    return f"{0.0 if abs(v) < 1e-12 else v:.6g}"


@dataclass
class Path:
    """Poses along a path, in task order.

    Attributes:
        poses: (N, m) task poses [m, rad].
        task: the task coordinates (the columns of ``poses``).
        times: (N,) strictly increasing times [s], or ``None``.
        kind: ``"circle"``, ``"waypoints"`` or ``"csv"`` (see :data:`PATH_KINDS`).
        description: how it was made, in words (used by :meth:`describe`).
    """

    poses: np.ndarray
    task: tuple[str, ...]
    times: np.ndarray | None = None
    kind: str = "csv"
    description: str = ""

    def __post_init__(self) -> None:
        self.task = _task(list(self.task) if not isinstance(self.task, str) else self.task, "task")
        poses = np.array(self.poses, dtype=float)
        if poses.ndim == 1 and len(self.task) == 1:
            poses = poses[:, None]
        if poses.ndim != 2 or poses.shape[1] != len(self.task) or poses.shape[0] < 1:
            raise ShapeError(
                f"expected shape (N, {len(self.task)}) for task "
                f"({', '.join(self.task)}), got {poses.shape}",
                key="poses",
            )
        require_finite(poses, "poses")
        self.poses = poses
        if self.times is not None:
            self.times = check_times(self.times, len(poses))
        if self.kind not in PATH_KINDS:
            raise NameNotFound("path kind", self.kind, PATH_KINDS, key="kind")

    def __len__(self) -> int:
        return len(self.poses)

    @property
    def samples(self) -> int:
        return len(self.poses)

    def column(self, name: str) -> np.ndarray:
        """The values of one task coordinate along the path."""
        if name not in self.task:
            raise NameNotFound("task coordinate", name, self.task, key="name")
        return self.poses[:, self.task.index(name)]

    def describe(self) -> str:
        """One line: kind, sample count, how it was made, the range of every coordinate."""
        parts = [
            f"{self.kind} path, {len(self)} sample{'s' if len(self) != 1 else ''} of "
            f"({', '.join(self.task)})"
        ]
        if self.description:
            parts.append(self.description)
        ranges = []
        for k, name in enumerate(self.task):
            lo, hi = float(self.poses[:, k].min()), float(self.poses[:, k].max())
            if lo == hi:
                ranges.append(f"{name} = {_fmt(lo)} {_unit(name)}")
            else:
                ranges.append(f"{name} in [{_fmt(lo)}, {_fmt(hi)}] {_unit(name)}")
        parts.append(", ".join(ranges))
        if self.times is not None:
            parts.append(f"t in [{_fmt(self.times[0])}, {_fmt(self.times[-1])}] s")
        return "; ".join(parts)

    def write_csv(self, path: str | os.PathLike) -> None:
        """Write the path as CSV (see :func:`write_csv`)."""
        write_csv(path, self.poses, self.task, self.times)


def check_times(times: Any, n: int) -> np.ndarray:
    """(n,) strictly increasing finite times [s], or an error with key ``times``."""
    t = as_float_array(times, "times")
    if t.shape != (n,):
        raise ShapeError(f"expected shape ({n},), one time per sample, got {t.shape}", key="times")
    require_finite(t, "times")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise InputError(
            f"not strictly increasing at sample {k} ({float(t[k - 1])!r} then {float(t[k])!r})",
            key="times",
            value=float(t[k]),
        )
    return np.array(t)


# ---------------------------------------------------------------------------------- hold
def parse_hold(items: Iterable[str] | Mapping[str, Any] | None) -> dict[str, float]:
    """``NAME=VALUE`` strings (``"rz=0.1"``) or a mapping into name -> float.

    Raises:
        InputError: a malformed item (key ``hold``) or a value that is not a finite number
            (key ``hold.NAME``).
    """
    if items is None:
        return {}
    if isinstance(items, Mapping):
        return {str(k): _finite(v, f"hold.{k}") for k, v in items.items()}
    if isinstance(items, str):
        items = [items]
    out: dict[str, float] = {}
    for item in items:
        text = str(item)
        name, sep, value = text.partition("=")
        name, value = name.strip(), value.strip()
        if not sep or not name or not value:
            raise InputError(
                f"expected NAME=VALUE (e.g. rz=0), got {text!r}", key="hold", value=text
            )
        v = _finite(value, f"hold.{name}")
        if name in out:
            raise InputError(
                f"{name} given twice ({name}={_fmt(out[name])} and {name}={_fmt(v)})",
                key="hold",
            )
        out[name] = v
    return out


def hold_values(
    task: Sequence[str] | str,
    seed_pose: Any,
    overrides: Iterable[str] | Mapping[str, Any] | None = None,
) -> dict[str, float]:
    """The values at which a path holds the task coordinates it does not move.

    Args:
        task: the task coordinates.
        seed_pose: (m,) a pose in task order, typically ``mech.pose(mech.q0)``.
        overrides: ``NAME=VALUE`` strings or a mapping that replace some of them.

    Returns:
        task coordinate -> value, for every coordinate of the task, in task order.

    Raises:
        NameNotFound: an override names a coordinate not in the task (lists the task).
        ShapeError: ``seed_pose`` does not have one value per task coordinate.
    """
    task = _task(task, "task")
    pose = np.asarray(seed_pose, dtype=float)
    if pose.shape != (len(task),):
        raise ShapeError(
            f"expected {len(task)} values ({', '.join(task)}), got shape {pose.shape}",
            key="seed_pose",
        )
    require_finite(pose, "seed_pose")
    out = {name: float(v) for name, v in zip(task, pose, strict=True)}
    for name, value in parse_hold(overrides).items():
        if name not in out:
            raise NameNotFound("task coordinate", name, task, key="hold")
        out[name] = value
    return out


# ---------------------------------------------------------------------------------- circle
def circle(
    center: Any,
    radius: float,
    samples: int,
    task: Sequence[str] | str,
    hold: Mapping[str, Any] | None = None,
    start: float = 0.0,
) -> Path:
    """A circle in the first two task coordinates, counter-clockwise.

    Sample k sits at angle ``start + 2*pi*k/N`` (k = 0..N-1; the start is not repeated at
    the end): ``(c0 + r cos a, c1 + r sin a)``.

    Args:
        center: the centre: the first two task coordinates, or a full pose (m values) whose
            other values are held unless ``hold`` names them.
        radius: [m] (or [rad] for a circle in two angles), > 0.
        samples: N >= 1.
        task: the task coordinates (at least two).
        hold: task coordinate -> value for the coordinates the circle does not move
            (typically :func:`hold_values`); entries for the first two are ignored; a
            coordinate given nowhere is held at 0.
        start: angle of the first sample [rad].

    Raises:
        InputError: naming the bad argument; NameNotFound: ``hold`` names a coordinate not
            in the task.
    """
    task = _task(task, "task")
    if len(task) < 2:
        raise InputError(
            f"a circle needs at least two task coordinates, got ({', '.join(task)})", key="task"
        )
    c = _vector(center, "center")
    if c.size not in (2, len(task)):
        want = "2" if len(task) == 2 else f"2 ({task[0]}, {task[1]}) or {len(task)}"
        raise InputError(f"expected {want} values, got {c.size}", key="center")
    r = _finite(radius, "radius")
    if r <= 0:
        raise InputError(f"expected a positive number, got {r}", key="radius", value=r)
    n = _samples(samples, 1)
    a0 = _finite(start, "start")
    held = np.zeros(len(task))
    if c.size == len(task):
        held[:] = c
    for name, value in (hold or {}).items():
        if name not in task:
            raise NameNotFound("task coordinate", str(name), task, key="hold")
        held[task.index(name)] = _finite(value, f"hold.{name}")
    angles = a0 + 2 * np.pi * np.arange(n) / n
    poses = np.tile(held, (n, 1))
    poses[:, 0] = c[0] + r * np.cos(angles)
    poses[:, 1] = c[1] + r * np.sin(angles)
    others = [f"{name} = {_fmt(held[k])} {_unit(name)}" for k, name in enumerate(task) if k >= 2]
    text = (
        f"centre ({_fmt(c[0])}, {_fmt(c[1])}) in ({task[0]}, {task[1]}), radius "
        f"{_fmt(r)} {_unit(task[0])}, start {_fmt(a0)} rad"
    )
    if others:
        text += ", holding " + ", ".join(others)
    return Path(poses, task, None, "circle", text)


def _vector(value: Any, what: str) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected numbers, got {value!r}", key=what) from None
    if arr.ndim != 1:
        raise InputError(f"expected a list of numbers, got shape {arr.shape}", key=what)
    if not np.all(np.isfinite(arr)):
        raise InputError(f"NaN or infinite values in {arr.tolist()}", key=what)
    return arr


# ---------------------------------------------------------------------------------- waypoints
def waypoints(
    points: Any, samples: int, task: Sequence[str] | str, *, angle_scale: float = 1.0
) -> Path:
    """A polyline through K waypoints, resampled to N poses evenly spaced by arc length.

    The first and last samples are the first and last waypoints. Angles (coordinates starting
    with ``r``) go the short way round between waypoints and are unwrapped: the samples vary
    continuously, so the last one may differ from the last waypoint by a multiple of 2*pi.
    Repeated consecutive waypoints are merged.

    Args:
        points: (K, m) waypoints in task order, K >= 2.
        samples: N >= 2.
        task: the task coordinates.
        angle_scale: the arc length one radian counts for [m/rad], >= 0 (0: rotations are
            spread along the translations; a pure rotation then needs a positive scale).

    Raises:
        InputError / ShapeError: naming the bad argument; an all-coincident polyline.
    """
    task = _task(task, "task")
    try:
        pts = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise ShapeError(f"expected a (K, {len(task)}) array of numbers", key="points") from None
    if pts.ndim == 1 and len(task) == 1:
        pts = pts[:, None]
    if pts.ndim != 2 or pts.shape[1] != len(task):
        raise ShapeError(
            f"expected shape (K, {len(task)}) for task ({', '.join(task)}), got {pts.shape}",
            key="points",
        )
    if pts.shape[0] < 2:
        raise InputError(f"a polyline needs at least 2 waypoints, got {pts.shape[0]}", key="points")
    if not np.all(np.isfinite(pts)):
        row = int(np.flatnonzero(~np.all(np.isfinite(pts), axis=1))[0])
        raise ShapeError(f"NaN or infinite values in waypoint {row}", key="points")
    n = _samples(samples, 2)
    scale = _finite(angle_scale, "angle_scale")
    if scale < 0:
        raise InputError(f"expected a number >= 0, got {scale}", key="angle_scale")

    ang = np.array([_is_angle(t) for t in task])
    steps = np.diff(pts, axis=0)
    steps[:, ang] = _wrap(steps[:, ang])
    # unwrapped waypoints: each angle continues from the previous one the short way round,
    # by whole turns added to the given value (positions stay exactly as given)
    unwrapped = pts.copy()
    for k in range(1, len(pts)):
        target = unwrapped[k - 1, ang] + steps[k - 1, ang]
        unwrapped[k, ang] = pts[k, ang] + 2 * np.pi * np.round((target - pts[k, ang]) / (2 * np.pi))
    weight = np.where(ang, scale, 1.0)
    weighted = steps * weight
    big = np.abs(weighted).max(axis=1)
    moves = big > 0
    # segment lengths, scaled so that tiny steps do not underflow to zero
    seg = big[moves] * np.sqrt(((weighted[moves] / big[moves, None]) ** 2).sum(axis=1))
    keep = np.concatenate([[True], moves])
    merged = int(np.count_nonzero(~keep))
    unwrapped = unwrapped[keep]
    total = float(seg.sum())
    if total == 0.0:
        if np.any(steps != 0):
            raise InputError(
                "the waypoints differ only in angles; give angle_scale > 0 to spread the "
                "samples along the rotation",
                key="points",
            )
        raise InputError(
            f"all {pts.shape[0]} waypoints coincide: the path has zero length", key="points"
        )
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    s = np.linspace(0.0, total, n)
    poses = np.column_stack([np.interp(s, cum, unwrapped[:, k]) for k in range(len(task))])
    poses[0], poses[-1] = unwrapped[0], unwrapped[-1]
    text = (
        f"{pts.shape[0]} waypoints, length {_fmt(total)}"
        f"{' (angle_scale ' + _fmt(scale) + ' m/rad)' if ang.any() else ' m'}"
    )
    if merged:
        text += f", {merged} repeated waypoint{'s' if merged != 1 else ''} merged"
    return Path(poses, task, None, "waypoints", text)


# ---------------------------------------------------------------------------------- CSV
#: the units a CSV header cell may carry in brackets (``x [mm]``), per kind of column, with
#: the factor to SI
CSV_UNITS: Mapping[str, Mapping[str, float]] = {
    "position": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0, "°": math.pi / 180.0},
    "time": {"s": 1.0, "ms": 1e-3},
}
#: the largest CSV file :func:`read_csv` reads [bytes] (a pipe that never ends is refused)
MAX_CSV_BYTES = 1 << 30
_UNIT = re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$")


def _column_name(cell: str) -> tuple[str, str | None]:
    """``"rz [deg]"`` -> ``("rz", "deg")``; ``"x"`` -> ``("x", None)``."""
    m = _UNIT.match(cell.strip())
    if m is None:
        return cell.strip().lower(), None
    return m.group("name").strip().lower(), m.group("unit").strip()


def _column_kind(name: str) -> str:
    return "time" if name in TIME_COLUMNS else "angle" if _is_angle(name) else "position"


def _unit_factor(name: str, unit: str | None, where: str, k: int) -> float:
    """The factor from a header cell's unit to SI; a unit not in :data:`CSV_UNITS` is refused."""
    if unit is None:
        return 1.0
    kind = _column_kind(name)
    units = CSV_UNITS[kind]
    if unit not in units:
        raise InputError(
            f"column {k + 1} ('{name}'): unknown unit '{unit}' for "
            f"{'an' if kind == 'angle' else 'a'} {kind} "
            f"(valid: {', '.join(units)})",
            location=where,
            value=unit,
            valid=list(units),
        )
    return units[unit]


def _read_text(fpath: pathlib.Path) -> str:
    """The file's text: a regular file or a pipe, never a device; at most MAX_CSV_BYTES."""
    import stat

    try:
        st = fpath.stat()
    except FileNotFoundError:
        raise InputError("no such file", location=str(fpath)) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror or exc}", location=str(fpath)) from None
    if stat.S_ISDIR(st.st_mode):
        raise InputError("is a folder, not a CSV file of poses", location=str(fpath))
    if not (stat.S_ISREG(st.st_mode) or stat.S_ISFIFO(st.st_mode)):
        raise InputError(
            "is a device or special file, not a CSV file of poses", location=str(fpath)
        )
    try:
        # a FIFO without a writer must not block for ever: open without waiting, then read
        fd = os.open(fpath, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb") as fh:
            data = fh.read(MAX_CSV_BYTES + 1)
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror or exc}", location=str(fpath)) from None
    if len(data) > MAX_CSV_BYTES:
        raise InputError(
            f"larger than {MAX_CSV_BYTES >> 20} MiB: not read as a CSV file of poses",
            location=str(fpath),
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(
            f"cannot read: not UTF-8 text (byte {exc.start})", location=str(fpath)
        ) from None


def read_csv(path: str | os.PathLike, task: Sequence[str] | str | None = None) -> Path:
    """Read a CSV file of poses (see the module docstring for the format).

    A header cell may give its column's unit in brackets, converted to SI on reading:
    ``m``, ``cm``, ``mm`` for positions, ``rad``, ``deg`` for angles, ``s``, ``ms`` for the
    time (:data:`CSV_UNITS`); any other unit is refused, naming the valid ones.

    Args:
        path: the file (a regular file or a pipe, at most :data:`MAX_CSV_BYTES`).
        task: the task coordinates the columns must name (any order; every one exactly once);
            ``None``: take them from the header, in its order.

    Returns:
        A :class:`Path` of kind ``csv``, poses in task order [m, rad], times [s].

    Raises:
        InputError: missing, special or unreadable file, empty file, an unknown unit, a row of
            the wrong length, a non-numeric or non-finite cell (``location`` file:line),
            non-increasing times; NameNotFound: an unknown column (lists the valid ones);
            missing columns.
    """
    fpath = pathlib.Path(path)
    text = _read_text(fpath)
    rows = [
        (k + 1, line)
        for k, line in enumerate(text.splitlines())
        if line.strip() and not line.lstrip().startswith("#")
    ]
    want = None if task is None else _task(task, "task")
    if not rows:
        cols = ", ".join(("t",) + want) if want else "the task coordinates"
        raise InputError(
            f"empty file: expected a header row naming the columns ({cols}) and one pose per row",
            location=str(fpath),
        )
    head_line, head = rows[0]
    cells = [_column_name(c) for c in head.split(",")]
    names = [name for name, _ in cells]
    where = f"{fpath}:{head_line}"
    factors = [_unit_factor(name, unit, where, k) for k, (name, unit) in enumerate(cells)]
    time_col = None
    coord_cols: dict[str, int] = {}
    for k, name in enumerate(names):
        if name in TIME_COLUMNS:
            if time_col is not None:
                raise InputError(
                    f"column {k + 1}: a second time column '{name}' (after '{names[time_col]}')",
                    location=where,
                )
            time_col = k
            continue
        if name == "":
            raise InputError(f"column {k + 1} has no name", location=where)
        if name not in (want if want is not None else TASK_COORDINATES):
            valid = list(want if want is not None else TASK_COORDINATES) + list(TIME_COLUMNS)
            raise NameNotFound("column", name, valid, key=f"column {k + 1}", location=where)
        if name in coord_cols:
            raise InputError(
                f"column {k + 1}: '{name}' is given twice (also column {coord_cols[name] + 1})",
                location=where,
            )
        coord_cols[name] = k
    if want is None:
        if not coord_cols:
            raise InputError("no task coordinate columns in the header", location=where)
        want = _task(list(coord_cols), "header")
    missing = [t for t in want if t not in coord_cols]
    if missing:
        raise InputError(
            f"missing column{'s' if len(missing) > 1 else ''} "
            f"{', '.join(missing)} (the task is {', '.join(want)}; found "
            f"{', '.join(names)})",
            location=where,
        )
    if len(rows) == 1:
        raise InputError(f"no poses after the header (line {head_line})", location=str(fpath))

    order = [coord_cols[t] for t in want]
    poses = np.empty((len(rows) - 1, len(want)))
    times = np.empty(len(rows) - 1) if time_col is not None else None
    for r, (line_no, line) in enumerate(rows[1:]):
        cells_r = line.split(",")
        at = f"{fpath}:{line_no}"
        if len(cells_r) != len(names):
            raise InputError(
                f"expected {len(names)} cells ({', '.join(names)}), got {len(cells_r)}",
                location=at,
            )
        values = [_cell(cell, at, k, names[k]) * factors[k] for k, cell in enumerate(cells_r)]
        poses[r] = [values[k] for k in order]
        if times is not None:
            times[r] = values[time_col]
            if r and times[r] <= times[r - 1]:
                raise InputError(
                    f"column {time_col + 1} ('{names[time_col]}'): time {float(times[r])!r} s "
                    f"does not increase (previous {float(times[r - 1])!r} s)",
                    location=at,
                )
    converted = [f"{names[k]} [{cells[k][1]}]" for k in range(len(names)) if factors[k] != 1.0]
    text = f"read from {fpath.name}"
    if converted:
        text += f" ({', '.join(converted)} converted to SI)"
    return Path(poses, want, times, "csv", text)


def _cell(cell: str, at: str, k: int, name: str) -> float:
    s = cell.strip()
    col = f"column {k + 1} ('{name}')"
    if not s:
        raise InputError(f"{col}: empty cell", location=at)
    try:
        v = float(s)
    except ValueError:
        raise InputError(f"{col}: not a number: {s!r}", location=at, value=s) from None
    if not math.isfinite(v):
        raise InputError(f"{col}: not a finite number: {s!r}", location=at, value=s)
    return v


def write_csv(
    path: str | os.PathLike, poses: Any, task: Sequence[str] | str, times: Any = None
) -> None:
    """Write poses (and times) as CSV, whole or not at all, at full precision.

    The header is ``t,`` (with times) then the task coordinates; every value is written as
    Python's shortest round-tripping repr, so :func:`read_csv` gives back the same floats.
    The file is written to a temporary file beside it and moved into place.

    Raises:
        ShapeError: poses not (N, m), times not (N,), or NaN / infinite values;
        InputError: the file cannot be written.
    """
    p = Path(poses, task, times)  # validates shapes, finiteness, times
    fpath = pathlib.Path(path)
    header = (["t"] if p.times is not None else []) + list(p.task)
    lines = [",".join(header)]
    for k in range(len(p)):
        row = ([repr(float(p.times[k]))] if p.times is not None else []) + [
            repr(float(v)) for v in p.poses[k]
        ]
        lines.append(",".join(row))
    write_atomic(fpath, "\n".join(lines) + "\n")
