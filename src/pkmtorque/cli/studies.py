"""Commands along a path: ``trajectory``, ``reproduce``, ``report``.

* ``trajectory MECH PATH --wrench W``: peak |tau| per method along a path; the per-actuator
  profiles to ``--out-csv``, a Fig. 5-style plot to ``--plot``, an animated page to ``--html``.
* ``reproduce``: the paper's three case studies, Tables II/III beside the paper's values, and
  the figures (Fig. 4 style, Fig. 5 style, peak bars) in ``--outdir``.
* ``report MECH PATH --wrench W``: the same tables and figures for any mechanism and path,
  in SI units (N·m or N; N·mm only in ``reproduce``, beside the paper's values).

PATH is exactly one of ``--circle CX,CY,R``, ``--waypoints "x,y,..;x,y,..;.."`` or
``--csv FILE`` (a CSV file of poses, see :mod:`pkmtorque.paths`). The path's *input* CSV is
``--csv``; the profiles' *output* CSV is ``--out-csv`` (one flag cannot be both).
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..errors import InfeasibleError, InputError, MissingDependency, PkmError, SingularityError
from .common import (
    add_mechanism_args,
    emit_json,
    format_table,
    guard_outputs,
    load_mechanism,
    mechanism_inputs,
    methods_help,
    parse_gravity,
    parse_vector,
    sizing_table,
    write_atomic,
)
from .loads import add_load_args, loads_text, parse_period, profile_columns, render_duty

__all__ = [
    "register",
    "FIGURES",
    "profiles_csv",
    "render_figures",
    "write_figures",
    "figure_paths",
    "path_args",
    "build_path",
    "option_names",
]

#: the figures ``reproduce`` and ``report`` write, per case: name pattern -> what it is
FIGURES = {
    "fig4": "{name}_fig4.png: Fig. 4 style, tau_i(c) lines and the optimal vertex at the "
    "sample where the min-max peak occurs (r = 1 only)",
    "fig5": "{name}_fig5.png: Fig. 5 style, every actuator's effort along the path",
    "peaks": "{name}_peaks.png: peak effort per method (beside the paper's, for reproduce)",
    "duty": "{name}_duty.png: duty figures per actuator and method and the loop forces along "
    "the path (timed paths only: --period, or a CSV time column)",
}
DEFAULT_OUTDIR = "pkmtorque-figures"


def register(sub: argparse._SubParsersAction) -> None:
    figs = "; ".join(v.split(":")[0] for k, v in FIGURES.items() if k != "duty")
    p = sub.add_parser(
        "trajectory",
        help="peak actuator efforts along a path, per method",
        description="Track a path, distribute the wrench at every sample with "
        "every method, and print the peak |tau| of each.",
    )
    add_mechanism_args(p)
    path_args(p)
    add_load_args(p)  # --period, --gravity
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--out-csv",
        metavar="OUT",
        help="write the profiles: sample, pose coordinates, tau_<method>_<actuator>",
    )
    p.add_argument(
        "--plot",
        metavar="FIG",
        help="write a Fig. 5-style plot of the profiles (.png, .pdf or .svg, by the suffix)",
    )
    p.add_argument(
        "--html",
        metavar="FILE",
        help="write an animated 3D page of the path (pkmtorque.viz, meshcat)",
    )
    p.set_defaults(func=cmd_trajectory)

    p = sub.add_parser(
        "reproduce",
        help="the paper's case studies: Tables II/III, figures",
        description="Run the 2-, 3- and 4-RRR case studies of Choi, Seo & Lee "
        "(paths and loads from the bundled YAMLs' study: mappings), "
        "print Tables II/III with the paper's values beside ours, "
        f"and write the figures into --outdir ({figs}; no other "
        "file is written).",
    )
    p.add_argument(
        "--outdir",
        default=DEFAULT_OUTDIR,
        metavar="DIR",
        help=f"folder of the figures (default ./{DEFAULT_OUTDIR}; created if missing)",
    )
    p.add_argument(
        "--cases",
        default="2rrr,3rrr,4rrr",
        metavar="C1,C2,...",
        help="the cases to run (default 2rrr,3rrr,4rrr)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser(
        "report",
        help="tables and figures of a path study, any mechanism",
        description="The tables and figures of reproduce for any mechanism and "
        f"path (no paper column), in SI units (N·m or N): {figs}, and on a timed path "
        "NAME_duty.png (duty figures, loop forces); NAME the file's stem.",
    )
    add_mechanism_args(p)
    path_args(p)
    add_load_args(p)  # --period, --gravity
    p.add_argument(
        "--outdir",
        default=DEFAULT_OUTDIR,
        metavar="DIR",
        help=f"folder of the figures (default ./{DEFAULT_OUTDIR}; created if missing)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_report)


def path_args(p: argparse.ArgumentParser) -> None:
    """The path options of trajectory and report, and the methods to run along the path."""
    p.add_argument(
        "--circle",
        metavar="CX,CY,R",
        help="a circle in the first two task coordinates: centre and radius [m]",
    )
    p.add_argument(
        "--waypoints",
        metavar="'x,y,..;x,y,..'",
        help="a polyline through waypoints (full poses, or the first two task "
        "coordinates with the others held), separated by ';'",
    )
    p.add_argument(
        "--csv", metavar="FILE", help="a CSV file of poses (header: task coordinates, optional t)"
    )
    p.add_argument(
        "--samples",
        type=int,
        default=None,
        help="samples of a circle (default 360) or polyline (default 200)",
    )
    p.add_argument(
        "--hold",
        action="append",
        metavar="NAME=VALUE",
        help="value of a task coordinate the path does not move (default: the "
        "seed configuration's); repeatable",
    )
    p.add_argument(
        "--wrench",
        metavar="W1,W2,...",
        required=True,
        help="constant wrench on the end-effector in the task's components "
        "(e.g. fx,fy,mz for x,y,rz) [N, N·m]",
    )
    p.add_argument(
        "--methods",
        default="nonredundant,minnorm,minmax",
        metavar="M1,M2,...",
        help=f"distribution methods (default nonredundant,minnorm,minmax; {methods_help()})",
    )


# ---------------------------------------------------------------------------------- helpers
#: the library's parameter names -> the options they come from on the command line
_OPTION_NAMES = {
    "points": "--waypoints",
    "waypoints": "--waypoints",
    "circle": "--circle",
    "center": "--circle: centre",
    "radius": "--circle: radius",
    "samples": "--samples",
    "methods": "--methods",
    "method": "--method",
    "hold": "--hold",
    "period": "--period",
    "times": "--csv: the t column",
}


@contextlib.contextmanager
def option_names(method_option: str = "--methods") -> Iterator[None]:
    """Restate the library's errors with the command-line options they come from.

    ``points: ...`` becomes ``--waypoints: ...``, ``use method='minmax'`` becomes
    ``use --methods minmax`` (or ``method_option``), and so on; the error keeps its class.
    """
    try:
        yield
    except PkmError as exc:
        msg = str(exc)
        head, sep, rest = msg.partition(": ")
        if sep and head in _OPTION_NAMES:
            name = _OPTION_NAMES[head]
            if head in ("methods", "method"):
                name = method_option
            msg = f"{name}: {rest}"
        msg = msg.replace("use method='minmax'", f"use {method_option} minmax")
        msg = msg.replace("do not give samples", "do not give --samples")
        exc.args = (msg,)
        raise


def _check_cells(text: str, what: str, sep: str = ",") -> None:
    """No empty value between separators (parse_vector would drop it)."""
    cells = str(text).split(sep)
    for k, cell in enumerate(cells):
        if cell.strip() == "":
            raise InputError(f"{what} '{text}': value {k + 1} of {len(cells)} is empty")


def build_path(mech, args):
    from ..studies import make_path

    given = [f"--{k}" for k in ("circle", "waypoints", "csv") if getattr(args, k) is not None]
    if len(given) != 1:
        got = f"got {' and '.join(given)}" if given else "got none"
        raise InputError(
            f"{args.command}: give exactly one of --circle CX,CY,R, --waypoints "
            f"'x,y,..;x,y,..' or --csv FILE ({got})"
        )
    circle = waypoints = csv = None
    if args.circle is not None:
        _check_cells(args.circle, "--circle")
        circle = parse_vector(args.circle, "--circle", 3, ("cx", "cy", "r")).tolist()
    elif args.waypoints is not None:
        rows = args.waypoints.split(";")
        for k, r in enumerate(rows):
            if r.strip() == "":
                raise InputError(
                    f"--waypoints '{args.waypoints}': waypoint {k + 1} of {len(rows)} is empty"
                )
            _check_cells(r, f"--waypoints: waypoint {k + 1}")
        pts = [
            parse_vector(r, f"--waypoints: waypoint {k + 1}").tolist() for k, r in enumerate(rows)
        ]
        if len({len(r) for r in pts}) > 1:
            sizes = ", ".join(str(len(r)) for r in pts)
            raise InputError(
                f"--waypoints: every waypoint needs the same number of values (got {sizes})"
            )
        waypoints = pts
    else:
        csv = args.csv
    hold = [h for item in (args.hold or []) for h in item.split(",") if h.strip()]
    period = parse_period(getattr(args, "period", None))  # (trajectory and report only)
    with option_names():
        return make_path(
            mech,
            circle=circle,
            waypoints=waypoints,
            csv=csv,
            samples=args.samples,
            hold=hold,
            period=period,
        )


def _check_output(path: str | None, what: str) -> None:
    """Fail before the work, not after it: the folder must exist."""
    if path is None:
        return
    if str(path).strip() == "":
        raise InputError(f"{what}: empty file name")
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"{what} {path}: folder '{folder}' does not exist")
    if p.is_dir():
        raise InputError(f"{what} {path}: is a folder, not a file name")


def _check_outdir(text: str) -> Path:
    """Check --outdir before the work; it is created only when the figures are written."""
    if str(text).strip() == "":
        raise InputError("--outdir: empty folder name (give a folder, e.g. --outdir figures)")
    d = Path(text)
    if d.exists() and not d.is_dir():
        raise InputError(f"--outdir {text}: exists and is not a folder")
    anc = d.absolute()
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise InputError(f"--outdir {text}: cannot create it: '{anc}' is not a folder")
    return d


def _make_outdir(d: Path) -> None:
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--outdir {d}: cannot create it: {exc.strerror or exc}") from None


def figure_paths(outdir: Path, name: str) -> dict[str, Path]:
    """Figure kind -> the file :func:`write_figures` may write for this name."""
    return {kind: outdir / f"{name}_{kind}.png" for kind in FIGURES}


def _guard_figures(inputs: list, outdir: Path, names: list[str]) -> None:
    outs = {
        f"--outdir ({f.name})": f for name in names for f in figure_paths(outdir, name).values()
    }
    guard_outputs(inputs, outs)


def _run(mech, path, info, wrench, methods, progress, label="", gravity=None):
    from ..studies import run_path

    with option_names():
        kw = {"info": info, "label": label, "gravity": gravity}
        return run_path(mech, path, wrench, methods, progress, **kw)


def _methods(text: str) -> tuple[str, ...]:
    from ..studies import check_methods

    with option_names():
        return check_methods(text)


def _raise_if_infeasible(st) -> None:
    """minmax enforces the bounds exactly: if it fails, no distribution meets them."""
    if _infeasible(st):
        raise InfeasibleError(
            f"{st.name}: no torques within the limits hold this wrench all "
            "along the path (minmax is infeasible somewhere); no file written",
            float("nan"),
        )


def _infeasible(st) -> bool:
    return st.feasible.get("minmax") is False


def profiles_csv(st) -> str:
    """The ``--out-csv`` text: sample, pose coordinates, tau_<method>_<actuator> [SI], then
    the columns of :func:`.loads.profile_columns` where computed (t, speeds, powers, the
    required wrench, loop forces).

    Values are written as Python's shortest round-tripping repr (full precision).
    """
    methods = st.defined
    header = ["sample", *st.task] + [f"tau_{m}_{a}" for m in methods for a in st.actuated]
    names, cols = profile_columns(st)  # t, speeds, required wrench, loop forces
    header += names
    lines = [",".join(header)]
    for k in range(st.samples):
        row = [str(k)] + [repr(float(v)) for v in st.poses[k]]
        for m in methods:
            row += [repr(float(v)) for v in st.tau[m][k]]
        row += [repr(float(c[k])) for c in cols]
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def _fmt_wrench(st) -> str:
    units = {"f": "N", "m": "N·m"}
    w = st.wrench if st.wrench.ndim == 1 else st.wrench[0]
    return ", ".join(f"{c} = {v:g} {units[c[0]]}" for c, v in zip(st.wrench_components, w))


def _label(method: str) -> str:
    """How the paper names a method (its record's label)."""
    from ..distribution import METHODS

    rec = METHODS.get(method)
    return rec.label if rec is not None else method


def _method_table(st, scale: float, unit: str, paper=None, rates=None, paper_rates=None) -> str:
    header = ["method", f"max |tau| [{unit}]"]
    if paper is not None:
        header.append(f"paper [{unit}]")
    if rates is not None:
        header.append("rate [%]")
    if paper_rates is not None:
        header.append("paper rate [%]")
    header += [f"{a} [{unit}]" for a in st.actuated] + ["at sample"]
    rows = []
    for m in st.methods:
        label = _label(m)
        if m not in st.tau:
            row = [label, "undefined"]
            if paper is not None:
                row.append(f"{paper[m]:.4g}" if m in paper else "-")
            row += ["-"] * ((rates is not None) + (paper_rates is not None))
            rows.append(row + ["-"] * len(st.actuated) + ["-"])
            continue
        row: list[Any] = [label, f"{st.max_abs[m] * scale:.4g}"]
        if paper is not None:
            row.append(f"{paper[m]:.4g}" if m in paper else "-")
        if rates is not None:
            row.append(f"{rates[m]:.1f}" if m in rates else "-")
        if paper_rates is not None:
            row.append(f"{paper_rates[m]:.1f}" if m in paper_rates else "-")
        row += [f"{v * scale:.4g}" for v in st.peaks[m]]
        row.append(str(st.peak_sample[m]))
        rows.append(row)
    text = format_table(rows, header)
    for m, why in st.skipped.items():
        text += f"\n{_label(m)} left out: {why}"
    if st.lower is not None:
        flags = ", ".join(f"{m} {'within' if ok else 'OUTSIDE'}" for m, ok in st.feasible.items())
        text += f"\nlimits: {flags}"
    return text


def render_figures(
    st,
    name: str,
    title: str,
    scale: float,
    unit: str,
    paper=None,
    rates=None,
    paper_rates=None,
) -> tuple[dict[str, tuple[str, bytes]], list[str]]:
    """Render a study's figures (:data:`FIGURES`) in memory, PNG.

    Returns:
        Figure kind -> (file name, PNG bytes), and notes on the figures skipped.
    """
    from .. import plots
    from ..studies import c_profile

    figs: dict[str, tuple[str, bytes]] = {}
    notes: list[str] = []
    best = st.best()
    k = st.peak_sample[best]
    if st.redundancy == 1:
        try:
            prof = c_profile(st.j[k], st.wrench_at(k))
        except SingularityError as exc:
            notes.append(f"{name}_fig4.png skipped: {exc}")
        else:
            pose = ", ".join(f"{t} = {v:.4g}" for t, v in zip(st.task, st.poses[k]))
            fig = plots.figure_c_profile(
                prof,
                actuated=st.actuated,
                scale=scale,
                unit=unit,
                title=f"{title}: null-space coefficient at sample {k} "
                f"({pose}), where the {best} peak occurs",
            )
            figs["fig4"] = (f"{name}_fig4.png", plots.render_figure(fig))
    else:
        notes.append(
            f"{name}_fig4.png skipped: redundancy r = {st.redundancy}; only r = 1 has "
            "a scalar null-space coefficient c"
        )
    fig = plots.figure_profiles(
        st, scale=scale, unit=unit, title=f"{title}: actuator efforts along the path"
    )
    figs["fig5"] = (f"{name}_fig5.png", plots.render_figure(fig))
    fig = plots.figure_peaks(
        st.max_abs,
        paper,
        scale=scale,
        unit=unit,
        rates=rates,
        paper_rates=paper_rates,
        title=f"{title}: peak effort over the path",
    )
    figs["peaks"] = (f"{name}_peaks.png", plots.render_figure(fig))
    return figs, notes


def _write_rendered(outdir: Path, figs: dict[str, tuple[str, bytes]]) -> dict[str, str]:
    _make_outdir(outdir)
    return {kind: str(write_atomic(outdir / f, data)) for kind, (f, data) in figs.items()}


def write_figures(
    st,
    outdir: Path,
    name: str,
    title: str,
    scale: float,
    unit: str,
    paper=None,
    rates=None,
    paper_rates=None,
) -> tuple[dict[str, str], list[str]]:
    """Write a study's figures (:data:`FIGURES`) into ``outdir``, and no other file.

    Every figure is rendered in memory first; ``outdir`` is created (if missing) only then.

    Args:
        st: the :class:`pkmtorque.studies.PathStudy`.
        outdir: the folder (created if missing).
        name: the file name prefix (``2rrr`` -> ``2rrr_fig4.png`` ...).
        title: the figures' title prefix.
        scale, unit: display unit of the efforts (1000, ``"N·mm"``).
        paper, rates, paper_rates: the paper's peaks [unit] and the rates [%], for the bars.

    Returns:
        Figure kind -> path written, and notes on the figures skipped (Fig. 4 for r != 1).
    """
    figs, notes = render_figures(st, name, title, scale, unit, paper, rates, paper_rates)
    return _write_rendered(Path(outdir), figs), notes


# ---------------------------------------------------------------------------------- commands
def cmd_trajectory(args) -> int:
    from ..progress import make_progress

    methods = _methods(args.methods)
    mech = load_mechanism(args)
    outs = {"--out-csv": args.out_csv, "--plot": args.plot, "--html": args.html}
    guard_outputs(mechanism_inputs(mech) + [args.csv], outs)
    for what, path in outs.items():
        _check_output(path, what)
    if args.plot:
        from ..plots import figure_format

        figure_format(args.plot, "--plot")
    if args.html:
        try:
            from ..viz import export_trajectory_html
        except ImportError as exc:
            raise MissingDependency(
                f"--html needs the 3D viewer (pkmtorque.viz with meshcat: "
                f"pip install meshcat): {exc}"
            ) from None
    w = parse_vector(args.wrench, "--wrench", len(mech.task), mech.wrench_components)
    gravity = parse_gravity(mech, args.gravity)
    path, info = build_path(mech, args)
    with make_progress(args.json) as bar:
        st = _run(mech, path, info, w, methods, bar, gravity=gravity)
    outputs: dict[str, str] = {}
    if not _infeasible(st):
        # everything rendered in memory first; then the files, each whole or not at all
        csv_text = profiles_csv(st) if args.out_csv else None
        plot_bytes = None
        if args.plot:
            from .. import plots

            fig = plots.figure_profiles(
                st, methods=list(st.defined), title=f"{st.name}: actuator efforts along the path"
            )
            plot_bytes = plots.render_figure(fig, plots.figure_format(args.plot, "--plot"))
        if args.html:
            best = st.best()
            outputs["html"] = str(export_trajectory_html(mech, st.q, st.tau[best], w, args.html))
        if csv_text is not None:
            outputs["csv"] = str(write_atomic(args.out_csv, csv_text))
        if plot_bytes is not None:
            outputs["plot"] = str(write_atomic(args.plot, plot_bytes))
    out = st.to_dict()
    out["outputs"] = outputs
    if args.json:
        emit_json(out)
    else:
        print(f"{st.name}: {path.describe()}")
        print(f"wrench {_fmt_wrench(st)}")
        print(_method_table(st, 1.0, st.unit))
        if st.dynamic or st.loop_forces:
            print(loads_text(st))
        for kind, f in outputs.items():
            print(f"wrote {kind}: {f}")
    sys.stdout.flush()
    _raise_if_infeasible(st)
    return 0


def cmd_reproduce(args) -> int:
    from ..progress import make_progress
    from ..spec.bundled import bundled_dir
    from ..studies import CASES, reproduce

    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    if not cases:
        raise InputError(f"--cases: give at least one of {', '.join(CASES)}")
    for c in cases:
        if c not in CASES:
            from ..errors import NameNotFound

            raise NameNotFound("case", c, CASES, "--cases")
    seen = set()
    for c in cases:
        if c in seen:
            raise InputError(f"--cases: '{c}' is given twice")
        seen.add(c)
    outdir = _check_outdir(args.outdir)
    inputs = [bundled_dir() / f"{c}.{ext}" for c in cases for ext in ("yaml", "urdf")]
    _guard_figures(inputs, outdir, cases)
    t0 = time.perf_counter()
    with make_progress(args.json) as bar:
        results = reproduce(cases, bar)
        rendered, notes = [], []
        for r in results:
            figs, nts = render_figures(
                r.study, r.key, r.name, r.scale, r.unit, r.paper, r.rates, r.paper_rates
            )
            rendered.append(figs)
            notes += nts
            bar("figures", len(rendered), len(results))
    figures = [_write_rendered(outdir, figs) for figs in rendered]
    seconds = time.perf_counter() - t0
    if args.json:
        out = results.to_json()
        for case, written in zip(out["cases"], figures):
            case["figures"] = written
        out["notes"] = notes
        emit_json(out)
        return 0
    for r, written in zip(results, figures):
        st = r.study
        ref = _label(r.rate_reference)
        head = f"Table {r.table}: " if r.table else ""
        print(f"{head}{r.name}, {st.info.get('description', '')}")
        print(
            f"wrench {_fmt_wrench(st)}; rates in % of {ref}; {r.study.samples} samples, "
            f"{r.seconds:.2f} s"
        )
        print(_method_table(st, r.scale, r.unit, r.paper, r.rates, r.paper_rates))
        print("figures: " + ", ".join(written.values()))
        print()
    for n in notes:
        print(n)
    print(
        "min-max is the paper's proposed method: for r = 1 its exact optimum is the paper's "
        "null-space vertex search"
    )
    print(f"total {seconds:.1f} s")
    return 0


def cmd_report(args) -> int:
    from ..progress import make_progress

    methods = _methods(args.methods)
    mech = load_mechanism(args)
    outdir = _check_outdir(args.outdir)
    name = Path(str(args.mech)).stem
    _guard_figures(mechanism_inputs(mech) + [args.csv], outdir, [name])
    w = parse_vector(args.wrench, "--wrench", len(mech.task), mech.wrench_components)
    gravity = parse_gravity(mech, args.gravity)
    path, info = build_path(mech, args)
    with make_progress(args.json) as bar:
        st = _run(mech, path, info, w, methods, bar, gravity=gravity)
    # SI (N·m or N, as the actuators are): N·mm only beside the paper's values (reproduce)
    scale, unit = 1.0, st.unit
    ref = st.best()
    rates = st.rates(ref)
    written: dict[str, str] = {}
    notes: list[str] = []
    if not _infeasible(st):
        figs, notes = render_figures(st, name, st.name, scale, unit, rates=rates)
        figs.update(render_duty(st, name, st.name))
        written = _write_rendered(outdir, figs)
    from ..design.sizing import sizing_from_efforts

    sizing = sizing_from_efforts(st.tau, st.actuated, st.max_abs.get("minmax"), skipped=st.skipped)
    out = st.to_dict()
    out.update(
        sizing=sizing.to_dict(),
        rates=rates,
        rate_reference=ref,
        figures=written,
        notes=notes,
        units={"max_abs": st.unit, "tables": unit, "rates": "%"},
    )
    if args.json:
        emit_json(out)
    else:
        print(f"{st.name}: {path.describe()}")
        print(f"wrench {_fmt_wrench(st)}; rates in % of {_label(ref)}")
        print(_method_table(st, scale, unit, rates=rates))
        if st.dynamic or st.loop_forces:
            print(loads_text(st))
        print()
        print(sizing_table(sizing, unit, "path"))
        if written:
            print("figures: " + ", ".join(written.values()))
        for n in notes:
            print(n)
    sys.stdout.flush()
    _raise_if_infeasible(st)
    return 0
