"""The path a study follows: a circle, waypoints or a CSV file of poses.

:func:`make_path` builds a :class:`pkmtorque.paths.Path` in the mechanism's task coordinates
from exactly one description, holding the coordinates the path does not move, and returns a
JSON-ready description of it beside. :func:`number_list` and :func:`waypoint_array` check the
raw values (also those of a mechanism file's ``study:`` mapping, :mod:`.spec`).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from .. import paths as _paths
from ..errors import InputError, PkmError

__all__ = ["CIRCLE_SAMPLES", "WAYPOINT_SAMPLES", "make_path", "number_list", "waypoint_array"]

#: default number of samples of a circle (one per degree) and of a polyline
CIRCLE_SAMPLES = 360
WAYPOINT_SAMPLES = 200


def make_path(
    mech,
    *,
    circle: Any = None,
    waypoints: Any = None,
    csv: Any = None,
    samples: int | None = None,
    hold: Mapping[str, Any] | Iterable[str] | None = None,
    start: float = 0.0,
    period: float | None = None,
) -> tuple[_paths.Path, dict[str, Any]]:
    """Build a path in the mechanism's task coordinates from exactly one description.

    Coordinates the path does not move are held at the seed configuration's pose, unless
    ``hold`` sets them (:func:`pkmtorque.paths.hold_values`).

    Args:
        mech: the mechanism.
        circle: ``[cx, cy, r]``: a circle in the first two task coordinates [m].
        waypoints: (K, m) poses, or (K, 2) values of the first two task coordinates (the
            others held) [m, rad].
        csv: a CSV file of poses (:func:`pkmtorque.paths.read_csv`).
        samples: number of samples (circle: default 360, one per degree; waypoints: default
            200); not for a CSV file.
        hold: task coordinate -> value (or ``NAME=VALUE`` strings) for the held coordinates.
        start: angle of the circle's first sample [rad].
        period: the time of one turn of the circle [s]: sample k at ``t = k period / N``
            (the path's ``times``; a timed path carries inertia). A CSV file gives its
            times in a ``t`` column instead.

    Returns:
        The :class:`pkmtorque.paths.Path` and a JSON-ready description of it
        (``kind``, ``samples``, ``description``, and ``center``/``radius``, ``waypoints`` or
        ``file``, and ``hold``).

    Raises:
        InputError: none or several path descriptions, bad values, ``samples`` with a CSV,
            ``period`` with anything but a circle.
    """
    given = [
        k for k, v in (("circle", circle), ("waypoints", waypoints), ("csv", csv)) if v is not None
    ]
    if len(given) != 1:
        what = "none" if not given else " and ".join(given)
        raise InputError(f"give exactly one of circle, waypoints or csv (got {what})", key="path")
    task = mech.task
    held = _paths.hold_values(task, mech.pose(mech.q0), hold)
    _check_hold(task, _paths.parse_hold(hold), circle, waypoints, csv)
    info: dict[str, Any] = {"kind": given[0]}
    if circle is not None:
        c = np.array(number_list(circle, "circle"), dtype=float)
        if c.shape != (3,):
            raise InputError(f"expected [cx, cy, r] (3 numbers), got {c.size}", key="circle")
        n = CIRCLE_SAMPLES if samples is None else samples
        with _keys_of("circle", {"center": "circle.center", "radius": "circle.radius"}):
            path = _paths.circle(c[:2], float(c[2]), n, task, hold=held, start=start)
        info.update(center=[float(c[0]), float(c[1])], radius=float(c[2]), start=float(start))
    elif waypoints is not None:
        pts = waypoint_array(waypoints, task, held)
        n = WAYPOINT_SAMPLES if samples is None else samples
        with _keys_of("waypoints", {"points": "waypoints"}):
            path = _paths.waypoints(pts, n, task)
        info.update(waypoints=pts.tolist())
    else:
        if samples is not None:
            raise InputError(
                "a CSV path has one sample per row: give no sample count with a CSV file",
                key="samples",
            )
        path = _paths.read_csv(csv, task)
        info.update(file=str(csv))
    if period is not None:
        path.times = _circle_times(period, len(path), given[0])
        info.update(period=float(period))
    info.update(
        samples=len(path),
        hold={t: held[t] for t in task[2:]} if len(task) > 2 else {},
        description=path.describe(),
    )
    return path, info


def _circle_times(period: Any, n: int, kind: str) -> np.ndarray:
    """Sample k of an N-sample circle swept once in ``period`` seconds: t = k period / N."""
    if kind != "circle":
        raise InputError(
            "a period applies to a circle; a CSV path gives its times in a t column",
            key="period",
        )
    p = number_list([period], "period")[0]
    if p <= 0:
        raise InputError(f"expected a positive period [s], got {period!r}", key="period")
    return np.arange(n) * p / n


@contextlib.contextmanager
def _keys_of(what: str, keys: Mapping[str, str]) -> Iterator[None]:
    """Errors of a :mod:`pkmtorque.paths` generator restated with :func:`make_path`'s own
    parameter names (``radius`` -> ``circle.radius``), from their ``key`` field alone."""
    try:
        yield
    except PkmError as exc:
        if exc.key in keys:
            raise exc.restated(key=keys[exc.key]) from None
        raise


def _check_hold(task, overrides: dict[str, float], circle, waypoints, csv) -> None:
    """A held value must be one the path does not set itself (it would be ignored)."""
    if not overrides:
        return
    if circle is not None:
        moved = task[:2]
        why = f"the circle moves {task[0]} and {task[1]}"
    elif waypoints is not None:
        width = np.shape(waypoints)[1] if np.ndim(waypoints) == 2 else len(task)
        if width == len(task):
            moved = task
            why = f"full-pose waypoints give {', '.join(task)}"
        else:
            moved = task[:2]
            why = f"the waypoints give {task[0]} and {task[1]}"
    else:
        moved = task
        why = f"the CSV file gives {', '.join(task)}"
    for name in overrides:
        if name in moved:
            free = [t for t in task if t not in moved]
            hint = (
                f"hold only {', '.join(free)}"
                if free
                else "the path sets every coordinate: hold none"
            )
            raise InputError(f"{why}; {hint}", key=f"hold.{name}")


def number_list(value: Any, what: str) -> list[float]:
    """A list of finite numbers.

    Args:
        value: a sequence (list, tuple, array) of numbers.
        what: the parameter's name, the ``key`` of the errors.

    Raises:
        InputError: not a sequence, or an entry that is not a finite number (bools refused).
    """
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence | np.ndarray):
        raise InputError(f"expected a list of numbers, got {value!r}", key=what)
    out = []
    for v in value:
        if isinstance(v, bool):
            raise InputError(f"expected numbers, got {v!r}", key=what)
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise InputError(f"expected numbers, got {v!r}", key=what) from None
        if not math.isfinite(f):
            raise InputError(f"NaN or infinite value {v!r}", key=what)
        out.append(f)
    return out


def waypoint_array(points: Any, task: tuple[str, ...], held: dict[str, float]) -> np.ndarray:
    """Waypoints as (K, m) poses [m, rad], K >= 2.

    Args:
        points: (K, m) poses, or (K, 2) values of the first two task coordinates.
        task: the task coordinates.
        held: task coordinate -> value for the coordinates (K, 2) waypoints do not give.

    Raises:
        InputError (key ``waypoints``): ragged rows, a wrong width, fewer than 2 waypoints,
            NaN or infinite values.
    """
    try:
        pts = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError("expected rows of numbers of equal length", key="waypoints") from None
    m = len(task)
    if pts.ndim != 2 or pts.shape[1] not in {2, m} or pts.shape[0] < 2:
        want = f"{m}" if m == 2 else f"{m} ({', '.join(task)}) or 2 ({task[0]}, {task[1]})"
        raise InputError(
            f"expected at least 2 waypoints of {want} values each, got shape {pts.shape}",
            key="waypoints",
        )
    if not np.all(np.isfinite(pts)):
        raise InputError("NaN or infinite values", key="waypoints")
    if pts.shape[1] == 2 and m > 2:
        full = np.tile([held[t] for t in task], (len(pts), 1))
        full[:, :2] = pts
        pts = full
    return pts
