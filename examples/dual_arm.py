"""Two UR5 arms holding one box: j, mobility, and how the arms share the load.

Run: ``python examples/dual_arm.py``. Prints the actuation matrix at the seed (w = j @ tau:
rows the wrench fx fy fz [N], mx my mz [N·m] on the box about its centre, columns the 12
joint torques [N·m], left arm first), the mobility report, the torques of both arms for a
vertical load at the symmetric seed (equal by symmetry), then the peak joint torque along the
YAML's ``study`` circle for every distribution method (min-norm, min-max, and non-redundant:
the left arm alone, the right arm limp). Statics of the external wrench only, as in the
paper: examples/dual_arm_dynamics.py adds the weights of the arms and the box and the inertia.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import pkmtorque as pk
from pkmtorque import studies

YAML = Path(__file__).resolve().parents[1] / "urdf" / "dual_ur5.yaml"


def main() -> None:
    mech = pk.load(YAML)
    np.set_printoptions(precision=3, suppress=True, linewidth=140)
    j = mech.actuation_matrix(mech.q0)
    print(
        f"{mech.name}: j at the seed (rows {' '.join(mech.wrench_components)}; "
        f"columns {' '.join(mech.actuated)})"
    )
    print(j)
    an = mech.analysis
    print(
        f"mobility {mech.mobility} (nv {mech.nv} - loop rank {an.constraint_rank}), "
        f"idle {mech.idle}, dof {mech.dof}, actuators {mech.n_actuated}, "
        f"redundancy {mech.redundancy}"
    )

    w_sym = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 0.0])  # 2 kg hanging from the box [N]
    print(f"symmetric load {w_sym}: joint torques [N·m] (shoulder pan ... wrist 3)")
    print("| method | left arm | right arm |")
    print("| --- | --- | --- |")
    for method in ("minnorm", "minmax"):
        tau = pk.distribute(j, w_sym, method).tau  # [N·m]
        print(f"| {method} | {np.round(tau[:6], 3)} | {np.round(tau[6:], 3)} |")

    study = studies.run_case(mech).study  # the YAML's study: path, wrench, samples
    print(f"study: {study.info.get('description', '')}")
    print(f"wrench {study.wrench} ({', '.join(study.wrench_components)})")
    print("| method | peak joint torque [N·m] | peak left [N·m] | peak right [N·m] |")
    print("| --- | ---: | ---: | ---: |")
    for method, peaks in study.peaks.items():  # (12,) per-joint peaks [N·m]
        print(f"| {method} | {peaks.max():.3f} | {peaks[:6].max():.3f} | {peaks[6:].max():.3f} |")


if __name__ == "__main__":
    main()
