"""Helpers shared by the command groups: loading, parsing vectors, output, and the one table
that maps the library's error keys to the options that set them (:data:`OPTIONS`)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, MechanismFileError, PkmError
from ..fileio import OutputFiles, write_atomic

__all__ = [
    "add_mechanism_args",
    "add_arg_option",
    "xacro_args",
    "load_mechanism",
    "parse_vector",
    "parse_pose",
    "parse_named_values",
    "emit_json",
    "write_atomic",
    "format_table",
    "jsonable",
    "mechanism_inputs",
    "methods_help",
    "add_gravity_arg",
    "add_margin_arg",
    "parse_gravity",
    "sizing_table",
    "OPTIONS",
    "MAX_SAMPLES",
    "option_for",
    "restate",
    "command_options",
    "count",
    "fmt_number",
    "fmt_values",
    "report_stream",
    "check_input",
    "check_memory",
]

#: the library's error keys (the Python API's parameter names, :class:`PkmError.key`) -> the
#: command-line options that set them, the first one a command has being named: ``method`` is
#: ``--method`` for ``distribute`` and ``--methods`` along a path. A dotted key names a part of
#: its head's value: ``hold.rz`` -> ``--hold rz``, ``circle.radius`` -> ``--circle radius``.
#: Errors about a mechanism file (:class:`MechanismFileError`) keep their file keys. Add a row
#: here with every option whose value reaches the library.
OPTIONS: dict[str, tuple[str, ...]] = {
    "pose": ("--pose",),
    "wrench": ("--wrench",),
    "w": ("--wrench",),  # distribute(j, w): the wrench the actuators deliver
    "samples": ("--samples",),
    "hold": ("--hold",),
    "end_effector": ("--end-effector",),
    "task": ("--task",),
    "method": ("--method", "--methods"),
    "margin": ("--margin",),
    "methods": ("--methods", "--method"),
    "lower": ("--limits",),
    "upper": ("--limits",),
    "weights": ("--weights",),
    "circle": ("--circle",),
    "waypoints": ("--waypoints",),
    "csv": ("--csv",),
    "reference": ("--reference",),
    "cases": ("--cases",),
    "package_dirs": ("--package-dir",),
    "plane_normal": ("--plane-normal",),
    "grid": ("--grid",),
    "candidates": ("--candidates",),
    "count": ("--count",),
    "directions": ("--along",),
    "period": ("--period",),
    "times": ("--csv",),
    "gravity": ("--gravity",),
    "rank_tol": ("--rank-tol",),
    "keyframe": ("--keyframe",),
    "seed": ("--seed-joint",),
    "args": ("--arg",),
    "client": ("--scheduler",),
    "workers": ("--workers",),
}

#: the most samples a path may have on the command line (beyond it the arrays alone fill
#: gigabytes)
MAX_SAMPLES = 10_000_000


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
    add_arg_option(p)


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


def add_arg_option(p: argparse.ArgumentParser) -> None:
    """``--arg NAME=VALUE``: a xacro argument of the mechanism's model file (repeatable)."""
    p.add_argument(
        "--arg",
        action="append",
        metavar="NAME=VALUE",
        help="a xacro argument of the model file (urdf: robot.urdf.xacro), over the "
        "mechanism file's args:; repeatable",
    )


def xacro_args(args: argparse.Namespace) -> dict[str, str]:
    """The ``--arg`` values as a mapping (errors carry the key ``args``: ``--arg``)."""
    from ..spec.xacro import parse_arg_items

    return parse_arg_items(getattr(args, "arg", None))


def load_mechanism(args: argparse.Namespace, need_ee: bool = True):
    """The mechanism an ``add_mechanism_args`` command names; pkmtorque's warnings (e.g. a
    Gepetto file's ignored joint names) go to standard error, one line each."""
    import warnings

    from ..errors import PkmWarning
    from ..mechanism import load

    for option, value in (("--end-effector", args.end_effector), ("--task", args.task)):
        if value is not None and not str(value).strip():
            raise InputError("empty value", key=option)
    check_input(args.mech, "MECH")
    frames = args.end_effector
    if frames is not None and "," in frames:
        frames = [f.strip() for f in frames.split(",")]
        if not all(frames):
            raise InputError(f"empty frame name in '{args.end_effector}'", key="--end-effector")
    seed = _seed_option(getattr(args, "seed_joint", None), getattr(args, "keyframe", None))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", PkmWarning)
        mech = load(
            args.mech,
            end_effector=frames,
            task=args.task,
            seed=seed,
            rank_tol=getattr(args, "rank_tol", None),
            args=xacro_args(args),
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


def check_input(text: str, key: str) -> None:
    """An input the loaders can read: a name the file system can hold (a clean error instead
    of ``OSError``), a regular file or folder (a FIFO would block, a device never ends)."""
    import errno
    import os
    import stat

    try:
        st = os.stat(text)
    except FileNotFoundError:
        return  # the loaders say so, with the alternatives (bundled names)
    except OSError as exc:
        if exc.errno == errno.ENAMETOOLONG:
            raise InputError(
                f"file name too long ({len(os.fsencode(str(text)))} bytes): '{str(text)[:40]}...'",
                key=key,
            ) from None
        raise InputError(
            f"cannot read: {exc.strerror or exc}", key=key, location=str(text)
        ) from None
    except ValueError:
        raise InputError("a file name with a NUL character", key=key) from None
    if not (stat.S_ISREG(st.st_mode) or stat.S_ISDIR(st.st_mode)):
        raise InputError(
            "is a device, FIFO or socket, not a mechanism file", key=key, location=str(text)
        )


def count(minimum: int = 1, maximum: int = MAX_SAMPLES, what: str = "an integer"):
    """An argparse ``type``: an integer in [minimum, maximum], refused in one line."""

    def parse(text: str) -> int:
        try:
            value = int(str(text).strip())
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got '{text}'") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected at least {minimum}, got {value}")
        if value > maximum:
            shown = str(value) if len(str(value)) <= 24 else f"{str(value)[:12]}... "
            raise argparse.ArgumentTypeError(f"expected at most {maximum}, got {shown}")
        return value

    parse.__name__ = what
    return parse


def fmt_number(value: float, digits: int = 6) -> str:
    """``{:.6g}`` without floating-point dust: |v| below 1e-12 prints as 0, never -0 or
    -6e-17 (poses in m and rad, efforts in N·m or N)."""
    v = float(value)
    if abs(v) < 1e-12:
        v = 0.0
    return f"{v:.{digits}g}"


def fmt_values(names, values, units=None, digits: int = 6) -> str:
    """``x = 0.08 m, y = 0.26 m, rz = 0 rad`` (units from the coordinate or component names
    when ``units`` is None)."""
    parts = []
    for k, (n, v) in enumerate(zip(names, values)):
        u = units[k] if units is not None else _unit_of(n)
        parts.append(f"{n} = {fmt_number(v, digits)}" + (f" {u}" if u else ""))
    return ", ".join(parts)


def _unit_of(name: str) -> str:
    if name in ("x", "y", "z"):
        return "m"
    if name in ("rx", "ry", "rz"):
        return "rad"
    if name in ("fx", "fy", "fz"):
        return "N"
    if name in ("mx", "my", "mz"):
        return "N·m"
    return ""


def parse_vector(
    text: str, what: str, n: int | None = None, names: tuple[str, ...] | None = None
) -> np.ndarray:
    """Comma-separated numbers, e.g. ``0.075,0.25,0``; checks the count and finiteness."""
    parts = str(text).replace(";", ",").split(",")
    empty = [k + 1 for k, s in enumerate(parts) if s.strip() == ""]
    if empty:
        raise InputError(f"empty value (number {empty[0]} of {len(parts)}) in '{text}'", key=what)
    try:
        vals = np.array([float(s) for s in parts])
    except ValueError:
        raise InputError(f"expected comma-separated numbers, got '{text}'", key=what) from None
    if n is not None and vals.size != n:
        lbl = f" ({','.join(names)})" if names else ""
        raise InputError(f"expected {n} values{lbl}, got {vals.size}", key=what)
    if not np.all(np.isfinite(vals)):
        raise InputError(f"NaN or infinite value in '{text}'", key=what)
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
                raise InputError(f"expected NAME=VALUE, got '{part}'", key=what)
            name, value = (s.strip() for s in part.split("=", 1))
            if name not in valid:
                raise NameNotFound("name", name, valid, what)
            try:
                v = float(value)
            except ValueError:
                raise InputError(f"'{name}={value}' is not a number", key=what) from None
            if not math.isfinite(v):
                raise InputError(f"'{name}={value}' is not finite", key=what)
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


def mechanism_inputs(mech) -> list[Path]:
    """The files a loaded mechanism came from (its YAML or MJCF and its URDF)."""
    spec = getattr(mech, "spec", None)
    if spec is None:
        return []
    out = [p for p in (spec.path, spec.model_file) if p is not None]
    xacro = getattr(spec, "xacro", None)
    return out + (list(xacro.includes) if xacro is not None else [])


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


def add_margin_arg(p: argparse.ArgumentParser, peak: str = "the min-max peak") -> None:
    """``--margin M``: the ``smooth`` method's allowed relative excess over ``peak``."""
    p.add_argument(
        "--margin",
        type=float,
        default=None,
        metavar="M",
        help=f"for the smooth method: its allowed relative excess over {peak} (default "
        "0.02, i.e. 2 %%)",
    )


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


# ------------------------------------------------------------------------ errors -> options
def command_options(args: argparse.Namespace | None) -> set[str]:
    """The long options of the command that parsed ``args`` (from its destinations)."""
    if args is None:
        return set()
    return {"--" + str(dest).replace("_", "-") for dest in vars(args)}


def option_for(key: str | None, options: set[str]) -> str | None:
    """The option that sets the library's parameter ``key`` (:data:`OPTIONS`), or None.

    ``hold.rz`` -> ``--hold rz``; ``wrench`` -> ``--wrench``; a key no option of this command
    sets -> None.
    """
    if not key:
        return None
    cut = min((k for k in (key.find("."), key.find("[")) if k > 0), default=len(key))
    head, rest = key[:cut], key[cut:]
    for option in OPTIONS.get(head, ()):
        if option in options:
            if rest.startswith("."):
                return f"{option} {rest[1:]}"
            return option + rest
    return None


def restate(err: PkmError, args: argparse.Namespace | None) -> PkmError:
    """The error with its ``key`` replaced by the option that set it (from the fields alone;
    the message is composed anew). Errors about a mechanism file keep their file keys."""
    if isinstance(err, MechanismFileError):
        return err
    option = option_for(err.key, command_options(args))
    return err.restated(key=option) if option is not None else err


# ---------------------------------------------------------------------------------- outputs
def report_stream(out: OutputFiles | None):
    """Where a command prints its report: stdout, or stderr when an output claimed ``-``."""
    return sys.stderr if out is not None and out.to_stdout else sys.stdout


# ---------------------------------------------------------------------------------- memory
def _available_memory() -> float | None:
    """Bytes this process may still allocate: the smaller of the system's available memory
    and the headroom under its address-space limit (None where unknown)."""
    limits = []
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    limits.append(float(line.split()[1]) * 1024)
    except OSError:
        pass
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm", encoding="ascii") as fh:
                used = float(fh.read().split()[0]) * resource.getpagesize()
            limits.append(max(0.0, soft - used))
    except (ImportError, OSError, ValueError):
        pass
    return min(limits) if limits else None


def check_memory(mech, samples: int, methods: int) -> None:
    """Refuse at once a path whose arrays alone cannot fit in memory (rather than failing
    minutes later): a lower estimate of what the path kinematics and the distributions keep
    per sample, against what the process may still allocate."""
    m, n = len(mech.task), mech.n_actuated
    per_sample = 16 * (mech.nq + m + m * n + 2 + n * methods + mech.nv * mech.nv)
    need = float(per_sample) * samples
    have = _available_memory()
    if have is not None and need > have:
        raise PkmError(
            f"{samples} samples need at least {need / 2**30:.2f} GiB of memory, and "
            f"{have / 2**30:.2f} GiB are available: give fewer samples",
            key="samples",
        )
