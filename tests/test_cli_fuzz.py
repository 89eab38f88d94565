"""A fuzz test of the command line: random command lines built from its real option set
(read from the parser itself, so new options are fuzzed as soon as they exist), with hostile
values (huge numbers, NaN, empty cells, special files, 300-character names, inputs as outputs).
Never a traceback, exit codes 0, 1 and 2 only, and a non-zero exit ends in one 'error:' line."""

from __future__ import annotations

import contextlib
import io
import os
import stat
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pkmtorque.cli import build_parser, main

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "tests" / "data"

#: options left out: the live viewer waits for Ctrl-C
SKIP = {"--open"}
TABLE = {
    cmd: {o: kind for o, kind in opts.items() if o not in SKIP}
    for cmd, opts in build_parser().option_table().items()
}


@pytest.fixture(scope="module")
def place(tmp_path_factory):
    """A folder to run in, with an input CSV, a hard link to a mechanism file and a FIFO."""
    d = tmp_path_factory.mktemp("fuzz")
    (d / "in.csv").write_text("x,y,rz\n0.075,0.25,0\n0.08,0.255,0\n0.085,0.26,0\n")
    (d / "deg.csv").write_text("x [mm],y [mm],rz [deg]\n75,250,0\n80,255,1\n")
    mech = DATA / "planar_bar_2rrr.yaml"
    (d / "m.yaml").write_text(mech.read_text())
    for f in mech.parent.glob("planar_bar_2rrr.urdf"):
        (d / f.name).write_text(f.read_text())
    os.link(d / "m.yaml", d / "link.yaml")
    os.mkfifo(d / "fifo")
    (d / "sub").mkdir()
    return d


MECHS = ["2rrr", "3rrr", "4rrr", "stewart8", "delta4", "nope", "", "m.yaml", "link.yaml"]
MECHS += ["/dev/null", "in.csv", "sub", "a" * 300 + ".yaml", "fifo", "-"]
NUMBERS = ["0", "1", "2", "3", "-1", "-0", "1e308", "-1e308", "nan", "inf", "1e-300", "abc"]
NUMBERS += ["99999999999999999999", "1e3", "3.5", "", " ", "0x10"]
VECTORS = ["-1,-1,0", "0.075,0.25,0.03", "0.08,0.26,0.1", "0,0,100,0,0,0", "1,2", "a,b,c"]
VECTORS += [",", "1,,2", "nan,0,0", "1e308,1e308,1e308", "0.07,0.25;0.08,0.26", ";", "0,0,0"]
VECTORS += ["0.07,0.25,0;0.08,0.25,0", "1;2;3", "0,0,1"]
NAMES = ["x=1", "rz=0.1", "rz=abc", "z=1", "A=2", "P1=2", "A=0", "rz", "=", "A=1:2", "2:1"]
NAMES += ["minmax", "minnorm,minmax", "nullspace", "weighted", "nonredundant", "foo", "x,y,rz"]
NAMES += ["x,y", "y,z", "q", "tool", "bar", "effector", "2rrr", "2rrr,3rrr", "2rrr,2rrr"]
FILES = ["out.csv", "out.png", "out.svg", "out.pdf", "out.html", "out.txt", "-", "/dev/null"]
FILES += ["/dev/stdout", "fifo", "sub", "m.yaml", "link.yaml", "in.csv", "no/such/f.png"]
FILES += ["b" * 300 + ".png", "figs", "deg.csv", "/dev/zero"]
VALUES = NUMBERS + VECTORS + NAMES + FILES


def _argument(option: str, kind) -> st.SearchStrategy[list[str]]:
    if kind == "flag":
        return st.just([option])
    if isinstance(kind, tuple):
        return st.sampled_from([*map(str, kind), "bogus"]).map(lambda v: [option, v])
    return st.sampled_from(VALUES).map(lambda v: [option, v])


@st.composite
def command_lines(draw) -> list[str]:
    command = draw(st.sampled_from(sorted(TABLE)))
    opts = TABLE[command]
    argv = [command]
    if opts.get("positional", 0):
        argv.append(draw(st.sampled_from(MECHS)))
    names = sorted(o for o in opts if o.startswith("--"))
    chosen = draw(st.lists(st.sampled_from(names), max_size=5)) if names else []
    for option in chosen:
        argv += draw(_argument(option, opts[option]))
    if command == "reproduce" and "--cases" not in chosen:
        argv += ["--cases", "2rrr"]  # one case keeps an example short
    return argv


def _run(argv: list[str], cwd: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(argv)
    finally:
        os.chdir(here)
    return code, out.getvalue(), err.getvalue()


@settings(
    max_examples=int(os.environ.get("PKMTORQUE_FUZZ_EXAMPLES", "50")),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(argv=command_lines())
def test_random_command_lines_never_end_in_a_traceback(place, argv):
    code, out, err = _run(argv, place)
    assert code in (0, 1, 2), (argv, code, err)
    assert "Traceback" not in err, (argv, err)
    if code != 0:
        lines = err.strip().splitlines()
        assert lines and lines[-1].startswith("error: "), (argv, err)
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    assert (place / "m.yaml").read_text() == (DATA / "planar_bar_2rrr.yaml").read_text()
    assert stat.S_ISFIFO(os.lstat(place / "fifo").st_mode)
    assert not [p for p in place.iterdir() if p.name.startswith(".pkmtorque-")], argv


def test_the_fuzzed_option_set_is_the_real_one():
    """Every command and its options are drawn from the parser: nothing to keep in sync."""
    assert {"info", "jacobian", "check", "distribute", "trajectory", "report", "reproduce"} <= set(
        TABLE
    )
    assert {"--samples", "--hold", "--out-csv", "--plot", "--html", "--progress"} <= set(
        TABLE["trajectory"]
    )
    assert TABLE["check"]["--reference"] == ("reciprocal", "choi2rrr")
