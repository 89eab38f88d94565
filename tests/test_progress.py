"""Progress bars (pkmtorque.progress): after a second, on a terminal, --progress/--no-progress;
the command line run under a real pseudo-terminal."""

from __future__ import annotations

import fcntl
import io
import os
import pty
import re
import select
import struct
import subprocess
import sys
import termios
import time

import pytest

from pkmtorque.progress import ProgressBar, make_progress


class FakeTTY(io.StringIO):
    def isatty(self):
        return True


def test_silent_before_the_delay():
    s = FakeTTY()
    with ProgressBar(stream=s, delay=30.0) as bar:
        for k in range(1, 51):
            bar("work", k, 50)
    assert bar.enabled and bar.calls == 50 and s.getvalue() == ""


def test_stages_drawn_after_the_delay():
    s = FakeTTY()
    with ProgressBar(stream=s, delay=0.0, ticker=False) as bar:
        for k in range(1, 4):
            bar("path IK", k, 3)
    assert "path IK" in s.getvalue() and "%|" in s.getvalue()


def test_the_ticker_shows_a_run_that_reports_no_stage():
    s = FakeTTY()
    with ProgressBar(stream=s, delay=0.2, label="pkmtorque info") as bar:
        time.sleep(1.6)  # a long load: no update at all
        assert "pkmtorque info: 1 s" in s.getvalue()
    assert bar.calls == 0


def test_stop_ends_drawing_for_good():
    s = FakeTTY()
    bar = ProgressBar(stream=s, delay=0.0)
    bar("a", 1, 4)
    bar.stop()
    drawn = s.getvalue()
    bar("a", 2, 4)
    time.sleep(0.6)
    assert s.getvalue() == drawn


def test_enabled_decides_over_the_terminal_and_json():
    assert not ProgressBar(stream=io.StringIO()).enabled  # not a terminal
    assert ProgressBar(stream=FakeTTY(), ticker=False).enabled
    assert not make_progress(True, stream=FakeTTY()).enabled  # JSON: off by default
    assert make_progress(True, stream=io.StringIO(), enabled=True).enabled  # --progress
    assert not make_progress(False, stream=FakeTTY(), enabled=False).enabled  # --no-progress


# ---------------------------------------------------------------------- under a real pty
#: a run that lasts well over a second after the bar starts, even on a fast idle machine
LONG = ["trajectory", "2rrr", "--circle", "0.075,0.25,0.03", "--wrench", "-1,-1,0"]
LONG += ["--samples", "200000"]  # several seconds however fast the route gets
#: a short run, for the flags: drawn from the start (the delay set to 0 in the child)
SHORT = [*LONG[:-1], "2000"]
_NO_DELAY = (
    "import sys, pkmtorque.progress as p; p.DELAY = 0.0; "
    "from pkmtorque.cli import main; sys.exit(main(sys.argv[1:]))"
)


def _command(argv: list[str], delay: bool) -> list[str]:
    if delay:
        return [sys.executable, "-m", "pkmtorque", *argv]
    return [sys.executable, "-c", _NO_DELAY, *argv]


def _run_on_pty(argv: list[str], size=(24, 100), delay=True) -> tuple[int, str, str]:
    """Run the command line with stderr on a pseudo-terminal; returns (code, stdout, pty)."""
    master, slave = pty.openpty()
    if size:
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", size[0], size[1], 0, 0))
    proc = subprocess.Popen(
        _command(argv, delay), stdout=subprocess.PIPE, stderr=slave, stdin=subprocess.DEVNULL
    )
    os.close(slave)
    seen = bytearray()
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the child closed its end
                break
            if not chunk:
                break
            seen += chunk
        elif proc.poll() is not None:
            break
    out = proc.stdout.read().decode()
    proc.wait(timeout=60)
    os.close(master)
    return proc.returncode, out, seen.decode(errors="replace")


@pytest.mark.slow
def test_a_long_run_draws_a_bar_on_a_terminal():
    """The default: nothing for a second, then the bar, on the terminal only."""
    t0 = time.monotonic()
    code, out, tty = _run_on_pty(LONG)
    elapsed = time.monotonic() - t0
    assert code == 0 and "max |tau|" in out
    assert elapsed > 2.0, "the run is meant to last more than the delay"
    # a phase's bar (path IK, the loads, the distribution: whichever runs past the delay)
    assert re.search(r"(path IK|loads|distribution): +\d+%\|", tty), tty[-500:]
    assert "\x1b" not in out and "%|" not in out  # the report is clean


def test_a_terminal_without_a_size_still_gets_a_bar():
    code, out, tty = _run_on_pty(SHORT, size=None, delay=False)  # a bare pty reports 0 x 0
    assert code == 0 and "%|" in tty


def test_no_progress_draws_nothing_on_a_terminal():
    code, out, tty = _run_on_pty(SHORT, delay=False)
    assert code == 0 and "%|" in tty  # (drawn without the flag)
    code, out, tty = _run_on_pty([*SHORT, "--no-progress"], delay=False)
    assert code == 0 and "max |tau|" in out and tty == ""
    code, out, tty = _run_on_pty([*SHORT, "--json"], delay=False)
    assert code == 0 and out.startswith("{") and tty == ""  # JSON: no bar unless --progress


def test_progress_draws_without_a_terminal():
    res = subprocess.run(
        _command([*SHORT, "--progress"], delay=False), capture_output=True, text=True, timeout=300
    )
    assert res.returncode == 0 and "%|" in res.stderr  # a stage's bar (path IK, distribution)
    res = subprocess.run(_command(SHORT, delay=False), capture_output=True, text=True, timeout=300)
    assert res.returncode == 0 and res.stderr == ""  # a pipe: no bar by default
