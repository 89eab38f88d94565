r"""The paper's case studies and the generic path report: run a path, get the tables.

A *study* follows the end-effector along a path under a constant (or per-sample) wrench,
distributes the wrench over the actuators with several methods at every sample, and reports
the peak effort of every method over the whole path, the quantity of Choi, Seo & Lee's
Tables II and III::

    import pkmtorque as pk
    from pkmtorque import studies

    mech = pk.load("2rrr")
    path, info = studies.make_path(mech, circle=[0.28, 0.29, 0.01], samples=360,
                                   hold={"rz": 0.0})
    st = studies.run_path(mech, path, [-1.0, -1.0, 0.0], info=info)
    st.max_abs            # method -> peak |tau| over the path [N·m]
    cases = studies.reproduce()          # the three case studies, with the paper's values
    cases.to_json()

The flow is path -> :func:`pkmtorque.kinematics.track` (path IK and ``j`` at every sample) ->
one batched :func:`pkmtorque.distribution.distribute` call per method (no Python loop over the
samples) -> :class:`PathStudy`. This module never prints, draws or shows a progress bar: a
caller that wants one passes ``progress``, a callable ``progress(label, done, total)`` (see
:mod:`pkmtorque.progress`).

The case studies
----------------
Each bundled mechanism's YAML carries a ``study:`` mapping (validated by :func:`study_spec`;
keys in :data:`STUDY_KEYS`) with the path, the wrench and the paper's values. The paper gives
the link sizes of all three mechanisms and the 2-RRR's load (``[-1, -1]`` N, no moment), but
neither the centres and radii of its circular paths nor the 3-/4-RRR loads. So exact agreement
is impossible: the peaks depend on where the circle lies (the 2-RRR's min-max peak for a
``[-1, -1]`` N load ranges from about 45 to 270 N·mm over its workspace). Our choices:

* the load ``[-1, -1]`` N with zero moment for all three (the paper's 2-RRR load; nothing
  suggests another for the others, and only its direction affects the rates);
* for the path, a circle chosen among a grid of centres and radii (10-80 mm) that stay
  regular: along the whole circle ``sigma_min(j)`` and ``sigma_min(J_e G)`` (the distance to
  the actuation and serial singularities) stay at least half their values at the seed
  configuration, and for the 2-RRR (whose Table II has a non-redundant column) so does the
  smallest singular value of the square sub-matrix of the non-redundant case. Among those, the
  circle minimising the RMS log-error of the peaks and rates against the paper's was kept,
  with the platform angle held at 0 (2-/4-RRR), 360 samples (one per degree).

Results (N·mm; rate in % of the table's reference, the proposed method in Table II and the
minimum-norm one in Table III):

=====  ===============================  ============  ===============  ==============
case   circle (centre; radius) [m]      method        ours (rate)      paper (rate)
=====  ===============================  ============  ===============  ==============
2-RRR  (0.28, 0.29); 0.01               nonredundant  213.8 (291)      216.9 (339)
\                                       minnorm       77.86 (106)      70.48 (110)
\                                       minmax        73.49 (100)      64.01 (100)
3-RRR  (0.20, 0.144); 0.05              minnorm       337.1 (100)      400.9 (100)
\                                       minmax        274.1 (81.3)     368.7 (92.0)
4-RRR  (0.12, 0.06); 0.04               minnorm       123.4 (100)      186.6 (100)
\                                       minmax        115.7 (93.8)     164.7 (88.3)
=====  ===============================  ============  ===============  ==============

The 2-RRR comes within 1.5 %, 10 % and 15 % of Table II. The 3-RRR and 4-RRR peaks stay
below the paper's on every regular circle we tried (up to about 340 and 130 N·mm for this
load), so their paths must differ from ours in a way we cannot recover (a larger load, or a
path closer to a singularity). Circles about the seed poses, for comparison: 2-RRR
(0.075, 0.25), r = 0.02 m: 177.2 / 166.1 / 140.2 N·mm; 3-RRR centroid (0.3, 0.1732),
r = 0.05 m: 281.4 / 208.7; 4-RRR centre (0.1, 0.1), r = 0.02 m: 57.6 / 55.8. The orderings
the paper reports (proposed <= minimum-norm <= non-redundant) hold on every path, as they
must: min-max is the exact optimum of the peak at every sample.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from . import paths as _paths
from .errors import InputError, NameNotFound, ShapeError, SingularityError, format_choices

__all__ = [
    "DEFAULT_METHODS",
    "CASES",
    "STUDY_KEYS",
    "METHOD_LABELS",
    "Progress",
    "StudySpec",
    "PathStudy",
    "CaseResult",
    "Reproduction",
    "CProfile",
    "study_spec",
    "make_path",
    "run_path",
    "run_case",
    "reproduce",
    "c_profile",
    "effort_unit",
    "check_methods",
]

#: methods compared by default (the paper's three columns)
DEFAULT_METHODS = ("nonredundant", "minnorm", "minmax")
#: the bundled case studies, in the paper's order
CASES = ("2rrr", "3rrr", "4rrr")
#: the keys a ``study:`` mapping may hold
STUDY_KEYS = (
    "name",
    "table",
    "circle",
    "waypoints",
    "csv",
    "samples",
    "start",
    "hold",
    "wrench",
    "methods",
    "paper",
    "rate_reference",
)
#: the ways a study path can be given (exactly one)
PATH_KEYS = ("circle", "waypoints", "csv")
#: how the paper names the methods
METHOD_LABELS = {
    "nonredundant": "non-redundant",
    "minnorm": "minimum-norm",
    "minmax": "min-max",
    "nullspace": "null-space (r = 1)",
    "weighted": "weighted minimum-norm",
}
#: methods that need the square sub-matrix of the non-redundant case (undefined where it is
#: singular: the paper's stated limitation)
SQUARE_METHODS = ("nonredundant", "nullspace")
#: default number of samples of a circle (one per degree) and of a polyline
CIRCLE_SAMPLES = 360
WAYPOINT_SAMPLES = 200
#: path IK runs in chunks of at least this many samples (progress between chunks; long chunks
#: keep the batched kinematics route of :func:`pkmtorque.kinematics.track`)
MIN_CHUNK = 100

#: ``progress(label, done, total)``: called as a long run advances
Progress = Callable[[str, int, int], None]


# ---------------------------------------------------------------------------------- helpers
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


def _distribution():
    from . import distribution

    return distribution


def check_methods(methods: Iterable[str] | str) -> tuple[str, ...]:
    """Method names (a list or a comma-separated string), checked.

    Raises:
        NameNotFound: a name not in ``pkmtorque.distribution.METHODS`` (lists them).
        InputError: no method, an empty name, or a method given twice.
    """
    if isinstance(methods, str):
        parts = [s.strip() for s in methods.split(",")]
        if methods.strip() and any(p == "" for p in parts):
            raise InputError(f"methods: an empty method name in '{methods}'")
        methods = [p for p in parts if p]
    given = [str(m) for m in methods]
    if not given:
        raise InputError("methods: give at least one distribution method")
    valid = list(_distribution().METHODS)
    for k, m in enumerate(given):
        if m not in valid:
            raise NameNotFound("method", m, valid, "methods")
        if m in given[:k]:
            raise InputError(f"methods: '{m}' is given twice")
    return tuple(given)


def _wrench(mech, wrench: Any, n_samples: int) -> np.ndarray:
    try:
        w = np.array(wrench, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"wrench: expected numbers, got {wrench!r}") from None
    m = len(mech.task)
    names = ", ".join(mech.wrench_components)
    if w.shape not in ((m,), (n_samples, m)):
        raise ShapeError(
            f"wrench: expected {m} values ({names}) or one row of {m} per sample "
            f"({n_samples}), got shape {w.shape}"
        )
    if not np.all(np.isfinite(w)):
        raise ShapeError("wrench: NaN or infinite values")
    return w


# ---------------------------------------------------------------------------------- paths
def make_path(
    mech,
    *,
    circle: Any = None,
    waypoints: Any = None,
    csv: Any = None,
    samples: int | None = None,
    hold: Mapping[str, Any] | Iterable[str] | None = None,
    start: float = 0.0,
) -> tuple[_paths.Path, dict[str, Any]]:
    """Build a path in the mechanism's task coordinates from exactly one description.

    Coordinates the path does not move are held at the seed configuration's pose, unless
    ``hold`` sets them (:func:`pkmtorque.paths.hold_values`).

    Args:
        mech: the mechanism.
        circle: ``[cx, cy, r]``: a circle in the first two task coordinates [m].
        waypoints: (K, m) poses, or (K, 2) values of the first two task coordinates (the
            others held) [m, rad].
        csv: a CSV file of poses (:func:`pkmtorque.paths.read_csv`).
        samples: number of samples (circle: default 360, one per degree; waypoints: default
            200); not for a CSV file.
        hold: task coordinate -> value (or ``NAME=VALUE`` strings) for the held coordinates.
        start: angle of the circle's first sample [rad].

    Returns:
        The :class:`pkmtorque.paths.Path` and a JSON-ready description of it
        (``kind``, ``samples``, ``description``, and ``center``/``radius``, ``waypoints`` or
        ``file``, and ``hold``).

    Raises:
        InputError: none or several path descriptions, bad values, ``samples`` with a CSV.
    """
    given = [
        k for k, v in (("circle", circle), ("waypoints", waypoints), ("csv", csv)) if v is not None
    ]
    if len(given) != 1:
        what = "none" if not given else " and ".join(given)
        raise InputError(f"path: give exactly one of circle, waypoints or csv (got {what})")
    task = mech.task
    held = _paths.hold_values(task, mech.pose(mech.q0), hold)
    _check_hold(task, _paths.parse_hold(hold), circle, waypoints, csv)
    info: dict[str, Any] = {"kind": given[0]}
    if circle is not None:
        c = np.array(_number_list(circle, "circle"), dtype=float)
        if c.shape != (3,):
            raise InputError(f"circle: expected [cx, cy, r] (3 numbers), got {c.size}")
        n = CIRCLE_SAMPLES if samples is None else samples
        path = _paths.circle(c[:2], float(c[2]), n, task, hold=held, start=start)
        info.update(center=[float(c[0]), float(c[1])], radius=float(c[2]), start=float(start))
    elif waypoints is not None:
        pts = _waypoint_array(waypoints, task, held)
        n = WAYPOINT_SAMPLES if samples is None else samples
        path = _paths.waypoints(pts, n, task)
        info.update(waypoints=pts.tolist())
    else:
        if samples is not None:
            raise InputError("samples: a CSV path has one sample per row; do not give samples")
        path = _paths.read_csv(csv, task)
        info.update(file=str(csv))
    info.update(
        samples=len(path),
        hold={t: held[t] for t in task[2:]} if len(task) > 2 else {},
        description=path.describe(),
    )
    return path, info


def _check_hold(task, overrides: dict[str, float], circle, waypoints, csv) -> None:
    """A held value must be one the path does not set itself (it would be ignored)."""
    if not overrides:
        return
    if circle is not None:
        moved = task[:2]
        why = f"the circle moves {task[0]} and {task[1]}"
    elif waypoints is not None:
        width = np.shape(waypoints)[1] if np.ndim(waypoints) == 2 else len(task)
        if width == len(task):
            moved = task
            why = f"full-pose waypoints give {', '.join(task)}"
        else:
            moved = task[:2]
            why = f"the waypoints give {task[0]} and {task[1]}"
    else:
        moved = task
        why = f"the CSV file gives {', '.join(task)}"
    for name in overrides:
        if name in moved:
            free = [t for t in task if t not in moved]
            hint = (
                f"hold only {', '.join(free)}"
                if free
                else "the path sets every coordinate: leave --hold out"
            )
            raise InputError(f"--hold {name}: {why}; {hint}")


def _number_list(value: Any, what: str) -> list[float]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence | np.ndarray):
        raise InputError(f"{what}: expected a list of numbers, got {value!r}")
    out = []
    for v in value:
        if isinstance(v, bool):
            raise InputError(f"{what}: expected numbers, got {v!r}")
        try:
            f = float(v)
        except (TypeError, ValueError):
            raise InputError(f"{what}: expected numbers, got {v!r}") from None
        if not math.isfinite(f):
            raise InputError(f"{what}: NaN or infinite value {v!r}")
        out.append(f)
    return out


def _waypoint_array(points: Any, task: tuple[str, ...], held: dict[str, float]) -> np.ndarray:
    try:
        pts = np.array(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError("waypoints: expected rows of numbers of equal length") from None
    m = len(task)
    if pts.ndim != 2 or pts.shape[1] not in {2, m} or pts.shape[0] < 2:
        want = f"{m}" if m == 2 else f"{m} ({', '.join(task)}) or 2 ({task[0]}, {task[1]})"
        raise InputError(
            f"waypoints: expected at least 2 waypoints of {want} values each, got shape {pts.shape}"
        )
    if not np.all(np.isfinite(pts)):
        raise InputError("waypoints: NaN or infinite values")
    if pts.shape[1] == 2 and m > 2:
        full = np.tile([held[t] for t in task], (len(pts), 1))
        full[:, :2] = pts
        pts = full
    return pts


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


# ---------------------------------------------------------------------------------- results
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
            scale = max(1.0, float(np.abs(self.wrench).max()))
            if r > 1e-8 * scale:
                problems.append(f"{m}: residual {r:.3g} of j tau = w")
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
        }
        if self.lower is not None:
            out["feasible"] = {m: v for m, v in self.feasible.items()}
            out["limits"] = {
                a: [float(lo), float(hi)]
                for a, lo, hi in zip(self.actuated, self.lower, self.upper)
            }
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
    """Path IK and j in chunks (progress between them); returns q, j, sigma_min,
    sigma_task, flags."""
    from .kinematics import track

    n = len(poses)
    chunk = max(MIN_CHUNK, math.ceil(n / 20))
    parts = []
    q_last = q0
    for a in range(0, n, chunk):
        res = track(mech, poses[a : a + chunk], q_last)
        parts.append(res)
        q_last = res.q[-1]
        if progress is not None:
            progress(label, min(a + chunk, n), n)
    act = [p.actuation for p in parts]
    return (
        np.concatenate([p.q for p in parts]),
        np.concatenate([a.j for a in act]),
        np.concatenate([np.atleast_1d(a.sigma_min) for a in act]),
        np.concatenate([np.atleast_1d(a.sigma_task) for a in act]),
        np.concatenate([np.atleast_1d(a.singular) for a in act]),
    )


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
) -> PathStudy:
    """Follow a path and distribute the wrench with every method at every sample.

    The path is tracked by continuation from ``q0`` (default: the seed configuration), which
    fixes the working mode; every method then runs once on the whole batch of actuation
    matrices. Where a method needing the non-redundant square sub-matrix (``nonredundant``,
    ``nullspace``) meets a singular one somewhere on the path, it is left out and the reason
    recorded in :attr:`PathStudy.skipped`. The mechanism's ``limits`` (``mech.bounds()``) are
    passed to every method: ``minmax`` enforces them, the others report ``feasible``.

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

    Returns:
        The :class:`PathStudy`.

    Raises:
        InputError / ShapeError / NameNotFound: bad wrench, path or method names.
        KinematicsError: a pose is unreachable (or the path jumps working mode).
        SingularityError: the path meets a singularity of the mechanism, or every method
            asked for is undefined on it.
    """
    from .actuation import singularity_error

    mech.require_end_effector()
    methods = check_methods(methods)
    p = _as_path(mech, path)
    w = _wrench(mech, wrench, len(p))
    info = (
        dict(info)
        if info is not None
        else {"kind": p.kind, "samples": len(p), "description": p.describe()}
    )
    pre = f"{label}: " if label else ""
    q, j, smin, stask, flags = _track(mech, p.poses, progress, f"{pre}path IK", q0)
    bad = np.flatnonzero(flags != "")
    if bad.size:
        k = int(bad[0])
        raise singularity_error(str(flags[k]), float(smin[k]), float(stask[k]), k)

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
    )
    distribute = _distribution().distribute
    for k, method in enumerate(methods):
        try:
            d = distribute(
                j,
                w,
                method,
                lower=lo if bounded else None,
                upper=hi if bounded else None,
                actuated=list(mech.actuated),
            )
        except SingularityError as exc:
            if method in SQUARE_METHODS and exc.kind == "square":
                st.skipped[method] = str(exc).split(". ")[0]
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
    if not st.tau:
        reasons = "; ".join(f"{m}: {r}" for m, r in st.skipped.items())
        raise SingularityError(
            f"no method asked for is defined on this path ({reasons}); "
            "minmax and minnorm need no square sub-matrix",
            "square",
            0.0,
        )
    return st


# ---------------------------------------------------------------------------------- study spec
@dataclass
class StudySpec:
    """A validated ``study:`` mapping.

    Attributes:
        name: the case's short name (``"2-RRR"``).
        table: the paper's table it reproduces (``"II"``, ``"III"``), or ``""``.
        path: ``{"circle": [...]}``, ``{"waypoints": [...]}`` or ``{"csv": file}``.
        samples: samples of the path (``None``: the default of its kind).
        start: angle of a circle's first sample [rad].
        hold: task coordinate -> value for the coordinates the path does not move.
        wrench: (m,) end-effector wrench [N, N·m].
        methods: methods to compare.
        paper: method -> the paper's peak [N·mm] (display units of :func:`effort_unit`).
        rate_reference: the method whose peak is 100 % in the rates.
    """

    name: str
    table: str
    path: dict[str, Any]
    samples: int | None
    start: float
    hold: dict[str, float]
    wrench: np.ndarray
    methods: tuple[str, ...]
    paper: dict[str, float]
    rate_reference: str

    def build_path(self, mech) -> tuple[_paths.Path, dict[str, Any]]:
        """The study's path (see :func:`make_path`)."""
        return make_path(mech, samples=self.samples, hold=self.hold, start=self.start, **self.path)


def study_spec(mech) -> StudySpec:
    """Validate the mechanism's ``study:`` mapping (``mech.spec.study``).

    Keys (:data:`STUDY_KEYS`): exactly one of ``circle: [cx, cy, r]`` [m], ``waypoints``
    ((K, m) or (K, 2) poses) or ``csv`` (a file beside the YAML); ``wrench`` (m values in the
    order of ``mech.wrench_components``) [N, N·m]; optional ``samples``, ``start`` [rad],
    ``hold`` (coordinate -> value), ``methods`` (default nonredundant, minnorm, minmax),
    ``paper`` (method -> peak in the display unit, N·mm for revolute actuators),
    ``rate_reference`` (default minmax), ``name``, ``table``.

    Raises:
        InputError (MechanismFileError, with the file and line): no study, an unknown key
            (listing the valid ones), a missing or malformed value.
    """
    spec = mech.spec
    raw = spec.study if spec is not None else None

    def err(key: str, message: str) -> InputError:
        if spec is not None and spec.path is not None:
            return spec.error(key, message)
        return InputError(f"{key}: {message}")

    if not raw:
        raise err(
            "study",
            "the mechanism has no study: add a study: mapping (path and "
            f"wrench) to its YAML (keys: {', '.join(STUDY_KEYS)})",
        )
    for key in raw:
        if key not in STUDY_KEYS:
            raise err(f"study.{key}", f"unknown key '{key}' ({format_choices(key, STUDY_KEYS)})")
    given = [k for k in PATH_KEYS if k in raw]
    if len(given) != 1:
        raise err(
            "study",
            f"give exactly one of {', '.join(PATH_KEYS)} "
            f"(got {', '.join(given) if given else 'none'})",
        )
    kind = given[0]
    value = raw[kind]
    try:
        if kind == "circle":
            c = _number_list(value, "circle")
            if len(c) != 3 or c[2] <= 0:
                raise InputError(f"expected [cx, cy, r] with r > 0 [m], got {value!r}")
            pathdesc: dict[str, Any] = {"circle": c}
        elif kind == "waypoints":
            pathdesc = {
                "waypoints": _waypoint_array(
                    value, mech.task, _paths.hold_values(mech.task, mech.pose(mech.q0))
                )
            }
        else:
            if not isinstance(value, str) or not value:
                raise InputError(f"expected a file name, got {value!r}")
            f = FilePath(value)
            if not f.is_absolute() and spec is not None and spec.path is not None:
                f = FilePath(spec.path).parent / f
            pathdesc = {"csv": str(f)}
    except InputError as exc:
        raise err(f"study.{kind}", str(exc).removeprefix(f"{kind}: ")) from None

    samples = raw.get("samples")
    if samples is not None and (
        isinstance(samples, bool) or not isinstance(samples, int) or samples < 2
    ):
        raise err("study.samples", f"expected an integer >= 2, got {samples!r}")
    start = raw.get("start", 0.0)
    if isinstance(start, bool) or not isinstance(start, int | float) or not math.isfinite(start):
        raise err("study.start", f"expected an angle [rad], got {start!r}")
    hold_raw = raw.get("hold") or {}
    if not isinstance(hold_raw, dict):
        raise err("study.hold", f"expected a mapping coordinate -> value, got {hold_raw!r}")
    try:
        hold = _paths.hold_values(mech.task, mech.pose(mech.q0), hold_raw)
    except InputError as exc:
        raise err("study.hold", str(exc)) from None
    hold = {k: hold[k] for k in hold_raw}
    if "wrench" not in raw:
        raise err(
            "study",
            f"missing key 'wrench' ({len(mech.task)} values: {', '.join(mech.wrench_components)})",
        )
    try:
        w = np.array(_number_list(raw["wrench"], "wrench"))
    except InputError as exc:
        raise err("study.wrench", str(exc).removeprefix("wrench: ")) from None
    if w.shape != (len(mech.task),):
        raise err(
            "study.wrench",
            f"expected {len(mech.task)} values ({', '.join(mech.wrench_components)}), got {w.size}",
        )
    try:
        methods = check_methods(raw.get("methods", DEFAULT_METHODS))
    except InputError as exc:
        raise err("study.methods", str(exc).removeprefix("methods: ")) from None
    paper_raw = raw.get("paper") or {}
    if not isinstance(paper_raw, dict):
        raise err("study.paper", f"expected a mapping method -> value, got {paper_raw!r}")
    paper = {}
    for m, v in paper_raw.items():
        if m not in methods:
            raise err(
                f"study.paper.{m}",
                f"'{m}' is not one of the study's methods ({format_choices(m, methods)})",
            )
        if isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
            raise err(f"study.paper.{m}", f"expected a positive peak, got {v!r}")
        paper[str(m)] = float(v)
    ref = raw.get("rate_reference", "minmax" if "minmax" in methods else methods[0])
    if ref not in methods:
        raise err(
            "study.rate_reference",
            f"'{ref}' is not one of the study's methods ({format_choices(str(ref), methods)})",
        )
    name = str(raw.get("name") or (mech.name.split(" (")[0] if mech.name else "study"))
    return StudySpec(
        name,
        str(raw.get("table", "")),
        pathdesc,
        samples,
        float(start),
        hold,
        w,
        methods,
        paper,
        str(ref),
    )


# ---------------------------------------------------------------------------------- cases
@dataclass
class CaseResult:
    """One case study: our peaks beside the paper's.

    Attributes:
        key: the bundled mechanism's name (``"2rrr"``).
        name: the case's name (``"2-RRR"``).
        spec: the validated study.
        study: the :class:`PathStudy`.
        scale: factor from SI efforts to the display unit (1000 for N·m -> N·mm).
        unit: the display unit of ``paper`` and of the tables (``"N·mm"``).
        rates: method -> our peak in % of the reference method's.
        paper_rates: method -> the paper's, in % of its reference.
        seconds: wall time of the run [s].
    """

    key: str
    name: str
    spec: StudySpec
    study: PathStudy
    scale: float
    unit: str
    rates: dict[str, float]
    paper_rates: dict[str, float]
    seconds: float = 0.0

    @property
    def paper(self) -> dict[str, float]:
        """Method -> the paper's peak [display unit, N·mm]."""
        return self.spec.paper

    @property
    def table(self) -> str:
        return self.spec.table

    @property
    def rate_reference(self) -> str:
        return self.spec.rate_reference

    def ours(self) -> dict[str, float]:
        """Method -> our peak in the display unit (N·mm)."""
        return {m: v * self.scale for m, v in self.study.max_abs.items()}

    def to_json(self) -> dict[str, Any]:
        """JSON-ready: ``max_abs`` in SI (N·m), ``paper`` in the display unit (N·mm)."""
        st = self.study
        return {
            "name": self.name,
            "key": self.key,
            "table": self.table,
            "max_abs": {m: float(v) for m, v in st.max_abs.items()},
            "paper": dict(self.paper),
            "rates": dict(self.rates),
            "paper_rates": dict(self.paper_rates),
            "rate_reference": self.rate_reference,
            "peaks": {m: dict(zip(st.actuated, map(float, p))) for m, p in st.peaks.items()},
            "skipped": dict(st.skipped),
            "path": st.info,
            "wrench": st.wrench.tolist(),
            "wrench_components": list(st.wrench_components),
            "actuated": list(st.actuated),
            "task": list(st.task),
            "samples": st.samples,
            "units": {"max_abs": st.unit, "paper": self.unit, "rates": "%"},
        }


class Reproduction(list):
    """The list of :class:`CaseResult` of :func:`reproduce`, with :meth:`to_json`."""

    def to_json(self) -> dict[str, Any]:
        """``{"cases": [case.to_json(), ...]}``."""
        return {"cases": [c.to_json() for c in self]}


def run_case(mech, progress: Progress | None = None, *, key: str = "") -> CaseResult:
    """Run the study described by the mechanism's ``study:`` mapping.

    Args:
        mech: a mechanism whose YAML has a ``study:`` mapping (the bundled 2rrr, 3rrr, 4rrr).
        progress: optional ``progress(label, done, total)`` callback.
        key: a short name for the case (default: the YAML file's stem).

    Raises:
        InputError: no or a malformed ``study:``; the errors of :func:`run_path`.
    """
    t0 = time.perf_counter()
    spec = study_spec(mech)
    path, info = spec.build_path(mech)
    st = run_path(mech, path, spec.wrench, spec.methods, progress, info=info, label=spec.name)
    _, scale, unit = effort_unit(mech)
    ref = spec.rate_reference
    rates = st.rates(ref) if ref in st.max_abs else {}
    paper_rates = (
        {m: 100.0 * v / spec.paper[ref] for m, v in spec.paper.items()} if ref in spec.paper else {}
    )
    if not key:
        key = FilePath(mech.spec.path).stem if mech.spec is not None and mech.spec.path else ""
    return CaseResult(
        key, spec.name, spec, st, scale, unit, rates, paper_rates, time.perf_counter() - t0
    )


def reproduce(names: Iterable[str] | str = CASES, progress: Progress | None = None) -> Reproduction:
    """Run the paper's case studies (bundled mechanisms with a ``study:`` mapping).

    Args:
        names: bundled names or YAML files (default ``2rrr``, ``3rrr``, ``4rrr``), or a
            comma-separated string.
        progress: optional ``progress(label, done, total)`` callback.

    Returns:
        A :class:`Reproduction` (a list of :class:`CaseResult`, with ``to_json()``).
    """
    from .mechanism import load

    if isinstance(names, str):
        names = [s.strip() for s in names.split(",") if s.strip()]
    names = list(dict.fromkeys(names))
    if not names:
        raise InputError("cases: give at least one case (valid: " + ", ".join(CASES) + ")")
    out = Reproduction()
    for name in names:
        mech = load(name)
        out.append(run_case(mech, progress, key=FilePath(str(name)).stem))
    return out


# ---------------------------------------------------------------------------------- Fig. 4
@dataclass
class CProfile:
    """The paper's Fig. 4 at one pose: tau(c) = tau_p + c tau_n for r = 1.

    ``tau_p`` solves the square system with the dropped actuator idle (Eq. (4), (10));
    ``tau_n`` spans the null space of j, scaled so that its dropped entry is 1: then ``c`` is
    the dropped actuator's effort [N·m or N]. The optimum is the vertex where the upper
    envelope max_i |tau_i(c)| is lowest (an intersection of two of the lines).

    Attributes:
        c: (K,) coefficients [N·m or N].
        tau: (K, n) efforts tau_p + c tau_n.
        tau_p: (n,) particular solution; tau_n: (n,) null vector.
        drop: index of the dropped actuator.
        c_star: the optimal coefficient; t_star: the optimal peak max_i |tau_i(c*)|.
        active: indices of the actuators whose |tau_i| meet at the vertex.
        tau_star: (n,) the optimal efforts.
    """

    c: np.ndarray
    tau: np.ndarray
    tau_p: np.ndarray
    tau_n: np.ndarray
    drop: int
    c_star: float
    t_star: float
    active: tuple[int, ...]

    @property
    def tau_star(self) -> np.ndarray:
        return self.tau_p + self.c_star * self.tau_n


def c_profile(
    j: Any, w: Any, *, drop: int | None = None, span: float | None = None, num: int = 401
) -> CProfile:
    """tau(c) lines and their optimal vertex at one pose (the paper's Fig. 4, r = 1 only).

    Args:
        j: (m, m + 1) actuation matrix.
        w: (m,) wrench [N, N·m].
        drop: the actuator set idle in the particular solution (default the last, as in the
            paper).
        span: half-width of the c range about c* [N·m or N] (default 2.5 t*).
        num: number of c values.

    Raises:
        ShapeError: j not (m, m + 1), or w not (m,).
        InputError: redundancy r != 1 (only r = 1 has a scalar c).
        SingularityError: the square sub-matrix without ``drop`` is singular.
    """
    j = np.asarray(j, dtype=float)
    w = np.asarray(w, dtype=float)
    if j.ndim != 2:
        raise ShapeError(f"j: expected an (m, n) matrix, got shape {j.shape}")
    m, n = j.shape
    if n - m != 1:
        raise InputError(
            f"c profile: redundancy r = n - m = {n - m}; only r = 1 has a scalar "
            "coefficient c (the paper's Fig. 4)"
        )
    if w.shape != (m,):
        raise ShapeError(f"w: expected {m} values, got shape {w.shape}")
    if not (np.all(np.isfinite(j)) and np.all(np.isfinite(w))):
        raise ShapeError("j, w: NaN or infinite values")
    d = n - 1 if drop is None else int(drop)
    if not 0 <= d < n:
        raise InputError(f"drop: expected an actuator index in 0..{n - 1}, got {drop}")
    keep = [i for i in range(n) if i != d]
    sq = j[:, keep]
    sv = np.linalg.svd(sq, compute_uv=False)
    if not sv[-1] > 1e-12 * sv[0]:
        raise SingularityError(
            f"c profile: the square sub-matrix without actuator {d} is "
            "singular: no particular solution",
            "square",
            float(sv[-1]),
        )
    tau_p = np.zeros(n)
    tau_p[keep] = np.linalg.solve(sq, w)
    tau_n = np.zeros(n)
    tau_n[keep] = np.linalg.solve(sq, -j[:, d])
    tau_n[d] = 1.0

    # vertex search: the envelope max_i |p_i + c n_i| is convex and piecewise linear; its
    # minimum is where two of the lines +-(p_i + c n_i) cross (or where one crosses zero)
    cands = [-tau_p[i] / tau_n[i] for i in range(n) if tau_n[i] != 0]
    for i in range(n):
        for k in range(i + 1, n):
            for s in (1.0, -1.0):
                den = tau_n[i] - s * tau_n[k]
                if den != 0:
                    cands.append((s * tau_p[k] - tau_p[i]) / den)
    cands = np.array(cands)
    env = np.abs(tau_p[None] + cands[:, None] * tau_n[None]).max(axis=1)
    best = int(np.argmin(env))
    c_star, t_star = float(cands[best]), float(env[best])
    vals = np.abs(tau_p + c_star * tau_n)
    active = tuple(int(i) for i in np.flatnonzero(vals >= t_star * (1 - 1e-9)))
    half = 2.5 * t_star if span is None else float(span)
    if not half > 0:
        half = 1.0
    c = np.linspace(c_star - half, c_star + half, int(num))
    tau = tau_p[None] + c[:, None] * tau_n[None]
    return CProfile(c, tau, tau_p, tau_n, d, c_star, t_star, active)
