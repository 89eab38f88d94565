import sys, numpy as np, warnings
sys.path.insert(0, "/work/main/tests")
warnings.simplefilter("ignore")
from pkmtorque.distribution import distribute
rng = np.random.default_rng(5)
# search for r=1, m=4 case with different tau
for it in range(2000):
    m, n = 4, 5
    j = rng.normal(size=(m, n)); w = rng.normal(size=m)
    t0 = np.abs(np.linalg.pinv(j) @ w).max()
    lo = -rng.uniform(0.1, 1.0, n) * t0; hi = rng.uniform(0.1, 1.0, n) * t0
    d1 = distribute(j, w, lower=lo, upper=hi)
    db = distribute(j[None], w[None], lower=lo, upper=hi)
    if not d1.feasible and np.abs(d1.tau - db.tau[0]).max() > 1e-6 * d1.max_abs:
        np.set_printoptions(precision=17)
        print("it", it); print("j=np.array(%r)" % j.tolist()); print("w=np.array(%r)" % w.tolist()); print("lo=np.array(%r)"%lo.tolist()); print("hi=np.array(%r)"%hi.tolist())
        print("single tau", d1.tau, "viol", d1.violation, "resid", d1.residual)
        print("batch  tau", db.tau[0], "viol", db.violation[0], "resid", db.residual[0])
        print("norm single", np.linalg.norm(d1.tau), "batched", np.linalg.norm(db.tau[0]))
        break
