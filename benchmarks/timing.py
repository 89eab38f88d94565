"""The benchmarks' shared timer: the best of several runs, with the last result."""

from __future__ import annotations

import time


def best_of(fn, repeat: int):
    """(the shortest of ``repeat`` runs of ``fn()`` [s], the result of the last run)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return min(times), result
