"""Batch throughput: many runs of one scene in one process (the unit of a sweep).

Run:  python benchmarks/batch_throughput.py [n_runs]

``n_runs`` (default 1,000) sphere runs (sec. V, two-phase law eps_v = 1e-5,
default tolerances rtol = atol = 1e-9, t_end = 1 s) with initial speeds
v0 = u5 spread over 2..8 m/s, in one process after one warm-up run
(compilation), two ways in the same run:

* ``loop``: ``simulate(scenes.build("sphere", u5=v0), 1.0)`` per run;
* ``simulate_many``: ``simulate_many("sphere", [{"u5": v0}, ...], 1.0)``
  (:mod:`multifric.many`: the body and law built once).

Each at the default 200 Hz output and at ``output_rate=20`` (what a sweep that
keeps only a run's summary, events and scene outputs needs), the two ways
interleaved in chunks of 50 runs so that a change of the machine's load
affects both alike.  Each line gives runs per second (whole calls, scene
building and the work a call defers included), the ratio to the loop, the
median split of a run (``Result.timing``, and ``deferred_s``: the cone-peak
refinement and scene outputs) and the largest slip-duration error against the
closed form (runs that stick before t_end).
"""

import statistics
import sys
import time

import numpy as np

import multifric as mf

CHUNK = 50


# Result.finish(): the work a call defers (cone-peak refinement, scene outputs) is done
# inside the timed region, as a sweep that reads the outputs does it
def loop(v0s, **kw):
    return [mf.simulate(mf.scenes.build("sphere", u5=float(v)), 1.0, **kw).finish()
            for v in v0s]


def many(v0s, **kw):
    return [r.finish() for r in
            mf.simulate_many("sphere", [{"u5": float(v)} for v in v0s], 1.0, **kw)]


def main(n=1000):
    v0s = np.linspace(2.0, 8.0, n)
    mf.simulate(mf.scenes.build("sphere"), 1.0)   # warm-up: compilation / cache load
    print(f"| {n} sphere runs, v0 = 2..8 m/s | runs/s | vs loop | setup | integration | "
          f"results | deferred (median ms) | slip-duration error (max) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    out = {}
    for label, kw in (("200 Hz output", {}), ("output_rate=20", {"output_rate": 20.0})):
        wall = {"loop": 0.0, "simulate_many": 0.0}
        rs = {"loop": [], "simulate_many": []}
        for c in range(0, n, CHUNK):
            chunk = v0s[c:c + CHUNK]
            for way, f in (("loop", loop), ("simulate_many", many)) if (c // CHUNK) % 2 == 0 \
                    else (("simulate_many", many), ("loop", loop)):
                t0 = time.perf_counter()
                rs[way] += f(chunk, **kw)
                wall[way] += time.perf_counter() - t0
        for way in ("loop", "simulate_many"):
            med = {k: 1e3 * statistics.median(r.timing[k] for r in rs[way])
                   for k in ("setup", "integration", "results")}
            med["deferred"] = 1e3 * statistics.median(r.deferred_s for r in rs[way])
            errs = [r.outputs["slip_duration_error_pct"] for r in rs[way]
                    if "slip_duration_error_pct" in r.outputs]
            bad = sum(r.status != "completed" for r in rs[way])
            rate = n / wall[way]
            out[(label, way)] = rate
            ratio = rate / (n / wall["loop"])
            print(f"| {way}, {label} | {rate:.0f} | {ratio:.2f}x | {med['setup']:.2f} | "
                  f"{med['integration']:.2f} | {med['results']:.2f} | {med['deferred']:.2f} | "
                  f"{max(errs):.2g} % "
                  f"({len(errs)} stick){f', {bad} not completed' if bad else ''} |")
        # the same runs: identical results whichever way they were made
        assert all(a.nfev == b.nfev and a.t_final == b.t_final
                   for a, b in zip(rs["loop"], rs["simulate_many"]))
    return out


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
