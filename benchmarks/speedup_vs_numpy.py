"""Seconds per right-hand side: today's compiled kernel vs the first, numpy engine.

Run:  python benchmarks/speedup_vs_numpy.py [ROUNDS]     (from a git checkout)

Extracts commit 199099b (the numpy engine) with ``git archive`` into a
temporary directory and, alternating ROUNDS times (default 3) so that both see
the same machine load, times in separate processes: its ``UnifiedSystem.rhs``
(numpy, median of 5 x 2,000 calls) and today's ``_kernel.rhs`` in a compiled
loop (median of 5 x 50,000 calls, as ``benchmarks/rhs_cost.py``) and called
once at a time from Python (median of 5 x 5,000 calls).  Rattleback, sticking
(rolling law) and slipping (continuous law, eps_v = 1e-5).  Prints each
round's ratios and their medians (the README's "~75x" / "~35x").
"""

import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from io import BytesIO

OLD = "199099b"
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

_OLD_CODE = r"""
import sys, time, statistics
sys.path.insert(0, sys.argv[1])
import multifric as mf
assert mf.__file__.startswith(sys.argv[1]), mf.__file__
from multifric.laws.base import Phase
from multifric.system import UnifiedSystem
for law, ph in (("rolling", Phase("stick")), ("continuous", Phase("slip"))):
    sc = mf.scenes.build("rattleback", law=law, eps_v=1e-5)
    sysm = UnifiedSystem(sc)
    y = sc.initial_state()
    sysm.rhs(0.0, y, [ph])
    ts = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(2000):
            sysm.rhs(0.0, y, [ph])
        ts.append((time.perf_counter() - t0) / 2000)
    print(law, statistics.median(ts))
"""

_NEW_CODE = r"""
import sys, time, statistics
sys.path.insert(0, sys.argv[1])
import numpy as np
import multifric as mf
from rhs_cost import loop
from multifric.laws import Phase
from multifric.system import UnifiedSystem
for law, ph in (("rolling", Phase("stick")), ("continuous", Phase("slip"))):
    sc = mf.scenes.build("rattleback", law=law, eps_v=1e-5)
    sysm = UnifiedSystem(sc)
    y = sc.initial_state()
    phases = [ph]
    lp, _ = sysm.law_rows_array(phases)
    dy = np.empty(sysm.ny)
    args = (y, sysm._bp, lp, sysm._sp, sysm.g, sysm.beta, sysm.quat_gain, sysm.form, dy,
            np.empty_like(sysm._kin), np.empty_like(sysm._x))
    loop(10, *args)
    ts = []
    for _ in range(5):
        t0 = time.perf_counter()
        loop(50_000, *args)
        ts.append((time.perf_counter() - t0) / 50_000)
    f = sysm.rhs_function(phases)
    f(0.0, y)
    tp = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(5000):
            f(0.0, y)
        tp.append((time.perf_counter() - t0) / 5000)
    print(law, statistics.median(ts), statistics.median(tp))
"""


def _run(code, arg):
    out = subprocess.run([sys.executable, "-c", code, arg], capture_output=True, text=True,
                         check=True, cwd=os.path.join(ROOT, "benchmarks")).stdout
    return {ln.split()[0]: [float(v) for v in ln.split()[1:]] for ln in out.splitlines()}


def main(rounds=3):
    with tempfile.TemporaryDirectory() as tmp:
        tar = subprocess.run(["git", "-C", ROOT, "archive", OLD, "src"], capture_output=True,
                             check=True).stdout
        with tarfile.open(fileobj=BytesIO(tar)) as tf:
            tf.extractall(tmp)
        old_src = os.path.join(tmp, "src")
        loop_r, call_r = [], []
        print("| round | phase | numpy 199099b µs | compiled loop µs | from Python µs | "
              "loop ratio | call ratio |")
        print("|---|---|---:|---:|---:|---:|---:|")
        for r in range(rounds):
            old = _run(_OLD_CODE, old_src)
            new = _run(_NEW_CODE, os.path.join(ROOT, "src"))
            for law in ("rolling", "continuous"):
                o, (c, p) = old[law][0], new[law]
                loop_r.append(o / c)
                call_r.append(o / p)
                print(f"| {r + 1} | {law} | {1e6 * o:.1f} | {1e6 * c:.3f} | {1e6 * p:.3f} | "
                      f"{o / c:.0f}x | {o / p:.0f}x |")
        print(f"\nmedian: {statistics.median(loop_r):.0f}x in the compiled loop, "
              f"{statistics.median(call_r):.0f}x per call from Python "
              f"(ranges {min(loop_r):.0f}-{max(loop_r):.0f}x, {min(call_r):.0f}-{max(call_r):.0f}x)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 3)
