"""Two UR5 arms carrying a 5 kg box around a circle in 2 s: weights, inertia, duty, loop forces.

Run: ``python examples/dual_arm_dynamics.py``. The bundled dual UR5 (the arms' inertials from
example-robot-data, the box 5 kg) carries its box once around a horizontal circle of radius
5 cm at the seed height in 2 s; the box touches nothing (zero external wrench). The path is
timed (``pk.track(mech, poses, times=t)``: loop-consistent velocities and accelerations,
periodic), the actuators must deliver ``mech.required_wrench(q, v, a, w)`` (weights and
inertia), and every distribution method holds it unchanged. For min-norm and min-max it
prints the peak joint torque with the weights alone (static) and with the inertia too
(dynamic), the duty figures of every joint (RMS torque [N·m], peak speed [rad/s], peak power
[W], positive work per cycle [J]), the copper-loss proxy (∫ tau² dt summed over the joints)
and the peak force and moment each weld transmits [N, N·m]; then what the numbers say about
the claim that min-max saves energy.
"""

from __future__ import annotations

import numpy as np

import pkmtorque as pk
from pkmtorque import dynamics

PERIOD = 2.0  # [s] one turn of the circle
RADIUS = 0.05  # [m]
SAMPLES = 200
METHODS = ("minnorm", "minmax")


def main() -> None:
    mech = pk.load("dual_ur5")
    box = mech.model.inertias[mech.model.getJointId("box_joint")].mass
    arms = sum(mech.model.inertias[j].mass for j in range(1, mech.model.njoints)) - box
    print(f"{mech.name}: box {box:g} kg, arms {arms:.2f} kg, gravity {mech.gravity} m/s²")

    k = np.arange(SAMPLES)
    th = 2 * np.pi * k / SAMPLES
    poses = np.tile(mech.pose(mech.q0), (SAMPLES, 1))  # x y z [m], roll pitch yaw [rad]
    poses[:, 0] += RADIUS * np.cos(th)
    poses[:, 1] += RADIUS * np.sin(th)
    path = pk.track(mech, poses, times=k * PERIOD / SAMPLES)  # t, v, a: a periodic path
    omega = 2 * np.pi / PERIOD  # [rad/s] along the circle
    print(
        f"circle of {RADIUS * 100:g} cm in {path.period:g} s, {SAMPLES} samples: box speed "
        f"{RADIUS * omega:.3f} m/s, centripetal {RADIUS * omega**2:.3f} m/s²"
    )

    w = np.zeros(6)  # the wrench the box exerts on its surroundings [N, N·m]: none
    static = mech.required_wrench(path.q, wrench=w)  # the weights
    dynamic = mech.required_wrench(path.q, path.v, path.a, w)  # weights and inertia
    print(
        f"the arms deliver up to |fz| = {np.abs(static[:, 2]).max():.1f} N static, "
        f"|fx|, |fy| up to {np.abs(dynamic[:, :2]).max():.2f} N of inertia"
    )

    grid = dynamics.TimeGrid(path.t, path.period)
    speed = path.v[:, mech.actuator_dofs]  # joint speeds [rad/s]
    rows = {}
    print()
    print(
        "| method | static peak [N·m] | dynamic peak [N·m] | largest RMS [N·m] | peak power [W] "
        "| positive work [J] | net work [J] | copper proxy [N²·m²·s] | weld force [N] "
        "| weld moment [N·m] |"
    )
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for method in METHODS:
        tau_s = pk.distribute(path.j, static, method).tau
        d = pk.distribute(path.j, dynamic, method)
        duty = dynamics.duty(d.tau, speed, grid, mech.actuated)
        forces = dynamics.internal_forces(mech, path.q, d.tau, path.v, path.a, w)
        assert not forces.check() and not duty.check()
        rows[method] = duty
        print(
            f"| {method} | {np.abs(tau_s).max():.2f} | {d.max_abs.max():.2f} | "
            f"{duty.rms.max():.2f} | {duty.peak_power.max():.2f} | {duty.total_energy:.2f} | "
            f"{duty.net_work.sum():.1e} | {duty.total_copper:.0f} | "
            f"{forces.force_norm.max():.1f} | {forces.moment_norm.max():.1f} |"
        )
    for method in METHODS:
        duty = rows[method]
        print(f"\n{method}, per joint (left arm first):")
        print("| joint | peak [N·m] | RMS [N·m] | peak speed [rad/s] | peak power [W] | work [J] |")
        print("|---|---:|---:|---:|---:|---:|")
        for i, name in enumerate(mech.actuated):
            print(
                f"| {name} | {duty.peak[i]:.2f} | {duty.rms[i]:.2f} | {duty.peak_speed[i]:.3f} "
                f"| {duty.peak_power[i]:.2f} | {duty.energy[i]:.2f} |"
            )

    mm, mn = rows["minmax"], rows["minnorm"]
    print(
        f"\nenergy: min-max spends {mm.total_energy:.1f} J of positive work per cycle against "
        f"{mn.total_energy:.1f} J for min-norm ({100 * mm.total_energy / mn.total_energy:.0f} %),"
        f" copper proxy {100 * mm.total_copper / mn.total_copper:.0f} % of min-norm's; the net "
        "work is the same (zero on a closed horizontal circle): min-max lowers the peak "
        f"({mm.peak.max():.2f} against {mn.peak.max():.2f} N·m) by loading every joint up to "
        "it, and the joints then push against each other: it does not save energy here."
    )


if __name__ == "__main__":
    main()
