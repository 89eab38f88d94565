"""The spanning tree's quantities at N configurations: Jacobians, inverse dynamics, masses.

Everything the dynamics of the loops is built from, evaluated for a batch ``(N, nq)`` at once:

- :func:`tree_terms`: ``h = M a + b`` with the loops' *wrench rows* (a row basis of the loop
  Jacobian ``J_c`` in which the multipliers are the loops' forces and moments) and the task
  rows ``J_e`` of the end-effector Jacobian, (N, nc, nv) and (N, m, nv): Pinocchio's C++ per
  sample, the rows assembled for all samples at once;
- :func:`generalized_forces`: ``h = M(q) a + b(q, v)`` (N, nv) with gravity, by Pinocchio's
  recursive Newton-Euler algorithm (``pin.rnea``, one C++ call per sample);
- :func:`mass_matrices`: ``M(q)`` (N, nv, nv) by ``pin.crba`` (symmetrised);
- :func:`gravity_vector` and :data:`GRAVITY`: the world gravity a computation uses.

``b`` holds the Coriolis, centrifugal and gravity terms; a link without ``<inertial>`` in the
URDF weighs nothing. Pinocchio reads the gravity from ``model.gravity``: a call with another
gravity than the model's sets it for the duration of the call and restores it.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np
import pinocchio as pin

from ..actuation import square_rows
from ..errors import ShapeError, as_float_array, require_finite
from ..loops import FrameLoop, LoopConstraint, PointLoop

if TYPE_CHECKING:  # annotations only
    from ..mechanism import Mechanism

__all__ = [
    "GRAVITY",
    "GravityAttribute",
    "TreeTerms",
    "gravity_vector",
    "motion_array",
    "tree_terms",
    "wrench_rows",
    "square_rows_of",
    "generalized_forces",
    "mass_matrices",
]

#: the default world gravity [m/s²] (a mechanism file's ``gravity:`` replaces it)
GRAVITY = (0.0, 0.0, -9.81)
#: batches at least this long take the vectorised kinematics where it applies
BATCH_MIN = 16
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_I6 = np.eye(6)


def gravity_vector(value: Any, key: str = "gravity") -> np.ndarray:
    """A world gravity vector (3,) [m/s²], checked.

    Args:
        value: three finite numbers.
        key: the parameter's name, for the error.

    Raises:
        ShapeError: not three finite numbers (``key`` set).
    """
    g = as_float_array(value, key)
    if g.shape != (3,):
        raise ShapeError(f"expected three numbers [gx, gy, gz], got shape {g.shape}", key=key)
    if not np.all(np.isfinite(g)):
        raise ShapeError("NaN or infinite values", key=key, value=g.tolist())
    return np.array(g)


def motion_array(value: Any, n: int, nv: int, key: str) -> np.ndarray:
    """Velocities or accelerations (N, nv): ``None`` is zero; one (nv,) row is for a single
    configuration (N = 1).

    Raises:
        ShapeError: another shape, or NaN / infinite values (``key`` set).
    """
    if value is None:
        return np.zeros((n, nv))
    x = as_float_array(value, key)
    if x.shape == (nv,) and n == 1:
        x = x[None]
    if x.shape != (n, nv):
        want = f"({nv},)" if n == 1 else f"({n}, {nv})"
        raise ShapeError(
            f"expected shape {want}, one row per configuration, got {x.shape}", key=key
        )
    require_finite(x, key)
    return x


class GravityAttribute:
    """``Mechanism.gravity``: the world gravity of the dynamics (3,) [m/s²], the model's
    ``model.gravity``; set it to a vector (``None``: the default :data:`GRAVITY`)."""

    def __get__(self, obj: Any, objtype: Any = None) -> Any:
        if obj is None:
            return self
        return obj.model.gravity.linear.copy()

    def __set__(self, obj: Any, value: Any) -> None:
        g = gravity_vector(GRAVITY if value is None else value)
        obj.model.gravity = pin.Motion(g, np.zeros(3))


@contextlib.contextmanager
def _gravity(model: pin.Model, g: np.ndarray) -> Iterator[None]:
    """Pinocchio's ``model.gravity`` set to ``g`` inside the block (restored after)."""
    old = pin.Motion(model.gravity)
    same = np.array_equal(old.linear, g) and not old.angular.any()
    if not same:
        model.gravity = pin.Motion(np.asarray(g, dtype=float), np.zeros(3))
    try:
        yield
    finally:
        if not same:
            model.gravity = old


def generalized_forces(
    mech: Mechanism, qs: np.ndarray, vs: np.ndarray, accs: np.ndarray, gravity: np.ndarray
) -> np.ndarray:
    """``h = M a + b(q, v)`` (N, nv) [N·m or N] of the spanning tree under ``gravity``.

    Args:
        mech: the mechanism.
        qs: (N, nq) configurations; vs, accs: (N, nv) velocities and accelerations.
        gravity: (3,) world gravity [m/s²].
    """
    model = mech.model
    data = model.createData()
    if not len(qs):
        return np.empty((0, model.nv))
    rnea = pin.rnea
    with _gravity(model, gravity):
        return np.array([rnea(model, data, q, v, a) for q, v, a in zip(qs, vs, accs)])


def mass_matrices(mech: Mechanism, qs: np.ndarray) -> np.ndarray:
    """The joint-space mass matrices ``M(q)`` (N, nv, nv) [kg, kg·m², ...] (``pin.crba``)."""
    model = mech.model
    data = model.createData()
    out = np.empty((len(qs), model.nv, model.nv))
    for k in range(len(qs)):
        m = pin.crba(model, data, qs[k])
        out[k] = np.triu(m) + np.triu(m, 1).T  # crba fills the upper triangle
    return out


class TreeTerms(NamedTuple):
    """The spanning tree's terms at N configurations (see :func:`tree_terms`).

    Attributes:
        h: (N, nv) ``M a + b(q, v)`` under gravity, or ``None`` where not asked for.
        jc: (N, nc, nv) the loops' *wrench rows* (:func:`wrench_rows`): a row basis of the
            loop Jacobian (the same null space) in which the multipliers are the loops'
            forces and moments.
        je: (N, m, nv) the task rows of the end-effector Jacobian.
        origins: (N, L, 3) the world position of every loop's frame b [m], where asked for.
    """

    h: np.ndarray | None
    jc: np.ndarray
    je: np.ndarray
    origins: np.ndarray | None = None


def wrench_rows(lp: LoopConstraint, ra: np.ndarray, rb: np.ndarray) -> np.ndarray:
    """``W`` (size, 6) of a point or revolute loop: its rows are ``W (J_b - J_a)`` (frames'
    LOCAL_WORLD_ALIGNED Jacobians) and ``W^T lambda`` is the wrench (force, moment; world
    axes, about frame b's origin) on frame b's body.

    A point loop's rows are the relative velocity of the origins (``W = [I 0]``), a revolute
    loop's its own rows (which depend on the frames' rotations ``ra``, ``rb``). A frame loop's
    rows are the relative twist of its two bodies in WORLD coordinates, ``J_w,b - J_w,a``
    (the loop Jacobian's rows times an invertible matrix: the same constraint): its
    multipliers are the force and the moment about the world origin.
    """
    if isinstance(lp, PointLoop):
        return _I6[:3]
    return lp.jacobian(ra, rb, _I6)


def _support_columns(model: pin.Model, jid: int) -> np.ndarray:
    """The velocity columns of the joints from the root to joint ``jid``, sorted."""
    cols: list[int] = []
    while jid > 0:
        jm = model.joints[jid]
        cols += range(jm.idx_v, jm.idx_v + jm.nv)
        jid = model.parents[jid]
    return np.array(sorted(cols), dtype=int)


def _frame_rows(jw: np.ndarray, p: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """A frame's LOCAL_WORLD_ALIGNED Jacobian on its support columns, (N, 6, k), from the
    WORLD joint Jacobian jw (N, 6, nv) and its world position p (N, 3):
    ``[J_w,lin - p x J_w,ang; J_w,ang]``."""
    sub = jw[:, :, cols]
    v, w = sub[:, :3], sub[:, 3:]
    px, py, pz = (p[:, i, None] for i in range(3))
    lin = np.stack(
        [
            v[:, 0] - (py * w[:, 2] - pz * w[:, 1]),
            v[:, 1] - (pz * w[:, 0] - px * w[:, 2]),
            v[:, 2] - (px * w[:, 1] - py * w[:, 0]),
        ],
        axis=1,
    )
    return np.concatenate([lin, w], axis=1)


class _FrameInfo(NamedTuple):
    joint: int  # position of the parent joint in the list of read joints (-1: not read)
    offset: np.ndarray  # the frame's position in its joint's frame [m]
    rotation: np.ndarray  # and its rotation
    cols: np.ndarray  # the velocity columns of its support


def _frames(mech: Mechanism, origins: bool):
    """Per frame of a loop or the task, its :class:`_FrameInfo`; and the joints whose
    placement must be read: those carrying a task frame, a point or revolute loop's frames,
    and with ``origins`` the frames b of frame loops."""
    model = mech.model
    placed = set(mech.task_map.fids)
    for lp in mech.loops:
        if not isinstance(lp, FrameLoop):
            placed |= {lp.fid_a, lp.fid_b}
        elif origins:
            placed.add(lp.fid_b)
    joints = sorted({model.frames[f].parentJoint for f in placed})
    where = {j: i for i, j in enumerate(joints)}
    info = {}
    for f in {f for lp in mech.loops for f in (lp.fid_a, lp.fid_b)} | set(mech.task_map.fids):
        fr = model.frames[f]
        info[f] = _FrameInfo(
            where.get(fr.parentJoint, -1) if f in placed else -1,
            np.array(fr.placement.translation),
            np.array(fr.placement.rotation),
            _support_columns(model, fr.parentJoint),
        )
    return joints, info


def tree_terms(
    mech: Mechanism,
    qs: np.ndarray,
    vs: np.ndarray | None = None,
    accs: np.ndarray | None = None,
    gravity: np.ndarray | None = None,
    *,
    origins: bool = False,
) -> TreeTerms:
    """``h = M a + b`` (with velocities, accelerations and gravity given), the loops' wrench
    rows (:func:`wrench_rows`) and the task rows at N configurations.

    Per sample only Pinocchio's C++ runs, and its results are copied out whole: ``rnea``,
    ``computeJointJacobians`` (the WORLD joint Jacobian ``J_w``, all columns) and the
    placements of the joints that carry a frame whose position matters (task frames, point
    and revolute loops). A frame's LOCAL_WORLD_ALIGNED Jacobian is then
    ``[J_w,lin - [p]x J_w,ang; J_w,ang]`` on its support's columns, for all samples at once.

    Args:
        origins: also return the world positions of the loops' frames b (to move a frame
            loop's moment from the world origin to frame b's).
    """
    model = mech.model
    data = model.createData()
    n, nv = len(qs), model.nv
    joints, info = _frames(mech, origins)
    want_h = vs is not None
    h = np.empty((n, nv)) if want_h else None
    jc = np.zeros((n, mech.nc, nv))
    je = np.empty((n, len(mech.task), nv))
    orig = np.zeros((n, len(mech.loops), 3)) if origins else None
    chunk = 2048  # bounds the memory of the joint Jacobians and placements
    with _gravity(model, np.zeros(3) if gravity is None else gravity):
        for c0 in range(0, n, chunk):
            c1 = min(n, c0 + chunk)
            hs, jws, places = [], [], []  # (appending beats numpy item assignment)
            oMi = data.oMi
            for k in range(c0, c1):
                if want_h:
                    hs.append(pin.rnea(model, data, qs[k], vs[k], accs[k]))
                pin.computeJointJacobians(model, data, qs[k])
                jws.append(data.J.copy())  # (a view of Pinocchio's buffer)
                places.extend([oMi[j].homogeneous for j in joints])
            if want_h:
                h[c0:c1] = hs
            jw = np.array(jws).reshape(c1 - c0, 6, nv)
            place = np.array(places).reshape(c1 - c0, len(joints), 4, 4)

            def pose(f, place=place):  # a frame's world rotation and position
                fi = info[f]
                r_j = place[:, fi.joint, :3, :3]
                p = place[:, fi.joint, :3, 3] + np.einsum("nij,j->ni", r_j, fi.offset)
                return r_j @ fi.rotation, p

            poses = {f: pose(f) for f, fi in info.items() if fi.joint >= 0}
            out = jc[c0:c1]
            r0 = 0
            for k, lp in enumerate(mech.loops):
                fa, fb = info[lp.fid_a], info[lp.fid_b]
                rows = slice(r0, r0 + lp.size)
                r0 += lp.size
                if isinstance(lp, FrameLoop):  # the relative twist, WORLD coordinates
                    out[:, rows, fb.cols] += jw[:, :, fb.cols]
                    out[:, rows, fa.cols] -= jw[:, :, fa.cols]
                    if origins:
                        orig[c0:c1, k] = poses[lp.fid_b][1]
                    continue
                (ra, pa), (rb, pb) = poses[lp.fid_a], poses[lp.fid_b]
                jb, ja = _frame_rows(jw, pb, fb.cols), _frame_rows(jw, pa, fa.cols)
                if origins:
                    orig[c0:c1, k] = pb
                if isinstance(lp, PointLoop):
                    out[:, rows, fb.cols] += jb[:, :3]
                    out[:, rows, fa.cols] -= ja[:, :3]
                else:  # a revolute loop's own rows turn with its frames
                    d = np.zeros((c1 - c0, 6, nv))
                    d[:, :, fb.cols] += jb
                    d[:, :, fa.cols] -= ja
                    out[:, rows] = lp.jacobian(ra, rb, d)
            j6 = []
            for f in mech.task_map.fids:
                d = np.zeros((c1 - c0, 6, nv))
                d[:, :, info[f].cols] = _frame_rows(jw, poses[f][1], info[f].cols)
                j6.append(d)
            je[c0:c1] = mech.task_map.twist_rows(j6)
    return TreeTerms(h, jc, je, orig)


def square_rows_of(mech: Mechanism) -> np.ndarray:
    """Rows of ``[wrench rows; task rows]`` that form a square nonsingular system at the
    seed (empty with idle motions, or where a task row would be dropped): the rows of the
    fast solves along a path."""
    if mech.idle != 0:
        return np.zeros(0, int)
    t = tree_terms(mech, mech.q0[None])
    rows = square_rows(np.vstack([t.jc[0], t.je[0]]))
    return rows if np.sum(rows >= mech.nc) == len(mech.task) else np.zeros(0, int)
