"""Outputs written whole or not at all (pkmtorque.fileio): one file, every file of a command."""

from __future__ import annotations

import io
import os
import stat

import pytest

from pkmtorque.errors import InputError
from pkmtorque.fileio import OutputFiles, check_name_length, write_atomic


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".pkmtorque-"))


# ---------------------------------------------------------------------- write_atomic
def test_write_atomic_writes_and_keeps_mode(tmp_path):
    f = tmp_path / "a.txt"
    write_atomic(f, "one")
    assert f.read_text() == "one"
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~mask
    f.chmod(0o640)
    write_atomic(f, b"two")
    assert f.read_bytes() == b"two" and stat.S_IMODE(f.stat().st_mode) == 0o640
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("special", ["/dev/null", "/dev/zero"])
def test_write_atomic_never_replaces_a_device(special):
    before = os.stat(special)
    with pytest.raises(InputError, match="is a device, FIFO or socket"):
        write_atomic(special, "x")
    after = os.stat(special)
    assert stat.S_ISCHR(after.st_mode) and after.st_ino == before.st_ino


def test_write_atomic_refuses_links_fifos_folders(tmp_path):
    target = tmp_path / "target.txt"
    target.write_text("keep")
    link = tmp_path / "link.txt"
    link.symlink_to(target)
    with pytest.raises(InputError, match="symbolic link"):
        write_atomic(link, "x")
    assert link.is_symlink() and target.read_text() == "keep"
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(InputError, match="FIFO"):
        write_atomic(fifo, "x")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    with pytest.raises(InputError, match="is a folder"):
        write_atomic(tmp_path, "x")
    with pytest.raises(InputError, match="does not exist"):
        write_atomic(tmp_path / "no" / "f.txt", "x")
    with pytest.raises(InputError, match="empty file name"):
        write_atomic("", "x")
    assert _leftovers(tmp_path) == []


def test_long_names_are_refused_cleanly(tmp_path):
    long = tmp_path / ("a" * 300 + ".csv")
    with pytest.raises(InputError, match=r"file name too long \(304 bytes"):
        write_atomic(long, "x")
    with pytest.raises(InputError, match="--plot: file name too long"):
        check_name_length(long, "--plot")
    check_name_length(tmp_path / ("a" * 250), "--plot")  # within the limit


# ---------------------------------------------------------------------- OutputFiles
def test_every_output_or_none(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.png"
    with OutputFiles() as out:
        out.claim(a, "--out-csv")
        out.claim(b, "--plot")
        out.stage(a, "csv\n")
        out.stage(b, b"\x89PNG")
        assert not a.exists() and not b.exists()  # staged, not yet in place
        written = out.commit()
    assert written == {"--out-csv": str(a), "--plot": str(b)}
    assert a.read_text() == "csv\n" and b.read_bytes() == b"\x89PNG"
    assert _leftovers(tmp_path) == []


def test_a_failure_before_the_commit_leaves_nothing(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.png"
    with pytest.raises(RuntimeError):
        with OutputFiles() as out:
            out.claim(a, "--out-csv")
            out.claim(b, "--plot")
            out.stage(a, "csv\n")
            raise RuntimeError("the plot failed")
    assert sorted(os.listdir(tmp_path)) == []


def test_a_rename_failing_midway_puts_everything_back(tmp_path, monkeypatch):
    a, b = tmp_path / "a.csv", tmp_path / "b.png"
    a.write_text("old a")
    with OutputFiles() as out:
        out.claim(a, "--out-csv")
        out.claim(b, "--plot")
        out.stage(a, "new a")
        out.stage(b, b"new b")
        real = os.replace
        calls = []

        def failing(src, dst):
            calls.append(dst)
            if os.fspath(dst) == os.fspath(b):
                raise OSError(28, "No space left on device")
            return real(src, dst)

        monkeypatch.setattr(os, "replace", failing)
        with pytest.raises(InputError, match="--plot: cannot write: No space left"):
            out.commit()
        monkeypatch.setattr(os, "replace", real)
    assert a.read_text() == "old a" and not b.exists()  # a restored, b never made
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("kind", ["same", "hardlink", "symlink_dir"])
def test_an_output_that_is_an_input_is_refused(tmp_path, kind):
    src = tmp_path / "mech.yaml"
    src.write_text("name: m\n")
    if kind == "same":
        out_path = src
    elif kind == "hardlink":
        out_path = tmp_path / "copy.yaml"
        os.link(src, out_path)
    else:
        (tmp_path / "sub").mkdir()
        (tmp_path / "alias").symlink_to(tmp_path, target_is_directory=True)
        out_path = tmp_path / "alias" / "mech.yaml"
    with OutputFiles(inputs=[src]) as out:
        with pytest.raises(InputError, match="input of this command"):
            out.claim(out_path, "--out-csv")
    assert src.read_text() == "name: m\n"


def test_two_outputs_on_one_file_and_two_on_stdout_are_refused(tmp_path):
    with OutputFiles() as out:
        out.claim(tmp_path / "a.csv", "--out-csv")
        with pytest.raises(InputError, match="--plot: .*--out-csv writes the same file"):
            out.claim(tmp_path / "." / "a.csv", "--plot")
        out.claim("-", "--out-csv")
        with pytest.raises(InputError, match="already written by --out-csv"):
            out.claim("-", "--plot")


def test_dash_is_standard_output(tmp_path):
    buf = io.StringIO()
    with OutputFiles(stdout=buf) as out:
        out.claim("-", "--out-csv")
        assert out.to_stdout
        out.stage("-", "a,b\n1,2\n")
        assert buf.getvalue() == ""  # nothing before the commit
        assert out.commit() == {"--out-csv": "-"}
    assert buf.getvalue() == "a,b\n1,2\n"
    with OutputFiles() as out:
        out.claim("-", "--html")
        with pytest.raises(InputError, match="standard output"):
            out.staging_path("-")


def test_staging_path_for_writers_of_files(tmp_path):
    page = tmp_path / "p.html"
    with OutputFiles() as out:
        out.claim(page, "--html")
        tmp = out.staging_path(page)
        assert tmp.parent == tmp_path and tmp.name.startswith(".pkmtorque-")
        write_atomic(tmp, "<html></html>")  # what the viewer's export does
        assert not page.exists()
        out.commit()
    assert page.read_text() == "<html></html>" and _leftovers(tmp_path) == []


def test_unwritable_folder_is_refused_before_the_work(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with OutputFiles() as out:
            if os.access(ro, os.W_OK):  # root: access() says yes; the staging then fails
                out.claim(ro / "f.png", "--plot")
            else:
                with pytest.raises(InputError, match="--plot: .*is not writable"):
                    out.claim(ro / "f.png", "--plot")
    finally:
        ro.chmod(0o755)
    with OutputFiles() as out:  # a folder nobody can create files in, root included
        if not os.access("/sys", os.W_OK):
            with pytest.raises(InputError, match="is not writable"):
                out.claim("/sys/f.png", "--plot")
            return
        out.claim("/sys/f.png", "--plot")
        with pytest.raises(InputError, match="--plot: cannot write"):
            out.stage("/sys/f.png", b"x")
