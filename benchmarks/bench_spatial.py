"""Benchmark: path IK and j of the spatial mechanisms, against a direct per-sample computation.

Run: ``python benchmarks/bench_spatial.py [--mechanisms stewart8,delta4,dual_ur5]
[--samples 200,500,2000] [--repeat 3]``.

For every bundled mechanism named and every path length N, on its ``study:`` circle:

- ``track``: pkmtorque's ``track(mech, poses)`` (path IK + j at every sample);
- ``ik_path``: pkmtorque's ``mech.ik_path(poses)`` (path IK only);
- ``actuation(Q)``: j on the configurations of ``track``, batched;

each against the textbook computation in the same process (:class:`Direct`): Gauss-Newton IK
from the previous sample (loop residuals and the task error from ``pin.framesForwardKinematics``,
frame Jacobians by ``pin.computeFrameJacobian`` for every loop frame and the end-effector, an
SVD pseudo-inverse step), then j from an SVD null space of the loop Jacobian and a
pseudo-inverse. Timings alternate between the two (A B A B ...) and keep the best of
``--repeat``, so that the load of other processes affects both alike; the ratios carry over
between machines, the absolute times do not.

Prints a markdown table (microseconds per sample and the ratio direct / pkmtorque) and the
largest differences of q and j, which must stay below 1e-8 relative (exit status 1 otherwise).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

import pkmtorque as pk
from pkmtorque import studies

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
TOL = 1e-10  # [m, rad] IK tolerance on the max-abs residual, as pkmtorque's
_ROWS = {"x": 0, "y": 1, "z": 2, "rx": 3, "ry": 4, "rz": 5}


class Direct:
    """The textbook per-sample computation for point and frame loops and any task.

    Only the model, the loops' frame ids and types, the end-effector frame id, the task and
    the actuated velocity indices are read from the mechanism; nothing of its machinery runs.
    """

    def __init__(self, mech: pk.Mechanism):
        self.model = mech.model
        self.data = mech.model.createData()
        self.loops = [(lp.type, lp.fid_a, lp.fid_b) for lp in mech.loops]
        if any(kind not in ("point", "frame") for kind, _, _ in self.loops):
            raise ValueError("Direct handles point and frame loops")
        self.ee = mech.ee_fid
        self.rows = [_ROWS[t] for t in mech.task]
        self.full = sum(t.startswith("r") for t in mech.task) == 3
        if not self.full and any(t.startswith("r") for t in mech.task):
            raise ValueError("Direct handles position tasks and full 3-D rotation tasks")
        self.act_v = np.array(mech.actuator_dofs)

    def _loops(self, q: np.ndarray, jacobians: bool):
        omf = self.data.oMf
        res, jac = [], []
        for kind, fa, fb in self.loops:
            ma, mb = omf[fa], omf[fb]
            res.append(mb.translation - ma.translation)
            if kind == "frame":
                r_rel = ma.rotation.T @ mb.rotation
                res.append(pin.log3(r_rel))
            if jacobians:
                ja = pin.computeFrameJacobian(self.model, self.data, q, fa, LWA)
                jb = pin.computeFrameJacobian(self.model, self.data, q, fb, LWA)
                d = jb - ja
                jac.append(d[:3])
                if kind == "frame":
                    jac.append(pin.Jlog3(r_rel) @ mb.rotation.T @ d[3:])
        return res, jac

    def ik(self, target: np.ndarray, q: np.ndarray, max_iter: int = 50) -> np.ndarray:
        """Gauss-Newton on [loop residuals; task error] from q; minimum-norm steps by SVD
        (``lstsq``), applied with pin.integrate."""
        lin = [k for k, r in enumerate(self.rows) if r < 3]
        for _ in range(max_iter):
            pin.framesForwardKinematics(self.model, self.data, q)
            res, _ = self._loops(q, jacobians=False)
            m = self.data.oMf[self.ee]
            err = [m.translation[[self.rows[k] for k in lin]] - target[lin]]
            if self.full:
                r_err = pin.rpy.rpyToMatrix(target[3:]).T @ m.rotation
                err.append(pin.log3(r_err))
            f = np.concatenate(res + err)
            if np.abs(f).max() < TOL:
                return q
            _, jac = self._loops(q, jacobians=True)
            je = pin.computeFrameJacobian(self.model, self.data, q, self.ee, LWA)
            rows = [je[[self.rows[k] for k in lin]]]
            if self.full:
                rows.append(pin.Jlog3(r_err) @ m.rotation.T @ je[3:])
            a = np.vstack(jac + rows)
            q = pin.integrate(self.model, q, -np.linalg.lstsq(a, f, rcond=1e-10)[0])
        raise RuntimeError("direct IK did not converge")

    def j(self, q: np.ndarray) -> np.ndarray:
        """w = j @ tau at q: G = null(J_c) by SVD, j = (G_act (J_e G)^+)^T."""
        pin.framesForwardKinematics(self.model, self.data, q)
        _, jac = self._loops(q, jacobians=True)
        jc = np.vstack(jac)
        _, s, vt = np.linalg.svd(jc)
        rank = int(np.sum(s > 1e-9 * max(1.0, s[0])))
        g = vt[rank:].T
        je = pin.computeFrameJacobian(self.model, self.data, q, self.ee, LWA)[self.rows]
        return (g[self.act_v] @ np.linalg.pinv(je @ g)).T


def alternate(fns: list[Callable[[], object]], repeat: int) -> tuple[list[float], list[object]]:
    """Best wall time [s] of each function over ``repeat`` rounds, the functions taking turns
    within each round; and each one's last result."""
    best, out = [np.inf] * len(fns), [None] * len(fns)
    for _ in range(repeat):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            out[k] = fn()
            best[k] = min(best[k], time.perf_counter() - t0)
    return best, out


def study_poses(mech: pk.Mechanism, n: int) -> np.ndarray:
    spec = studies.study_spec(mech)
    path, _ = studies.make_path(mech, circle=spec.path["circle"], samples=n, hold=spec.hold)
    return np.asarray(path.poses)


def run(name: str, n: int, repeat: int) -> tuple[list[str], float]:
    mech = pk.load(name)
    direct = Direct(mech)
    poses = study_poses(mech, n)

    def direct_path(with_j: bool):
        qs = np.empty((n, mech.nq))
        js = np.empty((n, len(mech.task), mech.n_actuated)) if with_j else None
        q = mech.q0
        for k, pose in enumerate(poses):
            q = qs[k] = direct.ik(pose, q)
            if with_j:
                js[k] = direct.j(q)
        return qs, js

    pk.track(mech, poses[: min(n, 50)])  # warm-up: lazy structures, imports
    (t_track, t_dtrack), (res, (q_d, j_d)) = alternate(
        [lambda: pk.track(mech, poses), lambda: direct_path(True)], repeat
    )
    (t_ik, t_dik), (q_ik, _) = alternate(
        [lambda: mech.ik_path(poses), lambda: direct_path(False)], repeat
    )
    (t_act, t_dact), (act, j_dq) = alternate(
        [lambda: mech.actuation(res.q), lambda: np.array([direct.j(q) for q in res.q])], repeat
    )
    scale = float(np.abs(j_d).max())
    gap = max(
        float(np.abs(res.j - j_d).max()) / scale,
        float(np.abs(act.j - j_dq).max()) / scale,
        max(float(np.linalg.norm(pin.difference(mech.model, a, b))) for a, b in zip(res.q, q_d)),
        max(float(np.linalg.norm(pin.difference(mech.model, a, b))) for a, b in zip(q_ik, q_d)),
    )
    us = 1e6 / n
    rows = [
        f"| {name} | {n} | track | {t_track * us:.1f} | {t_dtrack * us:.1f} | "
        f"{t_dtrack / t_track:.1f}x |",
        f"| {name} | {n} | ik_path | {t_ik * us:.1f} | {t_dik * us:.1f} | {t_dik / t_ik:.1f}x |",
        f"| {name} | {n} | actuation(Q) | {t_act * us:.1f} | {t_dact * us:.1f} | "
        f"{t_dact / t_act:.1f}x |",
    ]
    return rows, gap


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mechanisms", default="stewart8,delta4,dual_ur5")
    parser.add_argument("--samples", default="200,500,2000", help="path lengths")
    parser.add_argument("--repeat", type=int, default=3, help="rounds, best kept (3)")
    args = parser.parse_args(argv)
    print(f"best of {args.repeat} alternating rounds\n")
    print("| mechanism | N | workload | pkmtorque [us/sample] | direct [us/sample] | ratio |")
    print("| --- | ---: | --- | ---: | ---: | ---: |")
    worst = 0.0
    for name in args.mechanisms.split(","):
        for n in (int(x) for x in args.samples.split(",")):
            rows, gap = run(name, n, args.repeat)
            worst = max(worst, gap)
            print("\n".join(rows), flush=True)
    print(f"\nlargest difference (j relative, q [rad, m]): {worst:.2e}")
    if worst > 1e-8:
        print(
            "FAIL: pkmtorque and the direct computation differ by more than 1e-8", file=sys.stderr
        )
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
