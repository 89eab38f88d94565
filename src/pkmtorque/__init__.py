"""pkmtorque: actuation matrices and torque distribution for closed-chain mechanisms.

The flow: :func:`load` a mechanism (URDF spanning tree + YAML loop closures), get its
actuation matrix ``j`` (``w = j @ tau``) at a configuration, and :func:`distribute` torques
for a wrench::

    import pkmtorque as pk
    mech = pk.load("2rrr")                      # a bundled mechanism, or a path
    q = mech.ik([0.075, 0.25, 0.0])             # x [m], y [m], rz [rad]
    j = mech.actuation_matrix(q)                # (3, 4)
    d = pk.distribute(j, [-1.0, -1.0, 0.0])     # min-max torques [N·m]
"""

from __future__ import annotations

from .errors import (
    AssemblyError,
    BranchJumpError,
    InfeasibleError,
    InputError,
    KinematicsError,
    MechanismFileError,
    MissingDependency,
    NameNotFound,
    PkmError,
    PkmWarning,
    ShapeError,
    SingularityError,
)
from .kinematics import PathResult, track
from .mechanism import Actuation, Analysis, Mechanism, load

__version__ = "0.1.0"

__all__ = [
    "load",
    "Mechanism",
    "Actuation",
    "Analysis",
    "track",
    "PathResult",
    "distribute",
    "Distribution",
    "capability",
    "Capability",
    "workspace",
    "WorkspaceMap",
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
    "sweep",
    "PkmWarning",
]


def __getattr__(name):
    # the distribution package is built beside the core; import it lazily so that a
    # missing optional piece never breaks `import pkmtorque`
    if name in ("distribute", "Distribution", "METHODS"):
        from . import distribution

        return getattr(distribution, name)
    if name == "sweep":  # design sweeps (pkmtorque.sweeps): Dask is imported only when run
        from .sweeps import sweep

        return sweep
    if name in ("capability", "Capability", "workspace", "WorkspaceMap"):
        from . import design

        return getattr(design, name)
    raise AttributeError(f"module 'pkmtorque' has no attribute {name!r}")
