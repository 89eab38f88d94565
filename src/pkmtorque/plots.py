"""Figures of the case studies (matplotlib, Agg; PNG, PDF or SVG): the paper's Fig. 4, Fig. 5, bars.

* :func:`figure_c_profile`: Fig. 4 style: tau_i(c) = tau_p + c tau_n at one pose, and
  |tau_i(c)| with the searched vertices and the optimal one (c*, t*) marked.
* :func:`figure_profiles`: Fig. 5(a) style: every actuator's effort along the path, one panel
  per actuator, one line per method.
* :func:`figure_peaks`: Fig. 5(b) style: the peak effort of every method over the path, ours
  beside the paper's when given.
* :func:`figure_duty`: the duty figures of a timed path (RMS, peak, positive work per
  actuator and method, effort-speed operating points, loop forces along the path).

Each ``figure_*`` returns a :class:`matplotlib.figure.Figure` (built without pyplot: no global
state, nothing is ever shown); each ``plot_*`` draws it into a file written whole or not at all
(rendered in memory, then :func:`pkmtorque.fileio.write_atomic`: a temporary file and a
rename), in the format its suffix names (:data:`FIGURE_FORMATS`: ``.png``, ``.pdf``, ``.svg``).
matplotlib is imported inside the functions, so ``import pkmtorque.plots`` is cheap.
Efforts are drawn in the unit given (``scale`` multiplies the SI values: 1000 for N·mm).
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .distribution import METHODS, record_field
from .fileio import write_atomic

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .studies import CProfile, PathStudy

__all__ = [
    "METHOD_COLORS",
    "figure_c_profile",
    "figure_profiles",
    "figure_peaks",
    "figure_duty",
    "plot_c_profile",
    "plot_profiles",
    "plot_peaks",
    "save_png",
    "save_figure",
    "render_figure",
    "figure_format",
    "fit_texts",
    "FIGURE_FORMATS",
]

#: the figure file formats, by file suffix
FIGURE_FORMATS = ("png", "pdf", "svg")

#: a fixed colour per method, the same in every figure: a live view of the method records'
#: colours (:class:`pkmtorque.distribution.MethodRecord`)
METHOD_COLORS = record_field("color")
#: the colours of actuators, and of methods without a colour of their own
_ACTUATOR_COLORS = (
    "#1f77b4",
    "#d62728",
    "#2ca02c",
    "#9467bd",
    "#ff7f0e",
    "#8c564b",
    "#e377c2",
    "#17becf",
    "#bcbd22",
    "#7f7f7f",
)
_DPI = 120


def _record(method: str):
    """The method's record (label, colour, line style), or ``None`` for an unknown name."""
    return METHODS.get(method)


def _label(method: str) -> str:
    rec = _record(method)
    return rec.label if rec is not None else method


def _color(method: str, k: int) -> str:
    rec = _record(method)
    if rec is not None and rec.color is not None:
        return rec.color
    return _ACTUATOR_COLORS[k % len(_ACTUATOR_COLORS)]


def _linestyle(method: str) -> str:
    rec = _record(method)
    return rec.linestyle if rec is not None else "-"


def _new_figure(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=_DPI, layout="constrained")
    return fig


def _named_texts(fig: Figure) -> list:
    """The texts a figure's names live in: titles, axis labels, legend entries, figure texts
    (not tick labels, which matplotlib lays out itself)."""
    from matplotlib.legend import Legend

    texts = list(fig.texts)
    for ax in fig.axes:
        texts += [ax.title, ax.xaxis.label, ax.yaxis.label]
    for legend in fig.findobj(Legend):
        texts += list(legend.get_texts())
    return texts


def _legend(fig: Figure, handles: list, labels: list[str], fontsize: float = 9) -> None:
    """The figure's legend below the panels, in as many columns (up to 4) as fit its width."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    ncol = max(1, min(len(labels), 4))
    while True:
        legend = fig.legend(
            handles, labels, loc="outside lower center", ncol=ncol, fontsize=fontsize
        )
        if ncol == 1:
            return
        fig.draw_without_rendering()
        if legend.get_window_extent(canvas.get_renderer()).width <= fig.bbox.width - 4:
            return
        legend.remove()
        ncol -= 1


def fit_texts(fig: Figure, margin: float = 2.0) -> Figure:
    """Keep every name of a figure inside it: wrap titles, axis labels and legend entries
    that overflow it (long names are never clipped; legends are laid out in as many columns
    as fit when they are made).

    Args:
        fig: the figure (its layout is computed to measure the texts, without rendering).
        margin: pixels kept free at the figure's edges.

    Returns:
        The same figure.
    """
    import textwrap

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    for _ in range(4):
        fig.draw_without_rendering()
        renderer = canvas.get_renderer()
        box = fig.bbox
        changed = False
        for text in _named_texts(fig):
            label = text.get_text()
            if not text.get_visible() or not label.strip():
                continue
            ext = text.get_window_extent(renderer)
            over = max(
                (ext.width / max(box.width - 2 * margin, 1.0))
                if (ext.x0 < box.x0 + margin - 0.5 or ext.x1 > box.x1 - margin + 0.5)
                else 0.0,
                (ext.height / max(box.height - 2 * margin, 1.0))
                if (ext.y0 < box.y0 + margin - 0.5 or ext.y1 > box.y1 - margin + 0.5)
                else 0.0,
            )
            if over <= 0.0:
                continue
            lines = label.splitlines() or [label]
            longest = max(len(line) for line in lines)
            width = min(longest - 1, max(10, int(longest / max(over, 1.0) * 0.9)))
            wrapped = "\n".join(
                textwrap.fill(line, width, break_on_hyphens=False) for line in lines
            )
            if wrapped != label:
                text.set_text(wrapped)
                changed = True
        if not changed:
            break
    return fig


def figure_format(path: str | os.PathLike, what: str = "figure") -> str:
    """The format a figure file's suffix names (``png``, ``pdf`` or ``svg``).

    Raises:
        InputError: another suffix, or none (naming the file and the valid suffixes).
    """
    from .errors import InputError

    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in FIGURE_FORMATS:
        valid = ", ".join(f".{f}" for f in FIGURE_FORMATS)
        got = f"'.{suffix}'" if suffix else "no suffix"
        raise InputError(f"{what} {path}: unknown figure format ({got}); valid: {valid}")
    return suffix


def render_figure(fig: Figure, fmt: str = "png") -> bytes:
    """Render a figure in memory to the bytes of a PNG, PDF or SVG file."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    if fmt not in FIGURE_FORMATS:
        from .errors import InputError

        raise InputError(
            f"format: unknown figure format '{fmt}' (valid: {', '.join(FIGURE_FORMATS)})"
        )
    FigureCanvasAgg(fig)
    fit_texts(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=_DPI)
    return buf.getvalue()


def save_figure(fig: Figure, path: str | os.PathLike) -> Path:
    """Render a figure in memory in the format of the file's suffix, write it whole or not at all.

    Raises:
        InputError: an unknown suffix (:func:`figure_format`), the folder does not exist or
            cannot be written.
    """
    fmt = figure_format(path)
    return write_atomic(path, render_figure(fig, fmt))


def save_png(fig: Figure, path: str | os.PathLike) -> Path:
    """Render a figure to PNG in memory and write it whole or not at all (any file name).

    Raises:
        InputError: the folder does not exist or cannot be written.
    """
    return write_atomic(path, render_figure(fig, "png"))


# ---------------------------------------------------------------------------------- Fig. 4
def figure_c_profile(
    profile: CProfile,
    *,
    actuated: Sequence[str] | None = None,
    scale: float = 1.0,
    unit: str = "N·m",
    title: str = "",
) -> Figure:
    """Fig. 4 style: (a) tau_i(c), (b) |tau_i(c)| with the vertices and the optimum.

    Args:
        profile: from :func:`pkmtorque.studies.c_profile`.
        actuated: actuator names (legend), default tau_1..tau_n.
        scale: factor from SI to ``unit`` (1000 for N·mm).
        unit: the unit of the efforts and of c (c is the dropped actuator's effort).
        title: the figure's title.
    """
    n = profile.tau.shape[1]
    names = list(actuated) if actuated is not None else [f"tau_{i + 1}" for i in range(n)]
    c = profile.c * scale
    tau = profile.tau * scale
    fig = _new_figure(10.0, 4.8)
    ax_a, ax_b = fig.subplots(1, 2)
    for i in range(n):
        col = _ACTUATOR_COLORS[i % len(_ACTUATOR_COLORS)]
        ax_a.plot(c, tau[:, i], color=col, label=f"actuator {names[i]}")
        ax_b.plot(c, np.abs(tau[:, i]), color=col)
    env = np.abs(tau).max(axis=1)
    ax_b.plot(c, env, color="black", lw=3, alpha=0.18, label="max_i |tau_i| (envelope)")
    for ax in (ax_a, ax_b):
        ax.axhline(0.0, color="black", ls="--", lw=0.8)
        ax.axvline(profile.c_star * scale, color="black", ls=":", lw=0.8)
        ax.set_xlabel(f"coefficient c = effort of {names[profile.drop]} [{unit}]")
        ax.grid(True, alpha=0.3)
    # the searched vertices: pairwise crossings of the |tau_i| lines inside the range
    p, v = profile.tau_p * scale, profile.tau_n
    xs, ys = [], []
    lo, hi = c[0], c[-1]
    for i in range(n):
        for k in range(i + 1, n):
            for s in (1.0, -1.0):
                den = v[i] - s * v[k]
                if den != 0:
                    x = (s * p[k] - p[i]) / den
                    if lo <= x <= hi:
                        xs.append(x)
                        ys.append(abs(p[i] + x * v[i]))
    ax_b.plot(xs, ys, "o", ms=4, mfc="white", mec="black", mew=0.8, label="vertices searched")
    cs, ts = profile.c_star * scale, profile.t_star * scale
    ax_b.plot(
        [cs],
        [ts],
        "*",
        ms=14,
        color="gold",
        mec="black",
        zorder=5,
        label=f"optimum c* = {cs:.4g}, t* = {ts:.4g} {unit}",
    )
    ax_a.set_ylabel(f"effort tau_i [{unit}]")
    ax_b.set_ylabel(f"|tau_i| [{unit}]")
    ax_a.set_title("(a) tau(c) = tau_p + c tau_n")
    ax_b.set_title("(b) |tau_i(c)| and the optimal vertex")
    ax_b.set_ylim(bottom=0.0, top=max(float(env.max()), ts) * 1.05)
    handles, labels = [], []
    for ax in (ax_a, ax_b):
        h, lab = ax.get_legend_handles_labels()
        handles += h
        labels += lab
    _legend(fig, handles, labels)
    if title:
        fig.suptitle(title)
    return fig


def plot_c_profile(profile: CProfile, path: str | os.PathLike, **kwargs: Any) -> Path:
    """Write :func:`figure_c_profile` to a file, format by suffix (whole or not at all)."""
    return save_figure(figure_c_profile(profile, **kwargs), path)


# ---------------------------------------------------------------------------------- Fig. 5
def figure_profiles(
    study: PathStudy,
    *,
    methods: Sequence[str] | None = None,
    scale: float = 1.0,
    unit: str | None = None,
    title: str = "",
) -> Figure:
    """Fig. 5(a) style: every actuator's effort along the path, one line per method.

    The sample where each method reaches its peak is marked on the actuator that has it.

    Args:
        study: from :func:`pkmtorque.studies.run_path`.
        methods: the methods to draw (default every defined one but ``nonredundant``, left
            out as in the paper's Fig. 5(a): its peaks dwarf the others; the bar chart has
            it), in order.
        scale: factor from SI to ``unit``.
        unit: the unit of the efforts (default the study's SI unit).
        title: the figure's title.
    """
    if methods is None:
        methods = [m for m in study.defined if m != "nonredundant"] or list(study.defined)
    methods = [m for m in methods if m in study.tau]
    if not methods:
        from .errors import InputError

        raise InputError(
            "profiles: none of the methods asked for has results on this path "
            f"(defined: {', '.join(study.defined)})"
        )
    unit = unit or study.unit
    n = len(study.actuated)
    ncols = 1 if n == 1 else 2
    nrows = -(-n // ncols)
    fig = _new_figure(10.0, 1.0 + 2.3 * nrows)
    axes = _panels(fig, n, nrows, ncols)
    x = study.abscissa if study.abscissa is not None else np.arange(study.samples)
    for i, ax in enumerate(axes):
        for k, m in enumerate(methods):
            y = study.tau[m][:, i] * scale
            ax.plot(
                x,
                y,
                color=_color(m, k),
                ls=_linestyle(m),
                lw=1.6,
                label=_label(m) if i == 0 else None,
            )
            s = study.peak_sample[m]
            if int(np.argmax(np.abs(study.tau[m][s]))) == i:
                ax.plot([x[s]], [y[s]], "o", color=_color(m, k), ms=6, mec="black", label=None)
        ax.axhline(0.0, color="black", lw=0.6)
        ax.set_title(f"actuator {study.actuated[i]}", fontsize=10)
        ax.set_ylabel(f"effort [{unit}]")
        ax.grid(True, alpha=0.3)
    for ax in axes:
        # every panel reads on its own: tick labels on each, the axis name on the bottom row
        ax.xaxis.set_tick_params(labelbottom=True)
    for ax in axes[(nrows - 1) * ncols :]:
        ax.set_xlabel(study.abscissa_label)
    handles, labels = axes[0].get_legend_handles_labels()
    from matplotlib.lines import Line2D

    handles.append(Line2D([], [], marker="o", ls="", color="white", mec="black"))
    labels.append("peak of the method over the path")
    if "nonredundant" in study.tau and "nonredundant" not in methods:
        handles.append(Line2D([], [], ls=""))
        labels.append("(non-redundant left out, as in the paper's Fig. 5(a))")
    _legend(fig, handles, labels)
    if title:
        fig.suptitle(title)
    return fig


def _panels(fig: Figure, n: int, nrows: int, ncols: int) -> list:
    """n panels on an nrows x ncols grid sharing x; an odd last one spans the whole row (no
    empty panel)."""
    grid = fig.add_gridspec(nrows, ncols)
    axes: list = []
    for i in range(n):
        r, c = divmod(i, ncols)
        spec = grid[r, :] if (i == n - 1 and c == 0 and ncols > 1) else grid[r, c]
        axes.append(fig.add_subplot(spec, sharex=axes[0] if axes else None))
    return axes


def plot_profiles(study: PathStudy, path: str | os.PathLike, **kwargs: Any) -> Path:
    """Write :func:`figure_profiles` to a file, format by suffix (whole or not at all)."""
    return save_figure(figure_profiles(study, **kwargs), path)


# ---------------------------------------------------------------------------------- bars
def figure_peaks(
    max_abs: Mapping[str, float],
    paper: Mapping[str, float] | None = None,
    *,
    scale: float = 1.0,
    unit: str = "N·m",
    title: str = "",
    rates: Mapping[str, float] | None = None,
    paper_rates: Mapping[str, float] | None = None,
) -> Figure:
    """Fig. 5(b) style: the peak effort over the path per method, ours beside the paper's.

    Args:
        max_abs: method -> our peak [SI]; drawn times ``scale``.
        paper: method -> the paper's peak, already in ``unit`` (N·mm), or None.
        scale: factor from SI to ``unit``.
        unit: the display unit.
        title: the figure's title.
        rates: method -> our rate [%], written under the method names when given.
        paper_rates: method -> the paper's rate [%], written beside ours.
    """
    methods = list(max_abs)
    for m in paper or {}:
        if m not in methods:
            methods.append(m)
    ours = [max_abs[m] * scale if m in max_abs else np.nan for m in methods]
    fig = _new_figure(max(5.5, 1.9 * len(methods) + 1.5), 4.2)
    ax = fig.subplots()
    xs = np.arange(len(methods))
    width = 0.38 if paper else 0.6
    off = width / 2 if paper else 0.0
    colors = [_color(m, k) for k, m in enumerate(methods)]
    vals = [paper.get(m, np.nan) for m in methods] if paper else []
    every = np.array([v for v in list(ours) + vals if np.isfinite(v)] or [1.0])
    top = float(every.max())
    # one bar far above the rest (the non-redundant case near a singular square sub-matrix)
    # would flatten the others: cut the axis and write the value on the cut bar
    rest = np.sort(every)[:-1]
    if rest.size and top > 3.0 * rest.max():
        top = 1.6 * float(rest.max())
    bars = ax.bar(xs - off, ours, width, color=colors, edgecolor="black", label="ours")
    _values(ax, bars, ours, top)
    if paper:
        pb = ax.bar(
            xs + off,
            vals,
            width,
            color="white",
            edgecolor=colors,
            hatch="//",
            linewidth=1.5,
            label="paper (Choi, Seo & Lee)",
        )
        _values(ax, pb, vals, top)
    names = [_label(m) for m in methods]
    if rates:
        pr = paper_rates or {}
        names = [
            nm
            + (f"\nrate {rates[m]:.1f} %" if m in rates else "")
            + (f" (paper {pr[m]:.1f} %)" if m in pr else "")
            for nm, m in zip(names, methods)
        ]
    ax.set_xticks(xs, names)
    ax.set_ylabel(f"peak |tau_i| over the path [{unit}]")
    ax.set_ylim(0, top * 1.15)
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=9)
    if title:
        ax.set_title(title)
    return fig


def _values(ax, bars, values, top: float) -> None:
    """Write each bar's value above it (inside the top of a bar cut by the axis)."""
    for b, v in zip(bars, values):
        if not np.isfinite(v):
            continue
        x = b.get_x() + b.get_width() / 2
        if v > top * 1.15:
            ax.annotate(
                f"{v:.4g}\n(axis cut)",
                (x, top * 1.15),
                xytext=(0, -4),
                textcoords="offset points",
                ha="center",
                va="top",
                fontsize=8,
                color="white",
                fontweight="bold",
            )
        else:
            ax.annotate(
                f"{v:.4g}",
                (x, v),
                xytext=(0, 2),
                textcoords="offset points",
                ha="center",
                va="bottom",
                fontsize=8,
            )


def plot_peaks(
    max_abs: Mapping[str, float],
    path: str | os.PathLike,
    paper: Mapping[str, float] | None = None,
    **kwargs: Any,
) -> Path:
    """Write :func:`figure_peaks` to a file, format by suffix (whole or not at all)."""
    return save_figure(figure_peaks(max_abs, paper, **kwargs), path)


# ---------------------------------------------------------------------------------- duty
def figure_duty(study: PathStudy, *, title: str = "") -> Figure:
    """Duty figures of a timed path study, four panels.

    (a) RMS effort per actuator and method (bars), the peak marked above each bar;
    (b) positive mechanical work per cycle per actuator and method [J];
    (c) the effort-speed operating points of every actuator along the path (the best
    method), the plane a motor's torque-speed curve is drawn in;
    (d) the force each loop's joint transmits along the path (the best method) [N].

    Args:
        study: a :class:`pkmtorque.studies.PathStudy` run along a timed path.
        title: the figure's title.

    Raises:
        InputError: the study has no duty figures (an untimed path).
    """
    if not study.duty:
        from .errors import InputError

        raise InputError("the study has no duty figures: its path has no times", key="study")
    methods = [m for m in study.defined if m in study.duty]
    best = study.best() if study.best() in study.duty else methods[0]
    unit = study.unit
    speed_unit = {"N·m": "rad/s", "N": "m/s"}.get(unit, "rad/s or m/s")
    acts = study.actuated
    fig = _new_figure(12.0, 8.0)
    (ax_rms, ax_work), (ax_op, ax_loop) = fig.subplots(2, 2)
    xs = np.arange(len(acts))
    width = 0.8 / len(methods)
    for k, m in enumerate(methods):
        d = study.duty[m]
        off = (k - (len(methods) - 1) / 2) * width
        color = _color(m, k)
        label = f"{_label(m)} (total {d.total_energy:.3g} J)"
        ax_rms.bar(xs + off, d.rms, width, color=color, edgecolor="black", label=_label(m))
        ax_rms.plot(xs + off, d.peak, "_", color="black", ms=10, mew=2)
        ax_work.bar(xs + off, d.energy, width, color=color, edgecolor="black", label=label)
    ax_rms.plot([], [], "_", color="black", ms=10, mew=2, label="peak |tau|")
    for ax, ylabel in ((ax_rms, f"RMS effort [{unit}]"), (ax_work, "positive work per cycle [J]")):
        ax.set_xticks(xs, acts, rotation=45 if len(acts) > 6 else 0, ha="right")
        ax.set_ylabel(ylabel)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize=8)
    ax_rms.set_title("(a) RMS and peak effort per actuator", fontsize=10)
    ax_work.set_title("(b) positive mechanical work per actuator", fontsize=10)
    tau = study.tau[best]
    speed = study.loads.speed
    for i, a in enumerate(acts):
        c = _ACTUATOR_COLORS[i % len(_ACTUATOR_COLORS)]
        ls = ("-", "--", ":")[(i // len(_ACTUATOR_COLORS)) % 3]
        ax_op.plot(speed[:, i], tau[:, i], color=c, ls=ls, lw=1.2, label=a)
    ax_op.axhline(0.0, color="black", lw=0.6)
    ax_op.axvline(0.0, color="black", lw=0.6)
    ax_op.set_xlabel(f"speed [{speed_unit}]")
    ax_op.set_ylabel(f"effort [{unit}]")
    ax_op.set_title(f"(c) operating points, {_label(best)}", fontsize=10)
    ax_op.grid(True, alpha=0.3)
    ax_op.legend(fontsize=7, ncol=2 if len(acts) > 6 else 1)
    lf = study.loop_forces.get(best)
    t = study.loads.grid.t
    if lf is not None:
        for i, loop in enumerate(lf.loops):
            ax_loop.plot(t, lf.force_norm[:, i], lw=1.4, label=loop)
        ax_loop.set_ylabel("|force| [N]")
        ax_loop.legend(fontsize=7, ncol=2 if len(lf.loops) > 4 else 1)
    ax_loop.set_xlabel("time [s]")
    ax_loop.set_title(f"(d) loop forces along the path, {_label(best)}", fontsize=10)
    ax_loop.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig
