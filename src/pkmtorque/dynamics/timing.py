"""Timed paths: velocities and accelerations along configurations sampled in time.

Given the configurations ``q_k`` of a tracked path at times ``t_k``, :func:`timed_derivatives`
returns loop-consistent velocities and accelerations (N, nv) that follow the path's own time
derivatives:

1. **Differentiation on the configuration manifold.** Around every sample, the neighbours are
   read in the local chart ``delta_j = difference(q_k, q_j)`` (Pinocchio's Lie-group
   difference; a 1-DOF revolute joint's angle differences are wrapped to (-pi, pi], so a
   crank turning round closes). Finite-difference weights for arbitrary nodes (Fornberg's
   algorithm; 7 nodes by default, sixth-order accurate) give ``v ~ d delta/dt`` and
   ``a ~ d² delta/dt²`` at ``t_k``: in the exponential chart the second derivative at the
   origin is Pinocchio's acceleration exactly (the chart's correction ``-1/2 ad(v) v``
   vanishes). A **periodic** path (see :class:`TimeGrid`) uses centred stencils that wrap
   around; an open one shifts the stencils at its ends.
2. **Loop consistency.** With the loops' wrench rows ``W J`` (a row basis of the loop
   Jacobian ``J_c``: :func:`~.evaluation.wrench_rows`), ``v`` solves
   ``[W J; J_e] v = [0; J_e v_fd]`` and ``a`` solves ``[W J; J_e] a = [-d(W J)/dt v; J_e a_fd]``
   (minimum norm): the loops stay closed to machine precision (``J_c v = 0``,
   ``J_c a + dJ_c/dt v = 0``), the task twist and its acceleration are the differentiated
   ones, and idle motions get no velocity and no acceleration (their accelerations under
   load come from the dynamics: :func:`pkmtorque.dynamics.dynamic_acceleration`). The drift
   comes from the frames' classical accelerations (``pin.getFrameClassicalAcceleration`` at
   ``a = 0``) and, for a revolute loop, the rate of its rotation rows.
3. **Refinement.** Given the poses, the configurations are first refined by Newton steps to
   rounding (:func:`polish`): the noise of a path solved to 1e-10 would reach a second time
   derivative amplified by 1/dt².
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import pinocchio as pin

from ..actuation import square_rows
from ..errors import InputError, ShapeError, as_float_array
from ..loops import FrameLoop, PointLoop
from ..paths import check_times
from .evaluation import BATCH_MIN, square_rows_of, tree_terms, wrench_rows

if TYPE_CHECKING:  # annotations only
    from ..mechanism import Mechanism

__all__ = [
    "TimeGrid",
    "TimedMotion",
    "polish",
    "check_times",
    "time_grid",
    "timed_derivatives",
    "fd_weights",
    "STENCIL",
]

#: nodes of the finite-difference stencils (odd: centred where the path allows)
STENCIL = 7
#: a path closes when its last sample is within this many median steps of its first
CLOSE_STEPS = 1.5
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_WORLD = pin.ReferenceFrame.WORLD


@dataclass(frozen=True)
class TimeGrid:
    """The times of a path's samples, and whether the path repeats.

    Attributes:
        t: (N,) strictly increasing times [s].
        period: the time after which the path repeats [s] (sample N would be sample 0 at
            ``t[0] + period``), or ``None`` for an open path.
        repeated_end: the last sample repeats the first (``t[-1] = t[0] + period``): it is
            not counted twice in integrals.
    """

    t: np.ndarray
    period: float | None = None
    repeated_end: bool = False

    @property
    def periodic(self) -> bool:
        return self.period is not None

    @property
    def duration(self) -> float:
        """The period of a periodic path, else ``t[-1] - t[0]`` [s]."""
        return float(self.period) if self.period is not None else float(self.t[-1] - self.t[0])

    def weights(self) -> np.ndarray:
        """(N,) quadrature weights [s]: ``sum(w * f)`` integrates f over one period (the
        periodic trapezoid rule, spectrally accurate for smooth periodic f) or over
        ``[t[0], t[-1]]`` (the trapezoid rule)."""
        t = self.t
        n = len(t)
        if n == 1:
            return np.array([float(self.period or 0.0)])
        w = np.empty(n)
        if self.period is None:
            w[0], w[-1] = (t[1] - t[0]) / 2, (t[-1] - t[-2]) / 2
            w[1:-1] = (t[2:] - t[:-2]) / 2
            return w
        k = n - 1 if self.repeated_end else n
        tt = t[:k]
        nxt = np.append(tt[1:], tt[0] + self.period)
        prv = np.insert(tt[:-1], 0, tt[-1] - self.period)
        w[:k] = (nxt - prv) / 2
        if self.repeated_end:
            w[-1] = 0.0
        return w


def _revolute_dofs(model: pin.Model) -> np.ndarray:
    """Velocity indices of 1-DOF revolute joints stored as an angle (nq = 1)."""
    out = []
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        if jm.nq == 1 and jm.nv == 1 and jm.shortname().startswith("JointModelR"):
            out.append(jm.idx_v)
    return np.array(out, dtype=int)


def _difference(mech: Mechanism, q0: np.ndarray, q1: np.ndarray, wrap: np.ndarray) -> np.ndarray:
    """``pin.difference`` row by row, revolute angles wrapped to (-pi, pi]."""
    bk = mech.batch
    if bk.supported:
        d = bk.difference(q0, q1)
    else:
        d = np.array([pin.difference(mech.model, a, b) for a, b in zip(q0, q1)])
        d = d.reshape(len(q0), mech.nv)
    if wrap.size:
        d[:, wrap] = (d[:, wrap] + np.pi) % (2 * np.pi) - np.pi
    return d


def time_grid(mech: Mechanism, q: np.ndarray, times: Any, period: float | None = None):
    """The :class:`TimeGrid` of a path: its times checked and whether it is periodic.

    Args:
        mech: the mechanism.
        q: (N, nq) configurations.
        times: (N,) strictly increasing times [s].
        period: the path's period [s]; ``None``: periodic when the path closes, i.e. its
            last configuration is within 1.5 median steps of its first (or repeats it) and
            its times are evenly spaced (the closing step is then one time step); ``0``:
            open.

    Raises:
        ShapeError / InputError: bad times or period (key ``times``, ``period``).
    """
    t = check_times(times, len(q))
    n = len(t)
    wrap = _revolute_dofs(mech.model)
    gap = float(np.linalg.norm(_difference(mech, q[-1:], q[:1], wrap))) if n > 1 else 0.0
    steps = np.linalg.norm(_difference(mech, q[:-1], q[1:], wrap), axis=1) if n > 1 else []
    typical = float(np.median(steps)) if n > 1 else 0.0
    repeated = n > 2 and gap <= 1e-9 * max(1.0, typical)
    if period is not None:
        p = float(as_float_array(period, "period"))
        if not np.isfinite(p) or p < 0:
            raise InputError(f"expected a period >= 0 [s], got {period!r}", key="period")
        if p == 0:
            return TimeGrid(t)
        span = t[-1] - t[0]
        if repeated and abs(p - span) <= 1e-9 * max(1.0, p):
            return TimeGrid(t, p, True)
        if p <= span:
            raise InputError(
                f"a period of {p:g} s does not exceed the path's duration {span:g} s "
                "(times from the first to the last sample)",
                key="period",
                value=p,
            )
        return TimeGrid(t, p, False)
    if n < 3:
        return TimeGrid(t)
    dt = np.diff(t)
    even = np.ptp(dt) <= 1e-9 * np.mean(dt)
    if repeated and even:
        return TimeGrid(t, float(t[-1] - t[0]), True)
    if even and gap <= CLOSE_STEPS * typical:
        return TimeGrid(t, float(n * np.mean(dt)), False)
    return TimeGrid(t)


def fd_weights(x: np.ndarray, order: int = 2) -> np.ndarray:
    """Finite-difference weights at 0 for nodes x, derivatives 0..order (Fornberg 1988).

    Args:
        x: (N, n) nodes, relative to the evaluation point (distinct in each row).
        order: the highest derivative.

    Returns:
        (N, n, order + 1): ``sum_j w[:, j, d] f(x_j)`` approximates the d-th derivative at 0,
        exactly for polynomials of degree below n.
    """
    n_pts, n = x.shape
    c = np.zeros((n_pts, n, order + 1))
    c[:, 0, 0] = 1.0
    c1 = np.ones(n_pts)
    c4 = x[:, 0].copy()
    for i in range(1, n):
        mn = min(i, order)
        c2 = np.ones(n_pts)
        c5, c4 = c4, x[:, i].copy()
        for j in range(i):
            c3 = x[:, i] - x[:, j]
            c2 = c2 * c3
            if j == i - 1:
                for k in range(mn, 0, -1):
                    c[:, i, k] = c1 * (k * c[:, i - 1, k - 1] - c5 * c[:, i - 1, k]) / c2
                c[:, i, 0] = -c1 * c5 * c[:, i - 1, 0] / c2
            for k in range(mn, 0, -1):
                c[:, j, k] = (c4 * c[:, j, k] - k * c[:, j, k - 1]) / c3
            c[:, j, 0] = c4 * c[:, j, 0] / c3
        c1 = c2
    return c


def _stencils(grid: TimeGrid, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Per sample, the indices of its stencil's nodes (N, n) and their times relative to
    the sample (N, n) [s]."""
    t = grid.t
    n = len(t) - 1 if grid.repeated_end else len(t)
    k = np.arange(n)
    if grid.periodic:
        half = min(size // 2, (n - 1) // 2)
        off = np.arange(-half, half + 1)
        raw = k[:, None] + off[None, :]
        idx = raw % n
        rel = t[idx] + grid.period * (raw // n) - t[k][:, None]
    else:
        width = min(size, n)
        start = np.clip(k - width // 2, 0, n - width)
        idx = start[:, None] + np.arange(width)[None, :]
        rel = t[idx] - t[k][:, None]
    return idx, rel


def _finite_differences(mech: Mechanism, q: np.ndarray, grid: TimeGrid, size: int):
    """(v_fd, a_fd) (N, nv): derivatives in the local chart of every sample."""
    n_all = len(q)
    idx, rel = _stencils(grid, size)
    n = len(idx)
    v = np.zeros((n_all, mech.nv))
    a = np.zeros((n_all, mech.nv))
    if idx.shape[1] > 1:
        w = fd_weights(rel, 2)
        wrap = _revolute_dofs(mech.model)
        for j in range(idx.shape[1]):
            d = _difference(mech, q[:n], q[idx[:, j]], wrap)
            v[:n] += w[:, j, 1, None] * d
            a[:n] += w[:, j, 2, None] * d
    if grid.repeated_end:
        v[-1], a[-1] = v[0], a[0]
    return v, a


def _loop_drift(mech: Mechanism, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The drift (N, nc) of the loops' wrench rows (:func:`~.evaluation.wrench_rows`) at zero
    acceleration: the difference of the frames' classical accelerations for a point loop,
    of the bodies' spatial accelerations (WORLD) for a frame loop, and for a revolute loop
    ``W (A_b - A_a) + dW/dt (V_b - V_a)`` (its rows turn with the frames)."""
    model = mech.model
    data = model.createData()
    zero = np.zeros(mech.nv)
    out = np.zeros((len(q), mech.nc))
    turning = [not isinstance(lp, (PointLoop, FrameLoop)) for lp in mech.loops]
    for k in range(len(q)):
        pin.forwardKinematics(model, data, q[k], v[k], zero)
        if any(turning):
            pin.updateFramePlacements(model, data)
        row = 0
        for lp, turns in zip(mech.loops, turning):
            if isinstance(lp, FrameLoop):  # the relative twist in WORLD coordinates
                out[k, row : row + 6] = (
                    pin.getFrameAcceleration(model, data, lp.fid_b, _WORLD).vector
                    - pin.getFrameAcceleration(model, data, lp.fid_a, _WORLD).vector
                )
                row += 6
                continue
            acc = (
                pin.getFrameClassicalAcceleration(model, data, lp.fid_b, _LWA).vector
                - pin.getFrameClassicalAcceleration(model, data, lp.fid_a, _LWA).vector
            )
            if not turns:
                out[k, row : row + lp.size] = acc[: lp.size]
            else:
                va = pin.getFrameVelocity(model, data, lp.fid_a, _LWA)
                vb = pin.getFrameVelocity(model, data, lp.fid_b, _LWA)
                ra, rb = data.oMf[lp.fid_a].rotation, data.oMf[lp.fid_b].rotation
                # the rate of W(R_a, R_b) along the frames' own rotation (central difference)
                eps = 1e-5 / max(np.linalg.norm(va.angular), np.linalg.norm(vb.angular), 1e-5)
                w_plus, w_minus = (
                    wrench_rows(
                        lp,
                        pin.exp3(s * eps * va.angular) @ ra,
                        pin.exp3(s * eps * vb.angular) @ rb,
                    )
                    for s in (1.0, -1.0)
                )
                w_dot = (w_plus - w_minus) / (2 * eps)
                out[k, row : row + lp.size] = wrench_rows(lp, ra, rb) @ acc + w_dot @ (
                    vb.vector - va.vector
                )
            row += lp.size
    return out


def _solver(mech: Mechanism, a: np.ndarray, rows: np.ndarray):
    """A function rhs (N, k) -> minimum-norm solutions (N, nv) of a x = rhs, for system
    matrices a (N, k, nv); ``rows``: a square nonsingular subset of the rows, if any."""
    if rows.size:
        a_sq = a[:, rows]
        return lambda rhs: np.linalg.solve(a_sq, rhs[:, rows, None])[..., 0]
    pinv = np.linalg.pinv(a, rcond=mech.rank_tol)
    return lambda rhs: (pinv @ rhs[..., None])[..., 0]


def _ik_system(mech: Mechanism, q: np.ndarray, poses: np.ndarray):
    """The IK residual [loops; task error] (N, nc + m) and its Jacobian (N, nc + m, nv)."""
    bk = mech.batch
    if len(q) >= BATCH_MIN and bk.supported:
        ev = bk.evaluate(q, poses)
        if np.all(np.isfinite(ev.f)):
            return ev.f, ev.a
    f = np.empty((len(q), mech.nc + len(mech.task)))
    a = np.empty((len(q), mech.nc + len(mech.task), mech.nv))
    for k in range(len(q)):
        err, jt = mech.task_error(q[k], poses[k])
        f[k] = np.concatenate([mech.loop_residual(q[k]), err])
        a[k] = np.vstack([mech.loop_jacobian(q[k]), jt])
    return f, a


def _ik_rows(mech: Mechanism) -> np.ndarray:
    """Rows of the IK system [loop residual; task error] square and nonsingular at the
    seed (empty with idle motions)."""
    if mech.idle != 0:
        return np.zeros(0, int)
    err, jt = mech.task_error(mech.q0, mech.pose(mech.q0))
    rows = square_rows(np.vstack([mech.loop_jacobian(mech.q0), jt]))
    return rows if np.sum(rows >= mech.nc) == len(mech.task) else np.zeros(0, int)


def polish(mech: Mechanism, q: np.ndarray, poses: np.ndarray, steps: int = 3) -> np.ndarray:
    """Newton steps on the IK equations at every sample, down to rounding.

    A path solved to a tolerance of 1e-10 carries that much noise, which a second time
    derivative amplifies by 1/dt²: the configurations are refined before they are
    differentiated. A step that does not reduce the residual is not taken.
    """
    q = np.array(q)
    f, a = _ik_system(mech, q, poses)
    for _ in range(steps):
        err = np.abs(f).max(axis=1)
        if err.max() < 1e-15:
            break
        dq = -_solver(mech, a, _ik_rows(mech))(f)
        dq[err < 1e-15] = 0.0
        if mech.batch.supported:
            q_new = mech.batch.integrate(q, dq)
        else:
            q_new = np.array([pin.integrate(mech.model, x, d) for x, d in zip(q, dq)])
        f_new, a_new = _ik_system(mech, q_new, poses)
        better = np.abs(f_new).max(axis=1) < err
        q[better], f[better], a[better] = q_new[better], f_new[better], a_new[better]
        if not better.any():
            break
    return q


class TimedMotion(NamedTuple):
    """Configurations, velocities and accelerations along a timed path.

    Attributes:
        q: (N, nq) configurations (refined to rounding where the poses were given).
        v: (N, nv) loop-consistent velocities [rad/s, m/s].
        a: (N, nv) loop-consistent accelerations [rad/s², m/s²].
        grid: the :class:`TimeGrid` (times, period).
    """

    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    grid: TimeGrid


def timed_derivatives(
    mech: Mechanism,
    q: np.ndarray,
    times: Any,
    period: float | None = None,
    *,
    poses: Any = None,
    stencil: int = STENCIL,
) -> TimedMotion:
    """Loop-consistent velocities and accelerations along a path sampled in time (see the
    module docstring).

    Args:
        mech: the mechanism.
        q: (N, nq) configurations, loops closed (e.g. from :func:`pkmtorque.track`).
        times: (N,) strictly increasing times [s].
        period: the path's period [s]; ``None``: detected (:func:`time_grid`); ``0``: open.
        poses: (N, m) the task poses the configurations solve: they are then refined to
            rounding first (:func:`polish`; recommended: IK noise of 1e-10 would reach the
            accelerations amplified by 1/dt²).
        stencil: finite-difference nodes per sample (odd, >= 3).

    Returns:
        :class:`TimedMotion` ``(q, v, a, grid)``.

    Raises:
        ShapeError / InputError: bad times, period or stencil.
    """
    qs = mech.check_q(as_float_array(q, "q"))
    if qs.ndim != 2:
        raise ShapeError(f"expected (N, {mech.nq}) configurations, got {qs.shape}", key="q")
    if isinstance(stencil, bool) or not isinstance(stencil, (int, np.integer)) or stencil < 3:
        raise InputError(f"expected an integer >= 3, got {stencil!r}", key="stencil")
    grid = time_grid(mech, qs, times, period)
    if poses is not None:
        targets = as_float_array(poses, "poses")
        if targets.shape != (len(qs), len(mech.task)):
            raise ShapeError(
                f"expected ({len(qs)}, {len(mech.task)}) poses, one per configuration, got "
                f"{targets.shape}",
                key="poses",
            )
        qs = polish(mech, qs, targets)
    v_fd, a_fd = _finite_differences(mech, qs, grid, int(stencil))
    terms = tree_terms(mech, qs)
    jc, je = terms.jc, terms.je
    solve = _solver(mech, np.concatenate([jc, je], axis=1), square_rows_of(mech))
    zeros = np.zeros((len(qs), mech.nc))
    v = solve(np.concatenate([zeros, (je @ v_fd[..., None])[..., 0]], axis=1))
    drift = _loop_drift(mech, qs, v)
    a = solve(np.concatenate([-drift, (je @ a_fd[..., None])[..., 0]], axis=1))
    return TimedMotion(qs, v, a, grid)
