"""What ``trajectory`` and ``report`` add for weights and motion: tables, CSV columns, the
duty figure.

A study run with gravity or along a timed path (``--period`` on a circle, a CSV time column)
carries, per method, the loop forces and (timed) the duty figures of every actuator
(:class:`pkmtorque.studies.PathStudy`): this module turns them into the text tables, the
extra columns of ``--out-csv`` and the ``{name}_duty.png`` figure.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .common import add_gravity_arg, format_table, parse_vector

__all__ = ["add_load_args", "parse_period", "profile_columns", "loads_text", "render_duty"]


def add_load_args(p) -> None:
    """``--period SECONDS`` and ``--gravity X,Y,Z|off`` of ``trajectory`` and ``report``."""
    p.add_argument(
        "--period",
        metavar="SECONDS",
        help="time of one turn of a --circle [s] (sample k at t = k T / N): the actuators "
        "then also carry the inertia, and the duty figures are reported (a --csv path "
        "gives its times in a t column)",
    )
    add_gravity_arg(p)


def parse_period(text: str | None) -> float | None:
    """``--period``: a positive time [s], or ``None``."""
    if text is None:
        return None
    period = float(parse_vector(text, "--period", 1)[0])
    if not period > 0:
        raise InputError(f"--period: expected a positive time [s], got '{text}'")
    return period


def _label(method: str) -> str:
    from ..distribution import METHODS

    rec = METHODS.get(method)
    return rec.label if rec is not None else method


def profile_columns(st) -> tuple[list[str], list[np.ndarray]]:
    """The extra ``--out-csv`` columns: names and (N,) values.

    ``t`` [s], ``speed_<actuator>`` and ``power_<method>_<actuator>`` (tau qdot [W]) on a
    timed path; ``required_<component>`` (the wrench
    the actuators deliver) with weights or motion; ``force_<method>_<loop>`` [N] and, where a
    loop transmits one, ``moment_<method>_<loop>`` [N·m] (magnitudes) where computed.
    """
    names: list[str] = []
    cols: list[np.ndarray] = []
    ld = st.loads
    if ld is not None and ld.grid is not None:
        names.append("t")
        cols.append(ld.grid.t)
        names += [f"speed_{a}" for a in st.actuated]
        cols += list(ld.speed.T)
        for m in st.defined:  # what the duty figures integrate
            names += [f"power_{m}_{a}" for a in st.actuated]
            cols += list((st.tau[m] * ld.speed).T)
    if ld is not None and ld.dynamic:
        names += [f"required_{c}" for c in st.wrench_components]
        cols += list(ld.required.T)
    for m in st.defined:
        lf = st.loop_forces.get(m)
        if lf is None:
            continue
        fn, mn = lf.force_norm, lf.moment_norm
        for i, loop in enumerate(lf.loops):
            names.append(f"force_{m}_{loop}")
            cols.append(fn[:, i])
            if np.any(mn[:, i]):
                names.append(f"moment_{m}_{loop}")
                cols.append(mn[:, i])
    return names, cols


def _duty_table(st) -> str:
    unit = st.unit
    header = [
        "method",
        f"static peak [{unit}]",
        f"dynamic peak [{unit}]",
        f"largest RMS [{unit}]",
        "peak power [W]",
        "positive work [J]",
        "net work [J]",
        "copper proxy [SI]",
    ]
    rows = []
    for m in st.defined:
        d = st.duty.get(m)
        if d is None:
            continue
        rows.append(
            [
                _label(m),
                f"{st.static_max_abs.get(m, np.nan):.4g}",
                f"{st.max_abs[m]:.4g}",
                f"{d.rms.max():.4g}",
                f"{d.peak_power.max():.4g}",
                f"{d.total_energy:.4g}",
                f"{d.net_work.sum():.4g}",
                f"{d.total_copper:.4g}",
            ]
        )
    return format_table(rows, header)


def _per_actuator_table(st, method: str) -> str:
    d = st.duty[method]
    header = [
        "actuator",
        f"peak [{st.unit}]",
        f"RMS [{st.unit}]",
        "peak speed",
        "peak power [W]",
        "positive work [J]",
    ]
    rows = [
        [a, f"{p:.4g}", f"{r:.4g}", f"{s:.4g}", f"{w:.4g}", f"{e:.4g}"]
        for a, p, r, s, w, e in zip(d.actuated, d.peak, d.rms, d.peak_speed, d.peak_power, d.energy)
    ]
    return format_table(rows, header)


def _loop_table(st) -> str:
    header = ["method", "loop", "peak |force| [N]", "peak |moment| [N·m]"]
    rows = []
    for m in st.defined:
        lf = st.loop_forces.get(m)
        if lf is None:
            continue
        for loop, p in lf.peaks().items():
            rows.append([_label(m), loop, f"{p['force']:.4g}", f"{p['moment']:.4g}"])
    return format_table(rows, header)


def loads_text(st) -> str:
    """The lines ``trajectory`` and ``report`` print after the method table: the gravity,
    the duty figures per method (timed paths), those of every actuator for the best method,
    and the peak loop forces; empty for the weightless statics."""
    ld = st.loads
    parts: list[str] = []
    if ld is not None and ld.dynamic:
        g = "off" if ld.gravity is None else ", ".join(f"{v:g}" for v in ld.gravity) + " m/s²"
        what = "weights and inertia" if ld.timed else "weights"
        parts.append(f"gravity {g}: the efforts above carry the mechanism's {what}")
        if ld.timed:
            grid = ld.grid
            kind = f"one period of {grid.period:g} s" if grid.periodic else "the path"
            parts.append(f"duty figures over {kind} (static peak: gravity only, no inertia)")
            parts.append(_duty_table(st))
            best = st.best()
            if best in st.duty:
                parts.append(f"{_label(best)}, per actuator (speed in rad/s or m/s):")
                parts.append(_per_actuator_table(st, best))
    if st.loop_forces:
        parts.append("loop forces (the wrench each loop's joint transmits; bearing loads):")
        parts.append(_loop_table(st))
        if not all(f.determinate for f in st.loop_forces.values()):
            parts.append(
                "(dependent loop equations: the reaction out of the mechanism's plane is "
                "statically indeterminate and left out)"
            )
    return "\n".join(parts)


def render_duty(st, name: str, title: str) -> dict[str, tuple[str, bytes]]:
    """``{"duty": (file name, PNG bytes)}`` on a timed path, else ``{}``."""
    if not st.duty:
        return {}
    from .. import plots

    fig = plots.figure_duty(st, title=f"{title}: duty figures and loop forces")
    return {"duty": (f"{name}_duty.png", plots.render_figure(fig))}
