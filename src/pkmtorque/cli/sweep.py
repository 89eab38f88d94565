"""``pkmtorque sweep SPEC.yaml``: every design of a parametric mechanism, on Dask.

The sweep file (:mod:`pkmtorque.sweeps.spec`) names the mechanism, its swept xacro arguments
and the question every design is asked; the designs run on a local Dask cluster of
``--workers`` processes (default the CPU count; 0: serially, without Dask) or on an existing
cluster (``--scheduler tcp://HOST:PORT``). One row per design goes to ``--out`` (``.csv`` or
``.parquet``), written whole at the end; an interrupted sweep (Ctrl-C, SIGTERM) writes the
rows it finished and says so (exit 130).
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

from ..errors import InputError, MissingDependency, PkmError
from .common import (
    add_arg_option,
    arg_option,
    emit_json,
    format_table,
    guard_outputs,
    write_atomic,
    xacro_args,
)

__all__ = ["register", "cmd_sweep"]

#: rows printed in full up to this many; beyond, the best ones
SHOWN_ROWS = 20
#: the library's parameter names -> the options they come from
_OPTIONS = {"client": "--scheduler", "workers": "--workers", "out": "--out"}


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
        help="write the rows: FILE.csv or FILE.parquet (written whole at the end)",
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


@contextlib.contextmanager
def _options() -> Iterator[None]:
    """Library errors about ``client``, ``workers``, ``out``, ``args`` named as options."""
    try:
        with arg_option():
            yield
    except PkmError as exc:
        if exc.key in _OPTIONS:
            raise exc.restated(key=_OPTIONS[exc.key]) from None
        raise


@contextlib.contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM stops the sweep as Ctrl-C does (its finished rows are written)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum, frame):
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


def _check_out(out: str | None) -> str | None:
    """The suffix of ``--out`` (checked before any work), or ``None``."""
    from ..sweeps import OUTPUT_SUFFIXES

    if out is None:
        return None
    p = Path(out)
    if str(out).strip() == "":
        raise InputError("--out: empty file name")
    suffix = p.suffix.lower()
    if suffix not in OUTPUT_SUFFIXES:
        raise InputError(
            f"--out {out}: unknown file kind '{suffix or '(none)'}' "
            f"(valid: {', '.join(OUTPUT_SUFFIXES)})"
        )
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"--out {out}: folder '{folder}' does not exist")
    if p.is_dir():
        raise InputError(f"--out {out}: is a folder, not a file name")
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


def _print(res, outputs: dict[str, str]) -> None:
    info = res.info
    print(
        f"{res.name}: {res.total} designs of {res.mechanism} "
        f"({info['design_set_description']}), run {info['ran_on']}"
    )
    study = info["study"]
    comps = ", ".join(study["wrench_components"])
    print(f"{study.get('description', study.get('kind'))}; wrench {comps} = {study['wrench']}")
    ranked = res.best()
    shown = res.rows if len(res.rows) <= SHOWN_ROWS else ranked[:10]
    cols = [c for c in res.columns if c not in ("error_type", "error_sample")]
    if shown:
        if len(shown) < len(res.rows):
            best = "max_abs_minmax" if "minmax" in res.methods else f"max_abs_{res.methods[0]}"
            print(f"the best 10 of {len(res.rows)} by {best}:")
        print(format_table([[_cell(r[c]) for c in cols] for r in shown], cols))
    fails = res.failures()
    failed = sum(fails.values())
    why = f" ({', '.join(f'{n} {t}' for t, n in fails.items())})" if fails else ""
    print(f"{len(res.rows)} designs: {len(res.rows) - failed} fine, {failed} failed{why}")
    if ranked and ranked[0][f"max_abs_{res.best_method}"] is not None:
        top = ranked[0]
        values = ", ".join(f"{n} = {top[n]}" for n in res.parameters)
        peak = top[f"max_abs_{res.best_method}"]
        unit = info["unit"]
        print(f"best by {res.best_method}: design {top['design']} ({values}): {peak:.6g} {unit}")
    for f in outputs.values():
        print(f"wrote {f} ({len(res.rows)} rows)")


def _write(res, out: str | None, suffix: str | None) -> dict[str, str]:
    if out is None:
        return {}
    return {"out": str(write_atomic(out, res.to_bytes(suffix)))}


def cmd_sweep(args) -> int:
    from ..progress import ProgressBar
    from ..sweeps import SweepInterrupted, plan_sweep, read_sweep_spec, sweep

    if args.scheduler is not None and args.workers is not None:
        raise InputError("--workers is for a local cluster: give --scheduler or --workers")
    if args.scheduler is not None and not str(args.scheduler).strip():
        raise InputError("--scheduler: empty address (e.g. tcp://127.0.0.1:8786)")
    suffix = _check_out(args.out)
    fixed = xacro_args(args)
    spec = read_sweep_spec(args.spec)
    with _options():
        plan = plan_sweep(spec, fixed)
    guard_outputs(_inputs(plan), {"--out": args.out})
    bar = ProgressBar(enabled=False if args.json else None, unit="design")
    try:
        with bar, _sigterm_as_interrupt(), _options():
            res = sweep(plan, args.scheduler, workers=args.workers, progress=bar)
    except SweepInterrupted as stop:
        res = stop.result
        outputs = _write(res, args.out, suffix)
        if args.json:
            emit_json({**res.to_dict(), "interrupted": True, "outputs": outputs})
        where = f"; wrote them to {outputs['out']}" if outputs else ""
        print(
            f"interrupted: {len(res)} of {res.total} designs finished{where}",
            file=sys.stderr,
        )
        return 130
    outputs = _write(res, args.out, suffix)
    if args.json:
        emit_json({**res.to_dict(), "interrupted": False, "outputs": outputs})
    else:
        _print(res, outputs)
    return 0
