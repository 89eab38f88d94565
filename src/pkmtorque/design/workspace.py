"""Workspace maps: over a grid of poses, where the mechanism holds a load, and how well.

:func:`workspace` sweeps some task coordinates over a grid (:mod:`.grid`), reaches every
point it can by continuation from the seed in the seed's working and assembly mode
(:mod:`.traverse`), and reports at each point whether it is reachable, whether ``j`` is
singular there, its smallest singular value, the peak effort of a distribution method holding
the wrench (``max_abs``) and the force radius: the largest extra pure force available in every
direction on top of the wrench within the actuator bounds (:mod:`.capability`)::

    import pkmtorque as pk

    mech = pk.load("2rrr")
    ws = pk.workspace(mech, {"x": (0.0, 0.15, 31), "y": (0.15, 0.35, 41)},
                      hold={"rz": 0.0}, wrench=[-1, -1, 0], lower=-0.5, upper=0.5)
    ws.reshape(ws.max_abs)       # (31, 41) peak |tau| [N·m], NaN where undefined
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import distribution
from ..errors import InputError, ShapeError, SingularityError, as_float_array, require_finite
from .capability import FORCE_COMPONENTS, MOMENT_COMPONENTS, capability
from .grid import Grid, make_grid
from .sizing import effort_unit
from .traverse import Traversal, traverse

if TYPE_CHECKING:  # annotations only
    from ..mechanism import Mechanism

__all__ = ["WorkspaceMap", "workspace", "check_bounds", "check_wrench"]


@dataclass(eq=False)
class WorkspaceMap:
    """A workspace map: per grid point, reachability, singularity and the load it holds.

    Per-point arrays have one row per grid point (see :class:`~.grid.Grid` for the order);
    :meth:`reshape` gives them the grid's shape. NaN marks an undefined value: unreachable
    or singular points, no wrench given, bounds the method cannot meet (``max_abs``), or
    bounds not finite (the radii).

    Attributes:
        name: the mechanism's name.
        grid: the :class:`~.grid.Grid`.
        actuated: actuator names; ``wrench_components`` the names of the wrench's entries.
        wrench: (m,) the load held [N, N·m], or ``None``.
        method: the distribution method of ``max_abs`` and ``tau``.
        lower, upper: (n,) the actuator bounds used [N·m or N] (+-inf where none).
        reachable: (P,) reached in the seed's working and assembly mode.
        singular: (P,) reachable, and j singular there (``kind`` says which way).
        kind: (P,) ``""``, ``"task"``, ``"actuation"`` or ``"constraint"``.
        sigma_min: (P,) smallest singular value of j (NaN where unreachable).
        sigma_task: (P,) smallest singular value of J_e G.
        max_abs: (P,) peak |tau| of ``method`` holding the wrench [N·m or N].
        feasible: (P,) the method's efforts meet the bounds (False where undefined).
        force_radius: (P,) the largest extra pure force in every direction [N].
        moment_radius: (P,) the same for pure moments [N·m].
        tau: (P, n) the efforts [N·m or N].
        q: (P, nq) the configurations.
        j: (P, m, n) the actuation matrices (NaN where unreachable or singular).
        route: how the grid was traversed (``"batched"`` or ``"sequential"``).
        start: the first point reached from the seed (``None``: none).
        unit: the SI unit of the efforts.
    """

    name: str
    grid: Grid
    actuated: tuple[str, ...]
    wrench_components: tuple[str, ...]
    wrench: np.ndarray | None
    method: str
    lower: np.ndarray
    upper: np.ndarray
    reachable: np.ndarray
    singular: np.ndarray
    kind: np.ndarray
    sigma_min: np.ndarray
    sigma_task: np.ndarray
    max_abs: np.ndarray
    feasible: np.ndarray
    force_radius: np.ndarray
    moment_radius: np.ndarray
    tau: np.ndarray
    q: np.ndarray
    j: np.ndarray
    route: str
    start: int | None
    unit: str = "N·m"

    @property
    def task(self) -> tuple[str, ...]:
        return self.grid.task

    @property
    def poses(self) -> np.ndarray:
        return self.grid.poses

    @property
    def regular(self) -> np.ndarray:
        """(P,) reachable and not singular."""
        return self.reachable & ~self.singular

    def __len__(self) -> int:
        return len(self.grid)

    def reshape(self, values: Any) -> np.ndarray:
        """Per-point values as an array of the grid's shape (``grid.shape + ...``)."""
        return self.grid.reshape(values)

    def to_dict(self) -> dict[str, Any]:
        """``{"task": [...], "points": [{"pose", "reachable", "singular", "sigma_min",
        "max_abs", "force_radius"}]}`` with ``None`` for undefined values (SI units)."""

        def num(x: float) -> float | None:
            return float(x) if np.isfinite(x) else None

        return {
            "task": list(self.task),
            "points": [
                {
                    "pose": pose.tolist(),
                    "reachable": bool(r),
                    "singular": bool(s),
                    "sigma_min": num(sm),
                    "max_abs": num(ma),
                    "force_radius": num(fr),
                }
                for pose, r, s, sm, ma, fr in zip(
                    self.poses,
                    self.reachable,
                    self.singular,
                    self.sigma_min,
                    self.max_abs,
                    self.force_radius,
                )
            ],
        }

    def best(self, values: np.ndarray, largest: bool = False) -> int | None:
        """The point of the smallest (or largest) finite value, ``None`` if there is none."""
        v = np.asarray(values, dtype=float)
        ok = np.isfinite(v)
        if not ok.any():
            return None
        idx = np.flatnonzero(ok)
        return int(idx[np.argmax(v[ok])] if largest else idx[np.argmin(v[ok])])

    def summary(self) -> dict[str, Any]:
        """Counts and extremes (JSON-ready): reachable, singular, infeasible points; the
        smallest and largest ``max_abs`` and ``force_radius`` and their poses."""
        out: dict[str, Any] = {
            "points": len(self),
            "reachable": int(self.reachable.sum()),
            "singular": int(self.singular.sum()),
            "infeasible": int((self.regular & ~self.feasible).sum())
            if self.wrench is not None
            else 0,
            "route": self.route,
        }
        for what in ("max_abs", "force_radius", "sigma_min"):
            vals = getattr(self, what)
            for tag, largest in (("min", False), ("max", True)):
                k = self.best(vals, largest)
                out[f"{what}_{tag}"] = (
                    None if k is None else {"value": float(vals[k]), "pose": self.poses[k].tolist()}
                )
        return out

    def check(self, rtol: float = 1e-8) -> list[str]:
        """Self-check: ``j tau = w`` where defined, the bounds where feasible, the flags
        consistent. Returns the problems found."""
        problems = []
        if np.any(self.singular & ~self.reachable):
            problems.append("a singular point that is not reachable")
        ok = np.isfinite(self.max_abs)
        if self.wrench is not None and ok.any():
            resid = np.abs(np.einsum("kij,kj->ki", self.j[ok], self.tau[ok]) - self.wrench)
            scale = max(1.0, float(np.abs(self.wrench).max()))
            if resid.max() > rtol * scale * max(1.0, float(np.nanmax(self.max_abs))):
                problems.append(f"j tau = w misses by {resid.max():.3g}")
            tol = 1e-9 * max(1.0, float(np.nanmax(self.max_abs)))
            if np.any(self.tau[ok] < self.lower - tol) or np.any(self.tau[ok] > self.upper + tol):
                problems.append("efforts beyond the bounds at a feasible point")
        if np.any(np.isfinite(self.force_radius) & ~self.regular):
            problems.append("a force radius where j is undefined")
        return problems


def check_wrench(mech: Mechanism, wrench: Any) -> np.ndarray:
    """A wrench (m,) in ``mech.wrench_components`` order, finite (key ``wrench``)."""
    w = as_float_array(wrench, "wrench")
    m = len(mech.task)
    if w.shape != (m,):
        raise ShapeError(
            f"expected {m} values ({', '.join(mech.wrench_components)}), got shape {w.shape}",
            key="wrench",
        )
    require_finite(w, "wrench")
    return w


def check_bounds(mech: Mechanism, lower: Any, upper: Any) -> tuple[np.ndarray, np.ndarray]:
    """Actuator bounds (n,) each: given (one number for all, or one per actuator), else the
    mechanism's ``limits`` (``mech.bounds()``); +-inf for none."""
    n = mech.n_actuated
    lo_d, hi_d = mech.bounds()
    out = []
    for value, default, key in ((lower, lo_d, "lower"), (upper, hi_d, "upper")):
        if value is None:
            out.append(default)
            continue
        arr = as_float_array(value, key)
        if arr.ndim == 0:
            arr = np.full(n, float(arr))
        if arr.shape != (n,) or np.any(np.isnan(arr)):
            raise ShapeError(
                f"expected one bound or {n} ({', '.join(mech.actuated)}), got {value!r}",
                key=key,
            )
        out.append(arr)
    lo, hi = out
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        k = int(bad[0])
        raise InputError(
            f"lower bound {lo[k]:g} exceeds upper bound {hi[k]:g} for '{mech.actuated[k]}'",
            key="lower",
        )
    return lo, hi


def _efforts(j: np.ndarray, w: np.ndarray, method: str, lo, hi, actuated) -> tuple:
    """tau (N, n), max_abs (N,), feasible (N,) of a method on regular j (NaN where a square
    sub-matrix the method needs is singular)."""
    bounded = bool(np.isfinite(lo).any() or np.isfinite(hi).any())
    kw = {"lower": lo, "upper": hi} if bounded else {}
    try:
        d = distribution.distribute(j, w, method, actuated=actuated, **kw)
        return np.asarray(d.tau), np.asarray(d.max_abs), np.asarray(d.feasible)
    except SingularityError as exc:
        if exc.kind != "square":
            raise
    # a square-sub-matrix method undefined at some points: one point at a time
    n = j.shape[0]
    tau = np.full((n, j.shape[2]), np.nan)
    feasible = np.zeros(n, bool)
    for k in range(n):
        try:
            d = distribution.distribute(j[k], w, method, actuated=actuated, **kw)
        except SingularityError as exc:
            if exc.kind != "square":
                raise
            continue
        tau[k], feasible[k] = d.tau, d.feasible
    return tau, np.abs(tau).max(axis=1), feasible


def workspace(
    mech: Mechanism,
    grid: Mapping[str, Any] | str,
    *,
    hold: Mapping[str, Any] | Iterable[str] | str | None = None,
    wrench: Any = None,
    method: str = "minmax",
    lower: Any = None,
    upper: Any = None,
    batched: bool | None = None,
) -> WorkspaceMap:
    """A workspace map over a grid of poses (see the module docstring).

    Args:
        mech: the mechanism.
        grid: swept task coordinate -> ``(start, stop, count)`` [m or rad], or the text
            ``x=A:B:N,y=C:D:M``.
        hold: values of the task coordinates the grid does not sweep (default: the seed
            configuration's pose), a mapping or ``NAME=VALUE`` strings.
        wrench: (m,) the load held at every point [N, N·m] (``mech.wrench_components``
            order); without it ``max_abs`` is NaN and the radii are about zero load.
        method: the distribution method for ``max_abs`` (``pkmtorque.distribution.METHODS``).
        lower, upper: actuator bounds (one number or one per actuator) [N·m or N]; default
            the mechanism's ``limits``. The force radius needs finite ones.
        batched: force (True) or forbid (False) the batched traversal; default: automatic.

    Returns:
        The :class:`WorkspaceMap`.

    Raises:
        InputError / NameNotFound / ShapeError: a bad grid, hold, wrench, method or bound.
    """
    mech.require_end_effector()
    distribution.require_pointwise(method)  # before any work
    g = make_grid(mech.task, mech.pose(mech.q0), grid, hold)
    w = None if wrench is None else check_wrench(mech, wrench)
    lo, hi = check_bounds(mech, lower, upper)
    tr: Traversal = traverse(mech, g.poses, g.neighbours(), batched)
    p, m, n = len(g), len(mech.task), mech.n_actuated
    nan = np.full(p, np.nan)
    out = WorkspaceMap(
        mech.name,
        g,
        tuple(mech.actuated),
        tuple(mech.wrench_components),
        w,
        method,
        lo,
        hi,
        tr.reached,
        np.zeros(p, bool),
        np.full(p, "", dtype=object),
        nan.copy(),
        nan.copy(),
        nan.copy(),
        np.zeros(p, bool),
        nan.copy(),
        nan.copy(),
        np.full((p, n), np.nan),
        tr.q,
        np.full((p, m, n), np.nan),
        tr.route,
        tr.start,
        effort_unit(mech),
    )
    idx = tr.indices
    if idx.size == 0:
        out.kind = out.kind.astype(str)
        return out
    act = mech.actuation_from_jacobians(tr.jc, tr.je)
    flags = np.asarray(act.singular).astype(str)
    out.kind[idx] = flags
    out.kind = out.kind.astype(str)
    out.singular[idx] = flags != ""
    out.sigma_min[idx] = act.sigma_min
    out.sigma_task[idx] = act.sigma_task
    reg = idx[flags == ""]
    if reg.size == 0:
        return out
    j = act.j[flags == ""]
    out.j[reg] = j
    if w is not None:
        tau, peak, feas = _efforts(j, w, method, lo, hi, list(mech.actuated))
        out.tau[reg] = tau
        out.feasible[reg] = feas
        out.max_abs[reg] = np.where(feas, peak, np.nan)
    if np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)):
        cap = capability(j, lo, hi, w, components=mech.wrench_components)
        comps = mech.wrench_components
        if any(c in FORCE_COMPONENTS for c in comps):
            out.force_radius[reg] = cap.force_radius
        if any(c in MOMENT_COMPONENTS for c in comps):
            out.moment_radius[reg] = cap.moment_radius
    return out
