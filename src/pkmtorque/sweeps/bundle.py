"""A mechanism's description as text, to rebuild it where its files are not.

The workers of a sweep may run on other machines: they get a :class:`MechanismBundle`, the
text of every file the mechanism was read from (its YAML, its URDF or xacro file and the
files that one includes; meshes are not needed to build the model), laid out as on the
user's disk relative to their common folder. A worker writes them once into a temporary
folder of its own (:meth:`MechanismBundle.folder`: in a Dask worker's scratch space, else
the system's temporary folder; removed when the process exits) and reads
the mechanism from there with each design's xacro arguments (:meth:`MechanismBundle.load`).
"""

from __future__ import annotations

import atexit
import hashlib
import os
import shutil
import sys
import tempfile
import threading
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import TYPE_CHECKING, Any

from ..errors import InputError

if TYPE_CHECKING:  # annotations only
    from ..mechanism import Mechanism
    from ..spec import MechanismSpec

__all__ = ["MechanismBundle", "source_files"]

# digest -> the folder this process wrote the bundle into
_FOLDERS: dict[str, Path] = {}
_FOLDERS_LOCK = threading.Lock()


def _remove_folders() -> None:
    for folder in _FOLDERS.values():
        shutil.rmtree(folder, ignore_errors=True)


atexit.register(_remove_folders)


def source_files(spec: MechanismSpec) -> list[Path]:
    """The files a spec was read from (resolved): its own file, its model file, the URDFs of
    its parts and what its xacro file includes."""
    paths = [Path(p) for p in (spec.path, spec.model_file) if p is not None]
    paths += [Path(p.file) for p in getattr(spec, "parts", ())]  # URDFs composed of parts
    if spec.xacro is not None:
        paths += list(spec.xacro.includes)
    return list(dict.fromkeys(p.resolve() for p in paths))


@dataclass(frozen=True)
class MechanismBundle:
    """The files of a mechanism description, as text.

    Attributes:
        name: the mechanism's name.
        entry: the mechanism file (YAML or MJCF), relative to the bundle's root (POSIX).
        files: (relative POSIX path, text) of every file.
        packages: (package, relative folder) for a xacro file's ``$(find PKG)``.
        digest: a SHA-256 of all of it (the worker's cache key).
    """

    name: str
    entry: str
    files: tuple[tuple[str, str], ...]
    packages: tuple[tuple[str, str], ...] = ()
    digest: str = ""

    @classmethod
    def from_spec(cls, spec: MechanismSpec) -> MechanismBundle:
        """The files a spec was read from: its file, its model file, the xacro file's
        includes and the folders of the packages it found.

        Raises:
            InputError: a spec built in code (no file), or a file that is not UTF-8 text.
        """
        if spec.path is None:
            raise InputError(
                "a sweep ships the mechanism's files to its workers: load it from a file",
                key="mechanism",
            )
        xacro = spec.xacro
        paths = source_files(spec)
        pkgs = {} if xacro is None else {k: Path(v).resolve() for k, v in xacro.packages.items()}
        root = Path(os.path.commonpath([*(p.parent for p in paths), *pkgs.values()]))
        files = []
        for p in paths:
            try:
                text = p.read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as exc:
                raise InputError(f"{p}: cannot read it as text: {exc}", key="mechanism") from None
            files.append((p.relative_to(root).as_posix(), text))
        packages = tuple((k, v.relative_to(root).as_posix()) for k, v in sorted(pkgs.items()))
        entry = Path(spec.path).resolve().relative_to(root).as_posix()
        h = hashlib.sha256(entry.encode())
        for rel, text in (*files, *packages):
            h.update(b"\0" + rel.encode() + b"\0" + text.encode())
        return cls(spec.name, entry, tuple(files), packages, h.hexdigest())

    @property
    def size(self) -> int:
        """The characters of text shipped."""
        return sum(len(t) for _, t in self.files)

    def folder(self) -> Path:
        """The folder holding the files in this process (written on the first call)."""
        with _FOLDERS_LOCK:
            if self.digest in _FOLDERS and _FOLDERS[self.digest].is_dir():
                return _FOLDERS[self.digest]
            files = [(_safe(rel), text) for rel, text in self.files]  # checked first
            folder = Path(tempfile.mkdtemp(prefix="pkmtorque-sweep-", dir=_scratch()))
            try:
                for rel, text in files:
                    target = folder / rel
                    target.parent.mkdir(parents=True, exist_ok=True)
                    target.write_text(text, encoding="utf-8")
            except BaseException:
                shutil.rmtree(folder, ignore_errors=True)
                raise
            _FOLDERS[self.digest] = folder
            return folder

    def load(self, args: Mapping[str, Any] | None = None) -> Mechanism:
        """The mechanism, read from this process's copy with xacro arguments ``args``.

        Raises:
            what :func:`pkmtorque.load` raises for these arguments (an assembly that fails,
            an argument the xacro file refuses, ...).
        """
        from ..mechanism import Mechanism
        from ..spec import read_any

        folder = self.folder()
        packages = {k: folder / _safe(v) for k, v in self.packages}
        spec = read_any(folder / _safe(self.entry), dict(args or {}), packages)
        return Mechanism.from_spec(spec)


def _scratch() -> str | None:
    """A Dask worker's own scratch folder when this runs on one (Dask removes it with the
    worker, or purges it when a worker was killed), else ``None`` (the system's)."""
    distributed = sys.modules.get("distributed")  # imported already on a worker
    if distributed is None:
        return None
    try:
        return distributed.get_worker().local_directory
    except (ValueError, AttributeError):  # not on a worker
        return None


def _safe(rel: str) -> Path:
    """A relative path inside the bundle (never absolute, never above its root)."""
    p = PurePosixPath(rel)
    if p.is_absolute() or ".." in p.parts:
        raise InputError(f"a bundled file outside the bundle: '{rel}'", key="mechanism")
    return Path(*p.parts) if p.parts else Path(".")
