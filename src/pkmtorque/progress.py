"""Progress bars for long runs (tqdm, on stderr), for the command line.

The core never imports this module (the core never imports a progress bar); it takes an
optional callback ``progress(label, done, total)`` instead, and :class:`ProgressBar` is one::

    from pkmtorque import studies
    from pkmtorque.progress import ProgressBar

    with ProgressBar(enabled=None) as bar:        # None: only when stderr is a terminal
        studies.reproduce(progress=bar)

A bar appears only once the run has lasted ``delay`` seconds (1 s): a short command draws
nothing. Between the updates of a stage, and in runs that report no stages at all (loading a
large mechanism), a ticker thread keeps the bar's elapsed time moving, so that every run longer
than about a second shows one. A bar is silent (draws nothing, not even a blank line) when it
is disabled: when its stream is not a terminal (a pipe, a file, a test), unless forced on.
:meth:`ProgressBar.stop` clears it for good (the command line calls it before printing its
report, so that the bar never mixes with the output).
"""

from __future__ import annotations

import io
import sys
import threading
import time
from typing import IO, Any

__all__ = ["ProgressBar", "make_progress", "DELAY"]

#: seconds a run lasts before a bar appears
DELAY = 1.0
_TICK = 0.25


def _is_tty(stream: IO[Any]) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


def _columns(stream: IO[Any]) -> int | None:
    """The terminal's width (0 for a terminal that reports none), or None if unknown."""
    import os

    try:
        return os.get_terminal_size(stream.fileno()).columns
    except (AttributeError, OSError, ValueError, io.UnsupportedOperation):
        return None


class ProgressBar:
    """A ``progress(label, done, total)`` callback drawing one tqdm bar per label.

    Args:
        enabled: draw bars (True), never (False), or only when ``stream`` is a terminal
            (None, the default).
        stream: where to draw (default ``sys.stderr``).
        unit: the unit tqdm shows (default ``"step"``).
        delay: seconds from the start before anything is drawn (default: :data:`DELAY`, read
            when the bar is made).
        label: what the ticker shows while no stage is reported (e.g. the command's name).
        ticker: keep the elapsed time moving from a background thread (default: when
            enabled).

    Attributes:
        enabled: whether it draws anything.
        calls: number of updates received (drawn or not), for tests and callers.
    """

    def __init__(
        self,
        enabled: bool | None = None,
        stream: IO[Any] | None = None,
        unit: str = "step",
        delay: float | None = None,
        label: str = "working",
        ticker: bool | None = None,
    ):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = _is_tty(self.stream) if enabled is None else bool(enabled)
        self.unit = unit
        self.delay = float(DELAY if delay is None else delay)
        self.label = label
        self.calls = 0
        self._start = time.monotonic()
        self._bar: Any = None
        self._stage: str | None = None
        self._lock = threading.RLock()
        self._stopped = threading.Event()
        self._thread: threading.Thread | None = None
        if self.enabled and (ticker if ticker is not None else True):
            self._thread = threading.Thread(target=self._tick, name="pkmtorque-progress")
            self._thread.daemon = True
            self._thread.start()

    # ------------------------------------------------------------------ drawing
    def _elapsed(self) -> float:
        return time.monotonic() - self._start

    def _new_bar(self, label: str, total: int | None) -> Any:
        from tqdm import tqdm

        kw: dict[str, Any] = {"dynamic_ncols": True}
        if total is None:
            kw["bar_format"] = "{desc}"
        if _columns(self.stream) == 0:  # a terminal that reports no size: a fixed one
            kw = {**kw, "dynamic_ncols": False, "ncols": 80, "nrows": 24}
        return tqdm(
            total=total,
            desc=label,
            unit=self.unit,
            file=self.stream,
            leave=False,
            delay=max(0.0, self.delay - self._elapsed()),
            mininterval=0.1,
            **kw,
        )

    def __call__(self, label: str, done: int, total: int) -> None:
        """Advance the bar of ``label`` to ``done`` of ``total``."""
        self.calls += 1
        if not self.enabled or self._stopped.is_set():
            return
        with self._lock:
            bar = self._bar
            if label != self._stage or bar is None or bar.total != total:
                self._close_bar()
                self._bar = self._new_bar(label, total)
                self._stage = label
            self._bar.update(max(0, int(done) - int(self._bar.n)))
            if done >= total:
                self._close_bar()

    def _tick(self) -> None:
        while not self._stopped.wait(_TICK):
            if self._elapsed() < self.delay:
                continue
            with self._lock:
                if self._stopped.is_set():
                    return
                if self._bar is None:
                    self._bar = self._new_bar(self.label, None)
                    self._stage = None
                try:
                    if self._bar.total is None:  # the run's own elapsed time
                        self._bar.set_description_str(
                            f"{self.label}: {self._elapsed():.0f} s", refresh=False
                        )
                    self._bar.refresh()
                except (OSError, ValueError):  # the terminal went away
                    return

    def _close_bar(self) -> None:
        if self._bar is not None:
            try:
                self._bar.close()
            except (OSError, ValueError):
                pass
        self._bar = None
        self._stage = None

    # ------------------------------------------------------------------ lifetime
    def stop(self) -> None:
        """Clear the bar and draw nothing more (before a command prints its report)."""
        self._stopped.set()
        with self._lock:
            self._close_bar()
        thread = self._thread
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=1.0)

    def close(self) -> None:
        """Close any open bar (the next update opens a new one); :meth:`stop` ends it all."""
        with self._lock:
            self._close_bar()

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.stop()


def make_progress(
    json_output: bool = False,
    stream: IO[Any] | None = None,
    enabled: bool | None = None,
    label: str = "working",
) -> ProgressBar:
    """The command line's bar: on a terminal, unless the command prints JSON (stdout is for
    machines then); ``enabled`` (``--progress/--no-progress``) decides over both.

    Args:
        json_output: the command prints JSON (then no bar unless ``enabled``).
        stream: where to draw (default ``sys.stderr``).
        enabled: True (``--progress``: draw even without a terminal, or with JSON), False
            (``--no-progress``), None (only on a terminal, and not with JSON).
        label: what the bar says while the command reports no stage.
    """
    if enabled is None and json_output:
        enabled = False
    return ProgressBar(enabled=enabled, stream=stream, label=label)
