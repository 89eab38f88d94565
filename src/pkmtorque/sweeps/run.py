"""Running a sweep: on Dask distributed (a local cluster by default), or serially.

:func:`sweep` plans the sweep (:mod:`.plan`), ships the mechanism's files and the study to
the workers once (``client.scatter(..., broadcast=True)``), and submits the designs in
batches, a bounded number at a time (a sweep of millions of designs never floods the
scheduler); rows are kept as batches complete and put back in design order. Every design is
evaluated by the same function (:func:`~.evaluate.run_designs`) wherever it runs, from the
same files rebuilt in a temporary folder, so a sweep on a cluster gives the rows a serial
run gives.

Where it runs:

- ``client``: a ``dask.distributed.Client``, or a scheduler's address (``tcp://HOST:PORT``,
  a cluster started with ``dask scheduler`` and ``dask worker tcp://HOST:PORT``);
- else ``workers=N``: a ``LocalCluster`` of N worker processes of one thread each on this
  machine (default: the CPU count), closed at the end;
- ``workers=0``: serially in this process, without Dask.

Interrupted (Ctrl-C), :func:`sweep` cancels what is left and raises :class:`SweepInterrupted`
carrying the rows finished so far.
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import os
import signal
import threading
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import Any

from ..errors import InputError, MissingDependency
from .evaluate import run_designs
from .plan import SweepPlan, plan_sweep
from .result import SweepResult
from .spec import SweepSpec

__all__ = ["sweep", "SweepInterrupted", "Progress", "default_workers"]

#: ``progress(label, done, total)``: called as designs complete
Progress = Callable[[str, int, int], None]
#: the label of the progress calls
LABEL = "designs"
#: how long to try reaching a scheduler given by its address
CONNECT_TIMEOUT = "10s"


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by Ctrl-C (or a signal turned into one).

    Attributes:
        result: the :class:`~.result.SweepResult` of the designs finished before it.
    """

    def __init__(self, result: SweepResult):
        super().__init__(f"interrupted after {len(result)} of {result.total} designs")
        self.result = result


def default_workers() -> int:
    """The worker processes of a local cluster by default: the CPU count."""
    return max(1, os.cpu_count() or 1)


def _dask():
    try:
        import distributed
    except ImportError:
        raise MissingDependency(
            "running a sweep on Dask needs dask.distributed: pip install 'dask[distributed]' "
            "(or run it serially with workers=0)"
        ) from None
    return distributed


def _batch_size(total: int, slots: int) -> int:
    """Designs per task: enough tasks to keep every worker busy and balanced (8 per
    worker), few enough that the scheduler's per-task cost stays small (at most 64)."""
    return max(1, min(64, total // max(1, 8 * slots)))


def _batches(plan: SweepPlan, size: int) -> Iterator[list[tuple[int, dict[str, Any]]]]:
    it = enumerate(plan.designs)
    while True:
        chunk = list(itertools.islice(it, size))
        if not chunk:
            return
        yield chunk


@contextlib.contextmanager
def _client(client: Any, workers: int | None):
    """The client to run on, and whether this call made it (then closed at the end)."""
    distributed = _dask()
    if client is not None and not isinstance(client, str):
        yield client
        return
    if isinstance(client, str):
        try:
            made = distributed.Client(client, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError) as exc:
            raise InputError(
                f"cannot reach the Dask scheduler at {client}: {exc}",
                key="client",
                value=client,
            ) from None
        with made:
            yield made
        return
    n = default_workers() if workers is None else workers
    with _workers_ignore_sigint():
        cluster = distributed.LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # a free port: the scheduler serves HTTP anyway
            # CRITICAL, not ERROR: a worker whose heartbeat races the scheduler's shutdown
            # logs a traceback at ERROR ("Failed to communicate with scheduler during
            # heartbeat", seen once in 30 runs); task failures reach the client as exceptions
            silence_logs=logging.CRITICAL,
        )
    try:
        with distributed.Client(cluster) as made:
            yield made
    finally:
        cluster.close()


@contextlib.contextmanager
def _workers_ignore_sigint():
    """Worker processes started in here ignore SIGINT (they inherit it): Ctrl-C at a
    terminal reaches the whole process group, and only this process should stop (it cancels
    the work and closes the cluster), not every worker with a traceback of its own."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _check_workers(workers: Any) -> int | None:
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 0:
        raise InputError(
            f"expected a number of worker processes >= 0 (0: serially), got {workers!r}",
            key="workers",
            value=workers,
        )
    return workers


def _result(plan: SweepPlan, rows: dict[int, dict[str, Any]], where: str) -> SweepResult:
    return SweepResult(
        name=plan.spec.name,
        mechanism=plan.mechanism,
        parameters=plan.study.parameters,
        methods=plan.study.methods,
        columns=plan.study.columns,
        rows=[rows[k] for k in sorted(rows)],
        total=len(plan.designs),
        info={**plan.info, "ran_on": where},
    )


def _serial(plan: SweepPlan, rows: dict, progress: Progress | None) -> None:
    total = len(plan.designs)
    for batch in _batches(plan, 1):
        for row in run_designs(plan.bundle, plan.study, batch):
            rows[row["design"]] = row
        if progress is not None:
            progress(LABEL, len(rows), total)


def _distributed(plan: SweepPlan, client, rows: dict, progress: Progress | None) -> None:
    distributed = _dask()
    total = len(plan.designs)
    slots = max(1, sum(client.nthreads().values()))
    batches = _batches(plan, _batch_size(total, slots))
    bundle, study = client.scatter([plan.bundle, plan.study], broadcast=True, hash=False)
    pending = set()

    def submit() -> bool:
        chunk = next(batches, None)
        if chunk is None:
            return False
        fut = client.submit(run_designs, bundle, study, chunk, pure=False)
        pending.add(fut)
        queue.add(fut)
        return True

    queue = distributed.as_completed()
    try:
        for _ in range(4 * slots):  # a bounded number in flight
            if not submit():
                break
        for fut in queue:
            pending.discard(fut)
            for row in fut.result():
                rows[row["design"]] = row
            if progress is not None:
                progress(LABEL, len(rows), total)
            submit()
    finally:
        if pending:
            client.cancel(list(pending))


def sweep(
    spec: SweepSpec | SweepPlan | str | Path | Mapping[str, Any],
    client: Any = None,
    *,
    workers: int | None = None,
    args: Mapping[str, Any] | None = None,
    progress: Progress | None = None,
) -> SweepResult:
    """Evaluate every design of a sweep (see the module docstring and :mod:`.spec`).

    Args:
        spec: the sweep file, its mapping, a :class:`~.spec.SweepSpec`, or a sweep already
            planned (:func:`~.plan.plan_sweep`).
        client: a ``dask.distributed.Client`` or a scheduler address; ``None``: a local
            cluster of ``workers`` processes (or serially with ``workers=0``).
        workers: the local cluster's worker processes (default the CPU count; 0: no Dask).
        args: xacro arguments fixed for every design, over the sweep file's ``args:``.
        progress: ``progress(label, done, total)``, called as designs complete.

    Returns:
        The :class:`~.result.SweepResult`: one row per design, in design order.

    Raises:
        InputError / NameNotFound: the sweep is malformed, or wrong for every design alike
            (located in the sweep file); a scheduler that cannot be reached (key ``client``).
        MechanismFileError, AssemblyError, ...: the nominal design cannot be loaded.
        MissingDependency: dask.distributed (with a cluster) or the design tools (grids,
            layouts) are not installed.
        SweepInterrupted: Ctrl-C; its ``result`` holds the rows finished.
    """
    workers = _check_workers(workers)
    if isinstance(spec, SweepPlan):
        if args:
            raise InputError("a planned sweep has its arguments already", key="args")
        plan = spec
    else:
        plan = plan_sweep(spec, args)
    rows: dict[int, dict[str, Any]] = {}
    serial = client is None and workers == 0
    where = "serially in this process" if serial else "on Dask"
    try:
        if progress is not None:
            progress(LABEL, 0, len(plan.designs))
        if serial:
            _serial(plan, rows, progress)
        else:
            with _client(client, workers) as c:
                where = f"on Dask ({len(c.nthreads())} workers)"
                _distributed(plan, c, rows, progress)
    except KeyboardInterrupt:
        raise SweepInterrupted(_result(plan, rows, where)) from None
    return _result(plan, rows, where)
