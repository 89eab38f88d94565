"""The spanning tree's quantities at N configurations: Jacobians, inverse dynamics, masses.

Everything the dynamics of the loops is built from, evaluated for a batch ``(N, nq)`` at once:

- :func:`jacobians`: the loop Jacobians ``J_c`` (N, nc, nv) and the task rows ``J_e`` (N, m, nv)
  of the end-effector Jacobian, from the mechanism's vectorised kinematics where it applies
  (cross-checked against Pinocchio at a few samples, as :meth:`Mechanism.actuation` does) and
  from Pinocchio sample by sample otherwise;
- :func:`generalized_forces`: ``h = M(q) a + b(q, v)`` (N, nv) with gravity, by Pinocchio's
  recursive Newton-Euler algorithm (``pin.rnea``, one C++ call per sample);
- :func:`mass_matrices`: ``M(q)`` (N, nv, nv) by ``pin.crba`` (symmetrised);
- :func:`gravity_vector` and :data:`GRAVITY`: the world gravity a computation uses.

``b`` holds the Coriolis, centrifugal and gravity terms; a link without ``<inertial>`` in the
URDF weighs nothing. Pinocchio reads the gravity from ``model.gravity``: a call with another
gravity than the model's sets it for the duration of the call and restores it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ShapeError, as_float_array

if TYPE_CHECKING:  # annotations only
    from ..mechanism import Mechanism

__all__ = [
    "GRAVITY",
    "gravity_vector",
    "motion_array",
    "jacobians",
    "generalized_forces",
    "mass_matrices",
]

#: the default world gravity [m/s²] (a mechanism file's ``gravity:`` replaces it)
GRAVITY = (0.0, 0.0, -9.81)
#: batches at least this long take the vectorised kinematics (when supported)
BATCH_MIN = 16


def gravity_vector(value: Any, key: str = "gravity") -> np.ndarray:
    """A world gravity vector (3,) [m/s²], checked.

    Args:
        value: three finite numbers.
        key: the parameter's name, for the error.

    Raises:
        ShapeError: not three finite numbers (``key`` set).
    """
    g = as_float_array(value, key)
    if g.shape != (3,):
        raise ShapeError(f"expected three numbers [gx, gy, gz], got shape {g.shape}", key=key)
    if not np.all(np.isfinite(g)):
        raise ShapeError("NaN or infinite values", key=key, value=g.tolist())
    return np.array(g)


def motion_array(value: Any, n: int, nv: int, key: str) -> np.ndarray:
    """Velocities or accelerations (N, nv): ``None`` is zero; one (nv,) row is for a single
    configuration (N = 1).

    Raises:
        ShapeError: another shape, or NaN / infinite values (``key`` set).
    """
    if value is None:
        return np.zeros((n, nv))
    x = as_float_array(value, key)
    if x.shape == (nv,) and n == 1:
        x = x[None]
    if x.shape != (n, nv):
        want = f"({nv},)" if n == 1 else f"({n}, {nv})"
        raise ShapeError(
            f"expected shape {want}, one row per configuration, got {x.shape}", key=key
        )
    if not np.all(np.isfinite(x)):
        raise ShapeError("NaN or infinite values", key=key)
    return x


@contextlib.contextmanager
def _gravity(model: pin.Model, g: np.ndarray) -> Iterator[None]:
    """Pinocchio's ``model.gravity`` set to ``g`` inside the block (restored after)."""
    old = pin.Motion(model.gravity)
    same = np.array_equal(old.linear, g) and not old.angular.any()
    if not same:
        model.gravity = pin.Motion(np.asarray(g, dtype=float), np.zeros(3))
    try:
        yield
    finally:
        if not same:
            model.gravity = old


def generalized_forces(
    mech: Mechanism, qs: np.ndarray, vs: np.ndarray, accs: np.ndarray, gravity: np.ndarray
) -> np.ndarray:
    """``h = M a + b(q, v)`` (N, nv) [N·m or N] of the spanning tree under ``gravity``.

    Args:
        mech: the mechanism.
        qs: (N, nq) configurations; vs, accs: (N, nv) velocities and accelerations.
        gravity: (3,) world gravity [m/s²].
    """
    model = mech.model
    data = model.createData()
    out = np.empty((len(qs), model.nv))
    with _gravity(model, gravity):
        for k in range(len(qs)):
            out[k] = pin.rnea(model, data, qs[k], vs[k], accs[k])
    return out


def mass_matrices(mech: Mechanism, qs: np.ndarray) -> np.ndarray:
    """The joint-space mass matrices ``M(q)`` (N, nv, nv) [kg, kg·m², ...] (``pin.crba``)."""
    model = mech.model
    data = model.createData()
    out = np.empty((len(qs), model.nv, model.nv))
    for k in range(len(qs)):
        m = pin.crba(model, data, qs[k])
        out[k] = np.triu(m) + np.triu(m, 1).T  # crba fills the upper triangle
    return out


def jacobians(mech: Mechanism, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Loop Jacobians (N, nc, nv) and task rows of the end-effector Jacobian (N, m, nv).

    The vectorised kinematics (``mech.batch``) serves batches of :data:`BATCH_MIN` or more
    where it is supported and agrees with Pinocchio at a few samples; Pinocchio, sample by
    sample, serves the rest.
    """
    n = len(qs)
    if n >= BATCH_MIN and mech.batch.supported:
        jc, je = mech.batch.jacobians(qs)
        if mech.cross_check(qs, jc, je, samples=5):
            return jc, je
    jc = np.empty((n, mech.nc, mech.nv))
    je = np.empty((n, len(mech.task), mech.nv))
    for k in range(n):
        jc[k], je[k] = mech.jacobians(qs[k])
    return jc, je
