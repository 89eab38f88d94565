"""Singularities between the samples of a path: found, located, reported.

A path sampled at N poses may step over a singularity that no sample lands on: the peak
torques it reports then depend on how close the nearest sample happens to fall (a 4-RPR path
through its actuation singularity at rz = 0 reports 433 N with 50 samples, 8,830 N with 1000).
Two signs give such a crossing away:

- the determinant of a square j (no redundancy) changes sign between two samples: the
  crossing is located by bisection on the path parameter;
- a singular value (``sigma_min`` of j, or ``sigma_task`` of J_e G) has a local minimum at a
  sample, well below the path's largest value: a redundant j loses rank without any sign
  change, so the minimum is refined by golden-section search over the two neighbouring
  segments.

Either is then a singularity when, at the located point, the singular value is below the
mechanism's ``singular_tol`` relative to its scale. Points between samples are solved by
continuation from the nearest sample (the working mode is kept), the pose interpolated
linearly between the samples (angles the short way round).

Samples whose ``sigma_min`` falls below :data:`NEAR_FRACTION` of its largest value along the
path are near-singular: the result lists them (:attr:`PathResult.near_singular`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..errors import KinematicsError
from .continuation import ik
from .system import wrap_angles

if TYPE_CHECKING:  # annotations only: no import at run time
    from ..actuation import Actuation
    from ..mechanism import Mechanism

__all__ = ["Crossing", "crossings", "near_singular", "NEAR_FRACTION", "DIP_FRACTION"]

#: samples with sigma_min below this fraction of its path maximum are near-singular
NEAR_FRACTION = 0.02
#: local minima of a singular value below this fraction of its path maximum are refined
DIP_FRACTION = 0.1
_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class Crossing:
    """A singularity between two samples of a path.

    Attributes:
        kind: ``"actuation"`` (j loses rank) or ``"task"`` (J_e G loses rank).
        segment: the samples (k, k + 1) it lies between.
        parameter: where: the path parameter (sample index, fractional) of the located point.
        sigma: the singular value there.
    """

    kind: str
    segment: tuple[int, int]
    parameter: float
    sigma: float

    def describe(self) -> str:
        """A phrase for messages: ``'an actuation singularity between samples 24 and 25'``."""
        what = "an actuation" if self.kind == "actuation" else "a task"
        a, b = self.segment
        return (
            f"{what} singularity between samples {a} and {b} (at parameter "
            f"{self.parameter:.4f}, sigma_min = {self.sigma:.3g})"
        )


class _Probe:
    """Singular values at fractional path parameters, solved from the nearest sample."""

    def __init__(self, mech: Mechanism, poses: np.ndarray, qs: np.ndarray):
        self.mech, self.poses, self.qs = mech, poses, qs
        self.wraps = mech.task_map.wraps

    def pose(self, s: float) -> np.ndarray:
        k = int(np.clip(np.floor(s), 0, len(self.poses) - 2))
        t = s - k
        a, b = self.poses[k], self.poses[k + 1]
        return a + t * wrap_angles(b - a, self.wraps)

    def at(self, s: float):
        """(sigma_min, sigma_task, det j or None) at parameter s; None where unreachable."""
        k = int(np.clip(np.rint(s), 0, len(self.qs) - 1))
        try:
            q = ik(self.mech, self.pose(s), self.qs[k])
        except KinematicsError:
            return None
        jc, je = self.mech.jacobians(q)
        act = self.mech.actuation_from_jacobians(jc[None], je[None], route="svd")
        j = act.j[0]
        square = j.shape[0] == j.shape[1] and np.all(np.isfinite(j))
        det = float(np.linalg.det(j)) if square else None
        return float(act.sigma_min[0]), float(act.sigma_task[0]), det


def near_singular(act: Actuation, fraction: float = NEAR_FRACTION) -> np.ndarray:
    """Indices of the samples whose sigma_min is below ``fraction`` of its path maximum."""
    sig = np.asarray(act.sigma_min, dtype=float)
    top = float(np.nanmax(sig)) if sig.size else 0.0
    return np.flatnonzero(~(sig >= fraction * top)) if top > 0 else np.zeros(0, int)


def crossings(mech: Mechanism, poses: np.ndarray, qs: np.ndarray, act: Actuation) -> list[Crossing]:
    """The singularities between the samples of a tracked path (see the module docstring).

    Args:
        mech: the mechanism.
        poses: (N, m) the path's poses.
        qs: (N, nq) the configurations there.
        act: the actuation at the samples.
    """
    n = len(qs)
    if n < 2:
        return []
    probe = _Probe(mech, poses, qs)
    tol = mech.singular_tol
    out: list[Crossing] = []
    regular = np.asarray(act.singular) == ""
    j = np.asarray(act.j)
    if j.shape[1] == j.shape[2]:  # square j: a sign change of its determinant
        det = np.full(n, np.nan)
        det[regular] = np.linalg.det(j[regular])
        flips = np.flatnonzero(regular[:-1] & regular[1:] & (np.sign(det[:-1]) != np.sign(det[1:])))
        for k in flips:
            found = _bisect(probe, k, det[k])
            if found is not None:
                out.append(Crossing("actuation", (int(k), int(k) + 1), *found))
    for kind, values in (("actuation", act.sigma_min), ("task", act.sigma_task)):
        sig = np.asarray(values, dtype=float)
        top = float(np.nanmax(sig[regular])) if regular.any() else 0.0
        if not top > 0:
            continue
        for k in range(1, n - 1):
            if not (regular[k - 1] and regular[k] and regular[k + 1]):
                continue
            if not (sig[k] <= sig[k - 1] and sig[k] <= sig[k + 1] and sig[k] < DIP_FRACTION * top):
                continue
            if any(c.kind == kind and k - 1 <= c.parameter <= k + 1 for c in out):
                continue  # located already (a determinant flip)
            s, value = _golden(probe, k - 1.0, k + 1.0, 0 if kind == "actuation" else 1)
            if value is not None and value <= tol * top:
                seg = (int(np.floor(s)), int(np.floor(s)) + 1)
                out.append(Crossing(kind, seg, float(s), float(value)))
    return sorted(out, key=lambda c: c.parameter)


def _bisect(probe: _Probe, k: int, det_k: float, steps: int = 40):
    """Locate a sign change of det(j) in [k, k + 1]: (parameter, sigma_min there)."""
    lo, hi = float(k), float(k) + 1.0
    sign_lo = np.sign(det_k)
    best = None
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        got = probe.at(mid)
        if got is None or got[2] is None:
            return None
        best = (float(mid), float(got[0]))
        if np.sign(got[2]) == sign_lo:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-9:
            break
    return best


def _golden(probe: _Probe, a: float, b: float, which: int, steps: int = 40):
    """The minimum of a singular value over [a, b]: (parameter, value)."""
    c, d = b - _GOLDEN * (b - a), a + _GOLDEN * (b - a)
    fc, fd = probe.at(c), probe.at(d)
    if fc is None or fd is None:
        return a, None
    fc, fd = fc[which], fd[which]
    for _ in range(steps):
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - _GOLDEN * (b - a)
            got = probe.at(c)
            if got is None:
                return c, None
            fc = got[which]
        else:
            a, c, fc = c, d, fd
            d = a + _GOLDEN * (b - a)
            got = probe.at(d)
            if got is None:
                return d, None
            fd = got[which]
        if b - a < 1e-7:
            break
    return (c, fc) if fc < fd else (d, fd)
