"""Screenshots of a page in headless Chromium (software WebGL): what a person would see."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..errors import InputError, MissingDependency, PkmError

__all__ = ["CHROMIUM_NAMES", "find_chromium", "screenshot"]

#: executables looked for on the PATH, in this order
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """A Chromium (or Chrome) executable: ``$PKMTORQUE_CHROMIUM``, then the PATH."""
    env = os.environ.get("PKMTORQUE_CHROMIUM")
    if env:
        return env if Path(env).is_file() else shutil.which(env)
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def screenshot(
    html: str | Path,
    png: str | Path,
    *,
    size: tuple[int, int] = (800, 600),
    budget_ms: int = 6000,
    browser: str | None = None,
    timeout: float = 120,
    fragment: str = "",
) -> Path:
    """Render a page in headless Chromium (software WebGL) and save a PNG.

    Args:
        html: the page file.
        png: the PNG to write.
        size: window (width, height) [px].
        budget_ms: virtual time given to the page before the shot [ms].
        browser: the Chromium executable (default :func:`find_chromium`).
        timeout: wall-clock limit [s].
        fragment: URL fragment, e.g. ``frame=3`` (an animated page shows that frame).

    Returns:
        The PNG path.

    Raises:
        MissingDependency: no Chromium found.
        PkmError: Chromium failed or wrote no image.
    """
    exe = browser or find_chromium()
    if exe is None:
        raise MissingDependency(
            "no Chromium found for screenshots: install it (Debian: "
            "apt-get install chromium) or set PKMTORQUE_CHROMIUM"
        )
    html = Path(html).resolve()
    if not html.is_file():
        raise InputError(f"{html}: no such file")
    png = Path(png).resolve()
    with contextlib.suppress(FileNotFoundError):
        png.unlink()
    with tempfile.TemporaryDirectory(prefix="pkm-chromium-") as profile:
        cmd = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--use-gl=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--no-first-run",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            f"--virtual-time-budget={int(budget_ms)}",
            f"--window-size={int(size[0])},{int(size[1])}",
            f"--screenshot={png}",
            html.as_uri() + (f"#{fragment}" if fragment else ""),
        ]
        try:
            res = subprocess.run(
                cmd, stdin=subprocess.DEVNULL, capture_output=True, timeout=timeout, check=False
            )
        except subprocess.TimeoutExpired:
            raise PkmError(f"Chromium took more than {timeout:g} s on {html}") from None
        except OSError as exc:
            raise MissingDependency(f"cannot run Chromium '{exe}': {exc.strerror}") from None
    if not png.is_file():
        tail = res.stderr.decode(errors="replace").strip().splitlines()[-1:] or ["no output"]
        raise PkmError(f"Chromium wrote no screenshot of {html} (exit {res.returncode}: {tail[0]})")
    return png
