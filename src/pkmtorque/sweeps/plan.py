"""Planning a sweep on the caller's side, before any worker starts.

:func:`plan_sweep` loads the nominal design (the mechanism with the sweep's fixed arguments
and the xacro file's defaults for the swept ones), checks everything that is the same for
every design against it (the parameters are arguments the xacro file declares; the path in
its task coordinates; the wrench's size; the methods; the layout candidates), computes the
path's poses once (coordinates the path does not set held at the nominal seed's pose, so that
every design follows the same poses) and runs the nominal design through the study once, so
that an input error common to all designs ends the sweep here, located in the sweep file,
rather than filling every row. It returns the :class:`SweepPlan`: the mechanism's files
(:class:`~.bundle.MechanismBundle`), the :class:`~.evaluate.DesignStudy` and the designs.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, NameNotFound, PkmError
from .bundle import MechanismBundle, source_files
from .designs import DesignSet, full_factorial, latin_hypercube
from .evaluate import DesignStudy, design_tools, evaluate
from .spec import SweepSpec, parse_sweep_spec, read_sweep_spec

__all__ = ["SweepPlan", "plan_sweep", "as_sweep_spec"]

#: the library's parameter names -> the keys of the sweep file they come from
_STUDY_KEYS = {
    "wrench": "wrench",
    "method": "methods",
    "methods": "methods",
    "candidates": "layouts.candidates",
    "count": "layouts.count",
    "poses": "path",
}


@dataclass(frozen=True)
class SweepPlan:
    """A sweep ready to run.

    Attributes:
        spec: the sweep file.
        bundle: the mechanism's files, for the workers.
        study: what every design is asked.
        designs: the designs.
        mechanism: the nominal design's name.
        info: JSON-ready description (designs, study, fixed arguments).
    """

    spec: SweepSpec
    bundle: MechanismBundle
    study: DesignStudy
    designs: DesignSet
    mechanism: str
    info: dict[str, Any] = field(default_factory=dict)


def as_sweep_spec(spec: SweepSpec | str | Path | Mapping[str, Any]) -> SweepSpec:
    """A :class:`SweepSpec` from itself, a sweep file, or a mapping (paths relative to the
    current folder)."""
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, (str, Path)):
        return read_sweep_spec(spec)
    if isinstance(spec, Mapping):
        return parse_sweep_spec(dict(spec))
    raise InputError(
        f"expected a sweep file, a mapping or a SweepSpec, got {spec!r:.60}", key="spec"
    )


def _fixed_args(spec: SweepSpec, args: Mapping[str, Any] | None) -> dict[str, Any]:
    """The arguments every design shares: the sweep file's, then the caller's."""
    at = spec.locator
    params = spec.parameters
    for name in spec.args:
        if name in params:
            raise at.error(f"args.{name}", f"'{name}' is a swept parameter: it cannot be fixed too")
    given = dict(args or {})
    for name in given:
        if name in params:
            raise InputError(
                f"'{name}' is a swept parameter of {spec.name}: it cannot be fixed too",
                key="args",
                value=name,
            )
    return {**spec.args, **given}


def _nominal(spec: SweepSpec, fixed: dict[str, Any], overrides: Mapping[str, Any] | None):
    from ..mechanism import load

    at = spec.locator
    try:
        mech = load(spec.mechanism, args=fixed)
    except NameNotFound as exc:
        if exc.key == "args" and exc.name not in (overrides or {}):  # the sweep file's args:
            raise at.restate(f"args.{exc.name}", exc) from None
        raise
    if mech.spec is None or mech.spec.xacro is None:
        raise at.error(
            "mechanism",
            "its model file is not a xacro file: a sweep varies the xacro arguments of a "
            "parametric mechanism (urdf: robot.urdf.xacro)",
        )
    declared = list(mech.spec.xacro.args)
    where = "parameters" if spec.levels is not None else "ranges"
    for name in spec.parameters:
        if name not in declared:
            exc = NameNotFound("xacro argument", name, declared)
            raise at.restate(f"{where}.{name}", exc)
    mech.require_end_effector()
    return mech


def _restated(spec: SweepSpec, exc: PkmError, prefix: str, mapping: Mapping[str, str]):
    # a few older messages carry the command line's option as their key ("--hold rz"):
    # the parameter it stands for ("hold.rz")
    key = (exc.key or "").lstrip("-").replace(" ", ".")
    head = key.split(".")[0]
    if head in mapping:
        new = mapping[head] + key[len(head) :]
    elif prefix:
        new = prefix if key in ("", prefix) else f"{prefix}.{key}"
    else:
        new = key or "(top)"
    return spec.locator.restate(new, exc)


def _path_study(spec: SweepSpec, mech) -> tuple[np.ndarray, dict[str, Any]]:
    from ..studies import make_path

    p = dict(spec.path)
    kind = next(k for k in ("circle", "waypoints", "csv") if k in p)
    try:
        path, info = make_path(
            mech,
            **{kind: p[kind]},
            samples=p.get("samples"),
            hold=p.get("hold") or None,
            start=p.get("start", 0.0),
        )
    except InputError as exc:
        raise _restated(spec, exc, "path", {"circle": "path.circle", "csv": "path.csv"}) from None
    return np.array(path.poses), info


def _grid_study(spec: SweepSpec, mech) -> tuple[dict, dict[str, float], dict[str, Any]]:
    design = design_tools()
    try:
        g = design.make_grid(mech.task, mech.pose(mech.q0), spec.grid, spec.grid_hold)
    except InputError as exc:
        mapping = {"grid": "grid", "hold": "grid.hold"}
        raise _restated(spec, exc, "grid", mapping) from None
    info = {"kind": "grid", **g.to_dict(), "points": len(g), "description": g.describe()}
    return dict(spec.grid), dict(g.held), info


def plan_sweep(
    spec: SweepSpec | str | Path | Mapping[str, Any], args: Mapping[str, Any] | None = None
) -> SweepPlan:
    """Check a sweep against its nominal design and prepare what the workers need.

    Args:
        spec: the sweep (a file, a mapping, or a :class:`SweepSpec`).
        args: xacro arguments fixed for every design, over the sweep file's ``args:`` (the
            command line's ``--arg``); they may not name a swept parameter.

    Raises:
        InputError (located in the sweep file where it comes from there): what is wrong for
            every design alike (a parameter the xacro file does not declare: with the
            declared ones as ``valid``).
        MechanismFileError, AssemblyError, ...: the nominal design cannot be loaded.
        MissingDependency: a grid or layouts without pkmtorque's design tools.
    """
    spec = as_sweep_spec(spec)
    at = spec.locator
    fixed = _fixed_args(spec, args)
    mech = _nominal(spec, fixed, args)
    m = len(mech.task)
    if len(spec.wrench) != m:
        raise at.error(
            "wrench",
            f"expected {m} values ({', '.join(mech.wrench_components)}), got {len(spec.wrench)}",
        )
    layouts = None
    if spec.layouts is not None:
        design_tools()  # a clear error before anything else when they are missing
        layouts = (tuple(spec.layouts["candidates"]), int(spec.layouts["count"]))
    if spec.path is not None:
        poses, where = _path_study(spec, mech)
        grid, hold = None, {}
    else:
        poses = None
        grid, hold, where = _grid_study(spec, mech)
    study = DesignStudy(
        kind="path" if poses is not None else "grid",
        task=tuple(mech.task),
        parameters=spec.parameters,
        methods=spec.methods,
        wrench=np.array(spec.wrench, dtype=float),
        args={k: str(v) for k, v in mech.spec.xacro.args.items() if k in fixed},
        poses=poses,
        grid=grid,
        hold=hold,
        layouts=layouts,
    )
    nominal = {n: mech.spec.xacro.args[n] for n in spec.parameters}
    try:
        evaluate(mech, study, study.empty_row(0, nominal))
    except InputError as exc:  # the same for every design
        raise _restated(spec, exc, "", _STUDY_KEYS) from None
    except PkmError:
        pass  # the nominal design may fail like any other: its row will say so
    if spec.levels is not None:
        designs = full_factorial(spec.levels)
    else:
        designs = latin_hypercube(spec.ranges, int(spec.samples), spec.random_seed)
    from ..studies import effort_unit

    info = {
        "sweep_file": None if spec.source is None else str(spec.source),
        "unit": effort_unit(mech)[0],
        "design_set_description": designs.describe(),
        "mechanism_file": str(mech.spec.path),
        "input_files": [str(p) for p in source_files(mech.spec)],
        "args": dict(study.args),
        "nominal": nominal,
        "design_set": designs.to_dict(),
        "study": {
            **where,
            "wrench": list(spec.wrench),
            "wrench_components": list(mech.wrench_components),
            "layouts": None
            if layouts is None
            else {"candidates": list(layouts[0]), "count": layouts[1]},
        },
    }
    return SweepPlan(spec, MechanismBundle.from_spec(mech.spec), study, designs, mech.name, info)
