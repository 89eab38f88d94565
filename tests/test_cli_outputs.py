"""The outputs of a command: all or none, never an input, never a special file, '-' for stdout,
clean errors for impossible names, and no file left behind by SIGTERM or Ctrl-C."""

from __future__ import annotations

import contextlib
import os
import signal
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml

from pkmtorque.cli import main

ROOT = Path(__file__).resolve().parent.parent
URDF = ROOT / "urdf"
CIRCLE = ["--circle", "0.075,0.25,0.03", "--wrench", "-1,-1,0", "--samples", "12"]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(err: str) -> bool:
    return err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err


@contextlib.contextmanager
def unwritable_folder(tmp_path: Path):
    """A folder no file can be created in, as root too (chmod, then chattr +i; else /sys)."""
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    immutable = False
    try:
        probe = ro / "probe"
        try:
            probe.write_text("x")
        except OSError:
            yield ro
            return
        probe.unlink()
        immutable = subprocess.run(["chattr", "+i", str(ro)], capture_output=True).returncode == 0
        if immutable:
            try:
                probe.write_text("x")
            except OSError:
                yield ro
                return
        yield Path("/sys")
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(ro)], capture_output=True)
        ro.chmod(0o755)


def test_a_failing_plot_leaves_no_csv(capsys, tmp_path):
    csv = tmp_path / "profiles.csv"
    with unwritable_folder(tmp_path) as ro:
        code, out, err = run(
            capsys, "trajectory", "2rrr", *CIRCLE, "--out-csv", str(csv), "--plot", f"{ro}/f.png"
        )
        assert code == 2 and one_line_error(err) and "--plot" in err
        assert not (ro / "f.png").exists()
    assert not csv.exists()
    assert sorted(os.listdir(tmp_path)) == ["ro"]  # no temporary file either


def test_figures_into_an_unwritable_outdir_leave_nothing(capsys, tmp_path):
    with unwritable_folder(tmp_path) as ro:
        code, _, err = run(
            capsys, "report", "2rrr", *CIRCLE, "--outdir", str(ro / "figs"), "--json"
        )
        assert code == 2 and one_line_error(err) and "--outdir" in err
        assert not (ro / "figs").exists()


@pytest.mark.parametrize("how", ["hardlink", "symlink"])
def test_an_output_that_is_the_mechanism_file_is_refused(capsys, tmp_path, how):
    data = yaml.safe_load((URDF / "2rrr.yaml").read_text())
    data["urdf"] = str(URDF / "2rrr.urdf")
    mech = tmp_path / "m.yaml"
    mech.write_text(yaml.safe_dump(data, sort_keys=False))
    before = mech.read_bytes()
    alias = tmp_path / "alias.csv"
    if how == "hardlink":
        os.link(mech, alias)
    else:
        alias.symlink_to(mech)
    code, out, err = run(capsys, "trajectory", str(mech), *CIRCLE, "--out-csv", str(alias))
    assert code == 2 and one_line_error(err) and "--out-csv" in err and out == ""
    assert mech.read_bytes() == before


def test_special_files_are_never_replaced(capsys, tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for target in ("/dev/null", str(fifo), "/dev/stdout"):
        code, _, err = run(capsys, "trajectory", "2rrr", *CIRCLE, "--out-csv", target)
        assert code == 2 and one_line_error(err) and target in err, err
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_dash_writes_the_csv_to_stdout_and_the_report_to_stderr(capsys):
    code, out, err = run(capsys, "trajectory", "2rrr", *CIRCLE, "--out-csv", "-")
    assert code == 0
    lines = out.splitlines()
    assert lines[0].startswith("sample,x,y,rz,tau_") and len(lines) == 13
    assert "max |tau|" in err and "max |tau|" not in out
    code, _, err = run(capsys, "trajectory", "2rrr", *CIRCLE, "--out-csv", "-", "--json")
    assert code == 2 and one_line_error(err) and "--out-csv" in err
    code, _, err = run(capsys, "trajectory", "2rrr", *CIRCLE, "--html", "-")
    assert code == 2 and one_line_error(err) and "--html" in err


@pytest.mark.parametrize("option", ["--out-csv", "--plot", "--html"])
def test_a_300_character_name_is_a_clean_error(capsys, tmp_path, option):
    name = str(tmp_path / ("a" * 300 + ".png"))
    code, out, err = run(capsys, "trajectory", "2rrr", *CIRCLE, option, name)
    assert code == 2 and one_line_error(err) and f"{option}: file name too long" in err


def test_a_300_character_name_everywhere_else(capsys, tmp_path):
    long = str(tmp_path / ("b" * 300))
    for argv in (
        ["info", long + ".yaml"],
        ["show", "2rrr", "--html", long + ".html"],
        ["report", "2rrr", *CIRCLE, "--outdir", long],
        ["trajectory", "2rrr", "--csv", long + ".csv", "--wrench", "-1,-1,0"],
    ):
        code, _, err = run(capsys, *argv)
        assert code == 2 and one_line_error(err) and "too long" in err, (argv, err)


_KILLER = textwrap.dedent(
    """
    import os, signal, sys, time
    from pkmtorque import fileio
    from pkmtorque.cli import main

    real = fileio.OutputFiles.stage

    def stage(self, path, data):  # the signal arrives while the outputs are being written
        real(self, path, data)
        os.kill(os.getpid(), getattr(signal, sys.argv[1]))
        time.sleep(30)

    fileio.OutputFiles.stage = stage
    sys.exit(main(sys.argv[2:]))
    """
)


@pytest.mark.parametrize("sig,code", [("SIGTERM", 143), ("SIGINT", 130)])
def test_a_signal_during_the_write_leaves_no_file(tmp_path, sig, code):
    out = tmp_path / "out"
    out.mkdir()
    argv = ["trajectory", "2rrr", *CIRCLE, "--out-csv", str(out / "p.csv")]
    argv += ["--plot", str(out / "p.png")]
    res = subprocess.run(
        [sys.executable, "-c", _KILLER, sig, *argv], capture_output=True, text=True, timeout=120
    )
    assert res.returncode == code, res.stderr
    assert res.stderr.strip().splitlines()[-1] in ("error: terminated", "error: interrupted")
    assert "Traceback" not in res.stderr
    assert os.listdir(out) == []  # neither the outputs nor a temporary file
    assert signal.getsignal(signal.SIGTERM) is not None  # (this process is untouched)


def test_a_fifo_as_an_input_never_blocks(tmp_path):
    """A FIFO nobody writes to: the path CSV reads as empty, a mechanism file is refused;
    both at once, not after waiting for a writer."""
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for argv in (
        ["trajectory", "2rrr", "--csv", str(fifo), "--wrench", "-1,-1,0"],
        ["info", str(fifo)],
    ):
        res = subprocess.run(
            [sys.executable, "-m", "pkmtorque", *argv], capture_output=True, text=True, timeout=60
        )
        assert res.returncode == 2 and one_line_error(res.stderr), res.stderr
