"""Actuator sizing: the rating each actuator needs to hold a load over a path or a region.

For a distribution method, an actuator's *peak* rating is ``max_k |tau_ik|`` over the samples
k of the path or region and its *RMS* rating ``sqrt(mean_k tau_ik^2)`` (equal weights: a path
sampled uniformly in time; the thermal rating of a motor that holds the load while moving at
constant speed). The *smallest uniform rating* is the smallest U with ``|tau_i| <= U`` for
every actuator at every sample for some distribution: at each sample that is possible exactly
when the min-max peak ``t*_k <= U``, so U = max_k t*_k, the min-max peak over the region. With
weights ``s_i`` (the motors' relative sizes) it is the smallest common scale ``lam`` with
``|tau_i| <= lam s_i`` everywhere: ``lam = max_k`` of the weighted min-max optimum.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import distribution
from ..errors import InputError, NameNotFound, SingularityError

__all__ = [
    "Sizing",
    "size_actuators",
    "sizing_from_efforts",
    "uniform_rating",
    "check_methods",
    "effort_unit",
]


@dataclass
class Sizing:
    """Ratings per actuator and per method over a path or region.

    Attributes:
        actuated: the actuator names (order of every per-actuator array).
        methods: the methods with ratings, in order.
        peak: method -> (n,) ``max_k |tau_ik|`` [N·m or N].
        rms: method -> (n,) ``sqrt(mean_k tau_ik^2)`` [N·m or N].
        max_abs: method -> the peak over the actuators and samples [N·m or N].
        peak_sample: method -> the sample where ``max_abs`` is reached.
        skipped: method -> why it has no ratings (a singular square sub-matrix).
        uniform_rating: the smallest common rating (times ``weights``, when given) that
            holds the load at every sample [N·m or N]; ``None`` if not computed.
        weights: (n,) the relative ratings ``uniform_rating`` scales, or ``None`` (all 1).
        samples: the number of samples.
    """

    actuated: tuple[str, ...]
    methods: tuple[str, ...]
    peak: dict[str, np.ndarray] = field(default_factory=dict)
    rms: dict[str, np.ndarray] = field(default_factory=dict)
    max_abs: dict[str, float] = field(default_factory=dict)
    peak_sample: dict[str, int] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    uniform_rating: float | None = None
    weights: np.ndarray | None = None
    samples: int = 0

    @property
    def ratings(self) -> np.ndarray | None:
        """(n,) the uniform rating per actuator (``uniform_rating * weights``)."""
        if self.uniform_rating is None:
            return None
        w = np.ones(len(self.actuated)) if self.weights is None else self.weights
        return self.uniform_rating * w

    def check(self, rtol: float = 1e-9) -> list[str]:
        """Self-check: no method holds the load with a smaller uniform rating than the
        smallest one; RMS never exceeds peak. Returns the problems found."""
        problems = []
        w = np.ones(len(self.actuated)) if self.weights is None else self.weights
        for m in self.peak:
            if np.any(self.rms[m] > self.peak[m] * (1 + rtol) + 1e-300):
                problems.append(f"{m}: an RMS rating exceeds its peak")
            if self.uniform_rating is not None:
                need = float(np.max(self.peak[m] / w))
                if need < self.uniform_rating * (1 - rtol):
                    problems.append(
                        f"{m} holds the load with a uniform rating {need!r}, below the "
                        f"smallest one {self.uniform_rating!r}"
                    )
        return problems

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (SI units)."""
        return {
            "actuated": list(self.actuated),
            "samples": self.samples,
            "uniform_rating": self.uniform_rating,
            "weights": None if self.weights is None else self.weights.tolist(),
            "ratings": None
            if self.ratings is None
            else dict(zip(self.actuated, self.ratings.tolist())),
            "methods": {
                m: {
                    "max_abs": self.max_abs[m],
                    "peak_sample": self.peak_sample[m],
                    "peak": dict(zip(self.actuated, self.peak[m].tolist())),
                    "rms": dict(zip(self.actuated, self.rms[m].tolist())),
                }
                for m in self.methods
                if m in self.peak
            },
            "skipped": dict(self.skipped),
        }


def _ratings(sz: Sizing, method: str, tau: np.ndarray) -> None:
    absr = np.abs(tau)
    row = absr.max(axis=1)
    sz.peak[method] = absr.max(axis=0)
    sz.rms[method] = np.sqrt(np.mean(tau**2, axis=0))
    sz.peak_sample[method] = int(np.argmax(row))
    sz.max_abs[method] = float(row.max())


def _weights(weights: Any, n: int) -> np.ndarray | None:
    if weights is None:
        return None
    w = np.asarray(weights, dtype=float)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or not np.all(w > 0):
        raise InputError(f"expected {n} positive finite weights, got {weights!r}", key="weights")
    return w


def uniform_rating(j: Any, wrench: Any, weights: Any = None) -> float:
    """The smallest common rating (scale of ``weights``) holding the wrench at every sample.

    Args:
        j: (N, m, n) actuation matrices over the path or region.
        wrench: (m,) or (N, m) the load [N, N·m].
        weights: (n,) relative ratings, or ``None`` (all equal).

    Returns:
        ``max_k`` of the (weighted) min-max optimum [N·m or N].
    """
    j = np.asarray(j, dtype=float)
    w = _weights(weights, j.shape[-1])
    d = distribution.distribute(j, wrench, "minmax", weights=w)
    return float(np.max(d.objective))


def size_actuators(
    j: Any,
    wrench: Any,
    methods: Iterable[str] | str = ("minmax",),
    *,
    weights: Any = None,
    actuated: Sequence[str] | None = None,
) -> Sizing:
    """Ratings per actuator and per method over N samples (a path or a region).

    Args:
        j: (N, m, n) actuation matrices (regular).
        wrench: (m,) or (N, m) the load [N, N·m].
        methods: distribution methods (names of ``pkmtorque.distribution.METHODS``).
        weights: (n,) relative ratings for :attr:`Sizing.uniform_rating`.
        actuated: the n actuator names.

    Returns:
        The :class:`Sizing`; methods needing a square sub-matrix that is singular somewhere
        are in ``skipped``.

    Raises:
        SingularityError: j rank-deficient at a sample (``index`` names it).
    """
    j = np.asarray(j, dtype=float)
    if j.ndim != 3 or len(j) == 0:
        raise InputError(f"expected (N, m, n) actuation matrices, got shape {j.shape}", key="j")
    methods = check_methods(methods)
    names = (
        tuple(actuated) if actuated is not None else tuple(f"tau[{i}]" for i in range(j.shape[2]))
    )
    sz = Sizing(names, methods, weights=_weights(weights, j.shape[2]), samples=len(j))
    for m in methods:
        out = _distribute(j, wrench, m, list(names))
        if isinstance(out, str):
            sz.skipped[m] = out
        else:
            _ratings(sz, m, out)
    if sz.weights is None and "minmax" in sz.max_abs:
        sz.uniform_rating = sz.max_abs["minmax"]
    else:
        sz.uniform_rating = uniform_rating(j, wrench, sz.weights)
    return sz


def check_methods(methods: Iterable[str] | str) -> tuple[str, ...]:
    """Method names (a list or a comma-separated string), checked against the registry.

    Raises:
        NameNotFound: an unknown name (lists :data:`pkmtorque.distribution.METHODS`).
        InputError: none, an empty name, or one given twice (key ``methods``).
    """
    if isinstance(methods, str):
        parts = [s.strip() for s in methods.split(",")]
        if any(not p for p in parts):
            raise InputError(f"an empty method name in '{methods}'", key="methods")
        methods = parts
    given = [str(m) for m in methods]
    if not given:
        raise InputError("give at least one distribution method", key="methods")
    for k, m in enumerate(given):
        if m not in distribution.METHODS:
            raise NameNotFound("method", m, list(distribution.METHODS), key="methods")
        if m in given[:k]:
            raise InputError(f"'{m}' is given twice", key="methods", value=m)
    return tuple(given)


def sizing_from_efforts(
    tau: Mapping[str, Any],
    actuated: Sequence[str],
    uniform: float | None = None,
    *,
    weights: Any = None,
    skipped: Mapping[str, str] | None = None,
) -> Sizing:
    """Ratings from efforts already distributed (a path study's ``tau``).

    Args:
        tau: method -> (N, n) efforts [N·m or N].
        actuated: the n actuator names.
        uniform: the smallest uniform rating, when known (the min-max peak over the path).
        weights: the relative ratings ``uniform`` scales.
        skipped: method -> why it has no efforts.
    """
    methods = tuple(tau)
    sz = Sizing(
        tuple(actuated),
        methods,
        skipped=dict(skipped or {}),
        weights=_weights(weights, len(actuated)),
        uniform_rating=uniform,
    )
    for m, t in tau.items():
        t = np.asarray(t, dtype=float)
        sz.samples = len(t)
        _ratings(sz, m, t)
    return sz


def _distribute(j, w, method, actuated) -> np.ndarray | str:
    """tau (N, n), or why the method is undefined here."""
    try:
        d = distribution.distribute(j, w, method, actuated=actuated)
    except SingularityError as exc:
        if distribution.METHODS[method].square and exc.kind == "square":
            at = f" at sample {exc.index}" if exc.index is not None else ""
            return f"the square sub-matrix of j is singular{at}"
        raise
    return np.asarray(d.tau)


def effort_unit(mech, joints: Iterable[str] | None = None) -> str:
    """The SI unit of the efforts of the given joints (default the actuated ones): ``N·m``
    (revolute), ``N`` (prismatic) or ``N·m or N``."""
    kinds = set()
    for name in mech.actuated if joints is None else joints:
        short = mech.model.joints[mech.model.getJointId(name)].shortname()
        kinds.add("P" if "Prismatic" in short or short.startswith("JointModelP") else "R")
    return {frozenset("R"): "N·m", frozenset("P"): "N"}.get(frozenset(kinds), "N·m or N")
