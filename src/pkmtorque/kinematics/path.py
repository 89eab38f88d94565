"""Paths: IK along many poses and the actuation matrix at every sample.

Two routes give the same numbers (each within the solver tolerance of the exact solution):

- sequential: continuation from sample to sample (:mod:`.continuation`), Pinocchio at every
  step; works for every mechanism;
- batched (paths of at least ``BATCH_MIN_SAMPLES`` samples of mechanisms
  :class:`~.batch.BatchKinematics` supports), level by level:

  1. ``FIRST_LEVEL`` samples spread evenly along the path are solved sequentially (which
     guards against branch jumps);
  2. each next level holds ``REFINE`` times as many samples (the last level all of them); each
     new sample starts from a cubic Hermite interpolation between its solved neighbours, with
     the continuation tangents ``dq/dk = A^+ [0; dx/dk]``, and Newton corrections run on all
     of them at once, solved block by block (:mod:`.blocks`);
  3. every sample must converge, keep the first sample's working mode (the sign of the
     kinematic determinant) and need only a correction small beside its distance to its
     neighbours; otherwise the whole path takes the sequential route;
  4. the results are cross-checked against Pinocchio at five of the samples the batch solved
     (loop residual, pose and both Jacobians to 1e-9): a disagreement also means the
     sequential route.

  The sequential work is thus a fixed handful of samples whatever the path's length (its
  Newton steps one LU solve each where the system is square, :meth:`KinematicSystem.step`);
  that fixed cost and numpy's per-call overhead in each batched evaluation (about 1 ms on
  the Stewart platform) make short spatial paths (about 200 samples) cost 2.1-2.6 times as
  much per sample as 2000-sample ones.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..actuation import Actuation, rows_of, singularity_error
from ..dynamics import check_times, timed_derivatives
from ..errors import InputError, KinematicsError, SingularityError
from . import continuation, singular
from .batch import agrees_with_pinocchio
from .continuation import check_targets, start_configuration
from .system import KinematicSystem

if TYPE_CHECKING:  # annotations only: no import at run time
    from ..mechanism import Mechanism

__all__ = [
    "PathResult",
    "ik_path",
    "track",
    "levels",
    "working_modes",
    "BATCH_MIN_SAMPLES",
    "FIRST_LEVEL",
    "REFINE",
]

#: the batched route runs on paths of at least this many samples (by default)
BATCH_MIN_SAMPLES = 30
#: the batched route solves this many samples (evenly spread) one by one, by continuation
FIRST_LEVEL = 9
#: and then this many times as many per level, all at once, until every sample is solved
REFINE = 16


@dataclass
class PathResult:
    """Configurations along a path and the actuation matrices there.

    Attributes:
        q: (N, nq) configurations.
        poses: (N, m) task poses.
        actuation: :class:`~pkmtorque.actuation.Actuation` for the N samples.
        crossings: singularities between samples (:class:`~.singular.Crossing`), in path
            order; a sample that lands on one is flagged in ``actuation.singular`` instead.
        near_singular: indices of the samples whose ``sigma_min`` is below
            :data:`~.singular.NEAR_FRACTION` of its largest value along the path.
        t: (N,) times [s] of a timed path (``track(..., times=t)``), else ``None``.
        v: (N, nv) loop-consistent velocities along a timed path, else ``None``.
        a: (N, nv) loop-consistent accelerations along a timed path, else ``None``.
        period: the period [s] of a periodic timed path, else ``None`` (see
            :func:`pkmtorque.dynamics.timed_derivatives`).
    """

    q: np.ndarray
    poses: np.ndarray
    actuation: Actuation
    crossings: tuple[singular.Crossing, ...] = ()
    near_singular: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    t: np.ndarray | None = None
    v: np.ndarray | None = None
    a: np.ndarray | None = None
    period: float | None = None

    @property
    def j(self) -> np.ndarray:
        return self.actuation.j

    def check_regular(self, name: str = "") -> None:
        """Raise :class:`SingularityError` at the first singular sample or crossing.

        Args:
            name: the mechanism's name, for the message.
        """
        flags = np.asarray(self.actuation.singular)
        bad = np.flatnonzero(flags != "")
        first = int(bad[0]) if bad.size else None
        cross = self.crossings[0] if self.crossings else None
        if cross is not None and (first is None or cross.segment[0] < first):
            raise SingularityError(
                f"the path crosses {cross.describe()}: its torques are unbounded there",
                cross.kind,
                cross.sigma,
                cross.segment[0],
                location=name or None,
            )
        if first is not None:
            act = self.actuation
            raise singularity_error(
                str(flags[first]),
                float(np.asarray(act.sigma_min)[first]),
                float(np.asarray(act.sigma_task)[first]),
                first,
                name,
            )


def _targets(mech: Mechanism, poses: Any) -> np.ndarray:
    mech.require_end_effector()
    targets = check_targets(poses, len(mech.task), "poses", mech.task)
    return targets[None] if targets.ndim == 1 else targets


def sequential(
    mech: Mechanism,
    targets: np.ndarray,
    q0,
    collect: bool,
    keep_a: bool = False,
    progress: Callable[[int, int], None] | None = None,
):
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
        if progress is not None and (k % 50 == 49 or k == n - 1):
            progress(k + 1, n)
    return out, jc, je, amats


def ik_path(
    mech: Mechanism, poses: Any, q0: np.ndarray | None = None, *, batched: bool | None = None
) -> np.ndarray:
    """(N, nq) configurations along (N, m) poses, on the route of :func:`track`.

    The working and assembly mode of ``q0`` (default: the seed) is kept; a jump to another
    raises :class:`BranchJumpError` naming the sample, and a sample beyond a joint's URDF
    limits a :class:`KinematicsError` naming the joint.

    Args:
        batched: force (True) or forbid (False) the batched route; default: automatic.
    """
    targets = _targets(mech, poses)
    solved = _batched(mech, targets, q0) if _use_batched(targets, batched) else None
    qs = solved[0] if solved is not None else sequential(mech, targets, q0, collect=False)[0]
    mech.check_joint_limits(qs)
    return qs


def track(
    mech: Mechanism,
    poses: Any,
    q0: np.ndarray | None = None,
    *,
    batched: bool | None = None,
    progress: Callable[[int, int], None] | None = None,
    times: Any = None,
    period: float | None = None,
) -> PathResult:
    """Path IK and the actuation matrix at every sample.

    Paths of supported mechanisms go through the batched route (see the module docstring);
    everything else, and any path where the batched route's checks fail, through sequential
    continuation. Both solve to the same tolerance (loop and task residuals below
    ``mech.tol`` = 1e-10), so their q agree to about 1e-9 and their j to about 1e-8 relative
    (each is within the tolerance of the exact solution).

    Args:
        mech: the mechanism.
        poses: (N, m) task poses.
        q0: start configuration (default: the seed); the first pose is reached from it.
        batched: force (True) or forbid (False) the batched route; default: automatic.
        progress: called as ``progress(solved, total)`` while the path is solved.
        times: (N,) strictly increasing times [s] of the poses: the result then carries
            loop-consistent velocities ``v`` and accelerations ``a`` that follow the path's
            time derivatives (:func:`pkmtorque.dynamics.timed_derivatives`).
        period: with ``times``, the path's period [s]; default: periodic when the path
            closes with evenly spaced times; ``0``: open.
    """
    targets = _targets(mech, poses)
    if times is not None:
        times = check_times(times, len(targets))  # before the work, not after it
    solved = _batched(mech, targets, q0, progress) if _use_batched(targets, batched) else None
    if solved is None:
        q, jc, je, _ = sequential(mech, targets, q0, collect=True, progress=progress)
    else:
        q, jc, je = solved
    act = mech.actuation_from_jacobians(jc, je)
    result = PathResult(
        q,
        targets,
        act,
        tuple(singular.crossings(mech, targets, q, act)),
        singular.near_singular(act),
    )
    mech.check_joint_limits(result.q)
    if times is not None:
        timed = timed_derivatives(mech, result.q, times, period, poses=targets)
        result.q, result.v, result.a = timed.q, timed.v, timed.a
        result.t, result.period = timed.grid.t, timed.grid.period
    elif period is not None:
        raise InputError("a period needs the times of the poses", key="period")
    return result


def _use_batched(targets: np.ndarray, batched: bool | None) -> bool:
    # the batched route interpolates between solved samples: it needs a few more samples than
    # the first level solves one by one
    if batched is None:
        return len(targets) >= BATCH_MIN_SAMPLES
    return batched and len(targets) > FIRST_LEVEL


def levels(n: int) -> list[np.ndarray]:
    """The sample sets solved in turn: :data:`FIRST_LEVEL` samples by continuation, then
    :data:`REFINE` times as many per level, the last level every sample; a level from which
    every sample lies within ``2 * REFINE`` is followed by the last (one batched level fewer:
    paths of 130-257 samples take one, of 2050-4097 two)."""
    out = [np.unique(np.round(np.linspace(0, n - 1, min(n, FIRST_LEVEL))).astype(int))]
    while out[-1].size < n:
        last = (out[-1].size - 1) * 2 * REFINE + 1 >= n  # (also where REFINE alone reaches n)
        k = (out[-1].size - 1) * REFINE + 1
        nxt = np.arange(n) if last else np.round(np.linspace(0, n - 1, k)).astype(int)
        out.append(np.union1d(out[-1], nxt))
    return out


class _Solved:
    """The samples solved so far: their q, IK system matrix A, J_c and J_e (index order).

    ``a`` is kept for the levels still to come (their continuation tangents); the last level
    merges without it, and then ``idx`` covers every sample, so the arrays are the result.
    """

    def __init__(self, idx, q, a, jc, je):
        self.idx, self.q, self.a, self.jc, self.je = idx, q, a, jc, je

    def merge(self, idx, q, a, jc, je, total: int | None = None) -> None:
        """Add the samples ``idx``; with ``total`` (the last level: every sample solved) the
        arrays are filled in place by sample index, without ``a``."""
        if total is not None:

            def fill(old, new):
                out = np.empty((total, *old.shape[1:]), old.dtype)
                out[self.idx], out[idx] = old, new
                return out

            self.q, self.jc, self.je = fill(self.q, q), fill(self.jc, jc), fill(self.je, je)
            self.idx, self.a = np.arange(total), None
            return
        order = np.argsort(np.r_[self.idx, idx], kind="stable")
        self.idx = np.r_[self.idx, idx][order]
        self.q = np.concatenate([self.q, q])[order]
        self.a = np.concatenate([self.a, a])[order]
        self.jc = np.concatenate([self.jc, jc])[order]
        self.je = np.concatenate([self.je, je])[order]


def _batched(mech: Mechanism, targets: np.ndarray, q0, progress=None):
    """The batched route: (q, J_c, J_e) at every sample, or ``None`` where it does not apply or
    its checks fail (the caller then takes the sequential route, which says where and why)."""
    bk = mech.batch
    if not bk.supported:
        return None
    n = len(targets)
    plan = levels(n)
    first = plan[0]
    try:
        q_c, jc_c, je_c, a_c = sequential(mech, targets[first], q0, collect=True, keep_a=True)
    except KinematicsError:
        return None
    done = _Solved(first, q_c, np.array(a_c), jc_c, je_c)
    if progress is not None:
        progress(first.size, n)
    sys0 = KinematicSystem(mech, "ik", target=targets[0])
    _, a0 = sys0(q_c[0])
    sys0.signature(a0)  # (picks the square rows where there are)
    mode = working_modes(mech, sys0, a0[None])  # the working mode (None with idle motions)
    unwrapped = targets.copy()
    wraps = mech.task_map.wraps
    if wraps.any():
        unwrapped[:, wraps] = np.unwrap(targets[:, wraps], axis=0)
    dx = np.gradient(unwrapped, axis=0)  # d pose / d sample index
    for level in plan[1:]:
        new = np.setdiff1d(level, done.idx)
        out = _solve_level(mech, bk, targets, dx, done, new, mode, sys0)
        if out is None:
            return None
        last = level.size == n
        done.merge(new, *out, total=n if last else None)
        if progress is not None:
            progress(done.idx.size, n)
    # the first level is Pinocchio's own: the check is on the samples the batch solved
    batched = np.setdiff1d(done.idx, first)
    if not agrees_with_pinocchio(mech, done.q, done.jc, done.je, targets, 5, batched):
        return None
    return done.q, done.jc, done.je


def _solve_level(mech, bk, targets, dx, done: _Solved, new: np.ndarray, mode, sys0):
    """Newton on the samples ``new`` from cubic Hermite guesses between their solved
    neighbours, all at once; ``None`` where a sample fails to converge, changes mode or needs
    a correction that is not small beside its distance to its neighbours."""
    left = np.searchsorted(done.idx, new) - 1
    right = left + 1
    # continuation tangents dq/dk = A^+ [0; dx/dk] at the solved samples
    f_t = np.concatenate([np.zeros((done.idx.size, mech.nc)), dx[done.idx]], axis=1)
    tangents = _newton_step(mech, done.a, f_t)
    if tangents is None:
        return None
    k0, k1 = done.idx[left], done.idx[right]
    h = (k1 - k0)[:, None].astype(float)
    s = (new - k0)[:, None] / h
    d = bk.difference(done.q[left], done.q[right])
    delta = (
        (s**3 - 2 * s**2 + s) * h * tangents[left]
        + (-2 * s**3 + 3 * s**2) * d
        + (s**3 - s**2) * h * tangents[right]
    )
    guess = bk.integrate(done.q[left], delta)
    qs, goal = guess, targets[new]
    for _ in range(8):
        ev = bk.evaluate(qs, goal)
        err = np.abs(ev.f).max(axis=1)
        if err.max() < mech.tol:
            break
        step = _newton_step(mech, ev.a, ev.f)
        if step is None:
            return None
        step[err < mech.tol] = 0.0
        qs = bk.integrate(qs, -step)
    else:
        return None
    if mode is not None and np.any(working_modes(mech, sys0, ev.a) != mode):
        return None
    corr = np.linalg.norm(bk.difference(guess, qs), axis=1)
    near = np.minimum(
        np.linalg.norm(bk.difference(done.q[left], qs), axis=1),
        np.linalg.norm(bk.difference(done.q[right], qs), axis=1),
    )
    if np.any(corr > continuation.CORRECTION_RATIO * near + 1e-9):
        return None
    return qs, ev.a, ev.jc, ev.je


def working_modes(mech: Mechanism, system: KinematicSystem, a: np.ndarray) -> np.ndarray | None:
    """The working modes of N samples, (N, k) signs as :meth:`KinematicSystem.signature`
    gives them one by one; ``None`` where the system is not square."""
    rows, solver = mech.system_rows, mech.system_solver
    if solver is not None and solver.square and rows.size == mech.nv:
        return solver.det_signs(rows_of(a, rows))
    if not system.rows.size:
        return None
    return np.sign(np.linalg.det(a[:, system.rows]))[:, None]


def _newton_step(mech: Mechanism, a: np.ndarray, f: np.ndarray) -> np.ndarray | None:
    """The minimum-norm solutions A^+ F for N samples (Newton steps, tangents): on the
    system's independent rows, block by block where the mechanism's structure allows
    (``None`` where a block is singular at some sample)."""
    rows = mech.system_rows
    if not rows.size:
        return (np.linalg.pinv(a, rcond=1e-10) @ f[..., None])[..., 0]
    try:
        a_r = rows_of(a, rows)
        f_r = f if a_r is a else f[:, rows]
        if mech.system_solver is not None:
            return mech.system_solver.solve(a_r, f_r)
        at = np.swapaxes(a_r, 1, 2)
        return (at @ np.linalg.solve(a_r @ at, f_r[..., None]))[..., 0]
    except np.linalg.LinAlgError:
        return None
