"""Kinematics of N configurations at once, from the Pinocchio model's own data.

Pinocchio evaluates one configuration per call, and at a few microseconds per call its Python
overhead, not its arithmetic, bounds a path of thousands of samples. :class:`BatchKinematics`
evaluates the same kinematics for all N samples with numpy: forward kinematics from the
model's joint placements and motion axes, frame placements and LOCAL_WORLD_ALIGNED Jacobians
(on each frame's support columns only), ``pin.integrate``/``pin.difference``, and, through the
very classes that serve one configuration (:mod:`pkmtorque.loops`, :mod:`pkmtorque.task`), the
loop residuals and Jacobians and the task error and its Jacobian.

Supported: revolute (bounded or continuous, any axis), prismatic, spherical and free-flyer
joints, fixed frames, every loop type, any task. Other joints (planar, helical, composite, ...)
make :attr:`BatchKinematics.supported` False (the callers then take the sequential route,
which gives the same numbers, only slower); so do rotations within
:data:`pkmtorque.lie.NEAR_PI` of pi in a ``log3`` (frame loops, full 3-D rotation tasks),
which come out NaN.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pinocchio as pin

from .. import lie
from ..loops import LoopConstraint
from ..task import TaskMap

if TYPE_CHECKING:  # annotations only: no import at run time
    from ..mechanism import Mechanism

__all__ = ["BatchKinematics", "FrameBatch", "Evaluation", "Placements", "agrees_with_pinocchio"]

_I3 = np.eye(3)


class _Joint(NamedTuple):
    """One joint of the tree, as the batched kinematics needs it."""

    jid: int
    parent: int
    r0: np.ndarray  # placement in the parent joint's frame: rotation
    p0: np.ndarray  # ... and translation [m]
    kind: str  # R, RUB (continuous), P, FF (free flyer), SPH (spherical)
    axis: np.ndarray | None  # unit axis in the joint frame (1-DOF joints)
    iq: int
    iv: int


def _columns(cols: list[int]) -> np.ndarray | slice:
    """Velocity indices as a slice where they are contiguous (basic indexing is cheaper)."""
    if cols and cols == list(range(cols[0], cols[0] + len(cols))):
        return slice(cols[0], cols[0] + len(cols))
    return np.array(cols, dtype=int)


def _disjoint(a: np.ndarray | slice, b: np.ndarray | slice) -> bool:
    """Whether two column slices share no column (``False`` for index arrays)."""
    if not (isinstance(a, slice) and isinstance(b, slice)):
        return False
    return a.stop <= b.start or b.stop <= a.start


def _rmul(a: np.ndarray, m: np.ndarray) -> np.ndarray:
    """``a @ m`` for stacked (N, 3, 3) ``a`` and a constant (3, k) ``m``: one BLAS product
    over the N samples instead of N small ones."""
    n = a.shape[0]
    return (np.ascontiguousarray(a).reshape(3 * n, 3) @ m).reshape(n, 3, m.shape[1])


class Placements(NamedTuple):
    """The joints at N configurations, per joint id.

    Attributes:
        rot: world rotations, one (N, 3, 3) array per joint (the universe first).
        pos: world positions, (N, 3) per joint [m].
        axes: world axes (N, 3) of the 1-DOF joints (``None`` for the others).
    """

    rot: list[np.ndarray]
    pos: list[np.ndarray]
    axes: list[np.ndarray | None]


class FrameBatch(NamedTuple):
    """A frame at N configurations.

    Attributes:
        r: world rotations (N, 3, 3).
        p: world positions (N, 3) [m].
        cols: the velocity indices of the frame's support (k,): a slice where contiguous.
        jac: its LOCAL_WORLD_ALIGNED Jacobian on those columns (N, 6, k); zero elsewhere.
    """

    r: np.ndarray
    p: np.ndarray
    cols: np.ndarray | slice
    jac: np.ndarray


class Evaluation(NamedTuple):
    """The loop and task quantities at N configurations.

    Attributes:
        jc: loop Jacobians (N, nc, nv).
        je: task rows of the end-effector twist Jacobians (N, m, nv).
        f: the IK residual ``[loops; task error]`` (N, nc + m), or ``None`` without targets.
        a: its Jacobian (N, nc + m, nv), or ``None``.
        pose: the task poses (N, m), or ``None``.
        system: without targets, ``[J_c; J_e]`` (N, nc + m, nv), of which jc and je are
            views; else ``None``.
    """

    jc: np.ndarray
    je: np.ndarray
    f: np.ndarray | None = None
    a: np.ndarray | None = None
    pose: np.ndarray | None = None
    system: np.ndarray | None = None


def _joint_kind(jm, s: np.ndarray) -> tuple[str, np.ndarray | None] | str:
    """(kind, axis) of a supported joint, else the reason it is not."""
    short = jm.shortname()
    if short == "JointModelFreeFlyer":
        return "FF", None
    if short == "JointModelSpherical":
        return "SPH", None
    if jm.nv != 1 or jm.nq not in (1, 2):
        return f"({short}) is not supported"
    lin, ang = s[:3, 0], s[3:, 0]
    if np.linalg.norm(ang) > 0.5 and np.linalg.norm(lin) < 1e-12:
        return ("R" if jm.nq == 1 else "RUB"), ang / np.linalg.norm(ang)
    if np.linalg.norm(lin) > 0.5 and np.linalg.norm(ang) < 1e-12 and jm.nq == 1:
        return "P", lin / np.linalg.norm(lin)
    return f"({short}) is not a plain revolute or prismatic joint"


class BatchKinematics:
    """Vectorised kinematics of one mechanism (see the module docstring).

    Args:
        model: the mechanism's Pinocchio model (read only).
        loops: its loop constraints.
        task: its task map (``None`` without end-effector).

    Raises nothing: :attr:`supported` says whether the mechanism can use it, and
    :attr:`reason` why not.
    """

    def __init__(self, model: pin.Model, loops: list[LoopConstraint], task: TaskMap | None):
        self.model = model
        self.loops = list(loops)
        self.task = task
        self.nv = model.nv
        self.nc = sum(lp.size for lp in self.loops)
        self.supported = True
        self.reason = ""
        self._joints: list[_Joint] = []
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        for jid in range(1, model.njoints):
            jm = model.joints[jid]
            kind = _joint_kind(jm, np.asarray(data.joints[jid].S).reshape(6, -1))
            if isinstance(kind, str):
                self.supported = False
                self.reason = f"joint '{model.names[jid]}' {kind}"
                return
            pl = model.jointPlacements[jid]
            self._joints.append(
                _Joint(
                    jid,
                    model.parents[jid],
                    pl.rotation.copy(),
                    pl.translation.copy(),
                    kind[0],
                    kind[1],
                    jm.idx_q,
                    jm.idx_v,
                )
            )
        # support[jid]: the joints from the root to jid
        self._support = {0: []}
        for jnt in self._joints:
            self._support[jnt.jid] = self._support[jnt.parent] + [jnt.jid]
        self._frames: dict[int, tuple] = {}
        self._consts: dict[int, list[np.ndarray]] = {}

    # ------------------------------------------------------------------ kinematics
    def _constants(self, jnt: _Joint) -> list[np.ndarray]:
        """The constant right factors of a joint's placement in its parent's world rotation:
        for a revolute joint ``r0, r0 K, r0 K^2`` (Rodrigues, ``R_j = I + s K + (1 - c) K^2``)
        and ``[r0 axis, p0]``, else ``r0`` and ``p0``. Separate factors give contiguous
        products (elementwise work on strided (N, 3, 3) slices costs several times more)."""
        if jnt.jid not in self._consts:
            r0, p0 = jnt.r0, jnt.p0[:, None]
            if jnt.kind in ("R", "RUB"):
                k = lie.skew(jnt.axis)
                tail = np.hstack([(r0 @ jnt.axis)[:, None], p0])
                self._consts[jnt.jid] = [r0, r0 @ k, r0 @ k @ k, tail]
            else:
                self._consts[jnt.jid] = [r0, p0]
        return self._consts[jnt.jid]

    def forward(self, qs: np.ndarray) -> Placements:
        """World placements of every joint at N configurations (and the world axes of the
        1-DOF joints)."""
        n = qs.shape[0]
        nj = self.model.njoints
        rot: list[np.ndarray] = [np.broadcast_to(_I3, (n, 3, 3))] + [None] * (nj - 1)
        pos: list[np.ndarray] = [np.zeros((n, 3))] + [None] * (nj - 1)
        axes: list[np.ndarray | None] = [None] * nj
        for jnt in self._joints:
            jid, kind, iq = jnt.jid, jnt.kind, jnt.iq
            # every product has a constant right factor: one gemm over the N samples each
            rp = np.ascontiguousarray(rot[jnt.parent]).reshape(3 * n, 3)
            prods = [(rp @ m).reshape(n, 3, m.shape[1]) for m in self._constants(jnt)]
            pos[jid] = pos[jnt.parent] + prods[-1][:, :, -1]
            if kind in ("R", "RUB"):
                if kind == "R":
                    c, s = np.cos(qs[:, iq]), np.sin(qs[:, iq])
                else:
                    c, s = qs[:, iq], qs[:, iq + 1]
                base, k1, k2, tail = prods
                r = s[:, None, None] * k1
                r += base
                k2 *= (1 - c)[:, None, None]
                r += k2
                rot[jid] = r
                axes[jid] = tail[:, :, 0]
                continue
            base_r = prods[0]
            if kind == "FF":
                rot[jid] = base_r @ lie.quat_to_matrix(qs[:, iq + 3 : iq + 7])
                pos[jid] = pos[jid] + np.einsum("nij,nj->ni", base_r, qs[:, iq : iq + 3])
            elif kind == "SPH":
                rot[jid] = base_r @ lie.quat_to_matrix(qs[:, iq : iq + 4])
            else:  # P
                rot[jid] = base_r
                axes[jid] = _rmul(base_r, jnt.axis[:, None])[:, :, 0]
                pos[jid] = pos[jid] + axes[jid] * qs[:, iq, None]
        return Placements(rot, pos, axes)

    def _frame_plan(self, fid: int) -> tuple:
        """(parent joint, local placement (rotation, translation (3, 1)), columns, runs): the
        support in runs of revolute joints (evaluated together) and single other joints."""
        if fid not in self._frames:
            f = self.model.frames[fid]
            jid = f.parentJoint
            cols: list[int] = []
            runs: list[tuple[str, list[int]]] = []
            for j in self._support[jid]:
                jnt = self._joints[j - 1]
                cols += list(range(jnt.iv, jnt.iv + {"FF": 6, "SPH": 3}.get(jnt.kind, 1)))
                kind = "R" if jnt.kind in ("R", "RUB") else jnt.kind
                if kind == "R" and runs and runs[-1][0] == "R":
                    runs[-1][1].append(j)
                else:
                    runs.append((kind, [j]))
            local = (f.placement.rotation.copy(), f.placement.translation[:, None].copy())
            self._frames[fid] = (jid, local, _columns(cols), runs)
        return self._frames[fid]

    def frame(self, pl: Placements, fid: int) -> FrameBatch:
        """World placement and LWA Jacobian of a frame, on its support's columns only."""
        jid, (r_local, p_local), cols, runs = self._frame_plan(fid)
        r = _rmul(pl.rot[jid], r_local)  # (contiguous: the loops' products take it faster)
        p = pl.pos[jid] + _rmul(pl.rot[jid], p_local)[:, :, 0]
        n = p.shape[0]
        width = cols.stop - cols.start if isinstance(cols, slice) else cols.size
        jac = np.empty((n, 6, width))  # every entry is written below
        k = 0
        for kind, joints in runs:
            if kind == "R":  # w = a, v = a x (p - p_j), for the run's joints at once
                if len(joints) == 1:
                    a = pl.axes[joints[0]]
                    jac[:, :3, k] = lie.cross(a, p - pl.pos[joints[0]])
                    jac[:, 3:, k] = a
                    k += 1
                    continue
                w = len(joints)
                a = np.stack([pl.axes[j] for j in joints], axis=1)  # (N, w, 3)
                d = p[:, None, :] - np.stack([pl.pos[j] for j in joints], axis=1)
                jac[:, :3, k : k + w] = np.swapaxes(lie.cross(a, d), 1, 2)
                jac[:, 3:, k : k + w] = np.swapaxes(a, 1, 2)
                k += w
                continue
            j = joints[0]
            if kind in ("FF", "SPH"):
                ang = pl.rot[j]  # (N, 3, 3): world axes of the joint frame
                if kind == "FF":
                    jac[:, :3, k : k + 3] = ang
                    jac[:, 3:, k : k + 3] = 0.0
                    k += 3
                # a rotation about the joint's axes moves p by w x (p - p_j)
                jac[:, :3, k : k + 3] = -lie.cross_rows(p - pl.pos[j], ang)
                jac[:, 3:, k : k + 3] = ang
                k += 3
            else:  # P
                jac[:, :3, k] = pl.axes[j]
                jac[:, 3:, k] = 0.0
                k += 1
        return FrameBatch(r, p, cols, jac)

    def dense(self, cols: np.ndarray, jac: np.ndarray) -> np.ndarray:
        """Jacobian columns on ``cols`` -> the full (N, rows, nv) array."""
        out = np.zeros(jac.shape[:2] + (self.nv,))
        out[:, :, cols] = jac
        return out

    def integrate(self, qs: np.ndarray, vs: np.ndarray) -> np.ndarray:
        """``pin.integrate`` for all samples."""
        out = qs.copy()
        for _, _, _, _, kind, _, iq, iv in self._joints:
            if kind == "FF":
                w = vs[:, iv + 3 : iv + 6]
                r = lie.quat_to_matrix(qs[:, iq + 3 : iq + 7])
                out[:, iq : iq + 3] = qs[:, iq : iq + 3] + np.einsum(
                    "nij,nj->ni", r @ lie.se3_v(w), vs[:, iv : iv + 3]
                )
                out[:, iq + 3 : iq + 7] = lie.quat_times_exp(qs[:, iq + 3 : iq + 7], w)
            elif kind == "SPH":
                out[:, iq : iq + 4] = lie.quat_times_exp(qs[:, iq : iq + 4], vs[:, iv : iv + 3])
            elif kind == "RUB":
                c, s = qs[:, iq], qs[:, iq + 1]
                cv, sv = np.cos(vs[:, iv]), np.sin(vs[:, iv])
                out[:, iq], out[:, iq + 1] = c * cv - s * sv, s * cv + c * sv
            else:
                out[:, iq] = qs[:, iq] + vs[:, iv]
        return out

    def difference(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """``pin.difference`` for all samples (rows of q0 and q1)."""
        out = np.empty((q0.shape[0], self.nv))
        for _, _, _, _, kind, _, iq, iv in self._joints:
            if kind in ("FF", "SPH"):
                qi = iq + 3 if kind == "FF" else iq
                r0 = lie.quat_to_matrix(q0[:, qi : qi + 4])
                r1 = lie.quat_to_matrix(q1[:, qi : qi + 4])
                w = lie.log3(lie.swap(r0) @ r1)
                if kind == "FF":
                    p_rel = np.einsum("nji,nj->ni", r0, q1[:, iq : iq + 3] - q0[:, iq : iq + 3])
                    out[:, iv : iv + 3] = np.einsum("nij,nj->ni", lie.se3_v(w, True), p_rel)
                    out[:, iv + 3 : iv + 6] = w
                else:
                    out[:, iv : iv + 3] = w
            elif kind == "RUB":
                out[:, iv] = np.arctan2(
                    q0[:, iq] * q1[:, iq + 1] - q0[:, iq + 1] * q1[:, iq],
                    q0[:, iq] * q1[:, iq] + q0[:, iq + 1] * q1[:, iq + 1],
                )
            else:
                out[:, iv] = q1[:, iq] - q0[:, iq]
        return out

    # ------------------------------------------------------------------ loops and task
    def evaluate(self, qs: np.ndarray, targets: np.ndarray | None = None) -> Evaluation:
        """Loop and task Jacobians at N configurations; with targets (N, m), also the IK
        residual ``F``, its Jacobian ``A`` (as :class:`~pkmtorque.kinematics.system.
        KinematicSystem` of kind ``ik`` has them) and the poses."""
        n, nc = qs.shape[0], self.nc
        m = self.task.size if self.task is not None else 0
        pl = self.forward(qs)
        a = np.zeros((n, nc + m, self.nv))  # [J_c; task rows], written in place
        f = np.empty((n, nc + m)) if targets is not None else None  # residuals for IK only
        row = 0
        for lp in self.loops:
            fa, fb = self.frame(pl, lp.fid_a), self.frame(pl, lp.fid_b)
            rows = slice(row, row + lp.size)
            if f is not None:
                r = lp.residual(fa.r, fa.p, fb.r, fb.p)
                if lp.rotation_is_log:  # NaN where the log is ill-conditioned (callers fall
                    near = np.linalg.norm(r[:, 3:], axis=1) > np.pi - lie.NEAR_PI  # back)
                    r[near] = np.nan
                f[:, rows] = r
            # the loop Jacobian is linear in J_b - J_a: each frame on its own columns
            op = lp.rotation_operator(fa.r, fb.r)
            a[:, rows, fb.cols] = lp.jacobian(fa.r, fb.r, fb.jac, op)  # (the rows were zero)
            ja = lp.jacobian(fa.r, fb.r, fa.jac, op)
            if _disjoint(fa.cols, fb.cols):  # (a view: written in place)
                np.negative(ja, out=a[:, rows, fa.cols])
            else:
                a[:, rows, fa.cols] -= ja
            row += lp.size
        jc = a[:, :nc]
        if self.task is None:
            return Evaluation(jc, a[:, nc:], system=a)
        frames = [self.frame(pl, fid) for fid in self.task.fids]
        # without targets the task rows of a are J_e's (the IK's task rows differ)
        je = a[:, nc:] if targets is None else np.zeros((n, m, self.nv))
        for block, sl, fr in zip(self.task.blocks, self.task.slices, frames):
            je[:, sl, fr.cols] = fr.jac[:, block.rows]
        if targets is None:
            return Evaluation(jc, je, system=a)
        pose = self.task.pose([(fr.r, fr.p) for fr in frames])
        for block, sl, fr in zip(self.task.blocks, self.task.slices, frames):
            err, tj = block.error(fr.r, fr.p, fr.jac, targets[:, sl])
            if block.full_rotation:
                near = np.linalg.norm(err[:, block.angular], axis=1) > np.pi - lie.NEAR_PI
                err[near] = np.nan
            f[:, nc + sl.start : nc + sl.stop] = err
            a[:, nc + sl.start : nc + sl.stop, fr.cols] = tj
        return Evaluation(jc, je, f, a, pose)

    def jacobians(self, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Loop Jacobians (N, nc, nv) and task rows of the end-effector Jacobian (N, m, nv)."""
        ev = self.evaluate(qs)
        return ev.jc, ev.je


def agrees_with_pinocchio(
    mech: Mechanism,
    qs: np.ndarray,
    jc: np.ndarray,
    je: np.ndarray,
    targets: np.ndarray | None = None,
    samples: int = 9,
    among: np.ndarray | None = None,
) -> bool:
    """Whether batched loop and task Jacobians (and, with targets, the closure and the
    poses) agree with Pinocchio at ``samples`` samples spread over the batch (or over the
    indices ``among``: those the batched kinematics computed), to 1e-9."""
    pool = np.arange(len(qs)) if among is None or not len(among) else np.asarray(among)
    for k in pool[np.unique(np.linspace(0, len(pool) - 1, samples).astype(int))]:
        jc_p, je_p = mech.jacobians(qs[k])
        scale = max(1.0, float(np.abs(jc_p).max(initial=0)), float(np.abs(je_p).max()))
        if (
            np.abs(jc_p - jc[k]).max(initial=0) > 1e-9 * scale
            or np.abs(je_p - je[k]).max() > 1e-9 * scale
        ):
            return False
        if targets is not None and (
            np.abs(mech.loop_residual(qs[k])).max(initial=0) > 10 * mech.tol
            or np.abs(mech.task_error(qs[k], targets[k])[0]).max() > 10 * mech.tol
        ):
            return False
    return True
