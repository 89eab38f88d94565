"""The skeleton of the links without visuals, as line segments in their joints' frames.

A link is drawn from where it really hangs: each child joint and each frame from its URDF
parent link's origin (pinocchio's frame tree: a link fixed to another one by a fixed joint
starts at that link, not at the moving joint's origin). Two kinds of bodies have no physical
origin: the fixed base (the world origin is only where the URDF put its coordinates) and a
body on a free-flyer (or planar, translation) joint. Three or more attachment points on such a
body are drawn as the outline through them (a base plate, a platform), never as an X from
the world origin; a free-flyer's own placement is no link at all.

Actuated prismatic joints are drawn as linear actuators: a housing on the parent side from
the joint's zero position along its axis, and a rod on the child side back from the moving
end, their lengths set on the strokes shown so that the leg looks whole along the path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = [
    "FREE_JOINTS",
    "Stroke",
    "skeleton_segments",
    "outline",
    "prismatic_strokes",
    "is_prismatic",
]

#: joints whose placement is no physical connection (their body has no physical origin)
FREE_JOINTS = ("JointModelFreeFlyer", "JointModelPlanar", "JointModelTranslation")

_BODY_LIKE = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.FIXED_JOINT)

Segment = tuple[np.ndarray, np.ndarray]


def _is_free(model: pin.Model, jid: int) -> bool:
    return jid == 0 or model.joints[jid].shortname() in FREE_JOINTS


def is_prismatic(model: pin.Model, jid: int) -> bool:
    """Whether joint jid is a prismatic joint (any axis)."""
    name = model.joints[jid].shortname()
    return name.startswith("JointModelP") and not name.startswith("JointModelPlanar")


def _parent_origin(model: pin.Model, frame: pin.Frame, jid: int) -> np.ndarray:
    """Where a frame's URDF parent sits in joint jid's frame (its origin if elsewhere)."""
    pf = model.frames[frame.parentFrame]
    if pf.parentJoint == jid and pf.name != frame.name:
        return np.asarray(pf.placement.translation, dtype=float)
    return np.zeros(3)


def outline(points: np.ndarray, tol: float) -> list[Segment]:
    """The closed outline through points, in angular order about their centre in their
    best-fit plane; consecutive segments along the line if they lie on one.

    Args:
        points: (N, 3) distinct points [m], N >= 2.
        tol: length below which a spread counts as none [m].
    """
    p = np.asarray(points, dtype=float)
    c = p.mean(axis=0)
    _, s, vt = np.linalg.svd(p - c, full_matrices=True)
    if len(p) < 3 or s.size < 2 or s[1] < tol:
        order = np.argsort((p - c) @ vt[0])
        return [(p[a], p[b]) for a, b in zip(order[:-1], order[1:], strict=True)]
    ang = np.arctan2((p - c) @ vt[1], (p - c) @ vt[0])
    order = np.argsort(ang)
    return [(p[order[i]], p[order[(i + 1) % len(p)]]) for i in range(len(p))]


def skeleton_segments(
    model: pin.Model, jid: int, size: float, outline_min: int = 3
) -> list[Segment]:
    """The segments drawn for joint jid's body, in its frame [m].

    Args:
        model: the mechanism's model.
        jid: the joint (0: the fixed base).
        size: the mechanism's size [m]: lengths below 1e-6 of it are none.
        outline_min: attachment points from which a body without a physical origin is
            drawn as their outline.
    """
    tol = 1e-6 * size
    segs: list[Segment] = []
    points: list[np.ndarray] = []
    for k in range(1, model.njoints):
        if model.parents[k] != jid or _is_free(model, k):
            continue
        end = np.asarray(model.jointPlacements[k].translation, dtype=float)
        start = np.zeros(3)
        if model.existFrame(model.names[k], pin.FrameType.JOINT):
            jf = model.frames[model.getFrameId(model.names[k], pin.FrameType.JOINT)]
            start = _parent_origin(model, jf, jid)
        segs.append((start, end))
        points.append(end)
    for f in model.frames:
        if f.parentJoint != jid or f.type not in _BODY_LIKE:
            continue
        end = np.asarray(f.placement.translation, dtype=float)
        segs.append((_parent_origin(model, f, jid), end))
        if np.linalg.norm(end) > tol:
            points.append(end)
    uniq: list[np.ndarray] = []
    for p in points:
        if all(np.linalg.norm(p - u) > tol for u in uniq):
            uniq.append(p)
    if _is_free(model, jid) and len(uniq) >= outline_min:
        segs = outline(np.array(uniq), 1e-3 * size)
    out: list[Segment] = []
    for a, b in segs:
        if np.linalg.norm(b - a) < tol:
            continue
        if any(
            (np.linalg.norm(a - c) < tol and np.linalg.norm(b - d) < tol)
            or (np.linalg.norm(a - d) < tol and np.linalg.norm(b - c) < tol)
            for c, d in out
        ):
            continue
        out.append((a, b))
    return out


@dataclass(frozen=True)
class Stroke:
    """How an actuated prismatic joint is drawn.

    Attributes:
        joint: the joint's index in the model.
        axis: (3,) unit axis in the joint's frame, oriented so that the strokes are mostly
            positive.
        housing: (start, end) along the axis from the joint's zero position, on the
            parent side [m].
        rod: length drawn back from the moving end, on the child side [m] (0: none).
    """

    joint: int
    axis: np.ndarray
    housing: tuple[float, float]
    rod: float

    @property
    def middle(self) -> float:
        """The middle of the housing along the axis [m] (where the actuator's marker sits)."""
        return 0.5 * (self.housing[0] + self.housing[1])


def prismatic_strokes(
    model: pin.Model, joints: list[int], configurations: np.ndarray, size: float
) -> dict[int, Stroke]:
    """The strokes of the prismatic joints among ``joints`` over the configurations.

    A joint that keeps one side of its zero (a leg from a universal joint to a spherical
    one) gets a housing of about half its shortest length and a rod of its shortest length;
    one that crosses zero gets a housing over its whole travel and no rod.

    Args:
        model: the mechanism's model.
        joints: candidate joints (the actuated ones).
        configurations: (N, nq) configurations drawn.
        size: the mechanism's size [m].

    Returns:
        Joint index -> :class:`Stroke`, for the prismatic joints that move off their zero.
    """
    cand = [k for k in joints if is_prismatic(model, k)]
    if not cand:
        return {}
    data = model.createData()
    disp = {k: [] for k in cand}
    for q in np.atleast_2d(configurations):
        pin.forwardKinematics(model, data, q)
        for k in cand:
            jp = model.jointPlacements[k]
            v = jp.rotation.T @ (data.liMi[k].translation - jp.translation)
            disp[k].append(np.asarray(v, dtype=float))
    out: dict[int, Stroke] = {}
    for k, vs in disp.items():
        v = np.array(vs)
        big = v[np.argmax(np.linalg.norm(v, axis=1))]
        if np.linalg.norm(big) < 1e-6 * size:
            continue
        axis = big / np.linalg.norm(big)
        d = v @ axis
        if np.median(d) < 0:
            axis, d = -axis, -d
        lo, hi = float(d.min()), float(d.max())
        if lo > 1e-3 * size:
            h = min(lo, max(0.5 * lo, hi - lo))
            out[k] = Stroke(k, axis, (0.0, h), lo)
        else:
            out[k] = Stroke(k, axis, (min(lo, 0.0), max(hi, 0.0)), 0.0)
    return out
