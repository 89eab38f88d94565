"""A page in headless Chromium (software WebGL): its screenshot (what a person would see)
and its document after the scripts ran."""

from __future__ import annotations

import contextlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

from ..errors import InputError, MissingDependency, PkmError

__all__ = ["CHROMIUM_NAMES", "find_chromium", "screenshot", "rendered_dom"]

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
    png = Path(png).resolve()
    with contextlib.suppress(FileNotFoundError):
        png.unlink()
    page, res = _run(html, [f"--screenshot={png}"], size, budget_ms, browser, timeout, fragment)
    if not png.is_file():
        tail = res.stderr.decode(errors="replace").strip().splitlines()[-1:] or ["no output"]
        raise PkmError(f"Chromium wrote no screenshot of {page} (exit {res.returncode}: {tail[0]})")
    return png


def rendered_dom(
    html: str | Path,
    *,
    size: tuple[int, int] = (800, 600),
    budget_ms: int = 3000,
    browser: str | None = None,
    timeout: float = 120,
    fragment: str = "",
) -> str:
    """The page's document after its scripts ran, as headless Chromium serialises it.

    Args: as :func:`screenshot`.

    Returns:
        The serialised HTML.

    Raises:
        MissingDependency: no Chromium found.
        PkmError: Chromium failed or printed nothing.
    """
    page, res = _run(html, ["--dump-dom"], size, budget_ms, browser, timeout, fragment)
    out = res.stdout.decode("utf-8", errors="replace")
    if not out.strip():
        tail = res.stderr.decode(errors="replace").strip().splitlines()[-1:] or ["no output"]
        raise PkmError(f"Chromium printed no document of {page} (exit {res.returncode}: {tail[0]})")
    return out


def _run(
    html: str | Path,
    action: list[str],
    size: tuple[int, int],
    budget_ms: int,
    browser: str | None,
    timeout: float,
    fragment: str,
) -> tuple[Path, subprocess.CompletedProcess]:
    exe = browser or find_chromium()
    if exe is None:
        raise MissingDependency(
            "no Chromium found for screenshots: install it (Debian: "
            "apt-get install chromium) or set PKMTORQUE_CHROMIUM"
        )
    html = Path(html).resolve()
    if not html.is_file():
        raise InputError(f"{html}: no such file")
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
            *action,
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
    return html, res
