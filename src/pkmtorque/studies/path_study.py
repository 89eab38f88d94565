"""Running a study along a path: every method at every sample, the peaks per method.

The flow is path -> :func:`pkmtorque.kinematics.track` (path IK and ``j`` at every sample) ->
one batched :func:`pkmtorque.distribution.distribute` call per method (no Python loop over the
samples) -> :class:`PathStudy`. Methods whose record says they solve a square sub-matrix
(:attr:`pkmtorque.distribution.MethodRecord.square`) are left out, with the reason, where that
sub-matrix is singular somewhere on the path.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import distribution
from .. import paths as _paths
from ..errors import InputError, NameNotFound, ShapeError, SingularityError, require_finite
from ..kinematics import track
from .path_dynamics import PathLoads, method_loads, path_loads

__all__ = [
    "DEFAULT_METHODS",
    "METHOD_LABELS",
    "Progress",
    "PathStudy",
    "run_path",
    "effort_unit",
    "check_methods",
]

#: methods compared by default (the paper's three columns)
DEFAULT_METHODS = ("nonredundant", "minnorm", "minmax")
#: how the paper names the methods: a live view of the records' ``label``
METHOD_LABELS: Mapping[str, str] = distribution.record_field("label")

#: ``progress(label, done, total)``: called as a long run advances
Progress = Callable[[str, int, int], None]


def effort_unit(mech) -> tuple[str, float, str]:
    """The unit of the actuator efforts and the factor to the paper's display unit.

    Returns:
        (SI unit, factor, display unit): ``("N·m", 1000.0, "N·mm")`` when every actuator is
        revolute (the paper's tables are in N·mm), ``("N", 1.0, "N")`` when every one is
        prismatic, else ``("N·m or N", 1.0, "N·m or N")``.
    """
    kinds = set()
    for a in mech.actuated:
        short = mech.model.joints[mech.model.getJointId(a)].shortname()
        kinds.add("P" if ("Prismatic" in short or short.startswith("JointModelP")) else "R")
    if kinds == {"R"}:
        return "N·m", 1000.0, "N·mm"
    if kinds == {"P"}:
        return "N", 1.0, "N"
    return "N·m or N", 1.0, "N·m or N"


def check_methods(methods: Iterable[str] | str) -> tuple[str, ...]:
    """Method names (a list or a comma-separated string), checked.

    Raises:
        NameNotFound: a name not in ``pkmtorque.distribution.METHODS`` (lists them).
        InputError: no method, an empty name, or a method given twice (key ``methods``).
    """
    if isinstance(methods, str):
        parts = [s.strip() for s in methods.split(",")]
        if methods.strip() and any(p == "" for p in parts):
            raise InputError(f"an empty method name in '{methods}'", key="methods")
        methods = [p for p in parts if p]
    given = [str(m) for m in methods]
    if not given:
        raise InputError("give at least one distribution method", key="methods")
    valid = list(distribution.METHODS)
    for k, m in enumerate(given):
        if m not in valid:
            raise NameNotFound("method", m, valid, "methods")
        if m in given[:k]:
            raise InputError(f"'{m}' is given twice", key="methods")
    return tuple(given)


def _wrench(mech, wrench: Any, n_samples: int) -> np.ndarray:
    try:
        w = np.array(wrench, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"expected numbers, got {wrench!r}", key="wrench") from None
    m = len(mech.task)
    names = ", ".join(mech.wrench_components)
    if w.shape not in ((m,), (n_samples, m)):
        raise ShapeError(
            f"expected {m} values ({names}) or one row of {m} per sample "
            f"({n_samples}), got shape {w.shape}",
            key="wrench",
        )
    require_finite(w, "wrench")
    return w


def _abscissa(path: _paths.Path, info: dict[str, Any]) -> tuple[np.ndarray, str]:
    """The x axis of profile plots: angle on a circle [deg], time [s] or sample index."""
    n = len(path)
    if path.kind == "circle" and len(path.task) >= 2:
        c = info.get("center")
        cx, cy = (c[0], c[1]) if c is not None else path.poses[:, :2].mean(axis=0)
        ang = np.unwrap(np.arctan2(path.poses[:, 1] - cy, path.poses[:, 0] - cx))
        return np.degrees(ang), "angle on the circle [deg]"
    if path.times is not None:
        return np.array(path.times, dtype=float), "time [s]"
    return np.arange(n, dtype=float), "sample"


@dataclass
class PathStudy:
    """Torque distributions along a path, per method.

    Attributes:
        name: the mechanism's name.
        task: task coordinates (columns of ``poses``).
        actuated: actuator names (columns of every ``tau``).
        wrench_components: names of the wrench entries (``fx fy mz`` ...).
        poses: (N, m) task poses [m, rad].
        q: (N, nq) configurations.
        j: (N, m, n) actuation matrices (w = j @ tau).
        wrench: (m,) or (N, m) end-effector wrench [N, N·m].
        sigma_min: (N,) smallest singular value of j along the path.
        sigma_task: (N,) smallest singular value of J_e G (distance to serial singularities).
        methods: the methods run, in order (including skipped ones).
        tau: method -> (N, n) efforts [N·m or N] (defined methods only).
        max_abs: method -> peak |tau| over the path and the actuators [N·m or N].
        peaks: method -> (n,) peak |tau_i| of every actuator over the path.
        peak_sample: method -> the sample index where ``max_abs`` is reached.
        residual: method -> max |j tau - w| over the path [N, N·m].
        feasible: method -> whether the bounds hold along the whole path (``None``: no bounds).
        skipped: method -> why it is left out (undefined on this path).
        lower, upper: (n,) actuator bounds, or ``None`` without bounds.
        info: JSON-ready description of the path (:func:`make_path`).
        abscissa: (N,) x axis for profiles; ``abscissa_label`` says what it is.
        unit: the SI unit of the efforts (``"N·m"``, ``"N"`` ...).
        near_singular: samples whose sigma_min is below 2 % of its path maximum (see
            :mod:`pkmtorque.kinematics.singular`): the torques there are close to unbounded.
        loads: the weights and inertia carried (:class:`~.path_dynamics.PathLoads`:
            gravity, the required wrench at every sample, the times, velocities and
            accelerations of a timed path; ``loads.dynamic`` False for the paper's statics).
        loop_forces: method -> the loop forces along the path
            (:class:`pkmtorque.dynamics.LoopForces`), where computed.
        duty: method -> the duty figures along a timed path (:class:`pkmtorque.dynamics.Duty`).
        static_max_abs: method -> the peak without inertia (gravity only), on a timed path.
        margin: the margin given to the methods that take one (``smooth``), or ``None``.
        infeasible_at: method -> (the first sample whose efforts break the limits, by how
            much [N·m or N]), for the methods that do somewhere.
    """

    name: str
    task: tuple[str, ...]
    actuated: tuple[str, ...]
    wrench_components: tuple[str, ...]
    poses: np.ndarray
    q: np.ndarray
    j: np.ndarray
    wrench: np.ndarray
    sigma_min: np.ndarray
    sigma_task: np.ndarray
    methods: tuple[str, ...]
    tau: dict[str, np.ndarray] = field(default_factory=dict)
    max_abs: dict[str, float] = field(default_factory=dict)
    peaks: dict[str, np.ndarray] = field(default_factory=dict)
    peak_sample: dict[str, int] = field(default_factory=dict)
    residual: dict[str, float] = field(default_factory=dict)
    feasible: dict[str, bool | None] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    info: dict[str, Any] = field(default_factory=dict)
    abscissa: np.ndarray | None = None
    abscissa_label: str = "sample"
    unit: str = "N·m"
    near_singular: tuple[int, ...] = ()
    loads: PathLoads | None = None
    loop_forces: dict[str, Any] = field(default_factory=dict)
    duty: dict[str, Any] = field(default_factory=dict)
    static_max_abs: dict[str, float] = field(default_factory=dict)
    margin: float | None = None
    infeasible_at: dict[str, tuple[int, float]] = field(default_factory=dict)

    @property
    def dynamic(self) -> bool:
        """Whether weights or motion load the actuators beyond the wrench."""
        return self.loads is not None and self.loads.dynamic

    @property
    def timed(self) -> bool:
        """Whether the path has times (velocities, accelerations and duty figures)."""
        return self.loads is not None and self.loads.timed

    @property
    def required(self) -> np.ndarray:
        """(N, m) the wrench the actuators deliver at every sample [N, N·m]."""
        if self.loads is not None:
            return self.loads.required
        return np.broadcast_to(self.wrench, (self.samples, len(self.wrench_components)))

    @property
    def samples(self) -> int:
        return len(self.poses)

    @property
    def redundancy(self) -> int:
        """r = n - m."""
        return self.j.shape[2] - self.j.shape[1]

    @property
    def defined(self) -> tuple[str, ...]:
        """The methods with results (not skipped), in order."""
        return tuple(m for m in self.methods if m in self.tau)

    def best(self) -> str:
        """The method to show by default: ``minmax`` if run, else the first defined one."""
        d = self.defined
        return "minmax" if "minmax" in d else d[0]

    def wrench_at(self, k: int) -> np.ndarray:
        """The wrench at sample k [N, N·m]."""
        return self.wrench if self.wrench.ndim == 1 else self.wrench[k]

    def rates(self, reference: str = "minmax") -> dict[str, float]:
        """Peaks in % of the reference method's (Tables II/III: rate column).

        Raises:
            NameNotFound: the reference has no result on this path.
        """
        if reference not in self.max_abs:
            raise NameNotFound("reference method", reference, list(self.max_abs), "rates")
        ref = self.max_abs[reference]
        return {m: 100.0 * v / ref if ref > 0 else math.nan for m, v in self.max_abs.items()}

    def check(self, rtol: float = 1e-12) -> list[str]:
        """Self-check: the orderings that must hold, and residuals. Returns problems found.

        ``minmax`` is the exact optimum of the peak at every sample, so its peak over the path
        is at most any other method's (to ``rtol`` relative).
        """
        problems = []
        if "minmax" in self.max_abs:
            mm = self.max_abs["minmax"]
            for m, v in self.max_abs.items():
                if mm > v * (1 + rtol) + 1e-300:
                    problems.append(f"minmax peak {mm!r} exceeds {m} peak {v!r}")
        for m, r in self.residual.items():
            scale = max(1.0, float(np.abs(self.required).max()))
            if r > 1e-8 * scale:
                problems.append(f"{m}: residual {r:.3g} of j tau = w (the required wrench)")
        return problems

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (SI units): peaks, per-actuator peaks, skipped methods, path."""
        out: dict[str, Any] = {
            "name": self.name,
            "task": list(self.task),
            "actuated": list(self.actuated),
            "samples": self.samples,
            "path": self.info,
            "wrench": self.wrench.tolist(),
            "wrench_components": list(self.wrench_components),
            "methods": list(self.methods),
            "max_abs": {m: float(v) for m, v in self.max_abs.items()},
            "peaks": {m: dict(zip(self.actuated, map(float, p))) for m, p in self.peaks.items()},
            "peak_sample": dict(self.peak_sample),
            "residual": dict(self.residual),
            "skipped": dict(self.skipped),
            "unit": self.unit,
            "sigma_min": float(self.sigma_min.min()),
            "sigma_task": float(self.sigma_task.min()),
            "near_singular": list(self.near_singular),
        }
        if self.margin is not None:
            out["margin"] = self.margin
        out.update(self._dynamics_dict())
        if self.lower is not None:
            out["feasible"] = {m: v for m, v in self.feasible.items()}
            out["limits"] = {
                a: [float(lo), float(hi)]
                for a, lo, hi in zip(self.actuated, self.lower, self.upper)
            }
        return out

    def _dynamics_dict(self) -> dict[str, Any]:
        """The JSON of the weights, inertia, loop forces and duty figures (where computed)."""
        ld = self.loads
        out: dict[str, Any] = {
            "gravity": None if ld is None or ld.gravity is None else ld.gravity.tolist(),
            "timed": self.timed,
            "weighs": bool(ld is not None and ld.weighs),
        }
        if ld is not None and ld.dynamic:
            req = ld.required
            out["required_wrench"] = {
                "max_abs": dict(zip(self.wrench_components, map(float, np.abs(req).max(0)))),
            }
        if ld is not None and ld.grid is not None:
            out.update(
                period=ld.grid.period,
                duration=ld.grid.duration,
                static_max_abs=dict(self.static_max_abs),
                duty={m: d.to_dict() for m, d in self.duty.items()},
            )
        if self.loop_forces:
            out["loop_forces"] = {m: f.peaks() for m, f in self.loop_forces.items()}
        return out


def _as_path(mech, path: Any) -> _paths.Path:
    if isinstance(path, _paths.Path):
        if tuple(path.task) != tuple(mech.task):
            raise InputError(
                f"path: its coordinates ({', '.join(path.task)}) are not the "
                f"mechanism's task ({', '.join(mech.task)})"
            )
        return path
    arr = np.asarray(path, dtype=float)
    if arr.ndim == 1:
        arr = arr[None]
    return _paths.Path(arr, mech.task, None, "csv", "given poses")


def _track(mech, poses: np.ndarray, progress: Progress | None, label: str, q0=None):
    """Path IK and j (progress as it goes); raises at a singular sample or crossing."""
    report = None if progress is None else (lambda done, total: progress(label, done, total))
    res = track(mech, poses, q0, progress=report)
    res.check_regular(mech.name)
    return res


def run_path(
    mech,
    path: Any,
    wrench: Any,
    methods: Iterable[str] | str = DEFAULT_METHODS,
    progress: Progress | None = None,
    *,
    info: dict[str, Any] | None = None,
    q0: np.ndarray | None = None,
    label: str = "",
    gravity: Any = None,
    times: Any = None,
    period: float | None = None,
    loop_forces: bool | None = None,
    margin: float | None = None,
) -> PathStudy:
    """Follow a path and distribute the wrench with every method at every sample.

    The path is tracked by continuation from ``q0`` (default: the seed configuration), which
    fixes the working mode; every method then runs once on the whole batch of actuation
    matrices. Where a method needing the non-redundant square sub-matrix (its record's
    ``square``: ``nonredundant``, ``nullspace``) meets a singular one somewhere on the path,
    it is left out and the reason recorded in :attr:`PathStudy.skipped`. The mechanism's
    ``limits`` (``mech.bounds()``) are passed to every method: those whose record has
    ``bounds`` (``minmax``) enforce them, the others report ``feasible``.

    Args:
        mech: the mechanism.
        path: a :class:`pkmtorque.paths.Path` in the task coordinates, or (N, m) poses
            [m, rad].
        wrench: (m,) constant end-effector wrench, or (N, m) one per sample [N, N·m], in the
            order of ``mech.wrench_components``.
        methods: method names (``pkmtorque.distribution.METHODS``), or a comma-separated
            string.
        progress: optional ``progress(label, done, total)`` callback.
        info: JSON-ready description of the path (from :func:`make_path`).
        q0: start configuration for the continuation.
        label: prefix of progress labels (e.g. the case name).
        gravity: (3,) world gravity [m/s²] whose weights the actuators also carry (e.g.
            ``mech.gravity``); ``None``: weightless, the paper's statics.
        times: (N,) times of the samples [s] (default: the path's own, a CSV file's time
            column): the actuators then also carry the inertia, and the study holds the duty
            figures per method and the static peaks beside the dynamic ones.
        period: the period of a timed path [s] (default: detected where the path closes).
        loop_forces: compute the loop forces per method (default: when gravity or times
            load the mechanism).
        margin: the ``smooth`` method's allowed relative excess over the path's min-max peak
            (default 0.02); passed to the methods that take it, ignored by the others.

    Returns:
        The :class:`PathStudy`.

    Raises:
        InputError / ShapeError / NameNotFound: bad wrench, path or method names.
        KinematicsError: a pose is unreachable (or the path jumps working mode).
        SingularityError: the path meets a singularity of the mechanism, or every method
            asked for is undefined on it.
    """
    mech.require_end_effector()
    methods = check_methods(methods)
    if margin is not None and not any(
        "margin" in distribution.METHODS[m].parameters for m in methods
    ):
        users = [k for k, r in distribution.METHODS.items() if "margin" in r.parameters]
        raise InputError(
            f"a margin is a parameter of {', '.join(users)}, none of the methods asked for",
            key="margin",
        )
    p = _as_path(mech, path)
    w = _wrench(mech, wrench, len(p))
    info = (
        dict(info)
        if info is not None
        else {"kind": p.kind, "samples": len(p), "description": p.describe()}
    )
    pre = f"{label}: " if label else ""
    if times is None:
        times = p.times
    if period is not None and times is None:
        raise InputError("a period needs the times of the samples", key="period")
    res = _track(mech, p.poses, progress, f"{pre}path IK", q0)
    q, j = res.q, res.j
    smin, stask = res.actuation.sigma_min, res.actuation.sigma_task
    if progress is not None:  # weights and inertia along the path: a phase of its own
        progress(f"{pre}loads", 0, 1)
    q, loads = path_loads(mech, q, p.poses, w, times=times, period=period, gravity=gravity)
    if progress is not None:
        progress(f"{pre}loads", 1, 1)
    if loop_forces is None:
        loop_forces = loads.dynamic

    lo, hi = mech.bounds()
    bounded = bool(np.isfinite(lo).any() or np.isfinite(hi).any())
    x, xlabel = _abscissa(p, info)
    st = PathStudy(
        mech.name,
        tuple(mech.task),
        tuple(mech.actuated),
        tuple(mech.wrench_components),
        p.poses,
        q,
        j,
        w,
        smin,
        stask,
        methods,
        lower=lo if bounded else None,
        upper=hi if bounded else None,
        info=info,
        abscissa=x,
        abscissa_label=xlabel,
        unit=effort_unit(mech)[0],
        near_singular=tuple(int(k) for k in res.near_singular),
        loads=loads,
        margin=margin,
    )
    for k, method in enumerate(methods):
        try:
            d = distribution.distribute(
                j,
                loads.required,
                method,
                lower=lo if bounded else None,
                upper=hi if bounded else None,
                actuated=list(mech.actuated),
                **_options(method, margin),
            )
        except SingularityError as exc:
            if distribution.METHODS[method].square and exc.kind == "square":
                st.skipped[method] = _undefined(exc)
                continue
            raise
        finally:
            if progress is not None:
                progress(f"{pre}distribution", k + 1, len(methods))
        tau = np.asarray(d.tau)
        absr = np.abs(tau)
        row = absr.max(axis=1)
        st.tau[method] = tau
        st.peaks[method] = absr.max(axis=0)
        st.peak_sample[method] = int(np.argmax(row))
        st.max_abs[method] = float(row.max())
        st.residual[method] = float(np.max(d.residual))
        st.feasible[method] = bool(np.all(d.feasible)) if bounded else None
        if bounded and not st.feasible[method]:
            k = int(np.argmin(d.feasible))
            st.infeasible_at[method] = (k, float(d.violation[k]))
        _dynamic_figures(mech, st, q, loads, w, method, tau, loop_forces, margin)
    if not st.tau:
        reasons = "; ".join(f"{m}: {r}" for m, r in st.skipped.items())
        free = ", ".join(n for n, r in distribution.METHODS.items() if not r.square)
        raise SingularityError(
            f"no method asked for is defined on this path ({reasons}); "
            f"{free} need no square sub-matrix",
            "square",
            0.0,
        )
    return st


def _options(method: str, margin: float | None) -> dict[str, Any]:
    """The method's own keyword parameters among those given (``margin`` for ``smooth``)."""
    if margin is not None and "margin" in distribution.METHODS[method].parameters:
        return {"margin": margin}
    return {}


def _dynamic_figures(mech, st, q, loads, w, method, tau, loop_forces: bool, margin) -> None:
    """A method's loop forces and duty figures, and its static peak on a timed path."""
    if loop_forces or loads.timed:
        forces, duty = method_loads(mech, q, loads, w, tau)
        if loop_forces and forces is not None:
            st.loop_forces[method] = forces
        if duty is not None:
            st.duty[method] = duty
    if loads.static is not None:
        lo, hi = (st.lower, st.upper) if st.lower is not None else (None, None)
        d0 = distribution.distribute(
            st.j, loads.static, method, lower=lo, upper=hi, **_options(method, margin)
        )
        st.static_max_abs[method] = float(np.max(np.abs(d0.tau)))


def _undefined(exc: SingularityError) -> str:
    """Why a square-sub-matrix method is left out, from the error's fields."""
    where = f" at sample {exc.index}" if exc.index is not None else ""
    return f"the square sub-matrix of j is singular{where}"
