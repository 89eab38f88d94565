"""Paths: IK along many poses and the actuation matrix at every sample.

Two routes give the same numbers (each within the solver tolerance of the exact solution):

- sequential: continuation from sample to sample (:mod:`.continuation`), Pinocchio at every
  step; works for every mechanism;
- batched (long paths of mechanisms :class:`~.batch.BatchKinematics` supports):

  1. a coarse subset of the path (about one sample in ``stride``) is solved sequentially (which
     guards against branch jumps);
  2. every other sample starts from a cubic Hermite interpolation between the coarse
     solutions, with the continuation tangents ``dq/dk = A^+ [0; dx/dk]``;
  3. Newton corrections run on all samples at once; each sample must converge, keep the
     coarse solution's working mode (sign of the kinematic determinant) and need only a small
     correction; otherwise the whole path falls back to the sequential route;
  4. the results are cross-checked against Pinocchio at a handful of samples (loop residual,
     pose and both Jacobians to 1e-9): a disagreement also means the sequential route.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..actuation import Actuation
from ..dynamics import check_times, timed_derivatives
from ..errors import InputError, KinematicsError
from . import continuation
from .continuation import check_targets, start_configuration
from .newton import min_norm_step
from .system import KinematicSystem

if TYPE_CHECKING:  # annotations only: no import at run time
    from ..mechanism import Mechanism

__all__ = ["PathResult", "ik_path", "track", "BATCH_MIN_SAMPLES", "BATCH_STRIDE"]

#: the batched route runs on paths of at least this many samples
BATCH_MIN_SAMPLES = 100
#: about one sample in this many is solved sequentially on the batched route
BATCH_STRIDE = 100


@dataclass
class PathResult:
    """Configurations along a path and the actuation matrices there.

    Attributes:
        q: (N, nq) configurations.
        poses: (N, m) task poses.
        actuation: :class:`~pkmtorque.actuation.Actuation` for the N samples.
        t: (N,) times [s] of a timed path (``track(..., times=t)``), else ``None``.
        v: (N, nv) loop-consistent velocities along a timed path, else ``None``.
        a: (N, nv) loop-consistent accelerations along a timed path, else ``None``.
        period: the period [s] of a periodic timed path, else ``None`` (see
            :func:`pkmtorque.dynamics.timed_derivatives`).
    """

    q: np.ndarray
    poses: np.ndarray
    actuation: Actuation
    t: np.ndarray | None = None
    v: np.ndarray | None = None
    a: np.ndarray | None = None
    period: float | None = None

    @property
    def j(self) -> np.ndarray:
        return self.actuation.j


def _targets(mech: Mechanism, poses: Any) -> np.ndarray:
    mech.require_end_effector()
    targets = check_targets(poses, len(mech.task), "poses", mech.task)
    return targets[None] if targets.ndim == 1 else targets


def sequential(mech: Mechanism, targets: np.ndarray, q0, collect: bool, keep_a: bool = False):
    """Continuation along (N, m) targets.

    Returns:
        (q (N, nq), loop Jacobians, task Jacobians, system matrices): the Jacobians (N, nc, nv)
        and (N, m, nv) with ``collect`` (else ``None``), the list of system matrices A at every
        sample with ``keep_a`` (for tangents; else ``None``).
    """
    n = len(targets)
    out = np.empty((n, mech.nq))
    jc = np.empty((n, mech.nc, mech.nv)) if collect else None
    je = np.empty((n, len(mech.task), mech.nv)) if collect else None
    amats = [] if keep_a else None
    system = KinematicSystem(mech, "ik")
    q = start_configuration(mech, q0)
    x_prev = mech.pose(q)
    for k in range(n):
        system.final_target = targets[k]
        q = continuation.continue_to(system, q, x_prev, targets[k], k)
        out[k] = q
        x_prev = targets[k]
        if keep_a:
            amats.append(system.a)  # evaluated at q by the accepted Newton step
        if collect:
            # the system was last evaluated at q: its loop Jacobian is current
            jc[k] = system.jc if system.jc is not None else mech.loop_jacobian(q)
            je[k] = mech.task_jacobian(q)
    return out, jc, je, amats


def ik_path(mech: Mechanism, poses: Any, q0: np.ndarray | None = None) -> np.ndarray:
    """(N, nq) configurations along (N, m) poses, each warm-started from the previous one.

    The working and assembly mode of ``q0`` (default: the seed) is kept; a jump to another
    raises :class:`BranchJumpError` naming the sample, and a sample beyond a joint's URDF
    limits a :class:`KinematicsError` naming the joint.
    """
    qs = sequential(mech, _targets(mech, poses), q0, collect=False)[0]
    mech.check_joint_limits(qs)
    return qs


def track(
    mech: Mechanism,
    poses: Any,
    q0: np.ndarray | None = None,
    *,
    batched: bool | None = None,
    times: Any = None,
    period: float | None = None,
) -> PathResult:
    """Path IK and the actuation matrix at every sample.

    Long paths of supported mechanisms go through the batched route (see the module
    docstring); everything else, and any path where the batched route's checks fail, through
    sequential continuation. Both solve to the same tolerance (loop and task residuals below
    ``mech.tol`` = 1e-10), so their q agree to about 1e-9 and their j to about 1e-8 relative
    (each is within the tolerance of the exact solution).

    Args:
        mech: the mechanism.
        poses: (N, m) task poses.
        q0: start configuration (default: the seed); the first pose is reached from it.
        batched: force (True) or forbid (False) the batched route; default: automatic.
        times: (N,) strictly increasing times [s] of the poses: the result then carries
            loop-consistent velocities ``v`` and accelerations ``a`` that follow the path's
            time derivatives (:func:`pkmtorque.dynamics.timed_derivatives`).
        period: with ``times``, the path's period [s]; default: periodic when the path
            closes with evenly spaced times; ``0``: open.
    """
    targets = _targets(mech, poses)
    if times is not None:
        times = check_times(times, len(targets))  # before the work, not after it
    use = batched if batched is not None else len(targets) >= BATCH_MIN_SAMPLES
    # (the batched route interpolates between coarse samples: it needs a few)
    result = _track_batched(mech, targets, q0) if use and len(targets) >= 3 else None
    if result is None:
        q, jc, je, _ = sequential(mech, targets, q0, collect=True)
        result = PathResult(q, targets, mech.actuation_from_jacobians(jc, je))
    mech.check_joint_limits(result.q)
    if times is not None:
        timed = timed_derivatives(mech, result.q, times, period, poses=targets)
        result.q, result.v, result.a = timed.q, timed.v, timed.a
        result.t, result.period = timed.grid.t, timed.grid.period
    elif period is not None:
        raise InputError("a period needs the times of the poses", key="period")
    return result


def _hermite_guess(mech, bk, targets, coarse, q_c, a_c, wraps) -> np.ndarray:
    """Cubic Hermite interpolation between the coarse solutions, in the tangent space of the
    left one, with the continuation tangents dq/dk = A^+ [0; dx/dk]."""
    n = len(targets)
    unwrapped = targets.copy()
    if wraps.any():
        unwrapped[:, wraps] = np.unwrap(targets[:, wraps], axis=0)
    dx = np.gradient(unwrapped, axis=0)
    tangents = np.empty((len(coarse), mech.nv))
    for i, k in enumerate(coarse):
        tangents[i] = -min_norm_step(a_c[i], np.concatenate([np.zeros(mech.nc), dx[k]]))
    seg = np.searchsorted(coarse, np.arange(n), side="right") - 1
    seg = np.clip(seg, 0, len(coarse) - 2) if len(coarse) > 1 else np.zeros(n, int)
    nxt = np.minimum(seg + 1, len(coarse) - 1)
    k0, k1 = coarse[seg], coarse[nxt]
    h = np.maximum(k1 - k0, 1)[:, None]
    s = ((np.arange(n) - k0) / h[:, 0])[:, None]
    d = bk.difference(q_c[seg], q_c[nxt])
    delta = (
        (s**3 - 2 * s**2 + s) * h * tangents[seg]
        + (-2 * s**3 + 3 * s**2) * d
        + (s**3 - s**2) * h * tangents[nxt]
    )
    return bk.integrate(q_c[seg], delta)


def _track_batched(mech: Mechanism, targets: np.ndarray, q0) -> PathResult | None:
    """The batched route; ``None`` where it does not apply or its checks fail."""
    bk = mech.batch
    if not bk.supported:
        return None
    n = len(targets)
    coarse = np.unique(np.r_[np.arange(0, n, BATCH_STRIDE), n - 1])
    try:
        q_c, _, _, a_c = sequential(mech, targets[coarse], q0, collect=False, keep_a=True)
    except KinematicsError:
        return None  # the sequential route says where, with the sample's own index
    q_guess = _hermite_guess(mech, bk, targets, coarse, q_c, a_c, mech.task_map.wraps)
    qs = q_guess
    sys0 = KinematicSystem(mech, "ik", target=targets[0])
    _, a0 = sys0(q_c[0])
    sig0 = sys0.signature(a0)
    rows = sys0.rows
    for _ in range(8):
        ev = bk.evaluate(qs, targets)
        err = np.abs(ev.f).max(axis=1)
        if err.max() < mech.tol:
            break
        if rows.size:
            dq = -np.linalg.solve(ev.a[:, rows], ev.f[:, rows, None])[..., 0]
        else:
            dq = -(np.linalg.pinv(ev.a, rcond=1e-10) @ ev.f[..., None])[..., 0]
        dq[err < mech.tol] = 0.0
        qs = bk.integrate(qs, dq)
    else:
        return None
    # same working mode everywhere, small corrections, and Pinocchio agrees
    if rows.size and np.any(np.sign(np.linalg.det(ev.a[:, rows])) != sig0):
        return None
    corr = np.linalg.norm(bk.difference(q_guess, qs), axis=1)
    step = np.linalg.norm(np.gradient(qs, axis=0), axis=1) if n > 1 else np.zeros(n)
    if np.any(corr > continuation.CORRECTION_RATIO * step + 1e-9):
        return None
    if not mech.cross_check(qs, ev.jc, ev.je, targets):
        return None
    return PathResult(qs, targets, mech.actuation_from_jacobians(ev.jc, ev.je))
