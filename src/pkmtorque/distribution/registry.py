"""The method registry: one :class:`MethodRecord` per distribution method.

Everything the library knows about a method lives in its record: the solver, its optional fast
path for one plain configuration, which inputs it honours (``drop``, the bounds), and how the
faces (studies, plots, the command line) name and draw it. Each method module registers its own
record (:func:`register`, or the :func:`register_method` decorator), so adding a method touches
that one module; :mod:`pkmtorque.distribution` imports the method modules.

This module imports nothing from the rest of the package at run time: ``core`` reads the
registry, the method modules fill it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

from pkmtorque.errors import InputError, NameNotFound

if TYPE_CHECKING:
    import numpy as np

    from .problem import MethodResult, Problem

__all__ = [
    "MethodRecord",
    "METHODS",
    "register",
    "register_method",
    "method",
    "require_pointwise",
    "record_field",
    "Infeasible",
]

#: ``solve(problem) -> MethodResult``: the batched solver
Solver = Callable[["Problem"], "MethodResult"]
#: ``single(j, w, weights, lower, upper, tol) -> (tau, lower_bound, unique)``, an
#: :class:`Infeasible`, or ``None`` to defer to the batched route: one configuration as plain
#: float64 arrays, no ``drop``; weights ``None`` or a valid (n,) float64 array;
#: ``lower``/``upper`` both ``None`` or both valid (n,) float64 arrays with +-inf where
#: unbounded; ``tau`` is a sequence of n floats meeting ``j tau = w`` and the bounds. It must
#: itself decline (return ``None``) what it cannot handle: non-finite or singular data, an
#: answer it cannot certify
Single = Callable[["np.ndarray", "np.ndarray", "np.ndarray | None", float], Any]


class Infeasible(NamedTuple):
    """A ``single`` hook's answer where no efforts meet the bounds: the efforts of the
    smallest maximal bound violation on ``j tau = w`` clipped into the bounds (n floats),
    and that violation [N·m or N]."""

    tau: list
    violation: float


@dataclass(frozen=True, eq=False)
class MethodRecord:
    """One distribution method: its solver and the facts the library and its faces read.

    Attributes:
        name: the name users pass as ``method=``.
        solve: the batched solver, ``solve(problem) -> MethodResult``.
        single: optional fast path for one unbatched configuration without ``drop`` (see
            :data:`Single`); ``None`` where there is none.
        square: whether the method solves a square sub-matrix of j (the paper's particular
            solution, Choi, Seo & Lee, Eq. (4)): it is undefined where that sub-matrix is
            singular (``SingularityError(kind="square")``) and honours ``drop``; the others
            reject ``drop``.
        bounds: whether the method keeps tau within ``lower``/``upper``; the others only
            report the violation.
        label: how the paper (and every table and figure) names the method.
        color: its colour in every figure (a matplotlib colour), or ``None`` for the figure's
            own cycle.
        linestyle: its line style in profile figures (a matplotlib style).
        description: one line on what it computes (the command line's help).
        parameters: the method's own keyword parameters of :func:`distribute` (``smooth``:
            ``("margin", "weights")``); passing one to another method is an input error.
        along_path: whether its answer at one configuration depends on the others of the
            batch (``smooth``: its cap is the whole batch's min-max peak), so that a batch
            must be a path; grids of unrelated points (workspace maps) refuse it.
    """

    name: str
    solve: Solver
    single: Single | None = None
    square: bool = False
    bounds: bool = False
    label: str = ""
    color: str | None = None
    linestyle: str = "-"
    description: str = ""
    parameters: tuple[str, ...] = ()
    along_path: bool = False

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise InputError(f"a method needs a non-empty name, got {self.name!r}")
        if not callable(self.solve):
            raise InputError(f"method {self.name!r}: solve must be callable", key="solve")
        if self.single is not None and not callable(self.single):
            raise InputError(f"method {self.name!r}: single must be callable", key="single")
        if not self.label:
            object.__setattr__(self, "label", self.name)
        if not self.description:
            doc = (self.solve.__doc__ or "").strip()
            object.__setattr__(self, "description", doc.splitlines()[0] if doc else "")


#: Registry: method name -> its record, in registration order.
METHODS: dict[str, MethodRecord] = {}


def register(record: MethodRecord) -> MethodRecord:
    """Add a method to :data:`METHODS`.

    Args:
        record: the method's record.

    Returns:
        The record.

    Raises:
        InputError: another solver is already registered under that name.
    """
    old = METHODS.get(record.name)
    if old is not None and old.solve is not record.solve:
        raise InputError(
            f"method {record.name!r} is already registered (by {old.solve.__module__})",
            key="method",
            value=record.name,
        )
    METHODS[record.name] = record
    return record


def register_method(name: str, **facts: Any) -> Callable[[Solver], Solver]:
    """Register the decorated solver under ``name``: a decorator building its record.

    Args:
        name: the name users pass as ``method=``.
        **facts: the other fields of :class:`MethodRecord` (``single``, ``square``,
            ``bounds``, ``label``, ``color``, ``linestyle``, ``description``).

    Returns:
        The decorator; it returns the solver unchanged.
    """

    def deco(fn: Solver) -> Solver:
        register(MethodRecord(name, fn, **facts))
        return fn

    return deco


def require_pointwise(name: str, key: str = "method") -> MethodRecord:
    """The record of ``name``, which must answer each configuration on its own (not
    :attr:`MethodRecord.along_path`): for grids of unrelated points.

    Raises:
        NameNotFound: no such method.
        InputError: a path method (``smooth``), with the methods that serve a grid.
    """
    rec = method(name)
    if rec.along_path:
        points = [k for k, r in METHODS.items() if not r.along_path]
        raise InputError(
            f"{name!r} distributes along a path (its cap is the whole batch's peak), not "
            f"over a grid of unrelated points; use one of {', '.join(points)}",
            key=key,
            valid=points,
        )
    return rec


def method(name: str) -> MethodRecord:
    """The record of method ``name``.

    Raises:
        InputError: ``name`` is not a string.
        NameNotFound: no such method (lists :data:`METHODS`).
    """
    if not isinstance(name, str):
        raise InputError(f"method must be a name, got {name!r}")
    try:
        return METHODS[name]
    except KeyError:
        raise NameNotFound("method", name, list(METHODS), key="method") from None


class _Field(Mapping[str, Any]):
    """A live read-only view ``name -> getattr(record, field)`` of :data:`METHODS`."""

    def __init__(self, field: str):
        self.field = field

    def __getitem__(self, name: str) -> Any:
        return getattr(METHODS[name], self.field)

    def __iter__(self) -> Iterator[str]:
        return iter(METHODS)

    def __len__(self) -> int:
        return len(METHODS)

    def __repr__(self) -> str:
        return repr(dict(self))


def record_field(field: str) -> Mapping[str, Any]:
    """A live read-only mapping method name -> one field of its record (``"label"``...).

    It follows the registry: a method registered later appears in it.
    """
    if field not in MethodRecord.__dataclass_fields__:
        raise InputError(
            f"MethodRecord has no field {field!r}",
            key="field",
            value=field,
            valid=list(MethodRecord.__dataclass_fields__),
        )
    return _Field(field)
