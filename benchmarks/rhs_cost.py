"""Seconds per right-hand side: unified (eq. 28) vs the Sec. VI reduced solves.

Run:  python benchmarks/rhs_cost.py

Times the compiled kernel ``_kernel.rhs`` in a compiled loop (no Python call
overhead) and, for reference, one call from Python, for the rattleback in a
sticking and in a slipping phase.  Medians of 7 repeats of 200,000 calls.
"""

import statistics
import time

import numpy as np
from numba import njit

import multifric as mf
from multifric import _kernel as K
from multifric.laws import Phase
from multifric.system import UnifiedSystem


@njit(cache=True)
def loop(n, y, bp, lp, sp, g, beta, qg, form, dy, kin, x):
    acc = 0.0
    for _ in range(n):
        K.rhs(y, bp, lp, sp, g, beta, qg, form, dy, kin, x)
        acc += dy[4]
    return acc


def per_call(sysm, phases, y, n=200_000, reps=7):
    lp, _ = sysm.law_rows_array(phases)
    dy = np.empty(sysm.ny)
    kin = np.empty_like(sysm._kin)
    x = np.empty_like(sysm._x)
    args = (y, sysm._bp, lp, sysm._sp, sysm.g, sysm.beta, sysm.quat_gain, sysm.form, dy, kin, x)
    loop(10, *args)
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        loop(n, *args)
        ts.append((time.perf_counter() - t0) / n)
    f = sysm.rhs_function(phases)
    f(0.0, y)
    tp = []
    for _ in range(reps):
        t0 = time.perf_counter()
        for _ in range(20_000):
            f(0.0, y)
        tp.append((time.perf_counter() - t0) / 20_000)
    return statistics.median(ts), statistics.median(tp)


def main():
    print("| phase | formulation | compiled loop µs/RHS | from Python µs/call |")
    print("|---|---|---:|---:|")
    out = {}
    for law, ph in (("rolling", Phase("stick")), ("continuous", Phase("slip"))):
        sc = mf.scenes.build("rattleback", law=law, eps_v=1e-5)
        y = sc.initial_state()
        y[8] += 1e-3  # a little slip, so the continuous law's rows are not degenerate
        for form in ("unified", "reduced"):
            sysm = UnifiedSystem(sc, formulation=form)
            c, p = per_call(sysm, (ph,), y)
            out[(ph.name, form)] = c
            print(f"| {ph.name} | {form} | {1e6 * c:.3f} | {1e6 * p:.2f} |")
    for name in ("stick", "slip"):
        print(f"\n{name}: unified / reduced = {out[(name, 'unified')] / out[(name, 'reduced')]:.2f}x")


if __name__ == "__main__":
    main()
