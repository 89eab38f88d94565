"""The design commands (capability, workspace, layouts) and the sizing section of report:
output against the library, files, one-line errors naming the options, exit codes."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
import yaml

import pkmtorque as pk
from conftest import URDF
from pkmtorque.cli import main
from pkmtorque.design import capability, workspace
from pkmtorque.design.layouts import layouts

GRID = ["--grid", "x=-0.2:0.4:13,y=0.1:0.45:8", "--hold", "rz=0"]


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def rrr():
    return pk.load("2rrr")


# ------------------------------------------------------------------------------ capability
def test_capability_json_matches_the_library(rrr, capsys):
    code, out, err = run(
        [
            "capability",
            "2rrr",
            "--limits",
            "0.5",
            "--wrench",
            "-1,-1,0",
            "--along",
            "0,-1,0",
            "--along",
            "1,0,0",
            "--json",
        ],
        capsys,
    )
    assert code == 0 and err == ""
    d = json.loads(out)
    cap = capability(
        rrr.actuation_matrix(rrr.q0), -0.5, 0.5, [-1, -1, 0], components=rrr.wrench_components
    )
    assert d["force_radius"] == pytest.approx(cap.force_radius)
    assert d["moment_radius"] == pytest.approx(cap.moment_radius)
    assert d["holds_wrench"] is True
    assert len(d["vertices"]) == 14 and len(d["facets"]["offsets"]) == 12
    assert [a["max"] for a in d["along"]] == pytest.approx(
        [cap.max_along([0, -1, 0]), cap.max_along([1, 0, 0])]
    )
    assert d["limits"]["A"] == [-0.5, 0.5]
    assert d["components"] == ["fx", "fy", "mz"]


def test_capability_text_plot_and_pose(tmp_path, capsys):
    fig = tmp_path / "cap.png"
    code, out, _ = run(
        ["capability", "2rrr", "--pose", "0.08,0.26,0.1", "--limits", "0.5", "--plot", str(fig)],
        capsys,
    )
    assert code == 0
    assert "force radius [N]" in out and "moment radius [N·m]" in out
    assert "x = 0.08 m" in out and f"wrote plot: {fig}" in out
    assert fig.read_bytes()[:4] == b"\x89PNG"


def test_capability_limits_from_the_file(tmp_path, capsys):
    spec = yaml.safe_load((URDF / "2rrr.yaml").read_text())
    spec.update(urdf=str(URDF / "2rrr.urdf"), limits={"A": 0.4, "E": 0.4, "B": 0.4, "F": 0.4})
    spec.pop("study")
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(spec))
    code, out, _ = run(["capability", str(tmp_path / "m.yaml"), "--json"], capsys)
    assert code == 0 and json.loads(out)["limits"]["E"] == [-0.4, 0.4]


@pytest.mark.parametrize(
    "argv, code, needle",
    [
        (["capability", "2rrr"], 2, "--limits: the capability needs a finite bound"),
        (
            ["capability", "2rrr", "--limits", "0.5", "--wrench", "-20,-20,0"],
            1,
            "cannot hold the load",
        ),
        (["capability", "2rrr", "--limits", "0.5,x"], 2, "--limits"),
        (["capability", "2rrr", "--limits", "0.5", "--along", "1,0"], 2, "--along"),
        (["capability", "2rrr", "--limits", "0.5", "--plot", "f.gif"], 2, "--plot"),
        (
            ["capability", "stewart8", "--limits", "500", "--plot", "f.png"],
            2,
            "--plot: the figure draws 2 or 3",
        ),
        (["capability", "2rrr", "--limits", "0.5", "--pose", "2,2,0"], 1, "unreachable"),
    ],
)
def test_capability_errors(argv, code, needle, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    got, out, err = run(argv, capsys)
    assert got == code
    assert needle in err and err.count("\n") == 1 and err.startswith("error: ")


# ------------------------------------------------------------------------------ workspace
def test_workspace_json_csv_and_plot(rrr, tmp_path, capsys):
    f_csv, f_png = tmp_path / "ws.csv", tmp_path / "ws.png"
    code, out, err = run(
        [
            "workspace",
            "2rrr",
            *GRID,
            "--wrench",
            "-1,-1,0",
            "--limits",
            "0.3",
            "--json",
            "--out-csv",
            str(f_csv),
            "--plot",
            str(f_png),
        ],
        capsys,
    )
    assert code == 0
    d = json.loads(out)
    assert set(d) == {"task", "points"}
    ws = workspace(
        rrr, "x=-0.2:0.4:13,y=0.1:0.45:8", hold="rz=0", wrench=[-1, -1, 0], lower=-0.3, upper=0.3
    )
    assert [p["reachable"] for p in d["points"]] == ws.reachable.tolist()
    got = np.array([np.nan if p["max_abs"] is None else p["max_abs"] for p in d["points"]])
    assert np.allclose(got, ws.max_abs, equal_nan=True, rtol=1e-12)
    rows = list(csv.DictReader(f_csv.open()))
    assert len(rows) == len(ws)
    assert list(rows[0]) == [
        "point",
        "x",
        "y",
        "rz",
        "reachable",
        "singular",
        "sigma_min",
        "max_abs",
        "force_radius",
        "feasible",
        "tau_A",
        "tau_E",
        "tau_B",
        "tau_F",
    ]
    k = int(np.flatnonzero(ws.regular)[0])
    assert float(rows[k]["force_radius"]) == ws.force_radius[k]
    unreach = int(np.flatnonzero(~ws.reachable)[0])
    assert rows[unreach]["reachable"] == "0" and rows[unreach]["max_abs"] == ""
    assert f_png.read_bytes()[:4] == b"\x89PNG"


def test_workspace_text(capsys):
    code, out, _ = run(["workspace", "2rrr", *GRID, "--wrench", "-1,-1,0"], capsys)
    assert code == 0
    assert "reachable" in out and "of 104 points" in out
    assert "peak |tau| where held [N·m]" in out
    assert "force radius: needs finite bounds" in out


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--grid", "z=0:1:2"], "--grid: unknown task coordinate 'z' (valid: x, y, rz)"),
        (["--grid", "x=0:1"], "--grid: expected NAME=START:STOP:COUNT"),
        (["--grid", "x=0:1:0"], "--grid x: count must be an integer >= 1"),
        (["--grid", "x=0:0.1:2", "--hold", "x=0"], "--hold x:"),
        (["--grid", "x=0:0.1:2", "--method", "best"], "--method: unknown method 'best'"),
        (["--grid", "x=0:0.1:2", "--limits", "1:0"], "--limits"),
    ],
)
def test_workspace_errors(extra, needle, capsys):
    code, _, err = run(["workspace", "2rrr", "--wrench", "-1,-1,0", *extra], capsys)
    assert code == 2 and needle in err and err.count("\n") == 1


def test_workspace_refuses_to_write_one_file_twice(tmp_path, capsys):
    f = str(tmp_path / "x.png")
    code, _, err = run(
        ["workspace", "2rrr", *GRID, "--wrench", "0,0,0", "--plot", f, "--out-csv", f], capsys
    )
    assert code == 2 and "writes the same file" in err


# ------------------------------------------------------------------------------ layouts
def test_layouts_json_matches_the_library(rrr, capsys, tmp_path):
    fig = tmp_path / "lay.svg"
    code, out, _ = run(
        [
            "layouts",
            "2rrr",
            "--candidates",
            "A,E,C,B,F",
            "--count",
            "4",
            "--circle",
            "0.28,0.29,0.01",
            "--samples",
            "90",
            "--hold",
            "rz=0",
            "--wrench",
            "-1,-1,0",
            "--json",
            "--plot",
            str(fig),
        ],
        capsys,
    )
    assert code == 0
    d = json.loads(out)
    path, _ = pk.studies.make_path(rrr, circle=[0.28, 0.29, 0.01], samples=90, hold={"rz": 0.0})
    st = layouts(
        rrr,
        "A,E,C,B,F",
        4,
        poses=path,
        wrench=[-1, -1, 0],
        methods=["nonredundant", "minnorm", "minmax"],
    )
    assert [lay["actuated"] for lay in d["layouts"]] == [list(x.actuated) for x in st.layouts]
    assert [lay["max_abs"] for lay in d["layouts"]] == pytest.approx(
        [x.max_abs for x in st.layouts]
    )
    best = d["layouts"][0]
    assert best["uniform_rating"] == pytest.approx(best["max_abs"])
    assert set(best["ratings"]) == {"nonredundant", "minnorm", "minmax"}
    assert fig.read_text().lstrip().startswith("<?xml")
    assert d["plot"] == str(fig)


def test_layouts_over_a_grid_text(capsys):
    code, out, _ = run(
        [
            "layouts",
            "2rrr",
            "--candidates",
            "A,E,B,F,C",
            "--count",
            "4",
            "--grid",
            "x=0.05:0.1:4,y=0.22:0.28:3",
            "--hold",
            "rz=0",
            "--wrench",
            "-1,-1,0",
            "--methods",
            "minmax",
        ],
        capsys,
    )
    assert code == 0
    assert "best layout:" in out and "smallest uniform rating" in out
    assert "(12 reachable points)" in out


@pytest.mark.parametrize(
    "extra, needle",
    [
        (
            ["--candidates", "A,E,X,B", "--count", "4", "--circle", "0.28,0.29,0.01"],
            "--candidates: unknown joint 'X' (valid: A, E, C, B, F)",
        ),
        (["--candidates", "A,E,B", "--count", "2", "--circle", "0.28,0.29,0.01"], "--count:"),
        (["--candidates", "A,E,B,F", "--count", "4"], "give exactly one of"),
        (
            [
                "--candidates",
                "A,E,B,F",
                "--count",
                "4",
                "--circle",
                "0.28,0.29,0.01",
                "--grid",
                "x=0:1:2",
            ],
            "--circle and --grid",
        ),
        (
            ["--candidates", "A,E,B,F", "--count", "4", "--grid", "x=0:1:2", "--samples", "9"],
            "--samples",
        ),
        (
            [
                "--candidates",
                "A,E,B,F",
                "--count",
                "4",
                "--circle",
                "0.28,0.29,0.01",
                "--methods",
                "minmax,best",
            ],
            "--methods: unknown method 'best'",
        ),
    ],
)
def test_layouts_errors(extra, needle, capsys):
    code, _, err = run(["layouts", "2rrr", "--wrench", "-1,-1,0", "--hold", "rz=0", *extra], capsys)
    assert code == 2 and needle in err and err.count("\n") == 1


# ------------------------------------------------------------------------------ report
def test_report_has_a_sizing_section(tmp_path, capsys):
    args = [
        "report",
        "2rrr",
        "--circle",
        "0.28,0.29,0.01",
        "--samples",
        "60",
        "--hold",
        "rz=0",
        "--wrench",
        "-1,-1,0",
        "--outdir",
        str(tmp_path),
    ]
    code, out, _ = run(args, capsys)
    assert code == 0
    assert "actuator sizing" in out and "smallest uniform rating" in out
    code, out, _ = run([*args, "--json"], capsys)
    d = json.loads(out)
    assert d["sizing"]["uniform_rating"] == pytest.approx(d["max_abs"]["minmax"])
    assert d["sizing"]["methods"]["minmax"]["peak"]["A"] == pytest.approx(d["peaks"]["minmax"]["A"])
