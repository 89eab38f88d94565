"""The command line: ``pkmtorque COMMAND ...``.

The only place that prints, parses arguments and maps :class:`~pkmtorque.errors.PkmError`
subclasses to exit codes: 2 for bad input (files, names, arguments), 1 for failures of a valid
request (unreachable pose, singularity, infeasible bounds), 130 / 143 when interrupted (Ctrl-C,
SIGTERM: the outputs being written are removed either way). Each command group lives in its own
module with a ``register(subparsers)`` function; heavy imports happen inside the commands.

Errors are restated before they are printed: the library names the parameter concerned
(``err.key``: ``samples``, ``hold.rz``), and :func:`.common.restate` replaces it by the option
that set it (``--samples``, ``--hold rz``), from the one table :data:`.common.OPTIONS`.

Every command takes ``--progress/--no-progress`` (default: a bar on stderr when it is a
terminal, once the run has lasted a second); a command reports its stages through
``args.progress_bar``, a :class:`pkmtorque.progress.ProgressBar`.
"""

from __future__ import annotations

import argparse
import contextlib
import re
import signal
import sys
import threading
from collections.abc import Iterator
from typing import Any

from ..errors import InputError, MissingDependency, PkmError

__all__ = ["main", "build_parser"]

#: command-group modules, each with register(subparsers)
GROUPS = ("core", "studies", "show", "spatial", "design", "sweep")


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors in one line, exit 2."""

    def error(self, message):
        raise _UsageError(f"{self.prog}: {message}")

    def option_table(self) -> dict[str, dict[str, Any]]:
        """Command -> option string -> how it is given: ``"flag"`` (no value), ``"value"`` or
        a tuple of choices; the positional arguments under ``"positional"`` (their count).
        Read by the fuzz test, which builds command lines from the real option set."""
        out: dict[str, dict[str, Any]] = {}
        for action in self._actions:
            choices = getattr(action, "choices", None)
            if isinstance(choices, dict):  # the subcommands
                for name, sub in choices.items():
                    out[name] = sub.own_options()
        return out

    def own_options(self) -> dict[str, Any]:
        """This parser's options (see :meth:`option_table`)."""
        opts: dict[str, Any] = {"positional": 0}
        for action in self._actions:
            if not action.option_strings:
                opts["positional"] += 1
                continue
            if action.help == argparse.SUPPRESS or "-h" in action.option_strings:
                continue
            kind: Any = "flag" if action.nargs == 0 else "value"
            if action.choices is not None:
                kind = tuple(action.choices)
            for option in action.option_strings:
                if option.startswith("--"):
                    opts[option] = kind
        return opts


class _UsageError(Exception):
    pass


def build_parser() -> argparse.ArgumentParser:
    from importlib import import_module

    parser = _Parser(
        prog="pkmtorque",
        description="Actuation matrices and min-max torque distribution for "
        "redundantly actuated closed-chain mechanisms.",
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"pkmtorque {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for group in GROUPS:
        try:
            mod = import_module(f"{__name__}.{group}")
        except ModuleNotFoundError as exc:
            if exc.name and exc.name.startswith(__name__):
                continue  # a group not built yet
            raise
        mod.register(sub)
    for command in sub.choices.values():
        command.add_argument(
            "--progress",
            action=argparse.BooleanOptionalAction,
            default=None,
            help="draw a progress bar on stderr (default: when stderr is a terminal, once the "
            "run has lasted a second)",
        )
    return parser


_NUMBERS = re.compile(r"^-(\d|\.\d)")


def _join_negative_values(argv: list[str]) -> list[str]:
    """``--wrench -1,-1,0`` -> ``--wrench=-1,-1,0``: argparse would take a value starting
    with '-' (other than a lone negative number) for an option."""
    out: list[str] = []
    k = 0
    while k < len(argv):
        tok = argv[k]
        if (
            tok.startswith("--")
            and "=" not in tok
            and k + 1 < len(argv)
            and _NUMBERS.match(argv[k + 1])
        ):
            out.append(f"{tok}={argv[k + 1]}")
            k += 2
            continue
        out.append(tok)
        k += 1
    return out


class Terminated(BaseException):
    """SIGTERM, raised in the main thread like KeyboardInterrupt (outputs are cleaned up)."""


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """Turn SIGTERM into :class:`Terminated` while a command runs (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


class _StdoutGuard:
    """sys.stdout (or stderr) while a progress bar may be drawn: the first write clears the
    bar for good, so that the report (or a warning) never mixes with it."""

    def __init__(self, stream, bar):
        self._stream = stream
        self._bar = bar

    def write(self, text):
        self._bar.stop()
        return self._stream.write(text)

    @property
    def buffer(self):
        self._bar.stop()
        return self._stream.buffer

    def __getattr__(self, name):
        return getattr(self._stream, name)


def _run(args: argparse.Namespace) -> int:
    from ..progress import make_progress

    bar = make_progress(
        bool(getattr(args, "json", False)),
        enabled=args.progress,
        label=f"pkmtorque {args.command}",
    )
    args.progress_bar = bar
    stdout, stderr = sys.stdout, sys.stderr
    if bar.enabled:  # the bar keeps the real stream; the command's own writes clear it
        sys.stdout = _StdoutGuard(stdout, bar)
        sys.stderr = _StdoutGuard(stderr, bar)
    try:
        return int(args.func(args) or 0)
    finally:
        bar.stop()
        sys.stdout, sys.stderr = stdout, stderr


def _say(message: str) -> None:
    print(f"error: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (0 ok, 1 failure, 2 bad input)."""
    from .common import restate

    args = None
    try:
        with _sigterm_raises():
            parser = build_parser()
            argv = list(sys.argv[1:] if argv is None else argv)
            args = parser.parse_args(_join_negative_values(argv))
            import numpy as np

            # floating-point trouble surfaces as checked errors (non-finite results are
            # refused), not as numpy's multi-line RuntimeWarnings
            with np.errstate(all="ignore"):
                return _run(args)
    except _UsageError as exc:
        _say(str(exc))
        return 2
    except (InputError, MissingDependency) as exc:
        _say(str(restate(exc, args)))
        return 2
    except PkmError as exc:
        _say(str(restate(exc, args)))
        return 1
    except MemoryError:
        _say(
            "out of memory: this request needs more memory than the machine gives it "
            "(fewer samples, or a shorter path)"
        )
        return 1
    except RecursionError:
        _say("input nested too deeply to be processed")
        return 2
    except KeyboardInterrupt:
        _say("interrupted")
        return 130
    except Terminated:
        _say("terminated")
        return 143
    except BrokenPipeError:
        return 0
    except OSError as exc:
        # a file the checks above did not foresee (a disk that fills, a file that vanishes)
        where = f"{exc.filename}: " if exc.filename else ""
        _say(f"{where}{exc.strerror or exc}")
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
