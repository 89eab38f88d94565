"""Writing output files whole or not at all, one file or every file of a command.

* :func:`write_atomic`: one file, through a temporary file in the same folder and a rename.
* :class:`OutputFiles`: every output of one command: each is checked when it is claimed (before
  any work), staged into a temporary file beside it, and all are renamed into place together
  by :meth:`OutputFiles.commit`; a failure (or an interrupt) before or during the commit leaves
  none of them, and no temporary file, behind.

Refused as outputs, before any work: an empty name, a name longer than the file system allows,
a missing folder, a folder, a symbolic link, a device, FIFO or socket (never replaced by a
regular file: ``/dev/null`` stays a device), a file that is one of the command's inputs (also
through a hard link or a symbolic link), two outputs that are the same file. ``-`` means
standard output.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from .errors import InputError

__all__ = ["write_atomic", "OutputFiles", "STDOUT", "check_name_length"]

#: the output name that means standard output
STDOUT = "-"
_TMP_PREFIX = ".pkmtorque-"
_CHUNK = 1 << 20


def _new_file_mode() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def check_name_length(path: str | os.PathLike, key: str | None = None) -> None:
    """Refuse a path whose file name (or whole length) the file system cannot hold.

    Raises:
        InputError: naming the length and the limit (instead of ``OSError: File name too
            long`` later).
    """
    p = Path(path)
    name = os.fsencode(p.name)
    folder = p.parent if str(p.parent) else Path(".")
    try:
        name_max = os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    if len(name) > name_max:
        raise InputError(
            f"file name too long ({len(name)} bytes; the file system allows {name_max}): "
            f"'{p.name[:40]}...'",
            key=key,
            value=str(path),
        )
    path_max = 4096
    if len(os.fsencode(str(p.absolute()))) >= path_max:
        raise InputError(
            f"path too long (at least {path_max} bytes): '{str(path)[:40]}...'",
            key=key,
            value=str(path),
        )


def _write_fd(fd: int, data: bytes | str) -> None:
    """Write all of data to a file descriptor, in chunks (an interrupt lands between them)."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    view = memoryview(raw)
    with os.fdopen(fd, "wb") as fh:
        for start in range(0, len(view), _CHUNK):
            fh.write(view[start : start + _CHUNK])


def write_atomic(path: str | os.PathLike, data: bytes | str) -> Path:
    """Write a whole file or nothing: a temporary file in the same folder, then a rename.

    A failed or interrupted write leaves the previous file (if any) untouched and no temporary
    file behind. The new file gets the mode an ordinary new file would (mkstemp's are
    private), or the mode of the file it replaces.

    Raises:
        InputError: the folder does not exist, the path is a folder, a symbolic link or a
            special file (a device, FIFO, socket: never replaced), the name is too long, or it
            cannot be written.
    """
    if os.fspath(path).strip() == "":
        raise InputError("empty file name")
    path = Path(path)
    _check_target(path, None)
    folder = path.parent if str(path.parent) else Path(".")
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=_TMP_PREFIX, suffix=".tmp", dir=folder)
        _write_fd(fd, data)
        mode = path.stat().st_mode & 0o777 if path.exists() else _new_file_mode()
        os.chmod(tmp, mode)
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise InputError(
            f"cannot write: {exc.strerror or exc}", location=str(path), value=str(path)
        ) from None
    finally:
        if tmp is not None:
            _unlink(tmp)
    return path


def _unlink(path: str | os.PathLike) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def _check_target(path: Path, key: str | None) -> os.stat_result | None:
    """The checks every output passes before any work; returns the existing file's stat."""
    loc = str(path)
    check_name_length(path, key)
    folder = path.parent if str(path.parent) else Path(".")
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        st = None
    except NotADirectoryError:
        raise InputError(f"'{folder}' is not a folder", key=key, location=loc) from None
    except OSError as exc:
        raise InputError(f"cannot write: {exc.strerror or exc}", key=key, location=loc) from None
    if st is not None:
        if stat.S_ISLNK(st.st_mode):
            raise InputError(
                "is a symbolic link: give the file it points to (an output is replaced "
                "whole, never written through a link)",
                key=key,
                location=loc,
            )
        if stat.S_ISDIR(st.st_mode):
            raise InputError("is a folder, not a file name", key=key, location=loc)
        if not stat.S_ISREG(st.st_mode):
            raise InputError(
                "is a device, FIFO or socket, not a regular file: it is never replaced "
                f"(give '{STDOUT}' for standard output)",
                key=key,
                location=loc,
            )
    if not folder.is_dir():
        raise InputError(f"folder '{folder}' does not exist", key=key, location=loc)
    if not os.access(folder, os.W_OK | os.X_OK):
        raise InputError(f"folder '{folder}' is not writable", key=key, location=loc)
    return st


def _identity(path: str | os.PathLike) -> tuple[int, int] | None:
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return (st.st_dev, st.st_ino)


class OutputFiles:
    """Every output file of one command, written all together or not at all.

    Use it as a context manager: claim every output first (the checks run then, before any
    work), stage each one's data as it is ready, and commit at the end; leaving the block
    without a commit (an error, Ctrl-C, SIGTERM turned into an exception) removes every staged
    temporary file and leaves no output::

        with OutputFiles(inputs=[mech_file], stdout=sys.stdout) as out:
            out.claim(args.out_csv, "--out-csv")
            out.claim(args.plot, "--plot")
            ...                                   # the work
            out.stage(args.out_csv, csv_text)
            out.stage(args.plot, png_bytes)
            written = out.commit()                # every rename, or none

    Args:
        inputs: the files the command reads; an output that is one of them (same path, a
            hard link or a symbolic link to it) is refused.
        stdout: where ``-`` writes (default ``sys.stdout`` at commit time).

    Attributes:
        to_stdout: whether an output claimed ``-``.
    """

    def __init__(self, inputs: Iterable[Any] = (), stdout: Any = None):
        self._inputs: dict[tuple[int, int], str] = {}
        self._input_paths: dict[Path, str] = {}
        for p in inputs:
            if p is None:
                continue
            ident = _identity(p)
            if ident is not None:
                self._inputs[ident] = str(p)
            self._input_paths[Path(os.path.abspath(p))] = str(p)
        self._stdout = stdout
        self._claims: dict[str, tuple[Path | None, str, int]] = {}
        self._staged: dict[str, str | bytes | Path] = {}
        self._seen: dict[Any, str] = {}
        self.to_stdout = False

    # ------------------------------------------------------------------ claiming
    def claim(self, path: str | os.PathLike | None, key: str) -> None:
        """Check an output before the work (``None``: not asked for; ``-``: stdout).

        Args:
            path: the output file.
            key: what names it in errors (the option, e.g. ``--plot``).

        Raises:
            InputError: any of the refusals of the module docstring.
        """
        if path is None:
            return
        text = os.fspath(path)
        if text.strip() == "":
            raise InputError("empty file name", key=key)
        if text == STDOUT:
            if self.to_stdout:
                raise InputError(
                    f"standard output is already written by {self._seen['stdout']}", key=key
                )
            self.to_stdout = True
            self._seen["stdout"] = key
            self._claims[text] = (None, key, 0)
            return
        p = Path(text)
        st = _check_target(p, key)
        real = Path(os.path.abspath(p))
        resolved = p.resolve()
        for candidate in (real, resolved):
            if candidate in self._input_paths:
                raise InputError(
                    f"that is an input of this command ({self._input_paths[candidate]}); "
                    "choose another file name",
                    key=key,
                    location=text,
                )
        ident = (st.st_dev, st.st_ino) if st is not None else None
        if ident is not None and ident in self._inputs:
            raise InputError(
                f"that is the same file as an input of this command ({self._inputs[ident]}, "
                "a hard link); choose another file name",
                key=key,
                location=text,
            )
        for mark in (resolved, ident):
            if mark is not None and mark in self._seen:
                raise InputError(f"{self._seen[mark]} writes the same file", key=key, location=text)
        self._seen[resolved] = key
        if ident is not None:
            self._seen[ident] = key
        mode = st.st_mode & 0o777 if st is not None else _new_file_mode()
        self._claims[text] = (p, key, mode)

    # ------------------------------------------------------------------ staging
    def _claimed(self, path: str | os.PathLike) -> tuple[str, Path | None, str]:
        text = os.fspath(path)
        if text not in self._claims:
            raise KeyError(f"{text}: not claimed")
        p, key, _ = self._claims[text]
        return text, p, key

    def _temp(self, p: Path, key: str) -> str:
        folder = p.parent if str(p.parent) else Path(".")
        try:
            fd, tmp = tempfile.mkstemp(prefix=_TMP_PREFIX, suffix=".tmp", dir=folder)
        except OSError as exc:
            raise InputError(
                f"cannot write: {exc.strerror or exc}", key=key, location=str(p)
            ) from None
        os.close(fd)
        return tmp

    def stage(self, path: str | os.PathLike, data: bytes | str) -> None:
        """Write a claimed output's data into its temporary file (stdout: keep it in memory).

        Raises:
            InputError: the temporary file cannot be written (full disk, read-only folder).
        """
        text, p, key = self._claimed(path)
        if p is None:
            self._staged[text] = data
            return
        tmp = self._temp(p, key)
        self._staged[text] = Path(tmp)
        try:
            _write_fd(os.open(tmp, os.O_WRONLY | os.O_TRUNC), data)
        except OSError as exc:
            raise InputError(
                f"cannot write: {exc.strerror or exc}", key=key, location=str(p)
            ) from None

    def staging_path(self, path: str | os.PathLike) -> Path:
        """A temporary file name beside a claimed output, for a writer that writes files
        itself (e.g. the HTML export); :meth:`commit` renames it into place.

        Raises:
            InputError: the output is ``-`` (a writer of files cannot write to stdout), or the
                temporary file cannot be created.
        """
        text, p, key = self._claimed(path)
        if p is None:
            raise InputError("cannot be written to standard output: give a file name", key=key)
        tmp = Path(self._temp(p, key))
        self._staged[text] = tmp
        return tmp

    # ------------------------------------------------------------------ commit / discard
    def commit(self) -> dict[str, str]:
        """Rename every staged output into place, all or none; then write ``-`` to stdout.

        Returns:
            The option (claim key) -> the file written (``-`` for stdout).

        Raises:
            InputError: a rename failed; the outputs already renamed are put back as they
                were (the previous file restored, or the new one removed).
        """
        done: list[tuple[Path, Path | None]] = []
        written: dict[str, str] = {}
        try:
            for text, data in list(self._staged.items()):
                p, key, mode = self._claims[text]
                if p is None:
                    continue
                tmp = Path(data)  # type: ignore[arg-type]
                backup = None
                if p.exists():
                    backup = Path(self._temp(p, key))
                    _unlink(backup)
                    try:
                        os.link(p, backup)
                    except OSError:
                        backup = None
                try:
                    os.chmod(tmp, mode)
                    os.replace(tmp, p)
                except OSError as exc:
                    if backup is not None:
                        _unlink(backup)
                    raise InputError(
                        f"cannot write: {exc.strerror or exc}", key=key, location=str(p)
                    ) from None
                done.append((p, backup))
                written[key] = str(p)
                del self._staged[text]
        except BaseException:
            for p, backup in reversed(done):
                if backup is not None:
                    try:
                        os.replace(backup, p)
                    except OSError:
                        pass
                else:
                    _unlink(p)
            raise
        for _, backup in done:
            if backup is not None:
                _unlink(backup)
        for text, data in list(self._staged.items()):
            _, key, _ = self._claims[text]
            self._write_stdout(data)
            written[key] = STDOUT
            del self._staged[text]
        return written

    def _write_stdout(self, data: Any) -> None:
        stream = self._stdout if self._stdout is not None else sys.stdout
        if isinstance(data, bytes):
            buf = getattr(stream, "buffer", None)
            if buf is None:
                raise InputError("standard output takes no binary data here", key="-")
            stream.flush()
            buf.write(data)
            buf.flush()
        else:
            stream.write(data)
            stream.flush()

    def discard(self) -> None:
        """Remove every staged temporary file (nothing is renamed)."""
        for data in self._staged.values():
            if isinstance(data, Path):
                _unlink(data)
        self._staged.clear()

    def __enter__(self) -> OutputFiles:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.discard()
