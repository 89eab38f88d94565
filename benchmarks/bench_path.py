"""Path IK + actuation matrix along a 2000-sample circle on the 2-RRR.

pkmtorque's ``track`` (predictor-corrector continuation reusing each sample's Jacobians,
j vectorised over the path) against a direct per-sample computation in the same process:
Gauss-Newton IK from the previous sample with ``pin.computeFrameJacobian`` for every frame
and an SVD pseudo-inverse at every iteration, then an SVD null space of the loop Jacobian and
an SVD pseudo-inverse of J_e G at every sample. Prints a markdown table; run with
``python benchmarks/bench_path.py [--samples N] [--repeat R]``.
"""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin
from timing import best_of

import pkmtorque as pk
from pkmtorque.kinematics import track

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def direct(mech, poses, q0):
    """The baseline: everything recomputed per sample, nothing shared."""
    model, data = mech.model, mech.model.createData()
    lp = mech.loops[0]
    rows = mech.task_map.blocks[0].rows
    act = mech.actuator_dofs
    out_q = np.empty((len(poses), model.nq))
    out_j = np.empty((len(poses), len(rows), len(act)))
    q = q0.copy()
    for k, target in enumerate(poses):
        for _ in range(50):
            pin.framesForwardKinematics(model, data, q)
            ra = data.oMf[lp.fid_a].translation
            rb = data.oMf[lp.fid_b].translation
            m = data.oMf[mech.ee_fid]
            pose = np.array(
                [m.translation[0], m.translation[1], pin.rpy.matrixToRpy(m.rotation)[2]]
            )
            err = pose - target
            err[2] = (err[2] + np.pi) % (2 * np.pi) - np.pi
            f = np.concatenate([rb - ra, err])
            if np.abs(f).max() < 1e-10:
                break
            ja = pin.computeFrameJacobian(model, data, q, lp.fid_a, LWA)
            jb = pin.computeFrameJacobian(model, data, q, lp.fid_b, LWA)
            je = pin.computeFrameJacobian(model, data, q, mech.ee_fid, LWA)
            a = np.vstack([jb[:3] - ja[:3], je[rows]])
            q = pin.integrate(model, q, -np.linalg.pinv(a) @ f)
        ja = pin.computeFrameJacobian(model, data, q, lp.fid_a, LWA)
        jb = pin.computeFrameJacobian(model, data, q, lp.fid_b, LWA)
        je = pin.computeFrameJacobian(model, data, q, mech.ee_fid, LWA)[rows]
        jc = jb[:3] - ja[:3]
        _, s, vt = np.linalg.svd(jc)
        rank = int(np.sum(s > 1e-9 * max(1.0, s[0])))
        g = vt[rank:].T
        out_j[k] = (g[act] @ np.linalg.pinv(je @ g)).T
        out_q[k] = q
    return out_q, out_j


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=2000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    mech = pk.load("2rrr")
    n = args.samples
    t = 2 * np.pi * np.arange(n) / n
    poses = np.column_stack([0.075 + 0.03 * np.cos(t), 0.25 + 0.03 * np.sin(t), np.zeros(n)])
    q_start = mech.ik(poses[0])
    t_ours, res = best_of(lambda: track(mech, poses, q_start), args.repeat)
    t_base, (q_b, j_b) = best_of(lambda: direct(mech, poses, q_start), args.repeat)
    dj = float(np.abs(res.j - j_b).max() / np.abs(j_b).max())
    dq = float(np.abs(res.q - q_b).max())
    print(f"2-RRR, {n}-sample circle (r = 0.03 m), best of {args.repeat}\n")
    print("| computation | total [ms] | per sample [us] | ratio |")
    print("|---|---:|---:|---:|")
    print(f"| direct per sample (baseline) | {t_base * 1e3:.1f} | {t_base / n * 1e6:.1f} | 1.0 |")
    print(
        f"| pkmtorque track | {t_ours * 1e3:.1f} | {t_ours / n * 1e6:.1f} | "
        f"{t_base / t_ours:.1f}x faster |"
    )
    print(f"\nagreement: max |j - j_direct| / max |j| = {dj:.2e}, max |q - q_direct| = {dq:.2e}")
    ok = dj < 1e-8
    print(
        "target: >= 10x faster, agreeing to 1e-8:",
        "met" if ok and t_base / t_ours >= 10 else "NOT met",
    )
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
