"""The task map: which coordinates of which end-effector frame a pose gives, and their error.

A task is a list of blocks, one per end-effector frame, each a subset of ``x y z rx ry rz``:
positions of the frame origin in the world [m] and URDF roll-pitch-yaw angles [rad]
(``R = Rz(rz) Ry(ry) Rx(rx)``). A pose concatenates the blocks' values; the rows of ``j`` are
the matching wrench components ``fx fy fz mx my mz`` of each frame in the same order.

Like the loops (:mod:`pkmtorque.loops`), every formula is written once on stacked arrays
(:mod:`pkmtorque.lie`) and serves one configuration (Pinocchio's placement and Jacobian) and
N of them (the batched kinematics). The error of a pose against a target, and its Jacobian:

- positions: ``p - p_target``;
- all three rotations of a frame: ``log3(R_target^T R)``, Jacobian ``Jlog3 R^T J_ang``;
- a subset of them: roll-pitch-yaw differences wrapped to (-pi, pi], Jacobian ``E(rpy)^-1
  J_ang`` (the rates of roll-pitch-yaw from the world angular velocity).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import lie
from .spec.schema import TASK_COORDINATES  # (x y z rx ry rz: the rows of a frame Jacobian)

__all__ = ["TASK_COORDINATES", "WRENCH_COMPONENTS", "TaskBlock", "TaskMap"]

#: the wrench component matching each task coordinate
WRENCH_COMPONENTS = ("fx", "fy", "fz", "mx", "my", "mz")
_ROW = {name: k for k, name in enumerate(TASK_COORDINATES)}


@dataclass(frozen=True)
class TaskBlock:
    """The task coordinates of one end-effector frame.

    Attributes:
        frame: the frame's name.
        fid: its Pinocchio frame id.
        coords: task coordinate names, a subset of :data:`TASK_COORDINATES` in the order of
            the pose and of j's rows.
        rows: for each coordinate its row (0..5) in the frame's 6-row Jacobian.
        angular: positions in ``coords`` of the rotation coordinates.
        rpy: for those, the index (0, 1, 2) into roll-pitch-yaw.
        linear: positions in ``coords`` of the position coordinates.
        linear_rows: their rows (0..2).
        full_rotation: whether all three rotations are task coordinates (then the error is
            ``log3``, well defined everywhere, not differences of angles).
    """

    frame: str
    fid: int
    coords: tuple[str, ...]
    rows: np.ndarray = field(init=False, repr=False)
    angular: np.ndarray = field(init=False, repr=False)
    rpy: np.ndarray = field(init=False, repr=False)
    linear: np.ndarray = field(init=False, repr=False)
    linear_rows: np.ndarray = field(init=False, repr=False)
    full_rotation: bool = field(init=False, repr=False)
    _order: np.ndarray | None = field(init=False, repr=False)

    def __post_init__(self) -> None:
        rows = np.array([_ROW[c] for c in self.coords], dtype=int)
        ang = np.flatnonzero(rows >= 3)
        lin = np.flatnonzero(rows < 3)
        for name, value in (
            ("rows", rows),
            ("angular", ang),
            ("rpy", rows[ang] - 3),
            ("linear", lin),
            ("linear_rows", rows[lin]),
        ):
            value.flags.writeable = False
            object.__setattr__(self, name, value)
        object.__setattr__(self, "full_rotation", ang.size == 3)
        # the error is computed positions first, then angles; the task may interleave them
        order = np.argsort(np.concatenate([lin, ang]))
        object.__setattr__(
            self, "_order", None if np.all(order == np.arange(len(order))) else order
        )

    @property
    def size(self) -> int:
        return len(self.coords)

    @property
    def wrench_components(self) -> tuple[str, ...]:
        return tuple(WRENCH_COMPONENTS[r] for r in self.rows)

    @property
    def wraps(self) -> np.ndarray:
        """(size,) True for angles (differences wrap to (-pi, pi])."""
        return self.rows >= 3

    def pose(self, r: np.ndarray, p: np.ndarray) -> np.ndarray:
        """The coordinates (..., size) of a frame at world rotation r and position p."""
        full = np.concatenate([p, lie.matrix_to_rpy(r)], axis=-1)
        return full[..., self.rows]

    def error(self, r: np.ndarray, p: np.ndarray, j6: np.ndarray, target: np.ndarray):
        """The task error against a target pose of this block, and its Jacobian.

        Args:
            r, p: the frame's world rotation (..., 3, 3) and position (..., 3).
            j6: its LOCAL_WORLD_ALIGNED Jacobian (..., 6, k) on k velocity columns.
            target: (..., size) target coordinates.

        Returns:
            The error (..., size) [m, rad] and its derivative (..., size, k).
        """
        errs, jacs = [], []
        if self.linear.size:
            errs.append(p[..., self.linear_rows] - target[..., self.linear])
            jacs.append(j6[..., self.linear_rows, :])
        if self.full_rotation:
            rpy_t = target[..., self.angular][..., np.argsort(self.rpy)]
            w = lie.log3(lie.swap(lie.rpy_to_matrix(rpy_t)) @ r)
            je = lie.jlog3(w) @ lie.swap(r) @ j6[..., 3:, :]
            errs.append(w[..., self.rpy])
            jacs.append(je[..., self.rpy, :])
        elif self.angular.size:
            rpy = lie.matrix_to_rpy(r)
            d = rpy[..., self.rpy] - target[..., self.angular]
            errs.append((d + np.pi) % (2 * np.pi) - np.pi)
            jacs.append((lie.rpy_rates_from_angular(rpy)[..., self.rpy, :]) @ j6[..., 3:, :])
        if len(errs) == 1:
            err, jac = errs[0], jacs[0]
        else:
            err, jac = np.concatenate(errs, axis=-1), np.concatenate(jacs, axis=-2)
        if self._order is not None:  # angles listed before positions: back to task order
            err, jac = err[..., self._order], jac[..., self._order, :]
        return err, jac


class TaskMap:
    """The task: one :class:`TaskBlock` per end-effector frame, concatenated.

    Attributes:
        blocks: the blocks, in the order of the pose and of j's rows.
        coords: every task coordinate name, concatenated.
        size: the number of task coordinates (rows of j).
    """

    def __init__(self, blocks: list[TaskBlock] | tuple[TaskBlock, ...]):
        self.blocks = tuple(blocks)
        self.coords = tuple(c for b in self.blocks for c in b.coords)
        self.size = len(self.coords)
        edges = np.cumsum([0] + [b.size for b in self.blocks])
        self._slices = tuple(slice(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:]))

    def __repr__(self) -> str:
        inner = ", ".join(f"{b.frame}: {' '.join(b.coords)}" for b in self.blocks)
        return f"TaskMap({inner})"

    @property
    def frames(self) -> tuple[str, ...]:
        return tuple(b.frame for b in self.blocks)

    @property
    def fids(self) -> tuple[int, ...]:
        return tuple(b.fid for b in self.blocks)

    @property
    def slices(self) -> tuple[slice, ...]:
        """For each block, its slice of the pose (and of j's rows)."""
        return self._slices

    @property
    def wrench_components(self) -> tuple[str, ...]:
        return tuple(c for b in self.blocks for c in b.wrench_components)

    @property
    def labels(self) -> tuple[str, ...]:
        """The names of the pose's entries: the coordinates for one frame (``x``, ``rz``),
        qualified by the frame for several (``left_foot.x``)."""
        if len(self.blocks) == 1:
            return self.coords
        return tuple(f"{b.frame}.{c}" for b in self.blocks for c in b.coords)

    @property
    def wrench_labels(self) -> tuple[str, ...]:
        """The names of j's rows, qualified by the frame as :attr:`labels` are."""
        if len(self.blocks) == 1:
            return self.wrench_components
        return tuple(f"{b.frame}.{c}" for b in self.blocks for c in b.wrench_components)

    @property
    def wraps(self) -> np.ndarray:
        """(size,) True for angles."""
        return np.concatenate([b.wraps for b in self.blocks]) if self.blocks else np.zeros(0, bool)

    @property
    def full_rotation(self) -> bool:
        """Whether any block's error is a ``log3`` (nonlinear in the target)."""
        return any(b.full_rotation for b in self.blocks)

    def pose(self, frames: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
        """The pose (..., size) from each block's frame ``(r, p)``."""
        return np.concatenate([b.pose(r, p) for b, (r, p) in zip(self.blocks, frames)], axis=-1)

    def twist_rows(self, jacobians: list[np.ndarray]) -> np.ndarray:
        """J_e (..., size, k): the task rows of each block's frame Jacobian (..., 6, k)."""
        return np.concatenate([j6[..., b.rows, :] for b, j6 in zip(self.blocks, jacobians)], -2)

    def error(self, frames: list[tuple[np.ndarray, np.ndarray, np.ndarray]], target: np.ndarray):
        """The error (..., size) and its Jacobian (..., size, k) from each block's
        ``(r, p, j6)`` (see :meth:`TaskBlock.error`)."""
        errs, jacs = [], []
        for b, sl, (r, p, j6) in zip(self.blocks, self._slices, frames):
            e, j = b.error(r, p, j6, target[..., sl])
            errs.append(e)
            jacs.append(j)
        return np.concatenate(errs, axis=-1), np.concatenate(jacs, axis=-2)
