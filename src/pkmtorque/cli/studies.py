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
import sys
import time
from pathlib import Path
from typing import Any

from ..errors import InfeasibleError, InputError, MissingDependency
from ..fileio import OutputFiles
from .common import (
    MAX_SAMPLES,
    add_margin_arg,
    add_mechanism_args,
    check_memory,
    count,
    emit_json,
    fmt_number,
    fmt_values,
    format_table,
    load_mechanism,
    mechanism_inputs,
    methods_help,
    parse_gravity,
    parse_vector,
    report_stream,
    sizing_table,
)
from .figures import (
    DEFAULT_OUTDIR,
    FIGURES,
    check_outdir,
    figure_paths,
    guard_figures,
    render_figures,
    write_all_rendered,
    write_figures,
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
]

#: what ``-`` as an output file means
STDOUT = "-"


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
        help="write the profiles: sample, pose coordinates, tau_<method>_<actuator> "
        "('-': standard output, the report then goes to stderr)",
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
        type=count(1, MAX_SAMPLES),
        default=None,
        help=f"samples of a circle (default 360) or polyline (default 200), at most {MAX_SAMPLES}",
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
    add_margin_arg(p, "the path's min-max peak")


# ---------------------------------------------------------------------------------- helpers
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
    return make_path(
        mech,
        circle=circle,
        waypoints=waypoints,
        csv=csv,
        samples=args.samples,
        hold=hold,
        period=period,
    )


def _held_note(path_info: dict, args) -> str:
    """Which coordinates the path holds at the seed's values (not set by --hold): said, not
    done silently."""
    given = {h.split("=", 1)[0].strip() for item in (args.hold or []) for h in item.split(",")}
    moves_all = path_info.get("kind") == "csv" or (
        path_info.get("kind") == "waypoints"
        and args.waypoints is not None
        and all(len(r.split(",")) > 2 for r in args.waypoints.split(";"))
    )
    if moves_all:
        return ""
    held = {t: v for t, v in (path_info.get("hold") or {}).items() if t not in given}
    if not held:
        return ""
    names = ", ".join(held)
    return (
        f"{names} held at the seed configuration's "
        f"value{'s' if len(held) > 1 else ''} ({fmt_values(list(held), list(held.values()))}); "
        "choose with --hold NAME=VALUE"
    )


def _run(mech, path, info, wrench, methods, progress, label="", gravity=None, margin=None):
    from ..studies import run_path

    check_memory(mech, len(path), len(methods))
    kw = {"info": info, "label": label, "gravity": gravity, "margin": margin}
    return run_path(mech, path, wrench, methods, progress, **kw)


def _methods(text: str) -> tuple[str, ...]:
    from ..studies import check_methods

    return check_methods(text)


def _raise_if_infeasible(st) -> None:
    """minmax enforces the bounds exactly: if it fails, no distribution meets them."""
    if _infeasible(st):
        k, viol = st.infeasible_at["minmax"]
        raise InfeasibleError(
            f"{st.name}: no torques within the limits hold this wrench all along the path: "
            f"at sample {k} the smallest violation is {viol:.6g} {st.unit}; no file written",
            viol,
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
    return ", ".join(
        f"{c} = {fmt_number(v)} {units[c[0]]}" for c, v in zip(st.wrench_components, w)
    )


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


# ---------------------------------------------------------------------------------- commands
def _claim_trajectory_outputs(out: OutputFiles, args) -> None:
    """Every output of ``trajectory``, checked before the work."""
    if args.json and STDOUT in (args.out_csv, args.plot, args.html):
        raise InputError(
            "standard output carries the JSON (--json): give a file name", key=_stdout_option(args)
        )
    for option, path in (("--out-csv", args.out_csv), ("--plot", args.plot), ("--html", args.html)):
        if path == STDOUT and option != "--out-csv":
            raise InputError(f"'{STDOUT}' (standard output) is for --out-csv only", key=option)
        out.claim(path, option)
    if args.plot:
        from ..plots import figure_format

        figure_format(args.plot, "--plot")


def _stdout_option(args) -> str:
    for option, path in (("--out-csv", args.out_csv), ("--plot", args.plot), ("--html", args.html)):
        if path == STDOUT:
            return option
    return "--out-csv"


def cmd_trajectory(args) -> int:
    methods = _methods(args.methods)
    mech = load_mechanism(args)
    bar = args.progress_bar
    with OutputFiles(inputs=mechanism_inputs(mech) + [args.csv]) as out:
        _claim_trajectory_outputs(out, args)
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
        st = _run(mech, path, info, w, methods, bar, gravity=gravity, margin=args.margin)
        outputs: dict[str, str] = {}
        if not _infeasible(st):
            # everything staged in temporary files first; then every rename, or none
            if args.out_csv:
                out.stage(args.out_csv, profiles_csv(st))
            if args.plot:
                from .. import plots

                bar("figure", 0, 1)
                fig = plots.figure_profiles(
                    st,
                    methods=list(st.defined),
                    title=f"{st.name}: actuator efforts along the path",
                )
                out.stage(args.plot, plots.render_figure(fig, plots.figure_format(args.plot)))
                bar("figure", 1, 1)
            if args.html:
                best = st.best()
                bar("3D page", 0, 1)
                export_trajectory_html(mech, st.q, st.tau[best], w, out.staging_path(args.html))
                bar("3D page", 1, 1)
            bar.stop()
            written = out.commit()
            names = {"--out-csv": "csv", "--plot": "plot", "--html": "html"}
            outputs = {names[k]: v for k, v in written.items()}
    report = st.to_dict()
    report["outputs"] = outputs
    if args.json:
        emit_json(report)
    else:
        stream = report_stream(out)
        print(f"{st.name}: {path.describe()}", file=stream)
        note = _held_note(info, args)
        if note:
            print(note, file=stream)
        print(f"wrench {_fmt_wrench(st)}", file=stream)
        print(_method_table(st, 1.0, st.unit), file=stream)
        if st.dynamic or st.loop_forces:
            print(loads_text(st), file=stream)
        for kind, f in outputs.items():
            if f != STDOUT:
                print(f"wrote {kind}: {f}", file=stream)
    sys.stdout.flush()
    _raise_if_infeasible(st)
    return 0


def cmd_reproduce(args) -> int:
    from ..spec.bundled import bundled_dir
    from ..studies import CASES, reproduce

    cases = [c.strip() for c in args.cases.split(",") if c.strip()]
    if not cases:
        raise InputError(f"give at least one of {', '.join(CASES)}", key="--cases")
    for c in cases:
        if c not in CASES:
            from ..errors import NameNotFound

            raise NameNotFound("case", c, CASES, "--cases")
    seen = set()
    for c in cases:
        if c in seen:
            raise InputError(f"'{c}' is given twice", key="--cases")
        seen.add(c)
    outdir = check_outdir(args.outdir)
    inputs = [bundled_dir() / f"{c}.{ext}" for c in cases for ext in ("yaml", "urdf")]
    guard_figures(inputs, outdir, cases)
    t0 = time.perf_counter()
    bar = args.progress_bar
    results = reproduce(cases, bar)
    rendered, notes = [], []
    for r in results:
        figs, nts = render_figures(
            r.study, r.key, r.name, r.scale, r.unit, r.paper, r.rates, r.paper_rates
        )
        rendered.append(figs)
        notes += nts
        bar("figures", len(rendered), len(results))
    bar.stop()
    figures = write_all_rendered(outdir, rendered, inputs)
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
    methods = _methods(args.methods)
    mech = load_mechanism(args)
    outdir = check_outdir(args.outdir)
    name = Path(str(args.mech)).stem
    inputs = mechanism_inputs(mech) + [args.csv]
    guard_figures(inputs, outdir, [name])
    w = parse_vector(args.wrench, "--wrench", len(mech.task), mech.wrench_components)
    gravity = parse_gravity(mech, args.gravity)
    path, info = build_path(mech, args)
    bar = args.progress_bar
    st = _run(mech, path, info, w, methods, bar, gravity=gravity, margin=args.margin)
    # SI (N·m or N, as the actuators are): N·mm only beside the paper's values (reproduce)
    scale, unit = 1.0, st.unit
    ref = st.best()
    rates = st.rates(ref)
    written: dict[str, str] = {}
    notes: list[str] = []
    if not _infeasible(st):
        bar("figures", 0, 1)
        figs, notes = render_figures(st, name, st.name, scale, unit, rates=rates)
        figs.update(render_duty(st, name, st.name))
        bar("figures", 1, 1)
        bar.stop()
        written = write_all_rendered(outdir, [figs], inputs)[0]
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
        note = _held_note(info, args)
        if note:
            print(note)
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
