"""Benchmark: exact min-max torque distribution against per-configuration LP solvers.

Run ``python benchmarks/bench_distribution.py`` (``--help`` for options). Everything runs in
one process on the same random, well-conditioned configurations (cond(j) < 100), each wrench
scaled so that its unbounded min-max optimum is 1:

* ``distribute`` batched over N configurations, and in single unbatched calls;
* baseline 1: ``scipy.optimize.linprog(method="highs")`` on the tau-space LP, one
  configuration at a time (what the library did for bounded r >= 2 and for r >= 3 before);
* baseline 2: a compiled solver called directly, HiGHS through ``highspy`` (one ``Highs``
  object, the model passed per configuration, no scipy layer);
* baseline 3: the bare DAQP call on the engine's LP (its arrays built beforehand), without
  the checks, the polish, the certificate or the tie-break (what the engine adds costs the
  difference).

Bounded cases use ``-1.3 <= tau_i <= 0.9`` (the optimum without bounds is 1): they bind on
most configurations and make some infeasible (the table gives both shares). Batched times
are the best of ``--repeat`` runs, single calls and baselines the median of individually timed
calls (both resist disturbance by other load). The speed-ups are ratios within this run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.optimize import linprog

from pkmtorque.distribution import distribute

# case -> (m, n, bounded); targets [us per configuration] (batched, single)
CASES = {
    "3x4 (r = 1)": (3, 4, False),
    "3x4 (r = 1), bounds": (3, 4, True),
    "6x8 (r = 2)": (6, 8, False),
    "6x8 (r = 2), bounds": (6, 8, True),
    "6x9 (r = 3)": (6, 9, False),
    "6x9 (r = 3), bounds": (6, 9, True),
    "6x12 (r = 6)": (6, 12, False),
    "6x12 (r = 6), bounds": (6, 12, True),
}
TARGETS = {
    ("batched", "3x4 (r = 1)"): 0.5,
    ("batched", "6x8 (r = 2)"): 5.0,
    ("batched", "6x8 (r = 2), bounds"): 20.0,
    ("batched", "6x12 (r = 6)"): 30.0,
    ("batched", "6x12 (r = 6), bounds"): 50.0,
    ("single", "3x4 (r = 1)"): 30.0,
    ("single", "3x4 (r = 1), bounds"): 30.0,
    ("single", "6x8 (r = 2)"): 30.0,
    ("single", "6x8 (r = 2), bounds"): 30.0,
}
LOWER, UPPER = -1.3, 0.9


def configs(N: int, m: int, n: int, rng: np.random.Generator, cond: float = 100.0):
    """N random j (m, n) with cond(j) < cond, wrenches scaled to a unit min-max optimum."""
    out = np.empty((0, m, n))
    while len(out) < N:
        j = rng.normal(size=(2 * N, m, n))
        out = np.concatenate([out, j[np.linalg.cond(j) < cond]])
    js, ws = out[:N], rng.normal(size=(N, m))
    return js, ws / distribute(js, ws).objective[:, None]


def lp_arrays(j, w, lo, hi):
    """The tau-space LP ``min t`` s.t. ``j tau = w``, ``|tau| <= t``, bounds (for linprog)."""
    m, n = j.shape
    a_ub = np.block([[np.eye(n), -np.ones((n, 1))], [-np.eye(n), -np.ones((n, 1))]])
    bounds = [(a, b) for a, b in zip(lo, hi)] + [(0, None)]
    return np.r_[np.zeros(n), 1.0], a_ub, np.c_[j, np.zeros(m)], bounds


def scipy_highs(j, w, lo, hi) -> float:
    c, a_ub, a_eq, bounds = lp_arrays(j, w, lo, hi)
    res = linprog(c, A_ub=a_ub, b_ub=np.zeros(len(a_ub)), A_eq=a_eq, b_eq=w, bounds=bounds)
    return float(res.fun) if res.status == 0 else np.nan


class HighsDirect:
    """The same LP through highspy: one Highs object, the model passed per configuration."""

    def __init__(self):
        import highspy

        self.hs = highspy
        self.h = highspy.Highs()
        self.h.setOptionValue("output_flag", False)

    def __call__(self, j, w, lo, hi) -> float:
        hs, h = self.hs, self.h
        m, n = j.shape
        inf = hs.kHighsInf
        rows = np.vstack([np.c_[j, np.zeros(m)], np.c_[np.eye(n), -np.ones(n)],
                          np.c_[np.eye(n), np.ones(n)]])  # fmt: skip
        lp = hs.HighsLp()
        lp.num_col_, lp.num_row_ = n + 1, m + 2 * n
        lp.col_cost_ = np.r_[np.zeros(n), 1.0]
        lp.col_lower_ = np.r_[np.where(np.isfinite(lo), lo, -inf), 0.0]
        lp.col_upper_ = np.r_[np.where(np.isfinite(hi), hi, inf), inf]
        lp.row_lower_ = np.r_[w, np.full(n, -inf), np.zeros(n)]
        lp.row_upper_ = np.r_[w, np.zeros(n), np.full(n, inf)]
        lp.a_matrix_.format_ = hs.MatrixFormat.kColwise
        lp.a_matrix_.start_ = np.arange(0, rows.size + 1, rows.shape[0], dtype=np.int32)
        lp.a_matrix_.index_ = np.tile(np.arange(rows.shape[0], dtype=np.int32), n + 1)
        lp.a_matrix_.value_ = np.ascontiguousarray(rows.T).ravel()
        h.clearModel()
        h.passModel(lp)
        h.run()
        if h.getModelStatus() != hs.HighsModelStatus.kOptimal:
            return np.nan
        return float(h.getInfo().objective_function_value)


def daqp_problems(js, ws, lo, hi):
    """The engine's LP for each configuration (rows of j normalised), built beforehand."""
    K, m, n = js.shape
    rho = np.linalg.norm(js, axis=2)
    A = np.zeros((K, m + 2 * n, n + 1))
    A[:, :m, :n] = js / rho[:, :, None]
    A[:, m : m + n, :n] = A[:, m + n :, :n] = np.eye(n)
    A[:, m : m + n, n], A[:, m + n :, n] = -1.0, 1.0
    big = 1e30
    w1 = ws / rho
    bu = np.concatenate(
        [np.tile(np.r_[np.minimum(hi, big), big], (K, 1)), w1, np.zeros((K, n)),
         np.full((K, n), big)], axis=1
    )  # fmt: skip
    bl = np.concatenate(
        [np.tile(np.r_[np.maximum(lo, -big), 0.0], (K, 1)), w1, np.full((K, n), -big),
         np.zeros((K, n))], axis=1
    )  # fmt: skip
    sense = np.zeros(bu.shape[1], np.int32)
    sense[n + 1 : n + 1 + m] = 5
    f = np.r_[np.zeros(n), 1.0]
    return [(f, A[k], bu[k], bl[k], sense) for k in range(K)]


def bare_daqp(f, A, bu, bl, sense) -> float:
    """The DAQP call alone on a prebuilt problem: no checks, polish, certificate, tie-break."""
    import daqp

    x, fval, flag, _ = daqp.solve(None, f, A, bu, bl, sense)
    return float(fval) if flag >= 0 else np.nan


def bundled_paths(repeat: int, highs) -> list:
    """The bundled spatial study paths (Stewart: an optimal segment at every sample, dual
    arm: r = 6), distributed as the studies do, against the per-configuration baselines."""
    import pkmtorque as pk
    from pkmtorque import studies

    out = []
    for name in ("stewart8", "dual_ur5"):
        mech = pk.load(name)
        spec = studies.study_spec(mech)
        path, _ = spec.build_path(mech)
        js = np.asarray(pk.track(mech, path.poses).j)
        ws = np.ascontiguousarray(np.broadcast_to(np.asarray(spec.wrench, float), js.shape[:2]))
        N, m, n = js.shape
        d = distribute(js, ws)
        t = best_of(lambda js=js, ws=ws: distribute(js, ws), repeat) / N
        inf = np.full(n, np.inf)
        items = [(js[k], ws[k], -inf, inf) for k in range(N)]
        t_sp, ref = per_call(scipy_highs, items)
        t_hs, _ = per_call(highs, items)
        t_dq, _ = per_call(bare_daqp, daqp_problems(js, ws, -inf, inf))
        ref = np.asarray(ref)
        err = float(np.max(np.abs(d.objective - ref) / ref))
        case = f"{name} study path ({N} samples, {m}x{n})"
        share = f"unique {d.unique.mean():.0%}"
        out.append((case, "batched", t, None, t_sp, t_hs, t_dq, err,
                    float(np.mean(d.is_optimal(1e-9))), share))  # fmt: skip
    return out


def best_of(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def per_call(fn, items, repeat: int = 1) -> tuple[float, list]:
    """Median seconds per call over ``items`` (timed one by one), and the results."""
    times, out = [], []
    for _ in range(repeat):
        out = []
        for args in items:
            t0 = time.perf_counter_ns()
            out.append(fn(*args))
            times.append(time.perf_counter_ns() - t0)
    return float(np.median(times)) * 1e-9, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--N", type=int, default=5000, help="batch size (default 5000)")
    ap.add_argument("--lp", type=int, default=200, help="configurations per baseline")
    ap.add_argument("--singles", type=int, default=500, help="unbatched calls timed")
    ap.add_argument("--repeat", type=int, default=5, help="best of this many batched runs")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-paths", action="store_true", help="skip the bundled study paths")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    highs = HighsDirect()

    rows, infeasible_notes = [], []
    for case, (m, n, bounded) in CASES.items():
        js, ws = configs(args.N, m, n, rng)
        lo = np.full(n, LOWER if bounded else -np.inf)
        hi = np.full(n, UPPER if bounded else np.inf)
        kw = {"lower": lo, "upper": hi} if bounded else {}
        distribute(js[:50], ws[:50], **kw)  # warm-up (imports, caches)
        t_batch = best_of(lambda js=js, ws=ws, kw=kw: distribute(js, ws, **kw), args.repeat)
        t_batch /= args.N
        d = distribute(js, ws, **kw)
        K = min(args.lp, args.N)
        items = [(js[k], ws[k], lo, hi) for k in range(K)]
        t_sp, ref = per_call(scipy_highs, items)
        t_hs, ref_hs = per_call(highs, items)
        t_dq, _ = per_call(bare_daqp, daqp_problems(js[:K], ws[:K], lo, hi))
        ref = np.asarray(ref)
        feas = np.isfinite(ref)
        assert np.array_equal(feas, d.feasible[:K]), "feasibility differs from HiGHS"
        err = float(np.max(np.abs(d.objective[:K] - ref)[feas] / ref[feas], initial=0.0))
        err_hs = float(np.nanmax(np.abs(np.asarray(ref_hs) - ref)[feas] / ref[feas], initial=0))
        # single calls on feasible configurations; infeasible ones (the least violation, on
        # the batched route) are timed apart
        S = min(args.singles, args.N)
        fk = np.flatnonzero(d.feasible)[:S]
        singles = [(js[k], ws[k]) for k in fk]
        for j0, w0 in singles[:20]:
            distribute(j0, w0, **kw)
        t_single, ds = per_call(lambda j0, w0, kw=kw: distribute(j0, w0, **kw), singles, 2)
        err_single = max(abs(ds[i].objective - ref[k]) / ref[k] for i, k in enumerate(fk) if k < K)
        bad = [(js[k], ws[k]) for k in np.flatnonzero(~d.feasible)[: S // 4]]
        if bad:
            t_bad, _ = per_call(lambda j0, w0, kw=kw: distribute(j0, w0, **kw), bad)
            infeasible_notes.append(f"{case}: {t_bad * 1e6:.0f} us")
        certified = float(np.mean(d.is_optimal(1e-9)[d.feasible]))
        free = distribute(js, ws) if bounded else d
        binding = float(np.mean(d.feasible & (d.objective > free.objective * (1 + 1e-9))))
        share = f"{d.feasible.mean():.0%} / {binding:.0%}" if bounded else "-"
        for mode, t, e in (("batched", t_batch, err), ("single", t_single, err_single)):
            rows.append((case, mode, t, TARGETS.get((mode, case)), t_sp, t_hs, t_dq, e, certified,
                         share))  # fmt: skip
        assert err_hs < 1e-7, f"the two HiGHS baselines disagree by {err_hs:.1e}"

    if not args.no_paths:
        rows += bundled_paths(args.repeat, highs)

    print(
        "| case | call | minmax [us/config] | target | scipy HiGHS [us] | highspy [us] "
        "| bare DAQP [us] | speed-up vs scipy / highspy | max rel. diff | certified "
        "| feasible / binding (bounds) |"
    )
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for case, mode, t, target, t_sp, t_hs, t_dq, err, cert, share in rows:
        tgt = f"<= {target:g}" + (" ok" if t * 1e6 <= target else " MISSED") if target else "-"
        print(
            f"| {case} | {mode} | {t * 1e6:.2f} | {tgt} | {t_sp * 1e6:.0f} | {t_hs * 1e6:.0f} "
            f"| {t_dq * 1e6:.1f} | {t_sp / t:,.0f}x / {t_hs / t:,.0f}x | {err:.1e} "
            f"| {cert:.0%} | {share} |"
        )
    print(
        f"\nBaselines timed on {min(args.lp, args.N)} configurations per case (median per "
        f"call); batched: N = {args.N}, best of {args.repeat} runs; single: median over "
        f"{min(args.singles, args.N)} feasible configurations x 2; 'max rel. diff': the "
        "optimum against scipy's HiGHS on those configurations (the two HiGHS baselines agree "
        f"to 1e-7); numpy {np.__version__}. Single calls on infeasible configurations "
        f"(median): {'; '.join(infeasible_notes)}."
    )


if __name__ == "__main__":
    main()
