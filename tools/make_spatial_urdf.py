"""Write the bundled spatial mechanisms: URDF spanning trees and their YAML sidecars.

Run from anywhere: ``python tools/make_spatial_urdf.py`` (re)writes, in ``urdf/``:

- ``stewart8.urdf`` / ``.yaml``: a redundantly actuated 8-UPS Gough-Stewart platform
  (6 DOF, 8 prismatic actuators, r = 2). The platform sits on a floating joint; every leg is
  a universal joint at its base anchor and an actuated prismatic joint whose tip closes on the
  platform anchor by a ``point`` loop (the spherical joint).
- ``delta4.urdf`` / ``.yaml``: a redundantly actuated 4-RSS point mechanism (3 DOF,
  4 revolute actuators, r = 1): an actuated revolute at the base, an upper arm, a spherical
  elbow (three revolutes with intersecting orthogonal axes), a forearm whose tip closes on the
  end-effector point by a ``point`` loop (the second spherical joint). The end-effector point
  is a small hub carried by a massless, unactuated PPP chain (see :func:`make_delta4`).
- ``dual_ur5.urdf`` / ``.yaml``: two UR5 arms from example-robot-data, facing each other,
  rigidly holding one box (``frame`` loops): 12 actuators, 6 DOF, r = 6. The UR5 URDF is read
  from the installed ``example-robot-data`` package (never the network); its mesh references
  (``package://example-robot-data/...``) are kept as they are. The seed is solved numerically
  here and written into the YAML.

Every generated link has a visual and a plausible inertia (solid aluminium or steel shapes),
except massless frame links. Lengths [m], angles [rad], masses [kg], inertias [kg·m²].
"""

from __future__ import annotations

import importlib.metadata
import math
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "urdf"

RHO_AL = 2700.0  # [kg/m^3] aluminium
RHO_STEEL = 7850.0  # [kg/m^3] steel
COLORS = {
    "base": "0.3 0.3 0.3 1",
    "actuated": "0.15 0.35 0.8 1",
    "passive": "0.85 0.55 0.1 1",
    "ee": "0.8 0.15 0.15 1",
    "joint": "0.1 0.1 0.1 1",
}
LIMIT_EFFORT = 1000.0  # [N or N·m] nominal URDF effort limit of the generated joints
Vec3 = Sequence[float]


# ---------------------------------------------------------------------- small geometry
def _f(v: float) -> str:
    """A number for the URDF: 12 significant digits, no negative zero."""
    v = float(v)
    if abs(v) < 1e-15:
        v = 0.0
    return f"{v:.12g}"


def _v(xs: Vec3) -> str:
    return " ".join(_f(x) for x in xs)


def rotation_to_rpy(r: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw [rad] of a rotation matrix (R = Rz(yaw) Ry(pitch) Rx(roll))."""
    r = np.asarray(r, dtype=float)
    pitch = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    if abs(math.cos(pitch)) < 1e-12:  # gimbal lock: put everything in yaw
        return np.array([0.0, pitch, math.atan2(-r[0, 1], r[1, 1])])
    return np.array([math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])])


def rpy_to_rotation(rpy: Vec3) -> np.ndarray:
    """The rotation matrix of URDF roll-pitch-yaw angles [rad]."""
    cr, sr = math.cos(rpy[0]), math.sin(rpy[0])
    cp, sp = math.cos(rpy[1]), math.sin(rpy[1])
    cy, sy = math.cos(rpy[2]), math.sin(rpy[2])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def frame_with_z(z: Vec3, x_hint: Vec3 = (0.0, 0.0, 1.0)) -> np.ndarray:
    """A rotation whose z column is ``z`` and whose x column is as near ``x_hint`` x z as
    possible (a horizontal x for a near-vertical z)."""
    z = np.asarray(z, dtype=float) / np.linalg.norm(z)
    x = np.cross(np.asarray(x_hint, dtype=float), z)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross([1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


# ---------------------------------------------------------------------- URDF elements
def _material(name: str, color: str) -> str:
    return f'<material name="{name}_mat"><color rgba="{color}"/></material>'


def inertial(mass: float, ixx: float, iyy: float, izz: float, xyz: Vec3 = (0.0, 0.0, 0.0)) -> str:
    """A URDF ``<inertial>`` with a diagonal inertia [kg·m²] about the centre of mass."""
    return (
        f'    <inertial>\n      <origin xyz="{_v(xyz)}"/>\n      <mass value="{mass:.6g}"/>\n'
        f'      <inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{iyy:.6g}" iyz="0" '
        f'izz="{izz:.6g}"/>\n    </inertial>\n'
    )


def cylinder_visual(
    name: str,
    radius: float,
    length: float,
    color: str,
    xyz: Vec3 = (0.0, 0.0, 0.0),
    rpy: Vec3 = (0.0, 0.0, 0.0),
) -> str:
    """A cylinder visual (axis along the visual frame's z) [m]."""
    return (
        f'    <visual>\n      <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n'
        f'      <geometry><cylinder radius="{_f(radius)}" length="{_f(length)}"/></geometry>\n'
        f"      {_material(name, color)}\n    </visual>\n"
    )


def sphere_visual(name: str, radius: float, color: str, xyz: Vec3 = (0.0, 0.0, 0.0)) -> str:
    """A sphere visual [m]."""
    return (
        f'    <visual>\n      <origin xyz="{_v(xyz)}"/>\n'
        f'      <geometry><sphere radius="{_f(radius)}"/></geometry>\n'
        f"      {_material(name, color)}\n    </visual>\n"
    )


def box_visual(name: str, size: Vec3, color: str) -> str:
    """A box visual centred on the link frame [m]."""
    return (
        f'    <visual>\n      <geometry><box size="{_v(size)}"/></geometry>\n'
        f"      {_material(name, color)}\n    </visual>\n"
    )


def cylinder_inertial(radius: float, length: float, rho: float, z0: float = 0.0) -> str:
    """Inertia of a solid cylinder along z, its centre at height ``z0`` [m]."""
    mass = rho * math.pi * radius**2 * length
    i_axis = 0.5 * mass * radius**2
    i_trans = mass * (3 * radius**2 + length**2) / 12
    return inertial(mass, i_trans, i_trans, i_axis, (0.0, 0.0, z0))


def rod_link(
    name: str, radius: float, z_from: float, z_to: float, color: str, rho: float = RHO_AL
) -> str:
    """A link drawn as a solid rod along its own z, from ``z_from`` to ``z_to`` [m]."""
    length = abs(z_to - z_from)
    zc = 0.5 * (z_from + z_to)
    return (
        f'  <link name="{name}">\n'
        + cylinder_visual(name, radius, length, color, (0.0, 0.0, zc))
        + cylinder_inertial(radius, length, rho, zc)
        + "  </link>\n"
    )


def rod_link_between(
    name: str, radius: float, a: Vec3, b: Vec3, color: str, rho: float = RHO_AL
) -> str:
    """A link drawn as a solid rod from point ``a`` to point ``b`` of its frame [m].

    The inertia is the rod's, expressed in the link frame (full 3x3 tensor, rotated).
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    length = float(np.linalg.norm(d))
    rot = frame_with_z(d)
    mass = rho * math.pi * radius**2 * length
    i_local = np.diag([mass * (3 * radius**2 + length**2) / 12] * 2 + [0.5 * mass * radius**2])
    i_link = rot @ i_local @ rot.T
    c = 0.5 * (a + b)
    return (
        f'  <link name="{name}">\n'
        + cylinder_visual(name, radius, length, color, c, rotation_to_rpy(rot))
        + f'    <inertial>\n      <origin xyz="{_v(c)}"/>\n      <mass value="{mass:.6g}"/>\n'
        f'      <inertia ixx="{i_link[0, 0]:.6g}" ixy="{i_link[0, 1]:.6g}" '
        f'ixz="{i_link[0, 2]:.6g}" iyy="{i_link[1, 1]:.6g}" iyz="{i_link[1, 2]:.6g}" '
        f'izz="{i_link[2, 2]:.6g}"/>\n    </inertial>\n' + "  </link>\n"
    )


def ball_link(name: str, radius: float, color: str, rho: float = RHO_STEEL) -> str:
    """A small solid ball (a joint housing or a hub) [m]."""
    mass = rho * 4.0 / 3.0 * math.pi * radius**3
    i = 0.4 * mass * radius**2
    return (
        f'  <link name="{name}">\n'
        + sphere_visual(name, radius, color)
        + inertial(mass, i, i, i)
        + "  </link>\n"
    )


def marker_link(name: str, color: str | None = None, radius: float = 0.01) -> str:
    """A massless frame link, drawn as a small sphere when ``color`` is given."""
    if color is None:
        return f'  <link name="{name}"/>\n'
    return f'  <link name="{name}">\n{sphere_visual(name, radius, color)}  </link>\n'


def _origin(xyz: Vec3, rpy: Vec3) -> str:
    return f'    <origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>\n'


def joint(
    name: str,
    kind: str,
    parent: str,
    child: str,
    xyz: Vec3 = (0.0, 0.0, 0.0),
    rpy: Vec3 = (0.0, 0.0, 0.0),
    axis: Vec3 | None = None,
    limits: tuple[float, float] | None = None,
    effort: float = LIMIT_EFFORT,
    velocity: float = 10.0,
) -> str:
    """A URDF joint (``revolute``, ``prismatic``, ``fixed``, ``floating``)."""
    out = (
        f'  <joint name="{name}" type="{kind}">\n    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n' + _origin(xyz, rpy)
    )
    if axis is not None:
        out += f'    <axis xyz="{_v(axis)}"/>\n'
    if limits is not None:
        out += (
            f'    <limit lower="{_f(limits[0])}" upper="{_f(limits[1])}" '
            f'effort="{_f(effort)}" velocity="{_f(velocity)}"/>\n'
        )
    return out + "  </joint>\n"


def disc_link(
    name: str,
    radius: float,
    thickness: float,
    color: str,
    z0: float = 0.0,
    rho: float = RHO_AL,
    extra: str = "",
) -> str:
    """A solid disc (axis z, centred at height ``z0``) with optional extra visuals."""
    return (
        f'  <link name="{name}">\n'
        + cylinder_visual(name, radius, thickness, color, (0.0, 0.0, z0))
        + extra
        + cylinder_inertial(radius, thickness, rho, z0)
        + "  </link>\n"
    )


def _header(name: str, comment: str) -> str:
    return (
        f'<?xml version="1.0"?>\n<!-- {comment} Generated by tools/make_spatial_urdf.py: '
        f'edit the generator, not this file. -->\n<robot name="{name}">\n'
    )


def _num(v: float, digits: int = 10) -> str:
    """A number for the YAML: rounded to ``digits`` significant digits, written shortest."""
    v = float(f"{float(v):.{digits}g}")
    if abs(v) < 1e-14:
        v = 0.0
    return repr(v)


def _list(xs: Sequence[float], digits: int = 10) -> str:
    return "[" + ", ".join(_num(x, digits) for x in xs) + "]"


# ---------------------------------------------------------------------- 8-UPS Stewart
STEWART = {
    "base_radius": 0.5,  # [m] circle of the base anchors (universal joint centres)
    "platform_radius": 0.3,  # [m] circle of the platform anchors (spherical joint centres)
    "height": 0.6,  # [m] platform centre above the base plane at the seed
    "base_half_angle": math.radians(10.0),  # [rad] half the angle between paired base anchors
    "platform_half_angle": math.radians(10.0),  # [rad] same on the platform
    "stroke": (0.4, 1.0),  # [m] prismatic joint range (U centre to S centre)
}


def stewart_anchors() -> tuple[np.ndarray, np.ndarray]:
    """Base and platform anchors of the 8-UPS at its seed, shape (8, 3) each [m].

    Four pairs of base anchors at 90k +- 10 deg on the base circle; four pairs of platform
    anchors at 90k + 45 +- 10 deg on the platform circle (rotated 45 deg from the base
    pairs). Leg 2k+1 runs from base anchor 90k + 10 deg to platform anchor 90k + 35 deg, leg
    2k+2 from 90k - 10 deg to 90k - 35 deg: the legs zigzag around the platform, so neighbouring
    legs lean in opposite tangential directions (the moment about z is carried by all of them).
    The platform frame is parallel to the world frame at the seed, its origin at the centre.
    """
    s = STEWART
    rb, rp = s["base_radius"], s["platform_radius"]
    db, dp = s["base_half_angle"], s["platform_half_angle"]
    base, plat = [], []
    for k in range(4):
        c = k * math.pi / 2
        for sign in (+1, -1):
            tb = c + sign * db
            tp = c + sign * (math.pi / 4 - dp)
            base.append((rb * math.cos(tb), rb * math.sin(tb), 0.0))
            plat.append((rp * math.cos(tp), rp * math.sin(tp), 0.0))
    return np.array(base), np.array(plat)


def make_stewart8() -> tuple[str, str]:
    """The 8-UPS URDF and YAML texts.

    Tree: ``base`` -> floating ``platform_joint`` -> ``platform`` (its frame at the platform
    centre) with fixed anchor links ``plat_a1..8``; ``base`` -> leg i: revolute ``U<i>a`` (about
    the U frame's x) -> ``leg<i>_yoke`` -> revolute ``U<i>b`` (about y) -> ``leg<i>_cyl`` (the
    cylinder) -> prismatic ``P<i>`` (along z) -> ``leg<i>_rod`` (the piston, its frame at the
    spherical joint centre) -> fixed ``leg<i>_tip``. The U frame's z axis points along the
    leg at the seed, so every U angle is zero there and P<i> is the leg length (U centre to S
    centre). Loops: ``plat_a<i>`` = ``leg<i>_tip`` (point: the spherical joint).
    """
    s = STEWART
    base, plat = stewart_anchors()
    h = s["height"]
    lo, hi = s["stroke"]
    cyl_len, rod_len = 0.45, 0.45  # [m] cylinder and piston lengths
    base_disc = s["base_radius"] + 0.06
    anchor_marks = "".join(
        cylinder_visual("base_anchor", 0.03, 0.03, COLORS["joint"], (b[0], b[1], 0.0)) for b in base
    )
    parts = [
        _header(
            "stewart8",
            "A redundantly actuated 8-UPS Gough-Stewart platform. The floating "
            "platform is held by 8 legs (universal joint U<i>a/U<i>b, actuated prismatic "
            "P<i>); the spherical joints are the point loops plat_a<i> = leg<i>_tip.",
        ),
        disc_link(
            "base", base_disc, 0.03, COLORS["base"], z0=-0.03, rho=RHO_STEEL, extra=anchor_marks
        ),
    ]
    plat_marks = "".join(
        sphere_visual("plat_anchor", 0.022, COLORS["joint"], (p[0], p[1], 0.0)) for p in plat
    )
    parts.append(
        disc_link(
            "platform",
            s["platform_radius"] + 0.04,
            0.025,
            COLORS["ee"],
            z0=0.0125,
            extra=plat_marks,
        )
    )
    parts.append(joint("platform_joint", "floating", "base", "platform"))
    for i, p in enumerate(plat, start=1):
        parts += [
            marker_link(f"plat_a{i}"),
            joint(f"plat_a{i}_joint", "fixed", "platform", f"plat_a{i}", p),
        ]
    seed = {"platform_joint": [0.0, 0.0, h, 0.0, 0.0, 0.0]}
    for i, (b, p) in enumerate(zip(base, plat), start=1):
        tip = p + np.array([0.0, 0.0, h])
        d = tip - b
        length = float(np.linalg.norm(d))
        rot = frame_with_z(d)
        parts += [
            ball_link(f"leg{i}_yoke", 0.02, COLORS["joint"]),
            rod_link(f"leg{i}_cyl", 0.028, 0.0, cyl_len, COLORS["actuated"]),
            rod_link(f"leg{i}_rod", 0.016, -rod_len, 0.0, COLORS["passive"], rho=RHO_STEEL),
            marker_link(f"leg{i}_tip"),
            joint(
                f"U{i}a",
                "revolute",
                "base",
                f"leg{i}_yoke",
                b,
                rotation_to_rpy(rot),
                (1, 0, 0),
                (-math.pi / 2, math.pi / 2),
            ),
            joint(
                f"U{i}b",
                "revolute",
                f"leg{i}_yoke",
                f"leg{i}_cyl",
                axis=(0, 1, 0),
                limits=(-math.pi / 2, math.pi / 2),
            ),
            joint(
                f"P{i}", "prismatic", f"leg{i}_cyl", f"leg{i}_rod", axis=(0, 0, 1), limits=(lo, hi)
            ),
            joint(f"leg{i}_tip_joint", "fixed", f"leg{i}_rod", f"leg{i}_tip"),
        ]
        seed[f"U{i}a"] = 0.0
        seed[f"U{i}b"] = 0.0
        seed[f"P{i}"] = length
    parts.append("</robot>\n")

    lengths = [seed[f"P{i}"] for i in range(1, 9)]
    base_deg = [math.degrees(math.atan2(b[1], b[0])) for b in base]
    plat_deg = [math.degrees(math.atan2(p[1], p[0])) for p in plat]
    seed_lines = [f"  platform_joint: {_list(seed['platform_joint'])}   # x y z roll pitch yaw"]
    for i in range(1, 9):
        seed_lines.append(f"  U{i}a: 0.0\n  U{i}b: 0.0\n  P{i}: {_num(seed[f'P{i}'])}")
    loops = "\n".join(
        f"  - {{name: S{i}, type: point, frames: [plat_a{i}, leg{i}_tip]}}" for i in range(1, 9)
    )
    yaml_text = f"""# A redundantly actuated 8-UPS Gough-Stewart platform: 8 prismatic actuators,
# 6 DOF (r = 2).
# Generated by tools/make_spatial_urdf.py (edit the generator, not this file).
# Geometry [m, deg]: base anchors (universal joint centres) on a circle of radius
# {s["base_radius"]} in the plane z = 0 at {", ".join(f"{a:.0f}" for a in base_deg)};
# platform anchors (spherical joint centres) on a circle of radius {s["platform_radius"]} at
# {", ".join(f"{a:.0f}" for a in plat_deg)} in the platform frame, whose origin is the platform
# centre, {h} above the base at the seed (frame parallel to the world frame). Leg i joins base
# anchor i to platform anchor i: the legs zigzag (paired base anchors 20 deg apart, paired
# platform anchors 20 deg apart, the platform pairs rotated 45 deg from the base pairs), so no
# two legs are collinear and they do not all meet one line. Every leg is {min(lengths):.4f} long
# at the seed (four-fold symmetry); stroke {lo}-{hi}.
# Leg i: revolute U<i>a about the U frame's x, revolute U<i>b about its y (a universal joint
# whose frame has z along the leg at the seed), prismatic P<i> along the leg (its value is the
# distance between the U and S centres), the spherical joint is the point loop S<i>.
# Mobility (measured by pkmtorque at the seed): 30 velocities (6 platform + 8 x 3 leg), 24
# independent loop equations -> mobility 6, idle 0, dof 6. A UPS leg has no idle spin: the
# universal joint blocks the rotation about the leg axis, and the spherical joint is the
# point loop (its three rotations are not coordinates of the model). An SPS leg would spin.
# j (w = j @ tau): column i is the Plucker line of leg i, [u_i; (a_i - p) x u_i], u_i the unit
# vector from base anchor to platform anchor, a_i the platform anchor, p the platform centre.
name: 8-UPS Gough-Stewart platform
urdf: stewart8.urdf
loops:
{loops}
actuated: [P1, P2, P3, P4, P5, P6, P7, P8]   # leg forces [N], positive pushing the platform away
end_effector:
  frame: platform                 # the platform centre
  task: [x, y, z, rx, ry, rz]     # wrench rows fx fy fz [N], mx my mz [N·m] about the centre
seed:
{chr(10).join(seed_lines)}
study:
  circle: [0.0, 0.0, 0.05]        # centre x, y and radius [m] at the seed height and attitude
  samples: 72
  wrench: [20.0, 0.0, -500.0, 0.0, 5.0, 10.0]   # fx fy fz [N], mx my mz [N·m] on the platform
"""
    return "".join(parts), yaml_text


# ---------------------------------------------------------------------- 4-RSS point delta
DELTA = {
    "base_radius": 0.2,  # [m] circle of the actuated revolute axes (tangent to it)
    "upper_arm": 0.25,  # [m] actuated revolute to elbow
    "arm_angle": math.radians(30.0),  # [rad] upper arms below horizontal at the seed
    "depth": 0.45,  # [m] end-effector point below the base plane at the seed
}


def delta_geometry() -> dict[str, np.ndarray | float]:
    """The 4-RSS at its seed: base points B (4, 3), elbows E (4, 3), the point H (3,), and
    the forearm length [m] (all forearms equal)."""
    d = DELTA
    angles = np.arange(4) * math.pi / 2
    radial = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(4)])
    base = d["base_radius"] * radial
    a = d["arm_angle"]
    elbow = base + d["upper_arm"] * (math.cos(a) * radial - math.sin(a) * np.array([0, 0, 1.0]))
    hub = np.array([0.0, 0.0, -d["depth"]])
    fore = float(np.linalg.norm(hub - elbow[0]))
    return {"angles": angles, "base": base, "elbow": elbow, "hub": hub, "forearm": fore}


def make_delta4() -> tuple[str, str]:
    """The 4-RSS URDF and YAML texts.

    Tree: ``base`` -> leg i: revolute ``R<i>`` (actuated; joint frame x radial, y tangent,
    z up; axis y, tangent to the base circle; positive lowers the arm) -> ``arm<i>`` (along its
    x) -> revolutes ``S<i>a``, ``S<i>b``, ``S<i>c`` about the x, y, z of the elbow frame
    (a spherical joint: intersecting orthogonal axes; the elbow frame's z points along the
    forearm at the seed, so S<i>c is the forearm's spin) -> ``fore<i>`` (along its z) ->
    fixed ``fore<i>_tip``.

    The end-effector point: link ``ee``, a small hub carried from ``base`` by the massless,
    unactuated prismatic joints ``ee_x``, ``ee_y``, ``ee_z`` (world axes). It stands for the
    common spherical joint of the four forearms: every forearm tip closes on it by a point
    loop, so the chain adds no constraint (point loops ignore orientation) and only keeps the
    hub from rotating. Why not leg 1's forearm tip as the end-effector: that forearm spins
    about its own axis (an idle motion), and the spin turns a frame attached to it, so
    pkmtorque (whose idle test uses the end-effector's full 6-D twist) counts it as a fourth
    degree of freedom and refuses the 3-coordinate task.
    """
    g = delta_geometry()
    d = DELTA
    fore = g["forearm"]
    base_marks = "".join(
        cylinder_visual("motor", 0.03, 0.06, COLORS["joint"], b, (math.pi / 2, 0, th))
        for b, th in zip(g["base"], g["angles"])
    )
    parts = [
        _header(
            "delta4",
            "A redundantly actuated 4-RSS point mechanism: 4 legs (actuated "
            "revolute R<i>, spherical elbow S<i>a/b/c, forearm) meet at the hub ee "
            "(point loops ee = fore<i>_tip); the hub is carried by the massless unactuated "
            "PPP chain ee_x/ee_y/ee_z.",
        ),
        disc_link(
            "base",
            d["base_radius"] + 0.05,
            0.02,
            COLORS["base"],
            z0=0.04,
            rho=RHO_AL,
            extra=base_marks,
        ),
        marker_link("ee_carrier_x"),
        marker_link("ee_carrier_y"),
        ball_link("ee", 0.02, COLORS["ee"]),
        joint("ee_x", "prismatic", "base", "ee_carrier_x", axis=(1, 0, 0), limits=(-1, 1)),
        joint("ee_y", "prismatic", "ee_carrier_x", "ee_carrier_y", axis=(0, 1, 0), limits=(-1, 1)),
        joint("ee_z", "prismatic", "ee_carrier_y", "ee", axis=(0, 0, 1), limits=(-1.5, 0.5)),
    ]
    seed = {"ee_x": 0.0, "ee_y": 0.0, "ee_z": float(g["hub"][2])}
    a = d["arm_angle"]
    for i in range(4):
        k = i + 1
        th = g["angles"][i]
        b, e, hub = g["base"][i], g["elbow"][i], g["hub"]
        # the upper arm's frame at the seed: R(yaw th) Ry(a); the elbow at (upper_arm, 0, 0)
        r_arm = rpy_to_rotation((0.0, 0.0, th)) @ rpy_to_rotation((0.0, a, 0.0))
        r_elbow = frame_with_z(hub - e, x_hint=r_arm[:, 1])  # z along the forearm
        r_rel = r_arm.T @ r_elbow  # elbow frame in the arm frame
        np.testing.assert_allclose(b + r_arm @ np.array([d["upper_arm"], 0, 0]), e, atol=1e-12)
        parts += [
            rod_link_between(
                f"arm{k}", 0.015, (0, 0, 0), (d["upper_arm"], 0, 0), COLORS["actuated"]
            ),
            ball_link(f"elbow{k}_a", 0.018, COLORS["joint"]),
            ball_link(f"elbow{k}_b", 0.012, COLORS["joint"]),
            rod_link(f"fore{k}", 0.008, 0.0, fore, COLORS["passive"]),
            marker_link(f"fore{k}_tip"),
            joint(
                f"R{k}",
                "revolute",
                "base",
                f"arm{k}",
                b,
                (0.0, 0.0, th),
                (0, 1, 0),
                (-math.pi / 2, math.pi / 2),
            ),
            joint(
                f"S{k}a",
                "revolute",
                f"arm{k}",
                f"elbow{k}_a",
                (d["upper_arm"], 0, 0),
                rotation_to_rpy(r_rel),
                (1, 0, 0),
                (-math.pi, math.pi),
            ),
            joint(
                f"S{k}b",
                "revolute",
                f"elbow{k}_a",
                f"elbow{k}_b",
                axis=(0, 1, 0),
                limits=(-math.pi, math.pi),
            ),
            joint(
                f"S{k}c",
                "revolute",
                f"elbow{k}_b",
                f"fore{k}",
                axis=(0, 0, 1),
                limits=(-math.pi, math.pi),
            ),
            joint(f"fore{k}_tip_joint", "fixed", f"fore{k}", f"fore{k}_tip", (0, 0, fore)),
        ]
        seed[f"R{k}"] = a
    parts.append("</robot>\n")
    seed_text = "\n".join(f"  {n}: {_num(v)}" for n, v in seed.items())
    yaml_text = f"""# A redundantly actuated 4-RSS point mechanism (a "point delta"): 4 revolute
# actuators, 3 DOF (r = 1).
# Generated by tools/make_spatial_urdf.py (edit the generator, not this file).
# Geometry [m, deg]: the actuated revolutes R1..R4 sit on a circle of radius
# {d["base_radius"]} at 0, 90, 180, 270 deg in the plane z = 0, their axes tangent to it
# (positive angle lowers the arm); upper arms {d["upper_arm"]}, forearms {fore:.6f} (spherical
# joint to spherical joint). At the seed the upper arms point outwards {math.degrees(a):.0f}
# deg below horizontal and the forearms meet at the end-effector point (0, 0, {-d["depth"]}).
# Leg i: R<i> -> upper arm -> spherical elbow (revolutes S<i>a, S<i>b, S<i>c about orthogonal
# axes through the elbow; S<i>c is the forearm's spin) -> forearm -> spherical joint at the
# point (the point loop P<i>: fore<i>_tip = ee).
# The point ee is a small hub carried by the massless, unactuated prismatic chain ee_x, ee_y,
# ee_z (world axes): it only stands for the common spherical joint (point loops ignore
# orientation, so the chain constrains nothing) and keeps the hub from rotating. (With the
# end-effector on leg 1's forearm tip instead, forearm 1's spin turns the end-effector frame
# and pkmtorque counts it as a 4th DOF: see the module docstring of the generator.)
# Mobility (measured by pkmtorque at the seed): 19 velocities (3 hub + 4 x 4 leg), 12
# independent loop equations -> mobility 7 = dof 3 + idle 4: every forearm spins about its
# own axis between its two spherical joints, moving neither the point nor an actuator.
name: 4-RSS point delta
urdf: delta4.urdf
loops:
{chr(10).join(f"  - {{name: P{k}, type: point, frames: [ee, fore{k}_tip]}}" for k in range(1, 5))}
actuated: [R1, R2, R3, R4]   # base motors [N·m]
end_effector:
  frame: ee
  task: [x, y, z]            # wrench rows fx fy fz [N] at the point
seed:                        # [m] for ee_x, ee_y, ee_z; [rad] for R<i> (the S joints at 0)
{seed_text}
study:
  circle: [0.0, 0.0, 0.05]   # centre x, y and radius [m] at the seed depth
  samples: 72
  wrench: [0.0, 0.0, -20.0]  # fx fy fz [N]: a 2 kg load
"""
    return "".join(parts), yaml_text


# ---------------------------------------------------------------------- dual UR5
DUAL = {
    "base_x": 0.4,  # [m] the arms' bases at (-0.4, 0, 0) (left) and (0.4, 0, 0) (right)
    "box_size": (0.2, 0.3, 0.15),  # [m] along x (between the grippers), y, z
    "box_mass": 5.0,  # [kg] (a 5 kg box: 0.2 x 0.3 x 0.15 m, uniform)
    "box_height": 0.45,  # [m] box centre above the bases' plane at the seed
    # a guess of the left arm's joints for the grasp (shoulder pan, lift, elbow, wrists) [rad]:
    # elbow up (the elbow above the shoulder-wrist line), wrist 2 about 60 deg from its
    # singularity
    "guess": (-0.5, -2.0, 1.9, 0.2, 1.0, -1.6),
}
UR5_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)


def example_robot_data_dir() -> Path:
    """The ``robots`` folder of the installed example-robot-data (no network).

    Raises:
        FileNotFoundError: the package is not installed.
    """
    dist = importlib.metadata.distribution("example-robot-data")
    for f in dist.files or []:
        if str(f).endswith("ur_description/urdf/ur5_robot.urdf"):
            return Path(dist.locate_file(f)).resolve().parents[2]
    raise FileNotFoundError(
        "example-robot-data is installed but has no ur_description/urdf/ur5_robot.urdf"
    )


def _prefixed_arm(urdf: Path, prefix: str) -> tuple[list[ET.Element], list[ET.Element]]:
    """The links and joints of a UR5 URDF, renamed with ``prefix``, without the ``world``
    link and joint, collisions, transmissions and gazebo tags (visual meshes kept as they are).
    """
    root = ET.parse(urdf).getroot()
    links, joints = [], []
    for el in root:
        if el.tag == "link" and el.get("name") != "world":
            el = _copy(el)
            el.set("name", prefix + el.get("name"))
            for col in el.findall("collision"):
                el.remove(col)
            for vis in el.findall("visual"):  # share no material names between arms
                for mat in vis.findall("material"):
                    mat.set("name", prefix + mat.get("name", "mat"))
            links.append(el)
        elif el.tag == "joint":
            if el.find("parent").get("link") == "world":
                continue
            el = _copy(el)
            el.set("name", prefix + el.get("name"))
            for tag in ("parent", "child"):
                el.find(tag).set("link", prefix + el.find(tag).get("link"))
            for extra in el.findall("dynamics") + el.findall("safety_controller"):
                el.remove(extra)
            joints.append(el)
    return links, joints


def _copy(el: ET.Element) -> ET.Element:
    return ET.fromstring(ET.tostring(el))


def _xml(el: ET.Element) -> str:
    ET.indent(el, space="  ", level=1)
    return "  " + ET.tostring(el, encoding="unicode").rstrip() + "\n"


def dual_grasps() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Grasp frames on the box, in its frame: name -> (xyz [m], rpy [rad]).

    The left grasp sits on the box face at -x, its z axis (the tool's approach axis) pointing
    into the box (+x); the right grasp is the left one turned by pi about the box's z axis,
    so the mechanism is symmetric under a half turn about the world z axis.
    """
    half = DUAL["box_size"][0] / 2
    r_left = rpy_to_rotation((0.0, math.pi / 2, 0.0))
    r_right = rpy_to_rotation((0.0, 0.0, math.pi)) @ r_left
    return {
        "left_grasp": (np.array([-half, 0.0, 0.0]), rotation_to_rpy(r_left)),
        "right_grasp": (np.array([half, 0.0, 0.0]), rotation_to_rpy(r_right)),
    }


def make_dual_ur5_urdf() -> str:
    """The combined URDF: world, two prefixed UR5 arms, the box on a floating joint."""
    robots = example_robot_data_dir()
    ur5 = robots / "ur_description" / "urdf" / "ur5_robot.urdf"
    bx = DUAL["base_x"]
    sx, sy, sz = DUAL["box_size"]
    m = DUAL["box_mass"]
    parts = [
        _header(
            "dual_ur5",
            "Two UR5 arms (example-robot-data ur5_robot.urdf, links and joints "
            "prefixed left_ / right_) facing each other 0.8 m apart, rigidly holding the box "
            "(floating joint box_joint; frame loops left_tool0 = left_grasp, right_tool0 = "
            "right_grasp, the grasp frames declared in dual_ur5.yaml). Collisions, "
            "transmissions and gazebo tags dropped; mesh references kept as they are.",
        ),
        '  <link name="world"/>\n',
        f'  <link name="box">\n{box_visual("box", (sx, sy, sz), COLORS["ee"])}'
        + inertial(m, m * (sy**2 + sz**2) / 12, m * (sx**2 + sz**2) / 12, m * (sx**2 + sy**2) / 12)
        + "  </link>\n",
        joint("box_joint", "floating", "world", "box"),
    ]
    for prefix, x, yaw in (("left_", -bx, 0.0), ("right_", bx, math.pi)):
        links, joints = _prefixed_arm(ur5, prefix)
        parts.append(
            joint(
                f"{prefix}mount",
                "fixed",
                "world",
                f"{prefix}base_link",
                (x, 0.0, 0.0),
                (0.0, 0.0, yaw),
            )
        )
        parts += [_xml(el) for el in links] + [_xml(el) for el in joints]
    parts.append("</robot>\n")
    return "".join(parts)


def _solve_dual_seed(urdf_path: Path) -> dict[str, float]:
    """Left arm joints that put left_tool0 on left_grasp with the box at its seed pose
    (Newton on the frame error), copied to the right arm by the half-turn symmetry."""
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(urdf_path))
    data = model.createData()
    xyz, rpy = dual_grasps()["left_grasp"]
    box = pin.SE3(np.eye(3), np.array([0.0, 0.0, DUAL["box_height"]]))
    target = box * pin.SE3(rpy_to_rotation(rpy), xyz)
    fid = model.getFrameId("left_tool0")
    jids = [model.getJointId("left_" + n) for n in UR5_JOINTS]
    idx = [model.joints[j].idx_q for j in jids]
    idv = [model.joints[j].idx_v for j in jids]  # the box's free flyer: idx_q != idx_v

    def error(q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(model, data, q)
        return pin.log6(data.oMf[fid].actInv(target)).vector  # target seen from the tool

    q = pin.neutral(model)
    q[idx] = DUAL["guess"]
    err, lam = error(q), 1e-3
    for _ in range(200):  # Levenberg-Marquardt in the arm's joints
        if np.abs(err).max() < 1e-13:
            break
        jac = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL)[:, idv]
        qn = q.copy()
        qn[idx] += jac.T @ np.linalg.solve(jac @ jac.T + lam * np.eye(6), err)
        errn = error(qn)
        if np.linalg.norm(errn) < np.linalg.norm(err):
            q, err, lam = qn, errn, max(lam / 3, 1e-12)
        else:
            error(q)
            lam *= 4
    else:
        raise RuntimeError("dual UR5 seed: the left arm's IK did not converge")
    q[idx] = (q[idx] + np.pi) % (2 * np.pi) - np.pi
    return {n: float(q[i]) for n, i in zip(UR5_JOINTS, idx)}


def make_dual_ur5_yaml(seed: dict[str, float]) -> str:
    """The YAML sidecar of the dual UR5, with the solved seed."""
    grasps = dual_grasps()
    bx, h = DUAL["base_x"], DUAL["box_height"]
    frames = "\n".join(
        f"  - {{name: {n}, parent: box, xyz: {_list(x, 17)}, rpy: {_list(r, 17)}}}"
        for n, (x, r) in grasps.items()
    )
    seed_left = ", ".join(f"left_{n}: {_num(v, 15)}" for n, v in seed.items())
    seed_right = ", ".join(f"right_{n}: {_num(v, 15)}" for n, v in seed.items())
    actuated = "\n".join(f"  - {s}_{n}" for s in ("left", "right") for n in UR5_JOINTS)
    size = " x ".join(str(v) for v in DUAL["box_size"])
    half = DUAL["box_size"][0] / 2
    return f"""# Two UR5 arms rigidly holding one box: 12 revolute actuators, 6 DOF (r = 6).
# Generated by tools/make_spatial_urdf.py from example-robot-data's ur5_robot.urdf (links and
# joints prefixed left_ / right_); edit the generator, not this file.
# Geometry [m, rad]: the left arm's base_link at (-{bx}, 0, 0), the right one's at ({bx}, 0, 0)
# turned by pi about z: the arms face each other along x. The box ({size},
# {DUAL["box_mass"]} kg) sits on the floating joint box_joint; the tool flanges (tool0, z the
# approach axis) are welded to the grasp frames on the box's faces at x = -+{half}, their
# z axes pointing into the box (frame loops). The right grasp is the left one turned by pi
# about the box's z: at the seed (box centre (0, 0, {h}), level, yaw 0) the whole mechanism
# is symmetric under a half turn about the world z axis and the two arms' joint values are
# equal (solved by Newton IK in the generator).
# Mobility (measured by pkmtorque): 18 velocities (6 box + 2 x 6 arm), 12 loop equations ->
# mobility 6, idle 0, dof 6. j maps the joint torques to the external wrench on the box
# (w = j @ tau), about the box centre, world axes; the arms' weight and inertia (the UR5
# inertials of example-robot-data) and the box's enter through mech.required_wrench
# (gravity: the default [0, 0, -9.81] m/s^2; trajectory/report --gravity, --period).
name: Dual UR5 holding a box
urdf: dual_ur5.urdf
frames:
{frames}
loops:
  - {{name: left_weld, type: frame, frames: [left_grasp, left_tool0]}}
  - {{name: right_weld, type: frame, frames: [right_grasp, right_tool0]}}
actuated:   # the joint torques [N·m], left arm first
{actuated}
end_effector:
  frame: box
  task: [x, y, z, rx, ry, rz]   # wrench rows fx fy fz [N], mx my mz [N·m] at the box centre
seed:
  box_joint: [0.0, 0.0, {_num(h)}, 0.0, 0.0, 0.0]   # x y z roll pitch yaw
  {seed_left.replace(", ", chr(10) + "  ")}
  {seed_right.replace(", ", chr(10) + "  ")}
study:
  circle: [0.0, 0.0, 0.03]      # centre x, y and radius [m] at the seed height and attitude
  samples: 72
  wrench: [0.0, 0.0, -20.0, 0.0, 0.0, 0.0]   # a 2 kg load hanging from the box centre [N]
"""


# ---------------------------------------------------------------------- main
def main() -> None:
    """Write every model into ``urdf/``."""
    for name, make in (("stewart8", make_stewart8), ("delta4", make_delta4)):
        urdf_text, yaml_text = make()
        (OUT / f"{name}.urdf").write_text(urdf_text)
        (OUT / f"{name}.yaml").write_text(yaml_text)
        print("wrote", OUT / f"{name}.urdf", "and", OUT / f"{name}.yaml")
    path = OUT / "dual_ur5.urdf"
    path.write_text(make_dual_ur5_urdf())
    seed = _solve_dual_seed(path)
    (OUT / "dual_ur5.yaml").write_text(make_dual_ur5_yaml(seed))
    print("wrote", path, "and", OUT / "dual_ur5.yaml")


if __name__ == "__main__":
    main()
