"""What a :class:`~pkmtorque.mechanism.Mechanism` is built from, checked: end-effectors and
their tasks (from a file, or given in code), the rank tolerance, the seed as a configuration.

Every check raises an :class:`~pkmtorque.errors.InputError` whose ``key`` names the parameter
(``end_effector``, ``task``, ``rank_tol``, ``seed``); the mechanism adds where.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

from .actuation import independent_rows
from .configuration import check_configuration, joint_id
from .errors import InputError, ShapeError
from .kinematics.blocks import BlockSolver, structural_pattern
from .loops import LoopConstraint
from .model import config_from_mapping
from .spec import TASK_COORDINATES, EndEffectorSpec, MechanismSpec
from .spec.schema import parse_tasks

__all__ = [
    "Locator",
    "system_rows",
    "block_solver",
    "actuator_joints",
    "end_effector_specs",
    "chosen_end_effectors",
    "check_rank_tol",
    "seed_array",
    "dof_names",
]


class Locator:
    """Where an error about a key of a mechanism's description is: the file's line, or, for
    an end-effector or task given by the caller (``overridden``), the parameter and the
    mechanism's name."""

    def __init__(self, spec: MechanismSpec | None, name: str, overridden: bool):
        self.spec, self.name, self.overridden = spec, name, overridden

    def _given(self, key: str) -> bool:
        return key.startswith("end_effector") and self.overridden

    def where(self, key: str) -> dict[str, str]:
        """The ``key``/``location`` fields of an error about ``key``."""
        if self._given(key):
            return {
                "key": "end_effector" if key != "end_effector.task" else "task",
                "location": self.name,
            }
        if self.spec is not None and self.spec.path is not None:
            return {"key": self.spec.shown_key(key), "location": self.spec.location(key)}
        return {"key": key}

    def error(self, key: str, message: str) -> InputError:
        """An error about ``key``, located (a file's error at its line)."""
        if self.spec is not None and self.spec.path is not None and not self._given(key):
            return self.spec.error(key, message)
        return InputError(message, **self.where(key))

    def ee_key(self, k: int) -> str:
        """The file's key of the k-th end-effector: ``end_effector`` or ``end_effector[k]``."""
        if self.spec is not None and f"end_effector[{k}]" in self.spec.lines:
            return f"end_effector[{k}]"
        return "end_effector"


def system_rows(jc: np.ndarray, je: np.ndarray) -> np.ndarray:
    """Independent rows of [J_c; J_e] at the seed, every task row among them (else empty).

    A planar mechanism's point loops give identically zero rows; a QR with column pivoting on
    the transpose picks independent ones. Square (nv rows) where there are no idle motions.
    """
    rows = independent_rows(np.vstack([jc, je]))
    return rows if np.sum(rows >= jc.shape[0]) == je.shape[0] else np.zeros(0, int)


def block_solver(
    model: pin.Model, loops, task_map, a: np.ndarray, rows: np.ndarray
) -> BlockSolver | None:
    """The block solver of the system's rows, where its blocks reproduce a dense
    minimum-norm solve of ``a[rows]`` (the system at the seed); else ``None``."""
    if not rows.size:
        return None
    groups = [(lp.fid_a, lp.fid_b) for lp in loops]
    groups += [(b.fid,) for b in task_map.blocks]
    sizes = [lp.size for lp in loops] + [b.size for b in task_map.blocks]
    solver = BlockSolver(structural_pattern(model, groups, sizes)[rows])
    if not solver.usable:
        return None
    a = a[rows][None]
    rhs = np.random.default_rng(0).normal(size=(1, rows.size))
    try:
        ok = np.allclose(solver.solve(a, rhs), (np.linalg.pinv(a) @ rhs[..., None])[..., 0])
    except np.linalg.LinAlgError:
        ok = False
    return solver if ok else None


def end_effector_specs(end_effector: Any, task: Any) -> tuple[EndEffectorSpec, ...]:
    """The end-effectors given to the constructor: :class:`EndEffectorSpec` s as they are,
    or frames and their tasks (see :func:`pkmtorque.spec.schema.parse_tasks`)."""
    if end_effector is None or (isinstance(end_effector, tuple) and not end_effector):
        if task:
            raise InputError("task coordinates given without an end-effector", key="task")
        return ()
    if isinstance(end_effector, tuple) and all(
        isinstance(e, EndEffectorSpec) for e in end_effector
    ):
        return end_effector
    if not task:
        raise InputError("an end-effector needs task coordinates", key="task")
    return parse_tasks(end_effector, task)


def chosen_end_effectors(
    spec: MechanismSpec, end_effector: Any, task: Any
) -> tuple[EndEffectorSpec, ...]:
    """The file's end-effectors, or those given by the caller (frames, tasks or both)."""
    if end_effector is None and task is None:
        return spec.end_effectors
    own = spec.end_effectors
    frames = end_effector if end_effector is not None else [e.frame for e in own]
    if task is None:
        if not own:
            raise InputError(
                f"end-effector {frames!r:.60} given without task coordinates "
                f"(from {' '.join(TASK_COORDINATES)})",
                key="task",
            )
        task = [list(e.task) for e in own] if len(own) > 1 else list(own[0].task)
    if not frames:
        raise InputError("task coordinates given without an end-effector frame", key="task")
    return parse_tasks(frames, task)


def check_rank_tol(value: Any) -> float:
    """A relative rank tolerance in (0, 0.1]."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"expected a number, got {value!r:.40}", key="rank_tol", value=value)
    if not 0 < value <= 0.1:
        raise InputError(
            f"expected a relative tolerance in (0, 0.1], got {value:g} (the default is 1e-9)",
            key="rank_tol",
            value=value,
        )
    return float(value)


def seed_array(
    model: pin.Model, seed: dict[str, Any] | np.ndarray | None, spec: MechanismSpec | None
) -> np.ndarray:
    """A seed as a configuration: an (nq,) array checked, or joint name -> value over the
    neutral configuration (errors located at the spec's ``seed.<joint>``)."""
    if isinstance(seed, np.ndarray):
        q = np.array(seed, dtype=float)
        if q.shape != (model.nq,):
            raise ShapeError(
                f"expected a configuration of {model.nq} values, got shape {q.shape}",
                key="seed",
            )
        return check_configuration(model, q)
    return config_from_mapping(model, seed or {}, spec=spec)


def dof_names(model: pin.Model) -> list[str]:
    """For each velocity index of the model, the joint it belongs to."""
    out = [""] * model.nv
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        out[jm.idx_v : jm.idx_v + jm.nv] = [model.names[jid]] * jm.nv
    return out


def actuator_joints(
    model: pin.Model,
    loops: list[LoopConstraint],
    actuated: tuple[str, ...],
    locked: dict[str, Any],
    err: Callable[[str, str], InputError],
    where: Callable[[str], dict[str, str]],
) -> tuple[int, ...]:
    """The joint ids of the actuated joints, each a 1-DOF joint of the tree.

    Args:
        err: builds an error about a key (located by the mechanism).
        where: the ``key``/``location`` fields of an error about a key.

    Raises:
        InputError: a locked joint, a loop's cut named as a joint, an unknown joint
            (:class:`NameNotFound`), or a joint of several degrees of freedom.
    """
    out = []
    for k, name in enumerate(actuated):
        key = f"actuated[{k}]"
        if not model.existJointName(name):
            if name in locked:
                raise err(key, f"joint '{name}' is locked (locked:): a motor needs a free joint")
            cut = [lp for lp in loops if name in (lp.name, *lp.frames)]
            if cut:
                lp = cut[0]
                raise err(
                    key,
                    f"'{name}' is where loop '{lp.name}' cuts the tree "
                    f"({lp.frames[0]} = {lp.frames[1]}), not a joint of it: a motor needs a "
                    "joint of the spanning tree; cut the loop at a passive joint instead",
                )
        jid = joint_id(model, name, **where(key))
        if model.joints[jid].nv != 1:
            raise err(
                key,
                f"joint '{name}' has {model.joints[jid].nv} degrees of freedom; a motor "
                "drives a 1-DOF joint (revolute or prismatic)",
            )
        out.append(jid)
    return tuple(out)
