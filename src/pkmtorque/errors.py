"""The one exception hierarchy of pkmtorque.

Every error the library raises on purpose derives from :class:`PkmError`, so a caller can
catch them all in one place (the CLI maps them to exit codes: :class:`InputError` and its
subclasses are the user's input, exit 2; the others are failures of a valid request, exit 1).
Errors that concern a name carry the bad name *and* the valid alternatives.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from typing import Any

__all__ = [
    "PkmError",
    "InputError",
    "MechanismFileError",
    "NameNotFound",
    "ShapeError",
    "MissingDependency",
    "KinematicsError",
    "AssemblyError",
    "BranchJumpError",
    "SingularityError",
    "InfeasibleError",
    "PkmWarning",
    "format_choices",
    "check_known_keys",
    "as_float_array",
    "require_finite",
]


def format_choices(name: str, valid: Iterable[str], limit: int = 12) -> str:
    """Say which names are valid, closest first when there are many.

    Args:
        name: the name the user gave.
        valid: every valid name.
        limit: list them all up to this many; beyond it, only the closest.

    Returns:
        A phrase such as ``"valid: A, B, C"`` or ``"closest: bar, base (of 42)"``.
    """
    valid = list(dict.fromkeys(str(v) for v in valid))
    if not valid:
        return "there are none"
    if len(valid) <= limit:
        return "valid: " + ", ".join(valid)
    close = difflib.get_close_matches(str(name), valid, n=5, cutoff=0.3)
    if not close:
        close = valid[:5]
    return f"closest: {', '.join(close)} (of {len(valid)})"


class PkmError(Exception):
    """Base of every error pkmtorque raises on purpose.

    Errors are structured: the one-line message ``str(err)`` is composed from the fields
    below (``location: key: detail``), so that callers (the CLI above all) restate an error
    in their own terms, e.g. name the option that set ``key``, from the fields alone; nothing
    ever parses a message.

    Attributes:
        detail: what is wrong, without where.
        key: the input concerned, as the library names it: a dotted key of a mechanism file
            (``actuated[3]``, ``loops[0].frames[1]``) or a parameter (``pose``, ``wrench``,
            ``samples``, ``hold.rz``, ``end_effector``, ``task``); ``None`` if none.
        location: where: ``"m.yaml:12"``, ``"m.yaml"``, a mechanism's name; ``None`` if none.
        value: the offending value, where there is one.
        valid: the valid alternatives, where they are known (a list), else ``None``.
    """

    def __init__(
        self,
        detail: str = "",
        *,
        key: str | None = None,
        location: str | None = None,
        value: Any = None,
        valid: Iterable[Any] | None = None,
    ):
        self.detail = str(detail)
        self.key = key
        self.location = location
        self.value = value
        self.valid = list(valid) if valid is not None else None
        super().__init__(self.compose())

    def compose(self) -> str:
        """The one-line message from the fields: ``location: key: detail``."""
        parts = [p for p in (self.location, self.key) if p]
        # a newline in a user's name must not split the one-line message
        return ": ".join([*parts, self.detail]).replace("\n", "\\n").replace("\r", "\\r")

    def restated(self, **fields: Any) -> PkmError:
        """A copy with some fields replaced (``key=``, ``location=``, ``detail=``) and the
        message composed anew; the type and every other attribute are kept."""
        out = _rebuild(type(self), dict(self.__dict__), self.args)
        for name, value in fields.items():
            if name not in ("detail", "key", "location", "value", "valid"):
                raise TypeError(f"restated: unknown field {name!r}")
            setattr(out, name, value)
        out.args = (out.compose(),)
        return out

    def __str__(self) -> str:
        return self.args[0] if self.args else ""

    def __reduce__(self):
        # pickled whole (workers of a distributed sweep send errors back): the subclasses'
        # constructors take other arguments than ``args``
        return _rebuild, (type(self), dict(self.__dict__), self.args)


def check_known_keys(error, key: str, item: Iterable[Any], valid: Iterable[str]) -> None:
    """Refuse a sub-key of the mapping ``item`` (at ``key``) that is not in ``valid``.

    Args:
        error: ``error(key, detail, **fields) -> PkmError``, the caller's error factory (a
            file's line-locating one, e.g. ``MechanismSpec.error``).
        key: where the mapping sits (``loops[0]``); the error names ``key.sub``.
        item: the mapping (its keys are checked).
        valid: the keys it may have.
    """
    valid = tuple(valid)
    for sub in item:
        if sub not in valid:
            raise error(
                f"{key}.{sub}",
                f"unknown key '{sub}' ({format_choices(str(sub), valid)})",
                value=sub,
                valid=valid,
            )


def _rebuild(cls: type, state: dict, args: tuple) -> PkmError:
    out = Exception.__new__(cls)
    out.__dict__.update(state)
    out.args = args
    return out


class InputError(PkmError):
    """The user's input is wrong: a file, a key, a name, a value or an array shape."""


class MechanismFileError(InputError):
    """A mechanism file (YAML, URDF, MJCF) is missing, unreadable or malformed.

    Attributes:
        path: the file concerned.
        line: 1-based line number where the parser knows it, else ``None``.
    """

    def __init__(self, path, message: str, line: int | None = None, **fields: Any):
        self.path = str(path)
        self.line = line
        where = f"{self.path}:{line}" if line is not None else self.path
        fields.setdefault("location", where)
        super().__init__(message, **fields)


class NameNotFound(InputError):
    """A frame, joint, link, loop, task coordinate or method name does not exist.

    Attributes:
        kind: what was looked for (``"frame"``, ``"joint"``, ...).
        name: the name given.
        valid: the names that exist.
    """

    def __init__(self, kind: str, name: str, valid: Iterable[str], where: str = "", **fields):
        self.kind = kind
        self.name = name
        valid = list(valid)
        if where and "key" not in fields:
            fields["key"] = where
        super().__init__(
            f"unknown {kind} '{name}' ({format_choices(name, valid)})",
            value=name,
            valid=valid,
            **fields,
        )


class ShapeError(InputError):
    """An array has the wrong shape, or holds NaN or infinite values."""


class MissingDependency(PkmError):
    """An optional dependency is not installed; the message says how to install it."""


class KinematicsError(PkmError):
    """Kinematics failed: a pose is unreachable or a solver did not converge.

    Attributes:
        residual: the norm of the remaining residual when it gave up (``None`` if unknown).
    """

    def __init__(self, message: str, residual: float | None = None, **fields: Any):
        self.residual = residual
        super().__init__(message, **fields)


class AssemblyError(KinematicsError):
    """The seed configuration's loops cannot be closed.

    Attributes:
        loop: name of the loop that stays most open.
        residual: how far it stays open [m or rad].
    """

    def __init__(
        self, message: str, loop: str | None = None, residual: float | None = None, **fields
    ):
        self.loop = loop
        super().__init__(message, residual, **fields)


class BranchJumpError(KinematicsError):
    """Path continuation would jump to another working or assembly mode.

    Attributes:
        index: the path sample at which the jump was detected.
    """

    def __init__(self, message: str, index: int, residual: float | None = None, **fields):
        self.index = index
        super().__init__(message, residual, **fields)


class SingularityError(PkmError):
    """The configuration is singular: j is undefined or loses rank.

    Attributes:
        kind: ``"task"`` (the end-effector loses a direction: J_e G rank-deficient),
            ``"actuation"`` (the actuators lose control of a direction: j rank-deficient),
            ``"constraint"`` (the loop Jacobian changes rank) or ``"square"`` (a square
            sub-matrix of j is singular).
        sigma_min: the smallest singular value found.
        index: the sample index in a batch, else ``None``.
    """

    def __init__(
        self, message: str, kind: str, sigma_min: float, index: int | None = None, **fields
    ):
        self.kind = kind
        self.sigma_min = float(sigma_min)
        self.index = index
        super().__init__(message, **fields)


class InfeasibleError(PkmError):
    """No torque distribution satisfies the bounds.

    Attributes:
        violation: the smallest achievable bound violation [N·m or N].
    """

    def __init__(self, message: str, violation: float, **fields: Any):
        self.violation = float(violation)
        super().__init__(message, **fields)


class PkmWarning(UserWarning):
    """Something pkmtorque did on the user's behalf that they should know of (a name a file
    gives that is ignored, a value adjusted); ``warnings.warn`` carries it, the CLI shows it
    on standard error."""


def as_float_array(value, what: str):
    """``np.asarray(value, dtype=float)``, with a :class:`ShapeError` naming ``what`` for text,
    ragged lists, complex numbers or anything else that is not an array of real numbers."""
    import numpy as np

    if isinstance(value, (str, bytes)) or value is None:
        raise ShapeError(f"{what}: expected numbers, got {value!r}")
    try:
        if np.iscomplexobj(value):
            raise TypeError
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ShapeError(f"{what}: expected an array of real numbers, got {value!r:.60}") from None


def require_finite(arr, key: str) -> None:
    """Raise a :class:`ShapeError` keyed ``key`` where ``arr`` holds NaN or infinite values."""
    import numpy as np

    if not np.all(np.isfinite(arr)):
        raise ShapeError("NaN or infinite values", key=key)
