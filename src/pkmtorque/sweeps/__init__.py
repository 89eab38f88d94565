"""Design sweeps: many designs of a parametric mechanism, on Dask distributed.

A parametric mechanism is a mechanism file whose ``urdf:`` is a xacro file
(:mod:`pkmtorque.spec.xacro`); a sweep varies its ``<xacro:arg>`` s over every combination of
given values or a Latin hypercube, asks every design the same question (peak efforts along
a path or over a workspace grid, the best actuation layout) and returns one row per design::

    import pkmtorque as pk

    res = pk.sweep("examples/sweep_2rrr.yaml", workers=2)   # a local cluster of 2 processes
    res.rows[0]       # {'design': 0, 'l1': 0.18, 'l4': 0.18, 'max_abs_minnorm': ..., 'error': ''}
    res.best("minmax", 3)
    res.to_csv()      # or res.to_parquet(), res.to_pandas() if pandas is installed

(The package is ``sweeps`` so that ``pk.sweep``, the function, keeps its name: importing a
module ``pkmtorque.sweep`` would rebind that attribute to the module.)

The rooms:

* :mod:`.spec`: the sweep file (:func:`read_sweep_spec`, :class:`SweepSpec`);
* :mod:`.designs`: full factorial and Latin hypercube (:class:`DesignSet`);
* :mod:`.bundle`: the mechanism's files as text, rebuilt on each worker
  (:class:`MechanismBundle`);
* :mod:`.evaluate`: one design, one row (:func:`run_design`);
* :mod:`.plan`: the checks against the nominal design before any worker starts
  (:func:`plan_sweep`);
* :mod:`.run`: :func:`sweep` on Dask (a local cluster, an existing one) or serially;
* :mod:`.result`: :class:`SweepResult`, its rows, CSV, Parquet and pandas.
"""

from __future__ import annotations

from .bundle import MechanismBundle
from .designs import DesignSet, full_factorial, latin_hypercube
from .evaluate import DesignStudy, run_design, run_designs
from .plan import SweepPlan, plan_sweep
from .result import OUTPUT_SUFFIXES, SweepResult
from .run import SweepInterrupted, default_workers, sweep
from .spec import SWEEP_KEYS, SweepSpec, parse_sweep_spec, read_sweep_spec

__all__ = [
    "sweep",
    "SweepResult",
    "SweepInterrupted",
    "SweepSpec",
    "SweepPlan",
    "DesignSet",
    "DesignStudy",
    "MechanismBundle",
    "SWEEP_KEYS",
    "OUTPUT_SUFFIXES",
    "read_sweep_spec",
    "parse_sweep_spec",
    "plan_sweep",
    "full_factorial",
    "latin_hypercube",
    "run_design",
    "run_designs",
    "default_workers",
]
