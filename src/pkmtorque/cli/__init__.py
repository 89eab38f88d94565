"""The command line: ``pkmtorque COMMAND ...``.

The only place that prints, parses arguments and maps :class:`~pkmtorque.errors.PkmError`
subclasses to exit codes: 2 for bad input (files, names, arguments), 1 for failures of a valid
request (unreachable pose, singularity, infeasible bounds). Each command group lives in its own
module with a ``register(subparsers)`` function; heavy imports happen inside the commands.
"""

from __future__ import annotations

import argparse
import re
import sys

from ..errors import InputError, MissingDependency, PkmError

__all__ = ["main", "build_parser"]

#: command-group modules, each with register(subparsers)
GROUPS = ("core", "studies", "show", "spatial", "design")


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors in one line, exit 2."""

    def error(self, message):
        raise _UsageError(f"{self.prog}: {message}")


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


def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit code (0 ok, 1 failure, 2 bad input)."""
    try:
        parser = build_parser()
        argv = list(sys.argv[1:] if argv is None else argv)
        args = parser.parse_args(_join_negative_values(argv))
        import numpy as np

        # floating-point trouble surfaces as checked errors (non-finite results are refused),
        # not as numpy's multi-line RuntimeWarnings
        with np.errstate(all="ignore"):
            return int(args.func(args) or 0)
    except _UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except MissingDependency as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except PkmError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
