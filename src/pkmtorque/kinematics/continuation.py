"""Assembly, IK and FK: Newton from a start, continuation towards far targets.

Poses far from the start are followed by continuation: a predictor (the Newton step at the last
solution towards the new target, i.e. the first-order tangent), then Newton corrections. A step
is accepted only when the correction is small beside the predicted step and the sign of the
square system's determinant (the working or assembly mode) is kept; otherwise the step is
halved, down to ``MAX_DEPTH`` levels. A correction that stays large or a sign that still flips
is a jump to another working or assembly mode (:class:`BranchJumpError`); a residual that stays
large is an unreachable pose (:class:`KinematicsError`). Nothing jumps silently.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import (
    AssemblyError,
    BranchJumpError,
    InputError,
    KinematicsError,
    NameNotFound,
    ShapeError,
    as_float_array,
    require_finite,
)
from .newton import newton
from .system import KinematicSystem, wrap_angles

if TYPE_CHECKING:  # annotations only: no import at run time
    from ..mechanism import Mechanism

__all__ = [
    "assemble",
    "ik",
    "fk",
    "continue_to",
    "check_targets",
    "start_configuration",
    "CORRECTION_RATIO",
    "MAX_DEPTH",
]

#: largest accepted ratio |correction| / |predicted step| in continuation
CORRECTION_RATIO = 0.5
#: halvings of a continuation step before giving up
MAX_DEPTH = 14


def assemble(mech: Mechanism, q_seed: np.ndarray) -> np.ndarray:
    """Close the loops from a seed, staying near it (minimum-norm Newton steps).

    Raises:
        AssemblyError: naming the loop that stays open and by how much.
    """
    q_seed = np.asarray(q_seed, dtype=float)
    if not mech.loops:
        return q_seed.copy()
    for lp, cos in zip(mech.loops, mech.loop_axis_cosines(q_seed)):
        if lp.needs_aligned_axes and cos < 0:
            raise AssemblyError(
                f"loop '{lp.name}': the z axes of {lp.frames[0]} and {lp.frames[1]} are "
                f"{np.degrees(np.arccos(np.clip(cos, -1, 1))):.1f} degrees apart at the seed "
                "(nearly opposed): flip one frame (rpy [pi, 0, 0]) or change the seed",
                loop=lp.name,
                residual=1.0 - cos,
                location=mech.name,
            )
    res = newton(KinematicSystem(mech, "assemble"), q_seed, mech.model, mech.tol, max_iter=100)
    if not res.converged:
        per_loop = mech.loop_residuals(res.q)
        worst = max(per_loop, key=per_loop.get)
        lp = next(lp for lp in mech.loops if lp.name == worst)
        unit = "m" if lp.type == "point" else "m or rad"
        raise AssemblyError(
            f"cannot close the loops from the seed: loop '{worst}' "
            f"({lp.frames[0]} = {lp.frames[1]}) stays open by {per_loop[worst]:.3g} {unit}; "
            "move the seed nearer an assembly, or check the link lengths",
            loop=worst,
            residual=per_loop[worst],
            location=mech.name,
        )
    for lp, cos in zip(mech.loops, mech.loop_axis_cosines(res.q)):
        if lp.needs_aligned_axes and cos < 0:
            raise AssemblyError(
                f"loop '{lp.name}' closes with its z axes opposed "
                f"({lp.frames[0]} and {lp.frames[1]}): flip one frame or change the seed",
                loop=lp.name,
                residual=2.0,
                location=mech.name,
            )
    return res.q


def check_targets(values: Any, width: int, what: str, names: tuple[str, ...]) -> np.ndarray:
    """Poses or actuator values: (width,) or (N, width), finite.

    Raises:
        ShapeError: naming ``what`` (the parameter, as ``key``).
    """
    arr = as_float_array(values, what)
    if arr.ndim == 2 and arr.shape[0] == 0:
        raise ShapeError("no samples", key=what)
    if not ((arr.ndim == 1 and arr.shape[0] == width) or (arr.ndim == 2 and arr.shape[1] == width)):
        raise ShapeError(
            f"expected {width} values ({', '.join(names)}) per sample, got shape {arr.shape}",
            key=what,
        )
    require_finite(arr, what)
    return arr


def _toward(x_from: np.ndarray, x_to: np.ndarray, wraps: np.ndarray, t: float) -> np.ndarray:
    return x_from + t * wrap_angles(x_to - x_from, wraps)


def continue_to(
    system: KinematicSystem,
    q: np.ndarray,
    x_from: np.ndarray,
    x_to: np.ndarray,
    index: int | None,
    depth: int = 0,
) -> np.ndarray:
    """From the solution q at x_from to the solution at x_to, halving the step as needed.

    Args:
        system: the system (its ``final_target`` set, for messages).
        q: the solution at ``x_from``.
        x_from, x_to: the current and the new target.
        index: the path sample being solved (for messages), or ``None``.
    """
    mech = system.mech
    model = mech.model
    f, a = system.retarget(q, x_to)
    sig0 = system.signature(a)
    dq = system.step(a, f)
    if not np.all(np.isfinite(dq)):
        raise KinematicsError(
            "the target is beyond floating point from here (the step overflows)",
            residual=float("inf"),
            location=mech.name,
        )
    step = float(np.linalg.norm(dq))
    q_pred = pin.integrate(model, q, dq)
    res = newton(system, q_pred, model, mech.tol, max_iter=12, step=system.step)
    corr = float(np.linalg.norm(pin.difference(model, q_pred, res.q)))
    same_mode = sig0 == system.signature(system.a)
    if res.converged and same_mode and corr <= CORRECTION_RATIO * step + 1e-9:
        system.reached = res.q
        return res.q
    if depth >= MAX_DEPTH:
        _give_up(system, q, index, res, same_mode, corr, step)
    x_mid = _toward(x_from, x_to, system.wraps, 0.5)
    q_mid = continue_to(system, q, x_from, x_mid, index, depth + 1)
    system.target = x_to
    return continue_to(system, q_mid, x_mid, x_to, index, depth + 1)


def _give_up(system, q, index, res, same_mode: bool, corr: float, step: float):
    mech = system.mech
    at = f" at sample {index}" if index is not None else ""
    if not res.converged:
        reached = system.reached if system.reached is not None else q
        gap = system.target_gap(reached)
        raise KinematicsError(
            f"target{at} is unreachable in this working mode: the nearest "
            f"{'pose' if system.kind == 'ik' else 'actuator values'} reached on the way "
            f"is {gap:.3g} from it (the path leaves the workspace or meets a singularity)",
            residual=gap,
            location=mech.name,
        )
    why = (
        f"correction {corr:.3g} beside a step of {step:.3g}"
        if same_mode
        else "the sign of the kinematic determinant flips"
    )
    raise BranchJumpError(
        f"the solution{at} would jump to another "
        f"{'working' if system.kind == 'ik' else 'assembly'} mode ({why}): the path "
        "crosses or grazes a singularity",
        index=index if index is not None else -1,
        residual=res.error,
        location=mech.name,
    )


def start_configuration(mech: Mechanism, q0: np.ndarray | None) -> np.ndarray:
    """The configuration a solver starts from: ``q0`` closed, or the mechanism's seed."""
    if q0 is None:
        return mech.q0
    q0 = mech.check_q(q0)
    if mech.loops and float(np.abs(mech.loop_residual(q0)).max()) > 1e-6:
        q0 = assemble(mech, q0)
    return q0


def ik(mech: Mechanism, pose: Any, q0: np.ndarray | None = None) -> np.ndarray:
    """Full configuration q (nq,) for a task pose, in the working mode of ``q0``.

    Args:
        mech: the mechanism.
        pose: (m,) values of the task coordinates [m, rad].
        q0: start configuration (default: the assembled seed).

    Raises:
        KinematicsError: unreachable pose, with the residual; BranchJumpError: the only way
            there crosses a singularity.
    """
    mech.require_end_effector()
    target = check_targets(pose, len(mech.task), "pose", mech.task)
    if target.ndim != 1:
        raise ShapeError(
            f"expected one pose of {len(mech.task)} values, got shape "
            f"{target.shape} (use ik_path for many)",
            key="pose",
        )
    q = start_configuration(mech, q0)
    system = KinematicSystem(mech, "ik")
    system.final_target = target
    q = continue_to(system, q, mech.pose(q), target, None)
    mech.check_joint_limits(q)
    return q


def fk(mech: Mechanism, actuator_values: Any, q0: np.ndarray | None = None) -> np.ndarray:
    """Full configuration from actuator values, in the assembly mode of ``q0``.

    Args:
        actuator_values: (n_actuated,) values [rad or m] in the order of ``actuated``, or a
            mapping name -> value for a subset (for a redundantly actuated mechanism, ``dof``
            of them determine the rest).

    Raises:
        KinematicsError: the values are inconsistent (redundant actuators that disagree) or
            unreachable.
    """
    if isinstance(actuator_values, dict):
        sel = []
        for name in actuator_values:
            if name not in mech.actuated:
                raise NameNotFound("actuator", name, mech.actuated, key="actuator values")
            sel.append(mech.actuated.index(name))
        if len(sel) < (mech.dof or 0):
            raise InputError(
                f"{len(sel)} actuator values given, the mechanism has {mech.dof} degrees "
                f"of freedom: give at least {mech.dof} of {', '.join(mech.actuated)}",
                key="actuator values",
            )
        act_sel = np.array(sel, dtype=int)
        target = as_float_array(list(actuator_values.values()), "actuator values")
        if target.ndim != 1:
            raise ShapeError("one number per actuator", key="actuator values")
    else:
        target = check_targets(actuator_values, mech.n_actuated, "actuator values", mech.actuated)
        if target.ndim != 1:
            raise ShapeError("expected one vector", key="actuator values")
        act_sel = None
    if not np.all(np.isfinite(target)):
        raise InputError("NaN or infinite values", key="actuator values")
    q = start_configuration(mech, q0)
    system = KinematicSystem(mech, "fk", act_sel=act_sel)
    system.final_target = target
    try:
        q = continue_to(system, q, system.current(q), target, None)
    except KinematicsError as exc:
        if act_sel is None and mech.redundancy:
            raise KinematicsError(
                f"no configuration has these {mech.n_actuated} actuator values "
                f"(residual {exc.residual:.3g}); with redundancy {mech.redundancy} they must "
                f"agree: give a mapping of {mech.dof} of them instead",
                exc.residual,
                location=mech.name,
            ) from None
        raise
    mech.check_joint_limits(q, "configuration")
    return q
