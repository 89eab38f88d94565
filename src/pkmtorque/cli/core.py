"""Commands on one configuration: ``info``, ``jacobian``, ``check``, ``distribute``."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..errors import InfeasibleError, InputError
from .common import (
    add_mechanism_args,
    emit_json,
    format_table,
    load_mechanism,
    methods_help,
    parse_pose,
    parse_vector,
)

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "info",
        help="mobility, DOF, redundancy, loops and actuators",
        description="Describe a mechanism: mobility (dimension of the loop "
        "Jacobian's null space), idle motions, DOF, redundancy.",
    )
    add_mechanism_args(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_info)

    p = sub.add_parser(
        "jacobian",
        help="the actuation matrix j (w = j @ tau) at a pose",
        description="The actuation matrix j at a task pose (default: the "
        "assembled seed configuration).",
    )
    add_mechanism_args(p)
    p.add_argument("--pose", metavar="V1,V2,...", help="task pose, in the task order [m, rad]")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_jacobian)

    p = sub.add_parser(
        "check",
        help="compare j with screw theory at sampled poses",
        description="Compare the numerical j with the reciprocal-screw j (and, "
        "for the 2-RRR, the paper's Table I) at sampled poses.",
    )
    add_mechanism_args(p)
    p.add_argument("--samples", type=int, default=20, help="number of poses (default 20)")
    p.add_argument(
        "--reference",
        choices=("reciprocal", "choi2rrr"),
        default=None,
        help="reference j (default: reciprocal, plus choi2rrr for the 2-RRR)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed for the poses")
    p.add_argument(
        "--tol",
        type=float,
        default=1e-8,
        help="largest accepted relative error (exit 1 above it; default 1e-8)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser(
        "distribute",
        help="actuator torques for an end-effector wrench",
        description="Distribute actuator torques for a wrench at a pose "
        "(bounds from the file's limits, or --limits).",
    )
    add_mechanism_args(p)
    p.add_argument("--pose", metavar="V1,V2,...", help="task pose (default: the seed's)")
    p.add_argument(
        "--wrench",
        metavar="W1,W2,...",
        required=True,
        help="wrench on the end-effector in the task's components "
        "(e.g. fx,fy,mz for x,y,rz) [N, N·m]",
    )
    p.add_argument(
        "--method",
        default="minmax",
        metavar="NAME",
        help=f"distribution method (default minmax; {methods_help()})",
    )
    p.add_argument(
        "--limits",
        metavar="L",
        help="actuator bounds: one symmetric bound, n of them, or "
        "lo1:hi1,lo2:hi2,... [N·m or N] (overrides the file's limits)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_distribute)


def _configuration(mech, pose_text):
    pose = parse_pose(mech, pose_text)
    q = mech.q0 if pose is None else mech.ik(pose)
    return q, mech.pose(q)


def cmd_info(args) -> int:
    mech = load_mechanism(args, need_ee=False)
    info = mech.describe()
    if args.json:
        emit_json(info)
        return 0
    print(f"{mech.name}")
    rows = [
        ["file", info["file"] or "-"],
        ["configuration", f"nq = {mech.nq}, nv = {mech.nv}"],
        [
            "loops",
            ", ".join(
                f"{lp['name']} ({lp['type']}: {lp['frames'][0]} = {lp['frames'][1]})"
                for lp in info["loops"]
            )
            or "none",
        ],
        ["loop rank", f"{info['constraint_rank']} of {mech.nc} equations"],
        ["mobility", info["mobility"]],
        ["idle motions", "-" if info["idle"] is None else info["idle"]],
        ["dof", "-" if info["dof"] is None else info["dof"]],
        ["actuated", ", ".join(info["actuated"])],
        ["redundancy", "-" if info["redundancy"] is None else info["redundancy"]],
        ["end-effector", info["end_effector"] or "none (give --end-effector FRAME --task ...)"],
        ["task", ", ".join(info["task"]) or "-"],
    ]
    if info["limits"]:
        rows.append(
            ["limits", ", ".join(f"{a} [{lo:g}, {hi:g}]" for a, (lo, hi) in info["limits"].items())]
        )
    print(format_table(rows, align="ll"))
    return 0


def _jacobian_table(mech, j) -> str:
    rows = [[comp] + list(row) for comp, row in zip(mech.wrench_components, j)]
    return format_table(rows, ["w \\ tau"] + list(mech.actuated), "{:.6g}")


def cmd_jacobian(args) -> int:
    mech = load_mechanism(args)
    q, pose = _configuration(mech, args.pose)
    act = mech.actuation(q)
    if act.singular:
        from ..actuation import singularity_error

        raise singularity_error(act.singular, act.sigma_min, act.sigma_task, name=mech.name)
    if args.json:
        emit_json(
            {
                "name": mech.name,
                "pose": dict(zip(mech.task, pose)),
                "q": mech.q_mapping(q),
                "actuated": list(mech.actuated),
                "task": list(mech.task),
                "wrench": list(mech.wrench_components),
                "j": act.j,
                "dof": mech.dof,
                "redundancy": mech.redundancy,
                "sigma_min": act.sigma_min,
                "sigma_task": act.sigma_task,
            }
        )
        return 0
    print(f"{mech.name} at pose " + ", ".join(f"{t} = {v:.6g}" for t, v in zip(mech.task, pose)))
    print("w = j @ tau   (w at the end-effector origin, world axes; tau in the actuated order)")
    print(_jacobian_table(mech, act.j))
    print(f"sigma_min(j) = {act.sigma_min:.6g}   sigma_min(J_e G) = {act.sigma_task:.6g}")
    return 0


def cmd_check(args) -> int:
    from ..screw import check

    mech = load_mechanism(args)
    refs = [args.reference] if args.reference else ["reciprocal"]
    if (
        args.reference is None
        and set(mech.actuated) == {"A", "E", "B", "F"}
        and mech.task == ("x", "y", "rz")
    ):
        refs.append("choi2rrr")
    if args.samples < 1:
        raise InputError(f"--samples: expected at least 1, got {args.samples}")
    if args.seed < 0:
        raise InputError(f"--seed: expected a non-negative integer, got {args.seed}")
    if not (np.isfinite(args.tol) and args.tol > 0):
        raise InputError(f"--tol: expected a positive number, got {args.tol}")
    results = [check(mech, ref, samples=args.samples, seed=args.seed) for ref in refs]
    worst = max(r.max_rel_error for r in results)
    if args.json:
        emit_json(
            {
                "name": mech.name,
                "samples": args.samples,
                "results": [
                    {
                        "reference": r.reference,
                        "max_rel_error": r.max_rel_error,
                        "poses": len(r.errors),
                        "skipped": r.skipped,
                    }
                    for r in results
                ],
                "max_rel_error": worst,
                "ok": worst <= args.tol,
            }
        )
    else:
        print(f"{mech.name}: numerical j against screw theory")
        print(
            format_table(
                [[r.reference, len(r.errors), r.skipped, r.max_rel_error] for r in results],
                ["reference", "poses", "skipped", "worst rel. error"],
                "{:.3e}",
            )
        )
        print(
            f"worst relative error {worst:.3e} ({'ok' if worst <= args.tol else 'TOO LARGE'}, "
            f"tolerance {args.tol:g})"
        )
    return 0 if worst <= args.tol else 1


def parse_limits(text: str, n: int, names) -> tuple[np.ndarray, np.ndarray]:
    """``--limits``: ``B`` (all symmetric), ``b1,...,bn`` or ``lo1:hi1,...``."""
    parts = [s.strip() for s in text.split(",")]
    if not text.strip() or any(not part for part in parts):
        raise InputError(f"--limits: empty bound in '{text}' (give B, b1,...,bn or lo:hi,...)")
    lo, hi = np.empty(len(parts)), np.empty(len(parts))
    for k, part in enumerate(parts):
        try:
            if ":" in part:
                a, b = part.split(":", 1)
                lo[k], hi[k] = float(a), float(b)
            else:
                b = float(part)
                if not b > 0:
                    raise InputError(
                        f"--limits: a symmetric bound must be positive, got '{part}' "
                        "(for one-sided or asymmetric bounds write lo:hi)"
                    )
                lo[k], hi[k] = -b, b
        except ValueError:
            raise InputError(f"--limits: '{part}' is not a number or lo:hi pair") from None
    if len(parts) == 1:
        lo, hi = np.full(n, lo[0]), np.full(n, hi[0])
    elif len(parts) != n:
        raise InputError(
            f"--limits: expected 1 or {n} bounds ({', '.join(names)}), got {len(parts)}"
        )
    if np.any(np.isnan(lo)) or np.any(np.isnan(hi)):
        raise InputError("--limits: NaN bound")
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        k = int(bad[0])
        raise InputError(
            f"--limits: lower bound {lo[k]:g} exceeds upper bound {hi[k]:g} for '{names[k]}'"
        )
    return lo, hi


def cmd_distribute(args) -> int:
    from ..distribution import distribute
    from .studies import option_names

    mech = load_mechanism(args)
    q, pose = _configuration(mech, args.pose)
    w = parse_vector(args.wrench, "--wrench", len(mech.task), mech.wrench_components)
    j = mech.actuation_matrix(q)
    if args.limits is not None:
        lo, hi = parse_limits(args.limits, mech.n_actuated, mech.actuated)
    else:
        lo, hi = mech.bounds()
    bounded = bool(np.any(np.isfinite(lo)) or np.any(np.isfinite(hi)))
    with option_names("--method"):
        d = distribute(
            j,
            w,
            args.method,
            lower=lo if bounded else None,
            upper=hi if bounded else None,
            actuated=list(mech.actuated),
        )
    if not np.all(np.isfinite(d.tau)):
        raise InputError(
            f"--wrench: {args.wrench} is beyond what can be distributed in floating point "
            "(the torques overflow); give it in SI units of a sensible size"
        )
    out = {
        "name": mech.name,
        "pose": dict(zip(mech.task, pose)),
        "method": d.method,
        "actuated": list(mech.actuated),
        "tau": d.tau,
        "max_abs": d.max_abs,
        "feasible": bool(d.feasible),
        "residual": d.residual,
        "j": j,
        "wrench": dict(zip(mech.wrench_components, w)),
    }
    for extra in ("lower_bound", "unique", "violation"):
        if getattr(d, extra, None) is not None:
            out[extra] = getattr(d, extra)
    if bounded:
        out["limits"] = {
            a: [float(a_lo), float(a_hi)] for a, a_lo, a_hi in zip(mech.actuated, lo, hi)
        }
    if not d.feasible:
        if args.json:
            emit_json(out)
        if d.bounds_enforced is False and d.violation > 0:
            from ..distribution.core import bounded_methods

            raise InfeasibleError(
                f"{mech.name}: the {d.method} torques exceed the limits by {d.violation:.6g} "
                f"({d.method} does not enforce limits; {bounded_methods()} do)",
                d.violation,
            )
        raise InfeasibleError(
            f"{mech.name}: no torques within the limits hold this wrench "
            f"(smallest violation {d.violation:.6g})",
            d.violation,
        )
    if args.json:
        emit_json(out)
        return 0
    print(
        f"{mech.name} at pose "
        + ", ".join(f"{t} = {v:.6g}" for t, v in zip(mech.task, pose))
        + ", wrench "
        + ", ".join(f"{c} = {v:g}" for c, v in zip(mech.wrench_components, w))
    )
    print(
        format_table(
            [[a, t] for a, t in zip(mech.actuated, d.tau)], ["actuator", "tau [N·m or N]"], "{:.6g}"
        )
    )
    print(f"method {d.method}: max |tau| = {d.max_abs:.6g}, residual {d.residual:.2e}")
    sys.stdout.flush()
    return 0
