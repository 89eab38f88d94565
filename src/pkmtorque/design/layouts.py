"""Actuation layouts: which K of the candidate joints to drive.

Every K-subset of the candidate joints is a layout; each is ranked by its min-max peak over
a path or a region: the smallest uniform rating its motors need to hold the load at every
sample (:mod:`.sizing`). The kinematics does not depend on which joints carry motors, so the
path (or the grid, :mod:`.traverse`) is solved once; with ``V = G (J_e G)^+`` (the joint
velocities that realise a unit task twist) the actuation matrix of a layout driving the
velocity indices ``a`` is ``j_a = V[a]^T``, all of V coming from one batched solve
(:meth:`Mechanism.actuation_solver` with every velocity index). A layout singular anywhere on
the path or region (``j_a`` rank-deficient: its motors lose control of a direction) is
flagged and ranked last.

Candidates must be 1-DOF joints of the spanning tree (revolute or prismatic) that no idle
motion moves (a motor there would drive a motion the task cannot resist).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import distribution
from ..actuation import singularity_error
from ..errors import InputError, NameNotFound
from ..kinematics import track
from .grid import make_grid
from .sizing import Sizing, check_methods, effort_unit, size_actuators
from .traverse import traverse
from .workspace import check_wrench

if TYPE_CHECKING:  # annotations only
    from ..mechanism import Mechanism

__all__ = ["Layout", "LayoutStudy", "layouts", "check_candidates", "MAX_LAYOUTS"]

#: the most layouts a study enumerates
MAX_LAYOUTS = 20_000


@dataclass
class Layout:
    """One choice of actuated joints, sized over the path or region.

    Attributes:
        actuated: the driven joints (order of the efforts).
        max_abs: the min-max peak over the samples (the smallest uniform rating) [N·m or N],
            ``None`` when singular.
        singular: j loses rank at some sample.
        singular_samples: how many samples are singular.
        sigma_min: the smallest singular value of j over the samples.
        sizing: the ratings per method (:class:`~.sizing.Sizing`), ``None`` when singular.
    """

    actuated: tuple[str, ...]
    max_abs: float | None
    singular: bool
    singular_samples: int
    sigma_min: float
    sizing: Sizing | None = None

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "actuated": list(self.actuated),
            "max_abs": self.max_abs,
            "singular": self.singular,
            "singular_samples": self.singular_samples,
            "sigma_min": self.sigma_min if math.isfinite(self.sigma_min) else None,
        }
        if self.sizing is not None:
            sz = self.sizing.to_dict()
            out["uniform_rating"] = sz["uniform_rating"]
            out["ratings"] = sz["methods"]
            out["skipped"] = sz["skipped"]
        return out


@dataclass
class LayoutStudy:
    """Every layout of K candidate joints, sorted by ``max_abs`` (singular ones last).

    Attributes:
        name: the mechanism's name.
        candidates: the candidate joints; ``count`` the K driven.
        task: the task coordinates; ``wrench_components`` the wrench's entries.
        wrench: (m,) the load [N, N·m].
        methods: the sizing methods.
        region: JSON-ready description of the path or grid.
        samples: the samples sized over (the regular reachable points of a grid).
        layouts: the :class:`Layout` s, best first.
        unit: the SI unit of the efforts.
    """

    name: str
    candidates: tuple[str, ...]
    count: int
    task: tuple[str, ...]
    wrench_components: tuple[str, ...]
    wrench: np.ndarray
    methods: tuple[str, ...]
    region: dict[str, Any]
    samples: int
    layouts: list[Layout] = field(default_factory=list)
    unit: str = "N·m"

    def best(self) -> Layout:
        """The layout with the smallest min-max peak."""
        return self.layouts[0]

    def check(self) -> list[str]:
        """Self-check: the order, and each sizing's own check. Returns the problems."""
        problems = []
        peaks = [lay.max_abs for lay in self.layouts]
        finite = [p for p in peaks if p is not None]
        if finite != sorted(finite) or peaks[: len(finite)] != finite:
            problems.append("layouts not sorted by max_abs with singular ones last")
        for lay in self.layouts:
            if lay.sizing is not None:
                problems += [f"{','.join(lay.actuated)}: {p}" for p in lay.sizing.check()]
        return problems

    def to_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "candidates": list(self.candidates),
            "count": self.count,
            "task": list(self.task),
            "wrench": self.wrench.tolist(),
            "wrench_components": list(self.wrench_components),
            "methods": list(self.methods),
            "region": self.region,
            "samples": self.samples,
            "unit": self.unit,
            "layouts": [lay.to_dict() for lay in self.layouts],
        }


def check_candidates(mech: Mechanism, candidates: Iterable[str] | str) -> tuple[str, ...]:
    """Candidate joints: 1-DOF joints of the tree that no idle motion moves, each once.

    Raises:
        NameNotFound: a name that is no joint (lists the 1-DOF joints).
        InputError: a multi-DOF joint, a joint an idle motion moves, a repeat (key
            ``candidates``, with the valid joints).
    """
    model = mech.model
    if isinstance(candidates, str):
        candidates = [c.strip() for c in candidates.split(",")]
    names = [str(c) for c in candidates]
    one_dof = [model.names[k] for k in range(1, model.njoints) if model.joints[k].nv == 1]
    idle = mech.idle_motions()
    scale = max(1.0, float(np.abs(idle).max(initial=0.0)))
    for k, name in enumerate(names):
        if not model.existJointName(name):
            raise NameNotFound("joint", name, one_dof, key="candidates")
        jm = model.joints[model.getJointId(name)]
        if jm.nv != 1:
            raise InputError(
                f"joint '{name}' has {jm.nv} degrees of freedom: a motor drives a 1-DOF "
                f"joint (valid: {', '.join(one_dof)})",
                key="candidates",
                value=name,
                valid=one_dof,
            )
        if idle.size and np.abs(idle[jm.idx_v]).max() > 1e-9 * scale:
            raise InputError(
                f"joint '{name}' moves an idle motion (one the task cannot resist): a motor "
                "there is not held by the end-effector's load",
                key="candidates",
                value=name,
                valid=one_dof,
            )
        if name in names[:k]:
            raise InputError(f"joint '{name}' is given twice", key="candidates", value=name)
    return tuple(names)


def _count(count: Any, mech: Mechanism, n_cand: int) -> int:
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)):
        raise InputError(f"expected an integer, got {count!r}", key="count")
    dof = mech.dof or 0
    if not dof <= count <= n_cand:
        raise InputError(
            f"{count} actuators: a layout needs at least the {dof} degrees of freedom and "
            f"at most the {n_cand} candidates",
            key="count",
            value=int(count),
        )
    return int(count)


def _region(mech, poses, grid, hold, q0):
    """(q, jc, je, description) at the samples of a path or the regular reachable points
    of a grid."""
    if (poses is None) == (grid is None):
        raise InputError("give exactly one of poses (a path) or grid", key="path")
    if grid is not None:
        g = make_grid(mech.task, mech.pose(mech.q0), grid, hold)
        tr = traverse(mech, g.poses, g.neighbours())
        desc = {
            "kind": "grid",
            **g.to_dict(),
            "points": len(g),
            "reachable": int(tr.reached.sum()),
            "description": g.describe(),
        }
        return tr.q[tr.indices], tr.jc, tr.je, desc
    path = track(mech, poses, q0)
    jc, je = _jacobians(mech, path.q)
    return path.q, jc, je, {"kind": "path", "samples": len(path.q)}


def _jacobians(mech, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Loop and task Jacobians at N configurations (batched where it agrees with Pinocchio)."""
    fast = mech.batch_jacobians(qs) if len(qs) >= 16 else None
    if fast is not None:
        return fast
    pairs = [mech.jacobians(qk) for qk in qs]
    jc = np.array([p[0] for p in pairs]).reshape(len(qs), mech.nc, mech.nv)
    je = np.array([p[1] for p in pairs]).reshape(len(qs), len(mech.task), mech.nv)
    return jc, je


def layouts(
    mech: Mechanism,
    candidates: Iterable[str] | str,
    count: int,
    *,
    poses: Any = None,
    grid: Mapping[str, Any] | str | None = None,
    hold: Mapping[str, Any] | Iterable[str] | str | None = None,
    wrench: Any,
    methods: Iterable[str] | str = ("minmax",),
    weights: Any = None,
    q0: np.ndarray | None = None,
) -> LayoutStudy:
    """Every layout of ``count`` of the candidate joints, sized and ranked.

    Args:
        mech: the mechanism (its own ``actuated`` list plays no part: the layouts replace
            it).
        candidates: the joints that could carry a motor (names, or a comma-separated
            string).
        count: K, the motors of a layout (``mech.dof <= K <= len(candidates)``).
        poses: (N, m) a path, or a :class:`pkmtorque.paths.Path` (its poses); or
        grid: a grid of poses (:func:`~.grid.make_grid`), with ``hold``: the layouts are
            sized over its regular reachable points.
        wrench: (m,) the load [N, N·m].
        methods: the methods each layout is sized with (``pkmtorque.distribution.METHODS``);
            the ranking is always by the min-max peak.
        weights: (K,) relative ratings of a layout's motors for its uniform rating.
        q0: the start configuration of a path (default: the seed).

    Returns:
        The :class:`LayoutStudy`, best layout first.

    Raises:
        InputError / NameNotFound: bad candidates, count, wrench, methods, path or grid;
        KinematicsError: a path leaving the workspace; SingularityError: a path through a
        task singularity.
    """
    mech.require_end_effector()
    cands = check_candidates(mech, candidates)
    k = _count(count, mech, len(cands))
    n_layouts = math.comb(len(cands), k)
    if n_layouts > MAX_LAYOUTS:
        raise InputError(f"{n_layouts} layouts: at most {MAX_LAYOUTS} are enumerated", key="count")
    w = check_wrench(mech, wrench)
    methods = check_methods(methods)
    if grid is not None:  # unrelated points: no path method
        for m in methods:
            distribution.require_pointwise(m, key="methods")
    if poses is not None and hasattr(poses, "poses"):
        poses = poses.poses
    _, jc, je, region = _region(mech, poses, grid, hold, q0)
    st = LayoutStudy(
        mech.name,
        cands,
        k,
        tuple(mech.task),
        tuple(mech.wrench_components),
        w,
        methods,
        region,
        len(jc),
        unit=effort_unit(mech, cands),
    )
    if len(jc) == 0:
        return st
    solver = mech.actuation_solver(np.arange(mech.nv))
    every = solver(jc, je)  # j for all velocity indices at once: (N, m, nv)
    flags = np.asarray(every.singular)
    regular = flags == ""
    if region["kind"] == "path" and not regular.all():
        bad = int(np.flatnonzero(~regular)[0])  # singular whichever joints are driven
        raise singularity_error(
            str(flags[bad]),
            float(every.sigma_min[bad]),
            float(every.sigma_task[bad]),
            bad,
            mech.name,
        )
    v_all, jc_ok = every.j[regular], int(regular.sum())
    st.samples = jc_ok
    dof_of = {c: mech.model.joints[mech.model.getJointId(c)].idx_v for c in cands}
    with_minmax = methods if "minmax" in methods else methods + ("minmax",)
    for combo in itertools.combinations(cands, k):
        j = v_all[:, :, [dof_of[c] for c in combo]]
        sv = np.linalg.svd(j, compute_uv=False)
        sing = sv[:, -1] <= mech.singular_tol * np.maximum(sv[:, 0], 1e-300)
        smin = float(sv[:, -1].min()) if len(sv) else math.nan
        if sing.any() or jc_ok == 0:
            st.layouts.append(Layout(combo, None, True, int(sing.sum()), smin))
            continue
        sz = size_actuators(j, w, with_minmax, weights=weights, actuated=combo)
        sz.methods = methods
        for extra in set(with_minmax) - set(methods):
            for d in (sz.peak, sz.rms, sz.max_abs, sz.peak_sample):
                d.pop(extra, None)
        st.layouts.append(Layout(combo, sz.uniform_rating, False, 0, smin, sz))
    st.layouts.sort(key=lambda lay: (lay.max_abs is None, lay.max_abs or 0.0))
    return st
