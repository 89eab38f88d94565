"""MJCF (MuJoCo XML) mechanisms: the body tree through Pinocchio, the loops from ``<equality>``.

The spanning tree is parsed by Pinocchio (``pin.buildModelFromMJCF``: joints, bodies, sites as
frames, the ``ref`` reference configuration ``qpos0``). The loop closures, actuators and the
checks are read here from the XML itself, with line numbers:

- ``<connect body1 body2 anchor>`` -> a ``point`` loop: a frame declared on ``body1`` at
  ``anchor`` (``body1``'s frame) and the matching point on ``body2`` computed, as MuJoCo
  does, at the reference configuration ``qpos0`` (joint ``ref`` values; the configuration the
  XML draws). ``body2`` defaults to the world.
- ``<weld body1 body2 relpose anchor>`` -> a ``frame`` loop: a frame on ``body2`` at
  ``anchor``, and on ``body1`` the same frame through ``relpose`` (body2 relative to body1;
  when its quaternion is zero, the default, the relative pose at ``qpos0``).
- the site forms ``<connect site1 site2>`` (site origins coincide) and ``<weld site1 site2>``
  (site frames coincide) join the two sites directly.
- ``<actuator>``: every child with ``joint=`` (``motor``, ``position``, ``velocity``,
  ``general``, ...) is an actuated joint, in document order. tau is the joint torque or
  force (``gear`` is not applied).

Equalities with ``active="false"`` are skipped; ``joint``, ``tendon``, ``flex`` and
``distance`` equalities are refused. No end-effector is read from the file: name a site (or a
body) with ``end_effector=``/``task=`` (``--end-effector SITE --task ...``). The seed is
``qpos0`` (the joints' ``ref`` values), so draw the XML in the wanted working mode, or a
``<keyframe><key name=...>`` named by ``seed={"keyframe": NAME}`` (``--keyframe NAME``);
either is checked against the joints' ranges like any seed.

Joint ranges are the file's, in its units, whatever ``ref`` says: Pinocchio 4.1 shifts a
hinge's or slide's range by ``-ref`` while configurations stay in MuJoCo's units (qpos, as
keyframes give them), which would refuse legal poses, and under ``angle="degree"`` converts
slide ranges as angles; both are undone here.

Pinocchio 4.1's MJCF parser keeps only the first body under ``<worldbody>`` (the others
vanish with their joints): detected, and refused with the fix (wrap the top-level bodies in
one jointless root body). It also ignores the placement (``pos``, orientation) of a jointless
root body and drops the sites of the world and of that body (both restored here), reads
upper-case (extrinsic) ``eulerseq`` axes as intrinsic ones, and does not normalise
``axisangle`` axes (both refused with the fix).
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.parsers import expat

import numpy as np
import pinocchio as pin

from ..configuration import joint_names
from ..errors import MechanismFileError, NameNotFound
from .packages import path_kind
from .schema import FrameDecl, LoopSpec, MechanismSpec

__all__ = ["read_mjcf", "build_mjcf_tree", "EQUALITY_LOOPS"]

#: MJCF equality elements that close loops -> pkmtorque loop types.
EQUALITY_LOOPS = {"connect": "point", "weld": "frame"}
_REFUSED_EQUALITIES = ("joint", "tendon", "flex", "flexvert", "distance")
_TRANSMISSIONS = ("tendon", "site", "body", "cranksite", "slidersite", "refsite")
_BODY = pin.FrameType.BODY
_OP = pin.FrameType.OP_FRAME


class _Xml:
    """An MJCF file parsed with the line of every element."""

    def __init__(self, path: Path):
        self.path = path
        try:
            text = path.read_bytes()
        except OSError as exc:
            raise MechanismFileError(path, f"cannot read: {exc.strerror or exc}") from None
        builder = ET.TreeBuilder()
        parser = expat.ParserCreate()
        self._lines: dict[ET.Element, int] = {}

        def start(tag: str, attrs: dict[str, str]) -> None:
            self._lines[builder.start(tag, attrs)] = parser.CurrentLineNumber

        parser.StartElementHandler = start
        parser.EndElementHandler = builder.end
        parser.CharacterDataHandler = builder.data
        try:
            parser.Parse(text, True)
        except expat.ExpatError as exc:
            raise MechanismFileError(
                path, f"malformed XML: {expat.ErrorString(exc.code)}", exc.lineno
            ) from None
        self.root: ET.Element = builder.close()
        if self.root.tag != "mujoco":
            raise MechanismFileError(
                path,
                f"not an MJCF file: the root element is <{self.root.tag}>, expected <mujoco>",
                1,
            )
        for inc in self.root.iter("include"):
            raise self.error(
                inc, "<include> is not supported: merge the included file into this one"
            )
        self.worldbody = self.root.find("worldbody")
        if self.worldbody is None:
            raise MechanismFileError(path, "no <worldbody>: nothing to build", 1)
        compiler = self.root.find("compiler")
        attrs = compiler.attrib if compiler is not None else {}
        self.degrees = attrs.get("angle", "degree") != "radian"
        self.eulerseq = attrs.get("eulerseq", "xyz")

    def line(self, el: ET.Element) -> int | None:
        return self._lines.get(el)

    def error(self, el: ET.Element, message: str, **fields) -> MechanismFileError:
        """An error about an element, at its line (``key=``, ``value=``: the error's fields)."""
        return MechanismFileError(self.path, message, self.line(el), **fields)

    def location(self, el: ET.Element) -> str:
        """Where an element is: ``file:line`` (``file`` when the line is unknown)."""
        line = self.line(el)
        return f"{self.path}:{line}" if line is not None else str(self.path)

    def numbers(self, el: ET.Element, attr: str, n: int, default: str | None = None) -> np.ndarray:
        """A whitespace-separated vector attribute of exactly n finite numbers."""
        text = el.get(attr, default)
        if text is None:
            raise self.error(el, f"missing '{attr}' ({n} numbers)", key=f"<{el.tag}>")
        try:
            vals = np.array([float(v) for v in text.split()])
        except ValueError:
            raise self.error(
                el, f"expected {n} numbers, got '{text}'", key=f"<{el.tag}> {attr}", value=text
            ) from None
        if vals.size != n or not np.all(np.isfinite(vals)):
            raise self.error(
                el,
                f"expected {n} finite numbers, got '{text}'",
                key=f"<{el.tag}> {attr}",
                value=text,
            )
        return vals

    def local_pose(self, el: ET.Element) -> pin.SE3:
        """An element's ``pos`` and orientation (quat, euler, axisangle, xyaxes, zaxis)."""
        pos = self.numbers(el, "pos", 3, "0 0 0")
        rot = np.eye(3)
        if el.get("quat") is not None:
            w, x, y, z = self.numbers(el, "quat", 4)
            rot = pin.Quaternion(w, x, y, z).normalized().toRotationMatrix()
        elif el.get("axisangle") is not None:
            ax, ay, az, ang = self.numbers(el, "axisangle", 4)
            axis = np.array([ax, ay, az])
            rot = pin.AngleAxis(self.angle(ang), axis / np.linalg.norm(axis)).matrix()
        elif el.get("euler") is not None:
            angles = [self.angle(a) for a in self.numbers(el, "euler", 3)]
            rot = np.eye(3)
            seq = self.eulerseq
            for ax, ang in zip(seq, angles):
                r = pin.AngleAxis(ang, np.eye(3)["xyz".index(ax.lower())]).matrix()
                rot = rot @ r if ax.islower() else r @ rot
        elif el.get("xyaxes") is not None:
            v = self.numbers(el, "xyaxes", 6)
            x = v[:3] / np.linalg.norm(v[:3])
            y = v[3:] - (v[3:] @ x) * x
            y /= np.linalg.norm(y)
            rot = np.column_stack([x, y, np.cross(x, y)])
        elif el.get("zaxis") is not None:
            z = self.numbers(el, "zaxis", 3)
            rot = pin.Quaternion.FromTwoVectors(
                np.array([0.0, 0.0, 1.0]), z / np.linalg.norm(z)
            ).toRotationMatrix()
        return pin.SE3(rot, pos)

    def angle(self, value: float) -> float:
        """An angle of the file in radians (``<compiler angle=...>``)."""
        return math.radians(value) if self.degrees else float(value)


def _parse_model(xml: _Xml) -> pin.Model:
    try:
        return pin.buildModelFromMJCF(str(xml.path))
    except Exception as exc:  # noqa: BLE001 - Pinocchio raises ValueError, RuntimeError, ...
        text = str(exc).strip()
        first = text.splitlines()[0] if text else type(exc).__name__
        raise MechanismFileError(xml.path, f"invalid MJCF (Pinocchio's parser): {first}") from None


def _check_bodies(xml: _Xml, model: pin.Model) -> None:
    """Refuse a model from which Pinocchio's parser dropped bodies."""
    bodies = list(xml.worldbody.iter("body"))
    n_model = sum(1 for f in model.frames if f.type == _BODY)
    lost = [b for b in bodies if b.get("name") and not model.existFrame(b.get("name"), _BODY)]
    if not lost and n_model >= len(bodies):
        return
    top = [b for b in xml.worldbody if b.tag == "body"]
    if len(top) > 1:
        names = ", ".join(f"'{b.get('name', '(unnamed)')}' (line {xml.line(b)})" for b in top[1:])
        verb = "is" if len(top) == 2 else "are"
        raise xml.error(
            top[1],
            f"Pinocchio {pin.__version__}'s MJCF parser keeps only the "
            f"first body under <worldbody>: {names} {verb} lost, with "
            "every body and joint below. Wrap the top-level bodies in one "
            'jointless root body: <worldbody><body name="root"> ... '
            "</body></worldbody>",
        )
    first = lost[0] if lost else bodies[0]
    names = ", ".join(f"'{b.get('name')}'" for b in lost) or f"{len(bodies) - n_model} unnamed"
    raise xml.error(
        first,
        f"Pinocchio {pin.__version__}'s MJCF parser dropped bodies "
        f"{names}; refusing a model that does not match the file",
    )


def _place_root(xml: _Xml, model: pin.Model) -> None:
    """Apply a jointless root body's own placement, which Pinocchio 4.1 ignores."""
    top = next((b for b in xml.worldbody if b.tag == "body"), None)
    if top is None or any(j.tag in ("joint", "freejoint") for j in top):
        return
    name = top.get("name")
    if not name or not model.existFrame(name, _BODY):
        return
    frame = model.frames[model.getFrameId(name, _BODY)]
    if frame.parentJoint != 0:
        return
    wanted = xml.local_pose(top)
    fix = wanted * frame.placement.inverse()
    if fix.isIdentity(1e-12):
        return
    for jid in range(1, model.njoints):
        if model.parents[jid] == 0:
            model.jointPlacements[jid] = fix * model.jointPlacements[jid]
    for k in range(1, len(model.frames)):
        f = model.frames[k]
        if f.parentJoint == 0:
            f.placement = fix * f.placement
            model.frames[k] = f


def _restore_sites(xml: _Xml, model: pin.Model) -> None:
    """Add the sites Pinocchio dropped (world and jointless-root sites) as OP_FRAMEs."""
    stack = [(xml.worldbody, model.getFrameId("universe"))]
    while stack:
        el, fid = stack.pop()
        for child in el:
            if (
                child.tag == "site"
                and child.get("name")
                and not model.existFrame(child.get("name"))
            ):
                parent = model.frames[fid]
                model.addFrame(
                    pin.Frame(
                        child.get("name"),
                        parent.parentJoint,
                        fid,
                        parent.placement * xml.local_pose(child),
                        _OP,
                    )
                )
            elif (
                child.tag == "body"
                and child.get("name")
                and model.existFrame(child.get("name"), _BODY)
            ):
                stack.append((child, model.getFrameId(child.get("name"), _BODY)))


def _check_euler_sequence(xml: _Xml) -> None:
    """Refuse extrinsic (upper-case) Euler sequences, which Pinocchio reads as intrinsic."""
    if xml.eulerseq == xml.eulerseq.lower():
        return
    for el in xml.root.iter():
        if el.get("euler") is not None:
            compiler = xml.root.find("compiler")
            raise xml.error(
                compiler if compiler is not None else el,
                f'<compiler eulerseq="{xml.eulerseq}">: Pinocchio '
                f"{pin.__version__}'s MJCF parser reads upper-case (extrinsic) "
                f"axes as lower-case (intrinsic) ones, so euler= (first on line "
                f"{xml.line(el)}) would be misread; use eulerseq="
                f'"{xml.eulerseq[::-1].lower()}" with every euler\'s angles in '
                "reverse order (the same rotations, intrinsic), or quat=",
            )


def _check_rotations(xml: _Xml, model: pin.Model) -> None:
    """Refuse non-orthonormal rotations (Pinocchio does not normalise axisangle axes)."""
    placements = [*model.jointPlacements, *(f.placement for f in model.frames)]
    if all(np.allclose(m.rotation.T @ m.rotation, np.eye(3), atol=1e-9) for m in placements):
        return
    for el in xml.root.iter():
        if el.get("axisangle") is not None:
            axis = xml.numbers(el, "axisangle", 4)[:3]
            if abs(np.linalg.norm(axis) - 1.0) > 1e-9:
                raise xml.error(
                    el,
                    f'<{el.tag}> axisangle="{el.get("axisangle")}": '
                    f"Pinocchio {pin.__version__}'s MJCF parser does not "
                    "normalise the axis and builds a distorted rotation; "
                    "give a unit axis",
                )
    raise MechanismFileError(
        xml.path,
        "Pinocchio's MJCF parser built a non-orthonormal rotation; refusing the broken model",
    )


def _build(path: str | Path) -> tuple[_Xml, pin.Model]:
    path = Path(path)
    kind = path_kind(path)
    if kind == "missing":
        raise MechanismFileError(path, "no such file")
    if kind == "folder":
        raise MechanismFileError(path, "is a folder, not an MJCF file")
    if kind != "file":
        raise MechanismFileError(str(path)[:200], kind)
    xml = _Xml(path)
    _check_euler_sequence(xml)
    model = _parse_model(xml)
    _check_bodies(xml, model)
    _check_rotations(xml, model)
    _place_root(xml, model)
    _restore_sites(xml, model)
    _unshift_ranges(xml, model)
    for f in model.frames:
        if not (np.all(np.isfinite(f.placement.homogeneous))):
            raise MechanismFileError(
                path,
                f"Pinocchio's MJCF parser gave frame '{f.name}' a "
                "NaN placement; refusing the broken model",
            )
    return xml, model


def _unshift_ranges(xml: _Xml, model: pin.Model) -> None:
    """Give every hinge and slide the range the file means (its units, whatever ``ref``).

    Pinocchio 4.1 subtracts ``ref`` from a range written on the joint (not from one that
    comes from ``<default>``), and under ``<compiler angle="degree">`` converts a slide's
    range (a length) as if it were an angle. A joint whose ``range`` is written on it gets
    that range (in radians for a hinge; none with ``limited="false"``); a joint whose range
    comes from ``<default>`` gets Pinocchio's, a slide's converted back.
    """
    lower, upper = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
    explicit = {}
    for el in xml.worldbody.iter("joint"):
        name, rng = el.get("name"), el.get("range")
        if name and rng and model.existJointName(name):
            limited = el.get("limited", "auto").strip().lower() != "false"
            explicit[name] = (el.get("type", "hinge"), xml.numbers(el, "range", 2), limited)
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        i = jm.idx_q
        if jm.nq != 1 or jm.nv != 1 or not abs(lower[i]) < 1e300:
            continue
        slide = jm.shortname().startswith("JointModelP")
        name = model.names[jid]
        if name in explicit:
            kind, (lo, hi), limited = explicit[name]
            if kind != "slide":
                lo, hi = xml.angle(lo), xml.angle(hi)
            if not limited:
                lo, hi = -np.finfo(float).max, np.finfo(float).max
        else:
            lo, hi = lower[i], upper[i]
            if slide and xml.degrees:
                lo, hi = math.degrees(lo), math.degrees(hi)
        lower[i], upper[i] = lo, hi
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper


def build_mjcf_tree(path: str | Path) -> pin.Model:
    """The spanning tree of an MJCF file as a ``pin.Model`` (sites as frames).

    Raises:
        MechanismFileError: a missing or malformed file (with its line), or a model that
            Pinocchio's parser built wrongly (bodies dropped: several bodies directly under
            ``<worldbody>``), with how to fix the file.
    """
    return _build(path)[1]


def _qpos0(model: pin.Model) -> np.ndarray:
    for entry in model.referenceConfigurations:
        if entry.key() == "qpos0":
            return np.array(entry.data(), dtype=float)
    return pin.neutral(model)


def _decl(name: str, parent: str, local: pin.SE3) -> FrameDecl:
    xyz = tuple(float(v) for v in local.translation)
    rpy = tuple(float(v) for v in pin.rpy.matrixToRpy(local.rotation))
    return FrameDecl(name=name, parent=parent, xyz=xyz, rpy=rpy)  # type: ignore[arg-type]


class _Loops:
    """Turns ``<equality>`` elements into loops and declared frames."""

    def __init__(self, xml: _Xml, model: pin.Model):
        self.xml = xml
        self.model = model
        self.data = model.createData()
        self.q0 = _qpos0(model)
        pin.framesForwardKinematics(model, self.data, self.q0)
        self.frames: list[FrameDecl] = []
        self.taken = {f.name for f in model.frames}

    def body(self, el: ET.Element, attr: str, default: str | None = None) -> tuple[str, int]:
        """(frame name, frame id) of a body attribute; the world is ``universe``."""
        name = el.get(attr, default)
        if name is None:
            raise self.xml.error(el, f"missing '{attr}' (a body name)", key=f"<{el.tag}>")
        if name == "world":
            return "universe", self.model.getFrameId("universe")
        if not self.model.existFrame(name, _BODY):
            bodies = [f.name for f in self.model.frames if f.type == _BODY]
            raise NameNotFound(
                "body",
                name,
                ["world", *bodies],
                key=f"<{el.tag}> {attr}",
                location=self.xml.location(el),
            )
        return name, self.model.getFrameId(name, _BODY)

    def site(self, el: ET.Element, attr: str) -> str:
        name = el.get(attr)
        if name is None:
            raise self.xml.error(
                el,
                f"'{attr}' is missing (give site1 and site2, or body1 and body2)",
                key=f"<{el.tag}>",
            )
        if not self.model.existFrame(name, _OP):
            sites = [s.get("name") for s in self.xml.worldbody.iter("site") if s.get("name")]
            raise NameNotFound(
                "site", name, sites, key=f"<{el.tag}> {attr}", location=self.xml.location(el)
            )
        return name

    def fresh(self, name: str) -> str:
        out, k = name, 1
        while out in self.taken:
            k += 1
            out = f"{name}_{k}"
        self.taken.add(out)
        return out

    def placement(self, fid: int) -> pin.SE3:
        return pin.SE3(self.data.oMf[fid])

    def loop(self, el: ET.Element, lname: str) -> tuple[str, str]:
        """The two frames of one connect/weld (declaring frames where needed)."""
        if el.get("site1") is not None or el.get("site2") is not None:
            a, b = self.site(el, "site1"), self.site(el, "site2")
            if a == b:
                raise self.xml.error(el, f"site1 and site2 are both '{a}'", key=f"<{el.tag}>")
            return a, b
        b1, f1 = self.body(el, "body1")
        b2, f2 = self.body(el, "body2", "world")
        if b1 == b2:
            raise self.xml.error(
                el,
                f"body1 and body2 are both '{b1}': the constraint joins two bodies",
                key=f"<{el.tag}>",
            )
        o1, o2 = self.placement(f1), self.placement(f2)
        if el.tag == "connect":
            anchor = pin.SE3(np.eye(3), self.xml.numbers(el, "anchor", 3))
            local_a = anchor
            local_b = o2.actInv(o1 * anchor)  # body2's point, at qpos0
        else:
            anchor = pin.SE3(np.eye(3), self.xml.numbers(el, "anchor", 3, "0 0 0"))
            rel = self.xml.numbers(el, "relpose", 7, "0 1 0 0 0 0 0")
            if np.allclose(rel[3:], 0.0):
                m12 = o1.actInv(o2)  # body2 relative to body1 at qpos0
            else:
                w, x, y, z = rel[3:]
                m12 = pin.SE3(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix(), rel[:3])
            local_a = m12 * anchor
            local_b = anchor
        na, nb = self.fresh(f"{lname}_a"), self.fresh(f"{lname}_b")
        for decl in (_decl(na, b1, local_a), _decl(nb, b2, local_b)):
            if not all(math.isfinite(v) for v in (*decl.xyz, *decl.rpy)):
                raise self.xml.error(
                    el,
                    f"<{el.tag}> '{lname}': the constraint's frames come "
                    "out NaN (a body missing from Pinocchio's model?)",
                )
            self.frames.append(decl)
        return na, nb


def _joint_in_composite(xml: _Xml, name: str) -> bool:
    for body in xml.worldbody.iter("body"):
        joints = [j for j in body if j.tag in ("joint", "freejoint")]
        if len(joints) > 1 and any(j.get("name") == name for j in joints):
            return True
    return False


class _Keys:
    """pkmtorque key -> the element's line and the name messages show for it."""

    def __init__(self, xml: _Xml):
        self.xml = xml
        self.lines: dict[str, int] = {}
        self.names: dict[str, str] = {}

    def locate(self, key: str, shown: str, el: ET.Element) -> None:
        self.names[key] = shown
        line = self.xml.line(el)
        if line is not None:
            self.lines[key] = line


def _read_loops(xml: _Xml, builder: _Loops, keys: _Keys) -> list[LoopSpec]:
    """One loop per active ``connect``/``weld`` of ``<equality>``, in document order."""
    loops: list[LoopSpec] = []
    equality = xml.root.findall("equality")
    if equality:
        keys.locate("loops", "<equality>", equality[0])
    counts: dict[str, int] = {}
    for el in (e for eq in equality for e in eq):
        counts[el.tag] = counts.get(el.tag, 0) + 1
        if el.tag in _REFUSED_EQUALITIES:
            raise xml.error(
                el,
                f"<equality><{el.tag}> is not supported: pkmtorque closes loops "
                "with connect (point) and weld (frame)",
            )
        if el.tag not in EQUALITY_LOOPS:
            raise xml.error(el, f"unknown equality <{el.tag}> (valid: connect, weld)")
        if el.get("active", "true").strip().lower() == "false":
            continue
        lname = el.get("name") or f"{el.tag}{counts[el.tag]}"
        if any(lp.name == lname for lp in loops):
            raise xml.error(el, f"equality '{lname}' is named twice", key=f"<{el.tag}>")
        n_frames = len(builder.frames)
        frames = builder.loop(el, lname)
        k = len(loops)
        loops.append(LoopSpec(name=lname, type=EQUALITY_LOOPS[el.tag], frames=frames))
        shown = f"<{el.tag}> '{lname}'"
        for sub in ("", ".frames", ".frames[0]", ".frames[1]"):
            keys.locate(f"loops[{k}]{sub}", shown, el)
        for i in range(n_frames, len(builder.frames)):
            for sub in ("", ".name", ".parent"):
                keys.locate(f"frames[{i}]{sub}", shown, el)
    return loops


def _read_actuators(xml: _Xml, model: pin.Model, keys: _Keys) -> list[str]:
    """The joints of ``<actuator>``'s children, in document order, each once."""
    acts = xml.root.findall("actuator")
    if not acts or not any(len(a) for a in acts):
        raise MechanismFileError(
            xml.path,
            'no actuators: add <actuator><motor joint="..."/></actuator> for each actuated joint',
        )
    keys.locate("actuated", "<actuator>", acts[0])
    actuated: list[str] = []
    for el in (e for act in acts for e in act):
        joint = _actuator_joint(xml, model, el)
        if joint in actuated:
            raise xml.error(
                el, f"joint '{joint}' is actuated twice", key=f"<{el.tag}>", value=joint
            )
        keys.locate(f"actuated[{len(actuated)}]", f'<{el.tag} joint="{joint}">', el)
        actuated.append(joint)
    return actuated


def _actuator_joint(xml: _Xml, model: pin.Model, el: ET.Element) -> str:
    """The joint an actuator drives, a joint of the model."""
    joint = el.get("joint") or el.get("jointinparent")
    if joint is None:
        via = next((t for t in _TRANSMISSIONS if el.get(t) is not None), None)
        how = f"acts through {via} '{el.get(via)}'" if via else "names no joint"
        raise xml.error(el, f'<{el.tag}> {how}: pkmtorque takes joint actuators (joint="...")')
    if not model.existJointName(joint):
        if _joint_in_composite(xml, joint):
            raise xml.error(
                el,
                f"<{el.tag}> joint '{joint}': its body has several joints, "
                "which Pinocchio merges into one composite joint a motor "
                "cannot drive; give the joint a body of its own",
            )
        raise NameNotFound(
            "joint", joint, joint_names(model), key=f"<{el.tag}> joint", location=xml.location(el)
        )
    return joint


def read_mjcf(path: str | Path) -> MechanismSpec:
    """Read an MJCF file into a :class:`MechanismSpec` (``model_format="mjcf"``).

    Args:
        path: the ``.xml`` / ``.mjcf`` file.

    Returns:
        A spec with one loop per active ``connect``/``weld`` (named after the element's
        ``name``, else ``connect1``, ``weld2``, ...), the frames those loops need, the joints
        of ``<actuator>`` in document order, no end-effector, and no seed values (the model's
        ``qpos0``, or a keyframe, is the base of the seed).

    Raises:
        MechanismFileError: malformed XML (with its line), an unsupported element, no
            actuator, or a model Pinocchio's parser built wrongly (with how to fix the file).
        NameNotFound: an unknown body, site or actuated joint, with the valid names.
    """
    path = Path(path)
    xml, model = _build(path)
    keys = _Keys(xml)
    builder = _Loops(xml, model)
    loops = _read_loops(xml, builder, keys)
    actuated = _read_actuators(xml, model, keys)
    return MechanismSpec(
        name=xml.root.get("model") or path.stem,
        model_file=path,
        loops=loops,
        actuated=actuated,
        frames=builder.frames,
        path=path,
        model_format="mjcf",
        lines=keys.lines,
        key_names=keys.names,
        description="MJCF with equality constraints",
    )
