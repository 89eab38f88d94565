"""pkmtorque.studies.path_study: run_path, PathStudy, check_methods."""

from __future__ import annotations

import copy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pkmtorque as pk
from pkmtorque import paths, studies
from pkmtorque.distribution import distribute
from pkmtorque.errors import InputError, NameNotFound, SingularityError

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def mech2():
    return pk.load("2rrr")


def test_nullspace_equals_minmax_for_r1(mech2):
    path, info = studies.make_path(mech2, circle=[0.28, 0.29, 0.01], samples=48, hold={"rz": 0.0})
    st = studies.run_path(mech2, path, [-1, -1, 0], ["nullspace", "minmax"], info=info)
    assert st.max_abs["nullspace"] == pytest.approx(st.max_abs["minmax"], rel=1e-9)
    np.testing.assert_allclose(
        np.abs(st.tau["nullspace"]).max(axis=1), np.abs(st.tau["minmax"]).max(axis=1), rtol=1e-9
    )


def test_run_path_with_poses_and_per_sample_wrench(mech2):
    poses = paths.circle([0.075, 0.25], 0.02, 30, mech2.task, hold={"rz": 0.0}).poses
    w = np.tile([-1.0, -1.0, 0.0], (30, 1))
    w[:, 2] = np.linspace(0, 0.01, 30)
    st = studies.run_path(mech2, poses, w, "minnorm,minmax")
    assert st.methods == ("minnorm", "minmax")
    assert st.tau["minmax"].shape == (30, 4) and st.j.shape == (30, 3, 4)
    assert st.abscissa_label == "sample"
    for k in (0, 29):
        d = distribute(st.j[k], w[k], "minmax")
        assert np.abs(st.tau["minmax"][k]).max() == pytest.approx(d.max_abs, rel=1e-12)
    assert st.peaks["minmax"].max() == st.max_abs["minmax"]
    k = st.peak_sample["minmax"]
    assert np.abs(st.tau["minmax"][k]).max() == st.max_abs["minmax"]


def test_run_path_progress_callback(mech2):
    calls = []
    path, info = studies.make_path(mech2, circle=[0.075, 0.25, 0.02], samples=250)
    studies.run_path(mech2, path, [-1, -1, 0], progress=lambda *a: calls.append(a))
    ik = [c for c in calls if c[0] == "path IK"]
    assert ik[-1][1:] == (250, 250) and len(ik) >= 2  # chunked, monotone
    assert [c[1] for c in ik] == sorted(c[1] for c in ik)
    assert [c for c in calls if c[0] == "distribution"][-1][1:] == (3, 3)


def test_nonredundant_left_out_where_undefined(mech2, monkeypatch):
    import pkmtorque.distribution as dist

    real = dist.distribute

    def fake(j, w, method, **kw):
        if method == "nonredundant":
            raise SingularityError(
                "the square sub-matrix of j is singular at sample 3. Advice.", "square", 0.0, 3
            )
        return real(j, w, method, **kw)

    monkeypatch.setattr(dist, "distribute", fake)
    path, info = studies.make_path(mech2, circle=[0.075, 0.25, 0.02], samples=12)
    st = studies.run_path(mech2, path, [-1, -1, 0], info=info)
    assert "nonredundant" not in st.max_abs and "nonredundant" not in st.tau
    assert st.skipped["nonredundant"] == "the square sub-matrix of j is singular at sample 3"
    assert st.defined == ("minnorm", "minmax")
    assert "nonredundant" not in st.to_dict()["max_abs"]
    with pytest.raises(SingularityError, match="no method asked for"):
        studies.run_path(mech2, path, [-1, -1, 0], ["nonredundant"])


def test_bounds_feasibility(mech2):
    m = copy.copy(mech2)
    path, info = studies.make_path(m, circle=[0.075, 0.25, 0.02], samples=12)
    m.limits = {a: (-1.0, 1.0) for a in m.actuated}
    st = studies.run_path(m, path, [-1, -1, 0])
    assert st.feasible == {"nonredundant": True, "minnorm": True, "minmax": True}
    m.limits = {a: (-0.01, 0.01) for a in m.actuated}
    st = studies.run_path(m, path, [-1, -1, 0])
    assert st.feasible["minmax"] is False
    assert st.to_dict()["limits"]["A"] == [-0.01, 0.01]


def test_run_path_errors(mech2):
    path, _ = studies.make_path(mech2, circle=[0.075, 0.25, 0.02], samples=8)
    with pytest.raises(InputError, match="wrench"):
        studies.run_path(mech2, path, [1.0, 2.0])
    with pytest.raises(NameNotFound, match="valid: "):
        studies.run_path(mech2, path, [-1, -1, 0], ["nope"])
    with pytest.raises(pk.KinematicsError):
        studies.run_path(mech2, paths.circle([0.075, 0.25], 0.5, 8, mech2.task), [-1, -1, 0])


def test_check_methods_refuses_duplicates_and_empty_names():
    assert studies.check_methods("minmax, minnorm") == ("minmax", "minnorm")
    with pytest.raises(InputError, match="'minmax' is given twice"):
        studies.check_methods(["minmax", "minnorm", "minmax"])
    with pytest.raises(InputError, match="empty method name"):
        studies.check_methods("minmax,,minnorm")


def test_core_imports_no_plots_or_progress_bar():
    code = (
        "import sys, pkmtorque.studies, pkmtorque.plots, pkmtorque.progress; "
        "print(sorted(m for m in ('matplotlib', 'tqdm') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout.strip()
    assert out == "[]"
    files = sorted((ROOT / "src" / "pkmtorque" / "studies").glob("*.py"))
    assert len(files) >= 5
    for f in files:
        src = f.read_text()
        assert "print(" not in src and "tqdm" not in src and "matplotlib" not in src, f.name
