"""A URDF spanning tree checked as XML before Pinocchio reads it.

urdfdom (Pinocchio's URDF reader) prints its complaints on the process's standard error and,
for some faults, goes on with a wrong model (``<mass value="abc"/>`` becomes a massless body;
a zero-length axis a joint that moves nothing). :func:`read_urdf` checks what the model
depends on, with the line of the culprit:

- the root element is ``<robot>``; links and joints are named, each name once;
- a joint's type is a URDF one; its ``<parent>`` and ``<child>`` name links of the file;
- the links form one tree: exactly one root link, no link the child of two joints, no cycle;
- numbers are numbers: ``origin`` xyz/rpy, ``axis`` (not zero-length on a moving joint),
  ``limit``, ``mass`` (not negative), ``inertia``, ``mimic`` multiplier and offset; a mimic
  joint follows a joint of the file.

The result, a :class:`UrdfTree`, lists the joints (with their mimic leaders) and the root link
for the model builder and for composition (:mod:`.compose`).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import format_choices
from .xmltree import XmlFile, parse_xml

__all__ = ["JOINT_TYPES", "MOVING_TYPES", "UrdfJoint", "UrdfTree", "read_urdf", "check_urdf"]

#: URDF joint types
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
#: joint types whose ``<axis>`` moves something (a zero-length one is refused)
MOVING_TYPES = ("revolute", "continuous", "prismatic", "planar")
_VEC3 = {"origin": ("xyz", "rpy"), "axis": ("xyz",)}
_LIMIT_ATTRS = ("lower", "upper", "effort", "velocity")
_INERTIA_ATTRS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


@dataclass(frozen=True)
class UrdfJoint:
    """A joint of a URDF as written.

    Attributes:
        name, type: the joint's name and URDF type.
        parent, child: the links it joins.
        mimic: the joint it mimics, or ``None``.
        line: the line of its ``<joint>`` element.
    """

    name: str
    type: str
    parent: str
    child: str
    mimic: str | None = None
    line: int | None = None


@dataclass
class UrdfTree:
    """A checked URDF.

    Attributes:
        xml: the parsed file (elements with their lines).
        name: the robot's name.
        links: link names in file order.
        joints: joint name -> :class:`UrdfJoint`, in file order.
        root_link: the one link that is no joint's child.
    """

    xml: XmlFile
    name: str
    links: list[str] = field(default_factory=list)
    joints: dict[str, UrdfJoint] = field(default_factory=dict)
    root_link: str = ""

    @property
    def path(self) -> Path:
        return self.xml.path

    @property
    def mimic_joints(self) -> dict[str, str]:
        """Mimic joint -> the joint it follows."""
        return {j.name: j.mimic for j in self.joints.values() if j.mimic is not None}


def read_urdf(path: str | Path) -> UrdfTree:
    """Parse and check a URDF file (see the module's docstring for what is checked).

    Raises:
        MechanismFileError: one line naming the file, the line, the element and what is
            wrong with it.
    """
    return check_urdf(parse_xml(path))


def check_urdf(xml: XmlFile) -> UrdfTree:
    """Check an already parsed URDF (see :func:`read_urdf`)."""
    root = xml.root
    if root.tag != "robot":
        raise xml.error(root, f"not a URDF: the root element is <{root.tag}>, expected <robot>")
    tree = UrdfTree(xml=xml, name=root.get("name", ""))
    link_els: dict[str, ET.Element] = {}
    for el in root.findall("link"):
        name = _name(xml, el, "link")
        if name in link_els:
            raise xml.error(
                el,
                f"link '{name}' is defined twice (also line {xml.line(link_els[name])})",
                value=name,
            )
        link_els[name] = el
        _check_link(xml, el, name)
    if not link_els:
        raise xml.error(root, "no <link>: nothing to build")
    tree.links = list(link_els)
    parent_of: dict[str, str] = {}
    for el in root.findall("joint"):
        joint = _check_joint(xml, el, tree, link_els)
        if joint.child in parent_of:
            raise xml.error(
                el,
                f"joint '{joint.name}': link '{joint.child}' is already the child of joint "
                f"'{parent_of[joint.child]}' (a URDF is a tree: every link has one parent)",
                value=joint.child,
            )
        parent_of[joint.child] = joint.name
        tree.joints[joint.name] = joint
    for joint in tree.joints.values():
        if joint.mimic is not None and joint.mimic not in tree.joints:
            el = _joint_el(root, joint.name)
            raise xml.error(
                el,
                f"joint '{joint.name}' mimics joint '{joint.mimic}', which the file does not "
                f"have ({format_choices(joint.mimic, tree.joints)})",
                value=joint.mimic,
                valid=list(tree.joints),
            )
    roots = [name for name in tree.links if name not in parent_of]
    if len(roots) != 1:
        if not roots:
            raise xml.error(root, "no root link: the joints form a cycle")
        shown = " and ".join(f"'{r}' (line {xml.line(link_els[r])})" for r in roots[:3])
        more = f" and {len(roots) - 3} more" if len(roots) > 3 else ""
        raise xml.error(
            link_els[roots[1]],
            f"{len(roots)} root links, {shown}{more}: a URDF has one root; join the others "
            "to the tree with a joint",
            valid=roots,
        )
    tree.root_link = roots[0]
    _check_cycles(xml, tree, parent_of, link_els)
    return tree


def _name(xml: XmlFile, el: ET.Element, what: str) -> str:
    name = el.get("name")
    if name is None or not name.strip():
        raise xml.error(el, f"a <{what}> without a name")
    return name


def _joint_el(root: ET.Element, name: str) -> ET.Element | None:
    return next((el for el in root.findall("joint") if el.get("name") == name), None)


def _numbers(xml: XmlFile, el: ET.Element, attr: str, n: int, owner: str) -> list[float]:
    text = el.get(attr)
    if text is None:
        return []
    try:
        vals = [float(v) for v in text.split()]
    except ValueError:
        vals = []
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        want = "a number" if n == 1 else f"{n} numbers"
        raise xml.error(
            el,
            f'{owner}: <{el.tag} {attr}="{text}">: expected {want}',
            key=f"<{el.tag}> {attr}",
            value=text,
        )
    return vals


def _check_link(xml: XmlFile, el: ET.Element, name: str) -> None:
    owner = f"link '{name}'"
    for inertial in el.findall("inertial"):
        for origin in inertial.findall("origin"):
            for attr in _VEC3["origin"]:
                _numbers(xml, origin, attr, 3, owner)
        for mass in inertial.findall("mass"):
            if mass.get("value") is None:
                raise xml.error(mass, f"{owner}: <mass> without a value", key="<mass> value")
            (m,) = _numbers(xml, mass, "value", 1, owner)
            if m < 0:
                raise xml.error(mass, f"{owner}: negative mass {m:g}", key="<mass> value", value=m)
        for inertia in inertial.findall("inertia"):
            for attr in _INERTIA_ATTRS:
                _numbers(xml, inertia, attr, 1, owner)
    for part in (*el.findall("visual"), *el.findall("collision")):
        for origin in part.findall("origin"):
            for attr in _VEC3["origin"]:
                _numbers(xml, origin, attr, 3, owner)


def _check_joint(
    xml: XmlFile, el: ET.Element, tree: UrdfTree, link_els: dict[str, ET.Element]
) -> UrdfJoint:
    name = _name(xml, el, "joint")
    if name in tree.joints:
        first = tree.joints[name].line
        raise xml.error(el, f"joint '{name}' is defined twice (also line {first})", value=name)
    owner = f"joint '{name}'"
    jtype = el.get("type")
    if jtype not in JOINT_TYPES:
        raise xml.error(
            el,
            f"{owner}: unknown type '{jtype}' ({format_choices(str(jtype), JOINT_TYPES)})",
            key="<joint> type",
            value=jtype,
            valid=JOINT_TYPES,
        )
    ends = {}
    for end in ("parent", "child"):
        sub = el.find(end)
        link = sub.get("link") if sub is not None else None
        if link is None:
            raise xml.error(el, f'{owner}: no <{end} link="..."/>', key=f"<{end}>")
        if link not in link_els:
            raise xml.error(
                sub,
                f"{owner}: its {end} link '{link}' is not a link of the file "
                f"({format_choices(link, link_els)})",
                key=f"<{end}> link",
                value=link,
                valid=list(link_els),
            )
        ends[end] = link
    if ends["parent"] == ends["child"]:
        raise xml.error(el, f"{owner}: parent and child are both link '{ends['parent']}'")
    for tag, attrs in _VEC3.items():
        for sub in el.findall(tag):
            for attr in attrs:
                vals = _numbers(xml, sub, attr, 3, owner)
                if tag == "axis" and jtype in MOVING_TYPES and vals and not any(vals):
                    raise xml.error(
                        sub,
                        f'{owner}: zero-length axis (xyz="{sub.get("xyz")}"): the joint '
                        "would move nothing",
                        key="<axis> xyz",
                        value=sub.get("xyz"),
                    )
    for sub in el.findall("limit"):
        for attr in _LIMIT_ATTRS:
            _numbers(xml, sub, attr, 1, owner)
    mimic = el.find("mimic")
    leader = None
    if mimic is not None:
        leader = mimic.get("joint")
        if not leader:
            raise xml.error(mimic, f"{owner}: <mimic> names no joint", key="<mimic> joint")
        for attr in ("multiplier", "offset"):
            _numbers(xml, mimic, attr, 1, owner)
    return UrdfJoint(name, jtype, ends["parent"], ends["child"], leader, xml.line(el))


def _check_cycles(
    xml: XmlFile, tree: UrdfTree, parent_of: dict[str, str], link_els: dict[str, ET.Element]
) -> None:
    """Every link reaches the root by following parents (else the joints close a cycle)."""
    parent_link = {j.child: j.parent for j in tree.joints.values()}
    done = {tree.root_link}
    for link in tree.links:
        path: list[str] = []
        cur = link
        while cur not in done:
            if cur in path:
                raise xml.error(
                    link_els[cur],
                    f"the joints form a cycle through link '{cur}' (joint "
                    f"'{parent_of[cur]}'): a URDF is a tree; cut the loop and declare it "
                    "under loops:",
                )
            path.append(cur)
            cur = parent_link[cur]
        done.update(path)
