"""Design commands: ``capability``, ``workspace``, ``layouts``.

* ``capability MECH [--pose P] [--limits L] [--wrench W] [--along D] [--plot F] [--json]``:
  the available wrench set at a pose (facets, vertices, force and moment radii, margins);
* ``workspace MECH --grid x=A:B:N,y=C:D:M [--hold rz=0] --wrench W [--method M]
  [--limits L] [--json] [--out-csv F] [--plot F]``: a workspace map;
* ``layouts MECH --candidates J1,J2,... --count K (--circle ... | --waypoints ... | --csv ...
  | --grid ...) --wrench W [--methods M1,M2] [--json] [--plot F]``: every K-subset of the
  candidates, ranked by its min-max peak, with the actuator sizing of each.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from ..errors import InfeasibleError, InputError
from ..fileio import OutputFiles
from .common import (
    add_mechanism_args,
    emit_json,
    format_table,
    load_mechanism,
    mechanism_inputs,
    methods_help,
    parse_pose,
    parse_vector,
    sizing_table,
)
from .core import parse_limits
from .studies import build_path, path_args

__all__ = ["register", "workspace_csv"]


def _figure_arg(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument(
        "--plot", metavar="FIG", help=f"write {what} (.png, .pdf or .svg, by the suffix)"
    )


def _limits_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--limits",
        metavar="L",
        help="actuator bounds: one symmetric bound, n of them, or lo1:hi1,lo2:hi2,... "
        "[N·m or N] (overrides the file's limits)",
    )


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "capability",
        help="the wrenches the actuators can hold at a pose (force capability)",
        description="The available wrench set {j tau : lower <= tau <= upper} at a pose: its "
        "facets, vertices (m <= 3), the force and moment radii about the load, and the "
        "margin along directions. Bounds from the file's limits, or --limits.",
    )
    add_mechanism_args(p)
    p.add_argument("--pose", metavar="V1,V2,...", help="task pose (default: the seed's)")
    _limits_arg(p)
    p.add_argument(
        "--wrench",
        metavar="W1,W2,...",
        help="the load already carried (e.g. gravity) in the task's wrench components "
        "[N, N·m]; margins and radii are measured from it (default zero)",
    )
    p.add_argument(
        "--along",
        action="append",
        metavar="D1,D2,...",
        help="a direction in wrench space: print how far the load can grow along it; repeatable",
    )
    _figure_arg(p, "the set (polygon, or 3-D polytope and its section through the load)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_capability)

    p = sub.add_parser(
        "workspace",
        help="workspace map: reachability, singularities, peak effort, force radius",
        description="Sweep task coordinates over a grid; at every point: reachable in the "
        "seed's working and assembly mode (continuation from its neighbours), singular, "
        "sigma_min, the peak effort holding the wrench (max_abs) and the force radius.",
    )
    add_mechanism_args(p)
    p.add_argument(
        "--grid",
        required=True,
        metavar="x=A:B:N,y=C:D:M",
        help="the swept task coordinates: start, stop [m or rad] and count of each",
    )
    p.add_argument(
        "--hold",
        action="append",
        metavar="NAME=VALUE",
        help="value of a task coordinate the grid does not sweep (default: the seed "
        "configuration's); repeatable",
    )
    p.add_argument(
        "--wrench",
        required=True,
        metavar="W1,W2,...",
        help="the load on the end-effector in the task's wrench components [N, N·m]",
    )
    p.add_argument(
        "--method",
        default="minmax",
        metavar="NAME",
        help=f"distribution method of max_abs (default minmax; {methods_help()})",
    )
    _limits_arg(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--out-csv",
        metavar="OUT",
        help="write one row per grid point: pose, reachable, singular, sigma_min, max_abs, "
        "force_radius, feasible, tau_<actuator>",
    )
    _figure_arg(p, "heat maps (2-D grid) or profiles (1-D grid)")
    p.set_defaults(func=cmd_workspace)

    p = sub.add_parser(
        "layouts",
        help="which joints to drive: every K-subset of candidates, ranked and sized",
        description="Every choice of --count of the --candidates joints as actuators, ranked "
        "by its min-max peak over a path or a grid region (the smallest uniform rating "
        "holding the load everywhere); layouts singular anywhere are flagged; each with "
        "its actuator sizing (peak and RMS effort per method).",
    )
    add_mechanism_args(p)
    p.add_argument(
        "--candidates", required=True, metavar="J1,J2,...", help="joints that could be driven"
    )
    p.add_argument("--count", required=True, type=int, metavar="K", help="motors per layout")
    p.add_argument(
        "--grid",
        metavar="x=A:B:N,y=C:D:M",
        help="a region instead of a path: its reachable points (see workspace)",
    )
    path_args(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    _figure_arg(p, "a bar chart of the layouts' min-max peaks")
    p.set_defaults(func=cmd_layouts)


# ---------------------------------------------------------------------------------- helpers
def _outputs(inputs: list, **paths: str | None) -> OutputFiles:
    """Every output of the command claimed before the work (option -> path; ``out_csv`` for
    ``--out-csv``): refused at once if it is an input, a special file, in no folder..."""
    out = OutputFiles(inputs=inputs)
    for name, path in paths.items():
        option = "--" + name.replace("_", "-")
        if path == "-":
            raise InputError("give a file name (standard output carries the report)", key=option)
        out.claim(path, option)
        if option == "--plot" and path is not None:
            from ..plots import figure_format

            figure_format(path, "--plot")
    return out


def _write(out: OutputFiles, data: dict[str, tuple[str, bytes | str]]) -> dict[str, str]:
    """Stage every output, then rename them all (or none): kind -> path written."""
    try:
        for path, payload in data.values():
            out.stage(path, payload)
        out.commit()
    finally:
        out.discard()
    return {kind: str(path) for kind, (path, _) in data.items()}


def _render(fig, path: str) -> bytes:
    from ..plots import figure_format, render_figure

    return render_figure(fig, figure_format(path, "--plot"))


def _bounds(args, mech) -> tuple[np.ndarray, np.ndarray]:
    if args.limits is not None:
        return parse_limits(args.limits, mech.n_actuated, mech.actuated)
    return mech.bounds()


def _fmt(values, names) -> str:
    from ..plots_design import component_unit

    return ", ".join(f"{c} = {v:.6g} {component_unit(c)}" for c, v in zip(names, values))


# ---------------------------------------------------------------------------------- capability
def cmd_capability(args) -> int:
    from ..design import capability

    mech = load_mechanism(args)
    files = _outputs(mechanism_inputs(mech), plot=args.plot)
    pose = parse_pose(mech, args.pose)
    comps = mech.wrench_components
    m = len(comps)
    w = None if args.wrench is None else parse_vector(args.wrench, "--wrench", m, comps)
    dirs = [parse_vector(d, "--along", m, comps) for d in args.along or []]
    for d, text in zip(dirs, args.along or []):
        if not np.any(d):
            raise InputError(f"'{text}' is no direction (all zero)", key="--along")
    lo, hi = _bounds(args, mech)
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        free = [
            a for a, x, y in zip(mech.actuated, lo, hi) if not (np.isfinite(x) and np.isfinite(y))
        ]
        raise InputError(
            f"--limits: the capability needs a finite bound for every actuator; "
            f"{', '.join(free)} {'has' if len(free) == 1 else 'have'} none (give --limits, "
            "or limits: in the mechanism file)"
        )
    if args.plot and m not in (2, 3):
        raise InputError(f"--plot: the figure draws 2 or 3 wrench components, not {m}")
    q = mech.q0 if pose is None else mech.ik(pose)
    pose = mech.pose(q)
    j = mech.actuation_matrix(q)
    cap = capability(j, lo, hi, w, components=comps)
    holds = bool(cap.holds_offset)
    hh, b = cap.facets
    r_f, d_f = cap.radius([k for k, c in enumerate(comps) if c.startswith("f")])
    r_m, d_m = cap.radius([k for k, c in enumerate(comps) if c.startswith("m")])
    along = [float(cap.max_along(d)) for d in dirs]
    out = {
        "name": mech.name,
        "pose": dict(zip(mech.task, pose)),
        "actuated": list(mech.actuated),
        "components": list(comps),
        "limits": {a: [float(x), float(y)] for a, x, y in zip(mech.actuated, lo, hi)},
        "wrench": None if w is None else dict(zip(comps, w)),
        "holds_wrench": holds,
        "j": j,
        "facets": {"normals": hh, "offsets": b},
        "vertices": cap.vertices if m <= 3 else None,
        "volume": cap.volume,
        "force_radius": r_f,
        "force_direction": d_f,
        "moment_radius": r_m,
        "moment_direction": d_m,
        "along": [{"direction": d, "max": s} for d, s in zip(dirs, along)],
    }
    if args.plot and holds:
        from ..plots_design import figure_capability

        data = _render(figure_capability(cap, title=f"{mech.name}: force capability"), args.plot)
        out["plot"] = _write(files, {"plot": (args.plot, data)})["plot"]
    if args.json:
        emit_json(out)
    else:
        print(f"{mech.name} at pose {_fmt(pose, mech.task)}")
        lim = ", ".join(f"{a} [{x:g}, {y:g}]" for a, x, y in zip(mech.actuated, lo, hi))
        print(f"actuator bounds: {lim}")
        load = "zero" if w is None else _fmt(w, comps)
        print(f"load carried: {load} ({'held' if holds else 'NOT held within the bounds'})")
        print(
            f"available wrench set: {len(b)} facets"
            + (f", {len(cap.vertices)} vertices" if m <= 3 else "")
        )
        rows = []
        if any(c.startswith("f") for c in comps):
            rows.append(["force radius [N]", r_f, d_f])
        if any(c.startswith("m") for c in comps):
            rows.append(["moment radius [N·m]", r_m, d_m])
        rows = [[name, v, "(" + ", ".join(f"{x:.4g}" for x in d) + ")"] for name, v, d in rows]
        rows += [[f"along {','.join(f'{v:g}' for v in d)}", s, "-"] for d, s in zip(dirs, along)]
        # undefined where the load is not held: a dash, not nan
        rows = [
            [r[0], "-" if not np.isfinite(r[1]) else r[1], r[2] if np.isfinite(r[1]) else "-"]
            for r in rows
        ]
        if rows:
            print(
                format_table(
                    rows,
                    ["margin about the load", "value", f"weakest direction ({', '.join(comps)})"],
                    "{:.6g}",
                )
            )
        if "plot" in out:
            print(f"wrote plot: {out['plot']}")
    sys.stdout.flush()
    if not holds:
        raise InfeasibleError(
            f"{mech.name}: the actuator bounds cannot hold the load --wrench {args.wrench}",
            float("nan"),
        )
    return 0


# ---------------------------------------------------------------------------------- workspace
def workspace_csv(ws) -> str:
    """One row per grid point: index, pose, reachable, singular, sigma_min, max_abs,
    force_radius, feasible, tau_<actuator> (SI; empty cells where undefined)."""

    def cell(v) -> str:
        return repr(float(v)) if np.isfinite(v) else ""

    header = [
        "point",
        *ws.task,
        "reachable",
        "singular",
        "sigma_min",
        "max_abs",
        "force_radius",
        "feasible",
    ] + [f"tau_{a}" for a in ws.actuated]
    lines = [",".join(header)]
    for k in range(len(ws)):
        row = [str(k)] + [repr(float(v)) for v in ws.poses[k]]
        row += [str(int(ws.reachable[k])), str(int(ws.singular[k]))]
        row += [cell(ws.sigma_min[k]), cell(ws.max_abs[k]), cell(ws.force_radius[k])]
        row += [str(int(ws.feasible[k]))] + [cell(v) for v in ws.tau[k]]
        lines.append(",".join(row))
    return "\n".join(lines) + "\n"


def cmd_workspace(args) -> int:
    from ..design import workspace

    mech = load_mechanism(args)
    inputs = mechanism_inputs(mech)
    files = _outputs(inputs, out_csv=args.out_csv, plot=args.plot)
    w = parse_vector(args.wrench, "--wrench", len(mech.task), mech.wrench_components)
    lo, hi = _bounds(args, mech)
    t0 = time.perf_counter()
    ws = workspace(
        mech, args.grid, hold=args.hold, wrench=w, method=args.method, lower=lo, upper=hi
    )
    seconds = time.perf_counter() - t0
    if args.plot and len(ws.grid.names) > 2:
        raise InputError(f"--plot: the figure draws 1-D or 2-D grids, not {len(ws.grid.names)}-D")
    csv = workspace_csv(ws) if args.out_csv else None
    png = None
    if args.plot:
        from ..plots_design import figure_workspace

        png = _render(figure_workspace(ws), args.plot)
    staged = {}
    if csv is not None:
        staged["csv"] = (args.out_csv, csv)
    if png is not None:
        staged["plot"] = (args.plot, png)
    outputs = _write(files, staged)
    if args.json:
        emit_json(ws.to_dict())
        return 0
    s = ws.summary()
    print(f"{mech.name}: {ws.grid.describe()}")
    print(f"wrench {_fmt(w, mech.wrench_components)}; method {ws.method}")
    print(
        f"reachable {s['reachable']} of {s['points']} points in the seed's working mode "
        f"({ws.route} continuation, {seconds:.2f} s); singular {s['singular']}"
        + (f"; bounds cannot hold the load at {s['infeasible']}" if s["infeasible"] else "")
    )
    rows = []
    for what, label in (
        ("max_abs", f"peak |tau| where held [{ws.unit}]"),
        ("force_radius", "force radius [N]"),
        ("sigma_min", "sigma_min of j"),
    ):
        lo_s, hi_s = s[f"{what}_min"], s[f"{what}_max"]
        if lo_s is None:
            continue
        rows.append(
            [
                label,
                lo_s["value"],
                _fmt(lo_s["pose"], ws.task),
                hi_s["value"],
                _fmt(hi_s["pose"], ws.task),
            ]
        )
    if rows:
        print(format_table(rows, ["over the reachable points", "min", "at", "max", "at"], "{:.4g}"))
    if not np.isfinite(ws.force_radius).any() and s["reachable"]:
        print("force radius: needs finite bounds for every actuator (--limits)")
    for kind, f in outputs.items():
        print(f"wrote {kind}: {f}")
    return 0


# ---------------------------------------------------------------------------------- layouts
def cmd_layouts(args) -> int:
    from ..design.layouts import layouts

    mech = load_mechanism(args)
    inputs = mechanism_inputs(mech) + [args.csv]
    files = _outputs(inputs, plot=args.plot)
    given = [f"--{k}" for k in ("circle", "waypoints", "csv", "grid") if getattr(args, k)]
    if len(given) != 1:
        got = f"got {' and '.join(given)}" if given else "got none"
        raise InputError(
            "layouts: give exactly one of --circle CX,CY,R, --waypoints 'x,y,..;x,y,..', "
            f"--csv FILE or --grid x=A:B:N,y=C:D:M ({got})"
        )
    if args.grid and args.samples is not None:
        raise InputError("--samples: a grid has its own counts (--grid x=A:B:N,...)")
    w = parse_vector(args.wrench, "--wrench", len(mech.task), mech.wrench_components)
    kw: dict = {}
    if args.grid:
        kw = {"grid": args.grid, "hold": args.hold}
        region = None
    else:
        path, info = build_path(mech, args)
        kw = {"poses": path.poses}
        region = path.describe()
    st = layouts(mech, args.candidates, args.count, wrench=w, methods=args.methods, **kw)
    if region is not None:
        st.region["description"] = region
    png = None
    if args.plot:
        from ..plots_design import figure_layouts

        png = _render(figure_layouts(st), args.plot)
    written = _write(files, {"plot": (args.plot, png)})["plot"] if png is not None else None
    if args.json:
        out = st.to_dict()
        out["plot"] = written
        emit_json(out)
        return 0
    print(
        f"{st.name}: layouts of {st.count} of {', '.join(st.candidates)} over "
        f"{st.region.get('description', '')}"
        + (f" ({st.samples} reachable points)" if st.region["kind"] == "grid" else "")
    )
    print(f"wrench {_fmt(w, mech.wrench_components)}")
    methods = list(st.methods)
    header = ["rank", "actuated", f"min-max peak [{st.unit}]", "sigma_min"] + [
        f"{m} [{st.unit}]" for m in methods
    ]
    rows = []
    for k, lay in enumerate(st.layouts, 1):
        if lay.singular:
            rows.append(
                [k, ", ".join(lay.actuated), "singular", f"{lay.sigma_min:.3g}"]
                + ["-"] * len(methods)
            )
            continue
        per = [
            f"{lay.sizing.max_abs[m]:.4g}" if m in lay.sizing.max_abs else "undefined"
            for m in methods
        ]
        rows.append(
            [k, ", ".join(lay.actuated), f"{lay.max_abs:.4g}", f"{lay.sigma_min:.3g}", *per]
        )
    print(format_table(rows, header, align="rl" + "r" * (len(header) - 2)))
    best = st.layouts[0] if st.layouts else None
    if best is not None and not best.singular:
        print()
        print(f"best layout: {', '.join(best.actuated)}")
        print(sizing_table(best.sizing, st.unit, st.region.get("kind", "path")))
    if written:
        print(f"wrote plot: {written}")
    return 0
