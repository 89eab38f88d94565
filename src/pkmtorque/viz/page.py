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

__all__ = ["template", "fill", "viewer_js", "static_page", "add_overlay"]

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


def static_page(commands: Iterable[bytes]) -> str:
    """The self-contained page that replays packed meshcat commands, in order.

    Args:
        commands: meshcat commands, each packed with msgpack.
    """
    one = template("command.js")
    js = "".join(fill(one, BASE64=base64.b64encode(c).decode("ascii")) for c in commands)
    return fill(template("page.html"), VIEWER_JS=viewer_js(), COMMANDS=js)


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
