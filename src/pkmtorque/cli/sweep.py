"""``pkmtorque sweep SPEC.yaml``: every design of a parametric mechanism, on Dask.

The sweep file (:mod:`pkmtorque.sweeps.spec`) names the mechanism, its swept xacro arguments
and the question every design is asked; the designs run on a local Dask cluster of
``--workers`` processes (default the CPU count; 0: serially, without Dask) or on an existing
cluster (``--scheduler tcp://HOST:PORT``). One row per design goes to ``--out`` (``.csv`` or
``.parquet``; ``-``: CSV on standard output, the report then on stderr), written whole at the
end; an interrupted sweep (Ctrl-C, SIGTERM) writes the rows it finished and says so (exit 130,
143 for SIGTERM).
"""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ..errors import InputError, MissingDependency
from ..fileio import STDOUT, OutputFiles
from .common import add_arg_option, check_input, emit_json, format_table, report_stream, xacro_args

__all__ = ["register", "cmd_sweep"]

#: rows printed in full up to this many; beyond, the best ones
SHOWN_ROWS = 20


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="many designs of a parametric mechanism, on Dask (one row per design)",
        description="Evaluate every design of a sweep file (a parametric mechanism's xacro "
        "arguments over every combination of values or a Latin hypercube; the peak torques "
        "along a path, over a workspace grid or of the best layout) on a local Dask cluster "
        "or an existing one; one row per design.",
    )
    p.add_argument("spec", metavar="SPEC", help="the sweep file (YAML)")
    p.add_argument(
        "--out",
        metavar="FILE",
        help="write the rows: FILE.csv or FILE.parquet, or - for CSV on standard output "
        "(written whole at the end; an interrupted sweep writes the rows it finished)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="an existing Dask cluster's scheduler (tcp://HOST:PORT); default: a local one",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        metavar="N",
        help="worker processes of the local cluster (default: the CPU count; 0: serially in "
        "this process, without Dask)",
    )
    add_arg_option(p)
    p.add_argument("--json", action="store_true", help="print the rows as JSON")
    p.set_defaults(func=cmd_sweep)


class _Stop:
    """Which signal stopped the sweep (SIGTERM is turned into a KeyboardInterrupt while the
    designs run, so that the library keeps the rows finished, as for Ctrl-C)."""

    def __init__(self) -> None:
        self.signal: int | None = None

    @contextlib.contextmanager
    def sigterm_as_interrupt(self) -> Iterator[None]:
        if threading.current_thread() is not threading.main_thread():
            yield
            return

        def stop(signum, frame):
            self.signal = signum
            raise KeyboardInterrupt

        old = signal.signal(signal.SIGTERM, stop)
        try:
            yield
        finally:
            signal.signal(signal.SIGTERM, old)

    @property
    def exit_code(self) -> int:
        return 143 if self.signal == signal.SIGTERM else 130


def _out_kind(out: str | None, json_output: bool) -> str | None:
    """The kind of ``--out`` (checked before any work): ``.csv``, ``.parquet``, or ``None``."""
    from ..sweeps import OUTPUT_SUFFIXES

    if out is None:
        return None
    if out == STDOUT:
        if json_output:
            raise InputError(
                "standard output carries the JSON (--json): give a file name", key="--out"
            )
        return ".csv"
    suffix = Path(out).suffix.lower()
    if suffix not in OUTPUT_SUFFIXES:
        raise InputError(
            f"unknown file kind '{suffix or '(none)'}' (valid: {', '.join(OUTPUT_SUFFIXES)}, "
            f"or {STDOUT} for CSV on standard output)",
            key="--out",
            location=out,
        )
    if suffix == ".parquet":
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise MissingDependency(
                "--out .parquet needs pyarrow: pip install pyarrow (or pkmtorque[parquet]); "
                "or write .csv"
            ) from None
    return suffix


def _inputs(plan) -> list[Path]:
    spec = plan.spec
    files = [spec.source] if spec.source is not None else []
    files += [Path(f) for f in plan.info["input_files"]]
    csv = (spec.path or {}).get("csv")
    return files + ([Path(csv)] if csv else [])


def _cell(value: Any, width: int = 48) -> Any:
    if value is None:
        return "-"
    if isinstance(value, str) and len(value) > width:
        return value[: width - 3] + "..."
    return value


def _report(res, written: dict[str, str], stream) -> None:
    info = res.info
    say = lambda text="": print(text, file=stream)  # noqa: E731
    say(
        f"{res.name}: {res.total} designs of {res.mechanism} "
        f"({info['design_set_description']}), run {info['ran_on']}"
    )
    study = info["study"]
    comps = ", ".join(study["wrench_components"])
    say(f"{study.get('description', study.get('kind'))}; wrench {comps} = {study['wrench']}")
    ranked = res.best()
    shown = res.rows if len(res.rows) <= SHOWN_ROWS else ranked[:10]
    cols = [c for c in res.columns if c not in ("error_type", "error_sample")]
    if shown:
        if len(shown) < len(res.rows):
            say(f"the best 10 of {len(res.rows)} by max_abs_{res.best_method}:")
        say(format_table([[_cell(r[c]) for c in cols] for r in shown], cols))
    fails = res.failures()
    failed = sum(fails.values())
    why = f" ({', '.join(f'{n} {t}' for t, n in fails.items())})" if fails else ""
    say(f"{len(res.rows)} designs: {len(res.rows) - failed} fine, {failed} failed{why}")
    if ranked and ranked[0][f"max_abs_{res.best_method}"] is not None:
        top = ranked[0]
        values = ", ".join(f"{n} = {top[n]}" for n in res.parameters)
        peak = top[f"max_abs_{res.best_method}"]
        unit = info["unit"]
        say(f"best by {res.best_method}: design {top['design']} ({values}): {peak:.6g} {unit}")
    for f in written.values():
        if f != STDOUT:
            say(f"wrote {f} ({len(res.rows)} rows)")


def cmd_sweep(args) -> int:
    from ..sweeps import SweepInterrupted, plan_sweep, read_sweep_spec, sweep

    if args.scheduler is not None and args.workers is not None:
        raise InputError("is for a local cluster: give --scheduler or --workers", key="--workers")
    if args.scheduler is not None and not str(args.scheduler).strip():
        raise InputError("empty address (e.g. tcp://127.0.0.1:8786)", key="--scheduler")
    check_input(args.spec, "SPEC")
    kind = _out_kind(args.out, args.json)
    fixed = xacro_args(args)
    plan = plan_sweep(read_sweep_spec(args.spec), fixed)
    bar, stop = args.progress_bar, _Stop()
    with OutputFiles(inputs=_inputs(plan)) as out:
        out.claim(args.out, "--out")
        try:
            with stop.sigterm_as_interrupt():
                res = sweep(plan, args.scheduler, workers=args.workers, progress=bar)
        except SweepInterrupted as exc:
            res = exc.result
        bar.stop()
        if args.out is not None:
            out.stage(args.out, res.to_bytes(kind))
        written = out.commit()
    interrupted = not res.complete
    if args.json:
        emit_json({**res.to_dict(), "interrupted": interrupted, "outputs": written})
    elif not interrupted:
        _report(res, written, report_stream(out))
    if interrupted:
        where = (
            f"; wrote them to {written['--out']}" if written.get("--out", STDOUT) != STDOUT else ""
        )
        print(f"interrupted: {len(res)} of {res.total} designs finished{where}", file=sys.stderr)
        return stop.exit_code
    return 0
