"""``pkmtorque show``: exit codes, the page it writes, the live viewer it starts and stops."""

from __future__ import annotations

import re

import pytest

from conftest import URDF, write_mechanism
from pkmtorque import viz
from pkmtorque.cli import main

MESHED_URDF = """<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="a1">
    <visual><geometry><mesh filename="package:///missing.stl"/></geometry></visual>
  </link>
  <link name="a2"/>
  <joint name="q1" type="revolute">
    <parent link="base"/><child link="a1"/><origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="q2" type="revolute">
    <parent link="a1"/><child link="a2"/><origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
</robot>
"""
MESHED_SPEC = {
    "name": "two-link arm",
    "actuated": ["q1", "q2"],
    "frames": [{"name": "tip", "parent": "a2", "xyz": [0.2, 0, 0]}],
    "end_effector": {"frame": "tip", "task": ["x", "y"]},
    "seed": {"q1": 0.3, "q2": 0.5},
}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def has_distribution() -> bool:
    try:
        from pkmtorque.distribution import distribute  # noqa: F401
    except ImportError:
        return False
    return True


def test_without_html_or_open_says_what_to_do(capsys):
    code, out, err = run(capsys, "show", "2rrr")
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "--html FILE" in lines[0] and "--open" in lines[0]


@pytest.mark.parametrize(
    "pose, what",
    [
        ("0.075,0.25", "expected 3 values"),
        ("a,b,c", "comma-separated numbers"),
        ("0.075,nan,0", "NaN"),
    ],
)
def test_bad_pose_is_exit_2(capsys, tmp_path, pose, what):
    out_file = tmp_path / "x.html"
    code, _, err = run(capsys, "show", "2rrr", "--pose", pose, "--html", str(out_file))
    assert code == 2 and what in err and not out_file.exists()


def test_bad_inputs_are_exit_2(capsys, tmp_path):
    page = str(tmp_path / "x.html")
    assert run(capsys, "show", "no-such-mech", "--html", page)[0] == 2
    assert run(capsys, "show", "2rrr", "--wrench=1,2", "--html", page)[0] == 2
    assert run(capsys, "show", "2rrr", "--plane-normal", "0,0,0", "--html", page)[0] == 2
    assert (
        run(capsys, "show", "2rrr", "--package-dir", str(tmp_path / "nope"), "--html", page)[0] == 2
    )
    code, _, err = run(capsys, "show", "2rrr", "--html", str(tmp_path / "no" / "x.html"))
    assert code == 2 and "does not exist" in err
    # an unreachable pose is a failure of a valid request
    assert run(capsys, "show", "2rrr", "--pose", "5,5,0", "--html", page)[0] == 1


def test_html_page(capsys, tmp_path):
    page = tmp_path / "seed.html"
    code, out, _ = run(capsys, "show", str(URDF / "2rrr.yaml"), "--html", str(page))
    assert code == 0 and f"wrote {page}" in out
    html = page.read_text(encoding="utf-8")
    assert "MeshCat.Viewer" in html and "pkm-overlay" not in html
    assert not re.search(r"<script[^>]*\bsrc\s*=", html, re.I)


@pytest.mark.skipif(not has_distribution(), reason="pkmtorque.distribution not built yet")
def test_wrench_colours_the_actuators(capsys, tmp_path):
    page = tmp_path / "w.html"
    code, out, _ = run(
        capsys, "show", "2rrr", "--pose", "0.075,0.25,0", "--wrench=-1,-1,0", "--html", str(page)
    )
    assert code == 0
    assert re.search(r"A = [-0-9.e]+, E = .*max \|tau\| = ", out)
    html = page.read_text(encoding="utf-8")
    assert "pkm-overlay" in html and '"taus"' in html
    assert (
        run(capsys, "show", "2rrr", "--wrench=-1,-1,0", "--method", "nope", "--html", str(page))[0]
        == 2
    )


def test_missing_mesh_is_a_warning(capsys, tmp_path):
    mech = write_mechanism(tmp_path, MESHED_URDF, MESHED_SPEC, "arm")
    page = tmp_path / "arm.html"
    code, out, err = run(capsys, "show", str(mech), "--html", str(page))
    assert code == 0 and page.is_file()
    assert re.search(r"^warning: .*mesh 'package:///missing.stl' not found", err, re.M)
    # the option that fixes it is named, not the library's parameter
    assert re.search(r"^warning: .*--package-dir: mesh .* -- link '\w+' is drawn", err, re.M)
    assert "package_dirs" not in err


def test_open_no_wait_starts_and_stops_the_viewer(capsys, monkeypatch):
    started, original = [], viz.serve

    def serve(*args, **kw):
        started.append(original(*args, **kw))
        return started[-1]

    monkeypatch.setattr(viz, "serve", serve)
    code, out, _ = run(capsys, "show", "2rrr", "--open", "--no-wait")
    assert code == 0
    assert re.search(r"^meshcat viewer: http://127\.0\.0\.1:\d+/static/$", out, re.M)
    assert len(started) == 1 and not started[0].running  # stopped again


def test_html_never_overwrites_the_mechanism_files(capsys, tmp_path):
    yml = write_mechanism(tmp_path, (URDF / "2rrr.urdf").read_text(), {})
    # a spec copied from the bundled one, with the URDF beside it
    import yaml

    spec = yaml.safe_load((URDF / "2rrr.yaml").read_text())
    spec["urdf"] = "mech.urdf"
    yml.write_text(yaml.safe_dump(spec, sort_keys=False))
    urdf = tmp_path / "mech.urdf"
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    for target in (urdf, yml):
        code, out, err = run(capsys, "show", str(yml), "--html", str(target))
        assert code == 2 and "--html" in err and "input" in err
        assert len(err.strip().splitlines()) == 1 and out == ""
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    code, _, err = run(capsys, "show", str(yml), "--html", "")
    assert code == 2 and "empty file name" in err


@pytest.mark.skipif(not has_distribution(), reason="pkmtorque.distribution not built yet")
def test_method_errors_name_the_option(capsys, tmp_path):
    page = tmp_path / "s.html"
    code, _, err = run(
        capsys,
        "show",
        "stewart8",
        "--wrench=0,0,-1,0,0,0",
        "--method",
        "nullspace",
        "--html",
        str(page),
    )
    # the distribution's own message (naming the API's method='minmax'): the CLI restates
    # errors from their fields only, never by editing a message
    assert code == 2 and "nullspace" in err and "minmax" in err
    assert len(err.strip().splitlines()) == 1
    code, _, err = run(
        capsys, "show", "2rrr", "--wrench=-1,-1,0", "--method", "foo", "--html", str(page)
    )
    assert code == 2 and "--method: unknown method 'foo'" in err
    assert not page.exists()
