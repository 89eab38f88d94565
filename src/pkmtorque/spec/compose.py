"""Mechanisms composed of several URDFs: ``urdf:`` as a list of parts, merged into one tree.

A part is ``{file, prefix, parent, xyz, rpy}``::

    urdf:
      - {file: "package://example-robot-data/robots/panda_description/urdf/panda.urdf",
         prefix: l_, xyz: [-0.5, 0, 0]}
      - {file: box.urdf, prefix: b_}
      - {file: tool.urdf, prefix: t_, parent: l_panda_hand, xyz: [0, 0, 0.1]}

- ``file``: a path (relative to the mechanism file) or a ``package://`` URL, found as the
  viewer finds meshes (:mod:`.packages`: ``ROS_PACKAGE_PATH``, example-robot-data, ...);
- ``prefix``: prepended to every link, joint and material name of the part (default none);
- ``parent``: a link of an earlier part (its prefixed name) the part's root link is fixed to;
  default the world (a link ``world`` the composition adds);
- ``xyz`` [m], ``rpy`` [rad]: the root link's placement in the parent.

:func:`parse_parts` validates the list (no URDF is read yet); :func:`compose_urdf` reads each
part's URDF (checked as XML, :mod:`.urdf`), prefixes its names, fixes its root link to its
parent with a fixed joint ``<prefix>weld`` and returns the merged URDF as XML text, whose mesh
paths are made absolute where the mesh is found (kept as written otherwise: the model does
not need meshes). The XML is edited with ElementTree, never with text substitution.
"""

from __future__ import annotations

import copy
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import check_known_keys, format_choices
from .packages import candidates, path_kind, resolve_package
from .schema import MechanismSpec, UrdfPart
from .sections import as_name, as_vec3
from .urdf import UrdfJoint, read_urdf

__all__ = ["PART_KEYS", "WORLD", "parse_parts", "compose_urdf", "Composition"]

#: keys of one ``urdf:`` part
PART_KEYS = ("file", "prefix", "parent", "xyz", "rpy")
#: the link the composition adds for parts fixed to the world
WORLD = "world"


def parse_parts(spec: MechanismSpec, raw: list, base: Path) -> tuple[UrdfPart, ...]:
    """Validate ``urdf:`` given as a list of parts (see the module's docstring).

    Args:
        spec: the spec being built (for its lines and errors).
        raw: the list as read from YAML.
        base: the folder relative paths resolve against.

    Raises:
        MechanismFileError: at ``urdf[k]...``: a bad key or value, a file that is not found
            (listing where a ``package://`` URL was looked for), or a prefix used twice.
    """
    if not raw:
        raise spec.error("urdf", "expected a file, or a non-empty list of parts {file, prefix}")
    parts: list[UrdfPart] = []
    for k, item in enumerate(raw):
        key = f"urdf[{k}]"
        if isinstance(item, str):
            item = {"file": item}
        if not isinstance(item, dict):
            raise spec.error(key, "expected a mapping {file, prefix, parent, xyz, rpy}")
        check_known_keys(spec.error, key, item, PART_KEYS)
        if "file" not in item:
            raise spec.error(key, "missing 'file': the part's URDF (a path or package:// URL)")
        source = as_name(spec, f"{key}.file", item["file"])
        prefix = item.get("prefix", "")
        if prefix is None or prefix == "":
            prefix = ""
        else:
            prefix = as_name(spec, f"{key}.prefix", prefix)
        if any(p.prefix == prefix for p in parts):
            raise spec.error(
                f"{key}.prefix",
                f"prefix '{prefix}' is used by an earlier part: give each part its own prefix",
                value=prefix,
            )
        parent = item.get("parent")
        if parent is not None:
            parent = as_name(spec, f"{key}.parent", parent)
        parts.append(
            UrdfPart(
                file=_find(spec, f"{key}.file", source, base),
                source=source,
                prefix=prefix,
                parent=parent,
                xyz=as_vec3(spec, f"{key}.xyz", item.get("xyz", [0, 0, 0])),
                rpy=as_vec3(spec, f"{key}.rpy", item.get("rpy", [0, 0, 0])),
            )
        )
    return tuple(parts)


def _find(spec: MechanismSpec, key: str, source: str, base: Path) -> Path:
    if source.startswith("package://"):
        found = resolve_package(source, base)
        if found is None:
            tried = candidates(source, base)
            shown = ", ".join(str(t) for t in tried[:4])
            more = f" and {len(tried) - 4} more" if len(tried) > 4 else ""
            raise spec.error(
                key,
                f"'{source}' not found (looked for {shown}{more}); add its package folder to "
                "ROS_PACKAGE_PATH",
                value=source,
            )
        return found
    path = base / source
    kind = path_kind(path)
    if kind != "file":
        what = {"folder": "a folder, not a URDF file", "missing": "no such file"}.get(kind, kind)
        raise spec.error(key, f"{str(path)[:200]}: {what}", value=source)
    return path


@dataclass
class Composition:
    """The merged URDF of a composed mechanism.

    Attributes:
        xml: the merged URDF as XML text.
        joints: every joint, prefixed, with its part's index.
        links: every link, prefixed, in order.
    """

    xml: str
    joints: dict[str, UrdfJoint] = field(default_factory=dict)
    links: list[str] = field(default_factory=list)

    @property
    def mimic_joints(self) -> dict[str, str]:
        """Mimic joint -> the joint it follows (prefixed names)."""
        return {j.name: j.mimic for j in self.joints.values() if j.mimic is not None}


def compose_urdf(spec: MechanismSpec) -> Composition:
    """Merge the parts of a composed spec into one URDF (see the module's docstring).

    Raises:
        MechanismFileError: a part's URDF is invalid (at its own file and line), a name
            two parts share (give them prefixes), or a ``parent`` that is no link of an
            earlier part (at ``urdf[k].parent``).
    """
    robot = ET.Element("robot", {"name": spec.name or "composed"})
    out = Composition(xml="")
    owner: dict[str, int] = {}  # link or joint name -> part index
    needs_world = any(p.parent is None for p in spec.parts)
    if needs_world:
        ET.SubElement(robot, "link", {"name": WORLD})
        owner[WORLD] = -1
    for k, part in enumerate(spec.parts):
        tree = read_urdf(part.file)
        prefix = part.prefix
        links = [prefix + name for name in tree.links]
        joints = {prefix + name: j for name, j in tree.joints.items()}
        weld = f"{prefix or f'part{k}_'}weld"
        for name in [*links, *joints, weld]:
            if name in owner:
                other = "the world link" if owner[name] < 0 else f"urdf[{owner[name]}]"
                raise spec.error(
                    f"urdf[{k}].prefix",
                    f"name '{name}' of {part.source} is also in {other}: give the parts "
                    "different prefixes",
                    value=name,
                )
            owner[name] = k
        parent = part.parent or WORLD
        if part.parent is not None and part.parent not in out.links:
            raise spec.error(
                f"urdf[{k}].parent",
                f"'{part.parent}' is not a link of an earlier part "
                f"({format_choices(part.parent, out.links)})",
                value=part.parent,
                valid=list(out.links),
            )
        for el in _prefixed(tree.xml.root, prefix, part.file):
            robot.append(el)
        joint = ET.SubElement(robot, "joint", {"name": weld, "type": "fixed"})
        ET.SubElement(joint, "origin", {"xyz": _vec(part.xyz), "rpy": _vec(part.rpy)})
        ET.SubElement(joint, "parent", {"link": parent})
        ET.SubElement(joint, "child", {"link": prefix + tree.root_link})
        out.links.extend(links)
        for name, j in joints.items():
            out.joints[name] = UrdfJoint(
                name,
                j.type,
                prefix + j.parent,
                prefix + j.child,
                prefix + j.mimic if j.mimic is not None else None,
                j.line,
            )
    if needs_world:
        out.links.insert(0, WORLD)
    out.xml = ET.tostring(robot, encoding="unicode")
    return out


def _vec(v: tuple[float, float, float]) -> str:
    return " ".join(repr(float(x)) for x in v)


#: (element path, attribute) pairs that hold a link, joint or material name
_RENAMED = (
    ("link", "name"),
    ("joint", "name"),
    ("joint/parent", "link"),
    ("joint/child", "link"),
    ("joint/mimic", "joint"),
    ("material", "name"),
    ("link/visual/material", "name"),
    ("link/collision/material", "name"),
)
#: top-level elements a merged tree keeps (transmissions, gazebo tags etc. are dropped)
_KEPT = ("link", "joint", "material")


def _prefixed(root: ET.Element, prefix: str, file: Path) -> list[ET.Element]:
    """Copies of a part's links, joints and materials, names prefixed, meshes absolute."""
    robot = copy.deepcopy(root)
    for path, attr in _RENAMED:
        for el in robot.findall(path):
            if el.get(attr) is not None:
                el.set(attr, prefix + el.get(attr))
    for mesh in robot.iter("mesh"):
        name = mesh.get("filename")
        if name:
            mesh.set("filename", _absolute_mesh(name, file))
    return [el for el in robot if el.tag in _KEPT]


def _absolute_mesh(name: str, file: Path) -> str:
    """A mesh path made absolute when the file is found; as written otherwise."""
    base = file.resolve().parent
    if name.startswith("package://"):
        found = resolve_package(name, base)
    elif name.startswith("file://"):
        return name
    else:
        cand = Path(name) if Path(name).is_absolute() else base / name
        found = cand if path_kind(cand) == "file" else None
    return str(found.resolve()) if found is not None else name
