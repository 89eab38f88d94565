"""A regular grid of task poses: some task coordinates swept, the others held.

``{"x": (A, B, N), "y": (C, D, M)}`` (or the text ``x=A:B:N,y=C:D:M``) sweeps x over N values
from A to B and y over M values from C to D; the task coordinates not swept are held at the
seed configuration's pose unless ``hold`` sets them. Points are numbered in C order: the
first swept coordinate varies slowest (point ``i * M + k`` is ``(x_i, y_k)``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError, NameNotFound

__all__ = ["Grid", "make_grid", "parse_grid", "parse_hold", "MAX_POINTS"]

#: the largest grid accepted (memory for the configurations and actuation matrices)
MAX_POINTS = 4_000_000


@dataclass(frozen=True, eq=False)
class Grid:
    """Task poses on a regular grid.

    Attributes:
        task: the task coordinates (columns of ``poses``).
        names: the swept coordinates, in the order given (the first varies slowest).
        axes: per swept coordinate, its values (1-D arrays) [m or rad].
        held: the held coordinates and their values [m or rad].
        poses: (P, m) the poses, P = the product of the axes' lengths.
    """

    task: tuple[str, ...]
    names: tuple[str, ...]
    axes: tuple[np.ndarray, ...]
    held: dict[str, float]
    poses: np.ndarray

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    def __len__(self) -> int:
        return len(self.poses)

    def reshape(self, values: np.ndarray) -> np.ndarray:
        """Per-point values (P, ...) as a grid array (shape + ...)."""
        values = np.asarray(values)
        return values.reshape(self.shape + values.shape[1:])

    def neighbours(self) -> np.ndarray:
        """(P, 2k) the index of each point's neighbour one step down and up every swept
        axis (``-1`` outside the grid); column ``2 a`` is down axis a, ``2 a + 1`` up it."""
        shape = self.shape
        idx = np.arange(len(self)).reshape(shape)
        out = np.full(shape + (2 * len(shape),), -1, dtype=int)
        for a in range(len(shape)):
            lo = [slice(None)] * len(shape)
            hi = [slice(None)] * len(shape)
            lo[a], hi[a] = slice(1, None), slice(None, -1)
            out[tuple(lo) + (2 * a,)] = idx[tuple(hi)]
            out[tuple(hi) + (2 * a + 1,)] = idx[tuple(lo)]
        return out.reshape(len(self), -1)

    def describe(self) -> str:
        parts = [f"{n} {a[0]:.6g}..{a[-1]:.6g} ({len(a)})" for n, a in zip(self.names, self.axes)]
        held = [f"{n} = {v:.6g}" for n, v in self.held.items()]
        return "grid " + " x ".join(parts) + (f", held {', '.join(held)}" if held else "")

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: per swept coordinate [start, stop, count], and the held values."""
        return {
            "axes": {n: [float(a[0]), float(a[-1]), len(a)] for n, a in zip(self.names, self.axes)},
            "hold": dict(self.held),
        }


def _number(text: str, key: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise InputError(f"'{text}' is not a number", key=key, value=text) from None
    if not math.isfinite(v):
        raise InputError(f"'{text}' is not finite", key=key, value=text)
    return v


def parse_grid(text: str) -> dict[str, tuple[float, float, int]]:
    """``x=A:B:N,y=C:D:M`` -> ``{"x": (A, B, N), "y": (C, D, M)}``.

    Raises:
        InputError: a malformed item (key ``grid`` or ``grid.NAME``).
    """
    out: dict[str, tuple[float, float, int]] = {}
    items = [s.strip() for s in str(text).split(",")]
    if not str(text).strip() or any(not s for s in items):
        raise InputError(f"expected NAME=START:STOP:COUNT,..., got '{text}'", key="grid")
    for item in items:
        name, sep, rng = (s.strip() for s in item.partition("="))
        parts = [s.strip() for s in rng.split(":")]
        if not sep or not name or len(parts) != 3:
            raise InputError(
                f"expected NAME=START:STOP:COUNT (e.g. x=0:0.2:41), got '{item}'",
                key="grid",
                value=item,
            )
        if name in out:
            raise InputError(f"'{name}' is given twice", key="grid", value=name)
        key = f"grid.{name}"
        try:
            count = int(parts[2])
        except ValueError:
            raise InputError(f"count '{parts[2]}' is not an integer", key=key) from None
        out[name] = (_number(parts[0], key), _number(parts[1], key), count)
    return out


def parse_hold(hold: Mapping[str, Any] | Iterable[str] | str | None) -> dict[str, float]:
    """``{"rz": 0}`` or ``NAME=VALUE`` strings (``"rz=0"``) -> name -> float.

    Raises:
        InputError: a malformed item or a value that is not a finite number (key ``hold`` or
            ``hold.NAME``).
    """
    if hold is None:
        return {}
    if isinstance(hold, Mapping):
        items = list(hold.items())
    else:
        items = []
        for item in [hold] if isinstance(hold, str) else hold:
            for part in str(item).split(","):
                if not part.strip():
                    continue
                name, sep, value = (s.strip() for s in part.partition("="))
                if not sep or not name or not value:
                    raise InputError(
                        f"expected NAME=VALUE (e.g. rz=0), got '{part}'", key="hold", value=part
                    )
                items.append((name, value))
    out: dict[str, float] = {}
    for name, value in items:
        name = str(name)
        if name in out:
            raise InputError(f"'{name}' is given twice", key="hold", value=name)
        out[name] = _value(value, f"hold.{name}")
    return out


def _value(value: Any, key: str) -> float:
    """A finite number from a number or its text (bools refused)."""
    if isinstance(value, str):
        return _number(value, key)
    if isinstance(value, bool):
        raise InputError(f"expected a number, got {value!r}", key=key, value=value)
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"expected a number, got {value!r}", key=key, value=value) from None
    if not math.isfinite(v):
        raise InputError(f"{value!r} is not finite", key=key, value=value)
    return v


def make_grid(
    task: tuple[str, ...],
    seed_pose: np.ndarray,
    grid: Mapping[str, Any] | str,
    hold: Mapping[str, Any] | Iterable[str] | str | None = None,
) -> Grid:
    """The poses of a grid in the task coordinates.

    Args:
        task: the task coordinates.
        seed_pose: (m,) the seed configuration's pose: the held coordinates' default.
        grid: swept coordinate -> ``(start, stop, count)`` [m or rad], or the text
            ``NAME=START:STOP:COUNT,...``; ``count >= 1`` (1: the start alone).
        hold: values of coordinates the grid does not sweep (mapping or ``NAME=VALUE``).

    Raises:
        InputError / NameNotFound: a coordinate not in the task, a coordinate both swept and
            held, a count below 1, a grid beyond :data:`MAX_POINTS` points.
    """
    spec = parse_grid(grid) if isinstance(grid, str) else grid
    if not isinstance(spec, Mapping) or not spec:
        raise InputError(
            "expected a mapping coordinate -> (start, stop, count), or NAME=START:STOP:COUNT",
            key="grid",
        )
    names, axes = [], []
    for name, value in spec.items():
        name = str(name)
        key = f"grid.{name}"
        if name not in task:
            raise NameNotFound("task coordinate", name, task, key="grid")
        if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 3:
            raise InputError(f"expected (start, stop, count), got {value!r}", key=key)
        start, stop, count = value
        start, stop = _value(start, key), _value(stop, key)
        if isinstance(count, bool) or not _value(count, key).is_integer() or int(count) < 1:
            raise InputError(f"count must be an integer >= 1, got {count!r}", key=key)
        names.append(name)
        axes.append(np.linspace(start, stop, int(count)))
    total = math.prod(len(a) for a in axes)
    if total > MAX_POINTS:
        raise InputError(f"{total} points: at most {MAX_POINTS} are accepted", key="grid")
    overrides = parse_hold(hold)
    for name in overrides:
        if name not in task:
            raise NameNotFound("task coordinate", name, task, key=f"hold.{name}")
        if name in names:
            raise InputError(
                f"'{name}' is swept by the grid: it cannot be held too", key=f"hold.{name}"
            )
    held = {t: float(v) for t, v in zip(task, seed_pose) if t not in names}
    held.update(overrides)
    mesh = np.meshgrid(*axes, indexing="ij")
    poses = np.empty((total, len(task)))
    for t_idx, t in enumerate(task):
        if t in names:
            poses[:, t_idx] = mesh[names.index(t)].ravel()
        else:
            poses[:, t_idx] = held[t]
    return Grid(tuple(task), tuple(names), tuple(axes), held, poses)
