"""Loop-closure constraints: one class per loop type, evaluated for one or for N configurations.

A loop joins two frames ``a`` and ``b`` of the spanning tree. Like mink's equality-constraint
task, each type gives a residual ``r(q)`` that vanishes when the loop is closed and its exact
derivative ``J`` with ``dr/dt = J v`` for the generalised velocity ``v`` (so that finite
differences along ``pin.integrate(q, h e_i)`` reproduce ``J[:, i]``, away from the solution too).

- ``point`` (3): ``r = p_b - p_a`` in the world [m].
- ``revolute`` (5): the point residual and ``[x_a . z_b, y_a . z_b]``, the z axis of ``b`` seen
  in ``a`` off the z axis [-]; zero for parallel (and anti-parallel, which assembly rejects) axes.
- ``frame`` (6): the point residual and ``log3(R_a^T R_b)`` [rad].

Each class is written once, on stacked arrays (:mod:`pkmtorque.lie`): the frames' world
rotations ``(..., 3, 3)`` and positions ``(..., 3)``, and ``d = J_b - J_a`` ``(..., 6, k)``,
the difference of the two frames' LOCAL_WORLD_ALIGNED Jacobians (linear rows first) on any k
velocity columns. With no leading axis it serves :class:`~pkmtorque.mechanism.Mechanism` at one
configuration (Pinocchio's placements and Jacobians); with a leading axis of N it serves the
batched kinematics of a path (:mod:`pkmtorque.kinematics.batch`). Adding a loop type is one
subclass here (its ``type``, ``size``, ``units``, ``rotation_residual`` and
``rotation_operator``) and
its tests.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from . import lie

__all__ = ["LoopConstraint", "PointLoop", "RevoluteLoop", "FrameLoop", "LOOP_CLASSES", "make_loop"]


class LoopConstraint(ABC):
    """A loop between frames ``frame_a`` and ``frame_b`` (Pinocchio frame ids ``fid_a``, ``fid_b``).

    Attributes:
        name: loop name.
        frames: the two frame names.
        fid_a, fid_b: their Pinocchio frame ids.
        type: the loop type's name in a mechanism file.
        size: number of scalar equations.
        units: unit of each residual component.
    """

    type: str = ""
    size: int = 0
    units: tuple[str, ...] = ()
    #: whether the rotation part is a ``log3`` (ill-conditioned within ``lie.NEAR_PI`` of pi)
    rotation_is_log: bool = False

    def __init__(self, name: str, frames: tuple[str, str], fids: tuple[int, int]):
        self.name = name
        self.frames = tuple(frames)
        self.fid_a, self.fid_b = fids

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r}, {self.frames[0]!r} = {self.frames[1]!r})"

    def residual(self, ra: np.ndarray, pa: np.ndarray, rb: np.ndarray, pb: np.ndarray):
        """The closure error, (..., size): the position gap, then the rotation part."""
        rot = self.rotation_residual(ra, rb)
        gap = pb - pa
        return gap if rot is None else np.concatenate([gap, rot], axis=-1)

    def jacobian(
        self, ra: np.ndarray, rb: np.ndarray, d: np.ndarray, operator: np.ndarray | None = None
    ) -> np.ndarray:
        """d residual / dt = J v, (..., size, k), from ``d = J_b - J_a`` (..., 6, k).

        The Jacobian is linear in d: ``[d_lin; R d_ang]`` with R the
        :meth:`rotation_operator` (pass it as ``operator`` to apply one R to several d's).
        """
        if operator is None:
            operator = self.rotation_operator(ra, rb)
        if operator is None:
            return d[..., :3, :]
        return np.concatenate([d[..., :3, :], operator @ d[..., 3:, :]], axis=-2)

    @abstractmethod
    def rotation_residual(self, ra: np.ndarray, rb: np.ndarray) -> np.ndarray | None:
        """The rotation part of the residual (..., size - 3), or ``None`` for none."""

    @abstractmethod
    def rotation_operator(self, ra: np.ndarray, rb: np.ndarray) -> np.ndarray | None:
        """R (..., size - 3, 3) with d(rotation residual)/dt = R (w_b - w_a) for the frames'
        world angular velocities, or ``None`` for no rotation part."""

    def axis_cosine(self, ra: np.ndarray, rb: np.ndarray) -> np.ndarray | float:
        """cos of the angle between the two frames' z axes (+1 aligned, -1 opposed)."""
        return np.sum(ra[..., :, 2] * rb[..., :, 2], axis=-1)

    @property
    def needs_aligned_axes(self) -> bool:
        """Whether the loop's rotation residual also vanishes for opposed z axes (a closure
        that assembly must reject)."""
        return False


class PointLoop(LoopConstraint):
    """Frame origins coincide (3 equations): a spherical joint, or a planar revolute."""

    type = "point"
    size = 3
    units = ("m", "m", "m")

    def rotation_residual(self, ra, rb):
        return None

    def rotation_operator(self, ra, rb):
        return None


class RevoluteLoop(LoopConstraint):
    """Origins coincide and z axes stay aligned (5 equations): a revolute joint about z."""

    type = "revolute"
    size = 5
    units = ("m", "m", "m", "-", "-")

    def rotation_residual(self, ra, rb):
        # z_b in the frame of a: R_a^T z_b, off its z axis
        return np.einsum("...ji,...j->...i", ra[..., :2], rb[..., :, 2])

    def rotation_operator(self, ra, rb):
        # d(R_a^T z_b)/dt = -R_a^T [z_b]x (w_b - w_a)
        return -lie.swap(ra[..., :2]) @ lie.skew(rb[..., :, 2])

    @property
    def needs_aligned_axes(self) -> bool:
        return True


class FrameLoop(LoopConstraint):
    """Placements coincide (6 equations): a weld."""

    type = "frame"
    size = 6
    units = ("m", "m", "m", "rad", "rad", "rad")
    rotation_is_log = True

    def rotation_residual(self, ra, rb):
        return lie.log3(lie.swap(ra) @ rb)

    def rotation_operator(self, ra, rb):
        # d log3(R)/dt = Jlog3(R) R_b^T (w_b - w_a) for R = R_a^T R_b
        return lie.jlog3(lie.log3(lie.swap(ra) @ rb)) @ lie.swap(rb)


LOOP_CLASSES: dict[str, type[LoopConstraint]] = {
    cls.type: cls for cls in (PointLoop, RevoluteLoop, FrameLoop)
}


def make_loop(
    type_: str, name: str, frames: tuple[str, str], fids: tuple[int, int]
) -> LoopConstraint:
    """Build the loop constraint of the given type (see :data:`LOOP_CLASSES`)."""
    return LOOP_CLASSES[type_](name, frames, fids)
