"""Two Franka Pandas holding one box, composed in the YAML alone: j, mobility, load sharing.

Run: ``python examples/dual_panda.py [--html PAGE]``. The bundled ``dual_panda`` composes two
copies of example-robot-data's ``panda.urdf`` (found by its ``package://`` URL, names
prefixed ``l_`` and ``r_``) and a floating box, locks each arm's joint 3 and the fingers, and
welds each hand to the box. Prints the mobility report, the actuation matrix at the seed
(w = j @ tau: rows the wrench fx fy fz [N], mx my mz [N·m] on the box about its centre,
columns the 12 joint torques [N·m], left arm first), the torques of both arms for a vertical
load at the symmetric seed (equal by symmetry), and the peak joint torque along the YAML's
``study`` circle for every distribution method, beside the Panda's rated torques. With
``--html PAGE`` it also writes the viewer page of the seed with the min-max torques and the
load (drawn with the Pandas' light collision meshes, so that the page stays small).
"""

from __future__ import annotations

import argparse
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

import pkmtorque as pk
from pkmtorque import studies
from pkmtorque.spec import compose_urdf

YAML = Path(__file__).resolve().parents[1] / "urdf" / "dual_panda.yaml"


def light_urdf(mech: pk.Mechanism, folder: Path) -> Path:
    """The composed URDF (prefixed names), each visual mesh replaced by the link's collision
    mesh where the arm has one (a few kB of STL instead of MB of COLLADA)."""
    robot = ET.fromstring(compose_urdf(mech.spec).xml)
    for link in robot.iter("link"):
        light = [m.get("filename") for m in link.findall("collision/geometry/mesh")]
        for k, mesh in enumerate(link.findall("visual/geometry/mesh")):
            if k < len(light):
                mesh.set("filename", light[k])
    path = folder / "dual_panda.urdf"
    path.write_text(ET.tostring(robot, encoding="unicode"))
    return path


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--html", metavar="PAGE", help="write the viewer page of the seed")
    args = parser.parse_args(argv)
    mech = pk.load(YAML)
    np.set_printoptions(precision=3, suppress=True, linewidth=140)
    an = mech.analysis
    print(
        f"{mech.name}: mobility {mech.mobility} (nv {mech.nv} - loop rank "
        f"{an.constraint_rank}), idle {mech.idle}, dof {mech.dof}, actuators "
        f"{mech.n_actuated}, redundancy {mech.redundancy}; locked: "
        f"{', '.join(mech.spec.locked)}"
    )
    j = mech.actuation_matrix(mech.q0)
    rows, cols = " ".join(mech.wrench_components), " ".join(mech.actuated)
    print(f"j at the seed (rows {rows}; columns {cols})")
    print(j)

    lower, upper = mech.bounds()  # the Panda's rated torques [N·m]
    w_sym = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 0.0])  # 2 kg hanging from the box [N]
    print(f"symmetric load {w_sym}: joint torques [N·m] (joints 1 2 4 5 6 7)")
    print("| method | left arm | right arm | within the rated torques |")
    print("| --- | --- | --- | --- |")
    for method in ("minnorm", "minmax"):
        d = pk.distribute(j, w_sym, method, lower=lower, upper=upper)
        ok = bool(np.all((d.tau >= lower) & (d.tau <= upper)))
        print(f"| {method} | {np.round(d.tau[:6], 3)} | {np.round(d.tau[6:], 3)} | {ok} |")

    study = studies.run_case(mech).study  # the YAML's study: path, wrench, samples
    print(f"study: {study.info.get('description', '')}")
    print("| method | peak joint torque [N·m] | peak left [N·m] | peak right [N·m] |")
    print("| --- | ---: | ---: | ---: |")
    for method, peaks in study.peaks.items():  # (12,) per-joint peaks [N·m]
        print(f"| {method} | {peaks.max():.3f} | {peaks[:6].max():.3f} | {peaks[6:].max():.3f} |")

    if args.html:
        from pkmtorque import viz

        tau = pk.distribute(j, w_sym).tau
        with tempfile.TemporaryDirectory() as tmp:
            urdf = light_urdf(mech, Path(tmp))
            page = viz.export_html(mech, mech.q0, args.html, tau=tau, wrench=w_sym, urdf=urdf)
        print(f"viewer page: {page} ({page.stat().st_size / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
