"""Mobility, idle motions and degrees of freedom, from the Jacobians at one configuration.

**Mobility** is the dimension of ``null(J_c)`` (the velocities that keep every loop closed);
**idle motions** move neither a task coordinate nor an actuator (a rod spinning between two
spherical joints; the spin of a point end-effector's frame); **dof** = mobility - idle;
**redundancy** = actuators - dof. Ranks are decided by SVD with a relative tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
import scipy.linalg

from .actuation import null_space
from .spec.schema import TASK_COORDINATES
from .task import TaskMap

if TYPE_CHECKING:  # annotations only
    from .mechanism import Mechanism

__all__ = [
    "NEAR_IDLE",
    "Analysis",
    "analyse",
    "task_problem",
    "unheld_floating_joints",
    "describe",
]


#: relative size below which a motion that moves the task or an actuator is reported as
#: near-idle (with ``rank_tol`` above its size it counts as idle)
NEAR_IDLE = 1e-3


@dataclass
class Analysis:
    """Mobility analysis at one configuration.

    Attributes:
        constraint_rank: rank of the loop Jacobian.
        mobility: dimension of its null space (closed-loop velocities).
        idle: number of idle motions (move no task coordinate and no actuator), ``None``
            without a task.
        dof: mobility minus idle (``None`` without a task).
        idle_basis: (nv, idle) orthonormal basis of the idle motions (``None`` without a task).
        constraint_sv: singular values of the loop Jacobian.
        null_basis: (nv, mobility) orthonormal basis G of the loop-closing velocities.
        near_idle: the relative sizes (below :data:`NEAR_IDLE`, above the rank tolerance) of
            the motions that move the task and the actuators only slightly: each counts as a
            degree of freedom, and as idle with a ``rank_tol`` above its size.
        rank_tol: the relative tolerance the ranks were decided with.
    """

    constraint_rank: int
    mobility: int
    idle: int | None
    dof: int | None
    idle_basis: np.ndarray | None = None
    constraint_sv: np.ndarray = field(default_factory=lambda: np.zeros(0))
    null_basis: np.ndarray | None = field(default=None, repr=False)
    near_idle: tuple[float, ...] = ()
    rank_tol: float = 1e-9


def analyse(
    jc: np.ndarray, je: np.ndarray | None, actuator_dofs: np.ndarray, rank_tol: float
) -> Analysis:
    """Mobility, idle motions and DOF from the loop Jacobian ``jc`` (nc, nv) and the task rows
    ``je`` (m, nv) (``None`` without end-effector), by rank-revealing SVDs."""
    g, rank, s = null_space(jc, rank_tol)
    mobility = g.shape[1]
    if je is None:
        return Analysis(rank, mobility, None, None, None, s, g, rank_tol=rank_tol)
    # idle: moves no task coordinate and no actuator (a point end-effector's frame may spin
    # with its link: for the statics of the task that spin is idle too)
    moving = np.vstack([je @ g, g[actuator_dofs]])
    n_idle, n_rank, sv = null_space(moving, rank_tol)
    idle = n_idle.shape[1]
    scale = max(1.0, float(sv[0])) if sv.size else 1.0
    kept = sv[:n_rank] / scale
    near = tuple(float(v) for v in sorted(kept[kept < NEAR_IDLE]))
    return Analysis(
        rank, mobility, idle, mobility - idle, g @ n_idle, s, g, near, rank_tol=rank_tol
    )


def unheld_floating_joints(model: pin.Model, fids: list[int]) -> list[str]:
    """The floating (6-DOF) joints whose subtree holds none of the frames ``fids`` (the
    loops' frames): nothing holds the body they carry."""
    held = set()
    for fid in fids:
        jid = model.frames[fid].parentJoint
        while jid > 0:
            held.add(jid)
            jid = model.parents[jid]
    return [
        model.names[jid]
        for jid in range(1, model.njoints)
        if model.joints[jid].nv == 6 and jid not in held
    ]


def task_problem(
    an: Analysis,
    je: np.ndarray,
    je6s: list[np.ndarray],
    task_map: TaskMap,
    keys: list[str],
    n_actuated: int,
    dof_names: list[str],
) -> tuple[str, str] | None:
    """What is wrong with a task at the seed, as ``(key, message)``, or ``None``.

    Every task coordinate must be movable, the actuators at least as many as the degrees of
    freedom, the task coordinates exactly as many, and independent.

    Args:
        an: the analysis at the seed.
        je: the task rows of the end-effector Jacobians there (m, nv).
        je6s: each end-effector frame's whole Jacobian (6, nv), to say what moves.
        task_map: the task (its blocks give the frames and coordinates).
        keys: for each block, the key of its ``{frame, task}`` in the file.
        n_actuated: the number of actuators.
        dof_names: for each velocity index, the joint it belongs to.
    """
    tol = an.rank_tol
    g = an.null_basis
    jeg = je @ g
    scale = max(1.0, float(np.abs(jeg).max()) if jeg.size else 1.0)
    labels = task_map.labels
    for k, (block, sl) in enumerate(zip(task_map.blocks, task_map.slices)):
        for c, nrm in zip(block.coords, np.linalg.norm(jeg[sl], axis=1)):
            if nrm < tol * scale:
                rows = je6s[k] @ g
                movable = [
                    t for t, row in zip(TASK_COORDINATES, rows) if np.linalg.norm(row) > tol * scale
                ]
                return (
                    f"{keys[k]}.task",
                    f"the mechanism cannot move task coordinate '{c}' at '{block.frame}' "
                    f"(it moves: {', '.join(movable) or 'nothing'})",
                )
    hint = _near_idle_hint(an)
    if n_actuated < an.dof:
        return (
            "actuated",
            f"{n_actuated} actuators for {an.dof} degrees of freedom: the mechanism is "
            "under-actuated (j maps actuator efforts onto the task; it needs at least as "
            f"many actuators as degrees of freedom){hint}",
        )
    where = " and ".join(f"'{b.frame}'" for b in task_map.blocks)
    if len(labels) != an.dof:
        more = ""
        if an.dof > len(labels):
            more = _self_motion_hint(an, jeg, g, dof_names, an.dof - len(labels)) + hint
        return (
            f"{keys[0]}.task",
            f"{len(labels)} task coordinates ({', '.join(labels)}) but the mechanism has "
            f"{an.dof} degrees of freedom at {where} (mobility {an.mobility}, idle {an.idle})"
            f"{more}",
        )
    dependent = _dependent_rows(jeg, tol)
    if dependent:
        dep, rank = dependent
        k = next(i for i, sl in enumerate(task_map.slices) if sl.start <= dep[0] < sl.stop)
        names = ", ".join(f"'{labels[i]}'" for i in dep)
        return (
            f"{keys[k]}.task",
            f"task coordinates {names} depend on the others at the seed (the task rows have "
            f"rank {rank} for {len(labels)} coordinates: j would be singular); choose "
            "independent task coordinates",
        )
    return None


def _dependent_rows(jeg: np.ndarray, tol: float) -> tuple[list[int], int] | None:
    """The rows of ``J_e G`` that depend on the others (by a QR with column pivoting of its
    transpose: the rows left out of the first ``rank`` pivots), and the rank."""
    if jeg.shape[0] == 0:
        return None
    _, r, piv = scipy.linalg.qr(jeg.T, pivoting=True, mode="economic")
    d = np.abs(np.diag(r))
    rank = int(np.sum(d > tol * max(1.0, float(d[0])))) if d.size else 0
    if rank >= jeg.shape[0]:
        return None
    return sorted(int(i) for i in piv[rank:]), rank


def _near_idle_hint(an: Analysis) -> str:
    if not an.near_idle:
        return ""
    sizes = ", ".join(f"{v:.2g}" for v in an.near_idle)
    n = len(an.near_idle)
    return (
        f"; {n} of them move{'s' if n == 1 else ''} the task and the actuators only by "
        f"{sizes} (relative): with rank_tol above {max(an.near_idle):.2g} "
        f"{'it counts' if n == 1 else 'they count'} as idle"
    )


def _self_motion_hint(
    an: Analysis, jeg: np.ndarray, g: np.ndarray, dof_names: list[str], extra: int
) -> str:
    """The joints a redundant chain moves without moving the task (self-motion)."""
    free, _, _ = null_space(jeg, an.rank_tol)  # in G's coordinates: task-still motions
    motions = g @ free
    if an.idle_basis is not None and an.idle_basis.shape[1]:
        idle = an.idle_basis
        motions = motions - idle @ (idle.T @ motions)  # without the idle ones
    if not motions.size or np.abs(motions).max() < 1e-9:
        return ""
    weight = np.linalg.norm(motions, axis=1)
    joints: list[str] = []
    for iv in np.argsort(-weight):
        if weight[iv] < 1e-6 * weight.max():
            break
        if dof_names[iv] not in joints:
            joints.append(dof_names[iv])
        if len(joints) == max(2, extra):
            break
    lock = ", ".join(f"{j}: 0.0" for j in joints[:extra])
    return (
        f": {extra} motion{'s' if extra > 1 else ''} move{'s' if extra == 1 else ''} the "
        f"joints ({', '.join(joints)}, ...) but not the task, as a redundant arm's "
        f"self-motion does: lock {'a joint' if extra == 1 else f'{extra} joints'} "
        f"(locked: {{{lock}}}) or add task coordinates"
    )


def describe(mech: Mechanism) -> dict[str, Any]:
    """A JSON-ready summary of a mechanism's structure (the ``info`` command)."""
    spec = mech.spec
    return {
        "name": mech.name,
        "file": str(spec.path) if spec is not None and spec.path else None,
        "nq": mech.nq,
        "nv": mech.nv,
        "constraint_rank": mech.analysis.constraint_rank,
        "mobility": mech.mobility,
        "idle": mech.idle,
        "dof": mech.dof,
        "actuated": list(mech.actuated),
        "redundancy": mech.redundancy,
        "end_effector": mech.end_effector,
        "end_effectors": list(mech.end_effectors),
        "task": list(mech.task),
        "wrench": list(mech.wrench_components),
        "rank_tol": mech.rank_tol,
        "near_idle": list(mech.analysis.near_idle),
        "locked": dict(spec.locked) if spec is not None else {},
        "loops": [
            {"name": lp.name, "type": lp.type, "frames": list(lp.frames), "equations": lp.size}
            for lp in mech.loops
        ],
        "limits": {a: list(b) for a, b in mech.limits.items()},
    }
