"""Reaching the points of a grid by continuation from the seed, in the seed's working mode.

A grid point is *reachable* when a straight task-space step from a reachable neighbour
(one grid step along one swept coordinate) can be followed by continuation without leaving
the seed's working and assembly mode; the first point is reached from the seed by
:func:`pkmtorque.kinematics.ik` (continuation too), the nearest grid point to the seed's pose
that it reaches. The traversal is a flood fill over the grid graph: every newly reached point
offers itself as the start of its unreached neighbours; a point that no reachable neighbour
reaches is unreachable (beyond the workspace, behind a singularity, or beyond a joint's
position limits).

Two routes, the same answer:

* batched (mechanisms :class:`~pkmtorque.kinematics.BatchKinematics` supports): every open
  step of the flood fill advances together, one vectorised Newton iteration for all of them
  per round (:meth:`BatchKinematics.evaluate` gives F and its Jacobian for N samples). A step
  is the continuation of :mod:`pkmtorque.kinematics.continuation`, vectorised: a tangent
  predictor (``dq = A^-1 [0; dx]``), Newton corrections, accepted only when converged, with
  the sign of the square system's determinant kept (the seed's working mode) and the
  correction small beside the predicted step; a rejected step is halved, down to
  :data:`MAX_HALVINGS` levels, and grows again after a success. The result is cross-checked
  against Pinocchio at a handful of points; a disagreement sends the grid to the sequential
  route.
* sequential: the same flood fill, one :func:`pkmtorque.kinematics.ik` from the neighbour per
  point (Pinocchio throughout).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..configuration import position_limits
from ..errors import KinematicsError
from ..kinematics import KinematicSystem, agrees_with_pinocchio, working_modes
from ..kinematics.continuation import CORRECTION_RATIO
from ..kinematics.system import wrap_angles

if TYPE_CHECKING:  # annotations only
    from ..mechanism import Mechanism

__all__ = [
    "Traversal",
    "traverse",
    "MAX_HALVINGS",
    "START_TRIES",
    "START_STEP",
    "NEWTON_ITERATIONS",
]

#: halvings of a grid step before a neighbour counts as not reaching a point (1/1024 step)
MAX_HALVINGS = 10
#: grid points (nearest the seed's pose first) tried as the start of the flood fill
START_TRIES = 25
#: Newton corrections per continuation step on the batched route
NEWTON_ITERATIONS = 8
#: the longest step from the seed to the first grid point along a coordinate the grid does
#: not sweep: [m] for positions, [rad] for angles
START_STEP = (0.002, 0.01)
#: the most samples of the line from the seed to the first grid point
MAX_START_SAMPLES = 2000


@dataclass
class Traversal:
    """Which grid points were reached, and where.

    Attributes:
        q: (P, nq) configurations, NaN where unreachable.
        reached: (P,) whether each point was reached in the seed's working mode.
        source: (P,) the neighbour each point was reached from (the start: -1; unreached:
            -2).
        start: the first point reached (from the seed), or ``None`` when none was.
        jc: (R, nc, nv) loop Jacobians at the reached points (in index order).
        je: (R, m, nv) task Jacobians there.
        route: ``"batched"`` or ``"sequential"``.
    """

    q: np.ndarray
    reached: np.ndarray
    source: np.ndarray
    start: int | None
    jc: np.ndarray
    je: np.ndarray
    route: str

    @property
    def indices(self) -> np.ndarray:
        """The indices of the reached points."""
        return np.flatnonzero(self.reached)


def _within_limits(limits, qs: np.ndarray) -> np.ndarray:
    ok = np.ones(len(qs), bool)
    for lim in limits:
        col = qs[:, lim.iq]
        ok &= (col >= lim.lower - 1e-9) & (col <= lim.upper + 1e-9)
    return ok


def _start(mech: Mechanism, poses: np.ndarray, spacing: np.ndarray) -> tuple[int | None, Any]:
    """The grid point nearest the seed's pose (spans normalised) that continuation reaches
    from the seed along the straight line, in steps no longer than the grid's (the
    correction test of a continuation step is only meaningful for short steps)."""
    seed = mech.pose(mech.q0)
    wraps = mech.task_map.wraps
    span = np.ptp(poses, axis=0)
    d = wrap_angles(poses - seed, wraps)
    dist = np.sum((d / np.where(span > 0, span, 1.0)) ** 2, axis=1)
    step = np.where(spacing > 0, spacing, np.where(wraps, START_STEP[1], START_STEP[0]))
    for k in np.argsort(dist, kind="stable")[:START_TRIES]:
        n = int(min(MAX_START_SAMPLES, max(2, np.ceil(np.max(np.abs(d[k]) / step)) + 1)))
        line = seed + np.linspace(0.0, 1.0, n)[:, None] * d[k]
        try:
            return int(k), mech.ik_path(line)[-1]
        except KinematicsError:
            continue
    return None, None


def traverse(
    mech: Mechanism,
    poses: np.ndarray,
    neighbours: np.ndarray,
    batched: bool | None = None,
    spacing: np.ndarray | None = None,
) -> Traversal:
    """Flood-fill a grid by continuation from the seed (see the module docstring).

    Args:
        mech: the mechanism (with an end-effector).
        poses: (P, m) the grid's poses.
        neighbours: (P, 2k) the grid's neighbour table (:meth:`Grid.neighbours`).
        batched: force (True) or forbid (False) the batched route; default: where supported.
        spacing: (m,) the grid step per task coordinate (0 where not swept), for the line
            from the seed to the first point; default from the neighbour table.
    """
    if spacing is None:
        spacing = _spacing(poses, neighbours, mech.task_map.wraps)
    start, q_start = _start(mech, poses, spacing)
    if start is None:
        p = len(poses)
        return Traversal(
            np.full((p, mech.nq), np.nan),
            np.zeros(p, bool),
            np.full(p, -2),
            None,
            np.zeros((0, mech.nc, mech.nv)),
            np.zeros((0, len(mech.task), mech.nv)),
            "sequential",
        )
    use = mech.batch.supported if batched is None else (batched and mech.batch.supported)
    if use:
        out = _batched(mech, poses, neighbours, start, q_start)
        if out is not None:
            return out
    return _sequential(mech, poses, neighbours, start, q_start)


def _spacing(poses: np.ndarray, nbrs: np.ndarray, wraps: np.ndarray) -> np.ndarray:
    """The largest neighbour step per task coordinate (0 where none moves it)."""
    out = np.zeros(poses.shape[1])
    for d in range(nbrs.shape[1]):
        ok = nbrs[:, d] >= 0
        if ok.any():
            step = np.abs(wrap_angles(poses[nbrs[ok, d]] - poses[ok], wraps)).max(axis=0)
            out = np.maximum(out, step)
    return out


# ------------------------------------------------------------------------------ sequential
def _sequential(mech, poses, nbrs, start, q_start) -> Traversal:
    p = len(poses)
    q = np.full((p, mech.nq), np.nan)
    reached = np.zeros(p, bool)
    source = np.full(p, -2)
    tried = np.zeros(nbrs.shape, bool)
    q[start], reached[start], source[start] = q_start, True, -1
    queue = deque((v, start, d ^ 1) for d, v in enumerate(nbrs[start]) if v >= 0)
    while queue:
        v, src, d = queue.popleft()
        if reached[v] or tried[v, d]:
            continue
        tried[v, d] = True
        try:
            q[v] = mech.ik(poses[v], q0=q[src])
        except KinematicsError:
            continue
        reached[v], source[v] = True, src
        queue.extend((u, v, dd ^ 1) for dd, u in enumerate(nbrs[v]) if u >= 0 and not reached[u])
    idx = np.flatnonzero(reached)
    pairs = [mech.jacobians(q[k]) for k in idx]
    jc = np.array([a for a, _ in pairs]).reshape(len(idx), mech.nc, mech.nv)
    je = np.array([b for _, b in pairs]).reshape(len(idx), len(mech.task), mech.nv)
    return Traversal(q, reached, source, start, jc, je, "sequential")


# ------------------------------------------------------------------------------ batched
class _Steps:
    """The open continuation steps of the batched flood fill, one row per target point.

    A step runs from a reached neighbour (pose ``x0``) to its target along
    ``x0 + t * span``; ``t`` is how far it got, ``h`` the current increment; ``q_cur`` the
    Newton iterate at the pose ``x0 + (t + h) * span``, ``q_from`` / ``a_map`` the solution
    at ``t`` and its linear map (``dq = a_map @ rhs``), ``q_pred`` / ``step`` the predictor,
    ``err`` the last residual. ``fresh`` rows have no map yet: their first evaluation is at
    their start itself.
    """

    FIELDS = (
        "tgt",
        "dirn",
        "x0",
        "span",
        "t",
        "h",
        "q_cur",
        "q_from",
        "q_pred",
        "step",
        "it",
        "err",
        "fresh",
        "a_map",
    )

    def __init__(self, nq: int, nv: int, ne: int, m: int):
        self.tgt = np.zeros(0, int)
        self.dirn = np.zeros(0, int)
        self.x0 = np.zeros((0, m))
        self.span = np.zeros((0, m))
        self.t = np.zeros(0)
        self.h = np.zeros(0)
        self.q_cur = np.zeros((0, nq))
        self.q_from = np.zeros((0, nq))
        self.q_pred = np.zeros((0, nq))
        self.step = np.zeros(0)
        self.it = np.zeros(0, int)
        self.err = np.zeros(0)
        self.fresh = np.zeros(0, bool)
        self.a_map = np.zeros((0, nv, ne))

    def __len__(self) -> int:
        return len(self.tgt)

    def keep(self, mask: np.ndarray) -> None:
        for f in self.FIELDS:
            setattr(self, f, getattr(self, f)[mask])

    def open(self, tgt, dirn, src, poses, q, wraps, a_map=None) -> np.ndarray:
        """New steps to ``tgt`` from the reached points ``src`` (with their linear maps, or
        fresh); returns the new rows."""
        n = len(tgt)
        x0 = poses[src]
        fresh = a_map is None
        new = {
            "tgt": tgt,
            "dirn": dirn,
            "x0": x0,
            "span": wrap_angles(poses[tgt] - x0, wraps),
            "t": np.zeros(n),
            "h": np.ones(n),
            "q_cur": q[src],
            "q_from": q[src],
            "q_pred": q[src],
            "step": np.zeros(n),
            "it": np.zeros(n, int),
            "err": np.full(n, np.inf),
            "fresh": np.full(n, fresh),
            "a_map": np.zeros((n,) + self.a_map.shape[1:]) if fresh else a_map,
        }
        first = len(self)
        for f in self.FIELDS:
            setattr(self, f, np.concatenate([getattr(self, f), new[f]]))
        return np.arange(first, first + n)

    def target(self) -> np.ndarray:
        """The pose each row's iterate is solving for."""
        t = np.where(self.fresh, 0.0, self.t + self.h)
        return self.x0 + t[:, None] * self.span


def _linear_map(a: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """(N, nv, nc + m) M with ``dq = M @ rhs`` solving ``A dq = rhs`` (the square rows where
    there are, the minimum-norm solution otherwise)."""
    n, ne, nv = a.shape
    if rows.size:
        sq = a[:, rows]
        ok = np.all(np.isfinite(sq), axis=(1, 2))
        ok[ok] = np.abs(np.linalg.det(sq[ok])) > 0
        inv = np.full((n, nv, nv), np.nan)
        if ok.any():
            inv[ok] = np.linalg.inv(sq[ok])
        out = np.zeros((n, nv, ne))
        out[:, :, rows] = inv
        return out
    return np.linalg.pinv(np.nan_to_num(a), rcond=1e-10)


def _batched(mech, poses, nbrs, start, q_start) -> Traversal | None:
    bk = mech.batch
    p, m = poses.shape
    nq, nv, nc = mech.nq, mech.nv, mech.nc
    wraps = mech.task_map.wraps
    limits = position_limits(mech.model)
    sys0 = KinematicSystem(mech, "ik", target=mech.pose(mech.q0))
    _, a0 = sys0(mech.q0)
    sys0.signature(a0)  # (picks the square rows where there are)
    rows = sys0.rows
    mode0 = working_modes(mech, sys0, a0[None])  # None with idle motions: no check
    h_min = 0.5**MAX_HALVINGS

    q = np.full((p, nq), np.nan)
    reached = np.zeros(p, bool)
    active = np.zeros(p, bool)
    dead = np.zeros(p, bool)  # reached beyond a joint's position limits
    source = np.full(p, -2)
    tried = np.zeros(nbrs.shape, bool)
    q[start], reached[start], source[start] = q_start, True, -1
    steps = _Steps(nq, nv, nc + m, m)

    def open_from(new: np.ndarray, maps: np.ndarray | None) -> None:
        """Open steps to the unreached neighbours of newly reached points (their linear
        maps given: the steps start with their predictors)."""
        if new.size == 0:
            return
        cand = nbrs[new]  # (R, 2k)
        which = np.repeat(np.arange(len(new)), cand.shape[1])
        dirn = np.tile(np.arange(cand.shape[1]) ^ 1, len(new))
        tgt = cand.ravel()
        ok = tgt >= 0
        tgt, which, dirn = tgt[ok], which[ok], dirn[ok]
        ok = ~reached[tgt] & ~active[tgt] & ~dead[tgt] & ~tried[tgt, dirn]
        tgt, which, dirn = tgt[ok], which[ok], dirn[ok]
        tgt, first = np.unique(tgt, return_index=True)
        which, dirn = which[first], dirn[first]
        active[tgt] = True
        k = steps.open(
            tgt, dirn, new[which], poses, q, wraps, None if maps is None else maps[which]
        )
        if maps is not None:
            _predict(steps, k, nc, bk)

    def reopen(failed: np.ndarray) -> None:
        """Steps to failed points from another reached neighbour not tried yet (unless a
        step to them is open already)."""
        failed = failed[~active[failed] & ~reached[failed]]
        if failed.size == 0:
            return
        cand = nbrs[failed]
        ok = (cand >= 0) & reached[np.maximum(cand, 0)] & ~tried[failed]
        has = ok.any(axis=1)
        d = np.argmax(ok, axis=1)[has]
        tgt = failed[has]
        active[tgt] = True
        steps.open(tgt, d, nbrs[tgt, d], poses, q, wraps)

    open_from(np.array([start]), None)
    while len(steps):
        ev = bk.evaluate(steps.q_cur, steps.target())
        with np.errstate(invalid="ignore"):
            err = np.abs(ev.f).max(axis=1)
            conv = err < mech.tol
            if mode0 is not None:
                modes = working_modes(mech, sys0, np.nan_to_num(ev.a))
                sign_ok = np.all(modes == mode0, axis=1)
            else:
                sign_ok = np.ones(len(steps), bool)
        corr = np.linalg.norm(bk.difference(steps.q_pred, steps.q_cur), axis=1)
        accept = conv & sign_ok & (corr <= CORRECTION_RATIO * steps.step + 1e-9)
        success = steps.fresh | accept
        # Newton stalls (no decrease), runs out of iterations, or converges elsewhere
        stalled = (steps.it > 0) & ~(err < steps.err)
        fail = ~success & (conv | stalled | (steps.it >= NEWTON_ITERATIONS))
        steps.err = err

        # Newton corrections
        k = np.flatnonzero(~success & ~fail)
        if k.size:
            dq = -np.einsum("kij,kj->ki", _linear_map(ev.a[k], rows), ev.f[k])
            bad = ~np.all(np.isfinite(dq), axis=1)
            fail[k[bad]] = True
            k, dq = k[~bad], dq[~bad]
            steps.q_cur[k] = bk.integrate(steps.q_cur[k], dq)
            steps.it[k] += 1

        # accepted steps advance; a step reaching its target reaches the point
        adv = np.flatnonzero(success)
        fresh = steps.fresh[adv]
        t_new = np.where(fresh, 0.0, steps.t[adv] + steps.h[adv])
        at_end = (t_new >= 1.0 - 1e-12) & ~fresh
        done, go = adv[at_end], adv[~at_end]
        steps.t[adv] = t_new
        maps = _linear_map(ev.a[adv], rows)
        newly, new_maps = np.zeros(0, int), None
        if done.size:
            tgt = steps.tgt[done]
            ok = _within_limits(limits, steps.q_cur[done])
            newly = tgt[ok]
            q[newly] = steps.q_cur[done[ok]]
            reached[newly] = True
            source[newly] = nbrs[newly, steps.dirn[done[ok]]]
            dead[tgt[~ok]] = True
            active[tgt] = False
            new_maps = maps[at_end][ok]
        if go.size:
            steps.a_map[go] = maps[~at_end]
            steps.q_from[go] = steps.q_cur[go]
            grow = go[~steps.fresh[go]]
            steps.h[grow] *= 2.0
            steps.fresh[go] = False
            steps.h[go] = np.minimum(steps.h[go], 1.0 - steps.t[go])
            _predict(steps, go, nc, bk)

        # rejected steps are halved, or give up
        f_idx = np.flatnonzero(fail)
        steps.h[f_idx] *= 0.5
        give_up = f_idx[steps.h[f_idx] < h_min]
        retry = f_idx[steps.h[f_idx] >= h_min]
        if retry.size:
            _predict(steps, retry, nc, bk)
        lost = steps.tgt[give_up]
        tried[lost, steps.dirn[give_up]] = True
        active[lost] = False
        finished = np.zeros(len(steps), bool)
        finished[done] = True
        finished[give_up] = True
        steps.keep(~finished)
        open_from(newly, new_maps)
        reopen(lost)

    idx = np.flatnonzero(reached)
    ev = bk.evaluate(q[idx], poses[idx])
    if not agrees_with_pinocchio(mech, q[idx], ev.jc, ev.je, poses[idx]):
        return None
    return Traversal(q, reached, source, start, ev.jc, ev.je, "batched")


def _predict(steps: _Steps, k: np.ndarray, nc: int, bk) -> None:
    """The tangent predictor of rows k towards ``x0 + (t + h) span``: ``dq = A^-1 [0; dx]``
    at their last solution."""
    dx = steps.h[k, None] * steps.span[k]
    rhs = np.concatenate([np.zeros((len(k), nc)), dx], axis=1)
    dq = np.einsum("kij,kj->ki", steps.a_map[k], rhs)
    dq = np.where(np.isfinite(dq), dq, 0.0)
    steps.q_pred[k] = bk.integrate(steps.q_from[k], dq)
    steps.q_cur[k] = steps.q_pred[k]
    steps.step[k] = np.linalg.norm(dq, axis=1)
    steps.it[k] = 0
    steps.err[k] = np.inf
