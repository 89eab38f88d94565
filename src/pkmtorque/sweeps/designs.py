"""The designs of a sweep: every combination of parameter values, or a Latin hypercube.

A :class:`DesignSet` enumerates designs lazily, in a fixed order (design ``k`` is always the
same design): a full factorial varies its last parameter fastest (as ``itertools.product``);
a Latin hypercube (:class:`scipy.stats.qmc.LatinHypercube`, scrambled, seeded) holds an
``(n, d)`` table of values, one row per design, each parameter's range cut into ``n`` equal
strata with one design in each.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["DesignSet", "full_factorial", "latin_hypercube"]


@dataclass(frozen=True)
class DesignSet:
    """Designs: parameter name -> value, in a fixed order.

    Attributes:
        names: the parameters.
        kind: ``"factorial"`` or ``"latin hypercube"``.
        levels: each parameter's values (factorial), else ``None``.
        table: ``(n, d)`` values (Latin hypercube), else ``None``.
        seed: the Latin hypercube's seed (``None`` for a factorial).
    """

    names: tuple[str, ...]
    kind: str
    levels: tuple[tuple[Any, ...], ...] | None = None
    table: np.ndarray | None = None
    seed: int | None = None

    def __len__(self) -> int:
        if self.levels is not None:
            return math.prod(len(v) for v in self.levels)
        return 0 if self.table is None else len(self.table)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        if self.levels is not None:
            for combo in itertools.product(*self.levels):
                yield dict(zip(self.names, combo))
        elif self.table is not None:
            for row in self.table:
                yield {n: float(v) for n, v in zip(self.names, row)}

    def describe(self) -> str:
        """``full factorial of l1 (3) x l4 (2)``, ``Latin hypercube of 500 (seed 0)``."""
        if self.levels is not None:
            parts = " x ".join(f"{n} ({len(v)})" for n, v in zip(self.names, self.levels))
            return f"full factorial of {parts}"
        return (
            f"Latin hypercube of {len(self)} designs in {', '.join(self.names)} (seed {self.seed})"
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: kind, parameters, count, and the levels or the seed."""
        out: dict[str, Any] = {
            "kind": self.kind,
            "parameters": list(self.names),
            "count": len(self),
        }
        if self.levels is not None:
            out["levels"] = {n: list(v) for n, v in zip(self.names, self.levels)}
        else:
            out["seed"] = self.seed
        return out


def full_factorial(levels: Mapping[str, Sequence[Any]]) -> DesignSet:
    """Every combination of the parameters' values (the last one varies fastest).

    Raises:
        InputError: no parameter, or a parameter without values (key ``parameters``).
    """
    if not levels:
        raise InputError("no parameter to sweep", key="parameters")
    for name, values in levels.items():
        if len(values) == 0:
            raise InputError(f"'{name}' has no values", key=f"parameters.{name}")
    return DesignSet(tuple(levels), "factorial", levels=tuple(tuple(v) for v in levels.values()))


def latin_hypercube(
    ranges: Mapping[str, tuple[float, float]], samples: int, seed: int = 0
) -> DesignSet:
    """``samples`` designs of a scrambled Latin hypercube over the parameters' ranges.

    Args:
        ranges: parameter -> (low, high).
        samples: the number of designs.
        seed: the generator's seed: the same designs for the same seed (and SciPy version).

    Raises:
        InputError: no parameter, an empty range, fewer than one sample.
    """
    from scipy.stats import qmc

    if not ranges:
        raise InputError("no parameter to sweep", key="ranges")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise InputError(f"expected an integer >= 1, got {samples!r}", key="samples")
    lows = np.array([float(r[0]) for r in ranges.values()])
    highs = np.array([float(r[1]) for r in ranges.values()])
    if not np.all(lows < highs):
        bad = list(ranges)[int(np.flatnonzero(~(lows < highs))[0])]
        raise InputError(f"'{bad}': low must be below high", key=f"ranges.{bad}")
    try:
        engine = qmc.LatinHypercube(d=len(ranges), rng=seed)
    except TypeError:  # SciPy < 1.15 names it seed
        engine = qmc.LatinHypercube(d=len(ranges), seed=seed)
    table = qmc.scale(engine.random(samples), lows, highs)
    table.flags.writeable = False
    return DesignSet(tuple(ranges), "latin hypercube", table=table, seed=int(seed))
