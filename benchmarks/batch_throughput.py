"""Batch throughput: many runs of one scene in one process (the unit of a sweep).

Run:  python benchmarks/batch_throughput.py [n_runs]

1,000 sphere runs (sec. V, two-phase law eps_v = 1e-5, default tolerances
rtol = atol = 1e-9) with initial speeds v0 = u5 spread over 2..8 m/s, in one
process after one warm-up run (compilation), three ways:

* ``default``: ``simulate(scenes.build("sphere", u5=v0), 1.0)`` per run, 200 Hz output;
* ``output_rate=20``: the same with 20 Hz output samples (what a sweep that
  keeps only a run's summary, events and scene outputs needs);
* ``t_eval=[t_end]``: only the final state sampled.

Each line gives runs per second (whole calls, scene building included) and the
split of the median run (``Result.timing``).
"""

import statistics
import sys
import time

import numpy as np

import multifric as mf


def batch(v0s, **kw):
    t0 = time.perf_counter()
    results = []
    for v in v0s:
        results.append(mf.simulate(mf.scenes.build("sphere", u5=float(v)), 1.0, **kw))
    wall = time.perf_counter() - t0
    return wall, results


def main(n=1000):
    v0s = np.linspace(2.0, 8.0, n)
    mf.simulate(mf.scenes.build("sphere"), 1.0)   # warm-up: compilation / cache load
    print(f"| {n} sphere runs, v0 = 2..8 m/s | runs/s | setup | integration | results "
          f"(median ms) | slip-duration error (max) |")
    print("|---|---:|---:|---:|---:|---:|")
    out = {}
    for label, kw in (("default (200 Hz output)", {}), ("output_rate=20", {"output_rate": 20.0}),
                      ("t_eval=[t_end]", {"t_eval": [1.0]})):
        wall, rs = batch(v0s, **kw)
        med = {k: 1e3 * statistics.median(r.timing[k] for r in rs)
               for k in ("setup", "integration", "results")}
        err = max((r.outputs or {}).get("slip_duration_error_pct", float("nan")) for r in rs)
        bad = sum(r.status != "completed" for r in rs)
        out[label] = n / wall
        print(f"| {label} | {n / wall:.0f} | {med['setup']:.2f} | {med['integration']:.2f} | "
              f"{med['results']:.2f} | {err:.2g} %{f' ({bad} not completed)' if bad else ''} |")
    return out


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
