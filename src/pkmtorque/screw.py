"""Screw-theory actuation matrices, computed without Pinocchio's loop machinery, and the check.

Two independent routes to ``j`` (w = j @ tau), to cross-check the numerical one of
:meth:`Mechanism.actuation_matrix`:

- :func:`choi_2rrr_jacobian`: the paper's closed form for the 2-RRR (Table I, Eq. 8).
- :func:`reciprocal_jacobian`: for any mechanism whose legs are serial chains from the base to
  the end-effector body. The actuation wrench of actuated joint i in leg L is the wrench
  reciprocal to every other joint of L (including the freedoms of the loop joint that closes
  L on the end-effector: three rotations for a ``point`` loop, one for a ``revolute`` loop),
  scaled so that its virtual power with joint i's unit twist is 1. Joint twists are built from
  joint placements and motion subspaces only (``data.oMi``, ``data.joints[i].S``).

:func:`check` compares any of these (or a user's own function of q) with the numerical j at
sampled poses and reports the worst relative error.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .errors import InputError, KinematicsError, SingularityError
from .spec.schema import TASK_COORDINATES

if TYPE_CHECKING:
    from .mechanism import Mechanism

__all__ = [
    "choi_2rrr_jacobian",
    "choi_2rrr_from_q",
    "Leg",
    "legs",
    "reciprocal_jacobian",
    "CheckResult",
    "check",
    "sample_poses",
]


# ---------------------------------------------------------------------- the paper's 2-RRR
def choi_2rrr_jacobian(
    theta: np.ndarray, l1=0.2, l2=0.2, l3=0.075, l4=0.2, l5=0.2, l6=0.075
) -> np.ndarray:
    """The 2-RRR actuation matrix of Choi, Seo & Lee, Eq. (8) with Table I.

    Args:
        theta: (theta1, theta2, theta3, theta4, theta5, theta6) [rad]: theta1 = A and
            theta4 = B absolute from the x axis, theta2 = E, theta3 = C, theta5 = F relative,
            theta6 the angle at D from link F-D to the bar (pointing from D to C).
        l1..l6: link lengths [m]: A-E, E-C, C-P, B-F, F-D, D-P.

    Returns:
        (3, 4) j for tau = (A, E, B, F) and the wrench (fx, fy, mz) at P.

    Notes:
        Table I gives alpha_2 and alpha_4 by an arctan, which fixes them only up to pi; with
        the tabulated signs of p_2 and p_5 the force of $2 acts along C->A and that of $5
        along D->B, which is what is used here. The tabulated p_2^e = l3 sin(phi3 - alpha_1)
        and p_5^e = l6 sin(phi6 - alpha_2) are read as l3 sin(phi3 - alpha_2) and
        l6 sin(phi6 - alpha_4): the moment arms about P of the lines A-C and B-D (with
        alpha_1 they would equal p_1^e and p_4^e, which the numerical j contradicts).
    """
    t1, t2, t3, t4, t5, t6 = (float(v) for v in theta)
    s1, c1, s12, c12 = np.sin(t1), np.cos(t1), np.sin(t1 + t2), np.cos(t1 + t2)
    s4, c4, s45, c45 = np.sin(t4), np.cos(t4), np.sin(t4 + t5), np.cos(t4 + t5)
    a1 = t1 + t2
    a2 = np.arctan2(-(l1 * s1 + l2 * s12), -(l1 * c1 + l2 * c12))
    a3 = t4 + t5
    a4 = np.arctan2(-(l4 * s4 + l5 * s45), -(l4 * c4 + l5 * c45))
    phi3 = t1 + t2 + t3
    phi6 = t4 + t5 + t6
    llc = np.sqrt(l1**2 + l2**2 + 2 * l1 * l2 * np.cos(t2))
    lrc = np.sqrt(l4**2 + l5**2 + 2 * l4 * l5 * np.cos(t5))
    p = np.array(
        [l1 * np.sin(t2), l1 * l2 * np.sin(t2) / llc, l4 * np.sin(t5), l4 * l5 * np.sin(t5) / lrc]
    )
    pe = np.array(
        [l3 * np.sin(t3), l3 * np.sin(phi3 - a2), l6 * np.sin(t6), l6 * np.sin(phi6 - a4)]
    )
    alpha = np.array([a1, a2, a3, a4])
    if np.any(np.abs(p) < 1e-12):
        raise SingularityError(
            "2-RRR: a moment arm p_i vanishes (Fig. 2 singularity)", "task", float(np.abs(p).min())
        )
    return np.vstack([np.cos(alpha) / p, np.sin(alpha) / p, pe / p])


def choi_2rrr_from_q(mech: Mechanism, q: np.ndarray) -> np.ndarray:
    """:func:`choi_2rrr_jacobian` at a configuration of the bundled 2-RRR (joints A E C B F)."""
    vals = mech.q_mapping(q)
    if (
        not {"A", "E", "C", "B", "F"} <= set(vals)
        or mech.actuated != ("A", "E", "B", "F")
        or mech.task != ("x", "y", "rz")
    ):
        raise InputError(
            f"reference choi2rrr: the paper's Table I is for the 2-RRR (joints A E C B F, "
            f"actuated A E B F, task x y rz), not {mech.name}; use the reciprocal reference"
        )
    t1, t2, t3, t4, t5 = (float(vals[n]) for n in ("A", "E", "C", "B", "F"))
    phi6 = t1 + t2 + t3 + np.pi  # the bar, seen from D towards C
    return choi_2rrr_jacobian((t1, t2, t3, t4, t5, phi6 - t4 - t5))


# ---------------------------------------------------------------------- reciprocal screws
@dataclass
class Leg:
    """A serial chain from the base to the end-effector body.

    Attributes:
        joints: joint ids from the base outwards.
        loop: the loop closing it on the end-effector body (``None`` for the chain that
            carries the end-effector frame itself).
        tip_frame: frame id at the closure (the loop's frame on the leg side).
    """

    joints: list[int]
    loop: object | None = None
    tip_frame: int | None = None


def legs(mech: Mechanism) -> list[Leg]:
    """Split the mechanism into legs from the base to the end-effector body.

    Raises:
        InputError: the mechanism is not of that kind (a loop not touching the end-effector
            body, legs sharing joints, an actuator outside every leg).
    """
    model = mech.model
    mech.require_end_effector()
    if len(mech.end_effectors) > 1:
        raise InputError(
            f"the screw-theory construction takes one end-effector, not "
            f"{len(mech.end_effectors)} ({', '.join(mech.end_effectors)})",
            key="end_effector",
            location=mech.name,
        )
    ee_joint = model.frames[mech.ee_fid].parentJoint
    out = [Leg([j for j in model.supports[ee_joint] if j > 0])]
    for lp in mech.loops:
        ja = model.frames[lp.fid_a].parentJoint
        jb = model.frames[lp.fid_b].parentJoint
        if ja == ee_joint:
            tip, other = lp.fid_b, jb
        elif jb == ee_joint:
            tip, other = lp.fid_a, ja
        else:
            raise InputError(
                f"screw check: loop '{lp.name}' joins '{lp.frames[0]}' and "
                f"'{lp.frames[1]}', neither on the end-effector body: the legs are "
                "not serial chains from the base to the end-effector"
            )
        out.append(Leg([j for j in model.supports[other] if j > 0], lp, tip))
    seen: dict[int, int] = {}
    for k, leg in enumerate(out):
        for j in leg.joints:
            if j in seen:
                raise InputError(
                    f"screw check: joint '{model.names[j]}' belongs to two legs: the "
                    "legs are not separate serial chains"
                )
            seen[j] = k
    for a, jid in zip(mech.actuated, mech.actuator_joints):
        if jid not in seen:
            raise InputError(f"screw check: actuated joint '{a}' is on no leg to the end-effector")
    return out


def _shift(twist_world: np.ndarray, point: np.ndarray) -> np.ndarray:
    """A twist (v at the world origin, w) as (v at ``point``, w), world axes."""
    v, w = twist_world[:3], twist_world[3:]
    return np.concatenate([v + np.cross(w, point), w])


def _joint_twists(model: pin.Model, data: pin.Data, jid: int, point: np.ndarray) -> np.ndarray:
    """(6, nv_j) unit twists of a joint, at ``point`` with world axes."""
    s = np.asarray(data.joints[jid].S).reshape(6, -1)
    world = data.oMi[jid].toActionMatrix() @ s
    return np.column_stack([_shift(world[:, k], point) for k in range(s.shape[1])])


def _loop_twists(mech: Mechanism, leg: Leg, point: np.ndarray) -> np.ndarray:
    """Unit twists of the freedoms of the loop joint closing a leg (at ``point``)."""
    if leg.loop is None or leg.loop.type == "frame":
        return np.zeros((6, 0))
    m = mech.data.oMf[leg.tip_frame]
    c = m.translation
    axes = np.eye(3) if leg.loop.type == "point" else m.rotation[:, 2:3]
    return np.column_stack([np.concatenate([np.cross(ax, point - c), ax]) for ax in axes.T])


def reciprocal_jacobian(mech: Mechanism, q: np.ndarray) -> np.ndarray:
    """j from reciprocal screws of the legs, in the task rows (see the module docstring).

    Raises:
        InputError: the legs are not serial chains to the end-effector, or a leg has too few
            joints to fix its actuation wrench.
        SingularityError: an actuation wrench does no work on its own joint.
    """
    q = mech.check_q(q)
    model = mech.model
    mech.update(q)
    data = mech.data
    o = data.oMf[mech.ee_fid].translation
    legs_ = legs(mech)  # (one end-effector: its task coordinates are plain names)
    rows = np.array([TASK_COORDINATES.index(t) for t in mech.task])
    m = len(rows)
    j = np.zeros((m, mech.n_actuated))
    for leg in legs_:
        cols, owner = [], []
        for jid in leg.joints:
            t = _joint_twists(model, data, jid, o)
            cols.append(t)
            owner += [jid] * t.shape[1]
        loop_t = _loop_twists(mech, leg, o)
        cols.append(loop_t)
        owner += [-1] * loop_t.shape[1]
        twists = np.hstack(cols)[rows]  # (m, k) in the task space
        owner_arr = np.array(owner)
        for a_idx, (aname, ajid) in enumerate(zip(mech.actuated, mech.actuator_joints)):
            if ajid not in leg.joints:
                continue
            k_self = int(np.flatnonzero(owner_arr == ajid)[0])
            others = np.delete(twists, k_self, axis=1)
            _, s, vt = np.linalg.svd(others.T) if others.size else (None, np.zeros(0), np.eye(m))
            scale = max(1.0, s[0]) if s.size else 1.0
            rank = int(np.sum(s > 1e-10 * scale))
            if m - rank != 1:
                if m - rank > 1:
                    raise InputError(
                        f"screw check: the other joints of '{aname}'s leg span "
                        f"only {rank} of {m} task directions, so its actuation "
                        "wrench is not determined"
                    )
                raise SingularityError(
                    f"screw check: the other joints of '{aname}'s leg span "
                    "the whole task space (leg singularity)",
                    "actuation",
                    float(s[-1]),
                )
            w = vt[-1]
            power = float(w @ twists[:, k_self])
            if abs(power) < 1e-12 * np.linalg.norm(twists[:, k_self]):
                raise SingularityError(
                    f"screw check: the actuation wrench of '{aname}' does no work on its own joint",
                    "actuation",
                    abs(power),
                )
            j[:, a_idx] = w / power
    return j


# ---------------------------------------------------------------------- the check
@dataclass
class CheckResult:
    """Outcome of :func:`check`.

    Attributes:
        max_rel_error: worst ``|j_ref - j| / |j|`` (Frobenius) over the poses.
        errors: (N,) relative error per pose.
        poses: (N, m) poses checked.
        reference: name of the reference.
        skipped: poses skipped as singular or unreachable.
        requested: the number of poses asked for (``samples``, or the poses given).
        reasons: why poses were not checked: ``"unreachable"`` / ``"singular"`` (poses given
            or sampled that IK or j refused) and ``"not sampled"`` (random moves from the seed
            that found no regular pose, when fewer poses than ``samples`` could be sampled)
            -> how many; the first message of each kind is in :attr:`examples`.
        examples: reason -> the first error message of that kind.
    """

    max_rel_error: float
    errors: np.ndarray
    poses: np.ndarray
    reference: str
    skipped: int = 0
    requested: int = 0
    reasons: dict[str, int] = field(default_factory=dict)
    examples: dict[str, str] = field(default_factory=dict)

    @property
    def checked(self) -> int:
        """The number of poses compared."""
        return len(self.errors)

    def why_skipped(self) -> str:
        """One phrase on the poses not checked (empty when every pose was checked)."""
        if not self.reasons:
            return ""
        parts = [f"{n} {why}" for why, n in self.reasons.items()]
        first = next(iter(self.examples.values()), "")
        return ", ".join(parts) + (f" (first: {first})" if first else "")


def _reason(exc: Exception) -> str:
    return "singular" if isinstance(exc, SingularityError) else "unreachable"


def sample_poses(
    mech: Mechanism, samples: int, radius: float | None = None, seed: int = 0
) -> np.ndarray:
    """Random reachable poses near the seed: configurations reached by random actuator
    motions of up to ``radius`` rad (default 0.15) from q0, kept where regular (fewer than
    ``samples`` when too few random moves reach a regular pose)."""
    return _sample_poses(mech, samples, radius, seed)[0]


def _sample_poses(
    mech: Mechanism, samples: int, radius: float | None, seed: int
) -> tuple[np.ndarray, dict[str, str]]:
    """The poses, and the first failure of each kind (``unreachable``/``singular``)."""
    rng = np.random.default_rng(seed)
    radius = 0.15 if radius is None else radius
    poses = [mech.pose(mech.q0)]
    failures: dict[str, str] = {}
    attempts = 0
    while len(poses) < samples and attempts < 20 * samples:
        attempts += 1
        g = mech.null_space(mech.q0)
        dz = rng.uniform(-1, 1, g.shape[1])
        dq = g @ dz
        dq *= radius / max(np.abs(dq).max(), 1e-12)
        q = pin.integrate(mech.model, mech.q0, dq)
        try:
            from .kinematics import assemble

            q = assemble(mech, q)
            mech.actuation_matrix(q)
        except (KinematicsError, SingularityError) as exc:
            failures.setdefault(_reason(exc), str(exc))
            continue
        poses.append(mech.pose(q))
    return np.array(poses[:samples]), failures


def check(
    mech: Mechanism,
    reference: Callable[[np.ndarray], np.ndarray] | str = "reciprocal",
    samples: int = 20,
    poses: np.ndarray | None = None,
    seed: int = 0,
) -> CheckResult:
    """Compare a reference j (a function of q, or ``"reciprocal"`` / ``"choi2rrr"``) with the
    numerical :meth:`Mechanism.actuation_matrix` at sampled poses.

    Args:
        mech: the mechanism.
        reference: a callable ``q -> j`` (the user's own analytic Jacobian, shape
            (dof, n_actuated), rows in task order, columns in actuated order), or a name.
        samples: number of poses when ``poses`` is not given.
        poses: (N, m) poses to check at.
        seed: random seed for sampling.

    Returns:
        The :class:`CheckResult`; its ``reasons`` say why poses were not checked.

    Raises:
        NameNotFound: an unknown reference name (key ``reference``); InputError: ``samples``
            below 1 (key ``samples``), a reference of the wrong shape; KinematicsError: no
            pose could be checked (the message says why).
    """
    if isinstance(reference, str):
        name = reference
        refs = {
            "reciprocal": lambda q: reciprocal_jacobian(mech, q),
            "choi2rrr": lambda q: choi_2rrr_from_q(mech, q),
        }
        if name not in refs:
            from .errors import NameNotFound

            raise NameNotFound("reference", name, list(refs), key="reference")
        fn = refs[name]
    else:
        name = getattr(reference, "__name__", "user function")
        fn = reference
    examples: dict[str, str] = {}
    reasons: dict[str, int] = {}
    if poses is None:
        if isinstance(samples, bool) or not isinstance(samples, (int, np.integer)):
            raise InputError(f"expected an integer, got {samples!r}", key="samples")
        if samples < 1:
            raise InputError(f"expected at least 1, got {samples}", key="samples", value=samples)
        requested = int(samples)
        poses, failures = _sample_poses(mech, requested, None, seed)
        if len(poses) < requested:
            reasons["not sampled"] = requested - len(poses)
            examples["not sampled"] = (
                "random actuator moves of up to 0.15 rad from the seed reached no regular pose"
                + (f": {next(iter(failures.values()))}" if failures else "")
            )
    else:
        poses = np.atleast_2d(np.asarray(poses, dtype=float))
        requested = len(poses)
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    errors, kept, skipped = [], [], 0
    q = mech.q0
    for pose in poses:
        try:
            q = mech.ik(pose, q)
            j = mech.actuation_matrix(q)
        except (KinematicsError, SingularityError) as exc:
            skipped += 1
            why = _reason(exc)
            reasons[why] = reasons.get(why, 0) + 1
            examples.setdefault(why, str(exc))
            continue
        jr = np.asarray(fn(q), dtype=float)
        if jr.shape != j.shape:
            raise InputError(
                f"reference j has shape {jr.shape}, expected {j.shape} "
                f"(rows {', '.join(mech.task)}; columns {', '.join(mech.actuated)})",
                key="reference",
            )
        errors.append(np.linalg.norm(jr - j) / max(np.linalg.norm(j), 1e-300))
        kept.append(pose)
    if not errors:
        why = "; ".join(f"{n} {r}: {examples[r]}" for r, n in reasons.items())
        raise KinematicsError(f"check: no pose could be evaluated ({why})")
    err = np.array(errors)
    return CheckResult(
        float(err.max()), err, np.array(kept), name, skipped, requested, reasons, examples
    )
