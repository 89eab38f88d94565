"""Torque distribution for redundantly actuated mechanisms: solve ``j @ tau = w``.

Pure linear algebra (numpy/scipy); no kinematics. Entry point :func:`distribute`; every method
has one :class:`MethodRecord` in :data:`METHODS` (solver, fast single-call path, whether it
uses a square sub-matrix or honours bounds, its label, colour and line style), registered by
its own module. A new method is a module in this package that registers its record
(:func:`register` or the :func:`register_method` decorator); method modules are discovered on
import, so adding a method touches that one module only.
"""

from __future__ import annotations

import importlib
import pkgutil

from .core import distribute
from .minmax import minmax
from .minnorm import minnorm, weighted
from .nonredundant import nonredundant
from .nullspace import nullspace
from .problem import MethodResult, Problem, validate
from .registry import (
    METHODS,
    MethodRecord,
    method,
    record_field,
    register,
    register_method,
    require_pointwise,
)
from .result import Distribution
from .smooth import smooth

# the modules of the package that are not methods (private helpers start with "_")
_INFRASTRUCTURE = ("core", "registry")

# discover further method modules
for _mod in pkgutil.iter_modules(__path__):
    if not _mod.name.startswith("_") and _mod.name not in _INFRASTRUCTURE:
        importlib.import_module(f"{__name__}.{_mod.name}")

__all__ = [
    "METHODS",
    "MethodRecord",
    "Distribution",
    "MethodResult",
    "Problem",
    "distribute",
    "method",
    "require_pointwise",
    "record_field",
    "register",
    "register_method",
    "validate",
    "minmax",
    "minnorm",
    "weighted",
    "nonredundant",
    "nullspace",
    "smooth",
]
