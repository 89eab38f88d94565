"""Helpers shared by the command groups: loading, parsing vectors, output."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..fileio import write_atomic

__all__ = [
    "add_mechanism_args",
    "load_mechanism",
    "parse_vector",
    "parse_pose",
    "parse_named_values",
    "emit_json",
    "write_atomic",
    "format_table",
    "jsonable",
    "guard_outputs",
    "mechanism_inputs",
    "methods_help",
    "add_gravity_arg",
    "parse_gravity",
    "sizing_table",
]


def add_mechanism_args(p: argparse.ArgumentParser) -> None:
    """MECH plus the end-effector, seed and tolerance overrides every command takes."""
    p.add_argument(
        "mech",
        metavar="MECH",
        help="mechanism YAML (pkmtorque or Gepetto), MJCF file, or a bundled name such as 2rrr",
    )
    p.add_argument(
        "--end-effector",
        metavar="FRAME[,FRAME...]",
        help="end-effector frame, where the file names none (or to override it); several "
        "frames separated by commas (j's rows follow them in order)",
    )
    p.add_argument(
        "--task",
        metavar="COORDS",
        help="task coordinates for --end-effector, e.g. y,z or x,y,rz; for several frames one "
        'block per frame separated by ";" (e.g. "x,y,z;x,y,z"), or one block for all',
    )
    p.add_argument(
        "--seed-joint",
        metavar="JOINT=VALUE",
        action="append",
        help="seed value of a joint, over the file's seed (repeat the option for several "
        "joints; a multi-DOF joint takes comma-separated values)",
    )
    p.add_argument("--keyframe", metavar="NAME", help="start the seed from this MJCF keyframe")
    p.add_argument(
        "--rank-tol",
        metavar="TOL",
        type=float,
        help="relative rank tolerance for mobility and idle motions (default 1e-9, or the "
        "file's rank_tol); a near-idle motion of a smaller size counts as idle",
    )


def _seed_option(items: list[str] | None, keyframe: str | None) -> dict[str, Any] | None:
    """``--seed-joint JOINT=VALUE`` (repeated) and ``--keyframe NAME`` as ``load``'s
    ``seed=``."""
    if not items and keyframe is None:
        return None
    seed: dict[str, Any] = {}
    for item in items or []:
        name, eq, text = str(item).partition("=")
        if not eq or not name.strip():
            raise InputError(f"--seed-joint: expected JOINT=VALUE, got '{item}'")
        vals = parse_vector(text, f"--seed-joint {name.strip()}")
        seed[name.strip()] = float(vals[0]) if vals.size == 1 else [float(v) for v in vals]
    if keyframe is not None:
        if not str(keyframe).strip():
            raise InputError("--keyframe: empty value")
        seed["keyframe"] = keyframe
    return seed


def load_mechanism(args: argparse.Namespace, need_ee: bool = True):
    """The mechanism an ``add_mechanism_args`` command names; pkmtorque's warnings (e.g. a
    Gepetto file's ignored joint names) go to standard error, one line each."""
    import warnings

    from ..errors import PkmWarning
    from ..mechanism import load

    for option, value in (("--end-effector", args.end_effector), ("--task", args.task)):
        if value is not None and not str(value).strip():
            raise InputError(f"{option}: empty value")
    frames = args.end_effector
    if frames is not None and "," in frames:
        frames = [f.strip() for f in frames.split(",")]
        if not all(frames):
            raise InputError(f"--end-effector: empty frame name in '{args.end_effector}'")
    seed = _seed_option(getattr(args, "seed_joint", None), getattr(args, "keyframe", None))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PkmWarning)
        mech = load(
            args.mech,
            end_effector=frames,
            task=args.task,
            seed=seed,
            rank_tol=getattr(args, "rank_tol", None),
        )
    for w in caught:
        if issubclass(w.category, PkmWarning):
            print(f"warning: {w.message}", file=sys.stderr)
        else:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    if need_ee and mech.end_effector is None:
        raise InputError(
            f"{args.mech}: the file names no end-effector: give --end-effector FRAME --task COORDS"
        )
    return mech


def parse_vector(
    text: str, what: str, n: int | None = None, names: tuple[str, ...] | None = None
) -> np.ndarray:
    """Comma-separated numbers, e.g. ``0.075,0.25,0``; checks the count and finiteness."""
    parts = str(text).replace(";", ",").split(",")
    empty = [k + 1 for k, s in enumerate(parts) if s.strip() == ""]
    if empty:
        raise InputError(f"{what}: empty value (number {empty[0]} of {len(parts)}) in '{text}'")
    try:
        vals = np.array([float(s) for s in parts])
    except ValueError:
        raise InputError(f"{what}: expected comma-separated numbers, got '{text}'") from None
    if n is not None and vals.size != n:
        lbl = f" ({','.join(names)})" if names else ""
        raise InputError(f"{what}: expected {n} values{lbl}, got {vals.size}")
    if not np.all(np.isfinite(vals)):
        raise InputError(f"{what}: NaN or infinite value in '{text}'")
    return vals


def parse_pose(mech, text: str | None) -> np.ndarray | None:
    if text is None:
        return None
    return parse_vector(text, "--pose", len(mech.task), mech.task)


def parse_named_values(
    items: list[str] | None, what: str, valid: tuple[str, ...]
) -> dict[str, float]:
    """``NAME=VALUE`` items (e.g. ``--hold rz=0.1``) into a mapping, names checked."""
    from ..errors import NameNotFound

    out: dict[str, float] = {}
    for item in items or []:
        for part in str(item).split(","):
            if not part.strip():
                continue
            if "=" not in part:
                raise InputError(f"{what}: expected NAME=VALUE, got '{part}'")
            name, value = (s.strip() for s in part.split("=", 1))
            if name not in valid:
                raise NameNotFound("name", name, valid, what)
            try:
                v = float(value)
            except ValueError:
                raise InputError(f"{what}: '{name}={value}' is not a number") from None
            if not math.isfinite(v):
                raise InputError(f"{what}: '{name}={value}' is not finite")
            out[name] = v
    return out


def jsonable(obj: Any) -> Any:
    """numpy -> plain Python, NaN -> None, recursively."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return f if math.isfinite(f) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def emit_json(obj: Any) -> None:
    """Print JSON on stdout; floats at full precision (repr round-trips)."""
    sys.stdout.write(json.dumps(jsonable(obj), indent=2) + "\n")


def format_table(
    rows: list[list[Any]],
    header: list[str] | None = None,
    floatfmt: str = "{:.6g}",
    align: str | None = None,
) -> str:
    """A plain aligned text table.

    Args:
        rows: the cells.
        header: column titles (a rule is drawn below them).
        floatfmt: format of float cells.
        align: one letter per column, ``l`` or ``r``; default: first column left, others right.
    """

    def cell(v):
        if isinstance(v, (float, np.floating)):
            return floatfmt.format(float(v))
        return str(v)

    body = [[cell(v) for v in r] for r in rows]
    if header:
        body = [list(map(str, header))] + body
    ncol = len(body[0])
    align = align or ("l" + "r" * (ncol - 1))
    widths = [max(len(r[c]) for r in body) for c in range(ncol)]
    lines = [
        "  ".join(
            s.ljust(w) if a == "l" else s.rjust(w) for s, w, a in zip(r, widths, align)
        ).rstrip()
        for r in body
    ]
    if header:
        lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def guard_outputs(inputs: list[Any], outputs: dict[str, Any]) -> None:
    """Refuse outputs that would overwrite an input or each other (before any work is done).

    Args:
        inputs: paths the command reads (mechanism file, its URDF, a CSV of poses, ...).
        outputs: option name -> path the command will write (``None`` entries are skipped).

    Raises:
        InputError: naming the option and the file it would clobber.
    """
    seen: dict[Path, str] = {}
    ins = {Path(p).resolve(): str(p) for p in inputs if p is not None}
    for option, path in outputs.items():
        if path is None:
            continue
        if str(path).strip() == "":
            raise InputError(f"{option}: empty file name")
        real = Path(path).resolve()
        if real in ins:
            raise InputError(
                f"{option} {path}: that is an input of this command ({ins[real]}); "
                "choose another file name"
            )
        if real in seen:
            raise InputError(f"{option} {path}: {seen[real]} writes the same file")
        seen[real] = option


def mechanism_inputs(mech) -> list[Path]:
    """The files a loaded mechanism came from (its YAML or MJCF and its URDF)."""
    spec = getattr(mech, "spec", None)
    if spec is None:
        return []
    return [p for p in (spec.path, spec.model_file) if p is not None]


def methods_help() -> str:
    """The valid distribution methods for an option's help, read from their records."""
    from ..distribution import METHODS

    def listed(names: list[str]) -> str:
        return " and ".join(names) if len(names) < 3 else ", ".join(names)

    bounded = [n for n, r in METHODS.items() if r.bounds]
    square = [n for n, r in METHODS.items() if r.square]
    text = f"valid: {', '.join(METHODS)}"
    if bounded:
        text += f"; the limits are enforced by {listed(bounded)} only"
    if square:
        text += f"; {listed(square)} need a regular square sub-matrix of j"
    return text


def add_gravity_arg(p: argparse.ArgumentParser) -> None:
    """``--gravity X,Y,Z|off``: the world gravity whose weights the actuators carry."""
    p.add_argument(
        "--gravity",
        metavar="X,Y,Z|off",
        help="world gravity [m/s²] whose weights the actuators also carry (default: the "
        "mechanism's, 0,0,-9.81 unless its file sets gravity:); off: weightless statics",
    )


def parse_gravity(mech, text: str | None) -> np.ndarray | None:
    """``--gravity``: the mechanism's gravity when not given, ``None`` for ``off``."""
    if text is None:
        return mech.gravity
    if str(text).strip().lower() in ("off", "none", "0"):
        return None
    return parse_vector(text, "--gravity", 3, ("gx", "gy", "gz"))


def sizing_table(sz, unit: str, region: str = "path") -> str:
    """The actuator sizing of a :class:`pkmtorque.design.Sizing`: per actuator, the peak and
    RMS effort each method needs, and the smallest uniform rating."""
    from ..distribution import METHODS

    def label(m: str) -> str:
        return METHODS[m].label if m in METHODS else m

    methods = [m for m in sz.methods if m in sz.peak]
    header = ["actuator"] + [f"{label(m)} {k} [{unit}]" for m in methods for k in ("peak", "rms")]
    rows = [
        [a] + [f"{v[m][i]:.4g}" for m in methods for v in (sz.peak, sz.rms)]
        for i, a in enumerate(sz.actuated)
    ]
    text = "actuator sizing (peak and RMS effort over the samples):\n" + format_table(rows, header)
    for m, why in sz.skipped.items():
        text += f"\n{label(m)} left out: {why}"
    if sz.uniform_rating is not None:
        text += (
            f"\nsmallest uniform rating holding the load all along the {region}: "
            f"{sz.uniform_rating:.4g} {unit} (the min-max peak)"
        )
    return text
