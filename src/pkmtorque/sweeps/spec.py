"""The sweep file: which mechanism, which parameters, what every design is asked.

A sweep file is YAML (every error names its line)::

    name: 2-RRR link lengths
    mechanism: ../urdf/2rrr_param.yaml   # relative to this file, or a bundled name
    args: {b: 0.15}                      # optional: xacro arguments fixed for every design
    parameters:                          # every combination (full factorial), or
      l1: [0.18, 0.2, 0.22]
      l4: [0.18, 0.2]
    # samples: 500                       # a Latin hypercube of 500 designs in
    # ranges: {l1: [0.15, 0.25], l4: [0.15, 0.25]}
    # random_seed: 0                     # its seed (default 0)
    path: {circle: [0.075, 0.25, 0.02], samples: 120, hold: {rz: 0}}   # or waypoints, csv
    # grid: {x: [0.0, 0.15, 16], y: [0.2, 0.3, 11], hold: {rz: 0}}    # or a workspace grid
    wrench: [-1, -1, 0]                  # [N, N·m], in the task's wrench components
    methods: [minnorm, minmax]           # default nonredundant, minnorm, minmax
    # layouts: {candidates: [A, E, C, B, F], count: 4}   # the best layout of each design

The parameters are ``<xacro:arg>`` s of the mechanism's model file (:mod:`pkmtorque.spec.xacro`).
:func:`read_sweep_spec` checks the file's form; what needs the mechanism (argument names, the
path in its task coordinates, the wrench's size, layout candidates) is checked when the sweep
is planned (:mod:`.plan`), with errors located here the same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import InputError, MechanismFileError, PkmError, check_known_keys, format_choices
from ..spec.xacro import arg_text
from ..spec.yaml_io import line_map, read_yaml

__all__ = [
    "SWEEP_KEYS",
    "PATH_KEYS",
    "SweepSpec",
    "Locator",
    "read_sweep_spec",
    "parse_sweep_spec",
]

#: the keys of a sweep file
SWEEP_KEYS = (
    "name",
    "description",
    "mechanism",
    "args",
    "parameters",
    "samples",
    "ranges",
    "random_seed",
    "path",
    "grid",
    "wrench",
    "methods",
    "layouts",
)
#: the keys of ``path:`` (exactly one of circle, waypoints, csv)
PATH_KEYS = ("circle", "waypoints", "csv", "samples", "hold", "start")
#: the keys of ``layouts:``
LAYOUT_KEYS = ("candidates", "count")
#: the most designs one sweep enumerates
MAX_DESIGNS = 10_000_000


class Locator:
    """Where the keys of a sweep file are: errors located at ``file:line``.

    Args:
        path: the sweep file (``None`` for a mapping given in code).
        lines: dotted key -> line (:func:`pkmtorque.spec.line_map`).
    """

    def __init__(self, path: Path | None, lines: Mapping[str, int] | None = None):
        self.path = path
        self.lines = dict(lines or {})

    def line_of(self, key: str) -> int | None:
        """The line of ``key`` (dotted), else of its nearest parent key, else ``None``."""
        k = key
        while k:
            if k in self.lines:
                return self.lines[k]
            k = k.rpartition(".")[0] if "." in k else ""
        return None

    def location(self, key: str) -> str | None:
        """``"file:line"`` of ``key`` (or of its parent key), ``"file"``, or ``None``."""
        if self.path is None:
            return None
        line = self.line_of(key)
        return f"{self.path}:{line}" if line is not None else str(self.path)

    def error(self, key: str, detail: str, **fields: Any) -> InputError:
        """An error about ``key``: a :class:`MechanismFileError` at its line of the file (its
        key is the file's, never an option's), an :class:`InputError` for a mapping given
        in code."""
        if self.path is None:
            return InputError(detail, key=key, **fields)
        return MechanismFileError(self.path, detail, self.line_of(key), key=key, **fields)

    def restate(self, key: str, exc: PkmError) -> PkmError:
        """``exc`` (raised about a parameter of the library) restated at ``key`` here: a
        :class:`MechanismFileError` at its line (a name's ``valid`` alternatives kept)."""
        return self.error(key, exc.detail, value=exc.value, valid=exc.valid)


@dataclass(frozen=True)
class SweepSpec:
    """A sweep file, checked for form.

    Attributes:
        name: the sweep's name (default: the file's stem).
        mechanism: the mechanism file (resolved against the sweep file's folder) or a
            bundled name.
        args: xacro arguments fixed for every design (name -> text).
        levels: parameter -> its values, for a full factorial (``None`` for a Latin
            hypercube).
        ranges: parameter -> (low, high), for a Latin hypercube of ``samples`` designs.
        samples: the number of Latin hypercube designs.
        random_seed: the Latin hypercube's seed.
        path: ``{"circle" | "waypoints" | "csv": value, "samples", "hold", "start"}``, or
            ``None`` with a grid.
        grid: task coordinate -> (start, stop, count) of a workspace grid, or ``None``.
        grid_hold: the held task coordinates of the grid.
        wrench: the end-effector wrench [N, N·m].
        methods: the distribution methods (one ``max_abs_<method>`` column each).
        layouts: ``{"candidates": (...), "count": K}`` or ``None``.
        description: free text.
        source: the sweep file (``None`` when given in code).
        lines: dotted key -> line in the file.
    """

    name: str
    mechanism: str
    args: dict[str, str] = field(default_factory=dict)
    levels: dict[str, tuple[Any, ...]] | None = None
    ranges: dict[str, tuple[float, float]] | None = None
    samples: int | None = None
    random_seed: int = 0
    path: dict[str, Any] | None = None
    grid: dict[str, tuple[float, float, int]] | None = None
    grid_hold: dict[str, float] = field(default_factory=dict)
    wrench: tuple[float, ...] = ()
    methods: tuple[str, ...] = ("nonredundant", "minnorm", "minmax")
    layouts: dict[str, Any] | None = None
    description: str = ""
    source: Path | None = None
    lines: dict[str, int] = field(default_factory=dict)

    @property
    def parameters(self) -> tuple[str, ...]:
        """The swept parameters, in the order of the file."""
        return tuple(self.levels if self.levels is not None else self.ranges or {})

    @property
    def locator(self) -> Locator:
        return Locator(self.source, self.lines)

    @property
    def design_count(self) -> int:
        """How many designs the sweep enumerates."""
        if self.levels is not None:
            return math.prod(len(v) for v in self.levels.values())
        return int(self.samples or 0)


def read_sweep_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep file (see the module docstring).

    Raises:
        MechanismFileError: the file is missing or not YAML (with the line).
        InputError: an unknown or missing key, a malformed value, at its line.
    """
    path = Path(path)
    return parse_sweep_spec(read_yaml(path), path)


def parse_sweep_spec(data: Any, path: str | Path | None = None) -> SweepSpec:
    """Check a sweep mapping (as read from YAML, or built in code).

    Args:
        data: the mapping.
        path: the file it came from: the mechanism and a CSV path resolve against its folder
            (default: the current folder).

    Raises:
        InputError: an unknown or missing key, a malformed value (located at its line when
            the mapping came from a file).
    """
    path = Path(path) if path is not None else None
    at = Locator(path, line_map(data))
    if not isinstance(data, dict):
        raise at.error("(top)", "expected a mapping with keys " + ", ".join(SWEEP_KEYS[2:9]))
    for key in data:
        if key not in SWEEP_KEYS:
            raise at.error(
                str(key),
                f"unknown key '{key}' ({format_choices(str(key), SWEEP_KEYS)})",
                value=key,
                valid=SWEEP_KEYS,
            )
    base = path.parent if path is not None else Path.cwd()
    levels, ranges, samples, seed = _designs(at, data)
    study = _study(at, data, base)
    methods = _methods(at, data.get("methods"))
    if "grid" in data:  # unrelated points: no path method
        from ..distribution import require_pointwise

        for k, m in enumerate(methods):
            try:
                require_pointwise(m)
            except InputError as exc:
                raise at.error(f"methods[{k}]", exc.detail, value=m, valid=exc.valid) from None
    return SweepSpec(
        name=str(data.get("name") or (path.stem if path is not None else "sweep")),
        mechanism=_mechanism(at, data.get("mechanism"), base),
        args=_args(at, data.get("args")),
        levels=levels,
        ranges=ranges,
        samples=samples,
        random_seed=seed,
        wrench=_numbers(at, "wrench", data.get("wrench"), required=True),
        methods=methods,
        layouts=_layouts(at, data.get("layouts")),
        description=str(data.get("description") or ""),
        source=path,
        lines=at.lines,
        **study,
    )


# ---------------------------------------------------------------- values
def _number(at: Locator, key: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise at.error(key, f"expected a finite number, got {value!r:.60}", value=value)
    return float(value)


def _integer(at: Locator, key: str, value: Any, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise at.error(key, f"expected an integer >= {minimum}, got {value!r:.60}", value=value)
    return int(value)


def _numbers(at: Locator, key: str, value: Any, required: bool = False) -> tuple[float, ...]:
    if value is None:
        if required:
            raise at.error(key, "missing: e.g. 'wrench: [-1, -1, 0]' [N, N·m]")
        return ()
    if not isinstance(value, list) or not value:
        raise at.error(key, f"expected a list of numbers, got {value!r:.60}", value=value)
    return tuple(_number(at, f"{key}[{k}]", v) for k, v in enumerate(value))


def _mapping(at: Locator, key: str, value: Any, example: str) -> dict:
    if not isinstance(value, dict) or not value:
        raise at.error(key, f"expected a mapping, e.g. {example}, got {value!r:.60}")
    return value


# ---------------------------------------------------------------- sections
def _mechanism(at: Locator, value: Any, base: Path) -> str:
    if value is None:
        raise at.error("mechanism", "missing: the mechanism file, e.g. 'mechanism: robot.yaml'")
    if not isinstance(value, str) or not value.strip():
        raise at.error("mechanism", f"expected a file name, got {value!r:.60}", value=value)
    p = Path(value)
    if p.suffix == "" and p.parent == Path("."):  # a bundled name (or a file beside the sweep)
        return str(base / p) if (base / p).exists() else value
    return str(p if p.is_absolute() else base / p)


def _args(at: Locator, value: Any) -> dict[str, str]:
    if value is None:
        return {}
    out = {}
    for name, v in _mapping(at, "args", value, "{b: 0.15}").items():
        try:
            out[str(name)] = arg_text(v, f"args.{name}")
        except InputError as exc:
            raise at.restate(f"args.{name}", exc) from None
    return out


def _designs(at: Locator, data: dict):
    """(levels, ranges, samples, seed): a full factorial or a Latin hypercube."""
    has = {k: k in data for k in ("parameters", "ranges", "samples")}
    if has["parameters"] and (has["ranges"] or has["samples"]):
        other = "ranges" if has["ranges"] else "samples"
        raise at.error(
            other,
            "give either parameters (every combination of their values) or samples with "
            "ranges (a Latin hypercube), not both",
        )
    if has["parameters"]:
        if "random_seed" in data:
            raise at.error("random_seed", "a seed is for a Latin hypercube (samples, ranges)")
        raw = _mapping(at, "parameters", data["parameters"], "{l1: [0.18, 0.2, 0.22]}")
        levels = {}
        for name, values in raw.items():
            key = f"parameters.{name}"
            if not isinstance(values, list) or not values:
                raise at.error(key, f"expected a list of values, got {values!r:.60}")
            for k, v in enumerate(values):
                try:
                    arg_text(v, f"{key}[{k}]")
                except InputError as exc:
                    raise at.restate(f"{key}[{k}]", exc) from None
            if len(set(map(repr, values))) != len(values):
                raise at.error(key, f"a value is given twice in {values!r:.60}")
            levels[str(name)] = tuple(values)
        count = math.prod(len(v) for v in levels.values())
        if count > MAX_DESIGNS:
            raise at.error("parameters", f"{count} designs: at most {MAX_DESIGNS} per sweep")
        return levels, None, None, 0
    if not (has["ranges"] and has["samples"]):
        missing = "ranges" if has["samples"] else "samples" if has["ranges"] else "parameters"
        raise at.error(
            missing,
            "missing: give parameters (every combination of their values, e.g. "
            "{l1: [0.18, 0.2]}) or samples with ranges (a Latin hypercube, e.g. samples: 100, "
            "ranges: {l1: [0.15, 0.25]})",
        )
    samples = _integer(at, "samples", data["samples"], 1)
    if samples > MAX_DESIGNS:
        raise at.error("samples", f"{samples} designs: at most {MAX_DESIGNS} per sweep")
    ranges = {}
    for name, bounds in _mapping(at, "ranges", data["ranges"], "{l1: [0.15, 0.25]}").items():
        key = f"ranges.{name}"
        if not isinstance(bounds, list) or len(bounds) != 2:
            raise at.error(key, f"expected [low, high], got {bounds!r:.60}")
        lo, hi = (_number(at, f"{key}[{k}]", v) for k, v in enumerate(bounds))
        if not lo < hi:
            raise at.error(key, f"low {lo!r} must be below high {hi!r}")
        ranges[str(name)] = (lo, hi)
    seed = _integer(at, "random_seed", data.get("random_seed", 0), 0)
    return None, ranges, samples, seed


def _study(at: Locator, data: dict, base: Path) -> dict[str, Any]:
    """``path:`` or ``grid:`` (exactly one)."""
    if ("path" in data) == ("grid" in data):
        raise at.error(
            "path" if "path" in data else "(top)",
            "give exactly one of path (circle, waypoints or csv) or grid (a workspace grid)",
        )
    if "grid" in data:
        raw = dict(_mapping(at, "grid", data["grid"], "{x: [0.0, 0.15, 16], y: [0.2, 0.3, 11]}"))
        hold = _hold(at, "grid.hold", raw.pop("hold", None))
        grid = {}
        for name, axis in raw.items():
            key = f"grid.{name}"
            if not isinstance(axis, list) or len(axis) != 3:
                raise at.error(key, f"expected [start, stop, count], got {axis!r:.60}")
            a, b = _number(at, f"{key}[0]", axis[0]), _number(at, f"{key}[1]", axis[1])
            grid[str(name)] = (a, b, _integer(at, f"{key}[2]", axis[2], 1))
        if not grid:
            raise at.error("grid", "no coordinate to sweep, e.g. {x: [0.0, 0.15, 16]}")
        return {"grid": grid, "grid_hold": hold}
    raw = _mapping(at, "path", data["path"], "{circle: [0.075, 0.25, 0.02], samples: 120}")
    check_known_keys(at.error, "path", raw, PATH_KEYS)
    kinds = [k for k in ("circle", "waypoints", "csv") if k in raw]
    if len(kinds) != 1:
        raise at.error(
            "path",
            f"give exactly one of circle, waypoints or csv (got {' and '.join(kinds) or 'none'})",
        )
    kind = kinds[0]
    path: dict[str, Any] = {}
    if kind == "circle":
        c = _numbers(at, "path.circle", raw["circle"])
        if len(c) != 3 or not c[2] > 0:
            raise at.error("path.circle", f"expected [cx, cy, r] with r > 0 [m], got {list(c)}")
        path["circle"] = list(c)
    elif kind == "waypoints":
        pts = raw["waypoints"]
        if not isinstance(pts, list) or len(pts) < 2:
            raise at.error("path.waypoints", "expected a list of at least 2 waypoints")
        path["waypoints"] = [
            list(_numbers(at, f"path.waypoints[{k}]", p)) for k, p in enumerate(pts)
        ]
    else:
        f = raw["csv"]
        if not isinstance(f, str) or not f.strip():
            raise at.error("path.csv", f"expected a file name, got {f!r:.60}")
        f = Path(f) if Path(f).is_absolute() else base / f
        if not f.is_file():
            raise at.error("path.csv", f"no such file: {f}", value=str(f))
        path["csv"] = str(f)
    if "samples" in raw:
        if kind == "csv":
            raise at.error("path.samples", "a CSV path has one sample per row: leave samples out")
        path["samples"] = _integer(at, "path.samples", raw["samples"], 2)
    if "start" in raw:
        if kind != "circle":
            raise at.error("path.start", "the start angle is for a circle")
        path["start"] = _number(at, "path.start", raw["start"])
    path["hold"] = _hold(at, "path.hold", raw.get("hold"))
    return {"path": path}


def _hold(at: Locator, key: str, value: Any) -> dict[str, float]:
    if value is None:
        return {}
    return {
        str(k): _number(at, f"{key}.{k}", v) for k, v in _mapping(at, key, value, "{rz: 0}").items()
    }


def _methods(at: Locator, value: Any) -> tuple[str, ...]:
    if value is None:
        return SweepSpec.methods
    from ..distribution import METHODS

    if isinstance(value, str):
        value = [v.strip() for v in value.split(",")]
    if not isinstance(value, list) or not value:
        raise at.error("methods", f"expected a list of method names ({', '.join(METHODS)})")
    out: list[str] = []
    for k, m in enumerate(value):
        key = f"methods[{k}]"
        if m not in METHODS:
            raise at.error(
                key,
                f"unknown method '{m}' ({format_choices(str(m), METHODS)})",
                value=m,
                valid=list(METHODS),
            )
        if m in out:
            raise at.error(key, f"'{m}' is given twice", value=m)
        out.append(str(m))
    return tuple(out)


def _layouts(at: Locator, value: Any) -> dict[str, Any] | None:
    if value is None:
        return None
    raw = _mapping(at, "layouts", value, "{candidates: [A, E, C, B, F], count: 4}")
    check_known_keys(at.error, "layouts", raw, LAYOUT_KEYS)
    for sub in LAYOUT_KEYS:
        if sub not in raw:
            raise at.error("layouts", f"missing '{sub}' (layouts: {{candidates: [...], count: K}})")
    cands = raw["candidates"]
    if not isinstance(cands, list) or len(cands) < 2:
        raise at.error("layouts.candidates", "expected a list of at least 2 joint names")
    names = [str(c) for c in cands]
    return {
        "candidates": tuple(names),
        "count": _integer(at, "layouts.count", raw["count"], 1),
    }
