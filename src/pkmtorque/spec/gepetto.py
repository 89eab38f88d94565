"""Gepetto's closed-loop convention: ``robot.yaml`` beside ``robot.urdf``.

The convention of Gepetto/example-parallel-robots::

    closed_loop: [['closedloop1_A', 'closedloop1_B']]   # frame pairs that must coincide
    type: ['6d']                                        # one per pair: 3d or 6d, any case
    name_mot: ['mot1', 'mot2']                          # actuated joints

``3d`` becomes a pkmtorque ``point`` loop (origins coincide), ``6d`` a ``frame`` loop
(placements coincide). The spanning tree is ``robot.urdf`` in the same folder, or the file an
optional ``urdf:`` key names. These files name no end-effector: pass one to
:func:`pkmtorque.load` (``end_effector=``, ``task=``) or on the command line
(``--end-effector FRAME --task ...``). The seed is the URDF's neutral configuration (or the
``seed=`` given to :func:`pkmtorque.load`); the loops are closed from there by the usual
assembly.

``joint_name`` / ``joint_type`` convert URDF joints as Gepetto's loader does
(:mod:`pkmtorque.model_edit`): ``SPHERICAL``, the universal joints ``UJOINT_XY``, ``UJOINT_ZY``,
... (any two of X, Y, Z) and ``FIXED``, in any case. A name the URDF does not have is ignored,
as Gepetto's loader ignores it, with a :class:`~pkmtorque.errors.PkmWarning`.

Errors are one-line :class:`~pkmtorque.errors.MechanismFileError` messages that use the
file's own keys (``closed_loop[0][1]``, ``name_mot[2]``, ``type[0]``), also for names the
model builder resolves later (an unknown frame or motor joint raises
:class:`~pkmtorque.errors.NameNotFound` located at ``robot.yaml:LINE: closed_loop[k][i]``).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

from ..errors import MechanismFileError, PkmWarning, format_choices
from .packages import path_kind
from .schema import LoopSpec, MechanismSpec
from .urdf import read_urdf
from .yaml_io import line_map

__all__ = ["GEPETTO_KEYS", "GEPETTO_TYPES", "CONVERSIONS", "conversion_kind", "parse_gepetto"]

#: Keys a Gepetto ``robot.yaml`` may hold (``urdf`` and ``name`` are pkmtorque additions).
GEPETTO_KEYS = ("closed_loop", "type", "name_mot", "joint_name", "joint_type", "urdf", "name")
#: Gepetto constraint type words (compared case-insensitively) -> pkmtorque loop types.
GEPETTO_TYPES = {"3d": "point", "6d": "frame"}
#: Gepetto's joint_type words: SPHERICAL, FIXED and the universal joints UJOINT_AB
CONVERSIONS = (
    "SPHERICAL",
    "FIXED",
    *(f"UJOINT_{a}{b}" for a in "XYZ" for b in "XYZ" if a != b),
)


def conversion_kind(word: str) -> str | None:
    """The canonical conversion for a ``joint_type`` word (any case), or ``None``."""
    word = str(word).strip().upper()
    return word if word in CONVERSIONS else None


class _Reader:
    """One ``robot.yaml`` being read: its lines, and the map from pkmtorque's keys to the
    file's own (names and lines) that the spec keeps for later messages."""

    def __init__(self, data: Any, path: Path):
        self.data = data
        self.path = path
        self.lines = line_map(data)
        self.spec_lines: dict[str, int] = dict(self.lines)
        self.key_names: dict[str, str] = {"loops": "closed_loop", "actuated": "name_mot"}

    def fail(self, key: str, message: str, **fields: Any) -> MechanismFileError:
        """An error about the file's own ``key``, at its line (or at its list's line)."""
        line = self.lines.get(key)
        if line is None and "[" in key:
            line = self.lines.get(key.split("[", 1)[0])
        return MechanismFileError(self.path, message, line, key=key, **fields)

    def name(self, key: str, value: Any, what: str) -> str:
        if isinstance(value, bool) or not isinstance(value, (str, int)) or not str(value).strip():
            raise self.fail(key, f"expected {what}, got {value!r}", value=value)
        return str(value).strip()

    def list(self, key: str, value: Any, what: str) -> list:
        if not isinstance(value, (list, tuple)):
            raise self.fail(key, f"expected a list of {what}, got {value!r}", value=value)
        return list(value)

    def alias(self, core: str, own: str) -> None:
        """Messages about pkmtorque's ``core`` key name the file's ``own`` key, at its line."""
        self.key_names[core] = own
        if own in self.lines:
            self.spec_lines[core] = self.lines[own]

    def check_keys(self) -> None:
        for key in self.data:
            if key not in GEPETTO_KEYS:
                raise self.fail(
                    str(key),
                    f"unknown key '{key}' in a Gepetto robot.yaml "
                    f"({format_choices(str(key), GEPETTO_KEYS)})",
                    value=key,
                    valid=GEPETTO_KEYS,
                )

    def urdf(self) -> Path:
        """The URDF beside the file: ``robot.urdf``, or the one ``urdf:`` names."""
        given = "urdf" in self.data
        model_file = self.path.parent / self.name(
            "urdf", self.data.get("urdf", "robot.urdf"), "a file name"
        )
        if path_kind(model_file) != "file":
            how = (
                ""
                if given
                else " (Gepetto's convention: robot.urdf beside robot.yaml; "
                "or name it with 'urdf: FILE')"
            )
            raise self.fail("urdf", f"no such file: {model_file}{how}", value=str(model_file))
        return model_file

    def loops(self) -> list[LoopSpec]:
        """One loop per ``closed_loop`` pair, of the matching ``type``."""
        pairs = self.list(
            "closed_loop", self.data.get("closed_loop"), "frame-name pairs [[A, B], ...]"
        )
        if "type" not in self.data:
            raise self.fail(
                "closed_loop",
                "missing 'type': one constraint type per closed_loop pair (valid: 3d, 6d)",
            )
        types = self.list("type", self.data["type"], "constraint types (3d or 6d)")
        if len(types) != len(pairs):
            raise self.fail(
                "type",
                f"{len(types)} type{'s' if len(types) != 1 else ''} for {len(pairs)} "
                f"closed_loop pair{'s' if len(pairs) != 1 else ''}: give one type (3d or 6d) "
                "per pair",
            )
        if "closed_loop" in self.lines:
            self.spec_lines["loops"] = self.lines["closed_loop"]
        return [self.loop(k, pair, word) for k, (pair, word) in enumerate(zip(pairs, types))]

    def loop(self, k: int, pair: Any, word: Any) -> LoopSpec:
        key, tkey = f"closed_loop[{k}]", f"type[{k}]"
        if not isinstance(pair, (list, tuple)) or len(pair) != 2:
            raise self.fail(key, f"expected a pair of frame names [A, B], got {pair!r}")
        fa = self.name(f"{key}[0]", pair[0], "a frame name")
        fb = self.name(f"{key}[1]", pair[1], "a frame name")
        if fa == fb:
            raise self.fail(key, f"both frames are '{fa}': a closure joins two frames")
        if not isinstance(word, str) or word.strip().lower() not in GEPETTO_TYPES:
            raise self.fail(
                tkey,
                f"unknown constraint type {word!r} (valid: 3d, 6d)",
                value=word,
                valid=GEPETTO_TYPES,
            )
        own_keys = {
            "": key,
            ".frames": key,
            ".frames[0]": f"{key}[0]",
            ".frames[1]": f"{key}[1]",
            ".type": tkey,
            ".name": key,
        }
        for sub, own in own_keys.items():
            self.alias(f"loops[{k}]{sub}", own)
        ltype = GEPETTO_TYPES[word.strip().lower()]
        return LoopSpec(name=f"closure{k + 1}", type=ltype, frames=(fa, fb))

    def conversions(self, urdf_joints: list[str]) -> dict[str, str]:
        """``joint_name`` -> ``joint_type``, for the joints the URDF has (the others are
        ignored with a warning, as Gepetto's loader ignores them)."""
        names = self.data.get("joint_name")
        types = self.data.get("joint_type")
        if names is None and types is None:
            return {}
        if names is None or types is None:
            given, missing = (
                ("joint_name", "joint_type") if types is None else ("joint_type", "joint_name")
            )
            raise self.fail(given, f"'{given}' without '{missing}': give both, one type per joint")
        names = self.list("joint_name", names, "joint names")
        types = self.list("joint_type", types, "joint types")
        if len(names) != len(types):
            raise self.fail(
                "joint_type",
                f"{len(types)} joint_type entries for {len(names)} joint_name entries: give "
                "one type per joint",
            )
        out: dict[str, str] = {}
        ignored: list[str] = []
        for k, (name, word) in enumerate(zip(names, types)):
            joint = self.name(f"joint_name[{k}]", name, "a joint name")
            kind = conversion_kind(word) if isinstance(word, str) else None
            if kind is None:
                raise self.fail(
                    f"joint_type[{k}]",
                    f"unknown joint conversion {word!r} for joint '{joint}' "
                    f"({format_choices(str(word).upper(), CONVERSIONS)})",
                    value=word,
                    valid=CONVERSIONS,
                )
            if joint in out:
                raise self.fail(f"joint_name[{k}]", f"joint '{joint}' is listed twice", value=joint)
            if joint not in urdf_joints:
                ignored.append(joint)
                continue
            out[joint] = kind
        if ignored:
            line = self.lines.get("joint_name")
            where = f"{self.path}:{line}" if line is not None else str(self.path)
            warnings.warn(
                PkmWarning(
                    f"{where}: joint_name: {len(ignored)} joint{'s' if len(ignored) > 1 else ''} "
                    f"the URDF does not have, ignored as Gepetto's loader ignores them: "
                    f"{', '.join(ignored)}"
                ),
                stacklevel=5,  # the caller of pkmtorque.load
            )
        return out

    def motors(self) -> list[str]:
        """The actuated joints of ``name_mot``, distinct."""
        if "name_mot" not in self.data:
            raise MechanismFileError(
                self.path,
                "missing 'name_mot': the actuated joints, e.g. name_mot: ['mot1', 'mot2']",
            )
        motors = self.list("name_mot", self.data["name_mot"], "joint names")
        if not motors:
            raise self.fail("name_mot", "expected at least one actuated joint")
        actuated: list[str] = []
        for k, mot in enumerate(motors):
            key = f"name_mot[{k}]"
            joint = self.name(key, mot, "a joint name")
            if joint in actuated:
                raise self.fail(key, f"joint '{joint}' is listed twice", value=joint)
            actuated.append(joint)
            self.alias(f"actuated[{k}]", key)
        if "name_mot" in self.lines:
            self.spec_lines["actuated"] = self.lines["name_mot"]
        return actuated


def parse_gepetto(data: Any, path: str | Path) -> MechanismSpec:
    """Validate a Gepetto ``robot.yaml`` mapping into a :class:`MechanismSpec`.

    Args:
        data: the mapping read from the file (line-aware, from
            :func:`pkmtorque.spec.yaml_io.read_yaml`, or a plain dict).
        path: the ``robot.yaml`` file; the URDF is looked up beside it.

    Returns:
        A spec with one loop per ``closed_loop`` pair (named ``closure1``, ``closure2``, ...),
        ``actuated`` from ``name_mot``, the joint conversions, no end-effector and the
        neutral configuration as seed.

    Warns:
        PkmWarning: ``joint_name`` lists joints the URDF does not have (they are ignored).

    Raises:
        MechanismFileError: a missing or malformed key, an unknown constraint type, lengths of
            ``closed_loop`` and ``type`` that disagree, or a missing URDF; one line naming the
            file, the line and the key.
    """
    path = Path(path)
    if not isinstance(data, dict):
        raise MechanismFileError(
            path, "expected a mapping with keys closed_loop, type, name_mot (Gepetto's convention)"
        )
    reader = _Reader(data, path)
    reader.check_keys()
    model_file = reader.urdf()
    name = str(data.get("name") or path.parent.resolve().name or model_file.stem)
    loops = reader.loops()
    actuated = reader.motors()
    conversions = reader.conversions(list(read_urdf(model_file).joints))
    return MechanismSpec(
        name=name,
        model_file=model_file,
        loops=loops,
        actuated=actuated,
        conversions=conversions,
        path=path,
        model_format="urdf",
        lines=reader.spec_lines,
        description="Gepetto closed-loop robot.yaml",
        key_names=reader.key_names,
    )
