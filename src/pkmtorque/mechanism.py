"""The :class:`Mechanism`: one state object per mechanism.

It owns the Pinocchio model and its own ``pin.Data``, caches the work done at one q (frame
placements, joint Jacobians, loop residual and Jacobian, end-effector Jacobian), knows the
mobility, idle motions, degrees of freedom and redundancy, and computes the actuation matrix
``j`` with ``w = j @ tau``.

The actuation matrix, from the loop Jacobian ``J_c`` (its null space basis ``G``: the
velocities that keep every loop closed), the task rows ``J_e`` of the end-effector Jacobian
(LOCAL_WORLD_ALIGNED: twist at the end-effector origin, world axes) and the selection ``S`` of
actuated velocities::

    v = G z,  t = J_e G z  =>  z = (J_e G)^+ t,  qdot_act = S G (J_e G)^+ t
    tau . qdot_act = w . t  =>  j = (S G (J_e G)^+)^T

Idle motions (in ``G`` but moving neither a task coordinate of the end-effector nor an
actuator, such as a rod spinning between two spherical joints) fall in the null space of
``J_e G`` and are removed by the pseudo-inverse; they never reach ``j``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .errors import (
    InputError,
    KinematicsError,
    NameNotFound,
    ShapeError,
    SingularityError,
    as_float_array,
)
from .joints import config_to_mapping, joint_id, joint_value, unit_blocks
from .loops import LoopConstraint
from .model import add_frames, build_tree, config_from_mapping, frame_id, make_loops
from .spec import (
    TASK_COORDINATES,
    MechanismSpec,
    build_mjcf_tree,
    parse_task,
    read_any,
    resolve_path,
)

__all__ = [
    "Mechanism",
    "Actuation",
    "Analysis",
    "load",
    "square_rows",
    "singularity_error",
]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_TASK_ROW = {name: k for k, name in enumerate(TASK_COORDINATES)}
_WRENCH = ("fx", "fy", "fz", "mx", "my", "mz")


@dataclass
class Analysis:
    """Mobility analysis at one configuration.

    Attributes:
        constraint_rank: rank of the loop Jacobian.
        mobility: dimension of its null space (closed-loop velocities).
        idle: number of idle motions (move no task coordinate and no actuator).
        dof: mobility minus idle.
        idle_basis: (nv, idle) orthonormal basis of the idle motions.
        constraint_sv: singular values of the loop Jacobian.
    """

    constraint_rank: int
    mobility: int
    idle: int | None
    dof: int | None
    idle_basis: np.ndarray | None = None
    constraint_sv: np.ndarray = field(default_factory=lambda: np.zeros(0))


@dataclass
class Actuation:
    """The actuation matrix at one or N configurations, with its conditioning.

    Attributes:
        j: (m, n) or (N, m, n): w = j @ tau (NaN where ``singular`` is set).
        sigma_min: smallest singular value of j (or (N,)).
        sigma_task: smallest singular value of J_e G (or (N,)).
        singular: ``""`` where regular, else ``"task"`` (the end-effector loses a direction),
            ``"actuation"`` (the actuators lose control of one) or ``"constraint"`` (the loop
            Jacobian changes rank); an array of str for a batch.
    """

    j: np.ndarray
    sigma_min: np.ndarray | float
    sigma_task: np.ndarray | float
    singular: np.ndarray | str


def square_rows(a: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Rows of ``a`` (k, nv) forming a nonsingular square system, picked by a QR with column
    pivoting of ``a^T``; empty when ``a`` has rank below nv (idle motions, say).

    A planar mechanism's point loops give identically zero rows: this is how they go.
    """
    import scipy.linalg

    _, r, piv = scipy.linalg.qr(a.T, pivoting=True, mode="economic")
    d = np.abs(np.diag(r))
    rank = int(np.sum(d > tol * max(1.0, d[0]))) if d.size else 0
    return np.sort(piv[:rank]) if rank == a.shape[1] else np.zeros(0, int)


def _null_space(a: np.ndarray, tol: float) -> tuple[np.ndarray, int, np.ndarray]:
    """Orthonormal basis of null(a), the rank, and the singular values (SVD, relative tol)."""
    n = a.shape[1]
    if a.shape[0] == 0:
        return np.eye(n), 0, np.zeros(0)
    _, s, vt = np.linalg.svd(a)
    scale = max(1.0, s[0]) if s.size else 1.0
    rank = int(np.sum(s > tol * scale))
    return vt[rank:].T.copy(), rank, s


class Mechanism:
    """A closed-chain mechanism: a spanning tree, loop closures, actuators and a task.

    Build it with :func:`load` (from a YAML file) or :meth:`from_spec`.

    Attributes:
        name: human-readable name.
        model: the ``pin.Model`` of the spanning tree (with declared frames).
        data: this mechanism's own ``pin.Data``.
        loops: the loop constraints.
        actuated: actuated joint names (order of tau and of j's columns).
        task: task coordinates (order of j's rows and of a pose), ``()`` without end-effector.
        end_effector: end-effector frame name, or ``None``.
        q0: the assembled seed configuration.
        limits: actuator name -> (lower, upper) bounds [N·m] or [N].
        spec: the description it was built from (``None`` when built by hand).
    """

    #: relative tolerance on singular values for ranks (loop Jacobian, idle motions)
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
        end_effector: str | None = None,
        task: tuple[str, ...] | list[str] | None = None,
        seed: dict[str, Any] | np.ndarray | None = None,
        *,
        name: str = "",
        limits: dict[str, tuple[float, float]] | None = None,
        spec: MechanismSpec | None = None,
        overridden: bool = False,
    ):
        self.model = model
        self.data = model.createData()
        self.loops = list(loops)
        self.name = name or model.name
        self.spec = spec
        self.nc = sum(lp.size for lp in self.loops)
        self._where = str(spec.path) if spec is not None and spec.path else ""
        # end-effector and task given by the caller, not read from the file
        self._overridden = overridden

        # actuated joints: 1-DOF, not repeated
        self.actuated = tuple(actuated)
        self._act_jid = [self._joint(a, "actuated") for a in self.actuated]
        for a, jid in zip(self.actuated, self._act_jid):
            nv = model.joints[jid].nv
            if nv != 1:
                raise self._err(
                    "actuated",
                    f"joint '{a}' has {nv} degrees of freedom; a motor "
                    "drives a 1-DOF joint (revolute or prismatic)",
                )
        self._act_v = np.array([model.joints[j].idx_v for j in self._act_jid], dtype=int)

        self.end_effector = end_effector
        self.task: tuple[str, ...] = ()
        self.ee_fid: int | None = None
        if end_effector is not None:
            if not task:
                raise self._err("end_effector.task", "an end-effector needs task coordinates")
            try:
                self.task = parse_task(list(task))
            except ValueError as exc:
                raise InputError(exc.args[0]) from None
            where = f"{self._where}: end_effector.frame" if self._where else "end_effector"
            self.ee_fid = frame_id(model, end_effector, where)
        elif task:
            raise self._err("end_effector", "task coordinates given without an end-effector")
        self._task_rows = np.array([_TASK_ROW[t] for t in self.task], dtype=int)
        rot = [t for t in self.task if t.startswith("r")]
        self._rot_all = len(rot) == 3
        self._rot_idx = np.array(
            [k for k, t in enumerate(self.task) if t.startswith("r")], dtype=int
        )
        self._rpy_idx = np.array([_TASK_ROW[t] - 3 for t in rot], dtype=int)
        self._pos_idx = np.array(
            [k for k, t in enumerate(self.task) if not t.startswith("r")], dtype=int
        )
        self._pos_rows = np.array(
            [_TASK_ROW[t] for t in self.task if not t.startswith("r")], dtype=int
        )

        self.limits = dict(limits or {})
        for a in self.limits:
            if a not in self.actuated:
                raise NameNotFound("actuator", a, self.actuated, "limits")

        self._cache_q: np.ndarray | None = None
        self._unit_blocks = unit_blocks(model)  # quaternions, (cos, sin) pairs
        # URDF position limits of 1-DOF joints (lower >= upper, as some exporters write for
        # unlimited joints, means none)
        self._limited = [
            (model.names[jid], jm.idx_q, lo, hi)
            for jid in range(1, model.njoints)
            if (jm := model.joints[jid]).nq == 1 and jm.nv == 1
            for lo, hi in [(model.lowerPositionLimit[jm.idx_q], model.upperPositionLimit[jm.idx_q])]
            if lo < hi and (np.isfinite(lo) or np.isfinite(hi))
        ]
        self._batch = None  # pkmtorque.batch.BatchKinematics, built on first use
        self._rows_cache: np.ndarray | None = None
        self._check_floating_bodies()

        if isinstance(seed, np.ndarray):
            q_seed = np.array(seed, dtype=float)
            if q_seed.shape != (model.nq,):
                raise ShapeError(
                    f"seed: expected a configuration of {model.nq} values, got shape {q_seed.shape}"
                )
        else:
            q_seed = config_from_mapping(model, seed or {}, spec=spec)
        from .kinematics import assemble

        self.q0 = assemble(self, q_seed)
        self.analysis = self.analyse(self.q0)
        self._check_task()

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_spec(
        cls,
        spec: MechanismSpec,
        *,
        end_effector: str | None = None,
        task: list[str] | tuple[str, ...] | str | None = None,
    ) -> Mechanism:
        """Build the model and the mechanism from a validated description.

        Args:
            spec: the description.
            end_effector: override (or supply) the end-effector frame.
            task: override (or supply) the task coordinates.
        """
        if spec.model_format == "mjcf":
            model = build_mjcf_tree(spec.model_file)
        else:
            model = build_tree(spec.model_file, spec.model_format)
        add_frames(model, spec.frames, spec)
        loops = make_loops(model, spec)
        ee = spec.end_effector
        frame = end_effector or (ee.frame if ee else None)
        if task is not None:
            try:
                task = parse_task(task, "task")
            except ValueError as exc:
                raise InputError(exc.args[0]) from None
        if end_effector is not None and not isinstance(end_effector, str):
            raise InputError(f"end_effector: expected a frame name, got {end_effector!r}")
        tsk = tuple(task) if task else (ee.task if ee else None)
        if frame is not None and tsk is None:
            raise InputError(
                f"end-effector '{frame}' given without task coordinates "
                f"(from {' '.join(TASK_COORDINATES)})"
            )
        if tsk is not None and frame is None:
            raise InputError("task coordinates given without an end-effector frame")
        return cls(
            model,
            loops,
            spec.actuated,
            frame,
            tsk,
            spec.seed,
            name=spec.name,
            limits=spec.limits,
            spec=spec,
            overridden=end_effector is not None or task is not None,
        )

    def _err(self, key: str, message: str) -> InputError:
        if key.startswith("end_effector") and self._overridden:
            where = f"{self.name}: " if self.name else ""
            return InputError(f"{where}--end-effector/--task: {message}")
        if self.spec is not None and self.spec.path is not None:
            return self.spec.error(key, message)
        return InputError(f"{key}: {message}")

    def _joint(self, name: str, key: str) -> int:
        where = ""
        if self.spec is not None and self.spec.path is not None:
            k = list(self.spec.actuated).index(name) if name in self.spec.actuated else None
            where = (
                self.spec.error(f"{key}[{k}]" if k is not None else key, "").args[0].rstrip(": ")
            )
        if not self.model.existJointName(name):
            cut = [lp for lp in self.loops if name in (lp.name, *lp.frames)]
            if cut:
                lp = cut[0]
                raise InputError(
                    f"{where or key}: '{name}' is where loop '{lp.name}' cuts the tree "
                    f"({lp.frames[0]} = {lp.frames[1]}), not a joint of it: a motor needs a "
                    "joint of the spanning tree; cut the loop at a passive joint instead"
                )
        return joint_id(self.model, name, where or key)

    def _check_floating_bodies(self) -> None:
        """A floating or free joint must have a loop holding its subtree."""
        model = self.model
        loop_joints = set()
        for lp in self.loops:
            for fid in (lp.fid_a, lp.fid_b):
                jid = model.frames[fid].parentJoint
                while jid > 0:
                    loop_joints.add(jid)
                    jid = model.parents[jid]
        for jid in range(1, model.njoints):
            jm = model.joints[jid]
            if jm.nv == 6 and jid not in loop_joints:
                raise self._err(
                    "loops",
                    f"joint '{model.names[jid]}' is a floating joint but no "
                    "loop holds the body it carries: add a loop to one of "
                    "its links",
                )

    def _check_task(self) -> None:
        """Every task coordinate must be movable, and their number must equal the DOF."""
        an = self.analysis
        if self.ee_fid is None:
            return
        g = self.null_space(self.q0)
        jeg = self.ee_jacobian(self.q0)[self._task_rows] @ g
        norms = np.linalg.norm(jeg, axis=1)
        scale = max(1.0, float(np.abs(jeg).max()) if jeg.size else 1.0)
        for t, nrm in zip(self.task, norms):
            if nrm < self.rank_tol * scale:
                movable = [
                    c
                    for c, row in zip(TASK_COORDINATES, self.ee_jacobian(self.q0) @ g)
                    if np.linalg.norm(row) > self.rank_tol * scale
                ]
                raise self._err(
                    "end_effector.task",
                    f"the mechanism cannot move task coordinate '{t}' at "
                    f"'{self.end_effector}' (it moves: {', '.join(movable)})",
                )
        if self.n_actuated < an.dof:
            raise self._err(
                "actuated",
                f"{self.n_actuated} actuators for {an.dof} degrees of freedom: the mechanism is "
                "under-actuated (j maps actuator efforts onto the task; it needs at least as "
                "many actuators as degrees of freedom)",
            )
        if len(self.task) != an.dof:
            raise self._err(
                "end_effector.task",
                f"{len(self.task)} task coordinates ({', '.join(self.task)}) but "
                f"the mechanism has {an.dof} degrees of freedom at "
                f"'{self.end_effector}' (mobility {an.mobility}, idle {an.idle})",
            )

    # ------------------------------------------------------------------ basic properties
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
        return tuple(self._act_jid)

    @property
    def actuator_dofs(self) -> np.ndarray:
        """Indices in the velocity vector v of the actuated joints (order of ``actuated``);
        a read-only array."""
        out = self._act_v.view()
        out.flags.writeable = False
        return out

    def require_end_effector(self) -> None:
        """Raise :class:`InputError` when the mechanism has no end-effector (no task)."""
        self._need_ee()

    @property
    def wrench_components(self) -> tuple[str, ...]:
        """The names of j's rows: ``fx fy fz mx my mz`` picked by the task."""
        return tuple(_WRENCH[_TASK_ROW[t]] for t in self.task)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Actuator bounds from ``limits`` as (lower, upper) arrays, +-inf where unset."""
        lo = np.full(self.n_actuated, -np.inf)
        hi = np.full(self.n_actuated, np.inf)
        for k, a in enumerate(self.actuated):
            if a in self.limits:
                lo[k], hi[k] = self.limits[a]
        return lo, hi

    def __repr__(self) -> str:
        return (
            f"Mechanism({self.name!r}: nq={self.nq}, nv={self.nv}, loops={len(self.loops)}, "
            f"mobility={self.mobility}, dof={self.dof}, actuated={list(self.actuated)}, "
            f"task={list(self.task)})"
        )

    # ------------------------------------------------------------------ per-q evaluation
    def check_q(self, q: Any) -> np.ndarray:
        """Validate configurations: shape (nq,) or (N, nq), finite, unit quaternions and unit
        (cos, sin) pairs (to 1e-6: Pinocchio assumes them normalised)."""
        q = as_float_array(q, "configuration")
        if q.shape[-1:] != (self.nq,) or q.ndim not in (1, 2):
            raise ShapeError(
                f"expected a configuration of {self.nq} values (or an (N, "
                f"{self.nq}) array), got shape {q.shape}"
            )
        if not np.all(np.isfinite(q)):
            raise ShapeError("configuration holds NaN or infinite values")
        for name, sl in self._unit_blocks:
            norm = np.linalg.norm(q[..., sl], axis=-1)
            bad = np.flatnonzero(np.abs(np.atleast_1d(norm) - 1.0) > 1e-6)
            if bad.size:
                k = int(bad[0])
                what = "quaternion" if sl.stop - sl.start == 4 else "(cos, sin) pair"
                at = f" at sample {k}" if q.ndim == 2 else ""
                raise ShapeError(
                    f"the {what} of joint '{name}' has norm {np.atleast_1d(norm)[k]:.6g}{at}, not 1"
                )
        return q

    def check_joint_limits(self, q: np.ndarray, what: str = "pose") -> None:
        """Raise KinematicsError where a configuration (or (N, nq) batch) leaves the URDF
        position limits of a joint, naming the joint, the value and the limits."""
        qs = np.atleast_2d(q)
        for name, iq, lo, hi in self._limited:
            out = np.flatnonzero((qs[:, iq] < lo - 1e-9) | (qs[:, iq] > hi + 1e-9))
            if out.size:
                k = int(out[0])
                at = f" at sample {k}" if np.ndim(q) == 2 else ""
                gap = max(lo - qs[k, iq], qs[k, iq] - hi)
                raise KinematicsError(
                    f"{self.name}: the {what}{at} needs joint '{name}' = {qs[k, iq]:.6g}, "
                    f"beyond its limits [{lo:.6g}, {hi:.6g}] (URDF)",
                    residual=float(gap),
                )

    def update(self, q: np.ndarray) -> None:
        """Run forward kinematics and joint Jacobians at q (cached: a no-op for the same q)."""
        if self._cache_q is not None and np.array_equal(q, self._cache_q):
            return
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        self._cache_q = np.array(q, dtype=float)

    def loop_residual(self, q: np.ndarray) -> np.ndarray:
        """Stacked loop closure errors, shape (nc,) [m, rad]."""
        self.update(q)
        if not self.loops:
            return np.zeros(0)
        return np.concatenate([lp.residual(self.data) for lp in self.loops])

    def loop_residuals(self, q: np.ndarray) -> dict[str, float]:
        """Loop name -> norm of its closure error."""
        self.update(q)
        return {lp.name: float(np.linalg.norm(lp.residual(self.data))) for lp in self.loops}

    def loop_jacobian(self, q: np.ndarray) -> np.ndarray:
        """d(loop residual)/dt = J_c v, shape (nc, nv)."""
        self.update(q)
        if not self.loops:
            return np.zeros((0, self.nv))
        return np.vstack([lp.jacobian(self.model, self.data) for lp in self.loops])

    def frame_placement(self, q: np.ndarray, frame: str | int) -> pin.SE3:
        """World placement of a frame at q."""
        self.update(q)
        fid = frame if isinstance(frame, int) else frame_id(self.model, frame)
        return pin.SE3(self.data.oMf[fid])

    def ee_jacobian(self, q: np.ndarray) -> np.ndarray:
        """End-effector Jacobian (6, nv): twist at its origin, world-aligned axes."""
        self._need_ee()
        self.update(q)
        # (eigenpy hands a one-column matrix back as a vector: nv = 1 needs the reshape)
        return pin.getFrameJacobian(self.model, self.data, self.ee_fid, _LWA).reshape(6, self.nv)

    def _need_ee(self) -> None:
        if self.ee_fid is None:
            raise InputError(
                f"{self.name}: no end-effector: give one (end_effector in the file, "
                "--end-effector FRAME --task ... on the command line)"
            )

    def pose(self, q: np.ndarray) -> np.ndarray:
        """Task coordinates at q: positions [m] and URDF roll-pitch-yaw angles [rad]."""
        self._need_ee()
        self.update(q)
        m = self.data.oMf[self.ee_fid]
        full = np.concatenate([m.translation, pin.rpy.matrixToRpy(m.rotation)])
        return full[self._task_rows]

    def task_error(self, q: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Residual of the task at q against a target pose, and its Jacobian (m, nv).

        Positions: ``p - p_target``. Rotations: all three -> ``log3(R_target^T R)``; a subset
        -> the roll-pitch-yaw differences wrapped to (-pi, pi], with the Jacobian
        ``E(rpy)^-1 J_ang`` (rates of roll-pitch-yaw from the world angular velocity).
        """
        self._need_ee()
        self.update(q)
        m = self.data.oMf[self.ee_fid]
        jac6 = self.ee_jacobian(q)
        err = np.empty(len(self.task))
        jac = np.empty((len(self.task), self.nv))
        if self._pos_idx.size:
            err[self._pos_idx] = m.translation[self._pos_rows] - target[self._pos_idx]
            jac[self._pos_idx] = jac6[self._pos_rows]
        if self._rot_idx.size:
            if self._rot_all:
                # order of rx ry rz in the task may differ from 0 1 2
                rpy_t = np.zeros(3)
                rpy_t[self._rpy_idx] = target[self._rot_idx]
                r_err = pin.rpy.rpyToMatrix(rpy_t).T @ m.rotation
                e = pin.log3(r_err)
                je = pin.Jlog3(r_err) @ m.rotation.T @ jac6[3:]
                err[self._rot_idx] = e[self._rpy_idx]
                jac[self._rot_idx] = je[self._rpy_idx]
            else:
                rpy = pin.rpy.matrixToRpy(m.rotation)
                d = rpy[self._rpy_idx] - target[self._rot_idx]
                err[self._rot_idx] = (d + np.pi) % (2 * np.pi) - np.pi
                einv = pin.rpy.computeRpyJacobianInverse(rpy, pin.ReferenceFrame.WORLD)
                jac[self._rot_idx] = (einv @ jac6[3:])[self._rpy_idx]
        return err, jac

    def actuator_values(self, q: np.ndarray) -> np.ndarray:
        """Actuated joint values at q [rad or m]."""
        return np.array([joint_value(self.model, jid, q) for jid in self._act_jid])

    def q_mapping(self, q: np.ndarray) -> dict[str, float | list[float]]:
        """Joint name -> value (a list for multi-DOF joints)."""
        return config_to_mapping(self.model, q)

    def q_from_mapping(self, values: dict[str, Any], base: np.ndarray | None = None):
        """A configuration from joint name -> value, others from ``base`` (default q0)."""
        return config_from_mapping(self.model, values, self.q0 if base is None else base)

    # ------------------------------------------------------------------ mobility
    def null_space(self, q: np.ndarray) -> np.ndarray:
        """Orthonormal basis G (nv, mobility) of the loop-closing velocities at q."""
        g, _, _ = _null_space(self.loop_jacobian(q), self.rank_tol)
        return g

    def analyse(self, q: np.ndarray) -> Analysis:
        """Mobility, idle motions and DOF at q (rank-revealing SVDs)."""
        q = self.check_q(q)
        g, rank, s = _null_space(self.loop_jacobian(q), self.rank_tol)
        mobility = g.shape[1]
        if self.ee_fid is None:
            return Analysis(rank, mobility, None, None, None, s)
        # idle: moves no task coordinate and no actuator (a point end-effector's frame may
        # spin with its link: for the statics of the task that spin is idle too)
        moving = np.vstack([self.ee_jacobian(q)[self._task_rows] @ g, g[self._act_v]])
        n_idle, _, _ = _null_space(moving, self.rank_tol)
        idle = n_idle.shape[1]
        return Analysis(rank, mobility, idle, mobility - idle, g @ n_idle, s)

    def idle_motions(self, q: np.ndarray | None = None) -> np.ndarray:
        """(nv, idle) basis of motions that move no task coordinate and no actuator."""
        an = self.analysis if q is None else self.analyse(q)
        if an.idle_basis is None:
            self._need_ee()
        return an.idle_basis

    # ------------------------------------------------------------------ actuation
    def jacobians(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Loop Jacobian J_c (nc, nv) and task rows J_e (m, nv) of the end-effector Jacobian."""
        jc = self.loop_jacobian(q)
        je = self.ee_jacobian(q)[self._task_rows]
        return jc, je

    def actuation(self, q: np.ndarray) -> Actuation:
        """The actuation matrix with its singular values and singularity flags.

        Args:
            q: one configuration (nq,) or a batch (N, nq).

        Returns:
            :class:`Actuation`; where a configuration is singular its ``j`` is NaN and its
            ``singular`` flag says which kind.
        """
        self._need_ee()
        qa = as_float_array(q, "configuration")
        if qa.ndim == 2:
            qa = self.check_q(qa)
            fast = self._batched_jacobians(qa)
            if fast is not None:
                return self.actuation_from_jacobians(*fast)
            jc = np.empty((len(qa), self.nc, self.nv))
            je = np.empty((len(qa), len(self.task), self.nv))
            for k, qk in enumerate(qa):
                jc[k], je[k] = self.jacobians(qk)
            return self.actuation_from_jacobians(jc, je)
        qa = self.check_q(qa)
        jc, je = self.jacobians(qa)
        act = self.actuation_from_jacobians(jc[None], je[None])
        return Actuation(
            act.j[0], float(act.sigma_min[0]), float(act.sigma_task[0]), str(act.singular[0])
        )

    def _square_rows(self) -> np.ndarray:
        """Rows of [J_c; J_e] at q0 that form a square nonsingular system (empty if none).

        A planar mechanism's point loops give identically zero rows; a QR with column
        pivoting on the transpose picks independent ones. Empty when there are idle
        motions (the system is then not square) or a task row would be dropped.
        """
        if self._rows_cache is None:
            jc, je = self.jacobians(self.q0)
            rows = square_rows(np.vstack([jc, je]))
            ok = rows.size and np.sum(rows >= self.nc) == len(self.task)
            self._rows_cache = rows if ok else np.zeros(0, int)
        return self._rows_cache

    def _batched_jacobians(self, qs: np.ndarray):
        """J_c and J_e for many configurations by :mod:`pkmtorque.batch`, cross-checked
        against Pinocchio at a few of them; ``None`` where that route does not apply."""
        if len(qs) < 16:
            return None
        if self._batch is None:
            from .batch import BatchKinematics

            self._batch = BatchKinematics(self)
        if not self._batch.supported:
            return None
        jc, je = self._batch.jacobians(qs)
        for k in np.unique(np.linspace(0, len(qs) - 1, 5).astype(int)):
            jc_p, je_p = self.jacobians(qs[k])
            scale = max(1.0, float(np.abs(je_p).max()))
            if (
                np.abs(jc_p - jc[k]).max(initial=0) > 1e-9 * scale
                or np.abs(je_p - je[k]).max() > 1e-9 * scale
            ):
                return None
        return jc, je

    def actuation_from_jacobians(
        self, jc: np.ndarray, je: np.ndarray, route: str = "auto"
    ) -> Actuation:
        """j from stacked loop and task Jacobians (N, nc, nv), (N, m, nv), vectorised over N.

        Args:
            jc: loop Jacobians.
            je: task rows of the end-effector Jacobians (twists).
            route: ``"svd"`` (null space of J_c by SVD, pseudo-inverse of J_e G: general, tells
                constraint singularities apart), ``"square"`` (one batched solve of the square
                system [J_c rows; J_e]: no idle motions only, several times faster) or
                ``"auto"`` (square where it applies).
        """
        if route not in ("auto", "svd", "square"):
            raise InputError(f"route: unknown '{route}' (valid: auto, svd, square)")
        if (
            route != "svd"
            and self.ee_fid is not None
            and self.idle == 0
            and self._square_rows().size
        ):
            return self._actuation_square(jc, je)
        if route == "square":
            raise InputError(
                "route 'square' needs a square system: this mechanism has idle "
                "motions or dependent task rows"
            )
        n_samples = jc.shape[0]
        rank = self.analysis.constraint_rank
        flags = np.full(n_samples, "", dtype=object)
        if self.nc:
            _, s, vt = np.linalg.svd(jc)
            g = np.swapaxes(vt[:, rank:, :], 1, 2)
            scale = np.maximum(1.0, s[:, 0])
            lost = s[:, rank - 1] <= self.rank_tol * scale if rank else np.zeros(n_samples, bool)
            gained = (
                s[:, rank] > self.rank_tol * scale
                if s.shape[1] > rank
                else np.zeros(n_samples, bool)
            )
            flags[lost | gained] = "constraint"
        else:
            g = np.broadcast_to(np.eye(self.nv), (n_samples, self.nv, self.nv))
        jeg = je @ g
        u, s2, vt2 = np.linalg.svd(jeg, full_matrices=False)
        m = je.shape[1]
        sigma_task = s2[:, m - 1] if s2.shape[1] >= m else np.zeros(n_samples)
        task_bad = sigma_task <= self.singular_tol * np.maximum(s2[:, 0], 1e-300)
        with np.errstate(divide="ignore", invalid="ignore"):
            pinv = np.swapaxes(vt2, 1, 2) @ (np.swapaxes(u, 1, 2) / s2[:, :, None])
        a = g[:, self._act_v, :] @ pinv
        j = np.swapaxes(a, 1, 2)
        sj = np.linalg.svd(np.where(np.isfinite(j), j, 0.0), compute_uv=False)
        sigma_min = sj[:, -1] if sj.shape[1] >= m else np.zeros(n_samples)
        act_bad = sigma_min <= self.singular_tol * np.maximum(sj[:, 0], 1e-300)
        flags[(flags == "") & task_bad] = "task"
        flags[(flags == "") & act_bad] = "actuation"
        j = np.array(j)
        j[flags != ""] = np.nan
        return Actuation(j, sigma_min, sigma_task, flags.astype(str))

    def _actuation_square(self, jc: np.ndarray, je: np.ndarray) -> Actuation:
        """j from the square system A = [J_c (independent rows); J_e], no null-space SVD.

        B = A^-1 [0; I] spans the loop-closing velocities with J_e B = I, so (no idle
        motions) j = (S B)^T, and the singular values of J_e G (G orthonormal) are those of
        (B^T B)^(-1/2): the same j, sigma_min and sigma_task as the SVD route. A rank change
        of J_c makes A singular and is flagged ``task``.
        """
        rows = self._square_rows()
        a = np.concatenate([jc, je], axis=1)[:, rows]
        n, nv, m = a.shape[0], self.nv, len(self.task)
        rhs = np.zeros((nv, m))
        task_rows = np.flatnonzero(rows >= self.nc)
        rhs[task_rows, rows[task_rows] - self.nc] = 1.0
        flags = np.full(n, "", dtype=object)
        with np.errstate(all="ignore"):
            try:
                b = np.linalg.solve(a, np.broadcast_to(rhs, (n, nv, m)))
                cond_ok = np.ones(n, bool)
            except np.linalg.LinAlgError:  # an exactly singular sample: set it aside
                cond_ok = np.abs(np.linalg.det(a)) > 0
                a = np.where(cond_ok[:, None, None], a, np.eye(nv))
                b = np.linalg.solve(a, np.broadcast_to(rhs, (n, nv, m)))
            j = np.swapaxes(b[:, self._act_v, :], 1, 2)
            lam_b = np.linalg.eigvalsh(np.swapaxes(b, 1, 2) @ b)
            sigma_task = np.where(cond_ok, 1.0 / np.sqrt(lam_b[:, -1]), 0.0)
            sigma_task_max = 1.0 / np.sqrt(np.maximum(lam_b[:, 0], 1e-300))
            # singular values of j itself (not of j j^T, whose eigenvalues lose half the
            # digits: a rank-deficient j must come out below singular_tol)
            sj = np.linalg.svd(np.where(np.isfinite(j), j, 0.0), compute_uv=False)
        sigma_min, sigma_max = sj[:, -1], sj[:, 0]
        flags[(sigma_task <= self.singular_tol * sigma_task_max) | ~cond_ok] = "task"
        flags[(flags == "") & (sigma_min <= self.singular_tol * sigma_max)] = "actuation"
        j = np.array(j)
        j[flags != ""] = np.nan
        return Actuation(j, sigma_min, sigma_task, flags.astype(str))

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
            index = k if np.ndim(act.singular) else None
            raise singularity_error(
                flags[k],
                np.atleast_1d(act.sigma_min)[k],
                np.atleast_1d(act.sigma_task)[k],
                index,
                self.name,
            )
        return act.j

    # ------------------------------------------------------------------ kinematics
    def ik(self, pose: Any, q0: np.ndarray | None = None) -> np.ndarray:
        """Full configuration for a task pose (see :func:`pkmtorque.kinematics.ik`)."""
        from .kinematics import ik

        return ik(self, pose, q0)

    def ik_path(self, poses: Any, q0: np.ndarray | None = None) -> np.ndarray:
        """(N, nq) configurations along (N, m) poses, by continuation (see
        :func:`pkmtorque.kinematics.ik_path`)."""
        from .kinematics import ik_path

        return ik_path(self, poses, q0)

    def fk(self, actuator_values: Any, q0: np.ndarray | None = None) -> np.ndarray:
        """Full configuration for actuator values (see :func:`pkmtorque.kinematics.fk`)."""
        from .kinematics import fk

        return fk(self, actuator_values, q0)

    def describe(self) -> dict[str, Any]:
        """A JSON-ready summary (the ``info`` command)."""
        return {
            "name": self.name,
            "file": str(self.spec.path) if self.spec is not None and self.spec.path else None,
            "nq": self.nq,
            "nv": self.nv,
            "constraint_rank": self.analysis.constraint_rank,
            "mobility": self.mobility,
            "idle": self.idle,
            "dof": self.dof,
            "actuated": list(self.actuated),
            "redundancy": self.redundancy,
            "end_effector": self.end_effector,
            "task": list(self.task),
            "wrench": list(self.wrench_components),
            "loops": [
                {"name": lp.name, "type": lp.type, "frames": list(lp.frames), "equations": lp.size}
                for lp in self.loops
            ],
            "limits": {a: list(b) for a, b in self.limits.items()},
        }


def singularity_error(
    kind: str, sigma_min: float, sigma_task: float, index: int | None = None, name: str = ""
) -> SingularityError:
    """A SingularityError with the standard wording for a flag from :class:`Actuation`."""
    at = (f" at sample {index}" if index is not None else "") + (f" of {name}" if name else "")
    if kind == "task":
        return SingularityError(
            f"singular configuration{at}: the end-effector loses a direction "
            f"(J_e G rank-deficient, sigma_min = {sigma_task:.3g})",
            "task",
            sigma_task,
            index,
        )
    if kind == "actuation":
        return SingularityError(
            f"singular configuration{at}: the actuators lose control of a "
            f"direction (j rank-deficient, sigma_min = {sigma_min:.3g})",
            "actuation",
            sigma_min,
            index,
        )
    return SingularityError(
        f"constraint singularity{at}: the loop Jacobian changes rank", "constraint", 0.0, index
    )


def load(
    path: str | Path,
    *,
    end_effector: str | None = None,
    task: list[str] | tuple[str, ...] | str | None = None,
) -> Mechanism:
    """Load a mechanism: a pkmtorque YAML, a Gepetto ``robot.yaml``, an MJCF file, or the name
    of a bundled mechanism (``2rrr``, ``3rrr``, ...).

    Args:
        path: the file (or bundled name).
        end_effector: end-effector frame, where the file names none (or to override it).
        task: task coordinates for that end-effector.

    Raises:
        MechanismFileError, NameNotFound, AssemblyError: with one-line messages.
    """
    spec = read_any(resolve_path(path))
    return Mechanism.from_spec(spec, end_effector=end_effector, task=task)
