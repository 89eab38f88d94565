"""Mobility, idle motions and degrees of freedom, from the Jacobians at one configuration.

**Mobility** is the dimension of ``null(J_c)`` (the velocities that keep every loop closed);
**idle motions** move neither a task coordinate nor an actuator (a rod spinning between two
spherical joints; the spin of a point end-effector's frame); **dof** = mobility - idle;
**redundancy** = actuators - dof. Ranks are decided by SVD with a relative tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .actuation import null_space
from .spec.schema import TASK_COORDINATES

__all__ = ["Analysis", "analyse", "task_problem", "unheld_floating_joints"]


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
    """

    constraint_rank: int
    mobility: int
    idle: int | None
    dof: int | None
    idle_basis: np.ndarray | None = None
    constraint_sv: np.ndarray = field(default_factory=lambda: np.zeros(0))
    null_basis: np.ndarray | None = field(default=None, repr=False)


def analyse(
    jc: np.ndarray, je: np.ndarray | None, actuator_dofs: np.ndarray, rank_tol: float
) -> Analysis:
    """Mobility, idle motions and DOF from the loop Jacobian ``jc`` (nc, nv) and the task rows
    ``je`` (m, nv) (``None`` without end-effector), by rank-revealing SVDs."""
    g, rank, s = null_space(jc, rank_tol)
    mobility = g.shape[1]
    if je is None:
        return Analysis(rank, mobility, None, None, None, s, g)
    # idle: moves no task coordinate and no actuator (a point end-effector's frame may spin
    # with its link: for the statics of the task that spin is idle too)
    moving = np.vstack([je @ g, g[actuator_dofs]])
    n_idle, _, _ = null_space(moving, rank_tol)
    idle = n_idle.shape[1]
    return Analysis(rank, mobility, idle, mobility - idle, g @ n_idle, s, g)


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
    je6: np.ndarray,
    task: tuple[str, ...],
    frame: str,
    n_actuated: int,
    rank_tol: float,
) -> tuple[str, str] | None:
    """What is wrong with a task at the seed, as ``(key, message)``, or ``None``.

    Every task coordinate must be movable, the actuators at least as many as the degrees of
    freedom, and the task coordinates exactly as many.

    Args:
        an: the analysis at the seed.
        je: the task rows of the end-effector Jacobian there (m, nv).
        je6: the whole end-effector Jacobian (6, nv), to say what the mechanism can move.
    """
    g = an.null_basis
    jeg = je @ g
    scale = max(1.0, float(np.abs(jeg).max()) if jeg.size else 1.0)
    for t, nrm in zip(task, np.linalg.norm(jeg, axis=1)):
        if nrm < rank_tol * scale:
            movable = [
                c
                for c, row in zip(TASK_COORDINATES, je6 @ g)
                if np.linalg.norm(row) > rank_tol * scale
            ]
            return (
                "end_effector.task",
                f"the mechanism cannot move task coordinate '{t}' at '{frame}' (it moves: "
                f"{', '.join(movable)})",
            )
    if n_actuated < an.dof:
        return (
            "actuated",
            f"{n_actuated} actuators for {an.dof} degrees of freedom: the mechanism is "
            "under-actuated (j maps actuator efforts onto the task; it needs at least as "
            "many actuators as degrees of freedom)",
        )
    if len(task) != an.dof:
        return (
            "end_effector.task",
            f"{len(task)} task coordinates ({', '.join(task)}) but the mechanism has {an.dof} "
            f"degrees of freedom at '{frame}' (mobility {an.mobility}, idle {an.idle})",
        )
    return None
