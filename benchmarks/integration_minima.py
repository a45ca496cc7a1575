"""Integration time of three runs, minima of repeats (issue 13: comparing two versions).

Run:  python benchmarks/integration_minima.py     (in each version's environment, in turn)

Prints JSON: for the rolling rattleback (5 s, DOP853c tol 1e-5, 15 repeats), the sphere
(eps_v 1e-5, 1 s, tol 1e-10, 30 repeats) and the continuous-law rattleback (eps_v 1e-5,
5 s, Radau5c tol 1e-6, 3 repeats): [minimum Result.timing["integration"] s, minimum
thread-CPU s of the whole simulate() call, nfev], after one warm-up run each.  Run two
versions alternately several times and compare minima: the README's subroutine
experiment was measured so (three alternations).
"""
import json
import time

import multifric as mf


def run(make, t_end, n, **kw):
    mf.simulate(make(), t_end, **kw)
    best_i = best_w = float("inf")
    for _ in range(n):
        t0 = time.thread_time()
        r = mf.simulate(make(), t_end, **kw)
        best_w = min(best_w, time.thread_time() - t0)
        best_i = min(best_i, r.timing["integration"])
    return best_i, best_w, r.nfev


if __name__ == "__main__":
    out = {
        "rattleback": run(lambda: mf.scenes.build("rattleback", law="rolling"), 5.0, 15,
                          rtol=1e-5, atol=1e-5),
        "sphere": run(lambda: mf.scenes.build("sphere", eps_v=1e-5), 1.0, 30,
                      rtol=1e-10, atol=1e-10),
        "continuous": run(lambda: mf.scenes.build("rattleback", law="continuous", eps_v=1e-5),
                          5.0, 3, rtol=1e-6, atol=1e-6),
    }
    print(json.dumps(out))
