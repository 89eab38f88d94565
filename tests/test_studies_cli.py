"""The trajectory, reproduce and report commands: output, files, exit codes, progress."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from pkmtorque import studies
from pkmtorque.cli import main
from pkmtorque.cli.studies import write_figures

ROOT = Path(__file__).resolve().parent.parent
URDF = ROOT / "urdf"
CIRCLE = ["--circle", "0.28,0.29,0.01", "--hold", "rz=0", "--wrench", "-1,-1,0"]


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    """``reproduce --json`` once: (exit code, JSON, outdir, stderr)."""
    outdir = tmp_path_factory.mktemp("figs") / "new" / "sub"
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["reproduce", "--json", "--outdir", str(outdir)])
    return code, json.loads(out.getvalue()), outdir, err.getvalue()


# ---------------------------------------------------------------------- trajectory
def test_trajectory_json(capsys):
    code, out, err = run(["trajectory", "2rrr", *CIRCLE, "--samples", "36", "--json"], capsys)
    assert code == 0 and err == ""
    data = json.loads(out)
    assert data["actuated"] == ["A", "E", "B", "F"]
    assert data["task"] == ["x", "y", "rz"] and data["samples"] == 36
    assert data["path"]["kind"] == "circle" and data["path"]["center"] == [0.28, 0.29]
    assert set(data["max_abs"]) == {"nonredundant", "minnorm", "minmax"}
    assert data["max_abs"]["minmax"] <= data["max_abs"]["minnorm"]
    # the same numbers as the library
    mech = __import__("pkmtorque").load("2rrr")
    path, info = studies.make_path(mech, circle=[0.28, 0.29, 0.01], samples=36, hold={"rz": 0.0})
    st = studies.run_path(mech, path, [-1, -1, 0], info=info)
    assert data["max_abs"] == st.max_abs


def test_trajectory_table_and_methods(capsys):
    code, out, err = run(
        [
            "trajectory",
            "3rrr",
            "--circle",
            "0.3,0.1732,0.05",
            "--samples",
            "24",
            "--wrench",
            "-1,-1",
            "--methods",
            "minnorm,minmax",
        ],
        capsys,
    )
    assert code == 0
    assert "max |tau| [N·m]" in out and "minimum-norm" in out and "non-redundant" not in out
    assert err == ""  # not a terminal: no progress bar


def test_trajectory_csv_round_trip(capsys, tmp_path):
    f = tmp_path / "prof.csv"
    code, out, _ = run(
        ["trajectory", "2rrr", *CIRCLE, "--samples", "30", "--json", "--out-csv", str(f)], capsys
    )
    assert code == 0
    data = json.loads(out)
    assert data["outputs"]["csv"] == str(f)
    rows = list(csv.reader(f.read_text().splitlines()))
    header, body = rows[0], rows[1:]
    methods = ["nonredundant", "minnorm", "minmax"]
    assert header == (
        ["sample", "x", "y", "rz"] + [f"tau_{m}_{a}" for m in methods for a in ("A", "E", "B", "F")]
    )
    assert len(body) == 30 and [int(r[0]) for r in body] == list(range(30))
    table = np.array([[float(c) for c in r] for r in body])
    mech = __import__("pkmtorque").load("2rrr")
    path, info = studies.make_path(mech, circle=[0.28, 0.29, 0.01], samples=30, hold={"rz": 0.0})
    st = studies.run_path(mech, path, [-1, -1, 0], info=info)
    np.testing.assert_array_equal(table[:, 1:4], st.poses)  # full precision
    for k, m in enumerate(methods):
        tau = table[:, 4 + 4 * k : 8 + 4 * k]
        np.testing.assert_array_equal(tau, st.tau[m])
        assert np.abs(tau).max() == data["max_abs"][m]


def test_trajectory_waypoints_csv_input_and_plot(capsys, tmp_path):
    png = tmp_path / "p.png"
    code, out, _ = run(
        [
            "trajectory",
            "2rrr",
            "--waypoints",
            "0.07,0.24;0.08,0.26;0.09,0.25",
            "--samples",
            "20",
            "--wrench",
            "-1,-1,0",
            "--plot",
            str(png),
        ],
        capsys,
    )
    assert code == 0 and "wrote plot" in out
    with Image.open(png) as im:
        assert im.format == "PNG" and im.size[0] > 400
    # a CSV file of poses as the path
    src = tmp_path / "poses.csv"
    src.write_text("x,y,rz\n0.075,0.25,0\n0.076,0.25,0\n0.077,0.251,0\n")
    code, out, _ = run(
        ["trajectory", "2rrr", "--csv", str(src), "--wrench", "-1,-1,0", "--json"], capsys
    )
    assert code == 0 and json.loads(out)["samples"] == 3


def test_trajectory_html_calls_viz(capsys, tmp_path, monkeypatch):
    import pkmtorque.viz as viz

    seen = {}

    def fake(mech, Q, taus, wrench, path):
        seen.update(Q=Q, taus=taus, wrench=wrench)
        Path(path).write_text("<html></html>")
        return Path(path)

    monkeypatch.setattr(viz, "export_trajectory_html", fake)
    page = tmp_path / "t.html"
    code, out, _ = run(
        ["trajectory", "2rrr", *CIRCLE, "--samples", "12", "--html", str(page), "--json"], capsys
    )
    assert code == 0 and page.exists()
    assert seen["Q"].shape == (12, 5) and seen["taus"].shape == (12, 4)
    np.testing.assert_array_equal(seen["wrench"], [-1, -1, 0])
    assert json.loads(out)["outputs"]["html"] == str(page)


def test_trajectory_html_without_viz(capsys, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "pkmtorque.viz", None)  # import fails
    code, out, err = run(
        ["trajectory", "2rrr", *CIRCLE, "--samples", "6", "--html", str(tmp_path / "t.html")],
        capsys,
    )
    assert code == 2 and "--html needs" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize(
    "argv, code, match",
    [
        (["trajectory", "2rrr", "--wrench", "-1,-1,0"], 2, "exactly one of --circle"),
        (
            [
                "trajectory",
                "2rrr",
                "--circle",
                "0.1,0.2,0.01",
                "--waypoints",
                "0,0;1,1",
                "--wrench",
                "-1,-1,0",
            ],
            2,
            "got --circle and --waypoints",
        ),
        (["trajectory", "2rrr", "--circle", "0.1,0.2", "--wrench", "-1,-1,0"], 2, "--circle"),
        (["trajectory", "2rrr", *CIRCLE[:4], "--wrench", "-1,-1"], 2, "--wrench: expected 3"),
        (["trajectory", "2rrr", *CIRCLE, "--methods", "minmax,best"], 2, "unknown method 'best'"),
        (["trajectory", "2rrr", *CIRCLE, "--hold", "rx=0"], 2, "unknown task coordinate 'rx'"),
        (["trajectory", "2rrr", "--csv", "nope.csv", "--wrench", "-1,-1,0"], 2, "no such file"),
        (["trajectory", "2rrr", *CIRCLE, "--plot", "/nonexistent/dir/p.png"], 2, "does not exist"),
        (["trajectory", "nothing", *CIRCLE], 2, "bundled"),
        (
            [
                "trajectory",
                "2rrr",
                "--circle",
                "0.075,0.25,0.5",
                "--samples",
                "8",
                "--wrench",
                "-1,-1,0",
            ],
            1,
            "unreachable",
        ),
        (["reproduce", "--cases", "2rrr,5rrr"], 2, "unknown case '5rrr'"),
        (["report", "2rrr", "--wrench", "-1,-1,0"], 2, "exactly one of --circle"),
    ],
)
def test_exit_codes(capsys, tmp_path, argv, code, match):
    got, out, err = run(argv, capsys)
    assert got == code, err
    assert match in err
    assert len(err.strip().splitlines()) == 1 and err.startswith("error: ")


def test_samples_with_csv_is_an_error(capsys, tmp_path):
    src = tmp_path / "poses.csv"
    src.write_text("x,y,rz\n0.075,0.25,0\n0.076,0.25,0\n")
    code, _, err = run(
        ["trajectory", "2rrr", "--csv", str(src), "--samples", "5", "--wrench", "-1,-1,0"], capsys
    )
    assert code == 2 and "samples" in err


def test_infeasible_limits_exit_1(capsys, tmp_path):
    data = yaml.safe_load((URDF / "2rrr.yaml").read_text())
    data["urdf"] = str(URDF / "2rrr.urdf")
    data["limits"] = {a: 0.01 for a in data["actuated"]}
    f = tmp_path / "tight.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    code, out, err = run(["trajectory", str(f), *CIRCLE, "--samples", "8", "--json"], capsys)
    assert code == 1 and "limits" in err
    assert json.loads(out)["feasible"]["minmax"] is False  # the result is still printed


# ---------------------------------------------------------------------- progress
def test_progress_silent_when_not_a_tty(capsys):
    code, out, err = run(["trajectory", "2rrr", *CIRCLE, "--samples", "150"], capsys)
    assert code == 0 and err == ""


def test_progress_silent_with_json_on_a_tty(monkeypatch, capsys):
    fake = FakeTTY()
    monkeypatch.setattr(sys, "stderr", fake)
    code = main(["trajectory", "2rrr", *CIRCLE, "--samples", "150", "--json"])
    assert code == 0 and fake.getvalue() == ""
    json.loads(capsys.readouterr().out)


def test_progress_drawn_on_a_tty(monkeypatch, capsys):
    import pkmtorque.progress

    monkeypatch.setattr(pkmtorque.progress, "DELAY", 0.0)  # this run is shorter than 1 s
    fake = FakeTTY()
    monkeypatch.setattr(sys, "stderr", fake)
    code = main(["trajectory", "2rrr", *CIRCLE, "--samples", "150"])
    assert code == 0
    assert "path IK" in fake.getvalue()
    assert "max |tau|" in capsys.readouterr().out


def test_progress_bar_unit():
    from pkmtorque.progress import ProgressBar, make_progress

    s = FakeTTY()
    with ProgressBar(stream=s, delay=0.0) as bar:
        assert bar.enabled
        for k in range(1, 4):
            bar("work", k, 3)
    assert "work" in s.getvalue() and bar.calls == 3
    s2 = io.StringIO()  # not a terminal
    bar = ProgressBar(stream=s2)
    bar("work", 1, 2)
    bar.close()
    assert not bar.enabled and s2.getvalue() == "" and bar.calls == 1
    assert not make_progress(True, stream=FakeTTY()).enabled
    assert make_progress(False, stream=FakeTTY()).enabled


# ---------------------------------------------------------------------- reproduce
def test_reproduce_json_schema(reproduced):
    code, data, outdir, err = reproduced
    assert code == 0 and err == ""
    assert [c["name"] for c in data["cases"]] == ["2-RRR", "3-RRR", "4-RRR"]
    for c in data["cases"]:
        assert {"name", "max_abs", "paper", "rates", "path", "wrench", "figures"} <= set(c)
        assert {"minnorm", "minmax"} <= set(c["max_abs"])
        assert c["max_abs"]["minmax"] <= c["max_abs"]["minnorm"] * (1 + 1e-12)
        if "nonredundant" in c["max_abs"]:
            assert c["max_abs"]["minmax"] <= c["max_abs"]["nonredundant"] * (1 + 1e-12)
        assert c["rates"][c["rate_reference"]] == pytest.approx(100.0)
    c2 = data["cases"][0]
    assert c2["paper"] == {"nonredundant": 216.9, "minnorm": 70.48, "minmax": 64.01}
    assert c2["wrench"] == [-1.0, -1.0, 0.0]


def test_reproduce_writes_only_the_documented_figures(reproduced):
    code, data, outdir, _ = reproduced
    names = sorted(p.name for p in outdir.iterdir())
    expected = sorted(
        f"{k}_{f}.png" for k in ("2rrr", "3rrr", "4rrr") for f in ("fig4", "fig5", "peaks")
    )
    assert names == expected  # outdir created (with parents), nothing else in it
    for c in data["cases"]:
        for f in c["figures"].values():
            with Image.open(f) as im:
                im.verify()


def test_reproduce_table_output(capsys, tmp_path):
    keep = tmp_path / "notes.txt"
    keep.write_text("mine")
    code, out, err = run(["reproduce", "--cases", "2rrr", "--outdir", str(tmp_path)], capsys)
    assert code == 0 and err == ""
    assert "Table II: 2-RRR" in out and "paper [N·mm]" in out and "rate [%]" in out
    assert "216.9" in out and "338.9" in out and "213.8" in out
    assert "rates in % of min-max" in out
    assert keep.read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "2rrr_fig4.png",
        "2rrr_fig5.png",
        "2rrr_peaks.png",
        "notes.txt",
    ]


def test_reproduce_outdir_is_a_file(capsys, tmp_path):
    f = tmp_path / "x"
    f.write_text("")
    code, _, err = run(["reproduce", "--cases", "2rrr", "--outdir", str(f)], capsys)
    assert code == 2 and "not a folder" in err


# ---------------------------------------------------------------------- report
def test_report(capsys, tmp_path):
    code, out, err = run(
        [
            "report",
            "4rrr",
            "--circle",
            "0.1,0.1,0.02",
            "--samples",
            "36",
            "--hold",
            "rz=0",
            "--wrench",
            "-1,-1,0",
            "--outdir",
            str(tmp_path),
            "--json",
        ],
        capsys,
    )
    assert code == 0 and err == ""
    data = json.loads(out)
    assert set(data["figures"]) == {"fig4", "fig5", "peaks"}
    assert data["rates"]["minmax"] == pytest.approx(100.0) and "paper" not in data
    assert data["units"] == {"max_abs": "N·m", "tables": "N·m", "rates": "%"}
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "4rrr_fig4.png",
        "4rrr_fig5.png",
        "4rrr_peaks.png",
    ]
    code, out, _ = run(
        [
            "report",
            "4rrr",
            "--circle",
            "0.1,0.1,0.02",
            "--samples",
            "36",
            "--wrench",
            "-1,-1,0",
            "--outdir",
            str(tmp_path),
        ],
        capsys,
    )
    # SI, as trajectory: N·mm appear only beside the paper's values (reproduce)
    assert code == 0 and "max |tau| [N·m]" in out and "N·mm" not in out and "paper" not in out
    assert "rates in % of min-max" in out


def test_figures_skip_fig4_when_r_is_not_1(tmp_path):
    """r = 2 (a Gough-Stewart-like case): no scalar c, Fig. 4 skipped with a note."""
    rng = np.random.default_rng(0)
    j = rng.normal(size=(20, 2, 4))
    w = np.array([1.0, -0.5])
    from pkmtorque.distribution import distribute

    taus = {m: distribute(j, w, m).tau for m in ("minnorm", "minmax")}
    st = studies.PathStudy(
        "toy",
        ("x", "y"),
        ("P1", "P2", "P3", "P4"),
        ("fx", "fy"),
        np.zeros((20, 2)),
        np.zeros((20, 1)),
        j,
        w,
        np.ones(20),
        np.ones(20),
        ("minnorm", "minmax"),
        tau=taus,
        max_abs={m: float(np.abs(t).max()) for m, t in taus.items()},
        peaks={m: np.abs(t).max(axis=0) for m, t in taus.items()},
        peak_sample={m: int(np.abs(t).max(axis=1).argmax()) for m, t in taus.items()},
        abscissa=np.arange(20.0),
        unit="N",
    )
    written, notes = write_figures(st, tmp_path, "toy", "toy", 1.0, "N")
    assert set(written) == {"fig5", "peaks"}
    assert len(notes) == 1 and "r = 2" in notes[0] and "toy_fig4.png" in notes[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["toy_fig5.png", "toy_peaks.png"]


def test_undefined_method_row(capsys, monkeypatch):
    import pkmtorque.distribution as dist
    from pkmtorque.errors import SingularityError

    real = dist.distribute

    def fake(j, w, method, **kw):
        if method == "nonredundant":
            raise SingularityError(
                "the square sub-matrix of j is singular at sample 2. Use minmax", "square", 0.0, 2
            )
        return real(j, w, method, **kw)

    monkeypatch.setattr(dist, "distribute", fake)
    code, out, _ = run(["trajectory", "2rrr", *CIRCLE, "--samples", "6"], capsys)
    assert code == 0
    assert "undefined" in out
    assert "non-redundant left out: the square sub-matrix of j is singular at sample 2" in out
    code, out, _ = run(["trajectory", "2rrr", *CIRCLE, "--samples", "6", "--json"], capsys)
    data = json.loads(out)
    assert "nonredundant" not in data["max_abs"] and "nonredundant" in data["skipped"]


# ---------------------------------------------------------------------- review fixes
SHORT = ["--circle", "0.075,0.25,0.03", "--samples", "8", "--wrench", "-1,-1,0"]


def test_plot_format_by_suffix(capsys, tmp_path):
    f = tmp_path / "p.pdf"
    code, _, _ = run(["trajectory", "2rrr", *SHORT, "--plot", str(f)], capsys)
    assert code == 0 and f.read_bytes().startswith(b"%PDF")
    code, _, err = run(["trajectory", "2rrr", *SHORT, "--plot", str(tmp_path / "p.txt")], capsys)
    assert code == 2 and "--plot" in err and ".png, .pdf, .svg" in err
    assert len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.pdf"]


def _copy_2rrr(folder, name="2rrr.yaml", **extra):
    data = yaml.safe_load((URDF / "2rrr.yaml").read_text())
    (folder / "2rrr.urdf").write_bytes((URDF / "2rrr.urdf").read_bytes())
    data["urdf"] = "2rrr.urdf"
    data.update(extra)
    f = folder / name
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    return f


def _snapshot(folder):
    return {p.relative_to(folder): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_outputs_never_overwrite_inputs_or_each_other(capsys, tmp_path):
    yml = _copy_2rrr(tmp_path)
    poses = tmp_path / "in.csv"
    poses.write_text("x,y,rz\n0.075,0.25,0\n0.08,0.25,0\n")
    before = _snapshot(tmp_path)
    w = ["--wrench", "-1,-1,0"]
    cases = [
        (["trajectory", "2rrr", "--csv", str(poses), *w, "--out-csv", str(poses)], "--out-csv"),
        (["trajectory", str(yml), *SHORT, "--html", str(yml)], "--html"),
        (["trajectory", str(yml), *SHORT, "--plot", str(tmp_path / "2rrr.urdf")], "--plot"),
        (["trajectory", "2rrr", *SHORT, "--out-csv", "s.png", "--plot", "s.png"], "--plot"),
        (["trajectory", "2rrr", *SHORT, "--out-csv", ""], "--out-csv: empty file name"),
    ]
    for argv, what in cases:
        code, out, err = run(argv, capsys)
        assert code == 2 and what in err, (argv, err)
        assert len(err.strip().splitlines()) == 1 and out == ""
    # report: a figure it would write is an input
    clash = tmp_path / "2rrr_fig5.png"
    clash.write_bytes(b"mine")
    before = _snapshot(tmp_path)
    code, _, err = run(
        ["report", str(yml), "--csv", str(clash), *w, "--outdir", str(tmp_path)], capsys
    )
    assert code == 2 and "--outdir" in err and "input" in err
    assert _snapshot(tmp_path) == before


def test_failed_runs_write_nothing(capsys, tmp_path):
    lim = _copy_2rrr(tmp_path, "lim.yaml", limits={a: 0.05 for a in ("A", "E", "B", "F")})
    outs = {n: tmp_path / n for n in ("k.csv", "a.png", "a.html")}
    rr = tmp_path / "rr"
    rr.mkdir()
    (rr / "lim_fig5.png").write_bytes(b"old")
    for f in outs.values():
        f.write_bytes(b"old")
    before = _snapshot(tmp_path)
    code, out, err = run(
        [
            "trajectory",
            str(lim),
            *SHORT,
            "--out-csv",
            str(outs["k.csv"]),
            "--plot",
            str(outs["a.png"]),
            "--html",
            str(outs["a.html"]),
        ],
        capsys,
    )
    assert code == 1 and "limits" in err and "no file written" in err and "wrote" not in out
    code, out, err = run(["report", str(lim), *SHORT, "--outdir", str(rr)], capsys)
    assert code == 1 and "limits" in err and "figures:" not in out
    assert _snapshot(tmp_path) == before
    # a path the kinematics cannot follow: no folder is created
    code, _, err = run(
        [
            "report",
            "2rrr",
            "--circle",
            "0.075,0.25,0.3",
            "--samples",
            "8",
            "--wrench",
            "-1,-1,0",
            "--outdir",
            str(tmp_path / "rr2"),
        ],
        capsys,
    )
    assert code == 1 and not (tmp_path / "rr2").exists()
    # a successful report creates the folder when it writes into it
    code, _, _ = run(["report", "2rrr", *SHORT, "--outdir", str(tmp_path / "n" / "m")], capsys)
    assert code == 0 and len(list((tmp_path / "n" / "m").iterdir())) == 3


def test_reproduce_refuses_empty_outdir(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, err = run(["reproduce", "--cases", "2rrr", "--outdir", ""], capsys)
    assert code == 2 and "--outdir: empty folder name" in err and out == ""
    assert list(tmp_path.iterdir()) == []
    code, _, err = run(["reproduce", "--cases", "2rrr,2rrr"], capsys)
    assert code == 2 and "'2rrr' is given twice" in err


@pytest.mark.parametrize(
    "argv, match",
    [
        (["--circle", "0.075,0.25,0.03", "--hold", "x=0"], "--hold x: the circle moves x and y"),
        (
            ["--waypoints", "0.07,0.25,0;0.09,0.26,0.1", "--hold", "rz=0.3"],
            "--hold rz: full-pose waypoints give x, y, rz",
        ),
        (
            ["--circle", "0.075,0.25,0.03", "--hold", "rz=0.1", "--hold", "rz=0.2"],
            "--hold: rz given twice",
        ),
        (["--circle", "0.075,0.25,0.03", "--hold", "rz=0.1,rz=0.2"], "rz given twice"),
        (["--waypoints", "0.07,0.25;;0.09,0.26"], "waypoint 2 of 3 is empty"),
        (["--waypoints", "0.07,,0.25;0.09,0.26"], "--waypoints: waypoint 1"),
        (["--circle", "0.075,,0.25,0.03"], "--circle '0.075,,0.25,0.03': value 2 of 4 is empty"),
        (["--circle", "0.075,0.25,0.03", "--methods", "minmax,minmax"], "'minmax' is given twice"),
        (["--circle", "0.075,0.25,0.03", "--methods", "minmax,,minnorm"], "empty method name"),
        (["--circle", "0.075,0.25,0.03", "--methods", "foo"], "--methods: unknown method 'foo'"),
        (["--circle", "0.075,0.25,-1"], "--circle radius: expected a positive number"),
        (["--waypoints", "0.07,0.25;0.07,0.25"], "--waypoints: all 2 waypoints coincide"),
        (["--waypoints", "0.07,0.25;0.08,0.25", "--samples", "1"], "--samples: expected"),
    ],
)
def test_path_input_errors_name_the_option(capsys, argv, match):
    code, out, err = run(["trajectory", "2rrr", *argv, "--wrench", "-1,-1,0"], capsys)
    assert code == 2 and match in err and out == ""
    assert len(err.strip().splitlines()) == 1
    for internal in ("points:", "radius: exp", "error: samples:", "error: methods:"):
        assert not err.startswith(f"error: {internal}")


def test_hold_with_a_csv_path_is_refused(capsys, tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x,y,rz\n0.075,0.25,0\n0.08,0.25,0\n")
    argv = ["trajectory", "2rrr", "--csv", str(f), "--hold", "rz=0.1", "--wrench", "-1,-1,0"]
    code, _, err = run(argv, capsys)
    assert code == 2 and "--hold rz: the CSV file gives" in err
    code, _, err = run(argv[:4] + ["--samples", "3", "--wrench", "-1,-1,0"], capsys)
    assert code == 2 and "error: --samples: a CSV path has one sample per row" in err


def test_nullspace_on_r_not_1_suggests_the_option(capsys):
    code, _, err = run(
        [
            "trajectory",
            "stewart8",
            "--waypoints",
            "0,0;0.01,0",
            "--samples",
            "3",
            "--methods",
            "nullspace",
            "--wrench",
            "0,0,-1,0,0,0",
        ],
        capsys,
    )
    # the distribution's own message (it names the API's method='minmax'); the CLI restates
    # errors from their fields only, never by editing a message
    assert code == 2 and "nullspace" in err and "minmax" in err
    assert len(err.strip().splitlines()) == 1
