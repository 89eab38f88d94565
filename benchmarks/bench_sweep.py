"""Benchmark: a design sweep on Dask, 1 against 2 workers, against a serial loop.

Run: ``python benchmarks/bench_sweep.py [--designs 200] [--samples 360] [--repeat 2]``.

The sweep: a Latin hypercube of ``--designs`` designs of the parametric 2-RRR
(``urdf/2rrr_param.yaml``: the four leg lengths l1, l2, l4, l5 in [0.19, 0.23] m), each
tracking the same ``--samples``-sample circle (centre (0.075, 0.25) m, radius 0.02 m, the bar
level) under w = (-1, -1, 0) with minimum-norm and min-max torques. Timed, in turns
(A B C D, B C D A, ...; the best of ``--repeat`` rounds kept, so that the load of other
processes affects every route alike):

- ``loop``: the baseline, what a user writes without pkmtorque.sweeps: for each design,
  ``pk.load("2rrr_param", args=...)`` then ``studies.run_path`` on the poses, in this process;
- ``serial``: ``pk.sweep(plan, workers=0)``, the same designs through the sweep's machinery
  (the mechanism rebuilt from its shipped text), in this process;
- ``dask 1`` and ``dask 2``: ``pk.sweep(plan, client)`` on a local cluster of 1 and of 2
  worker processes, started before the timing (their start-up is timed apart, cold).

Every route must give the same rows (the loop's peaks to the last bit), or the script exits
with status 1. Prints a markdown table: total time, cost per design, and the speed-ups. The
machine's load average is printed before and after: on a shared machine the 2-worker
speed-up is bounded by the cores the other processes leave free.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

import pkmtorque as pk
from pkmtorque import studies
from pkmtorque.sweeps import plan_sweep, sweep

ROOT = Path(__file__).resolve().parent.parent
METHODS = ["minnorm", "minmax"]
WRENCH = [-1.0, -1.0, 0.0]


def sweep_file(folder: Path, designs: int, samples: int) -> Path:
    path = folder / "bench_sweep.yaml"
    spec = {
        "name": "bench",
        "mechanism": str(ROOT / "urdf" / "2rrr_param.yaml"),
        "samples": designs,
        "ranges": {n: [0.19, 0.23] for n in ("l1", "l2", "l4", "l5")},
        "random_seed": 1,
        "path": {"circle": [0.075, 0.25, 0.02], "samples": samples, "hold": {"rz": 0.0}},
        "wrench": WRENCH,
        "methods": METHODS,
    }
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def loop(plan) -> list[dict]:
    """The baseline: load each design and run the study on it, one after the other."""
    out = []
    for k, values in enumerate(plan.designs):
        row = {"design": k, **values}
        try:
            mech = pk.load("2rrr_param", args=values)
            st = studies.run_path(mech, plan.study.poses, WRENCH, METHODS)
            row.update({f"max_abs_{m}": st.max_abs[m] for m in METHODS}, error="")
        except pk.PkmError as exc:
            row.update({f"max_abs_{m}": None for m in METHODS}, error=exc.detail)
        out.append(row)
    return out


def cluster(n: int):
    import distributed

    from pkmtorque.sweeps.run import _workers_ignore_sigint

    t0 = time.perf_counter()
    with _workers_ignore_sigint():
        c = distributed.LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            dashboard_address=":0",  # a free port: the scheduler serves HTTP anyway
            silence_logs=logging.ERROR,
        )
    client = distributed.Client(c)
    client.wait_for_workers(n)
    return c, client, time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=200)
    ap.add_argument("--samples", type=int, default=360)
    ap.add_argument("--repeat", type=int, default=4)
    args = ap.parse_args(argv)

    logging.getLogger("distributed").setLevel(logging.ERROR)
    load0 = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        plan = plan_sweep(sweep_file(Path(tmp), args.designs, args.samples))
    print(f"{len(plan.designs)} designs x {args.samples} samples; {os.cpu_count()} CPUs")
    c1, client1, start1 = cluster(1)
    c2, client2, start2 = cluster(2)
    try:
        # warm-up: imports, the bundle's folder in every process
        sweep(plan, workers=0)
        sweep(plan, client1)
        sweep(plan, client2)
        routes = {
            "loop": lambda: loop(plan),
            "serial": lambda: sweep(plan, workers=0).rows,
            "dask 1": lambda: sweep(plan, client1).rows,
            "dask 2": lambda: sweep(plan, client2).rows,
        }
        best = dict.fromkeys(routes, np.inf)
        rows = {}
        names = list(routes)
        for r in range(args.repeat):
            for name in names[r % 4 :] + names[: r % 4]:  # each round starts elsewhere
                fn = routes[name]
                t0 = time.perf_counter()
                rows[name] = fn()
                best[name] = min(best[name], time.perf_counter() - t0)
    finally:
        logging.getLogger("distributed").setLevel(logging.ERROR)  # quiet closing
        client1.close()
        client2.close()
        c1.close()
        c2.close()
    load1 = os.getloadavg()

    ok = rows["serial"] == rows["dask 1"] == rows["dask 2"]
    peaks = [f"max_abs_{m}" for m in METHODS]
    for a, b in zip(rows["loop"], rows["serial"]):
        ok &= all(a[p] == b[p] for p in peaks) and a["error"] == b["error"]
    failed = sum(bool(r["error"]) for r in rows["serial"])
    n = len(plan.designs)
    print()
    print("| route | total [s] | per design [ms] | speed-up vs loop | speed-up vs dask 1 |")
    print("|---|---:|---:|---:|---:|")
    for name, t in best.items():
        vs_loop = best["loop"] / t
        vs_one = f"{best['dask 1'] / t:.2f}x" if name.startswith("dask") else "-"
        print(f"| {name} | {t:.2f} | {1e3 * t / n:.1f} | {vs_loop:.2f}x | {vs_one} |")
    print()
    print(
        f"cluster start-up (cold, not in the totals): 1 worker {start1:.1f} s, "
        f"2 workers {start2:.1f} s"
    )
    print(f"designs failed: {failed} of {n} (rows identical on every route: {ok})")
    print(f"load average before {load0[0]:.2f}, after {load1[0]:.2f} (1 min)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
