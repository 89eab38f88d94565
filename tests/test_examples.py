"""Every example script runs and prints the table it promises."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

EXPECT = {
    "case_2rrr.py": ["minmax", "minnorm", "nonredundant"],
    "case_3rrr.py": ["minmax", "minnorm"],
    "case_4rrr.py": ["minmax", "minnorm"],
    "stewart8.py": ["Plucker", "minmax", "minnorm"],
    "delta4.py": ["idle", "minmax", "minnorm"],
    "dual_arm.py": ["minmax", "minnorm", "left"],
    "dual_panda.py": ["minmax", "minnorm", "locked: l_panda_joint3", "mobility 6"],
    "dual_arm_dynamics.py": ["static peak", "minmax", "positive work", "weld force", "energy"],
}


def test_every_example_is_listed():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECT)


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_example_runs(name):
    res = subprocess.run(
        [sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr
    for word in EXPECT[name]:
        assert word in res.stdout, f"{name}: '{word}' not in its output"


def test_dual_panda_writes_a_small_viewer_page(tmp_path):
    page = tmp_path / "dual_panda.html"
    res = subprocess.run(
        [sys.executable, str(EXAMPLES / "dual_panda.py"), "--html", str(page)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode == 0, res.stderr
    assert "viewer page:" in res.stdout
    # the arms' collision meshes are on the page: it outweighs the skeleton-only page of
    # the same mechanism (given a URDF without visuals), and stays below the page drawn
    # from the parts' own visual meshes (simplified COLLADA; unsimplified, 29 MB)
    import pkmtorque as pk
    from pkmtorque import viz

    mech = pk.load("dual_panda")
    bare = tmp_path / "bare.urdf"
    bare.write_text('<robot name="bare"><link name="nothing"/></robot>')
    skeleton = viz.export_html(mech, mech.q0, tmp_path / "skeleton.html", urdf=bare)
    visual = viz.export_html(mech, mech.q0, tmp_path / "visual.html")
    assert page.stat().st_size - skeleton.stat().st_size > 0.2e6
    assert page.stat().st_size < visual.stat().st_size < 6e6
