r"""The paper's case studies: its three mechanisms, paths and loads, and its values.

:func:`reproduce` runs the bundled 2-, 3- and 4-RRR studies of Choi, Seo & Lee (each
described by its YAML's ``study:`` mapping, :mod:`.spec`) and sets our peaks beside the
paper's Tables II and III (:class:`CaseResult`); :func:`run_case` runs one.

The case studies
----------------
Each bundled mechanism's YAML carries a ``study:`` mapping (validated by :func:`.study_spec`;
keys in :data:`.STUDY_KEYS`) with the path, the wrench and the paper's values. The paper gives
the link sizes of all three mechanisms and the 2-RRR's load (``[-1, -1]`` N, no moment), but
neither the centres and radii of its circular paths nor the 3-/4-RRR loads. So exact agreement
is impossible: the peaks depend on where the circle lies (the 2-RRR's min-max peak for a
``[-1, -1]`` N load ranges from about 45 to 270 N·mm over its workspace). Our choices:

* the load ``[-1, -1]`` N with zero moment for all three (the paper's 2-RRR load; nothing
  suggests another for the others, and only its direction affects the rates);
* for the path, a circle chosen among a grid of centres and radii (10-80 mm) that stay
  regular: along the whole circle ``sigma_min(j)`` and ``sigma_min(J_e G)`` (the distance to
  the actuation and serial singularities) stay at least half their values at the seed
  configuration, and for the 2-RRR (whose Table II has a non-redundant column) so does the
  smallest singular value of the square sub-matrix of the non-redundant case. Among those, the
  circle minimising the RMS log-error of the peaks and rates against the paper's was kept,
  with the platform angle held at 0 (2-/4-RRR), 360 samples (one per degree).

Results (N·mm; rate in % of the table's reference, the proposed method in Table II and the
minimum-norm one in Table III):

=====  ===============================  ============  ===============  ==============
case   circle (centre; radius) [m]      method        ours (rate)      paper (rate)
=====  ===============================  ============  ===============  ==============
2-RRR  (0.28, 0.29); 0.01               nonredundant  213.8 (291)      216.9 (339)
\                                       minnorm       77.86 (106)      70.48 (110)
\                                       minmax        73.49 (100)      64.01 (100)
3-RRR  (0.20, 0.144); 0.05              minnorm       337.1 (100)      400.9 (100)
\                                       minmax        274.1 (81.3)     368.7 (92.0)
4-RRR  (0.12, 0.06); 0.04               minnorm       123.4 (100)      186.6 (100)
\                                       minmax        115.7 (93.8)     164.7 (88.3)
=====  ===============================  ============  ===============  ==============

The 2-RRR comes within 1.5 %, 10 % and 15 % of Table II. The 3-RRR and 4-RRR peaks stay
below the paper's on every regular circle we tried (up to about 340 and 130 N·mm for this
load), so their paths must differ from ours in a way we cannot recover (a larger load, or a
path closer to a singularity). Circles about the seed poses, for comparison: 2-RRR
(0.075, 0.25), r = 0.02 m: 177.2 / 166.1 / 140.2 N·mm; 3-RRR centroid (0.3, 0.1732),
r = 0.05 m: 281.4 / 208.7; 4-RRR centre (0.1, 0.1), r = 0.02 m: 57.6 / 55.8. The orderings
the paper reports (proposed <= minimum-norm <= non-redundant) hold on every path, as they
must: min-max is the exact optimum of the peak at every sample.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path as FilePath
from typing import Any

from ..errors import InputError
from ..mechanism import load
from .path_study import PathStudy, Progress, effort_unit, run_path
from .spec import StudySpec, study_spec

__all__ = ["CASES", "CaseResult", "Reproduction", "run_case", "reproduce"]

#: the bundled case studies, in the paper's order
CASES = ("2rrr", "3rrr", "4rrr")


@dataclass
class CaseResult:
    """One case study: our peaks beside the paper's.

    Attributes:
        key: the bundled mechanism's name (``"2rrr"``).
        name: the case's name (``"2-RRR"``).
        spec: the validated study.
        study: the :class:`PathStudy`.
        scale: factor from SI efforts to the display unit (1000 for N·m -> N·mm).
        unit: the display unit of ``paper`` and of the tables (``"N·mm"``).
        rates: method -> our peak in % of the reference method's.
        paper_rates: method -> the paper's, in % of its reference.
        seconds: wall time of the run [s].
    """

    key: str
    name: str
    spec: StudySpec
    study: PathStudy
    scale: float
    unit: str
    rates: dict[str, float]
    paper_rates: dict[str, float]
    seconds: float = 0.0

    @property
    def paper(self) -> dict[str, float]:
        """Method -> the paper's peak [display unit, N·mm]."""
        return self.spec.paper

    @property
    def table(self) -> str:
        return self.spec.table

    @property
    def rate_reference(self) -> str:
        return self.spec.rate_reference

    def ours(self) -> dict[str, float]:
        """Method -> our peak in the display unit (N·mm)."""
        return {m: v * self.scale for m, v in self.study.max_abs.items()}

    def to_json(self) -> dict[str, Any]:
        """JSON-ready: ``max_abs`` in SI (N·m), ``paper`` in the display unit (N·mm)."""
        st = self.study
        return {
            "name": self.name,
            "key": self.key,
            "table": self.table,
            "max_abs": {m: float(v) for m, v in st.max_abs.items()},
            "paper": dict(self.paper),
            "rates": dict(self.rates),
            "paper_rates": dict(self.paper_rates),
            "rate_reference": self.rate_reference,
            "peaks": {m: dict(zip(st.actuated, map(float, p))) for m, p in st.peaks.items()},
            "skipped": dict(st.skipped),
            "path": st.info,
            "wrench": st.wrench.tolist(),
            "wrench_components": list(st.wrench_components),
            "actuated": list(st.actuated),
            "task": list(st.task),
            "samples": st.samples,
            "units": {"max_abs": st.unit, "paper": self.unit, "rates": "%"},
        }


class Reproduction(list):
    """The list of :class:`CaseResult` of :func:`reproduce`, with :meth:`to_json`."""

    def to_json(self) -> dict[str, Any]:
        """``{"cases": [case.to_json(), ...]}``."""
        return {"cases": [c.to_json() for c in self]}


def run_case(mech, progress: Progress | None = None, *, key: str = "") -> CaseResult:
    """Run the study described by the mechanism's ``study:`` mapping.

    Args:
        mech: a mechanism whose YAML has a ``study:`` mapping (the bundled 2rrr, 3rrr, 4rrr).
        progress: optional ``progress(label, done, total)`` callback.
        key: a short name for the case (default: the YAML file's stem).

    Raises:
        InputError: no or a malformed ``study:``; the errors of :func:`run_path`.
    """
    t0 = time.perf_counter()
    spec = study_spec(mech)
    path, info = spec.build_path(mech)
    st = run_path(mech, path, spec.wrench, spec.methods, progress, info=info, label=spec.name)
    _, scale, unit = effort_unit(mech)
    ref = spec.rate_reference
    rates = st.rates(ref) if ref in st.max_abs else {}
    paper_rates = (
        {m: 100.0 * v / spec.paper[ref] for m, v in spec.paper.items()} if ref in spec.paper else {}
    )
    if not key:
        key = FilePath(mech.spec.path).stem if mech.spec is not None and mech.spec.path else ""
    return CaseResult(
        key, spec.name, spec, st, scale, unit, rates, paper_rates, time.perf_counter() - t0
    )


def reproduce(names: Iterable[str] | str = CASES, progress: Progress | None = None) -> Reproduction:
    """Run the paper's case studies (bundled mechanisms with a ``study:`` mapping).

    Args:
        names: bundled names or YAML files (default ``2rrr``, ``3rrr``, ``4rrr``), or a
            comma-separated string.
        progress: optional ``progress(label, done, total)`` callback.

    Returns:
        A :class:`Reproduction` (a list of :class:`CaseResult`, with ``to_json()``).
    """
    if isinstance(names, str):
        names = [s.strip() for s in names.split(",") if s.strip()]
    names = list(dict.fromkeys(names))
    if not names:
        raise InputError(
            "give at least one case (valid: " + ", ".join(CASES) + ")", key="cases", valid=CASES
        )
    out = Reproduction()
    for name in names:
        mech = load(name)
        out.append(run_case(mech, progress, key=FilePath(str(name)).stem))
    return out
