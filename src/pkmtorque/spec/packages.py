"""``package://NAME/...`` URLs resolved to files, as ROS tools and the viewer resolve meshes.

A URL ``package://NAME/sub/path`` is looked up, in order, in:

1. the folders given by the caller (``package_dirs``), each holding packages
   (``DIR/NAME/sub/path``) or being one (``DIR`` named ``NAME``: ``DIR/sub/path``);
2. the folders of ``ROS_PACKAGE_PATH``;
3. example-robot-data's data (``<site-packages>/cmeel.prefix/share``, where the
   ``example-robot-data`` wheel installs its ``example-robot-data/robots/...``);
4. the folder of the file that names the URL and its parents (a package laid out around it).

``package:///sub/path`` (an empty package name) is relative to that file's folder.
"""

from __future__ import annotations

import os
import stat
import sys
from collections.abc import Iterable
from pathlib import Path

__all__ = ["search_dirs", "candidates", "resolve_package", "path_kind"]


def path_kind(path: str | Path) -> str:
    """``"file"``, ``"folder"``, ``"missing"``, or why the path cannot be used at all
    (``"unusable: File name too long"``): never an exception, whatever the name."""
    try:
        st = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return "missing"
    except OSError as exc:
        return f"unusable: {exc.strerror or exc}"
    except ValueError as exc:  # an embedded NUL byte
        return f"unusable: {exc}"
    return "folder" if stat.S_ISDIR(st.st_mode) else "file"


def _share_dirs() -> list[Path]:
    """``<entry>/cmeel.prefix/share`` for every ``sys.path`` entry that has one."""
    out: list[Path] = []
    for entry in sys.path:
        if entry:
            cand = Path(entry) / "cmeel.prefix" / "share"
            if path_kind(cand) == "folder" and cand not in out:
                out.append(cand)
    return out


def search_dirs(package_dirs: Iterable[str | Path] = ()) -> list[Path]:
    """The folders searched for packages: the given ones, ``ROS_PACKAGE_PATH``, then
    example-robot-data's share folders."""
    dirs = [Path(p) for p in package_dirs]
    dirs += [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    dirs += _share_dirs()
    return list(dict.fromkeys(dirs))


def candidates(url: str, base: str | Path, package_dirs: Iterable[str | Path] = ()) -> list[Path]:
    """Every file a ``package://`` URL may name, in the order they are tried.

    Args:
        url: ``package://NAME/sub/path`` (or ``package:///sub/path``).
        base: the folder of the file that names it.
        package_dirs: extra package folders.
    """
    base = Path(base)
    rest = url[len("package://") :]
    if rest.startswith("/"):
        return [base / rest.lstrip("/")]
    name, _, sub = rest.partition("/")
    out: list[Path] = []
    for d in search_dirs(package_dirs):
        out.append(d / name / sub)
        if d.name == name:
            out.append(d / sub)
    resolved = base.resolve()
    out += [parent / sub for parent in (resolved, *resolved.parents) if parent.name == name]
    out.append(base / sub)
    return list(dict.fromkeys(out))


def resolve_package(
    url: str, base: str | Path, package_dirs: Iterable[str | Path] = ()
) -> Path | None:
    """The existing file a ``package://`` URL names, or ``None`` (see :func:`candidates`)."""
    return next((c for c in candidates(url, base, package_dirs) if path_kind(c) == "file"), None)
