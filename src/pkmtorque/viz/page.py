"""The static page: meshcat's viewer, the recorded scene commands and the torque overlay,
assembled from the templates in ``pkmtorque/viz/templates`` (package data).

A template names the values it takes as ``__NAME__`` placeholders; :func:`fill` puts each
value in once, never looking inside what it inserted (meshcat's JavaScript holds any text).
"""

from __future__ import annotations

import base64
import json
import re
from collections.abc import Iterable
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import PkmError

__all__ = [
    "template",
    "fill",
    "viewer_js",
    "split_commands",
    "static_page",
    "page_commands",
    "add_overlay",
]

_PLACEHOLDER = re.compile(r"__([A-Z0-9_]+)__")


def template(name: str) -> str:
    """The text of a template file of the package (``templates/NAME``)."""
    return resources.files(__package__).joinpath("templates", name).read_text(encoding="utf-8")


def fill(text: str, **values: str) -> str:
    """Replace each ``__NAME__`` in text by ``values[NAME]`` (one pass).

    Raises:
        PkmError: the template names a value not given (a broken installation).
    """

    def put(m: re.Match) -> str:
        if m.group(1) not in values:
            raise PkmError(f"viewer template: no value for __{m.group(1)}__")
        return values[m.group(1)]

    return _PLACEHOLDER.sub(put, text)


def viewer_js() -> str:
    """meshcat's viewer, the JavaScript its static pages inline."""
    import meshcat

    return (Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js").read_text(
        encoding="utf-8"
    )


def _blobs(value: Any, out: list[bytes], least: int) -> None:
    """Collect the byte strings of a decoded command (mesh data) of at least ``least``
    bytes: binary, extension payloads (typed arrays) and long text (COLLADA, OBJ)."""
    import umsgpack

    if isinstance(value, dict):
        for v in value.values():
            _blobs(v, out, least)
    elif isinstance(value, (list, tuple)):
        for v in value:
            _blobs(v, out, least)
    elif isinstance(value, umsgpack.Ext):
        if len(value.data) >= least:
            out.append(bytes(value.data))
    elif isinstance(value, (bytes, bytearray)):
        if len(value) >= least:
            out.append(bytes(value))
    elif isinstance(value, str) and len(value) >= least:
        out.append(value.encode("utf-8"))


def split_commands(
    commands: Iterable[bytes], least: int = 1024
) -> tuple[list[bytes], list[list[bytes | int]]]:
    """Packed commands as parts, their large byte strings shared: each distinct one is kept
    once in a table and referred to by its index.

    Args:
        commands: meshcat commands, each packed with msgpack.
        least: byte strings from this length [bytes] go into the table.

    Returns:
        The table, and per command its parts (bytes, or an index into the table); joining
        a command's parts gives it back.
    """
    import umsgpack

    table: list[bytes] = []
    index: dict[bytes, int] = {}
    out: list[list[bytes | int]] = []
    for packed in commands:
        found: list[bytes] = []
        _blobs(umsgpack.unpackb(packed), found, least)
        parts: list[bytes | int] = []
        at = 0
        for blob in found:
            where = packed.find(blob, at)
            if where < 0:  # not verbatim in the packing (never for msgpack): keep it inline
                continue
            if blob not in index:
                index[blob] = len(table)
                table.append(blob)
            if where > at:
                parts.append(packed[at:where])
            parts.append(index[blob])
            at = where + len(blob)
        if at < len(packed) or not parts:
            parts.append(packed[at:])
        out.append(parts)
    return table, out


def static_page(commands: Iterable[bytes]) -> str:
    """The self-contained page that replays packed meshcat commands, in order; a mesh that
    several commands hold is written once.

    Args:
        commands: meshcat commands, each packed with msgpack.
    """

    def b64(b: bytes) -> str:
        return base64.b64encode(b).decode("ascii")

    table, split = split_commands(commands)
    data = {
        "blobs": [b64(b) for b in table],
        "commands": [[p if isinstance(p, int) else b64(p) for p in parts] for parts in split],
    }
    js = fill(template("commands.js"), DATA=json.dumps(data, separators=(",", ":")))
    return fill(template("page.html"), VIEWER_JS=viewer_js(), COMMANDS=js)


def page_commands(page: str) -> list[bytes]:
    """The packed commands a page of :func:`static_page` replays (for checks).

    Raises:
        PkmError: the page holds no recorded scene.
    """
    m = re.search(r"var P = (\{.*?\});\n", page)
    if m is None:
        raise PkmError("the page holds no recorded scene")
    data = json.loads(m.group(1))
    blobs = [base64.b64decode(b) for b in data["blobs"]]
    return [
        b"".join(blobs[p] if isinstance(p, int) else base64.b64decode(p) for p in parts)
        for parts in data["commands"]
    ]


def _script(js: str) -> str:
    return f"<script>\n{js}</script>\n"


def add_overlay(page: str, overlay: dict[str, Any] | None, fps: float | None) -> str:
    """The page with the torque overlay (its data) and, for an animation, the
    ``#frame=K`` seek; inserted before ``</body>``.

    Args:
        page: a static page.
        overlay: the overlay's data (names, units, torques, colours per frame ...), or None.
        fps: the animation's frames per second, or None for a still scene.
    """
    extra = ""
    if overlay is not None:
        data = json.dumps(overlay).replace("</", "<\\/")
        extra += f"<style>\n{template('overlay.css')}</style>\n"
        extra += '<div id="pkm-overlay"></div>\n'
        extra += _script(fill(template("overlay.js"), DATA=data))
    if fps is not None:
        extra += _script(fill(template("seek.js"), FPS=repr(float(fps))))
    if not extra:
        return page
    at = page.rfind("</body>")
    return page[:at] + extra + page[at:] if at >= 0 else page + extra
