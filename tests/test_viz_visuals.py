"""pkmtorque.viz.visuals: the URDF's visuals, mesh files found (or missing) and read."""

from __future__ import annotations

import re
import shutil
import warnings

import numpy as np
import pinocchio as pin
import pytest

from pkmtorque import viz
from pkmtorque.errors import InputError
from pkmtorque.mechanism import Mechanism
from viz_helpers import (
    BARE_URDF,
    FIVEBAR_URDF,
    geometry,
    load_bare,
    load_fivebar,
    scene_objects,
)


@pytest.fixture(scope="module")
def bare(tmp_path_factory):
    return load_bare(tmp_path_factory.mktemp("bare"))


def test_urdf_visuals_of_the_2rrr(rrr2):
    vis = viz.urdf_visuals(rrr2.spec.model_file)
    assert set(vis) == {"base", "arm_l", "fore_l", "bar", "arm_r", "fore_r"}
    assert [v.kind for v in vis["base"]] == ["cylinder", "cylinder"]
    assert vis["bar"][0].size == (0.004, 0.15)
    assert np.allclose(vis["bar"][0].rgba, (0.8, 0.15, 0.15, 1))
    objs = scene_objects(viz.Scene(rrr2).draw())
    cyl = [geometry(o)["height"] for p, o in objs.items() if "/visual_" in p]
    assert sorted(cyl) == pytest.approx([0.006, 0.006, 0.15, 0.2, 0.2, 0.2, 0.2])
    # links with visuals get no skeleton
    assert not any("/link_" in p for p in objs)


def test_package_meshes_of_the_peer_5bar():
    vis = viz.urdf_visuals(FIVEBAR_URDF)
    meshes = {link: v[0].mesh for link, v in vis.items()}
    assert set(meshes) == {"built", "rod", "rod_2", "rod_3", "end_rod"}
    folder = FIVEBAR_URDF.parent.resolve()
    assert all(m.parent.resolve() == folder and m.suffix == ".stl" for m in meshes.values())
    mech, urdf = load_fivebar()
    scene = viz.Scene(mech, urdf=urdf).draw()
    stl = [p for p, o in scene_objects(scene).items() if geometry(o).get("format") == "stl"]
    assert len(stl) == 5


def test_resolve_mesh_forms(tmp_path, monkeypatch):
    urdf = tmp_path / "robot" / "urdf" / "r.urdf"
    (tmp_path / "robot" / "meshes").mkdir(parents=True)
    urdf.parent.mkdir()
    urdf.write_text("<robot name='r'/>")
    here = urdf.parent / "here.stl"
    here.write_bytes(b"solid x\nendsolid x\n")
    mesh = tmp_path / "robot" / "meshes" / "m.stl"
    mesh.write_bytes(b"solid x\nendsolid x\n")
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    assert viz.resolve_mesh("package:///here.stl", urdf) == here
    assert viz.resolve_mesh("here.stl", urdf) == here
    assert viz.resolve_mesh(f"file://{mesh}", urdf) == mesh
    assert viz.resolve_mesh(str(mesh), urdf) == mesh
    # package://NAME/...: a folder of packages, a folder named NAME, the URDF's own package
    assert viz.resolve_mesh("package://robot/meshes/m.stl", urdf, [tmp_path]) == mesh
    assert viz.resolve_mesh("package://robot/meshes/m.stl", urdf, [tmp_path / "robot"]) == mesh
    assert viz.resolve_mesh("package://robot/meshes/m.stl", urdf) == mesh
    with pytest.raises(InputError, match=r"mesh 'package://nope/x.stl' not found") as exc:
        viz.resolve_mesh("package://nope/x.stl", urdf, [tmp_path])
    assert exc.value.key == "package_dirs" and "--" not in str(exc.value)


def test_example_robot_data_meshes_resolve():
    shares = viz.package_search_dirs()
    erd = [s / "example-robot-data" for s in shares if (s / "example-robot-data").is_dir()]
    if not erd:
        pytest.skip("example-robot-data is not installed")
    panda = erd[0] / "robots" / "panda_description" / "urdf" / "panda.urdf"
    got = viz.resolve_mesh(
        "package://example-robot-data/robots/panda_description/meshes/visual/link0.dae", panda
    )
    assert got.is_file() and got.name == "link0.dae"


def test_missing_mesh_warns_and_draws_a_skeleton(tmp_path):
    urdf = tmp_path / "robot.urdf"
    shutil.copy(FIVEBAR_URDF, urdf)
    for name in ("built.stl", "end_rod.stl"):  # rod.stl is missing
        shutil.copy(FIVEBAR_URDF.parent / name, tmp_path / name)
    model = pin.buildModelFromUrdf(str(urdf))
    mech = Mechanism(model, [], ["mot1", "mot2"], name="5bar")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = viz.Scene(mech, urdf=urdf)
    msgs = [str(w.message) for w in caught if issubclass(w.category, viz.VizWarning)]
    assert len(msgs) == 3 and all("mesh 'package:///rod.stl' not found" in m for m in msgs)
    assert {re.search(r"link '(\w+)'", m).group(1) for m in msgs} == {"rod", "rod_2", "rod_3"}
    objs = scene_objects(scene.draw())
    assert sum("/visual_" in p for p in objs) == 2
    # the rods lost their meshes: their joints are drawn as skeleton links
    assert any(p.startswith("meshcat/pkmtorque/mech/01_mot1/link_") for p in objs)
    with pytest.raises(InputError, match="rod.stl"):
        viz.Scene(mech, urdf=urdf, strict_meshes=True)


def test_unreadable_mesh_warns(tmp_path, bare):
    urdf = tmp_path / "m.urdf"
    urdf.write_text(
        BARE_URDF.replace(
            '<link name="a1"/>',
            '<link name="a1"><visual><geometry><mesh filename="bad.xyz"/></geometry></visual>'
            "</link>",
        )
    )
    (tmp_path / "bad.xyz").write_text("not a mesh")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = viz.Scene(bare, urdf=urdf).draw()
    assert any(
        issubclass(w.category, viz.VizWarning) and "cannot read" in str(w.message) for w in caught
    )
    assert not any("/visual_" in p for p in scene_objects(scene))
