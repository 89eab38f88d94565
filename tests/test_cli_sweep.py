"""``pkmtorque sweep`` (cli/sweep.py): the rows of pk.sweep in CSV, Parquet or JSON, options
checked before any work, errors one line naming the option, interrupted sweeps writing the
rows they finished."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

import pkmtorque as pk
from conftest import ROOT, URDF
from pkmtorque.cli import main

EXAMPLE = ROOT / "examples" / "sweep_2rrr.yaml"


def write(tmp_path, name="s.yaml", **changes):
    data = {
        "mechanism": str(URDF / "2rrr_param.yaml"),
        "parameters": {"l1": [0.19, 0.21, 0.23], "l3": [0.15, 1.0]},
        "path": {"circle": [0.075, 0.25, 0.02], "samples": 30, "hold": {"rz": 0.0}},
        "wrench": [-1.0, -1.0, 0.0],
        "methods": ["minnorm", "minmax"],
        **changes,
    }
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def spec_and_rows(tmp_path_factory):
    path = write(tmp_path_factory.mktemp("cli"))
    return path, pk.sweep(path, workers=0)


def test_csv_holds_the_rows_of_the_api(spec_and_rows, tmp_path, capsys):
    spec, res = spec_and_rows
    out = tmp_path / "rows.csv"
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(out)]) == 0
    assert out.read_text() == res.to_csv()
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 6 and sum(r["error_type"] == "AssemblyError" for r in rows) == 3
    text = capsys.readouterr().out
    assert "6 designs: 3 fine, 3 failed (3 AssemblyError)" in text
    assert f"wrote {out} (6 rows)" in text and "best by minmax: design" in text


def test_csv_on_standard_output(spec_and_rows, capsys):
    spec, res = spec_and_rows
    assert main(["sweep", str(spec), "--workers", "0", "--out", "-"]) == 0
    captured = capsys.readouterr()
    assert captured.out == res.to_csv()
    assert "6 designs: 3 fine, 3 failed" in captured.err and "wrote" not in captured.err


def test_parquet(spec_and_rows, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    spec, res = spec_and_rows
    out = tmp_path / "rows.parquet"
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(out)]) == 0
    assert pq.read_table(out).to_pylist() == res.rows


def test_json(spec_and_rows, capsys):
    spec, res = spec_and_rows
    assert main(["sweep", str(spec), "--workers", "0", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["rows"] == json.loads(json.dumps(res.rows)) and d["interrupted"] is False
    assert d["failures"] == {"AssemblyError": 3} and d["study"]["kind"] == "circle"


def test_the_bundled_example_on_a_local_cluster(tmp_path, capsys):
    out = tmp_path / "e.csv"
    assert main(["sweep", str(EXAMPLE), "--workers", "2", "--out", str(out)]) == 0
    assert out.read_text() == pk.sweep(EXAMPLE, workers=0).to_csv()
    assert "run on Dask (2 workers)" in capsys.readouterr().out


def test_arg_fixes_an_argument_of_every_design(tmp_path, capsys):
    spec = write(tmp_path, parameters={"l1": [0.2, 0.22]})
    assert main(["sweep", str(spec), "--workers", "0", "--arg", "b=0.17", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    want = pk.sweep(spec, workers=0, args={"b": 0.17})
    assert got["rows"] == want.rows and got["args"] == {"b": "0.17"}
    assert want.rows != pk.sweep(spec, workers=0).rows


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (["--out", "x.txt"], "x.txt: --out: unknown file kind '.txt' (valid: .csv, .parquet"),
        (["--out", "nofolder/x.csv"], "--out: folder 'nofolder' does not exist"),
        (["--out", "-", "--json"], "--out: standard output carries the JSON"),
        (["--scheduler", "tcp://a:1", "--workers", "2"], "--workers: is for a local cluster"),
        (["--workers", "-1"], "--workers: expected a number of worker processes >= 0"),
        (["--arg", "l1=0.2"], "--arg: 'l1' is a swept parameter"),
        (["--arg", "q=0.2"], "--arg: unknown xacro argument 'q'"),
        (["--arg", "q"], "--arg: expected NAME=VALUE"),
    ],
)
def test_bad_options_exit_2_before_any_work(
    spec_and_rows, tmp_path, monkeypatch, extra, fragment, capsys
):
    spec, _ = spec_and_rows
    monkeypatch.chdir(tmp_path)
    assert main(["sweep", str(spec), *extra]) == 2
    err = capsys.readouterr().err
    assert fragment in err and err.count("\n") == 1


def test_the_sweep_file_is_never_overwritten(spec_and_rows, capsys):
    spec, _ = spec_and_rows
    before = spec.read_text()
    copy = spec.with_suffix(".csv")
    copy.write_text("keep me")
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(URDF / "2rrr_param.yaml")]) == 2
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(spec)]) == 2
    poses = spec.parent / "poses.csv"
    poses.write_text("x,y,rz\n0.075,0.25,0\n0.08,0.25,0\n")
    with_csv = write(spec.parent, "c.yaml", path={"csv": "poses.csv"})
    capsys.readouterr()
    assert main(["sweep", str(with_csv), "--workers", "0", "--out", str(poses)]) == 2
    assert poses.read_text().startswith("x,y,rz")
    assert "that is an input of this command" in capsys.readouterr().err
    assert spec.read_text() == before and copy.read_text() == "keep me"


def test_errors_in_the_sweep_file_name_its_line(tmp_path, capsys):
    spec = write(tmp_path, wrench=[1, 2])
    assert main(["sweep", str(spec), "--workers", "0"]) == 2
    err = capsys.readouterr().err
    line = next(k for k, t in enumerate(spec.read_text().splitlines(), 1) if "wrench" in t)
    assert err == f"error: {spec}:{line}: wrench: expected 3 values (fx, fy, mz), got 2\n"


def test_a_nominal_design_that_cannot_assemble_exits_1(tmp_path, capsys):
    spec = write(tmp_path)
    assert main(["sweep", str(spec), "--workers", "0", "--arg", "b=1.0"]) == 1
    assert "cannot close the loops" in capsys.readouterr().err


def test_an_unreachable_scheduler_names_the_option(spec_and_rows, monkeypatch, capsys):
    from pkmtorque.sweeps import run

    monkeypatch.setattr(run, "CONNECT_TIMEOUT", "1s")
    spec, _ = spec_and_rows
    assert main(["sweep", str(spec), "--scheduler", "tcp://127.0.0.1:1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(
        "error: --scheduler: cannot reach the Dask scheduler at tcp://127.0.0.1:1"
    )


# ------------------------------------------------------------------ interrupted
def test_sigterm_writes_the_rows_finished(spec_and_rows, tmp_path, monkeypatch, capsys):
    """SIGTERM after the third design: the three rows are written whole, and said so."""
    from pkmtorque.progress import ProgressBar

    spec, res = spec_and_rows

    def call(self, label, done, total):
        if done == 3:
            os.kill(os.getpid(), signal.SIGTERM)

    monkeypatch.setattr(ProgressBar, "__call__", call)
    out = tmp_path / "part.csv"
    assert main(["sweep", str(spec), "--workers", "0", "--out", str(out), "--json"]) == 143
    rows = list(csv.DictReader(out.open()))
    assert [int(r["design"]) for r in rows] == [0, 1, 2]
    assert out.read_text().splitlines()[1:] == res.to_csv().splitlines()[1:4]
    captured = capsys.readouterr()
    assert json.loads(captured.out)["interrupted"] is True
    assert captured.err == f"interrupted: 3 of 6 designs finished; wrote them to {out}\n"
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # restored


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_real_signal_to_the_process_group(tmp_path, sig):
    """Ctrl-C at a terminal reaches the whole process group: the sweep stops, writes the
    rows it finished and exits 130, without a traceback."""
    spec = write(
        tmp_path,
        parameters=None,
        samples=400,
        ranges={"l1": [0.18, 0.22], "l4": [0.18, 0.22]},
    )
    data = yaml.safe_load(spec.read_text())
    del data["parameters"]
    spec.write_text(yaml.safe_dump(data))
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    out = tmp_path / "rows.csv"
    env = {**os.environ, "TMPDIR": str(tmp)}
    cmd = [sys.executable, "-m", "pkmtorque", "sweep", str(spec), "--workers", "0"]
    proc = subprocess.Popen(
        [*cmd, "--out", str(out)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    deadline = time.time() + 120
    while not any(p.name.startswith("pkmtorque-sweep-") for p in tmp.iterdir()):
        assert time.time() < deadline and proc.poll() is None, proc.communicate()
        time.sleep(0.2)
    time.sleep(1.0)  # some designs done
    os.killpg(proc.pid, sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == (130 if sig == signal.SIGINT else 143), stderr
    assert "Traceback" not in stderr
    n = int(stderr.split("interrupted: ")[1].split(" of ")[0])
    assert stderr.endswith(f"interrupted: {n} of 400 designs finished; wrote them to {out}\n")
    assert 0 <= n < 400
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == n and all(r["max_abs_minmax"] for r in rows)
    assert not any(Path(tmp).iterdir()), "the bundle's folder is removed at exit"
