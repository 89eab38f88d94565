"""Closed-loop kinematics on the configuration manifold: assembly, IK, FK, paths.

- :mod:`.newton`: damped Newton with minimum-norm steps on the manifold;
- :mod:`.system`: the equations ``F(q) = 0`` of assembly, IK and FK, and the working-mode
  signature;
- :mod:`.continuation`: assembly, IK and FK by continuation (no silent branch jumps);
- :mod:`.batch`: the same kinematics for N configurations at once (numpy);
- :mod:`.path`: path IK and ``j`` along a path (``track``), sequential or batched.
"""

from __future__ import annotations

from .batch import BatchKinematics, agrees_with_pinocchio
from .continuation import assemble, check_targets, continue_to, fk, ik
from .newton import NewtonResult, min_norm_step, newton
from .path import PathResult, ik_path, track, working_modes
from .system import KinematicSystem

__all__ = [
    "assemble",
    "ik",
    "fk",
    "ik_path",
    "track",
    "PathResult",
    "working_modes",
    "KinematicSystem",
    "BatchKinematics",
    "agrees_with_pinocchio",
    "newton",
    "NewtonResult",
    "min_norm_step",
    "continue_to",
    "check_targets",
]
