"""One design of a sweep, evaluated: the mechanism rebuilt with its arguments, the study run,
one row.

What every design is asked is a :class:`DesignStudy` (the same for all, shipped to every
worker once with the :class:`~.bundle.MechanismBundle`):

- along a **path** (its poses computed once, from the nominal design): the path IK and ``j``
  at every sample (:func:`pkmtorque.kinematics.track`), every method on the batch
  (:func:`pkmtorque.studies.run_path`); a singular sample or a singularity crossed between
  two samples (:meth:`~pkmtorque.kinematics.PathResult.check_regular`) fails the design;
- over a **grid** of poses: the workspace map (:func:`pkmtorque.design.workspace`), the peaks
  over its regular reachable points;
- with **layouts**: every K-subset of the candidate joints ranked
  (:func:`pkmtorque.design.layouts`), the row holding the best one and its peaks.

A design that fails (it cannot assemble, leaves its workspace, meets a singularity, or its
xacro file refuses its arguments) is a row whose ``error`` holds the reason (the error's
``detail``), ``error_type`` its class and ``error_sample`` the sample concerned; the sweep goes
on. :func:`run_designs` is what a worker runs; it never prints.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..errors import KinematicsError, MissingDependency, PkmError, SingularityError
from .bundle import MechanismBundle

__all__ = [
    "DesignStudy",
    "evaluate",
    "run_design",
    "run_designs",
    "error_fields",
    "design_tools",
]

#: the columns after the parameters and the peaks
ERROR_COLUMNS = ("error", "error_type", "error_sample")


def design_tools() -> SimpleNamespace:
    """The design tools used here (:mod:`pkmtorque.design`: ``workspace``, ``layouts``,
    ``make_grid``).

    Raises:
        MissingDependency: this version of pkmtorque has no design tools.
    """
    try:
        from ..design import layouts, make_grid, workspace
    except ModuleNotFoundError as exc:
        if exc.name and exc.name.startswith("pkmtorque.design"):
            raise MissingDependency(
                "workspace grids and layouts in a sweep need pkmtorque's design tools "
                "(pkmtorque.design), which this version does not have: sweep along a path"
            ) from None
        raise
    return SimpleNamespace(layouts=layouts, make_grid=make_grid, workspace=workspace)


@dataclass(frozen=True)
class DesignStudy:
    """What every design of a sweep is asked.

    Attributes:
        kind: ``"path"`` or ``"grid"``.
        task: the task coordinates (every design has the nominal one's).
        parameters: the swept xacro arguments, in order.
        methods: the distribution methods.
        wrench: (m,) the end-effector wrench [N, N·m].
        args: the xacro arguments fixed for every design (name -> text).
        poses: (N, m) the path's poses [m, rad] (``kind == "path"``).
        grid: task coordinate -> (start, stop, count) (``kind == "grid"``).
        hold: the grid's held coordinates.
        layouts: (candidates, count), or ``None``.
    """

    kind: str
    task: tuple[str, ...]
    parameters: tuple[str, ...]
    methods: tuple[str, ...]
    wrench: np.ndarray
    args: dict[str, str] = field(default_factory=dict)
    poses: np.ndarray | None = None
    grid: dict[str, tuple[float, float, int]] | None = None
    hold: dict[str, float] = field(default_factory=dict)
    layouts: tuple[tuple[str, ...], int] | None = None

    @property
    def columns(self) -> tuple[str, ...]:
        """The columns of a row, in order."""
        cols = ["design", *self.parameters]
        if self.layouts is not None:
            cols.append("layout")
        cols += [f"max_abs_{m}" for m in self.methods]
        cols.append("sigma_min")
        if self.kind == "grid":
            cols += ["points", "reachable", "singular"]
        return (*cols, *ERROR_COLUMNS)

    def empty_row(self, index: int, values: Mapping[str, Any]) -> dict[str, Any]:
        """A row with the design's values and nothing computed (``None``, errors empty)."""
        row: dict[str, Any] = dict.fromkeys(self.columns)
        row.update(design=int(index), **{n: values[n] for n in self.parameters})
        row.update(error="", error_type="", error_sample=None)
        return row


def error_fields(exc: PkmError) -> dict[str, Any]:
    """A failed design's ``error``, ``error_type`` and ``error_sample``, from the error's
    fields (never from its message)."""
    index = getattr(exc, "index", None)
    return {
        "error": exc.detail,
        "error_type": type(exc).__name__,
        "error_sample": None if index is None else int(index),
    }


def _finite(x: Any) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _path_row(mech, study: DesignStudy, row: dict[str, Any]) -> None:
    from ..studies import run_path

    st = run_path(mech, study.poses, study.wrench, study.methods)
    for m in study.methods:
        row[f"max_abs_{m}"] = st.max_abs.get(m)
    row["sigma_min"] = _finite(np.min(st.sigma_min))


def _grid_row(mech, study: DesignStudy, row: dict[str, Any]) -> None:
    from .. import distribution

    ws = design_tools().workspace(mech, study.grid, hold=study.hold)
    regular = np.asarray(ws.regular)
    row.update(points=len(ws), reachable=int(ws.reachable.sum()), singular=int(ws.singular.sum()))
    if not regular.any():
        raise KinematicsError(
            "no regular point of the grid is reachable from the seed"
            if ws.reachable.any()
            else "no point of the grid is reachable from the seed"
        )
    j = ws.j[regular]
    lo, hi = mech.bounds()
    bounded = bool(np.isfinite(lo).any() or np.isfinite(hi).any())
    for m in study.methods:
        try:
            d = distribution.distribute(
                j,
                study.wrench,
                m,
                lower=lo if bounded else None,
                upper=hi if bounded else None,
                actuated=list(mech.actuated),
            )
        except SingularityError as exc:
            if distribution.METHODS[m].square and exc.kind == "square":
                continue  # undefined at some point of the region: no value
            raise
        row[f"max_abs_{m}"] = float(np.abs(d.tau).max())
    row["sigma_min"] = _finite(np.nanmin(ws.sigma_min[regular]))


def _layouts_row(mech, study: DesignStudy, row: dict[str, Any]) -> None:
    cands, count = study.layouts
    where = {"poses": study.poses} if study.kind == "path" else {"grid": study.grid}
    st = design_tools().layouts(
        mech,
        cands,
        count,
        hold=study.hold or None,
        wrench=study.wrench,
        methods=study.methods,
        **where,
    )
    best = st.layouts[0] if st.layouts else None
    if best is None or best.max_abs is None:
        raise SingularityError(
            f"every layout of {count} of {', '.join(cands)} is singular somewhere",
            "actuation",
            0.0,
        )
    row["layout"] = ",".join(best.actuated)
    for m in study.methods:
        row[f"max_abs_{m}"] = best.sizing.max_abs.get(m)
    row["sigma_min"] = _finite(best.sigma_min)


def evaluate(mech, study: DesignStudy, row: dict[str, Any]) -> None:
    """Run the study on a built design, filling ``row`` in.

    Raises:
        PkmError: whatever makes the design fail (see the module docstring).
    """
    if tuple(mech.task) != tuple(study.task):
        raise KinematicsError(
            f"task {', '.join(mech.task)} differs from the nominal design's "
            f"({', '.join(study.task)})"
        )
    if study.layouts is not None:
        _layouts_row(mech, study, row)
    elif study.kind == "path":
        _path_row(mech, study, row)
    else:
        _grid_row(mech, study, row)


def run_design(
    bundle: MechanismBundle, study: DesignStudy, index: int, values: Mapping[str, Any]
) -> dict[str, Any]:
    """Evaluate one design: its row (see the module docstring).

    Args:
        bundle: the mechanism's files.
        study: what every design is asked.
        index: the design's number (its ``design`` column).
        values: parameter -> value (the design's xacro arguments).
    """
    row = study.empty_row(index, values)
    try:
        mech = bundle.load({**study.args, **{n: values[n] for n in study.parameters}})
        evaluate(mech, study, row)
    except MissingDependency:
        raise  # the same for every design: the sweep cannot run
    except PkmError as exc:
        for col in row:
            if col.startswith("max_abs_") or col in ("layout", "sigma_min"):
                row[col] = None
        row.update(error_fields(exc))
    return row


def run_designs(
    bundle: MechanismBundle, study: DesignStudy, designs: Iterable[tuple[int, dict[str, Any]]]
) -> list[dict[str, Any]]:
    """Evaluate a batch of ``(index, values)`` designs (one task of a worker)."""
    with np.errstate(all="ignore"):  # non-finite results are checked, not warned about
        return [run_design(bundle, study, k, values) for k, values in designs]
