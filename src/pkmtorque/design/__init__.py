"""Design tools: what a mechanism can hold, where, with which motors and how big.

* :mod:`.capability`: the available wrench set {j tau : lower <= tau <= upper} (a zonotope),
  its facets, margins along directions and force / moment radii (:func:`capability`);
* :mod:`.grid`, :mod:`.traverse`, :mod:`.workspace`: workspace maps over a grid of poses,
  every point reached by continuation in the seed's working mode (:func:`workspace`);
* :mod:`.layouts`: which joints to drive: every K-subset of candidate joints ranked by its
  min-max peak over a path or region (:func:`layouts`);
* :mod:`.sizing`: the ratings each actuator needs, per method, and the smallest uniform
  rating holding the load everywhere (:func:`size_actuators`).

Plain functions with plain results (dataclasses of numpy arrays with ``to_dict()`` and
``check()``): a sweep runs them per design. Figures are in :mod:`pkmtorque.plots_design`.
"""

from __future__ import annotations

from .capability import Capability, capability
from .grid import Grid, make_grid, parse_grid
from .layouts import Layout, LayoutStudy, layouts
from .sizing import Sizing, size_actuators, sizing_from_efforts, uniform_rating
from .workspace import WorkspaceMap, workspace

__all__ = [
    "Capability",
    "capability",
    "Grid",
    "make_grid",
    "parse_grid",
    "WorkspaceMap",
    "workspace",
    "Layout",
    "LayoutStudy",
    "layouts",
    "Sizing",
    "size_actuators",
    "sizing_from_efforts",
    "uniform_rating",
]
