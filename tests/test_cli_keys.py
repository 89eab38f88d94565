"""The library names parameters (err.key), the command line names its options: one table
(pkmtorque.cli.common.OPTIONS), no message parsed or edited; and the texts a user reads."""

from __future__ import annotations

import ast
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

import pkmtorque as pk
from pkmtorque import paths, screw, studies
from pkmtorque.cli import build_parser, main
from pkmtorque.cli.common import OPTIONS, option_for, restate
from pkmtorque.errors import InputError, MechanismFileError, NameNotFound

ROOT = Path(__file__).resolve().parent.parent
SRC = ROOT / "src" / "pkmtorque"
URDF = ROOT / "urdf"
CIRCLE = ["--circle", "0.075,0.25,0.03", "--wrench", "-1,-1,0", "--samples", "8"]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _all_options() -> set[str]:
    table = build_parser().option_table()
    return {o for opts in table.values() for o in opts if o.startswith("--")}


def _messages(tree: ast.AST) -> list[tuple[int, str]]:
    """String constants that are not docstrings (f-string parts included)."""
    docs = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docs.add(id(body[0].value))
    return [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docs
    ]


# ---------------------------------------------------------------------- the walls
def test_the_library_never_writes_an_option_name():
    options = sorted(_all_options() - {"--help", "--version"}, key=len, reverse=True)
    pattern = re.compile("|".join(re.escape(o) + r"(?![\w-])" for o in options))
    found = []
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith("cli/") or rel.startswith("viz"):  # the CLI; the viewer's own helper
            continue
        for line, text in _messages(ast.parse(path.read_text(encoding="utf-8"))):
            for m in pattern.finditer(text):
                found.append(f"{rel}:{line}: {m.group(0)} in {text!r}")
    assert not found, "\n".join(found)


def test_no_error_message_is_parsed_or_edited():
    """No ``exc.args = ...``, and no str(exc)/exc.args taken apart, anywhere in the package."""
    cutters = {"partition", "rpartition", "split", "rsplit", "replace", "removeprefix"}
    found = []
    for path in SRC.rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for handler in (n for n in ast.walk(tree) if isinstance(n, ast.ExceptHandler)):
            if not handler.name:
                continue
            for node in ast.walk(handler):
                if isinstance(node, ast.Assign):
                    for t in node.targets:
                        if isinstance(t, ast.Attribute) and t.attr == "args":
                            found.append(f"{path.name}:{node.lineno}: assigns {handler.name}.args")
                if (
                    isinstance(node, ast.Call)
                    and isinstance(node.func, ast.Attribute)
                    and node.func.attr in cutters
                ):
                    inner = ast.unparse(node.func.value)
                    if handler.name in re.findall(r"\w+", inner):
                        found.append(f"{path.name}:{node.lineno}: {ast.unparse(node)}")
    assert not found, "\n".join(found)


def test_every_mapped_option_exists():
    options = _all_options()
    for key, opts in OPTIONS.items():
        assert any(o in options for o in opts), (key, opts)


def test_option_for():
    assert option_for("hold.rz", {"--hold"}) == "--hold rz"
    assert option_for("circle.radius", {"--circle"}) == "--circle radius"
    assert option_for("method", {"--methods"}) == "--methods"
    assert option_for("method", {"--method", "--methods"}) == "--method"
    assert option_for("methods", {"--method"}) == "--method"
    assert option_for("samples", {"--pose"}) is None  # not an option of this command
    assert option_for("configuration", {"--pose"}) is None and option_for(None, set()) is None


def test_restate_keeps_file_keys_and_the_class():
    import argparse

    args = argparse.Namespace(samples=3, hold=None)
    err = MechanismFileError("m.yaml", "expected a number", line=3, key="samples")
    assert restate(err, args) is err  # a file key stays a file key
    err = NameNotFound("task coordinate", "z", ["x", "y"], key="hold")
    new = restate(err, args)
    assert type(new) is NameNotFound and new.valid == ["x", "y"] and new.name == "z"
    assert str(new) == "--hold: unknown task coordinate 'z' (valid: x, y)"


# ---------------------------------------------------------------------- library keys
@pytest.mark.parametrize(
    "call,key",
    [
        (lambda: paths.circle([0, 0], -1.0, 5, "x,y"), "radius"),
        (lambda: paths.circle([0, 0], 1.0, 0, "x,y"), "samples"),
        (lambda: paths.hold_values("x,y,rz", [0, 0, 0], ["rz=abc"]), "hold.rz"),
        (lambda: paths.hold_values("x,y,rz", [0, 0, 0], ["z=1"]), "hold"),
        (lambda: paths.parse_hold(["rz"]), "hold"),
        (lambda: paths.waypoints([[0, 0]], 5, "x,y"), "points"),
    ],
)
def test_path_errors_carry_keys(call, key):
    with pytest.raises(InputError) as info:
        call()
    assert info.value.key == key and not str(info.value).startswith("--")


def test_study_and_screw_errors_carry_their_parameters(rrr2):
    with pytest.raises(InputError) as info:
        studies.make_path(rrr2, circle=[0.075, 0.25, -1.0], samples=5)
    assert info.value.key == "circle.radius"
    with pytest.raises(InputError) as info:
        studies.make_path(rrr2, circle=[0.075, 0.25, 0.03], hold=["x=0"])
    assert info.value.key == "hold.x" and "--" not in str(info.value)
    with pytest.raises(InputError) as info:
        studies.make_path(rrr2, waypoints=[[0.07, 0.25], [0.07, 0.25]], samples=5)
    assert info.value.key == "waypoints"
    with pytest.raises(InputError) as info:
        screw.check(rrr2, samples=0)
    assert info.value.key == "samples" and str(info.value) == "samples: expected at least 1, got 0"


@pytest.mark.parametrize(
    "argv,message",
    [
        (["trajectory", "2rrr", *CIRCLE, "--hold", "rz=abc"], "--hold rz: expected a finite"),
        (["trajectory", "2rrr", *CIRCLE, "--hold", "z=1"], "--hold: unknown task coordinate"),
        (["trajectory", "2rrr", *CIRCLE, "--methods", "foo"], "--methods: unknown method 'foo'"),
        (["distribute", "2rrr", "--wrench", "-1,-1,0", "--method", "foo"], "--method: unknown"),
        (["jacobian", "2rrr", "--task", "x,q"], "--task: unknown task coordinate 'q'"),
        (["jacobian", "2rrr", "--end-effector", "nope", "--task", "x,y,rz"], "--end-effector: "),
        (
            ["trajectory", "2rrr", "--waypoints", "0.07,0.25;0.08,0.25", "--wrench", "-1,-1,0"]
            + ["--samples", "1"],
            "--samples: expected an integer >= 2",
        ),
    ],
)
def test_the_cli_names_its_options(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2 and message in err and err.count("\n") == 1, err


# ---------------------------------------------------------------------- texts and units
def test_distribute_says_the_unit_of_the_actuators(capsys):
    code, out, _ = run(
        capsys, "distribute", "stewart8", "--wrench", "0,0,100,0,0,0", "--gravity", "off"
    )
    assert code == 0 and "tau [N]\n" in out and "N·m or N" not in out and "13.6312 N," in out
    code, out, _ = run(capsys, "distribute", "2rrr", "--wrench", "-1,-1,0")
    assert code == 0 and "tau [N·m]" in out


def test_pose_echoes_print_no_floating_point_dust(capsys, rrr2):
    for argv in (
        ["distribute", "2rrr", "--pose", "0.08,0.26,0", "--wrench", "-1,-1,0"],
        ["jacobian", "2rrr", "--pose", "0.08,0.26,0"],
        ["trajectory", "2rrr", "--circle", "0.08,0.26,0.01", "--hold", "rz=0"]
        + ["--wrench", "-1,-1,0", "--samples", "4"],
    ):
        code, out, _ = run(capsys, *argv)
        assert code == 0
        first = out.splitlines()[0]
        assert "rz = 0 rad" in first and not re.search(r"e-1\d", first), first


def test_weights_on_the_command_line(capsys, rrr2):
    code, out, _ = run(
        capsys, "distribute", "2rrr", "--wrench", "-1,-1,0", "--weights", "A=3", "--json"
    )
    assert code == 0
    got = json.loads(out)
    j = rrr2.actuation_matrix(rrr2.q0)
    want = pk.distribute(j, [-1, -1, 0], weights=[3, 1, 1, 1])
    np.testing.assert_allclose(got["tau"], want.tau, atol=1e-12)
    assert got["weights"] == {"A": 3.0, "E": 1.0, "B": 1.0, "F": 1.0}
    code, out2, _ = run(
        capsys, "distribute", "2rrr", "--wrench", "-1,-1,0", "--weights", "3,1,1,1", "--json"
    )
    assert json.loads(out2)["tau"] == got["tau"]
    for bad, msg in (("A=0", "must be positive"), ("G=1", "unknown actuator 'G'"), ("1,2", "4")):
        code, _, err = run(capsys, "distribute", "2rrr", "--wrench", "-1,-1,0", "--weights", bad)
        assert code == 2 and "--weights" in err and msg in err


def test_named_limits_for_a_prismatic_actuator(capsys):
    mech = pk.load("stewart8")
    code, out, err = run(
        capsys,
        "distribute",
        "stewart8",
        "--wrench",
        "0,0,100,0,0,0",
        "--limits",
        "P1=2",
        "--json",
        "--gravity",
        "off",
    )
    assert code == 0, err
    got = json.loads(out)
    assert got["limits"]["P1"] == [-2.0, 2.0]
    assert got["limits"]["P2"] == [None, None]  # unbounded (JSON has no infinity)
    lo = np.full(8, -np.inf)
    hi = np.full(8, np.inf)
    lo[0], hi[0] = -2, 2
    want = pk.distribute(mech.actuation_matrix(mech.q0), [0, 0, 100, 0, 0, 0], lower=lo, upper=hi)
    np.testing.assert_allclose(got["tau"], want.tau, atol=1e-9)
    assert abs(got["tau"][0]) <= 2 + 1e-9
    code, _, err = run(
        capsys, "distribute", "stewart8", "--wrench", "0,0,100,0,0,0", "--limits", "P9=1"
    )
    assert code == 2 and "--limits: unknown actuator 'P9'" in err


def test_a_method_that_ignores_limits_is_not_called_infeasible(capsys):
    argv = ["distribute", "stewart8", "--wrench", "0,0,100,0,0,0", "--limits", "P1=2"]
    code, _, err = run(capsys, *argv, "--method", "nonredundant")
    assert code == 1 and "nonredundant ignores limits" in err
    assert "--method minmax holds this wrench within them" in err
    assert "no torques within the limits" not in err


def test_check_says_why_poses_were_not_checked(capsys, tmp_path):
    urdf = (URDF / "2rrr.urdf").read_text()
    at = urdf.index("<limit", urdf.index('<joint name="A"'))
    end = urdf.index("/>", at)
    urdf = urdf[:at] + '<limit lower="0.66" upper="0.68" effort="1" velocity="1"' + urdf[end:]
    (tmp_path / "t.urdf").write_text(urdf)
    spec = yaml.safe_load((URDF / "2rrr.yaml").read_text())
    spec.update(urdf="t.urdf")
    spec.pop("study")
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(spec))
    code, out, _ = run(capsys, "check", str(tmp_path / "t.yaml"), "--reference", "reciprocal")
    assert code == 0
    m = re.search(r"reciprocal\s+(\d+) of 20", out)
    assert m and int(m.group(1)) < 20
    missed = 20 - int(m.group(1))
    assert f"{missed} poses not checked: {missed} unreachable" in out
    assert "beyond its limits [0.66, 0.68]" in out
    code, out, _ = run(capsys, "check", str(tmp_path / "t.yaml"), "--json")
    res = json.loads(out)["results"][0]
    assert res["requested"] == 20 and res["not_checked"] == {"unreachable": missed}


def test_trajectory_says_which_coordinates_it_holds(capsys):
    code, out, _ = run(capsys, "trajectory", "2rrr", *CIRCLE)
    assert code == 0 and "rz held at the seed configuration's value" in out
    code, out, _ = run(capsys, "trajectory", "2rrr", *CIRCLE, "--hold", "rz=0")
    assert code == 0 and "held at the seed" not in out
    code, out, _ = run(
        capsys, "trajectory", "2rrr", "--waypoints", "0.07,0.25,0;0.08,0.25,0", "--wrench"
    )
    assert code == 2  # (--wrench needs its value)
    code, out, _ = run(
        capsys,
        "trajectory",
        "2rrr",
        "--waypoints",
        "0.07,0.25,0;0.08,0.25,0",
        "--wrench=-1,-1,0",
        "--samples",
        "4",
    )
    assert code == 0 and "held at the seed" not in out  # full poses hold nothing


def test_fig4_title_gives_the_pose_with_units(monkeypatch, cases):
    from pkmtorque import plots
    from pkmtorque.cli.studies import render_figures

    titles = []
    real = plots.render_figure

    def capture(fig, fmt="png"):
        titles.extend(t.get_text() for t in fig.texts)
        return real(fig, fmt)

    monkeypatch.setattr(plots, "render_figure", capture)
    r = cases[0]
    render_figures(r.study, r.key, r.name, r.scale, r.unit, r.paper, r.rates, r.paper_rates)
    fig4 = next(t for t in titles if "null-space coefficient" in t)
    flat = fig4.replace("\n", " ")
    assert re.search(r"x = [-\d.]+ m, y = [-\d.]+ m, rz = [-\d.e]+ rad", flat), flat


# ---------------------------------------------------------------------- the audit's findings
def test_huge_sample_counts_are_refused_in_one_line(capsys):
    for value in ("99999999999999999999", "10000001", "-5", "1e3", "abc"):
        code, _, err = run(capsys, "trajectory", "2rrr", *CIRCLE[:4], "--samples", value)
        assert code == 2 and "--samples" in err and err.count("\n") == 1, (value, err)


def test_a_device_as_the_path_csv_is_refused(capsys):
    code, _, err = run(capsys, "trajectory", "2rrr", "--csv", "/dev/zero", "--wrench", "-1,-1,0")
    assert code == 2 and "/dev/zero: is a device" in err and err.count("\n") == 1


def test_memory_errors_are_one_line(capsys, monkeypatch):
    def boom(*args, **kwargs):
        raise MemoryError

    monkeypatch.setattr(studies, "run_path", boom)
    code, _, err = run(capsys, "trajectory", "2rrr", *CIRCLE)
    assert code == 1 and err.startswith("error: out of memory") and err.count("\n") == 1


def test_ten_million_samples_under_a_memory_cap():
    import resource
    import subprocess
    import sys

    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))

    res = subprocess.run(
        [sys.executable, "-m", "pkmtorque", "trajectory", "2rrr", *CIRCLE[:4]]
        + ["--samples", "10000000"],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=cap,
    )
    assert res.returncode == 1, res.stderr
    assert "Traceback" not in res.stderr and res.stderr.count("\n") == 1
    assert "--samples: 10000000 samples need at least" in res.stderr


def test_csv_units_are_honoured(capsys, tmp_path, rrr2):
    rad = tmp_path / "rad.csv"
    deg = tmp_path / "deg.csv"
    rows = [(0.075, 0.25, 0.0), (0.08, 0.255, 0.05), (0.085, 0.26, 0.1)]
    rad.write_text("x,y,rz\n" + "".join(f"{x!r},{y!r},{r!r}\n" for x, y, r in rows))
    deg.write_text(
        "x [mm],y [mm],rz [deg]\n"
        + "".join(f"{x * 1000!r},{y * 1000!r},{math.degrees(r)!r}\n" for x, y, r in rows)
    )
    a, b = paths.read_csv(rad, rrr2.task), paths.read_csv(deg, rrr2.task)
    np.testing.assert_allclose(b.poses, a.poses, rtol=1e-12, atol=1e-15)
    peaks = []
    for f in (rad, deg):
        code, out, _ = run(
            capsys, "trajectory", "2rrr", "--csv", str(f), "--wrench=-1,-1,0", "--json"
        )
        assert code == 0
        peaks.append(json.loads(out)["max_abs"])
    assert peaks[0].keys() == peaks[1].keys()
    for m in peaks[0]:
        assert peaks[1][m] == pytest.approx(peaks[0][m], rel=1e-9)
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y,rz [grad]\n0.075,0.25,0\n")
    code, _, err = run(capsys, "trajectory", "2rrr", "--csv", str(bad), "--wrench=-1,-1,0")
    assert code == 2 and err.count("\n") == 1
    assert "column 3 ('rz'): unknown unit 'grad' for an angle (valid: rad, deg, °)" in err


def test_bad_directions_and_overflowing_limits_are_input_errors(capsys):
    code, _, err = run(capsys, "capability", "2rrr", "--limits", "1", "--along", "0,0,0")
    assert code == 2 and err == "error: --along: '0,0,0' is no direction (all zero)\n"
    for limits in ("1e400", "-inf:1e999"):
        code, _, err = run(capsys, "distribute", "2rrr", "--wrench=-1,-1,0", f"--limits={limits}")
        assert code == 2 and "beyond double precision (write inf for no bound)" in err
    code, out, err = run(capsys, "distribute", "2rrr", "--wrench=-1,-1,0", "--limits=-inf:inf")
    assert code == 0, err  # inf itself is no bound


def test_a_path_the_limits_cannot_hold_names_the_sample(capsys, tmp_path):
    spec = yaml.safe_load((URDF / "2rrr.yaml").read_text())
    spec["urdf"] = str(URDF / spec["urdf"])
    spec["limits"] = {a: 0.12 for a in spec["actuated"]}  # below part of the min-max peaks
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(spec))
    argv = ["trajectory", str(tmp_path / "m.yaml"), "--circle", "0.075,0.25,0.03"]
    argv += ["--samples", "40", "--wrench=-1,-1,0", "--methods", "minmax"]
    code, _, err = run(capsys, *argv)
    assert code == 1 and err.count("\n") == 1, err
    assert re.search(r"at sample \d+ the smallest violation is [0-9.e-]+ N·m; no file written", err)
