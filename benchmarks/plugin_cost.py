"""Seconds per right-hand side of bodies that plug in (multifric.plugin) vs the built-in ellipsoid.

Run:  python benchmarks/plugin_cost.py

The rattleback's state and inertia on the rolling law (sticking rows,
reduced formulation) with four surfaces: the built-in ``Ellipsoid``, the
``Superellipsoid`` of examples/custom_body.py (a body written outside the
package) with exponents 2, 2 (the same surface) and 4, 3, and the built-in
``Torus``.  Each is timed as ``_kernel.rhs`` in a compiled loop (no Python
overhead), medians of 7 repeats of 200,000 calls, interleaved so that machine
load hits all alike; the ratio to the ellipsoid is the number to read.
"""

import importlib.util
import statistics
import time
from pathlib import Path

import numpy as np
from numba import njit

import multifric as mf
from multifric import _kernel as K
from multifric.laws import Phase
from multifric.system import UnifiedSystem

_EX = Path(__file__).resolve().parents[1] / "examples" / "custom_body.py"


def _custom_body():
    spec = importlib.util.spec_from_file_location("custom_body", _EX)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@njit(cache=True)
def loop(n, y, bp, lp, sp, g, beta, qg, form, dy, kin, x):
    acc = 0.0
    for _ in range(n):
        K.rhs(y, bp, lp, sp, g, beta, qg, form, dy, kin, x)
        acc += dy[4]
    return acc


def _args(body, q123=(0.0, 0.5, -0.5), omega=(5.0, 0.0, 0.0)):
    sc = mf.Scene()
    sc.add(body, law=mf.laws.Rolling(), q123_deg=q123, omega=omega)
    sysm = UnifiedSystem(sc, formulation="reduced")
    y = sc.initial_state()
    lp, _ = sysm.law_rows_array((Phase("stick"),))
    return (y, sysm._bp, lp, sysm._sp, sysm.g, sysm.beta, sysm.quat_gain, sysm.form,
            np.empty(sysm.ny), np.empty_like(sysm._kin), np.empty_like(sysm._x))


def main(n=200_000, reps=7):
    cb = _custom_body()
    I = [[1.7e-3, 0, 0], [0, 2e-4, 2e-5], [0, 2e-5, 1.6e-3]]
    cases = {
        "Ellipsoid (built-in)": _args(mf.bodies.Ellipsoid(0.02, 0.2, 0.03, 0.01, 1.0, I)),
        "Superellipsoid p=q=2 (examples/)": _args(
            cb.Superellipsoid(0.02, 0.2, 0.03, 2.0, 2.0, 0.01, 1.0, I)),
        "Superellipsoid p=4, q=3 (examples/)": _args(
            cb.Superellipsoid(0.02, 0.2, 0.03, 4.0, 3.0, 0.01, 1.0, I)),
    }
    if hasattr(mf.bodies, "Torus"):
        cases["Torus (built-in)"] = _args(mf.bodies.Torus(R=0.05, rho=0.005, mass=0.1),
                                          q123=(0.0, 0.0, 70.0), omega=(0.0, 0.0, 0.0))
    for a in cases.values():
        loop(10, *a)
    ts = {k: [] for k in cases}
    for _ in range(reps):
        for k, a in cases.items():
            t0 = time.perf_counter()
            loop(n, *a)
            ts[k].append((time.perf_counter() - t0) / n)
    base = statistics.median(ts["Ellipsoid (built-in)"])
    print("| body | compiled loop µs/RHS | / built-in ellipsoid |")
    print("|---|---:|---:|")
    for k in cases:
        m = statistics.median(ts[k])
        print(f"| {k} | {1e6 * m:.3f} | {m / base:.2f} |")


if __name__ == "__main__":
    main()
