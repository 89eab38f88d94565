"""Studies: run a path, get the tables; the paper's case studies; its Fig. 4.

A *study* follows the end-effector along a path under a constant (or per-sample) wrench,
distributes the wrench over the actuators with several methods at every sample, and reports
the peak effort of every method over the whole path, the quantity of Choi, Seo & Lee's
Tables II and III::

    import pkmtorque as pk
    from pkmtorque import studies

    mech = pk.load("2rrr")
    path, info = studies.make_path(mech, circle=[0.28, 0.29, 0.01], samples=360,
                                   hold={"rz": 0.0})
    st = studies.run_path(mech, path, [-1.0, -1.0, 0.0], info=info)
    st.max_abs            # method -> peak |tau| over the path [N·m]
    cases = studies.reproduce()          # the three case studies, with the paper's values
    cases.to_json()

The rooms:

* :mod:`.path_input`: :func:`make_path`, the path from a circle, waypoints or a CSV file;
* :mod:`.path_study`: :func:`run_path` and its :class:`PathStudy`, :func:`check_methods`,
  :func:`effort_unit`;
* :mod:`.spec`: :func:`study_spec`, a mechanism file's ``study:`` mapping validated;
* :mod:`.cases`: :func:`reproduce` and :func:`run_case`, the paper's case studies and how
  their paths were chosen;
* :mod:`.null_coefficient`: :func:`c_profile`, the paper's Fig. 4 at one pose.

This package never prints, draws or shows a progress bar: a caller that wants one passes
``progress``, a callable ``progress(label, done, total)`` (see :mod:`pkmtorque.progress`).
What a method is called and whether it needs a square sub-matrix are read from its record
(:data:`pkmtorque.distribution.METHODS`).
"""

from __future__ import annotations

from .cases import CASES, CaseResult, Reproduction, reproduce, run_case
from .null_coefficient import CProfile, c_profile
from .path_input import CIRCLE_SAMPLES as CIRCLE_SAMPLES
from .path_input import WAYPOINT_SAMPLES as WAYPOINT_SAMPLES
from .path_input import make_path
from .path_study import (
    DEFAULT_METHODS,
    METHOD_LABELS,
    PathStudy,
    Progress,
    check_methods,
    effort_unit,
    run_path,
)
from .spec import PATH_KEYS as PATH_KEYS
from .spec import STUDY_KEYS, StudySpec, study_spec

__all__ = [
    "DEFAULT_METHODS",
    "CASES",
    "STUDY_KEYS",
    "METHOD_LABELS",
    "Progress",
    "StudySpec",
    "PathStudy",
    "CaseResult",
    "Reproduction",
    "CProfile",
    "study_spec",
    "make_path",
    "run_path",
    "run_case",
    "reproduce",
    "c_profile",
    "effort_unit",
    "check_methods",
]
