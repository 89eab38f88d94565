"""A mechanism's ``study:`` mapping, validated into a :class:`StudySpec`.

Each bundled mechanism's YAML carries a ``study:`` mapping with the path, the wrench and the
paper's values (:mod:`.cases`). :func:`study_spec` checks it section by section (path,
sampling, wrench, methods, the paper's values) and reports a bad value with the file and line
where the mechanism came from a file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from .. import paths as _paths
from ..errors import InputError, PkmError, format_choices
from .path_input import make_path, number_list, waypoint_array
from .path_study import DEFAULT_METHODS, check_methods

__all__ = ["STUDY_KEYS", "PATH_KEYS", "StudySpec", "study_spec"]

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
        paper: method -> the paper's peak [N·mm] (display units of
            :func:`~pkmtorque.studies.effort_unit`).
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
        """The study's path (see :func:`~pkmtorque.studies.make_path`)."""
        return make_path(mech, samples=self.samples, hold=self.hold, start=self.start, **self.path)


class _Errors:
    """Errors about keys of the study: located at their line when the mechanism has a file."""

    def __init__(self, spec):
        self.spec = spec

    def __call__(self, key: str, detail: str) -> InputError:
        spec = self.spec
        if spec is not None and spec.path is not None:
            return spec.error(key, detail)
        return InputError(detail, key=key)

    def restate(self, key: str, exc: PkmError) -> InputError:
        """``exc`` about ``key`` of the study: its detail under the study's own key."""
        return self(key, exc.detail)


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
    err = _Errors(spec)
    if not raw:
        raise err(
            "study",
            "the mechanism has no study: add a study: mapping (path and "
            f"wrench) to its YAML (keys: {', '.join(STUDY_KEYS)})",
        )
    for key in raw:
        if key not in STUDY_KEYS:
            raise err(f"study.{key}", f"unknown key '{key}' ({format_choices(key, STUDY_KEYS)})")
    pathdesc = _path(mech, raw, err)
    samples, start, hold = _sampling(mech, raw, err)
    w = _study_wrench(mech, raw, err)
    methods, paper, ref = _methods_and_paper(raw, err)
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


def _path(mech, raw: dict, err: _Errors) -> dict[str, Any]:
    """The path section: exactly one of circle, waypoints, csv."""
    given = [k for k in PATH_KEYS if k in raw]
    if len(given) != 1:
        raise err(
            "study",
            f"give exactly one of {', '.join(PATH_KEYS)} "
            f"(got {', '.join(given) if given else 'none'})",
        )
    kind = given[0]
    value = raw[kind]
    spec = mech.spec
    try:
        if kind == "circle":
            c = number_list(value, "circle")
            if len(c) != 3 or c[2] <= 0:
                raise InputError(f"expected [cx, cy, r] with r > 0 [m], got {value!r}")
            return {"circle": c}
        if kind == "waypoints":
            seed = _paths.hold_values(mech.task, mech.pose(mech.q0))
            return {"waypoints": waypoint_array(value, mech.task, seed)}
        if not isinstance(value, str) or not value:
            raise InputError(f"expected a file name, got {value!r}")
        f = FilePath(value)
        if not f.is_absolute() and spec is not None and spec.path is not None:
            f = FilePath(spec.path).parent / f
        return {"csv": str(f)}
    except InputError as exc:
        raise err.restate(f"study.{kind}", exc) from None


def _sampling(mech, raw: dict, err: _Errors) -> tuple[int | None, float, dict[str, float]]:
    """``samples``, ``start`` [rad] and ``hold`` (coordinate -> value)."""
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
        raise err.restate("study.hold", exc) from None
    return samples, start, {k: hold[k] for k in hold_raw}


def _study_wrench(mech, raw: dict, err: _Errors) -> np.ndarray:
    """``wrench``: m values in the order of ``mech.wrench_components`` [N, N·m]."""
    if "wrench" not in raw:
        raise err(
            "study",
            f"missing key 'wrench' ({len(mech.task)} values: {', '.join(mech.wrench_components)})",
        )
    try:
        w = np.array(number_list(raw["wrench"], "wrench"))
    except InputError as exc:
        raise err.restate("study.wrench", exc) from None
    if w.shape != (len(mech.task),):
        raise err(
            "study.wrench",
            f"expected {len(mech.task)} values ({', '.join(mech.wrench_components)}), got {w.size}",
        )
    return w


def _methods_and_paper(raw: dict, err: _Errors) -> tuple[tuple[str, ...], dict[str, float], str]:
    """``methods``, the ``paper``'s peaks per method and the ``rate_reference``."""
    try:
        methods = check_methods(raw.get("methods", DEFAULT_METHODS))
    except InputError as exc:
        raise err.restate("study.methods", exc) from None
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
    return methods, paper, str(ref)
