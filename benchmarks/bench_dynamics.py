"""Benchmark: the required wrench along a timed path, per configuration.

Run: ``python benchmarks/bench_dynamics.py [--samples 2000] [--repeat 5]``.

For the vertical 2-RRR (tests/data/vertical_2rrr.yaml), the 8-UPS Gough-Stewart platform and
the dual UR5, a timed circle of N samples (``pk.track(mech, poses, times=t)``) gives
(q, v, a); then ``mech.required_wrench(Q, V, A, w)`` (batched) runs against a direct
per-sample computation in the same process: ``pin.rnea(q, v, a)`` under gravity, the loop
Jacobian from ``pin.computeFrameJacobian`` at every loop frame (linear rows of a point loop,
all six of a weld), an SVD null space G of it, and ``w + (J_e G)^-T G^T h`` by a solve.

Prints a markdown table (microseconds per configuration, best of ``--repeat`` interleaved
runs, and the
ratio direct / pkmtorque) and the largest relative difference between the two, which must
stay below 1e-8 (the script exits with status 1 otherwise).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

import pkmtorque as pk

ROOT = Path(__file__).resolve().parents[1]
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
CASES = {
    # name: (mechanism, circle radius [m], period [s], wrench the end-effector exerts)
    "vertical 2-RRR": (ROOT / "tests" / "data" / "vertical_2rrr.yaml", 0.02, 0.5, [0, -1, 0]),
    "stewart8": ("stewart8", 0.05, 1.0, [0, 0, -100, 0, 0, 0]),
    "dual_ur5": ("dual_ur5", 0.05, 2.0, [0, 0, 0, 0, 0, 0]),
}


class Direct:
    """The textbook required wrench, one configuration at a time.

    Args:
        mech: the mechanism (its model, gravity, loop frames, end-effector frame and task
            rows are read; nothing of pkmtorque's machinery is used).
    """

    def __init__(self, mech: pk.Mechanism):
        self.model = pin.Model(mech.model)
        self.model.gravity = pin.Motion(mech.gravity, np.zeros(3))
        self.data = self.model.createData()
        self.loops = [(lp.fid_a, lp.fid_b, 3 if lp.type == "point" else 6) for lp in mech.loops]
        if any(lp.type not in ("point", "frame") for lp in mech.loops) or mech.idle:
            raise ValueError("Direct handles point and frame loops without idle motions")
        rows = {"x": 0, "y": 1, "z": 2, "rx": 3, "ry": 4, "rz": 5}
        self.task_rows = [rows[c] for c in mech.task]
        self.ee = mech.ee_fid

    def __call__(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, w: np.ndarray) -> np.ndarray:
        h = pin.rnea(self.model, self.data, q, v, a)
        rows = []
        for fa, fb, size in self.loops:
            ja = pin.computeFrameJacobian(self.model, self.data, q, fa, LWA)
            jb = pin.computeFrameJacobian(self.model, self.data, q, fb, LWA)
            rows.append((jb - ja)[:size])
        jc = np.vstack(rows)
        _, s, vt = np.linalg.svd(jc)
        rank = int(np.sum(s > 1e-9 * max(1.0, s[0])))
        g = vt[rank:].T
        je = pin.computeFrameJacobian(self.model, self.data, q, self.ee, LWA)[self.task_rows]
        return w + np.linalg.solve((je @ g).T, g.T @ h)


def best_times(fns: list[Callable[[], object]], repeat: int) -> list[tuple[float, object]]:
    """Best wall time [s] of ``repeat`` calls of each function, the calls interleaved (so
    that a load from other processes hits both alike), and each one's last result."""
    best = [np.inf] * len(fns)
    outs: list[object] = [None] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            outs[i] = fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return list(zip(best, outs))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000, help="path samples (2000)")
    parser.add_argument("--repeat", type=int, default=5, help="runs per timing, best kept (5)")
    args = parser.parse_args(argv)
    n = args.samples
    print("| mechanism | nv | pkmtorque [us/config] | direct [us/config] | ratio | max rel. diff |")
    print("|---|---:|---:|---:|---:|---:|")
    worst = 0.0
    for name, (source, radius, period, wrench) in CASES.items():
        mech = pk.load(source)
        th = 2 * np.pi * np.arange(n) / n
        poses = np.tile(mech.pose(mech.q0), (n, 1))
        poses[:, 0] += radius * (np.cos(th) - 1)
        poses[:, 1] += radius * np.sin(th)
        path = pk.track(mech, poses, times=np.arange(n) * period / n)
        w = np.array(wrench, dtype=float)
        direct = Direct(mech)

        def ours(mech=mech, path=path, w=w):
            return mech.required_wrench(path.q, path.v, path.a, w)

        def theirs(direct=direct, path=path, w=w):
            return np.array([direct(*x, w) for x in zip(path.q, path.v, path.a)])

        (t_ours, w_ours), (t_direct, w_direct) = best_times([ours, theirs], args.repeat)
        diff = float(np.abs(w_ours - w_direct).max() / np.abs(w_direct).max())
        worst = max(worst, diff)
        print(
            f"| {name} | {mech.nv} | {t_ours / n * 1e6:.1f} | {t_direct / n * 1e6:.1f} | "
            f"{t_direct / t_ours:.1f}x | {diff:.1e} |"
        )
    if worst > 1e-8:
        print(f"disagreement {worst:.2e} above 1e-8", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
