"""What a :class:`~pkmtorque.mechanism.Mechanism` is built from, checked: end-effectors and
their tasks (from a file, or given in code), the rank tolerance, the seed as a configuration.

Every check raises an :class:`~pkmtorque.errors.InputError` whose ``key`` names the parameter
(``end_effector``, ``task``, ``rank_tol``, ``seed``); the mechanism adds where.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from .configuration import check_configuration
from .errors import InputError, ShapeError
from .model import config_from_mapping
from .spec import TASK_COORDINATES, EndEffectorSpec, MechanismSpec
from .spec.schema import parse_tasks

__all__ = [
    "end_effector_specs",
    "chosen_end_effectors",
    "check_rank_tol",
    "seed_array",
    "dof_names",
]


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
