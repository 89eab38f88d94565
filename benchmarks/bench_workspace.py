"""Workspace map of the 2-RRR on a 100 x 100 grid (10 000 poses).

pkmtorque's traversal (the flood fill of continuation steps from the seed, every open step
advancing together by batched Newton: ``pkmtorque.design.traverse``) against a per-point
baseline in the same process: the same flood fill with one ``mech.ik(pose, q0=neighbour)``
(Pinocchio continuation) per point. Both must reach the same points with the same
configurations. Also timed: the whole ``pk.workspace`` call (traversal, j at every point, the
min-max distribution and the force radius), and, on a sample of points, plain ``mech.ik``
from the seed per point (no neighbour): how often it lands elsewhere than the continuation
from the neighbours. Prints a markdown table; run with
``python benchmarks/bench_workspace.py [--n N] [--repeat R] [--from-seed K]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from timing import best_of

import pkmtorque as pk
from pkmtorque.design.grid import make_grid
from pkmtorque.design.traverse import traverse
from pkmtorque.errors import KinematicsError

GRID = {"x": (-0.3, 0.45), "y": (-0.35, 0.4)}


def from_seed(mech, poses, reached, q_ref, k, rng):
    """Plain ik from the seed at k reachable points: time, and how many land elsewhere."""
    pick = rng.choice(np.flatnonzero(reached), min(k, int(reached.sum())), replace=False)
    elsewhere = 0
    t0 = time.perf_counter()
    for p in pick:
        try:
            q = mech.ik(poses[p])
        except KinematicsError:
            elsewhere += 1
            continue
        d = np.angle(np.exp(1j * (q - q_ref[p])))  # revolute joints: compare angles mod 2 pi
        elsewhere += int(np.abs(d).max() > 1e-6)
    return time.perf_counter() - t0, len(pick), elsewhere


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="points per axis")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--from-seed", type=int, default=300, help="points for the seed baseline")
    args = ap.parse_args(argv)
    mech = pk.load("2rrr")
    n = args.n
    spec = {k: (a, b, n) for k, (a, b) in GRID.items()}
    g = make_grid(mech.task, mech.pose(mech.q0), spec, {"rz": 0.0})
    nbrs = g.neighbours()
    t_ours, ours = best_of(lambda: traverse(mech, g.poses, nbrs, batched=True), args.repeat)
    t_base, base = best_of(lambda: traverse(mech, g.poses, nbrs, batched=False), 1)
    t_full, ws = best_of(
        lambda: pk.workspace(
            mech, spec, hold={"rz": 0.0}, wrench=[-1.0, -1.0, 0.0], lower=-0.3, upper=0.3
        ),
        args.repeat,
    )
    same = bool(np.array_equal(ours.reached, base.reached))
    r = ours.reached
    # joint angles compared modulo 2 pi (the fills may wind round the disc's centre, where
    # both legs fold, from opposite sides)
    dq = np.abs(np.angle(np.exp(1j * (ours.q[r] - base.q[r])))).max(axis=1)
    # near the workspace's boundary J_e G is ill-conditioned and q moves more per unit of
    # residual: the task-space size of the difference is sigma_task |dq|
    sigma = np.atleast_1d(mech.actuation_from_jacobians(ours.jc, ours.je).sigma_task)
    dx = float((sigma * dq).max()) if r.any() else 0.0
    dq = float(dq.max()) if r.any() else 0.0
    p = len(g)
    print(
        f"2-RRR, {n} x {n} grid ({p} poses, {int(r.sum())} reachable), rz = 0; best of "
        f"{args.repeat} (baseline: 1 run)\n"
    )
    print("| computation | total [s] | per point [us] | ratio |")
    print("|---|---:|---:|---:|")
    print(
        f"| per-point ik from the neighbour (baseline) | {t_base:.2f} | "
        f"{t_base / p * 1e6:.0f} | 1.0 |"
    )
    print(
        f"| pkmtorque traversal (batched continuation) | {t_ours:.2f} | "
        f"{t_ours / p * 1e6:.0f} | {t_base / t_ours:.1f}x faster |"
    )
    print(
        f"| pk.workspace: traversal + j + min-max + force radius | {t_full:.2f} | "
        f"{t_full / p * 1e6:.0f} | {t_base / t_full:.1f}x faster |"
    )
    print(
        f"\nagreement: same reachable points: {same}; max |q - q_baseline| = {dq:.2e} "
        f"[rad], max sigma_min(J_e G) |q - q_baseline| = {dx:.2e} (both solve to 1e-10)"
    )
    if args.from_seed:
        t_seed, k, elsewhere = from_seed(
            mech, g.poses, r, ours.q, args.from_seed, np.random.default_rng(0)
        )
        print(
            f"plain ik from the seed at {k} reachable points: {t_seed / k * 1e6:.0f} us per "
            f"point; {elsewhere} land in another working mode or fail"
        )
    ok = same and dx < 1e-9
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
