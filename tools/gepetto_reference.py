"""Measure Gepetto's own loader on its example-parallel-robots: the reference of the tests.

Runs Gepetto's ``completeRobotLoader`` (example-parallel-robots, ``loader_tools.py``, fixed
base: ``freeflyer=False``) on every ``robots/**/robot.yaml`` of a checkout of
Gepetto/example-parallel-robots, mounts each robot from the neutral configuration with
Gepetto's ``closedLoopMountProximal`` (toolbox-parallel-robots, ``mounting.py``; its KKT solve
written out in numpy because Pinocchio 4.1 renamed the classes it uses), and records, for each
robot Gepetto's loader builds: nq, nv, the joint names, the constraint rank and the mobility
(nv - rank of Pinocchio's constraint Jacobian, relative tolerance 1e-9) at the mounted
configuration, and whether the mount closed the loops (residual below 1e-8). For robots whose
proximal mount fails, the mobility is taken at a configuration closed by a damped Gauss-Newton
on the same constraints, where that converges.

Usage (not part of the test suite: it needs Gepetto's code)::

    pip download --no-deps toolbox-parallel-robots && unzip toolbox_parallel_robots-*.whl -d TPR
    python tools/gepetto_reference.py CHECKOUT TPR \\
        > tests/data/example-parallel-robots/gepetto_reference.json

Gepetto's modules import casadi and qpsolvers at import time; neither is used here, so they
are stubbed. Its ``RobotWrapper`` geometry is replaced by empty geometry models (meshes do
not change the kinematics, and Pinocchio 4.1 crashes reducing the converted geometry).
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
import types
from pathlib import Path

import numpy as np

ABOUT = (
    "Gepetto's own loader (completeRobotLoader, fixed base) on example-parallel-robots commit "
    "52e64b31c2ef122feffa571b78134d4529f9050a, with Pinocchio 4.1.0 and toolbox-parallel-robots "
    "1.2.0, measured by tools/gepetto_reference.py: mounted = Gepetto's closedLoopMountProximal "
    "from neutral closed the loops; closed = the loops are closed at the configuration measured "
    "(the proximal mount's, else a Gauss-Newton one); mobility = nv - rank of Pinocchio's "
    "constraint Jacobian there (relative tolerance 1e-9)."
)


def _stub_imports(tpr: Path, checkout: Path):
    sys.modules["casadi"] = types.ModuleType("casadi")
    qp = types.ModuleType("qpsolvers")
    qp.solve_qp = None
    sys.modules["qpsolvers"] = qp
    import pinocchio as pin

    stub = types.ModuleType("pinocchio.casadi")
    sys.modules["pinocchio.casadi"] = stub
    pin.casadi = stub
    sys.path[:0] = [str(tpr), str(checkout)]
    from example_parallel_robots import loader_tools

    class _Robot:
        @staticmethod
        def BuildFromURDF(path, package_dir, root_joint=None):  # noqa: N802 - Gepetto's name
            robot = types.SimpleNamespace()
            robot.model = (
                pin.buildModelFromUrdf(path)
                if root_joint is None
                else pin.buildModelFromUrdf(path, root_joint)
            )
            robot.visual_model = pin.GeometryModel()
            robot.collision_model = pin.GeometryModel()
            return robot

    loader_tools.RobotWrapper = _Robot
    return pin, loader_tools.completeRobotLoader


def _residual(pin, model, data, cms, cds, q):
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    res, jac = [], []
    for cm, cd in zip(cms, cds):
        cm.calc(model, data, cd)
        if cm.type == pin.ContactType.CONTACT_3D:
            res.append(cd.c1Mc2.translation)
        else:
            res.append(pin.log6(cd.c1Mc2).np)
        jac.append(pin.getConstraintJacobian(model, data, cm, cd))
    return np.concatenate(res), np.vstack(jac)


def _proximal(pin, model, data, cms, cds, q, max_it=100, rho=1e-10, mu=1e-4):
    """Gepetto's closedLoopMountProximal (toolbox-parallel-robots 1.2.0)."""
    dims = [3 if cm.type == pin.ContactType.CONTACT_3D else 6 for cm in cms]
    y = np.ones(sum(dims))
    primal = np.inf
    for _ in range(max_it):
        pin.computeJointJacobians(model, data, q)
        pin.framesForwardKinematics(model, data, q)
        for cm, cd in zip(cms, cds):
            cm.calc(model, data, cd)
        value = np.concatenate([pin.log(cd.c1Mc2).np[:n] for cd, n in zip(cds, dims)])
        jac = np.vstack(
            [pin.getConstraintJacobian(model, data, cm, cd) for cm, cd in zip(cms, cds)]
        )
        primal = np.linalg.norm(value, np.inf)
        if primal < 1e-12 and np.linalg.norm(jac.T @ (value + y), np.inf) < 1e-12:
            break
        rhs = np.concatenate([-value - y * mu, np.zeros(model.nv)])
        kkt = np.block([[-mu * np.eye(len(y)), jac], [jac.T, rho * np.eye(model.nv)]])
        dz = np.linalg.solve(kkt, rhs)
        q = pin.integrate(model, q, -dz[len(y) :])
        y = dz[: len(y)]
    return q, float(primal)


def _gauss_newton(pin, model, data, cms, cds, q, iters=200):
    for _ in range(iters):
        r, jac = _residual(pin, model, data, cms, cds, q)
        if np.abs(r).max(initial=0) < 1e-11:
            break
        dq = np.linalg.lstsq(jac, r, rcond=1e-10)[0]
        best = None
        for sign in (-1.0, 1.0):
            for t in (1.0, 0.5, 0.25, 0.1, 0.03):
                qn = pin.integrate(model, q, sign * t * dq)
                rn = np.linalg.norm(_residual(pin, model, data, cms, cds, qn)[0])
                if best is None or rn < best[0]:
                    best = (rn, qn)
                if rn < np.linalg.norm(r):
                    break
        q = best[1]
    return q


def main(checkout: str, tpr: str) -> None:
    checkout, tpr = Path(checkout), Path(tpr)
    pin, load = _stub_imports(tpr, checkout)
    out = {}
    for yml in sorted((checkout / "robots").glob("**/robot.yaml")):
        name = str(yml.parent.relative_to(checkout / "robots"))
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                model, cms, _, _, _ = load(str(yml.parent), "robot.urdf", "robot.yaml", False)
        except Exception as exc:  # noqa: BLE001 - Gepetto's loader raises what it raises
            out[name] = {"loads": False, "error": f"{type(exc).__name__}: {exc}"[:200]}
            continue
        data = model.createData()
        cds = [cm.createData() for cm in cms]
        q, primal = _proximal(pin, model, data, cms, cds, pin.neutral(model))
        mounted = primal < 1e-8
        if not mounted:
            q = _gauss_newton(pin, model, data, cms, cds, pin.neutral(model))
        r, jac = _residual(pin, model, data, cms, cds, q)
        s = np.linalg.svd(jac, compute_uv=False)
        rank = int(np.sum(s > 1e-9 * max(1.0, s.max(initial=0))))
        out[name] = {
            "loads": True,
            "mounted": bool(mounted),
            "closed": bool(np.abs(r).max(initial=0) < 1e-8),
            "nq": model.nq,
            "nv": model.nv,
            "constraints": int(jac.shape[0]),
            "constraint_rank": rank,
            "mobility": model.nv - rank,
            "joints": list(model.names[1:]),
        }
    json.dump({"_about": ABOUT, "robots": out}, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main(*sys.argv[1:3])
