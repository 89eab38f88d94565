"""Benchmark: the actuation matrix of the 8-UPS Gough-Stewart platform, per configuration.

Run: ``python benchmarks/bench_stewart.py [--samples 2000] [--repeat 3]``.

Two workloads on the ``study`` circle of ``urdf/stewart8.yaml`` (N samples):

(a) path IK + j: pkmtorque's ``track(mech, poses)`` against a direct per-sample computation
    in the same process: Gauss-Newton IK from the previous sample (loop residuals and the
    task error, frame Jacobians by ``pin.computeFrameJacobian`` for every loop frame and the
    end-effector), then j from an SVD null space of the loop Jacobian and a pseudo-inverse.
(b) j on given configurations: ``mech.actuation(Q)`` (batched) against the same direct
    per-sample j on the configurations of (a).

Prints a markdown table (microseconds per configuration, best of ``--repeat`` runs, and the
ratio direct / pkmtorque) and the largest difference between the two j's, which must stay
below 1e-8 (the script exits with status 1 otherwise).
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
from pkmtorque import paths
from pkmtorque.kinematics import track

YAML = Path(__file__).resolve().parents[1] / "urdf" / "stewart8.yaml"
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
TOL = 1e-10  # [m, rad] IK tolerance on the max-abs residual, as pkmtorque's


class Direct:
    """The textbook computation of j for a mechanism with point loops and a 6-D task.

    Args:
        mech: the mechanism (only its model, loop frame ids, end-effector frame id and
            actuated velocity indices are read; nothing of its machinery is used).
    """

    def __init__(self, mech: pk.Mechanism):
        self.model = mech.model
        self.data = mech.model.createData()
        self.pairs = [(lp.fid_a, lp.fid_b) for lp in mech.loops]
        if any(lp.type != "point" for lp in mech.loops) or len(mech.task) != 6:
            raise ValueError("Direct handles point loops and a 6-D task only")
        self.ee = mech.ee_fid
        self.act_v = np.array(mech.actuator_dofs)
        self.nv = mech.nv

    def loop_jacobian(self, q: np.ndarray) -> np.ndarray:
        """(3 * loops, nv): d(p_b - p_a)/dt, one computeFrameJacobian per loop frame."""
        rows = []
        for fa, fb in self.pairs:
            ja = pin.computeFrameJacobian(self.model, self.data, q, fa, LWA)
            jb = pin.computeFrameJacobian(self.model, self.data, q, fb, LWA)
            rows.append(jb[:3] - ja[:3])
        return np.vstack(rows)

    def ee_jacobian(self, q: np.ndarray) -> np.ndarray:
        return pin.computeFrameJacobian(self.model, self.data, q, self.ee, LWA)

    def j(self, q: np.ndarray) -> np.ndarray:
        """w = j @ tau at q: G = null(J_c) by SVD, j = (G_act (J_e G)^+)^T."""
        jc = self.loop_jacobian(q)
        _, s, vt = np.linalg.svd(jc)
        rank = int(np.sum(s > 1e-9 * max(1.0, s[0])))
        g = vt[rank:].T
        return (g[self.act_v] @ np.linalg.pinv(self.ee_jacobian(q) @ g)).T

    def ik(self, target: np.ndarray, q: np.ndarray, max_iter: int = 50) -> np.ndarray:
        """Gauss-Newton on [loop residuals; task error] from q (target: x y z roll pitch
        yaw [m, rad]); minimum-norm steps, applied with pin.integrate."""
        r_target = pin.rpy.rpyToMatrix(target[3:])
        for _ in range(max_iter):
            pin.framesForwardKinematics(self.model, self.data, q)
            omf = self.data.oMf
            res = [omf[fb].translation - omf[fa].translation for fa, fb in self.pairs]
            m = omf[self.ee]
            r_err = r_target.T @ m.rotation
            res += [m.translation - target[:3], pin.log3(r_err)]
            f = np.concatenate(res)
            if np.abs(f).max() < TOL:
                return q
            je = self.ee_jacobian(q)
            a = np.vstack([self.loop_jacobian(q), je[:3], pin.Jlog3(r_err) @ m.rotation.T @ je[3:]])
            q = pin.integrate(self.model, q, -np.linalg.lstsq(a, f, rcond=1e-10)[0])
        raise RuntimeError("direct IK did not converge")


def best_time(fn: Callable[[], object], repeat: int) -> tuple[float, object]:
    """Best wall time [s] of ``repeat`` calls, and the last result."""
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000, help="path samples (2000)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per timing, best kept (3)")
    args = parser.parse_args(argv)

    mech = pk.load(YAML)
    direct = Direct(mech)
    cx, cy, r = mech.spec.study["circle"]
    hold = paths.hold_values(mech.task, mech.pose(mech.q0))
    poses = paths.circle([cx, cy], r, args.samples, mech.task, hold=hold).poses
    n = len(poses)

    def direct_track() -> tuple[np.ndarray, np.ndarray]:
        qs, js = np.empty((n, mech.nq)), np.empty((n, 6, mech.n_actuated))
        q = mech.q0
        for k, pose in enumerate(poses):
            q = direct.ik(pose, q)
            qs[k], js[k] = q, direct.j(q)
        return qs, js

    t_track, res = best_time(lambda: track(mech, poses), args.repeat)
    t_direct_track, (q_direct, j_direct_track) = best_time(direct_track, args.repeat)
    configs = res.q
    t_batch, act = best_time(lambda: mech.actuation(configs), args.repeat)
    t_direct_j, j_direct = best_time(lambda: np.array([direct.j(q) for q in configs]), args.repeat)

    dq = max(
        float(np.linalg.norm(pin.difference(mech.model, a, b))) for a, b in zip(res.q, q_direct)
    )
    dj_track = float(np.abs(res.j - j_direct_track).max())
    dj_batch = float(np.abs(act.j - j_direct).max())
    us = 1e6 / n
    print(
        f"8-UPS Gough-Stewart platform (nq {mech.nq}, nv {mech.nv}, {len(mech.loops)} point "
        f"loops, j {mech.dof}x{mech.n_actuated}), {n}-sample study circle, best of "
        f"{args.repeat}\n"
    )
    print("| workload | pkmtorque [us/config] | direct [us/config] | direct / pkmtorque |")
    print("| --- | ---: | ---: | ---: |")
    print(
        f"| (a) path IK + j: `track(mech, poses)` | {t_track * us:.1f} | "
        f"{t_direct_track * us:.1f} | {t_direct_track / t_track:.2f} |"
    )
    print(
        f"| (b) j on given configurations: `mech.actuation(Q)` | {t_batch * us:.1f} | "
        f"{t_direct_j * us:.1f} | {t_direct_j / t_batch:.2f} |"
    )
    print(
        f"\nmax |j_pkmtorque - j_direct|: (a) {dj_track:.2e}, (b) {dj_batch:.2e}; "
        f"max configuration gap (a) {dq:.2e}"
    )
    if max(dj_track, dj_batch) > 1e-8:
        print("FAIL: the two j's differ by more than 1e-8", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
