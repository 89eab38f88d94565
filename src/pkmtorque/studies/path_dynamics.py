"""The dynamic side of a path study: weights, inertia, loop forces and duty figures.

:func:`path_loads` turns a tracked path, the wrench, the path's times and the gravity into
the load the actuators must deliver at every sample (:func:`pkmtorque.dynamics.required_wrench`)
and, for a timed path, its velocities and accelerations (:func:`pkmtorque.dynamics.
timed_derivatives`: periodic differentiation where the path closes) and the static load
beside it (gravity only) for comparison. :func:`method_loads` gives, for one method's
torques, the loop forces (:func:`pkmtorque.dynamics.internal_forces`) and, on a timed path,
the duty figures (:func:`pkmtorque.dynamics.duty`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import dynamics

__all__ = ["PathLoads", "path_loads", "method_loads"]


@dataclass
class PathLoads:
    """What the actuators carry along a path, beyond the end-effector's wrench.

    Attributes:
        gravity: (3,) the world gravity [m/s²], or ``None`` (weightless: the paper's statics).
        required: (N, m) the wrench the actuators deliver at every sample [N, N·m]
            (``j tau == required``).
        grid: the path's times (:class:`pkmtorque.dynamics.TimeGrid`), ``None`` if untimed.
        v, a: (N, nv) velocities and accelerations along a timed path, else ``None``.
        static: (N, m) the required wrench without inertia (gravity only) on a timed path,
            else ``None``.
        speed: (N, n) the actuator speeds along a timed path [rad/s or m/s], else ``None``.
        weighs: whether the weights change the wrench the actuators deliver (gravity normal
            to a planar mechanism's plane does not).
    """

    gravity: np.ndarray | None
    required: np.ndarray
    grid: dynamics.TimeGrid | None = None
    v: np.ndarray | None = None
    a: np.ndarray | None = None
    static: np.ndarray | None = None
    speed: np.ndarray | None = None
    weighs: bool = False

    @property
    def timed(self) -> bool:
        return self.grid is not None

    @property
    def dynamic(self) -> bool:
        """Whether anything but the wrench loads the actuators: motion, or weights that the
        task feels (gravity normal to a planar mechanism's plane does not)."""
        return self.timed or self.weighs


def path_loads(
    mech,
    q: np.ndarray,
    poses: np.ndarray,
    wrench: np.ndarray,
    *,
    times: Any = None,
    period: float | None = None,
    gravity: Any = None,
) -> tuple[np.ndarray, PathLoads]:
    """The loads along a tracked path.

    Args:
        mech: the mechanism.
        q: (N, nq) the tracked configurations; poses: (N, m) the poses they solve.
        wrench: (m,) or (N, m) the wrench the end-effector exerts [N, N·m].
        times: (N,) times of the samples [s], or ``None`` (statics).
        period: the path's period [s] (default: detected where the path closes).
        gravity: (3,) world gravity [m/s²], or ``None`` for none.

    Returns:
        The configurations (refined to rounding on a timed path) and the :class:`PathLoads`.
    """
    g = None if gravity is None else dynamics.gravity_vector(gravity)
    n = len(q)
    w = np.broadcast_to(np.asarray(wrench, dtype=float), (n, len(mech.task)))
    zero_g = np.zeros(3) if g is None else g
    if times is None:
        if g is None or not g.any():
            return q, PathLoads(g, np.array(w))
        required = mech.required_wrench(q, wrench=w, gravity=g)
        return q, PathLoads(g, required, weighs=_weighs(required, w))
    motion = dynamics.timed_derivatives(mech, q, times, period, poses=poses)
    q = motion.q
    required = mech.required_wrench(q, motion.v, motion.a, w, zero_g)
    static = mech.required_wrench(q, wrench=w, gravity=zero_g)
    speed = motion.v[:, mech.actuator_dofs]
    weighs = _weighs(static, w)
    return q, PathLoads(g, required, motion.grid, motion.v, motion.a, static, speed, weighs)


def _weighs(required: np.ndarray, w: np.ndarray) -> bool:
    """Whether the weights change the wrench the actuators deliver (beyond rounding)."""
    scale = max(1.0, float(np.abs(w).max(initial=0.0)))
    return bool(np.any(np.abs(required - w) > 1e-12 * scale))


def method_loads(
    mech, q: np.ndarray, loads: PathLoads, wrench: np.ndarray, tau: np.ndarray
) -> tuple[dynamics.LoopForces | None, dynamics.Duty | None]:
    """One method's loop forces (``None`` without loops) and duty figures (``None`` on an
    untimed path) along the path."""
    forces = None
    if mech.loops:
        g = np.zeros(3) if loads.gravity is None else loads.gravity
        forces = dynamics.internal_forces(mech, q, tau, loads.v, loads.a, wrench, g)
    duty = None
    if loads.timed:
        duty = dynamics.duty(tau, loads.speed, loads.grid, mech.actuated)
    return forces, duty
