"""Inverse dynamics through the loops: the required wrench, idle accelerations, loop forces.

The spanning tree's dynamics, with the loops closed by the multipliers ``lambda`` and the
end-effector exerting the wrench ``w`` on its environment::

    M a + b(q, v) = S^T tau + J_c^T lambda - J_e^T w                                   (1)

Projected on the loop-closing velocities ``G`` (``J_c G = 0``), the multipliers drop out:
``G^T (M a + b) = G^T S^T tau - G^T J_e^T w``. The actuation matrix satisfies the statics
identity ``j tau = (J_e G)^+T G^T S^T tau``, hence, without idle motions,

    j tau = w + (J_e G)^-T G^T (M a + b)   =: w_required                               (2)

(:func:`required_wrench`): every distribution method then holds dynamic loads unchanged,
``distribute(j, w_required)``. With a square system ``A = [J_c (independent rows); J_e]`` the
projection is one solve, ``A^T y = h``, whose task part is ``(J_e G)^-T G^T h``.

**Idle motions** (``G_i``: they move neither the task nor an actuator, e.g. a rod spinning
between two spherical joints) carry no actuator and no task force, so (1) projected on them
reads ``G_i^T (M a + b) = 0``: their accelerations are whatever the dynamics impose, not what
a path says. :func:`required_wrench` replaces the idle part of the given ``a`` accordingly,
``a' = a + G_i alpha`` with ``G_i^T M G_i alpha = -G_i^T (M a + b)`` (the pseudo-inverse where an
idle motion carries no inertia), and uses ``a'`` in (2); :func:`dynamic_acceleration` returns
``a'``, the acceleration the mechanism then has (Pinocchio's constrained forward dynamics
under the distributed torques reproduces it). The wrench does not depend on the idle part of
the ``a`` given.

**Loop forces**: with the torques known, (1) gives the multipliers,
``J_c^T lambda = M a' + b - S^T tau + J_e^T w`` (least squares, minimum norm: where the loop
equations are dependent, e.g. a planar mechanism's point loops out of the plane, the reaction
along the dependent directions is statically indeterminate and reported as zero). The loops'
rows are taken as *wrench rows* (the relative velocity of a point loop's origins, the
relative twist of a frame loop's bodies, a revolute loop's own rows; the same constraints as
the loop Jacobian, see :func:`.evaluation.wrench_rows`), in which the multipliers are the
force and moment the loop's joint exerts on frame b's body (its opposite on frame a's):
:func:`internal_forces` reports them in world axes, the moment about frame b's origin.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ShapeError, as_float_array, require_finite
from ..loops import FrameLoop, PointLoop
from .evaluation import (
    generalized_forces,
    gravity_vector,
    mass_matrices,
    motion_array,
    square_rows_of,
    tree_terms,
    wrench_rows,
)

if TYPE_CHECKING:  # annotations only
    from ..mechanism import Mechanism

__all__ = [
    "LoopForces",
    "required_wrench",
    "dynamic_acceleration",
    "internal_forces",
    "resolve_gravity",
]


def resolve_gravity(mech: Mechanism, gravity: Any) -> np.ndarray:
    """``gravity`` checked, or the mechanism's own where it is ``None`` [m/s²]."""
    return np.array(mech.gravity) if gravity is None else gravity_vector(gravity)


def _wrench_array(mech: Mechanism, wrench: Any, n: int) -> np.ndarray:
    m = len(mech.task)
    if wrench is None:
        return np.zeros((n, m))
    w = as_float_array(wrench, "wrench")
    names = ", ".join(mech.wrench_components)
    if w.shape == (m,):
        w = np.broadcast_to(w, (n, m))
    if w.shape != (n, m):
        raise ShapeError(
            f"expected {m} values ({names}) or one row of {m} per configuration, got "
            f"shape {w.shape}",
            key="wrench",
        )
    require_finite(w, "wrench")
    return np.array(w, dtype=float)


class _Inputs:
    """Checked, batched inputs of one call: q (N, nq), v and a (N, nv), w (N, m), g (3,)."""

    def __init__(self, mech: Mechanism, q, v, a, wrench, gravity):
        mech.require_end_effector()
        qa = mech.check_q(as_float_array(q, "q"))
        self.single = qa.ndim == 1
        self.q = qa[None] if self.single else qa
        n, nv = len(self.q), mech.nv
        self.v = motion_array(v, n, nv, "v")
        self.a = motion_array(a, n, nv, "a")
        self.w = _wrench_array(mech, wrench, n)
        self.g = resolve_gravity(mech, gravity)

    @property
    def at_rest(self) -> bool:
        """No motion and no gravity: statics, the wrench as it is."""
        return not (self.v.any() or self.a.any() or self.g.any())

    def out(self, x: np.ndarray) -> np.ndarray:
        return x[0] if self.single else x


class _Projection:
    """The loop-closing projection at N configurations: ``(J_e G)^+T G^T`` and the idle basis.

    The square route (no idle motions, a square nonsingular system ``[J_c rows; J_e]`` at the
    seed) solves ``A^T y = h``; the general route takes G and the idle motions from SVDs.
    Singular samples (``J_e G`` rank-deficient) give NaN.
    """

    def __init__(self, mech: Mechanism, jc: np.ndarray, je: np.ndarray):
        self.m = je.shape[1]
        self.idle_basis: np.ndarray | None = None
        rows = square_rows_of(mech)
        self.square = rows.size > 0
        if self.square:
            loop_rows = rows[rows < mech.nc]  # (the task rows are all kept, last)
            a_t = np.empty((jc.shape[0], mech.nv, len(rows)))  # [J_c rows; J_e]^T
            a_t[:, :, : len(loop_rows)] = np.swapaxes(jc[:, loop_rows], 1, 2)
            a_t[:, :, len(loop_rows) :] = np.swapaxes(je, 1, 2)
            self.a_t = a_t
            return
        n = jc.shape[0]
        rank = mech.analysis.constraint_rank
        if mech.nc:
            _, _, vt = np.linalg.svd(jc)
            g = np.swapaxes(vt[:, rank:, :], 1, 2)
        else:
            g = np.broadcast_to(np.eye(mech.nv), (n, mech.nv, mech.nv))
        u, s, vt2 = np.linalg.svd(je @ g)
        ok = s[:, -1] > mech.singular_tol * np.maximum(s[:, 0], 1e-300)
        with np.errstate(divide="ignore", invalid="ignore"):
            # (J_e G)^+T G^T = U S^-1 V_d^T G^T, (N, m, nv)
            self.p = (u / s[:, None, :]) @ vt2[:, : self.m, :] @ np.swapaxes(g, 1, 2)
        self.p[~ok] = np.nan
        if vt2.shape[1] > self.m:
            self.idle_basis = g @ np.swapaxes(vt2[:, self.m :, :], 1, 2)  # (N, nv, idle)

    def task_wrench(self, h: np.ndarray) -> np.ndarray:
        """``(J_e G)^+T G^T h`` (N, m) for generalised forces h (N, nv)."""
        if not self.square:
            return (self.p @ h[..., None])[..., 0]
        try:
            y = np.linalg.solve(self.a_t, h[..., None])[..., 0]
        except np.linalg.LinAlgError:  # an exactly singular sample: NaN there
            ok = np.abs(np.linalg.det(self.a_t)) > 0
            a_t = np.where(ok[:, None, None], self.a_t, np.eye(self.a_t.shape[1]))
            y = np.linalg.solve(a_t, h[..., None])[..., 0]
            y[~ok] = np.nan
        return y[:, -self.m :]  # the task rows come last, in task order


def _idle_correction(mech, proj: _Projection, inp: _Inputs, h: np.ndarray):
    """The idle accelerations the dynamics impose: (h', a') with ``G_i^T h' = 0``."""
    gi = proj.idle_basis
    if gi is None:
        return h, inp.a
    mass = mass_matrices(mech, inp.q)
    mgi = mass @ gi  # (N, nv, idle)
    gmg = np.swapaxes(gi, 1, 2) @ mgi
    alpha = -(
        np.linalg.pinv(gmg, rcond=1e-12, hermitian=True) @ (np.swapaxes(gi, 1, 2) @ h[..., None])
    )
    return h + (mgi @ alpha)[..., 0], inp.a + (gi @ alpha)[..., 0]


def _dynamics(mech: Mechanism, inp: _Inputs, origins: bool = False):
    """(projection, h', a', tree terms) for checked inputs: the generalised forces with the
    idle parts of the acceleration the dynamics impose."""
    terms = tree_terms(mech, inp.q, inp.v, inp.a, inp.g, origins=origins)
    proj = _Projection(mech, terms.jc, terms.je)
    h, acc = _idle_correction(mech, proj, inp, terms.h)
    return proj, h, acc, terms


def required_wrench(
    mech: Mechanism,
    q: Any,
    v: Any = None,
    a: Any = None,
    wrench: Any = None,
    gravity: Any = None,
) -> np.ndarray:
    """The task wrench the actuators must deliver, ``j(q) @ tau == required``, so that the
    mechanism follows (q, v, a) under gravity while its end-effector exerts ``wrench`` on the
    environment (see the module docstring, equation (2)).

    With ``v = a = 0`` and no gravity it is ``wrench`` unchanged. The idle part of ``a`` is
    replaced by what the dynamics impose (:func:`dynamic_acceleration`).

    Args:
        mech: the mechanism (inertias from its URDF).
        q: (nq,) configuration or (N, nq) batch; loops closed.
        v: (nv,) or (N, nv) loop-consistent velocities (``J_c v = 0``) [rad/s, m/s];
            default zero.
        a: accelerations, same shape (``J_c a + dJ_c/dt v = 0``) [rad/s², m/s²]; default zero.
        wrench: (m,) or (N, m) wrench the end-effector exerts, in the order of
            ``mech.wrench_components`` [N, N·m]; default zero.
        gravity: (3,) world gravity [m/s²]; default ``mech.gravity``; zeros for none.

    Returns:
        (m,) or (N, m) [N, N·m]; NaN where ``J_e G`` is singular.

    Raises:
        ShapeError: an input of the wrong shape or with NaN (its ``key``: ``q``, ``v``,
            ``a``, ``wrench``, ``gravity``).
    """
    inp = _Inputs(mech, q, v, a, wrench, gravity)
    if inp.at_rest:
        return inp.out(inp.w.copy())
    fast = _batched_task_wrench(mech, inp)
    if fast is not None:
        return inp.out(inp.w + fast)
    proj, h, _, _ = _dynamics(mech, inp)
    return inp.out(inp.w + proj.task_wrench(h))


def _batched_task_wrench(mech: Mechanism, inp: _Inputs) -> np.ndarray | None:
    """``B^T h`` (N, m) for N >= 16 samples of a mechanism without idle motions, from the
    vectorised Jacobians (cross-checked against Pinocchio) and one block-by-block transposed
    solve of the system (:meth:`~pkmtorque.actuation.ActuationSolver.balance`), ``h`` by
    ``pin.rnea`` per sample; ``None`` where that route does not apply (the general route
    then answers, with the same numbers)."""
    n = len(inp.q)
    if n < 16 or mech.idle != 0 or not mech.system_rows.size:
        return None
    system = mech.batch_system(inp.q)
    if system is None:
        return None
    h = generalized_forces(mech, inp.q, inp.v, inp.a, inp.g)
    return mech.actuation_solver(mech.actuator_dofs).balance_system(system, h)


def dynamic_acceleration(
    mech: Mechanism, q: Any, v: Any = None, a: Any = None, gravity: Any = None
) -> np.ndarray:
    """The acceleration the mechanism has when its actuators deliver
    :func:`required_wrench`: ``a`` with its idle part replaced by what the dynamics impose
    (``G_i^T (M a' + b) = 0``); ``a`` itself where there are no idle motions.

    Args: as :func:`required_wrench`. Returns: (nv,) or (N, nv).
    """
    inp = _Inputs(mech, q, v, a, None, gravity)
    if mech.idle == 0:
        return inp.out(inp.a.copy())
    _, _, acc, _ = _dynamics(mech, inp)
    return inp.out(acc)


@dataclass
class LoopForces:
    """The wrench each loop's joint transmits, at N configurations.

    Attributes:
        loops: the loop names.
        frames: each loop's (frame a, frame b).
        force: (N, L, 3) force on frame b's body from frame a's, world axes [N].
        moment: (N, L, 3) moment on frame b's body about frame b's origin, world axes [N·m]
            (zero for point loops).
        multipliers: (N, nc) the loop multipliers lambda in the loops' wrench rows
            (:func:`pkmtorque.dynamics.evaluation.wrench_rows`: the force of a point loop,
            force and moment of a frame loop, a revolute loop's own rows).
        residual: (N,) relative residual of ``J_c^T lambda = M a' + b - S^T tau + J_e^T w``:
            small when the torques hold the motion (``j tau == required_wrench``), large
            otherwise.
        determinate: whether the loop equations are independent (else the reaction along
            the dependent directions is indeterminate and reported as zero).
    """

    loops: tuple[str, ...]
    frames: tuple[tuple[str, str], ...]
    force: np.ndarray
    moment: np.ndarray
    multipliers: np.ndarray
    residual: np.ndarray
    determinate: bool

    @property
    def force_norm(self) -> np.ndarray:
        """(N, L) |force| [N]."""
        return np.linalg.norm(self.force, axis=-1)

    @property
    def moment_norm(self) -> np.ndarray:
        """(N, L) |moment| [N·m]."""
        return np.linalg.norm(self.moment, axis=-1)

    def peaks(self) -> dict[str, dict[str, float]]:
        """Loop -> ``{"force": peak |force| [N], "moment": peak |moment| [N·m]}``."""
        f, mo = self.force_norm, self.moment_norm
        return {
            name: {"force": float(np.max(f[:, k])), "moment": float(np.max(mo[:, k]))}
            for k, name in enumerate(self.loops)
        }

    def check(self, rtol: float = 1e-8) -> list[str]:
        """Self-check: the torques hold the motion (residual below ``rtol``)."""
        bad = np.flatnonzero(~(self.residual <= rtol))
        if bad.size:
            k = int(bad[0])
            return [
                f"sample {k}: the torques do not hold the motion (relative residual "
                f"{self.residual[k]:.3g} of the loop forces)"
            ]
        return []


def internal_forces(
    mech: Mechanism,
    q: Any,
    tau: Any,
    v: Any = None,
    a: Any = None,
    wrench: Any = None,
    gravity: Any = None,
) -> LoopForces:
    """The loop-closure (joint reaction) forces when the actuators apply ``tau`` along
    (q, v, a) under gravity while the end-effector exerts ``wrench`` (module docstring).

    Args:
        mech: the mechanism.
        q, v, a, wrench, gravity: as :func:`required_wrench` (single or batched).
        tau: (n,) or (N, n) actuator efforts, columns in ``mech.actuated`` [N·m or N],
            typically ``distribute(j, required_wrench(...)).tau``.

    Returns:
        :class:`LoopForces` (always batched: N = 1 for one configuration).

    Raises:
        ShapeError: an input of the wrong shape (its ``key``).
    """
    inp = _Inputs(mech, q, v, a, wrench, gravity)
    n = len(inp.q)
    t = as_float_array(tau, "tau")
    if t.shape == (mech.n_actuated,):
        t = np.broadcast_to(t, (n, mech.n_actuated))
    if t.shape != (n, mech.n_actuated) or not np.all(np.isfinite(t)):
        raise ShapeError(
            f"expected {mech.n_actuated} finite efforts ({', '.join(mech.actuated)}) per "
            f"configuration, got shape {np.shape(tau)}",
            key="tau",
        )
    _, h, _, terms = _dynamics(mech, inp, origins=True)
    jc, je = terms.jc, terms.je
    act = np.zeros((n, mech.nv))
    act[:, mech.actuator_dofs] = t
    ext = (np.swapaxes(je, 1, 2) @ inp.w[..., None])[..., 0]
    rhs = h - act + ext
    lam = (np.swapaxes(np.linalg.pinv(jc, rcond=mech.rank_tol), 1, 2) @ rhs[..., None])[..., 0]
    miss = np.linalg.norm((np.swapaxes(jc, 1, 2) @ lam[..., None])[..., 0] - rhs, axis=1)
    scale = np.maximum.reduce(
        [np.linalg.norm(x, axis=1) for x in (h, act, ext)] + [np.full(n, 1e-300)]
    )
    force = np.zeros((n, len(mech.loops), 3))
    moment = np.zeros((n, len(mech.loops), 3))
    row = 0
    for k, lp in enumerate(mech.loops):
        lam_l = lam[:, row : row + lp.size]
        row += lp.size
        if isinstance(lp, PointLoop):  # the multipliers are the force
            force[:, k] = lam_l
            continue
        if isinstance(lp, FrameLoop):  # force, and moment about the world origin
            force[:, k] = lam_l[:, :3]
            moment[:, k] = lam_l[:, 3:] - np.cross(terms.origins[:, k], lam_l[:, :3])
            continue
        for s in range(n):  # W (size, 6) depends on the frames' rotations
            ra = mech.frame_placement(inp.q[s], lp.fid_a).rotation
            rb = mech.frame_placement(inp.q[s], lp.fid_b).rotation
            wr = wrench_rows(lp, ra, rb).T @ lam_l[s]
            force[s, k], moment[s, k] = wr[:3], wr[3:]
    return LoopForces(
        tuple(lp.name for lp in mech.loops),
        tuple(tuple(lp.frames) for lp in mech.loops),
        force,
        moment,
        lam,
        miss / scale,
        mech.analysis.constraint_rank == mech.nc,
    )
