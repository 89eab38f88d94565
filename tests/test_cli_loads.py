"""The command line with weights and motion: --gravity on distribute, trajectory and report,
--period on circles, CSV time columns; the duty and loop-force tables, JSON, CSV columns and
the duty figure (pkmtorque.cli.loads)."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from PIL import Image

import pkmtorque as pk
from conftest import DATA
from pkmtorque import paths, studies
from pkmtorque.cli import main

VERTICAL = str(DATA / "vertical_2rrr.yaml")
CIRCLE = ["--circle", "0.075,0.25,0.02", "--samples", "60", "--wrench", "0,-1,0"]


def run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_distribute_carries_the_weights(capsys):
    mech = pk.load("stewart8")
    code, out, err = run(["distribute", "stewart8", "--wrench", "0,0,-10,0,0,0", "--json"], capsys)
    assert code == 0, err
    data = json.loads(out)
    assert data["gravity"] == [0.0, 0.0, -9.81]
    req = mech.required_wrench(mech.q0, wrench=[0, 0, -10, 0, 0, 0])
    np.testing.assert_allclose(list(data["required_wrench"].values()), req, atol=1e-9)
    np.testing.assert_allclose(np.asarray(data["j"]) @ data["tau"], req, atol=1e-8)
    assert data["required_wrench"]["fz"] > 200  # the platform weighs 24.5 kg
    code, out, _ = run(
        ["distribute", "stewart8", "--wrench", "0,0,-10,0,0,0", "--gravity", "off", "--json"],
        capsys,
    )
    data = json.loads(out)
    assert data["gravity"] is None
    np.testing.assert_allclose(np.asarray(data["j"]) @ data["tau"], [0, 0, -10, 0, 0, 0], atol=1e-9)
    code, out, _ = run(["distribute", "stewart8", "--wrench", "0,0,-10,0,0,0"], capsys)
    assert code == 0 and "with the weights (gravity 0, 0, -9.81 m/s²)" in out


@pytest.mark.parametrize(
    "argv,fragment",
    [
        (["--gravity", "0,-9.81"], "--gravity: expected 3 values"),
        (["--gravity", "down"], "--gravity: expected comma-separated numbers"),
    ],
)
def test_bad_gravity_is_refused(capsys, argv, fragment):
    code, out, err = run(["distribute", "2rrr", "--wrench", "-1,-1,0", *argv], capsys)
    assert code == 2 and fragment in err and out == ""


def test_trajectory_with_a_period(capsys, tmp_path):
    f = tmp_path / "prof.csv"
    argv = ["trajectory", VERTICAL, *CIRCLE, "--period", "0.5", "--methods", "minnorm,minmax"]
    code, out, err = run(argv + ["--json", "--out-csv", str(f)], capsys)
    assert code == 0, err
    data = json.loads(out)
    assert data["timed"] and data["period"] == pytest.approx(0.5)
    assert data["gravity"] == [0.0, -9.81, 0.0]
    mech = pk.load(VERTICAL)
    path, info = studies.make_path(mech, circle=[0.075, 0.25, 0.02], samples=60, period=0.5)
    st = studies.run_path(mech, path, [0, -1, 0], "minnorm,minmax", info=info, gravity=mech.gravity)
    for m in ("minnorm", "minmax"):
        duty = data["duty"][m]
        assert set(duty) >= {"max_abs", "rms", "energy"}
        np.testing.assert_allclose(list(duty["rms"].values()), st.duty[m].rms, rtol=1e-9)
        np.testing.assert_allclose(list(duty["energy"].values()), st.duty[m].energy, rtol=1e-9)
        assert data["max_abs"][m] == pytest.approx(st.max_abs[m], rel=1e-9)
        assert data["static_max_abs"][m] == pytest.approx(st.static_max_abs[m], rel=1e-9)
        assert data["loop_forces"][m]["D"]["force"] > 0
    rows = list(csv.reader(f.read_text().splitlines()))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    for col in ("t", "speed_A", "speed_F", "required_fy", "force_minmax_D", "force_minnorm_D"):
        assert col in header
    np.testing.assert_allclose(
        body[:, header.index("power_minmax_E")],
        st.tau["minmax"][:, 1] * st.loads.speed[:, 1],
    )
    np.testing.assert_allclose(body[:, header.index("t")], np.arange(60) * 0.5 / 60)
    np.testing.assert_allclose(body[:, header.index("required_fy")], st.required[:, 1])
    np.testing.assert_allclose(
        body[:, header.index("force_minmax_D")], st.loop_forces["minmax"].force_norm[:, 0]
    )
    code, out, err = run(argv, capsys)
    assert code == 0 and "duty figures over one period of 0.5 s" in out
    assert "positive work [J]" in out and "loop forces" in out and "peak |force| [N]" in out


def test_report_writes_the_duty_figure(capsys, tmp_path):
    argv = ["report", VERTICAL, *CIRCLE, "--period", "1", "--outdir", str(tmp_path), "--json"]
    code, out, err = run(argv, capsys)
    assert code == 0, err
    data = json.loads(out)
    assert set(data["figures"]) == {"fig4", "fig5", "peaks", "duty"}
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [f"vertical_2rrr_{k}.png" for k in ("duty", "fig4", "fig5", "peaks")]
    with Image.open(data["figures"]["duty"]) as im:
        im.verify()
    # untimed: no duty figure; the paper's statics with --gravity off
    code, out, _ = run(
        ["report", VERTICAL, *CIRCLE, "--outdir", str(tmp_path / "s"), "--gravity", "off"], capsys
    )
    assert code == 0 and "duty figures" not in out and "loop forces" not in out
    assert sorted(p.name for p in (tmp_path / "s").iterdir()) == [
        f"vertical_2rrr_{k}.png" for k in ("fig4", "fig5", "peaks")
    ]


def test_a_csv_time_column_times_the_path(capsys, tmp_path):
    mech = pk.load(VERTICAL)
    circle = paths.circle([0.075, 0.25], 0.02, 40, mech.task, hold={"rz": 0.0})
    f = tmp_path / "timed.csv"
    paths.write_csv(f, circle.poses, circle.task, np.arange(40) * 0.02)
    code, out, err = run(
        ["trajectory", VERTICAL, "--csv", str(f), "--wrench", "0,0,0", "--json"], capsys
    )
    assert code == 0, err
    data = json.loads(out)
    assert data["timed"] and data["period"] == pytest.approx(0.8)
    assert set(data["duty"]) == {"nonredundant", "minnorm", "minmax"}


@pytest.mark.parametrize(
    "extra,fragment",
    [
        (["--period", "0"], "--period: expected a positive time"),
        (["--period", "x"], "--period: expected comma-separated numbers"),
    ],
)
def test_bad_period_is_refused(capsys, extra, fragment):
    code, out, err = run(["trajectory", VERTICAL, *CIRCLE, *extra], capsys)
    assert code == 2 and fragment in err and out == ""


def test_period_with_a_csv_path_is_refused(capsys, tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x,y,rz\n0.075,0.25,0\n0.08,0.25,0\n")
    code, _, err = run(
        ["trajectory", VERTICAL, "--csv", str(f), "--period", "1", "--wrench", "0,0,0"], capsys
    )
    assert code == 2 and err.startswith("error: --period: a period applies to a circle")


def test_planar_gravity_normal_to_the_plane_changes_nothing(capsys):
    argv = ["trajectory", "2rrr", "--circle", "0.28,0.29,0.01", "--hold", "rz=0"]
    argv += ["--samples", "36", "--wrench", "-1,-1,0", "--json"]
    _, on, _ = run(argv, capsys)
    _, off, _ = run(argv + ["--gravity", "off"], capsys)
    on, off = json.loads(on), json.loads(off)
    assert on["max_abs"] == off["max_abs"] and on["weighs"] is False
    assert on["gravity"] == [0.0, 0.0, -9.81] and off["gravity"] is None
