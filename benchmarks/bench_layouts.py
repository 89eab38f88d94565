"""Actuation layouts of the 2-RRR: 4 of its 5 joints over a 360-sample circle.

``pkmtorque.design.layouts`` (the path solved once; every layout's j from the same loop and
task Jacobians, ``j_a = V[a]^T`` with ``V = G (J_e G)^+`` for all joints at once) against
building a Mechanism per layout (from the same description, other joints driven) and
tracking the path with each, in the same process. Both must give the same min-max peaks.
Prints a markdown table; run with ``python benchmarks/bench_layouts.py [--repeat R]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools

import numpy as np
from timing import best_of

import pkmtorque as pk
from pkmtorque import studies
from pkmtorque.design import layouts
from pkmtorque.mechanism import Mechanism

JOINTS = ("A", "E", "C", "B", "F")
W = [-1.0, -1.0, 0.0]


def per_mechanism(mech, poses):
    """The baseline: one Mechanism and one path IK per layout."""
    out = {}
    for combo in itertools.combinations(JOINTS, 4):
        driven = Mechanism.from_spec(dataclasses.replace(mech.spec, actuated=list(combo)))
        j = pk.track(driven, poses).j
        out[combo] = float(np.max(pk.distribute(j, W).max_abs))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    mech = pk.load("2rrr")
    path, _ = studies.make_path(mech, circle=[0.28, 0.29, 0.01], samples=360, hold={"rz": 0.0})
    t_ours, st = best_of(lambda: layouts(mech, JOINTS, 4, poses=path, wrench=W), args.repeat)
    t_base, ref = best_of(lambda: per_mechanism(mech, path.poses), args.repeat)
    diff = max(abs(lay.max_abs - ref[lay.actuated]) / ref[lay.actuated] for lay in st.layouts)
    print(
        f"2-RRR, 5 layouts of 4 of {', '.join(JOINTS)}, 360-sample circle, best of {args.repeat}\n"
    )
    print("| computation | total [ms] | per layout [ms] | ratio |")
    print("|---|---:|---:|---:|")
    print(
        f"| a Mechanism and a path IK per layout (baseline) | {t_base * 1e3:.0f} | "
        f"{t_base / 5 * 1e3:.0f} | 1.0 |"
    )
    print(
        f"| pkmtorque layouts (one path IK) | {t_ours * 1e3:.0f} | {t_ours / 5 * 1e3:.0f} | "
        f"{t_base / t_ours:.1f}x faster |"
    )
    print(f"\nagreement: max relative difference of the min-max peaks = {diff:.1e}")
    return 0 if diff < 1e-9 else 1


if __name__ == "__main__":
    raise SystemExit(main())
