"""``show``: draw a mechanism in 3D, as a static HTML page or in the live meshcat viewer."""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings

import numpy as np

from ..errors import InputError, PkmError
from ..fileio import OutputFiles
from .common import (
    add_mechanism_args,
    fmt_number,
    load_mechanism,
    mechanism_inputs,
    parse_pose,
    parse_vector,
    restate,
)

__all__ = ["register", "cmd_show"]

_WHAT_TO_DO = (
    "show: nothing to do: give --html FILE (a page that opens offline) or --open "
    "(the live viewer on localhost)"
)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "show",
        help="draw the mechanism in 3D (HTML page or live viewer)",
        description="Draw the mechanism at a pose (default: the assembled seed) "
        "in meshcat: the URDF's visuals or a skeleton, the loop "
        "closures, the end-effector frame; with --wrench, the "
        "actuators coloured by their share of the peak torque and "
        "the force as an arrow.",
    )
    add_mechanism_args(p)
    p.add_argument(
        "--pose",
        metavar="V1,V2,...",
        help="task pose, in the task order [m, rad] (default: the seed's)",
    )
    p.add_argument(
        "--wrench",
        metavar="W1,W2,...",
        help="end-effector wrench in the task's components (e.g. fx,fy,mz for "
        "x,y,rz) [N, N·m]: distributes the torques and draws the force; "
        "write --wrench=-1,0,0 when it starts with a minus",
    )
    p.add_argument(
        "--method",
        default="minmax",
        help="torque distribution method for --wrench (default minmax)",
    )
    p.add_argument(
        "--html", metavar="FILE", help="write a self-contained page (opens offline in a browser)"
    )
    p.add_argument(
        "--open",
        action="store_true",
        help="start the live viewer on localhost, print its URL, wait for Ctrl-C",
    )
    p.add_argument(
        "--package-dir",
        metavar="DIR",
        action="append",
        default=[],
        help="folder for package://NAME/... meshes (repeatable)",
    )
    p.add_argument(
        "--plane-normal",
        metavar="NX,NY,NZ",
        help="view along this normal (default: the plane of a planar mechanism, "
        "else a three-quarter view)",
    )
    # for tests: start the live server, print the URL and stop at once
    p.add_argument("--no-wait", action="store_true", help=argparse.SUPPRESS)
    p.set_defaults(func=cmd_show)


def _torques(mech, q, w, method):
    from ..errors import InfeasibleError

    try:
        from ..distribution import distribute
    except ImportError:
        raise PkmError(
            "the torque distribution is not available in this installation (pkmtorque.distribution)"
        ) from None
    j = mech.actuation_matrix(q)
    lo, hi = mech.bounds()
    bounded = bool(np.any(np.isfinite(lo)) or np.any(np.isfinite(hi)))
    d = distribute(
        j,
        w,
        method,
        lower=lo if bounded else None,
        upper=hi if bounded else None,
        actuated=list(mech.actuated),
    )
    if not getattr(d, "feasible", True) and getattr(d, "bounds_enforced", None) is False:
        print(
            f"warning: the {d.method} torques exceed the limits by {d.violation:.6g} "
            f"({d.method} does not enforce limits)",
            file=sys.stderr,
        )
    elif not getattr(d, "feasible", True):
        print(
            f"warning: no torques within the limits hold this wrench (smallest violation "
            f"{getattr(d, 'violation', float('nan')):.6g}); showing the closest",
            file=sys.stderr,
        )
    if d.tau is None or not np.all(np.isfinite(d.tau)):
        raise InfeasibleError(
            f"{mech.name}: the distribution found no torques for this wrench", float("nan")
        )
    return np.asarray(d.tau, dtype=float), d


def cmd_show(args) -> int:
    if args.html is None and not args.open:
        raise InputError(_WHAT_TO_DO)

    mech = load_mechanism(args, need_ee=bool(args.pose or args.wrench))
    with OutputFiles(inputs=mechanism_inputs(mech)) as out:
        if args.html == "-":
            raise InputError("a page cannot go to standard output: give a file name", key="--html")
        out.claim(args.html, "--html")
        return _show(args, mech, out)


def _show(args, mech, out: OutputFiles) -> int:
    from .. import viz

    pose = parse_pose(mech, args.pose)
    w = None
    if args.wrench is not None:
        w = parse_vector(args.wrench, "--wrench", len(mech.task), mech.wrench_components)
    normal = None
    if args.plane_normal is not None:
        normal = parse_vector(args.plane_normal, "--plane-normal", 3, ("nx", "ny", "nz"))
        if not np.any(normal):
            raise InputError("the normal is zero", key="--plane-normal")
    for d in args.package_dir:
        if not os.path.isdir(d):
            raise InputError(f"'{d}' is not a folder", key="package_dirs")
    if w is not None:
        from ..studies import check_methods

        check_methods([args.method])
    q = mech.q0 if pose is None else mech.ik(pose)
    tau = None
    if w is not None:
        from ..errors import SingularityError
        from .core import square_error

        try:
            tau, dist = _torques(mech, q, w, args.method)
        except SingularityError as exc:
            if exc.kind == "square":
                raise square_error(exc, args.method) from None
            raise
        print(
            f"{getattr(dist, 'method', args.method)}: "
            + ", ".join(f"{a} = {fmt_number(t)}" for a, t in zip(mech.actuated, tau, strict=True))
            + f" (max |tau| = {fmt_number(np.abs(tau).max())})"
        )
    kw = {"package_dirs": args.package_dir, "plane_normal": normal}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", viz.VizWarning)
        if args.html:
            viz.export_html(mech, q, out.staging_path(args.html), tau=tau, wrench=w, **kw)
            out.commit()
            print(f"wrote {args.html}")
        viewer = None
        if args.open:
            viewer = viz.serve(mech, q, tau=tau, wrench=w, **kw)
    for wm in caught:
        if issubclass(wm.category, viz.VizWarning):
            w_ = wm.message
            if isinstance(w_.error, PkmError):  # the library's key named as the option
                text = f"{restate(w_.error, args)} -- {w_.consequence}"
            else:
                text = str(w_)
            print(f"warning: {text}", file=sys.stderr)
    if viewer is None:
        return 0
    url = viewer.url
    try:
        print(f"meshcat viewer: {url}")
        if args.no_wait:
            return 0
        _open_browser(url)
        print("press Ctrl-C to stop the viewer", file=sys.stderr)
        sys.stdout.flush()
        while True:
            time.sleep(1.0)
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
        return 0
    finally:
        viewer.stop()


def _open_browser(url: str) -> None:
    """Open the URL where there is a display; otherwise say how to reach it."""
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        print(
            f"no display here: open {url} in a browser on this machine (or forward its port)",
            file=sys.stderr,
        )
        return
    import webbrowser

    try:
        if not webbrowser.open(url, new=2):
            print(f"no browser found: open {url} yourself", file=sys.stderr)
    except webbrowser.Error as exc:
        print(f"cannot open a browser ({exc}): open {url} yourself", file=sys.stderr)
