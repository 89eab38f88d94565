"""The validators of the pkmtorque YAML, one per top-level section.

Each takes the spec being built (for its file, lines and :meth:`~MechanismSpec.error`) and
the section's raw value as read from YAML, and returns the validated value. Names that need
the model (frames, joints) are only checked for form here; the model builder resolves them.
"""

from __future__ import annotations

import math
from typing import Any

from ..errors import InputError, check_known_keys, format_choices
from .schema import (
    LOOP_TYPES,
    EndEffectorSpec,
    FrameDecl,
    LoopSpec,
    MechanismSpec,
    check_name,
    parse_task,
)

__all__ = [
    "FRAME_KEYS",
    "LOOP_KEYS",
    "END_EFFECTOR_KEYS",
    "parse_frames",
    "parse_loops",
    "parse_actuated",
    "parse_end_effector",
    "parse_seed",
    "parse_locked",
    "parse_rank_tol",
    "parse_limits",
    "parse_study",
    "parse_gravity",
    "as_name",
    "as_float",
    "as_vec3",
]

#: keys of one ``frames`` item
FRAME_KEYS = ("name", "parent", "xyz", "rpy")
#: keys of one ``loops`` item
LOOP_KEYS = ("name", "type", "frames")
#: keys of ``end_effector``
END_EFFECTOR_KEYS = ("frame", "task")


# ---------------------------------------------------------------- values
def as_float(spec: MechanismSpec, key: str, value: Any) -> float:
    """A finite number, or an error at ``key`` (an integer too large for a float too)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise spec.error(key, f"expected a finite number, got {_short(value)}", value=value)
    try:
        out = float(value)
    except OverflowError:
        out = math.inf
    if not math.isfinite(out):
        raise spec.error(key, f"expected a finite number, got {_short(value)}", value=value)
    return out


def _short(value: Any, limit: int = 40) -> str:
    """``repr(value)``, cut to ``limit`` characters (a 400-digit number stays readable)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[: limit - 3]}..."


def as_vec3(spec: MechanismSpec, key: str, value: Any) -> tuple[float, float, float]:
    """Three finite numbers ``[a, b, c]``, or an error at ``key`` (or at the bad item)."""
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise spec.error(key, f"expected three numbers [a, b, c], got {value!r}", value=value)
    a, b, c = (as_float(spec, f"{key}[{k}]", v) for k, v in enumerate(value))
    return a, b, c


def as_name(spec: MechanismSpec, key: str, value: Any) -> str:
    """A non-empty name (a string, or an integer taken as one) without control characters,
    or an error at ``key``."""
    if not isinstance(value, (str, int)) or isinstance(value, bool) or str(value) == "":
        raise spec.error(key, f"expected a name, got {_short(value)}", value=value)
    try:
        return check_name(value, key)
    except InputError as exc:
        raise spec.error(key, exc.detail, value=value) from None


# ---------------------------------------------------------------- frames
def parse_frames(spec: MechanismSpec, raw: Any) -> list[FrameDecl]:
    """``frames:``, a list of ``{name, parent, xyz, rpy}`` with unique names."""
    raw = raw or []
    if not isinstance(raw, list):
        raise spec.error("frames", "expected a list of {name, parent, xyz, rpy}")
    frames: list[FrameDecl] = []
    for k, item in enumerate(raw):
        frames.append(_frame(spec, f"frames[{k}]", item, {f.name for f in frames}))
    return frames


def _frame(spec: MechanismSpec, key: str, item: Any, taken: set[str]) -> FrameDecl:
    if not isinstance(item, dict):
        raise spec.error(key, "expected a mapping {name, parent, xyz, rpy}")
    check_known_keys(spec.error, key, item, FRAME_KEYS)
    for sub in ("name", "parent"):
        if sub not in item:
            raise spec.error(key, f"missing '{sub}'")
    name = as_name(spec, f"{key}.name", item["name"])
    if name in taken:
        raise spec.error(f"{key}.name", f"frame '{name}' is declared twice", value=name)
    return FrameDecl(
        name=name,
        parent=as_name(spec, f"{key}.parent", item["parent"]),
        xyz=as_vec3(spec, f"{key}.xyz", item.get("xyz", [0, 0, 0])),
        rpy=as_vec3(spec, f"{key}.rpy", item.get("rpy", [0, 0, 0])),
    )


# ---------------------------------------------------------------- loops
def parse_loops(spec: MechanismSpec, raw: Any) -> list[LoopSpec]:
    """``loops:``, a list of ``{name, type, frames}`` with unique names (default
    ``loop1``, ``loop2``, ...; default type ``point``)."""
    raw = raw or []
    if not isinstance(raw, list):
        raise spec.error("loops", "expected a list of {name, type, frames}")
    loops: list[LoopSpec] = []
    for k, item in enumerate(raw):
        loops.append(_loop(spec, k, item, {lp.name for lp in loops}))
    return loops


def _loop(spec: MechanismSpec, k: int, item: Any, taken: set[str]) -> LoopSpec:
    key = f"loops[{k}]"
    if not isinstance(item, dict):
        raise spec.error(key, "expected a mapping {name, type, frames}")
    check_known_keys(spec.error, key, item, LOOP_KEYS)
    name = as_name(spec, f"{key}.name", item.get("name", f"loop{k + 1}"))
    if name in taken:
        raise spec.error(f"{key}.name", f"loop '{name}' is declared twice", value=name)
    ltype = str(item.get("type", "point"))
    if ltype not in LOOP_TYPES:
        raise spec.error(
            f"{key}.type",
            f"unknown loop type '{ltype}' ({format_choices(ltype, LOOP_TYPES)})",
            value=ltype,
            valid=LOOP_TYPES,
        )
    frames = item.get("frames")
    if not isinstance(frames, list) or len(frames) != 2:
        raise spec.error(f"{key}.frames", "expected two frame names [a, b]", value=frames)
    fa = as_name(spec, f"{key}.frames[0]", frames[0])
    fb = as_name(spec, f"{key}.frames[1]", frames[1])
    if fa == fb:
        raise spec.error(f"{key}.frames", f"both frames are '{fa}': a loop joins two frames")
    return LoopSpec(name=name, type=ltype, frames=(fa, fb))


# ---------------------------------------------------------------- actuated
def parse_actuated(spec: MechanismSpec, raw: Any) -> list[str]:
    """``actuated:``, a non-empty list of distinct joint names (the order of tau)."""
    if raw is None:
        raise spec.error("actuated", "missing: the actuated joints, e.g. 'actuated: [A, B]'")
    if not isinstance(raw, list) or not raw:
        raise spec.error("actuated", "expected a non-empty list of joint names", value=raw)
    actuated: list[str] = []
    for k, item in enumerate(raw):
        name = as_name(spec, f"actuated[{k}]", item)
        if name in actuated:
            raise spec.error(f"actuated[{k}]", f"joint '{name}' is listed twice", value=name)
        actuated.append(name)
    return actuated


# ---------------------------------------------------------------- end_effector
def parse_end_effector(spec: MechanismSpec, raw: Any) -> tuple[EndEffectorSpec, ...]:
    """``end_effector:``, a mapping ``{frame, task}`` or a list of them (several frames: j's
    rows follow them in order); ``()`` when absent."""
    if raw is None:
        return ()
    if isinstance(raw, dict):
        return (_end_effector(spec, "end_effector", raw),)
    if not isinstance(raw, list) or not raw:
        raise spec.error("end_effector", "expected a mapping {frame, task} or a list of them")
    out: list[EndEffectorSpec] = []
    for k, item in enumerate(raw):
        key = f"end_effector[{k}]"
        if not isinstance(item, dict):
            raise spec.error(key, "expected a mapping {frame, task}")
        ee = _end_effector(spec, key, item)
        if any(e.frame == ee.frame for e in out):
            raise spec.error(f"{key}.frame", f"frame '{ee.frame}' is listed twice", value=ee.frame)
        out.append(ee)
    return tuple(out)


def _end_effector(spec: MechanismSpec, key: str, raw: dict) -> EndEffectorSpec:
    check_known_keys(spec.error, key, raw, END_EFFECTOR_KEYS)
    if "frame" not in raw or "task" not in raw:
        raise spec.error(key, "needs both 'frame' and 'task'")
    try:
        task = parse_task(raw["task"], f"{key}.task")
    except InputError as exc:
        raise spec.error(f"{key}.task", exc.detail, value=exc.value, valid=exc.valid) from None
    return EndEffectorSpec(frame=as_name(spec, f"{key}.frame", raw["frame"]), task=task)


# ---------------------------------------------------------------- seed
def parse_seed(spec: MechanismSpec, raw: Any) -> tuple[dict[str, Any], str | None]:
    """``seed:``, joint name -> a number, or a list of numbers for a multi-DOF joint; the key
    ``keyframe`` names an MJCF keyframe the other joints' values start from.

    Returns:
        The joint values and the keyframe (``None`` when not given).
    """
    raw = raw or {}
    if not isinstance(raw, dict):
        raise spec.error("seed", "expected a mapping joint -> value")
    seed: dict[str, Any] = {}
    keyframe = None
    for joint, value in raw.items():
        key = f"seed.{joint}"
        if joint == "keyframe":
            keyframe = as_name(spec, key, value)
        elif isinstance(value, list):
            seed[as_name(spec, key, joint)] = [
                as_float(spec, f"{key}[{k}]", v) for k, v in enumerate(value)
            ]
        else:
            seed[as_name(spec, key, joint)] = as_float(spec, key, value)
    return seed, keyframe


# ---------------------------------------------------------------- locked
def parse_locked(spec: MechanismSpec, raw: Any) -> dict[str, Any]:
    """``locked:``, joint name -> the value it is locked at (a number; a list for a
    multi-DOF joint): the joints are removed from the model."""
    raw = raw if raw is not None else {}
    if not isinstance(raw, dict):
        raise spec.error("locked", "expected a mapping joint -> value, e.g. {panda_joint3: 0}")
    out: dict[str, Any] = {}
    for joint, value in raw.items():
        key = f"locked.{joint}"
        name = as_name(spec, key, joint)
        if isinstance(value, list):
            out[name] = [as_float(spec, f"{key}[{k}]", v) for k, v in enumerate(value)]
        else:
            out[name] = as_float(spec, key, value)
    return out


# ---------------------------------------------------------------- rank_tol
def parse_rank_tol(spec: MechanismSpec, raw: Any) -> float | None:
    """``rank_tol:``, the relative tolerance on singular values for ranks, in (0, 0.1]."""
    if raw is None:
        return None
    tol = as_float(spec, "rank_tol", raw)
    if not 0 < tol <= 0.1:
        raise spec.error(
            "rank_tol",
            f"expected a relative tolerance in (0, 0.1], got {tol:g} (the default is 1e-9)",
            value=tol,
        )
    return tol


# ---------------------------------------------------------------- limits
def parse_limits(
    spec: MechanismSpec, raw: Any, actuated: list[str]
) -> dict[str, tuple[float, float]]:
    """``limits:``, actuator -> ``[lower, upper]`` or a positive symmetric bound [N·m or N]."""
    raw = raw or {}
    if not isinstance(raw, dict):
        raise spec.error("limits", "expected a mapping actuator -> [lower, upper]")
    limits: dict[str, tuple[float, float]] = {}
    for name, bounds in raw.items():
        key = f"limits.{name}"
        if str(name) not in actuated:
            raise spec.error(
                key,
                f"'{name}' is not an actuated joint ({format_choices(name, actuated)})",
                value=name,
                valid=actuated,
            )
        limits[str(name)] = _bounds(spec, key, bounds)
    return limits


def _bounds(spec: MechanismSpec, key: str, bounds: Any) -> tuple[float, float]:
    if isinstance(bounds, (int, float)) and not isinstance(bounds, bool):
        b = as_float(spec, key, bounds)
        if not b > 0:
            raise spec.error(
                key,
                f"a symmetric bound must be positive, got {b:g} (for one-sided or "
                "asymmetric bounds give [lower, upper])",
                value=b,
            )
        lo, hi = -b, b
    elif isinstance(bounds, list) and len(bounds) == 2:
        lo, hi = (as_float(spec, key, v) for v in bounds)
    else:
        raise spec.error(
            key, f"expected [lower, upper] or a symmetric bound, got {bounds!r}", value=bounds
        )
    if lo > hi:
        raise spec.error(key, f"lower bound {lo} exceeds upper bound {hi}", value=[lo, hi])
    return lo, hi


# ---------------------------------------------------------------- study
def parse_study(spec: MechanismSpec, raw: Any) -> dict[str, Any] | None:
    """``study:``, a mapping kept as is (its contents are validated by ``studies``)."""
    if raw is not None and not isinstance(raw, dict):
        raise spec.error("study", "expected a mapping (path, wrench, samples)")
    return dict(raw) if raw else None


# ---------------------------------------------------------------- gravity
def parse_gravity(spec: MechanismSpec, raw: Any) -> tuple[float, float, float] | None:
    """``gravity:``, the world gravity ``[gx, gy, gz]`` [m/s²] of the dynamics (``None``
    when absent: the default ``[0, 0, -9.81]``; ``[0, 0, 0]`` for none)."""
    if raw is None:
        return None
    return as_vec3(spec, "gravity", raw)
