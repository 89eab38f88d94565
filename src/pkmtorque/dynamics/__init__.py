"""Dynamics through the loops: gravity and inertia in the torques, timed paths, loop forces,
duty figures.

The actuation matrix maps actuator efforts to the wrench the end-effector exerts,
``w = j @ tau`` (statics). With masses, gravity and motion the actuators must also carry the
mechanism itself. Everything follows from the spanning tree's dynamics with the loops closed
by multipliers ``lambda`` and the end-effector exerting ``w`` on its environment::

    M(q) a + b(q, v) = S^T tau + J_c^T lambda - J_e^T w

(``M`` the tree's mass matrix, ``b`` its Coriolis, centrifugal and gravity terms from the
URDF's inertials, ``S`` the actuated selection, ``J_c`` the loop Jacobian, ``J_e`` the task rows
of the end-effector Jacobian). Projected on the loop-closing velocities ``G`` (``J_c G = 0``)
with the statics identity ``G^T S^T tau = G^T J_e^T (j tau)`` of ``j``::

    j tau = w + (J_e G)^-T G^T (M a + b)  =  required wrench

so any distribution method holds a dynamic load unchanged:
``pk.distribute(j, mech.required_wrench(q, v, a, wrench))``.

- :mod:`.evaluation`: ``M a + b`` (``pin.rnea``), the loops' wrench rows and the task rows,
  and ``M`` (``pin.crba``) at N configurations; the gravity vector (:data:`GRAVITY` by
  default, a mechanism file's ``gravity:`` otherwise).
- :mod:`.inverse`: :func:`required_wrench`; idle motions (a rod spinning between two spherical
  joints) take the accelerations the dynamics impose, ``G_i^T (M a + b) = 0``
  (:func:`dynamic_acceleration`); :func:`internal_forces`, the wrench each loop's joint
  transmits (:class:`LoopForces`), for bearing sizing.
- :mod:`.timing`: :func:`timed_derivatives`, loop-consistent velocities and accelerations
  along a path sampled in time (periodic differentiation where the path closes).
- :mod:`.duty`: :func:`duty`, peak and RMS effort, peak speed and power, positive work per
  cycle and the copper-loss proxy per actuator (:class:`Duty`).

Validated against Pinocchio's constrained forward dynamics (``pin.constraintDynamics`` with
the loops as rigid constraints): under the distributed torques it reproduces the planned
accelerations (tests/test_dynamics_validation.py).
"""

from __future__ import annotations

from .duty import DUTY_FIELDS, Duty, duty
from .evaluation import (
    GRAVITY,
    GravityAttribute,
    TreeTerms,
    generalized_forces,
    gravity_vector,
    mass_matrices,
    tree_terms,
    wrench_rows,
)
from .inverse import (
    LoopForces,
    dynamic_acceleration,
    internal_forces,
    required_wrench,
    resolve_gravity,
)
from .timing import (
    STENCIL,
    TimedMotion,
    TimeGrid,
    check_times,
    fd_weights,
    polish,
    time_grid,
    timed_derivatives,
)

__all__ = [
    "GRAVITY",
    "GravityAttribute",
    "STENCIL",
    "DUTY_FIELDS",
    "Duty",
    "LoopForces",
    "TimeGrid",
    "TimedMotion",
    "polish",
    "required_wrench",
    "dynamic_acceleration",
    "internal_forces",
    "timed_derivatives",
    "time_grid",
    "check_times",
    "duty",
    "fd_weights",
    "gravity_vector",
    "resolve_gravity",
    "generalized_forces",
    "mass_matrices",
    "tree_terms",
    "wrench_rows",
    "TreeTerms",
]
