"""The :class:`Mechanism`: one state object per mechanism.

It owns the Pinocchio model and its own ``pin.Data``, caches the work done at one q (frame
placements and joint Jacobians, once per q), and exposes, public and read-only, what the rest
of the library builds on: the loops, the task map, the actuators, the structure (mobility,
idle motions, dof, redundancy) and the evaluation at q (loop residual and Jacobian, pose, task
error). Kinematics (:mod:`pkmtorque.kinematics`), the actuation matrix
(:mod:`pkmtorque.actuation`) and the structure analysis (:mod:`pkmtorque.structure`) live in
their own modules; the methods here are thin delegations.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from . import dynamics, kinematics
from .actuation import Actuation, ActuationSolver, singularity_error
from .configuration import (
    JointLimit,
    check_configuration,
    check_position_limits,
    config_to_mapping,
    joint_value,
    position_limits,
    unit_blocks,
)
from .construction import (
    Locator,
    actuator_joints,
    block_solver,
    check_rank_tol,
    chosen_end_effectors,
    dof_names,
    end_effector_specs,
    seed_array,
    system_rows,
)
from .errors import InputError, NameNotFound, as_float_array
from .kinematics.blocks import BlockSolver
from .loops import LoopConstraint
from .model import build_model, config_from_mapping, frame_id, seed_configuration
from .seeding import check_seed, revolute_joints, settle
from .spec import EndEffectorSpec, MechanismSpec, read_any, resolve_path
from .structure import Analysis, analyse, describe, task_problem, unheld_floating_joints
from .task import TaskBlock, TaskMap

__all__ = ["Mechanism", "Actuation", "Analysis", "load"]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class Mechanism:
    """A closed-chain mechanism: a spanning tree, loop closures, actuators and a task.

    Build it with :func:`load` (from a file) or :meth:`from_spec`.

    Attributes:
        name: human-readable name.
        model: the ``pin.Model`` of the spanning tree (with declared frames).
        data: this mechanism's own ``pin.Data``.
        loops: the loop constraints.
        actuated: actuated joint names (order of tau and of j's columns).
        task: task coordinates (order of j's rows and of a pose), ``()`` without end-effector;
            with several end-effectors qualified by their frame (``left_foot.x``).
        task_map: the :class:`~pkmtorque.task.TaskMap` (``None`` without end-effector).
        end_effector: the (first) end-effector frame name, or ``None``.
        end_effectors: every end-effector frame, in the order of j's rows.
        q_seed: the seed configuration the loops were closed from (inside the limits).
        q0: the assembled seed configuration.
        rank_tol: the relative tolerance on singular values for ranks (mobility, idle
            motions); ``rank_tol=`` of :func:`load` or ``rank_tol:`` of the file.
        analysis: the structure at ``q0`` (:class:`~pkmtorque.structure.Analysis`).
        limits: actuator name -> (lower, upper) bounds [N·m] or [N].
        spec: the description it was built from (``None`` when built by hand).
    """

    #: the default relative tolerance on singular values for ranks (loop Jacobian, idle
    #: motions); a mechanism's own comes from ``rank_tol:`` or ``load(rank_tol=)``
    rank_tol = 1e-9
    #: relative smallest singular value below which j or J_e G counts as singular
    singular_tol = 1e-8
    #: closure / IK tolerance on the max-abs residual [m, rad]
    tol = 1e-10

    def __init__(
        self,
        model: pin.Model,
        loops: list[LoopConstraint],
        actuated: list[str],
        end_effector: str | list[str] | tuple[EndEffectorSpec, ...] | None = None,
        task: Any = None,
        seed: dict[str, Any] | np.ndarray | None = None,
        *,
        name: str = "",
        limits: dict[str, tuple[float, float]] | None = None,
        spec: MechanismSpec | None = None,
        overridden: bool = False,
        rank_tol: float | None = None,
    ):
        self.model = model
        self.data = model.createData()
        self.loops = list(loops)
        self.name = name or model.name
        self.spec = spec
        self.nc = sum(lp.size for lp in self.loops)
        if rank_tol is not None:
            self.rank_tol = check_rank_tol(rank_tol)
        # end-effector and task given by the caller, not read from the file
        self._locator = Locator(spec, self.name, overridden)
        self._cache_q: np.ndarray | None = None
        self._frames: dict[int, tuple[np.ndarray, np.ndarray]] = {}  # per-q caches
        self._jacobians: dict[int, np.ndarray] = {}
        self._batch: kinematics.BatchKinematics | None = None

        self.actuated = tuple(actuated)
        locked = self.spec.locked if self.spec is not None else {}
        self._act_jid = actuator_joints(
            model, self.loops, self.actuated, locked, self._err, self._where
        )
        self._act_v = np.array([model.joints[j].idx_v for j in self._act_jid], dtype=int)
        self._act_v.flags.writeable = False

        self.task: tuple[str, ...] = ()
        self.task_map: TaskMap | None = None
        try:
            ees = end_effector_specs(end_effector, task)
        except InputError as exc:
            raise exc.restated(location=self.name) from None
        self.end_effectors = tuple(e.frame for e in ees)
        self.end_effector = self.end_effectors[0] if ees else None
        if ees:
            blocks = []
            for k, e in enumerate(ees):
                key = "end_effector" if overridden else f"{self._locator.ee_key(k)}.frame"
                fid = frame_id(model, e.frame, **self._where(key))
                blocks.append(TaskBlock(e.frame, fid, e.task))
            self.task_map = TaskMap(blocks)
            self.task = self.task_map.labels

        self.limits = dict(limits or {})
        for a in self.limits:
            if a not in self.actuated:
                raise NameNotFound("actuator", a, self.actuated, key="limits")

        self._unit_blocks = unit_blocks(model)  # quaternions, (cos, sin) pairs
        self._position_limits = position_limits(model)
        unheld = unheld_floating_joints(
            model, [f for lp in self.loops for f in (lp.fid_a, lp.fid_b)]
        )
        if unheld:
            raise self._err(
                "loops",
                f"joint '{unheld[0]}' is a floating joint but no loop holds the body it "
                "carries: add a loop to one of its links",
            )

        q_seed = seed_array(model, seed, spec)
        source = spec.format_name if spec is not None else "model"
        revolute = {iq for _, iq in revolute_joints(model)}
        q_seed, bad, why = check_seed(q_seed, self._position_limits, revolute, source)
        if bad is not None:
            raise self._err(f"seed.{bad.name}", why + ": give a seed inside them")
        self.q_seed = q_seed
        self.q_seed.flags.writeable = False
        self.q0 = settle(self, self.q_seed, kinematics.assemble(self, self.q_seed), source)
        self.q0.flags.writeable = False
        self.analysis = self.analyse(self.q0)
        self._check_task()
        self._rows, self._blocks = np.zeros(0, int), None
        if self.task_map is not None:
            jc, je = self.jacobians(self.q0)
            self._rows = system_rows(jc, je)
            self._blocks = block_solver(
                model, self.loops, self.task_map, np.vstack([jc, je]), self._rows
            )
        self._solver = self.actuation_solver(self._act_v)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_spec(
        cls,
        spec: MechanismSpec,
        *,
        end_effector: str | list[str] | None = None,
        task: Any = None,
        seed: dict[str, Any] | None = None,
        rank_tol: float | None = None,
    ) -> Mechanism:
        """Build the model and the mechanism from a validated description.

        Args:
            spec: the description.
            end_effector: override (or supply) the end-effector frame, or several.
            task: override (or supply) the task coordinates (see :func:`load`).
            seed: joint name -> value over the file's seed; ``keyframe`` names an MJCF
                keyframe to start from.
            rank_tol: override the relative rank tolerance (``rank_tol:`` of the file).
        """
        model, loops = build_model(spec)
        ees = chosen_end_effectors(spec, end_effector, task)
        mech = cls(
            model,
            loops,
            spec.actuated,
            ees,
            None,
            seed_configuration(model, spec, seed),
            name=spec.name,
            limits=spec.limits,
            spec=spec,
            overridden=end_effector is not None or task is not None,
            rank_tol=rank_tol if rank_tol is not None else spec.rank_tol,
        )
        mech.gravity = spec.gravity  # the file's gravity: (None: [0, 0, -9.81] m/s²)
        return mech

    def _where(self, key: str) -> dict[str, str]:
        """The ``key``/``location`` fields of an error about ``key`` (see
        :class:`~pkmtorque.construction.Locator`)."""
        return self._locator.where(key)

    def _err(self, key: str, message: str) -> InputError:
        return self._locator.error(key, message)

    def _check_task(self) -> None:
        """Every task coordinate must be movable, their number equal the DOF, their rows
        independent (see :func:`pkmtorque.structure.task_problem`)."""
        if self.task_map is None:
            return
        self.update(self.q0)
        problem = task_problem(
            self.analysis,
            self.task_jacobian(self.q0),
            [self._jacobian(f) for f in self.task_map.fids],
            self.task_map,
            [self._locator.ee_key(k) for k in range(len(self.task_map.blocks))],
            self.n_actuated,
            dof_names(self.model),
        )
        if problem is not None:
            raise self._err(*problem)

    # ------------------------------------------------------------------ structure
    @property
    def system_rows(self) -> np.ndarray:
        """Rows of ``[J_c; J_e]`` (and of the IK system) that are independent at ``q0``
        (every task row among them; empty where none are): the solved equations."""
        return self._rows

    @property
    def system_solver(self) -> BlockSolver | None:
        """The block-by-block minimum-norm solver of the system's rows (``None``: dense)."""
        return self._blocks

    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @property
    def mobility(self) -> int:
        """Dimension of the loop Jacobian's null space at the seed configuration."""
        return self.analysis.mobility

    @property
    def idle(self) -> int | None:
        """Number of idle motions (``None`` without end-effector)."""
        return self.analysis.idle

    @property
    def dof(self) -> int | None:
        """Mobility minus idle motions (``None`` without end-effector)."""
        return self.analysis.dof

    @property
    def redundancy(self) -> int | None:
        """Actuators minus degrees of freedom."""
        return None if self.dof is None else len(self.actuated) - self.dof

    @property
    def n_actuated(self) -> int:
        return len(self.actuated)

    @property
    def actuator_joints(self) -> tuple[int, ...]:
        """Pinocchio joint ids of the actuated joints, in the order of ``actuated``."""
        return self._act_jid

    @property
    def actuator_dofs(self) -> np.ndarray:
        """Indices in the velocity vector v of the actuated joints (order of ``actuated``);
        a read-only array."""
        return self._act_v

    @property
    def wrench_components(self) -> tuple[str, ...]:
        """The names of j's rows: ``fx fy fz mx my mz`` picked by the task (qualified by the
        frame with several end-effectors: ``left_foot.fz``)."""
        return self.task_map.wrench_labels if self.task_map is not None else ()

    @property
    def joint_limits(self) -> tuple[JointLimit, ...]:
        """The position limits of the 1-DOF joints (the URDF's or MJCF's)."""
        return tuple(self._position_limits)

    @property
    def ee_fid(self) -> int | None:
        """The Pinocchio frame id of the (first) end-effector frame, ``None`` without one."""
        return self.task_map.fids[0] if self.task_map is not None else None

    @property
    def batch(self) -> kinematics.BatchKinematics:
        """The vectorised kinematics of this mechanism (built on first use)."""
        if self._batch is None:
            self._batch = kinematics.BatchKinematics(self.model, self.loops, self.task_map)
        return self._batch

    def require_end_effector(self) -> None:
        """Raise :class:`InputError` when the mechanism has no end-effector (no task)."""
        if self.task_map is None:
            raise InputError(
                "no end-effector: give one (end_effector in the file, or end_effector= and task=)",
                key="end_effector",
                location=self.name,
            )

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Actuator bounds from ``limits`` as (lower, upper) arrays, +-inf where unset."""
        lo = np.full(self.n_actuated, -np.inf)
        hi = np.full(self.n_actuated, np.inf)
        for k, a in enumerate(self.actuated):
            if a in self.limits:
                lo[k], hi[k] = self.limits[a]
        return lo, hi

    gravity = dynamics.GravityAttribute()  # the world gravity [m/s²]; model.gravity follows
    required_wrench = dynamics.required_wrench  # j(q) @ tau == mech.required_wrench(q, v, a, w)

    def __repr__(self) -> str:
        return (
            f"Mechanism({self.name!r}: nq={self.nq}, nv={self.nv}, loops={len(self.loops)}, "
            f"mobility={self.mobility}, dof={self.dof}, actuated={list(self.actuated)}, "
            f"task={list(self.task)})"
        )

    def analyse(self, q: np.ndarray) -> Analysis:
        """Mobility, idle motions and DOF at q (rank-revealing SVDs)."""
        q = self.check_q(q)
        je = self.task_jacobian(q) if self.task_map is not None else None
        return analyse(self.loop_jacobian(q), je, self._act_v, self.rank_tol)

    def null_space(self, q: np.ndarray) -> np.ndarray:
        """Orthonormal basis G (nv, mobility) of the loop-closing velocities at q."""
        return analyse(self.loop_jacobian(q), None, self._act_v, self.rank_tol).null_basis

    def idle_motions(self, q: np.ndarray | None = None) -> np.ndarray:
        """(nv, idle) basis of motions that move no task coordinate and no actuator."""
        self.require_end_effector()
        return (self.analysis if q is None else self.analyse(q)).idle_basis

    # ------------------------------------------------------------------ evaluation at q
    def check_q(self, q: Any) -> np.ndarray:
        """Validate configurations: shape (nq,) or (N, nq), finite, unit quaternions and unit
        (cos, sin) pairs (to 1e-6: Pinocchio assumes them normalised)."""
        return check_configuration(self.model, q, self._unit_blocks)

    def check_joint_limits(self, q: np.ndarray, what: str = "pose") -> None:
        """Raise KinematicsError where a configuration (or (N, nq) batch) leaves the URDF (or
        MJCF) position limits of a joint, naming the joint, the value and the limits."""
        source = self.spec.format_name if self.spec is not None else "model"
        check_position_limits(self._position_limits, q, what, self.name, source)

    def update(self, q: np.ndarray) -> None:
        """Run forward kinematics and joint Jacobians at q (cached: a no-op for the same q)."""
        if self._cache_q is not None and np.array_equal(q, self._cache_q):
            return
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        self._cache_q = np.array(q, dtype=float)
        self._frames.clear()
        self._jacobians.clear()

    def _frame(self, fid: int) -> tuple[np.ndarray, np.ndarray]:
        """World rotation and position of a frame at the cached q (converted once per q)."""
        out = self._frames.get(fid)
        if out is None:
            m = self.data.oMf[fid]
            out = self._frames[fid] = (m.rotation, m.translation)
        return out

    def _jacobian(self, fid: int) -> np.ndarray:
        """A frame's LOCAL_WORLD_ALIGNED Jacobian (6, nv) at the cached q (once per q)."""
        out = self._jacobians.get(fid)
        if out is None:
            # (eigenpy hands a one-column matrix back as a vector: nv = 1 needs the reshape)
            out = pin.getFrameJacobian(self.model, self.data, fid, _LWA).reshape(6, self.nv)
            self._jacobians[fid] = out
        return out

    def loop_residual(self, q: np.ndarray) -> np.ndarray:
        """Stacked loop closure errors, shape (nc,) [m, rad]."""
        self.update(q)
        if not self.loops:
            return np.zeros(0)
        return np.concatenate(
            [lp.residual(*self._frame(lp.fid_a), *self._frame(lp.fid_b)) for lp in self.loops]
        )

    def loop_residuals(self, q: np.ndarray) -> dict[str, float]:
        """Loop name -> norm of its closure error."""
        self.update(q)
        return {
            lp.name: float(
                np.linalg.norm(lp.residual(*self._frame(lp.fid_a), *self._frame(lp.fid_b)))
            )
            for lp in self.loops
        }

    def loop_axis_cosines(self, q: np.ndarray) -> list[float]:
        """Per loop, the cosine of the angle between its two frames' z axes."""
        self.update(q)
        return [
            float(lp.axis_cosine(self._frame(lp.fid_a)[0], self._frame(lp.fid_b)[0]))
            for lp in self.loops
        ]

    def loop_jacobian(self, q: np.ndarray) -> np.ndarray:
        """d(loop residual)/dt = J_c v, shape (nc, nv)."""
        self.update(q)
        if not self.loops:
            return np.zeros((0, self.nv))
        return np.vstack(
            [
                lp.jacobian(
                    self._frame(lp.fid_a)[0],
                    self._frame(lp.fid_b)[0],
                    self._jacobian(lp.fid_b) - self._jacobian(lp.fid_a),
                )
                for lp in self.loops
            ]
        )

    def frame_placement(self, q: np.ndarray, frame: str | int) -> pin.SE3:
        """World placement of a frame at q."""
        self.update(q)
        fid = frame if isinstance(frame, int) else frame_id(self.model, frame)
        return pin.SE3(self.data.oMf[fid])

    def ee_jacobian(self, q: np.ndarray) -> np.ndarray:
        """End-effector Jacobian (6, nv): twist at its origin, world-aligned axes."""
        self.require_end_effector()
        self.update(q)
        return self._jacobian(self.task_map.fids[0])

    def task_jacobian(self, q: np.ndarray) -> np.ndarray:
        """J_e (m, nv): the task rows of the end-effector twist Jacobian."""
        self.require_end_effector()
        self.update(q)
        return self.task_map.twist_rows([self._jacobian(f) for f in self.task_map.fids])

    def jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Loop Jacobian J_c (nc, nv) and task rows J_e (m, nv) of the end-effector Jacobian."""
        return self.loop_jacobian(q), self.task_jacobian(q)

    def pose(self, q: np.ndarray) -> np.ndarray:
        """Task coordinates at q: positions [m] and URDF roll-pitch-yaw angles [rad]."""
        self.require_end_effector()
        self.update(q)
        return self.task_map.pose([self._frame(f) for f in self.task_map.fids])

    def task_error(self, q: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual of the task at q against a target pose, and its Jacobian (m, nv) (see
        :mod:`pkmtorque.task`)."""
        self.require_end_effector()
        self.update(q)
        frames = [(*self._frame(f), self._jacobian(f)) for f in self.task_map.fids]
        return self.task_map.error(frames, np.asarray(target, dtype=float))

    def actuator_values(self, q: np.ndarray) -> np.ndarray:
        """Actuated joint values at q [rad or m]."""
        return np.array([joint_value(self.model, jid, q) for jid in self._act_jid])

    def q_mapping(self, q: np.ndarray) -> dict[str, float | list[float]]:
        """Joint name -> value (a list for multi-DOF joints)."""
        return config_to_mapping(self.model, q)

    def q_from_mapping(self, values: dict[str, Any], base: np.ndarray | None = None):
        """A configuration from joint name -> value, others from ``base`` (default q0)."""
        return config_from_mapping(self.model, values, self.q0 if base is None else base)

    def batch_jacobians(self, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """J_c (N, nc, nv) and J_e (N, m, nv) at N configurations by the vectorised
        kinematics, cross-checked against Pinocchio at a few of them; ``None`` where that
        route does not apply (then ask :meth:`jacobians` one by one)."""
        a = self.batch_system(qs)
        return None if a is None else (a[:, : self.nc], a[:, self.nc :])

    def batch_system(self, qs: np.ndarray) -> np.ndarray | None:
        """``[J_c; J_e]`` (N, nc + m, nv) as :meth:`batch_jacobians` has them, stacked."""
        if not self.batch.supported:
            return None
        ev = self.batch.evaluate(qs)
        ok = kinematics.agrees_with_pinocchio(self, qs, ev.jc, ev.je, samples=5)
        return ev.system if ok else None

    # ------------------------------------------------------------------ actuation
    def actuation(self, q: np.ndarray) -> Actuation:
        """The actuation matrix with its singular values and singularity flags.

        Args:
            q: one configuration (nq,) or a batch (N, nq).

        Returns:
            :class:`Actuation`; where a configuration is singular its ``j`` is NaN and its
            ``singular`` flag says which kind.
        """
        self.require_end_effector()
        qa = self.check_q(as_float_array(q, "configuration"))
        if qa.ndim == 1:
            jc, je = self.jacobians(qa)
            return self._solver(jc[None], je[None]).sample(0)
        fast = self.batch_jacobians(qa) if len(qa) >= 16 else None
        if fast is not None:
            return self._solver(*fast)
        pairs = [self.jacobians(qk) for qk in qa]
        jc = np.array([p[0] for p in pairs]).reshape(len(qa), self.nc, self.nv)
        je = np.array([p[1] for p in pairs]).reshape(len(qa), len(self.task), self.nv)
        return self._solver(jc, je)

    def actuation_from_jacobians(
        self, jc: np.ndarray, je: np.ndarray, route: str = "auto"
    ) -> Actuation:
        """j from stacked loop and task Jacobians (N, nc, nv), (N, m, nv), vectorised over N
        (see :class:`~pkmtorque.actuation.ActuationSolver`).

        Args:
            route: ``"svd"`` (general, tells constraint singularities apart), ``"square"``
                (no idle motions only, several times faster) or ``"auto"``.
        """
        return self._solver(jc, je, route)

    def actuation_solver(self, actuator_dofs: Any) -> ActuationSolver:
        """The j solver of this mechanism's structure for other actuated velocity indices.

        The kinematics does not depend on which joints carry motors: layout studies solve a
        path once and get each layout's j from the same Jacobians (with
        ``actuator_dofs = range(nv)``, the columns of every joint at once).

        Args:
            actuator_dofs: indices into the velocity vector v, in the order of j's columns.
        """
        dofs = np.asarray(actuator_dofs, dtype=int)
        if dofs.ndim != 1 or np.any((dofs < 0) | (dofs >= self.nv)):
            raise InputError(f"expected velocity indices in 0..{self.nv - 1}", key="actuator_dofs")
        return ActuationSolver(
            nv=self.nv,
            nc=self.nc,
            actuator_dofs=dofs,
            constraint_rank=self.analysis.constraint_rank,
            rows=self._rows,
            rank_tol=self.rank_tol,
            singular_tol=self.singular_tol,
            solver=self._blocks,
        )

    def actuation_matrix(self, q: np.ndarray) -> np.ndarray:
        """The actuation matrix ``j`` (w = j @ tau): (dof, n_actuated), or (N, dof, n) for
        an (N, nq) batch.

        Raises:
            SingularityError: at a singular configuration (the first one, for a batch),
                saying which kind and the smallest singular value.
        """
        act = self.actuation(q)
        flags = np.atleast_1d(act.singular)
        bad = np.flatnonzero(flags != "")
        if bad.size:
            k = int(bad[0])
            raise singularity_error(
                flags[k],
                np.atleast_1d(act.sigma_min)[k],
                np.atleast_1d(act.sigma_task)[k],
                k if np.ndim(act.singular) else None,
                self.name,
            )
        return act.j

    # ------------------------------------------------------------------ kinematics
    def ik(self, pose: Any, q0: np.ndarray | None = None) -> np.ndarray:
        """Full configuration for a task pose (see :func:`pkmtorque.kinematics.ik`)."""
        return kinematics.ik(self, pose, q0)

    def ik_path(self, poses: Any, q0: np.ndarray | None = None) -> np.ndarray:
        """(N, nq) configurations along (N, m) poses (see
        :func:`pkmtorque.kinematics.ik_path`)."""
        return kinematics.ik_path(self, poses, q0)

    def fk(self, actuator_values: Any, q0: np.ndarray | None = None) -> np.ndarray:
        """Full configuration for actuator values (see :func:`pkmtorque.kinematics.fk`)."""
        return kinematics.fk(self, actuator_values, q0)

    def describe(self) -> dict[str, Any]:
        """A JSON-ready summary (the ``info`` command; see
        :func:`pkmtorque.structure.describe`)."""
        return describe(self)


def load(
    path: str | Path,
    *,
    end_effector: str | list[str] | None = None,
    task: Any = None,
    seed: dict[str, Any] | None = None,
    rank_tol: float | None = None,
    args: dict[str, Any] | None = None,
) -> Mechanism:
    """Load a mechanism: a pkmtorque YAML, a Gepetto ``robot.yaml``, an MJCF file, or the name
    of a bundled mechanism (``2rrr``, ``3rrr``, ...).

    Args:
        path: the file (or bundled name).
        end_effector: end-effector frame, where the file names none (or to override it); a
            list of frames for several end-effectors (j's rows follow them in order).
        task: task coordinates for that end-effector (``"x,y,rz"`` or a list); for several,
            one block per frame (a list of lists, or ``"x,y,z;x,y,z"``), or one for all.
        seed: joint name -> value, over the file's seed (an angle for a revolute joint,
            ``[x, y, z, roll, pitch, yaw]`` for a floating one, ...); ``{"keyframe": NAME}``
            starts from an MJCF keyframe.
        rank_tol: relative tolerance on singular values for ranks (default 1e-9, or the
            file's ``rank_tol:``): raise it above a near-idle motion's size to count that
            motion as idle.
        args: xacro arguments (name -> value) over the file's ``args:``, for a YAML whose
            ``urdf:`` is a xacro file (:mod:`pkmtorque.spec.xacro`); the seed stays the file's.

    Raises:
        MechanismFileError, NameNotFound, AssemblyError: with one-line messages.

    Warns:
        PkmWarning: a Gepetto file converts joints its URDF does not have (ignored).
    """
    spec = read_any(resolve_path(path), args)
    return Mechanism.from_spec(
        spec, end_effector=end_effector, task=task, seed=seed, rank_tol=rank_tol
    )
