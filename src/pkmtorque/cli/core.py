"""Commands on one configuration: ``info``, ``jacobian``, ``check``, ``distribute``."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ..errors import InfeasibleError, InputError, NameNotFound, SingularityError
from .common import (
    add_gravity_arg,
    add_margin_arg,
    add_mechanism_args,
    count,
    emit_json,
    fmt_number,
    fmt_values,
    format_table,
    load_mechanism,
    methods_help,
    parse_gravity,
    parse_pose,
    parse_vector,
)

__all__ = ["register", "parse_limits", "parse_weights", "square_error"]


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
    p.add_argument(
        "--samples", type=count(1, 100_000), default=20, help="number of poses (default 20)"
    )
    p.add_argument(
        "--reference",
        choices=("reciprocal", "choi2rrr"),
        default=None,
        help="reference j (default: reciprocal, plus choi2rrr for the 2-RRR)",
    )
    p.add_argument(
        "--seed",
        type=count(0, 2**63 - 1, "a non-negative integer"),
        default=0,
        help="random seed for the poses",
    )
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
        help="actuator bounds [N·m or N, as each actuator is]: one symmetric bound, n of them, "
        "lo1:hi1,lo2:hi2,..., or NAME=B / NAME=lo:hi items for some actuators (the others "
        "keep the file's limits); overrides the file's limits",
    )
    p.add_argument(
        "--weights",
        metavar="W",
        help="actuator ratings [N·m or N]: one per actuator, or NAME=W items (the others 1); "
        "minmax then minimises max |tau_i| / W_i, weighted sum (tau_i / W_i)^2",
    )
    add_margin_arg(p)
    add_gravity_arg(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_distribute)


def _configuration(mech, pose_text):
    pose = parse_pose(mech, pose_text)
    q = mech.q0 if pose is None else mech.ik(pose)
    return q, mech.pose(q)


def cmd_info(args) -> int:
    mech = load_mechanism(args, need_ee=False)
    info = mech.describe()
    xacro = getattr(mech.spec, "xacro", None)
    if xacro is not None:  # a parametric mechanism: the xacro arguments it was built with
        info["args"] = dict(xacro.args)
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
        [
            "end-effector",
            ", ".join(info["end_effectors"]) or "none (give --end-effector FRAME --task ...)",
        ],
        ["task", ", ".join(info["task"]) or "-"],
    ]
    if info["near_idle"]:
        sizes = ", ".join(f"{v:.2g}" for v in info["near_idle"])
        rows.append(["near-idle", f"{sizes} (relative; idle with --rank-tol above)"])
    if "args" in info:
        rows.insert(1, ["xacro args", ", ".join(f"{k} = {v}" for k, v in info["args"].items())])
    if info["limits"]:
        rows.append(
            ["limits", ", ".join(f"{a} [{lo:g}, {hi:g}]" for a, (lo, hi) in info["limits"].items())]
        )
    print(format_table(rows, align="ll"))
    return 0


def _jacobian_table(mech, j) -> str:
    rows = [[comp] + list(row) for comp, row in zip(mech.wrench_components, j)]
    rows = [[r[0]] + [fmt_number(v) for v in r[1:]] for r in rows]
    return format_table(rows, ["w \\ tau"] + list(mech.actuated))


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
    print(f"{mech.name} at pose {fmt_values(mech.task, pose)}")
    print("w = j @ tau   (w at the end-effector origin, world axes; tau in the actuated order)")
    print(_jacobian_table(mech, act.j))
    print(
        f"sigma_min(j) = {fmt_number(act.sigma_min)}   "
        f"sigma_min(J_e G) = {fmt_number(act.sigma_task)}"
    )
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
    if not (np.isfinite(args.tol) and args.tol > 0):
        raise InputError(f"expected a positive number, got {args.tol}", key="--tol")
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
                        "poses": r.checked,
                        "skipped": r.skipped,
                        "requested": r.requested,
                        "not_checked": dict(r.reasons),
                        "why": dict(r.examples),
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
                [[r.reference, f"{r.checked} of {r.requested}", r.max_rel_error] for r in results],
                ["reference", "poses checked", "worst rel. error"],
                "{:.3e}",
            )
        )
        for r in results:
            if r.reasons:
                print(
                    f"{r.reference}: {r.requested - r.checked} poses not checked: {r.why_skipped()}"
                )
        print(
            f"worst relative error {worst:.3e} ({'ok' if worst <= args.tol else 'TOO LARGE'}, "
            f"tolerance {args.tol:g})"
        )
    return 0 if worst <= args.tol else 1


def _bound(part: str, name: str | None) -> tuple[float, float]:
    """``B`` (symmetric, > 0) or ``lo:hi``."""
    what = f"'{name}={part}'" if name else f"'{part}'"
    try:
        if ":" in part:
            a, b = part.split(":", 1)
            lo, hi = float(a), float(b)
        else:
            b = float(part)
            if not b > 0:
                raise InputError(
                    f"a symmetric bound must be positive, got {what} "
                    "(for one-sided or asymmetric bounds write lo:hi)",
                    key="--limits",
                )
            lo, hi = -b, b
    except ValueError:
        raise InputError(f"{what} is not a number or lo:hi pair", key="--limits") from None
    if np.isnan(lo) or np.isnan(hi):
        raise InputError(f"NaN bound in {what}", key="--limits")
    texts = part.split(":", 1) if ":" in part else [part]
    for text, v in zip(texts, (lo, hi) if ":" in part else (hi,)):
        if math.isinf(v) and "inf" not in text.lower():  # 1e400: an overflow, not "none"
            which = f"{what}: '{text.strip()}'" if ":" in part else what
            raise InputError(
                f"{which} is beyond double precision (write inf for no bound)", key="--limits"
            )
    return lo, hi


def parse_limits(text: str, n: int, names, base=None) -> tuple[np.ndarray, np.ndarray]:
    """``--limits``: ``B`` (all symmetric), ``b1,...,bn``, ``lo1:hi1,...``, or ``NAME=B`` /
    ``NAME=lo:hi`` items for some actuators (the others keep ``base``, the file's bounds)."""
    parts = [s.strip() for s in text.split(",")]
    if not text.strip() or any(not part for part in parts):
        raise InputError(
            f"empty bound in '{text}' (give B, b1,...,bn, lo:hi,... or NAME=B,...)",
            key="--limits",
        )
    named = ["=" in part for part in parts]
    if any(named):
        if not all(named):
            raise InputError(
                f"'{text}' mixes NAME=B items with bare bounds: name every one, or none",
                key="--limits",
            )
        lo, hi = (np.full(n, -np.inf), np.full(n, np.inf)) if base is None else base
        lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
        seen: set[str] = set()
        for part in parts:
            name, value = (s.strip() for s in part.split("=", 1))
            if name not in names:
                raise NameNotFound("actuator", name, names, key="--limits")
            if name in seen:
                raise InputError(f"'{name}' is given twice", key="--limits")
            seen.add(name)
            k = list(names).index(name)
            lo[k], hi[k] = _bound(value, name)
    else:
        pairs = [_bound(part, None) for part in parts]
        lo, hi = np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])
        if len(parts) == 1:
            lo, hi = np.full(n, lo[0]), np.full(n, hi[0])
        elif len(parts) != n:
            raise InputError(
                f"expected 1 or {n} bounds ({', '.join(names)}), got {len(parts)}",
                key="--limits",
            )
    bad = np.flatnonzero(lo > hi)
    if bad.size:
        k = int(bad[0])
        raise InputError(
            f"lower bound {lo[k]:g} exceeds upper bound {hi[k]:g} for '{names[k]}'",
            key="--limits",
        )
    return lo, hi


def parse_weights(text: str, names) -> np.ndarray:
    """``--weights``: one positive rating per actuator, or ``NAME=W`` items (the others 1)."""
    parts = [s.strip() for s in text.split(",")]
    n = len(names)
    if any("=" in part for part in parts):
        w = np.ones(n)
        for part in parts:
            if "=" not in part:
                raise InputError(
                    f"'{text}' mixes NAME=W items with bare ratings: name every one, or none",
                    key="--weights",
                )
            name, value = (s.strip() for s in part.split("=", 1))
            if name not in names:
                raise NameNotFound("actuator", name, names, key="--weights")
            w[list(names).index(name)] = parse_vector(value, "--weights", 1)[0]
    else:
        w = parse_vector(text, "--weights", n, tuple(names))
    if np.any(w <= 0):
        k = int(np.flatnonzero(w <= 0)[0])
        raise InputError(
            f"a rating must be positive, got {w[k]:g} for '{names[k]}'", key="--weights"
        )
    return w


def square_error(exc: SingularityError, method: str) -> SingularityError:
    """A square sub-matrix method met a singular one: say so in the CLI's terms."""
    return SingularityError(
        f"{method} solves a square sub-matrix of j, singular at this pose (sigma_min "
        f"{exc.sigma_min:.3g}); --method minmax needs none",
        exc.kind,
        exc.sigma_min,
        exc.index,
        key="--method",
    )


def cmd_distribute(args) -> int:
    from ..distribution import METHODS, distribute
    from ..studies import effort_unit

    mech = load_mechanism(args)
    q, pose = _configuration(mech, args.pose)
    w = parse_vector(args.wrench, "--wrench", len(mech.task), mech.wrench_components)
    gravity = parse_gravity(mech, args.gravity)
    j = mech.actuation_matrix(q)
    # the actuators also carry the mechanism's own weight (statics: no motion)
    required = w if gravity is None else mech.required_wrench(q, wrench=w, gravity=gravity)
    if args.limits is not None:
        lo, hi = parse_limits(args.limits, mech.n_actuated, mech.actuated, mech.bounds())
    else:
        lo, hi = mech.bounds()
    weights = None if args.weights is None else parse_weights(args.weights, mech.actuated)
    bounded = bool(np.any(np.isfinite(lo)) or np.any(np.isfinite(hi)))

    def run(method):
        return distribute(
            j,
            required,
            method,
            lower=lo if bounded else None,
            upper=hi if bounded else None,
            weights=weights,
            actuated=list(mech.actuated),
            **({} if method != args.method or args.margin is None else {"margin": args.margin}),
        )

    try:
        d = run(args.method)
    except SingularityError as exc:
        if exc.kind == "square":
            raise square_error(exc, args.method) from None
        raise
    if not np.all(np.isfinite(d.tau)):
        raise InputError(
            f"{args.wrench} is beyond what can be distributed in floating point "
            "(the torques overflow); give it in SI units of a sensible size",
            key="--wrench",
        )
    unit = effort_unit(mech)[0]
    out = {
        "name": mech.name,
        "pose": dict(zip(mech.task, pose)),
        "method": d.method,
        **({} if args.margin is None else {"margin": args.margin}),
        "actuated": list(mech.actuated),
        "tau": d.tau,
        "max_abs": d.max_abs,
        "feasible": bool(d.feasible),
        "residual": d.residual,
        "j": j,
        "wrench": dict(zip(mech.wrench_components, w)),
        "gravity": None if gravity is None else list(gravity),
        "required_wrench": dict(zip(mech.wrench_components, required)),
        "unit": unit,
    }
    for extra in ("lower_bound", "unique", "violation"):
        if getattr(d, extra, None) is not None:
            out[extra] = getattr(d, extra)
    if weights is not None:
        out["weights"] = dict(zip(mech.actuated, weights))
    if bounded:
        out["limits"] = {
            a: [float(a_lo), float(a_hi)] for a, a_lo, a_hi in zip(mech.actuated, lo, hi)
        }
    if not d.feasible:
        if args.json:
            emit_json(out)
        record = METHODS.get(d.method)
        if d.violation == 0:  # j tau = w itself missed (no bound broken): say so
            raise InfeasibleError(
                f"{mech.name}: the {d.method} torques miss the wrench by {d.residual:.3g} "
                f"(j tau = w does not hold to the tolerance; j may be near singular here)",
                0.0,
            )
        if record is not None and not record.bounds:
            held = [m for m, r in METHODS.items() if r.bounds]
            hint = ""
            if held and run(held[0]).feasible:
                hint = f"; --method {held[0]} holds this wrench within them"
            elif held:
                hint = f"; no torques within the limits hold it ({held[0]} finds none either)"
            raise InfeasibleError(
                f"{mech.name}: the {d.method} torques break the limits (by "
                f"{d.violation:.6g} {unit}): {d.method} ignores limits{hint}",
                d.violation,
            )
        raise InfeasibleError(
            f"{mech.name}: no torques within the limits hold this wrench "
            f"(smallest violation {d.violation:.6g} {unit})",
            d.violation,
        )
    if args.json:
        emit_json(out)
        return 0
    print(
        f"{mech.name} at pose {fmt_values(mech.task, pose)}, "
        f"wrench {fmt_values(mech.wrench_components, w)}"
    )
    if gravity is not None and np.any(required != w):
        print(
            f"with the weights (gravity {', '.join(fmt_number(v) for v in gravity)} m/s²) the "
            f"actuators deliver {fmt_values(mech.wrench_components, required)}"
        )
    print(
        format_table(
            [[a, fmt_number(t)] for a, t in zip(mech.actuated, d.tau)],
            ["actuator", f"tau [{unit}]"],
        )
    )
    print(
        f"method {d.method}: max |tau| = {fmt_number(d.max_abs)} {unit}, residual {d.residual:.2e}"
    )
    sys.stdout.flush()
    return 0
