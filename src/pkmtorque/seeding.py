"""Seeds: where assembly starts, and the assembled configuration kept inside the joints' limits.

A mechanism's seed is a configuration near the wanted assembly and working mode: the file's
``seed:`` values (or those given to :func:`pkmtorque.load`) over a base, which is an MJCF
keyframe when one is named, else the MJCF file's reference pose ``qpos0``, else Pinocchio's
neutral configuration. Neither the seed nor the assembled configuration may leave a joint's
position limits silently:

- a revolute joint outside its limits is moved by a multiple of 2 pi when that lands inside
  (the same physical pose); otherwise the seed is refused (:class:`InputError` at
  ``seed.<joint>``);
- an unlimited revolute joint stays within (-pi, pi] of its seed value: the assembled value
  is wrapped by multiples of 2 pi (again the same pose), so that joints do not come back
  several turns away;
- when the loops close only outside the limits, the assembly is run again with each joint
  that reaches a limit held there (:func:`assemble_within`); if that fails too, an
  :class:`AssemblyError` names the joint, its value and its limits.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from .configuration import JointLimit
from .errors import AssemblyError, InputError
from .kinematics.newton import min_norm_step
from .kinematics.system import KinematicSystem

if TYPE_CHECKING:  # annotations only
    from .mechanism import Mechanism

__all__ = [
    "REVOLUTE",
    "base_configuration",
    "keyframes",
    "revolute_joints",
    "wrap_into_limits",
    "wrap_near",
    "first_violation",
    "settle",
    "assemble_within",
]

#: Pinocchio's 1-DOF revolute joints stored as one angle (2 pi periodic)
REVOLUTE = (
    "JointModelRX",
    "JointModelRY",
    "JointModelRZ",
    "JointModelRevoluteUnaligned",
)
_TWO_PI = 2.0 * math.pi


def keyframes(model: pin.Model) -> list[str]:
    """The named reference configurations of a model (MJCF keyframes), ``qpos0`` aside."""
    return [e.key() for e in model.referenceConfigurations if e.key() != "qpos0"]


def base_configuration(model: pin.Model, keyframe: str | None) -> np.ndarray:
    """The configuration seeds start from: a keyframe, else ``qpos0``, else neutral.

    Raises:
        NameNotFound: an unknown keyframe (``InputError`` when the model has none).
    """
    refs = {e.key(): np.array(e.data(), dtype=float) for e in model.referenceConfigurations}
    if keyframe is not None:
        if keyframe not in refs or keyframe == "qpos0":
            from .errors import NameNotFound

            names = keyframes(model)
            if not names:
                raise InputError(
                    f"keyframe '{keyframe}': the model has no keyframes (keyframes are MJCF "
                    "<keyframe><key name=...>)",
                    key="seed.keyframe",
                    value=keyframe,
                )
            raise NameNotFound("keyframe", keyframe, names, key="seed.keyframe")
        return refs[keyframe]
    return refs.get("qpos0", pin.neutral(model))


def revolute_joints(model: pin.Model) -> list[tuple[str, int]]:
    """(name, index in q) of the 1-DOF revolute joints stored as one angle."""
    return [
        (model.names[j], model.joints[j].idx_q)
        for j in range(1, model.njoints)
        if model.joints[j].shortname() in REVOLUTE
    ]


def wrap_near(q: np.ndarray, center: np.ndarray, joints: list[tuple[str, int]]) -> np.ndarray:
    """q with each listed angle moved by 2 pi k into (center - pi, center + pi]."""
    q = np.array(q, dtype=float)
    for _, iq in joints:
        d = q[iq] - center[iq]
        q[iq] = center[iq] - (((-d + math.pi) % _TWO_PI) - math.pi)
    return q


def wrap_into_limits(q: np.ndarray, limits: list[JointLimit], revolute: set[int]) -> np.ndarray:
    """q with each revolute joint outside its limits moved by 2 pi k inside, where one
    multiple lands inside (the one nearest the middle of the limits)."""
    q = np.array(q, dtype=float)
    for lim in limits:
        v = q[lim.iq]
        if lim.iq not in revolute or lim.lower - 1e-9 <= v <= lim.upper + 1e-9:
            continue
        mid = 0.5 * (lim.lower + lim.upper)
        cand = v + _TWO_PI * round((mid - v) / _TWO_PI)
        for c in (cand, cand - _TWO_PI, cand + _TWO_PI):
            if lim.lower - 1e-9 <= c <= lim.upper + 1e-9:
                q[lim.iq] = c
                break
    return q


def first_violation(q: np.ndarray, limits: list[JointLimit]) -> JointLimit | None:
    """The first joint whose value lies outside its limits (1e-9 slack), or ``None``."""
    for lim in limits:
        if not lim.lower - 1e-9 <= q[lim.iq] <= lim.upper + 1e-9:
            return lim
    return None


def _limits_text(lim: JointLimit, source: str) -> str:
    return f"beyond its limits [{lim.lower:.6g}, {lim.upper:.6g}] ({source})"


def check_seed(
    q_seed: np.ndarray, limits: list[JointLimit], revolute: set[int], source: str
) -> tuple[np.ndarray, JointLimit | None, str]:
    """The seed with revolute joints wrapped into their limits, and the first joint left
    outside them (``None`` if none) with the message that says so."""
    q = wrap_into_limits(q_seed, limits, revolute)
    bad = first_violation(q, limits)
    if bad is None:
        return q, None, ""
    return (
        q,
        bad,
        (f"seed value {q[bad.iq]:.6g} of joint '{bad.name}' is {_limits_text(bad, source)}"),
    )


def settle(mech: Mechanism, q_seed: np.ndarray, q: np.ndarray, source: str) -> np.ndarray:
    """The assembled configuration, wrapped near the seed and kept inside the limits.

    Args:
        mech: the mechanism (its loops, model and limits).
        q_seed: the seed the assembly started from (inside the limits).
        q: the configuration the assembly reached.
        source: the limits' origin for messages (``URDF``, ``MJCF``).

    Raises:
        AssemblyError: the loops close only with a joint beyond its limits.
    """
    model = mech.model
    limits = list(mech.joint_limits)
    revolute = revolute_joints(model)
    limited = {lim.iq for lim in limits}
    rev_iq = {iq for _, iq in revolute}
    q = wrap_near(q, q_seed, [(n, iq) for n, iq in revolute if iq not in limited])
    q = wrap_into_limits(q, limits, rev_iq)
    bad = first_violation(q, limits)
    if bad is None:
        return q
    value = float(q[bad.iq])
    within = assemble_within(mech, q_seed, limits)
    if within is not None:
        within = wrap_near(within, q_seed, [(n, iq) for n, iq in revolute if iq not in limited])
        if first_violation(within, limits) is None:
            return within
    raise AssemblyError(
        f"the loops close from the seed only with joint '{bad.name}' = {value:.6g}, "
        f"{_limits_text(bad, source)}: move the seed (seed: {{{bad.name}: ...}}) nearer an "
        "assembly inside the limits",
        residual=max(bad.lower - value, value - bad.upper),
        location=mech.name,
    )


def assemble_within(
    mech: Mechanism, q_seed: np.ndarray, limits: list[JointLimit], max_iter: int = 200
) -> np.ndarray | None:
    """Close the loops from the seed, holding every joint that reaches a limit there.

    Damped Newton with minimum-norm steps (as :func:`pkmtorque.kinematics.assemble`) on the
    loop equations, where a step that would carry a joint past a limit stops it at the limit
    and removes it from the later steps (its column of the Jacobian is zeroed).

    Returns:
        The closed configuration, or ``None`` when the held joints leave the loops open.
    """
    model = mech.model
    system = KinematicSystem(mech, "assemble")
    by_iq = {lim.iq: lim for lim in limits}
    iv_of = {model.joints[j].idx_q: model.joints[j].idx_v for j in range(1, model.njoints)}
    held = np.zeros(model.nv, dtype=bool)
    q = np.array(q_seed, dtype=float)
    f, a = system(q)
    err = float(np.abs(f).max()) if f.size else 0.0
    for _ in range(max_iter):
        if err < mech.tol:
            return q
        a = np.array(a)
        a[:, held] = 0.0
        dq = min_norm_step(a, f)
        dq[held] = 0.0
        if not np.all(np.isfinite(dq)):
            return None
        t = 1.0
        while True:
            qn = pin.integrate(model, q, t * dq)
            stops = []
            for iq, lim in by_iq.items():
                if not lim.lower <= qn[iq] <= lim.upper:
                    qn[iq] = min(max(qn[iq], lim.lower), lim.upper)
                    stops.append(iv_of[iq])
            fn, an = system(qn)
            errn = float(np.abs(fn).max())
            if errn < err or t < 1e-4:
                break
            t *= 0.5
        if not errn < err:
            return None
        held[stops] = True
        q, f, a, err = qn, fn, an, errn
    return q if err < mech.tol else None
