"""The equations the kinematic solvers zero: ``F(q) = 0`` and ``A = dF/dq``.

Three kinds, one class: ``assemble`` (the loops alone), ``ik`` (loops + the task pose against a
target) and ``fk`` (loops + actuator values, or a subset of them, against a target).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg.lapack import dgecon, dgesv

from ..actuation import square_rows
from .newton import min_norm_step

if TYPE_CHECKING:  # annotations only: no import at run time
    from ..mechanism import Mechanism

__all__ = ["KinematicSystem", "KINDS", "wrap_angles"]

#: the kinds of system
KINDS = ("assemble", "ik", "fk")


def wrap_angles(d: np.ndarray, wraps: np.ndarray) -> np.ndarray:
    """Differences with the angle entries (``wraps``) wrapped to (-pi, pi]."""
    return np.where(wraps, (d + np.pi) % (2 * np.pi) - np.pi, d)


class KinematicSystem:
    """F(q) and A = dF/dq (in the tangent space) for one kinematic problem.

    Calling the system at q evaluates both. The last evaluation's loop Jacobian and system
    matrix are kept for reuse (``jc``, ``a``, at ``q``); ``reached`` is the last accepted
    continuation point; ``target`` the current target and ``final_target`` the one a
    continuation is heading for (for messages).

    Args:
        mech: the mechanism.
        kind: one of :data:`KINDS`.
        target: the target pose (``ik``) or actuator values (``fk``).
        act_sel: for ``fk``, the indices of the actuators whose values are given (default all).
    """

    def __init__(
        self,
        mech: Mechanism,
        kind: str,
        target: np.ndarray | None = None,
        act_sel: np.ndarray | None = None,
    ):
        self.mech = mech
        self.kind = kind
        self.target = target
        self.act_sel = act_sel
        self.jc: np.ndarray | None = None
        self.q: np.ndarray | None = None
        self.reached: np.ndarray | None = None
        self.a: np.ndarray | None = None
        self.f: np.ndarray | None = None
        self.f_target: np.ndarray | None = None
        self.final_target: np.ndarray | None = None
        self._rows: np.ndarray | None = None
        self._mask: np.ndarray | None = None
        self._others: np.ndarray | None = None  # the rows :meth:`step` leaves out
        self._signed: np.ndarray | None = None  # the matrix of the last signature, and it
        self._signature: tuple[int, ...] = ()
        if kind == "fk":
            sel = act_sel if act_sel is not None else np.arange(mech.n_actuated)
            self._fk_rows = np.zeros((len(sel), mech.nv))
            self._fk_rows[np.arange(len(sel)), mech.actuator_dofs[sel]] = 1.0
            joints = mech.actuator_joints
            self._fk_wrap = np.array([mech.model.joints[joints[i]].nq == 2 for i in sel])

    @property
    def rows(self) -> np.ndarray:
        """The rows of A forming the square system of :meth:`signature` (empty if none)."""
        if self._rows is None:
            raise RuntimeError("rows: the system has not been evaluated yet")
        return self._rows

    def assembly_mask(self) -> np.ndarray:
        """(nc, nv) ones, zero where a joint sits above both frames of a loop."""
        if self._mask is None:
            m = self.mech
            model = m.model
            mask = np.ones((m.nc, m.nv))
            row = 0
            for lp in m.loops:
                sa = set(model.supports[model.frames[lp.fid_a].parentJoint])
                sb = set(model.supports[model.frames[lp.fid_b].parentJoint])
                for jid in (sa & sb) - {0}:
                    jm = model.joints[jid]
                    mask[row : row + lp.size, jm.idx_v : jm.idx_v + jm.nv] = 0.0
                row += lp.size
            self._mask = mask
        return self._mask

    def current(self, q: np.ndarray) -> np.ndarray:
        """The quantity the target is compared with: the pose, or actuator values."""
        if self.kind == "ik":
            return self.mech.pose(q)
        return self.mech.actuator_values(q)[self._sel()]

    def target_gap(self, q: np.ndarray) -> float:
        """Distance [m, rad] from the current value at q to the final target."""
        return float(np.linalg.norm(wrap_angles(self.current(q) - self.final_target, self.wraps)))

    def _sel(self):
        return self.act_sel if self.act_sel is not None else slice(None)

    @property
    def wraps(self) -> np.ndarray:
        """Which target entries are angles (their differences wrap)."""
        if self.kind == "ik":
            return self.mech.task_map.wraps
        return self._fk_wrap

    def signature(self, a: np.ndarray) -> tuple[int, ...]:
        """The working (IK) or assembly (FK) mode: signs of determinants of the square system.

        For IK on a mechanism whose system splits into blocks (one per leg, see
        :mod:`.blocks`), the sign of each diagonal block's determinant: a leg's elbow flip
        changes its block's sign, and two flips in two legs, which leave the sign of the whole
        determinant unchanged, change two signs. Otherwise the sign of the whole determinant,
        on the independent rows of the first evaluation (a planar mechanism's point loops
        give identically zero rows). A sign flips exactly where the path crosses a
        singularity of its block, that is, changes mode. Empty where the system is not square
        (idle motions): no check then.
        """
        if a is self.a and a is self._signed:  # the system's own matrix, taken already (a
            return self._signature  # continuation's next step starts where the last ended)
        m = self.mech
        solver = m.system_solver if self.kind == "ik" else None
        if solver is not None and solver.square and m.system_rows.size == m.nv:
            if self._rows is None:
                self._rows = m.system_rows
            out = tuple(int(x) for x in solver.det_signs(a[None, self._rows])[0])
        else:
            if self._rows is None:
                self._rows = square_rows(a)
            out = (int(np.sign(np.linalg.det(a[self._rows]))),) if self._rows.size else ()
        if a is self.a:  # (each evaluation makes a new matrix; none is written in place)
            self._signed, self._signature = a, out
        return out

    def step(self, a: np.ndarray, f: np.ndarray) -> np.ndarray:
        """The Newton step ``-A^+ F`` at an evaluation (``a``, ``f``) of this system.

        For IK on a mechanism whose independent rows (:attr:`Mechanism.system_rows`) make a
        square system (no idle motions), one LU solve on those rows, as the batched route
        solves them: the same minimum-norm step as the truncated SVD wherever that system is
        regular, at a fifth to a tenth of its cost (30 x 30: 13-15 against 70-120 us).
        Elsewhere (assembly, FK, idle motions), where the rows left out (dependent at the
        seed: a planar mechanism's out-of-plane rows, an over-constrained loop's) carry a
        residual above the tolerance, and where LAPACK's condition estimate puts the system
        within two orders of the SVD's truncation (condition 1e8 against 1e10) or a pivot
        vanishes, :func:`~.newton.min_norm_step` on every row.
        """
        m = self.mech
        rows = m.system_rows
        if self.kind == "ik" and rows.size == m.nv:
            if rows.size < f.size:
                if self._others is None:
                    self._others = np.setdiff1d(np.arange(f.size), rows)
                if not np.abs(f[self._others]).max() <= m.tol:
                    return min_norm_step(a, f)
            ar = a[rows]
            lu, _, x, info = dgesv(ar, f[rows])
            if info == 0 and np.isfinite(x).all():
                # LAPACK's 1-norm condition estimate: kappa_2 <= n kappa_1, and the estimate
                # is rarely off by more than a small factor; below kappa_2 = 1e8 (two orders
                # inside the SVD's truncation at 1e-10) the LU step is the SVD's step
                rcond, info = dgecon(lu, float(np.abs(ar).sum(axis=0).max()))
                if info == 0 and rcond > 1e-8 * rows.size:
                    return -x
        return min_norm_step(a, f)

    def __call__(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        m = self.mech
        rc = m.loop_residual(q)
        jc = m.loop_jacobian(q)
        self.jc, self.q = jc, q
        if self.kind == "assemble":
            # joints above both frames of a loop only turn its gap vector in the world: the
            # min-norm step would spend motion on them (and swing whole legs away from the
            # seed); at closure their columns are zero anyway
            self.a = jc * self.assembly_mask()
            return rc, self.a
        if self.kind == "ik":
            te, tj = m.task_error(q, self.target)
        else:
            te = wrap_angles(m.actuator_values(q)[self._sel()] - self.target, self._fk_wrap)
            tj = self._fk_rows
        self.a = np.vstack([jc, tj])
        self.f = np.concatenate([rc, te])
        self.f_target = np.array(self.target, dtype=float)
        return self.f, self.a

    def retarget(self, q: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """F and A at q for a new target, reusing the last evaluation where it was at this q:
        the task residual is linear in the target (p - x, or wrapped angle differences) and A
        does not depend on it (except for a full 3-D rotation task, evaluated anew)."""
        self.target = target
        if (
            self.q is q
            and self.f is not None
            and self.kind != "assemble"
            and not (self.kind == "ik" and self.mech.task_map.full_rotation)
        ):
            nc = self.mech.nc
            te = wrap_angles(self.f[nc:] + (self.f_target - target), self.wraps)
            self.f = np.concatenate([self.f[:nc], te])
            self.f_target = np.array(target, dtype=float)
            return self.f, self.a
        return self(q)
